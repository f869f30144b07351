#pragma once

/// @file
/// The scenario schema's named parts, each registered once with its documentation, its keys, its
/// reader and its writer: obstacle motion laws, plants, faults and controller presets. The
/// section readers (scenarios/scenario_loader.cc), the writer of `reflex run --dump-config`
/// (scenarios/loader/writer.h) and the schema document (scenarios/README.md, checked against
/// this registry by tests/scenarios/registry_test.cc) all go through these tables.
///
/// A new motion law is one world::collision::MotionLaw class (world/collision/obstacles.h) and one
/// entry in world::collision::MotionLaws() (world/collision/motion_registry.cc): its name, a doc
/// string, its parameters (key, kind, required or default, doc, range) and a build function from
/// the parameters to the law. Reading (with the file:line:column errors), validation, sweeps of its
/// parameters and writing back come from the parameter schema.

#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/scenario.h"
#include "ik/ik_controller.h"
#include "scenarios/loader/reader.h"
#include "world/collision/motion_registry.h"
#include "world/robot_model.h"

namespace reflex::scenarios::loader {

/// The motion-law registry lives in world/ (world/collision/motion_registry.h: the Simulator
/// builds the laws from it); the loader reads and writes the parameters by its schema.
using world::collision::FindMotionLaw;
using world::collision::MotionLawEntry;
using world::collision::MotionLaws;
using world::collision::ParamKind;
using world::collision::ParamSchema;

/// Reads the `motion` mapping of an obstacle: its type, then the parameters of that law (unknown
/// keys, missing required keys, types and ranges fail at their position); builds the law once to
/// check it (its Validate() fails at `item`). `model` checks kLink parameters.
engine::ObstacleSpec ReadObstacleMotion(Reader& reader, const Map& motion, std::string name,
                                        double radius, const Eigen::Vector4d& rgba,
                                        const world::RobotModel& model, const Where& item);
/// Writes a motion spec's mapping (type first, then every parameter in schema order).
void WriteMotion(YAML::Emitter& out, const engine::MotionSpec& spec);

/// The plants are registered in engine/plant/plant_registry.h (the Simulator builds them).
using engine::plant::FindPlant;
using engine::plant::PlantEntry;
using engine::plant::Plants;
/// The servo modes of the dynamic plants by name.
const std::vector<std::pair<std::string, engine::plant::ServoMode>>& ServoModes();

struct FaultEntry {
  engine::FaultSpec::Kind kind;
  std::string doc;
  std::vector<std::string> keys;  ///< Besides type and time.
  /// Reads the keys besides type and time into `fault` (obstacle names for obstacle_jump).
  void (*read)(Reader& reader, const Map& map, const std::vector<std::string>& obstacle_names,
               engine::FaultSpec* fault) = nullptr;
  void (*write)(YAML::Emitter& out, const engine::FaultSpec& fault,
                const std::vector<std::string>& obstacle_names) = nullptr;
};
/// Every fault (names: engine::kFaultNames).
const std::vector<FaultEntry>& Faults();
const FaultEntry& FaultFor(engine::FaultSpec::Kind kind);

struct PresetEntry {
  std::string name;
  std::string doc;
  ik::ControllerOptions (*make)() = nullptr;
};
/// The controller presets (controller.preset), the default first.
const std::vector<PresetEntry>& Presets();

/// A double as the shortest decimal text that reads back to the same value (".inf", "-.inf").
std::string NumberText(double v);

}  // namespace reflex::scenarios::loader
