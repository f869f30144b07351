#pragma once

/// @file
/// Loads a URDF file (through urdfdom) into Reflex's own descriptions: the serial chain the IK
/// controller drives (ik::ChainDescription) and the whole robot tree with primitive geometry
/// (RobotModel). Every failure throws reflex::ModelError with a message of the form
/// `<file>:<line>: error: <element>: <what is wrong>. Fix: <what to do>`.
///
/// Geometry convention: urdfdom has no capsule, so a capsule is written as three elements of one
/// link (collision or visual): a <cylinder> named `<n>_capsule` (the segment's midpoint and
/// direction as its origin and z axis, the segment length as its length) and two <sphere>s of the
/// same radius named `<n>_capsule_cap0` and `<n>_capsule_cap1` at the segment's ends (cap0 at
/// -length/2 along the cylinder's z axis, cap1 at +length/2). The loader merges such a triple
/// into one Primitive::kCapsule; any other URDF reader still sees the same solid as a union.
///
/// The URDF is validated as a whole by both loaders: the XML must parse, numbers must be finite,
/// revolute and prismatic joints need a <limit> with lower <= upper, velocity > 0 and effort
/// >= 0, moving joints need a non-zero axis (a non-unit axis is normalised) and masses must not
/// be negative. The links and joints must form one tree, which the loaders check on the XML
/// before urdfdom sees it (urdfdom itself accepts a link with two parent joints, keeping the
/// last, and the tree walk would then never end): names of links and of joints are unique,
/// every joint has a <parent link> and a <child link> that name two different defined links, no
/// link has two parent joints (a closed kinematic loop), the joints form no cycle, and there is
/// one root (no link or subtree is disconnected from the rest). A path that is a folder is
/// refused as such. urdfdom's console output is captured and reported in the exception instead.
/// The loaders temporarily replace console_bridge's global output handler, so do not load URDFs
/// from two threads at once.

#include <string>

#include "ik/chain_description.h"
#include "world/robot_model.h"

namespace reflex::world {

/// Loads the serial chain from `base_link` to `tip_link` of a URDF file.
///
/// Fixed joints are folded into the transforms: each JointDescription::X_PJ is the pose of the
/// joint's child link in the previous moving frame (or the base) at zero angle, and X_LT is the
/// tip's pose in the last joint frame. The inertials of all links rigidly attached to a joint
/// frame (through fixed joints) are combined into that joint's BodyInertia, and attached_links
/// lists every link of the whole tree that moves rigidly with the base or with a joint frame.
///
/// @param urdf_path Path of the URDF file; it is also stored as ChainDescription::source.
/// @param base_link Name of the chain base link B.
/// @param tip_link Name of the tip link T, a descendant of B.
/// @throws std::exception if the file cannot be read or is not a valid URDF (see the file
/// comment), if a link name is unknown, if the tip is not a descendant of the base, if a joint on
/// the chain is neither revolute nor fixed (prismatic, continuous, floating, planar), if the
/// chain has no revolute joint, or if it has more than ik::kMaxJoints (16) revolute joints.
ik::ChainDescription LoadChainFromUrdf(const std::string& urdf_path, const std::string& base_link,
                                       const std::string& tip_link);

/// Extracts the chain from `base_link` to `tip_link` of an already loaded model, exactly as
/// LoadChainFromUrdf does (use it to take both arms from one load).
/// @throws std::exception in the chain cases listed for LoadChainFromUrdf.
ik::ChainDescription ExtractChain(const RobotModel& model, const std::string& base_link,
                                  const std::string& tip_link);

/// Loads the whole URDF tree: links, joints, inertials and primitive geometry.
///
/// Collision and visual elements become Primitives (sphere, box, cylinder, and capsule triples
/// merged into one capsule); visuals take their colour from their <material>.
/// @throws std::exception if the file cannot be read or is not a valid URDF (see the file
/// comment), if a link uses mesh geometry (Reflex supports primitives only), or if a capsule
/// triple is inconsistent (a missing or non-sphere cap, a radius that differs from the
/// cylinder's, a cap not at the cylinder's end, an element named like a cap without a cylinder).
RobotModel LoadRobotModel(const std::string& urdf_path);

/// LoadRobotModel on URDF text held in memory (used by the fuzz targets); @p source_name stands
/// for the file name in messages and becomes RobotModel::source.
/// @throws std::exception as LoadRobotModel.
RobotModel LoadRobotModelFromString(const std::string& urdf_text, const std::string& source_name);

}  // namespace reflex::world
