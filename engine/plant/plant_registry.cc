#include "engine/plant/plant_registry.h"

#include "engine/plant/kinematic_plant.h"
#include "engine/plant/rigid_plant.h"
#include "ik/errors.h"

namespace reflex::engine::plant {
namespace {

const std::vector<std::string> kDynamicKeys = {
    "servo",     "servo_time_constant", "relative_tolerance", "absolute_tolerance",
    "max_steps", "samples_per_step",    "joint_losses",       "clip_to_effort_limits"};

std::vector<PlantEntry> MakePlants() {
  std::vector<PlantEntry> plants;
  plants.push_back({PlantKind::kKinematic,
                    "kinematic",
                    "q advances by exactly qdot T (the paper's idealised setting)",
                    {"samples_per_step"},
                    false,
                    [](const ik::ChainDescription& chain, const DynamicPlantOptions& o,
                       const SeriesElasticOptions&) -> std::unique_ptr<Plant> {
                      return std::make_unique<KinematicPlant>(static_cast<int>(chain.joints.size()),
                                                              o.num_step_samples);
                    }});
  plants.push_back({PlantKind::kRigid, "rigid",
                    "rigid-body arm under joint velocity servos, integrated by CVODE", kDynamicKeys,
                    true,
                    [](const ik::ChainDescription& chain, const DynamicPlantOptions& o,
                       const SeriesElasticOptions&) -> std::unique_ptr<Plant> {
                      return std::make_unique<RigidPlant>(chain, o);
                    }});
  std::vector<std::string> series_keys = kDynamicKeys;
  series_keys.push_back("spring_damping_ratio");
  plants.push_back(
      {PlantKind::kSeriesElastic, "series_elastic",
       "series-elastic joints (motor, spring, link) under the same servos, integrated by CVODE",
       series_keys, true,
       [](const ik::ChainDescription& chain, const DynamicPlantOptions& o,
          const SeriesElasticOptions& se) -> std::unique_ptr<Plant> {
         return std::make_unique<SeriesElasticPlant>(chain, o, se);
       }});
  return plants;
}

}  // namespace

const std::vector<PlantEntry>& Plants() {
  static const std::vector<PlantEntry> plants = MakePlants();
  return plants;
}

const PlantEntry& PlantFor(PlantKind kind) {
  for (const PlantEntry& p : Plants()) {
    if (p.kind == kind) return p;
  }
  throw InputError("plant kind " + std::to_string(static_cast<int>(kind)) +
                   " is not registered; expected an entry in engine::Plants()");
}

const PlantEntry* FindPlant(const std::string& name) {
  for (const PlantEntry& p : Plants()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const char* ToString(PlantKind kind) {
  for (const PlantEntry& p : Plants()) {
    if (p.kind == kind) return p.name.c_str();
  }
  return "?";
}

}  // namespace reflex::engine::plant
