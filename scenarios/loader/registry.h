#pragma once

/// @file
/// The scenario schema's named parts, each registered once with its documentation, its keys, its
/// reader and its writer: obstacle motion laws, plants, faults and controller presets. The
/// section readers (scenarios/scenario_loader.cc), the writer of `reflex run --dump-config`
/// (scenarios/loader/writer.h) and the schema document (scenarios/README.md, checked against
/// this registry by tests/scenarios/registry_test.cc) all go through these tables.
///
/// A new motion law is one world::collision::MotionLaw class (world/collision/obstacles.h) and one
/// entry in MotionLaws() (registry.cc): its name, a doc string, its parameters (key, kind, required
/// or default, doc, range) and a build function from the parameters to the law. Reading (with the
/// file:line:column errors), validation, sweeps of its parameters and writing back come from the
/// parameter schema.

#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/scenario.h"
#include "ik/ik_controller.h"
#include "scenarios/loader/reader.h"
#include "world/robot_model.h"

namespace reflex::scenarios::loader {

/// What a motion-law parameter holds, and so how it is read, checked and written.
enum class ParamKind {
  kVec3,         ///< [x, y, z] (numbers: 3 values).
  kNumber,       ///< A finite number.
  kNonNegative,  ///< A finite number >= 0.
  kTimes,        ///< A list of numbers (any length).
  kPositions,    ///< A list of [x, y, z] (points); swept by a list of such lists.
  kLink,         ///< The name of a link of the robot's URDF (text).
  kChoice,       ///< One of `choices` (text).
};

struct ParamSchema {
  std::string key;
  ParamKind kind = ParamKind::kNumber;
  bool required = true;
  std::string doc;                   ///< What it is, with its unit (also the missing-key message).
  engine::MotionParam fallback;      ///< The default of an optional parameter (numbers or text).
  std::vector<std::string> choices;  ///< kChoice: the allowed names, the first is the default.
};

struct MotionLawEntry {
  std::string name;  ///< motion.type in the scenario file.
  std::string doc;   ///< One sentence for the schema document.
  std::vector<ParamSchema> params;
  /// The law from its parameters (every parameter present, in schema order).
  std::unique_ptr<world::collision::MotionLaw> (*build)(const engine::MotionSpec& spec) = nullptr;
  /// Checks across parameters after all are read (fails through the reader), or null.
  void (*check)(const Reader& reader, const engine::MotionSpec& spec,
                const std::vector<Where>& wheres) = nullptr;
};

/// Every motion law, in the order the messages list them.
const std::vector<MotionLawEntry>& MotionLaws();
const MotionLawEntry* FindMotionLaw(const std::string& name);

/// Reads the `motion` mapping of an obstacle: its type, then the parameters of that law (unknown
/// keys, missing required keys, types and ranges fail at their position); builds the law.
/// `model` checks kLink parameters.
engine::ObstacleSpec ReadObstacleMotion(Reader& reader, const Map& motion, std::string name,
                                        double radius, const Eigen::Vector4d& rgba,
                                        const world::RobotModel& model, const Where& item);
/// Writes a motion spec's mapping (type first, then every parameter in schema order).
void WriteMotion(YAML::Emitter& out, const engine::MotionSpec& spec);

struct PlantEntry {
  engine::PlantKind kind;
  std::string doc;
  /// The keys of the plant mapping this plant uses (the others are accepted and ignored).
  std::vector<std::string> keys;
};
/// Every plant (names: engine::kPlantNames).
const std::vector<PlantEntry>& Plants();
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
