#pragma once

/// @file
/// A plain description of a serial chain of revolute joints: what a URDF loader produces and
/// what KinematicChain consumes. Eigen types only; no parsing here.

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace reflex::ik {

/// Position, velocity and effort limits of one joint, in SI units (rad, rad/s, N·m).
struct JointLimits {
  double lower = 0.0;
  double upper = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
};

/// Mass properties of one moving body, expressed in that body's frame: the mass, the centre of
/// mass p_BoBcm_B and the rotational inertia about the centre of mass, in the body's axes.
struct BodyInertia {
  double mass = 0.0;
  Eigen::Vector3d p_BoBcm_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_Bcm_B = Eigen::Matrix3d::Zero();
};

/// One revolute joint and the body it moves.
///
/// Frame convention: frame J_i is the joint's child link frame (URDF convention: the joint
/// frame coincides with the child link frame). At q_i = 0 its pose in the previous moving frame
/// P (frame J_{i-1}, or the chain base B for i = 0) is X_PJ. A joint angle q_i rotates J_i about
/// `axis_J` (a unit vector in J_i): X_PJ(q_i) = X_PJ · Rot(axis_J, q_i). Fixed joints between two
/// revolute joints are folded into X_PJ.
struct JointDescription {
  std::string name;        ///< URDF joint name, e.g. "left_s0".
  std::string child_link;  ///< URDF child link name, e.g. "left_upper_shoulder".
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();
  JointLimits limits;
  double damping = 0.0;   ///< Viscous damping, N·m·s/rad (URDF <dynamics damping>).
  double friction = 0.0;  ///< Coulomb friction, N·m (URDF <dynamics friction>).
  /// Mass properties of everything that moves rigidly with frame J_i (the child link and every
  /// link attached to it through fixed joints, up to the next revolute joint), in frame J_i.
  BodyInertia body;
};

/// A URDF link rigidly attached to a chain frame (the chain's own links included).
struct AttachedLink {
  std::string name;
  int frame = -1;  ///< -1: the chain base; i >= 0: joint frame J_i.
  Eigen::Isometry3d X_FL = Eigen::Isometry3d::Identity();  ///< Pose of the link in that frame.
};

/// A serial chain from a base link to a tip link.
struct ChainDescription {
  std::string source;     ///< Where it came from (a file path), for error messages.
  std::string base_link;  ///< URDF name of the chain base B (the world frame of ik/).
  std::string tip_link;   ///< URDF name of the tip T.
  std::vector<JointDescription> joints;
  /// Pose of the tip in the last joint frame J_{n-1} (fixed joints folded in).
  Eigen::Isometry3d X_LT = Eigen::Isometry3d::Identity();
  /// Every URDF link that moves rigidly with a chain frame or the base, with its pose there.
  std::vector<AttachedLink> attached_links;
};

}  // namespace reflex::ik
