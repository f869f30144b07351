#pragma once

/// @file
/// The motion laws by name: each registered once with its documentation, its parameters (key,
/// kind, required or default, doc, choices) and a build function from a MotionSpec to the live
/// world::collision::MotionLaw. The scenario loader reads and writes the parameters by this schema
/// (scenarios/loader/registry.h), the Simulator builds the laws of a scenario's obstacles with
/// BuildMotionLaw(), and the schema document (scenarios/README.md) is checked against it.
///
/// A new motion law is one world::collision::MotionLaw class (world/collision/obstacles.cc, with
/// its Describe()) and one entry in MotionLaws() (motion_registry.cc). Reading with
/// file:line:column errors, validation, sweeps of its parameters and writing back come from the
/// parameter schema.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "world/collision/motion_spec.h"
#include "world/collision/obstacles.h"

namespace reflex::world::collision {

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
  MotionParam fallback;              ///< The default of an optional parameter (numbers or text).
  std::vector<std::string> choices;  ///< kChoice: the allowed names, the first is the default.
};

struct MotionLawEntry {
  std::string name;  ///< motion.type in the scenario file, MotionSpec::type.
  std::string doc;   ///< One sentence for the schema document.
  std::vector<ParamSchema> params;
  /// The law from its parameters (every parameter present, in schema order; CheckMotionSpec()
  /// passed).
  std::unique_ptr<MotionLaw> (*build)(const MotionSpec& spec) = nullptr;
  /// A check across parameters, or null: returns "" or what is wrong (with the fix), and sets
  /// *param to the index of the parameter it is about.
  std::string (*check)(const MotionSpec& spec, std::size_t* param) = nullptr;
};

/// Every motion law, in the order the messages list them.
const std::vector<MotionLawEntry>& MotionLaws();
const MotionLawEntry* FindMotionLaw(const std::string& name);

/// Checks that `spec` names a registered law and holds each of its parameters, in schema order,
/// with the right shape, and runs the law's check across parameters.
/// @throws reflex::InputError naming `obstacle_name`, the parameter and the fix.
void CheckMotionSpec(const MotionSpec& spec, const std::string& obstacle_name);

/// The live law of `spec` (CheckMotionSpec(), then the entry's build and the law's Validate()).
/// @throws reflex::InputError naming `obstacle_name`, the parameter and the fix.
std::unique_ptr<MotionLaw> BuildMotionLaw(const MotionSpec& spec, const std::string& obstacle_name);

}  // namespace reflex::world::collision
