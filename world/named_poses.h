#pragma once

/// @file
/// Named joint poses of a robot, stored as data beside its URDF (assets/<robot>/poses.yaml), so
/// that no tool carries a robot's pose in its code. The file:
///
///     poses:
///       neutral:          # a name: letters, digits, '_' and '-'
///         left_s1: -0.55  # joint name: angle [rad] (or position [m] of a prismatic joint)
///         left_e1: 0.75
///
/// Joints a pose does not list are at 0. The reader checks the syntax (every value a finite
/// number, no duplicate pose or joint, no other top-level key); the joint names and limits are
/// checked against the robot when a pose is used (PoseJoints against the whole model, PoseOnChain
/// against one chain). Every error names FILE:LINE and the fix.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ik/chain_description.h"
#include "world/robot_model.h"

namespace reflex::world {

struct PoseJoint {
  std::string name;
  double value = 0.0;
  int line = 0;  ///< 1-based line of the entry in the file.
};

struct NamedPose {
  std::string name;
  int line = 0;  ///< 1-based line of the pose's name in the file.
  std::vector<PoseJoint> joints;
};

struct NamedPoses {
  std::string path;              ///< The file read, for messages.
  std::vector<NamedPose> poses;  ///< In file order.

  /// The pose called `name`. @throws reflex::InputError naming the file and the poses it has.
  const NamedPose& Find(const std::string& name) const;
};

/// Reads a poses file. @throws reflex::InputError ("FILE:LINE: error: ...; fix") if the file is
/// missing or malformed.
NamedPoses ReadNamedPoses(const std::string& path);

/// The pose as positions by joint name for ComputeLinkPoses.
/// @throws reflex::InputError naming FILE:LINE if a joint is not a movable joint of `model`
/// (the message lists them) or a value lies outside the joint's limits.
std::map<std::string, double> PoseJoints(const NamedPoses& file, const NamedPose& pose,
                                         const RobotModel& model);

/// The pose as the chain's joint vector (chain order; joints the pose does not list at 0).
/// @throws reflex::InputError naming FILE:LINE if a joint is not a joint of `chain` (the message
/// lists the chain's joints) or a value lies outside the joint's limits.
Eigen::VectorXd PoseOnChain(const NamedPoses& file, const NamedPose& pose,
                            const ik::ChainDescription& chain);

}  // namespace reflex::world
