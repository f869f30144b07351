#pragma once

/// @file
/// The plants by name: each registered once with its name (plant.type in scenario files and
/// records), a doc string, the keys of the scenario's plant mapping it uses, and its factory. The
/// Simulator builds a scenario's plant from this table (engine/simulator.cc), the scenario loader
/// reads plant.type and documents the keys from it (scenarios/loader), and the schema document
/// (scenarios/README.md) is checked against it.
///
/// A new plant is one Plant class, one PlantKind value and one entry in Plants()
/// (plant_registry.cc).

#include <memory>
#include <string>
#include <vector>

#include "engine/plant/dynamic_plant.h"
#include "engine/plant/plant.h"
#include "engine/plant/series_elastic_plant.h"
#include "ik/kinematic_chain.h"

namespace reflex::engine::plant {

enum class PlantKind {
  kKinematic,      ///< q advances by exactly q̇·T (the paper's idealised setting).
  kRigid,          ///< Rigid-body arm under joint velocity servos (CVODE).
  kSeriesElastic,  ///< Series-elastic joints (CVODE).
};

struct PlantEntry {
  PlantKind kind;
  std::string name;  ///< plant.type in scenario files, and in records.
  std::string doc;   ///< One sentence for the schema document.
  /// The keys of the plant mapping this plant uses (the others are accepted and ignored).
  std::vector<std::string> keys;
  /// Whether it integrates M q̈ = τ − h (the Simulator then checks M at q0 before the run).
  bool dynamic = false;
  /// The plant of `chain` with the scenario's options (Scenario::plant_options and
  /// Scenario::series_elastic).
  /// @throws std::exception (reflex::InputError, reflex::ModelError) as the plant's constructor.
  std::unique_ptr<Plant> (*make)(const ik::ChainDescription& chain,
                                 const DynamicPlantOptions& options,
                                 const SeriesElasticOptions& series_elastic) = nullptr;
};

/// Every plant, in the order the messages list them.
const std::vector<PlantEntry>& Plants();
/// The entry of `kind` (every PlantKind is registered: tests/plant checks it).
const PlantEntry& PlantFor(PlantKind kind);
/// The entry named `name`, or nullptr.
const PlantEntry* FindPlant(const std::string& name);
/// The plant's name (PlantFor(kind).name).
const char* ToString(PlantKind kind);

}  // namespace reflex::engine::plant
