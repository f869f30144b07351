#pragma once

/// @file
/// Forward kinematics and geometric Jacobians of a serial chain of revolute joints.
///
/// Model/data split as in Pinocchio and MuJoCo: KinematicChain is constant after construction,
/// KinematicsData is the per-evaluation workspace. Every routine here works on fixed-capacity
/// Eigen storage (kMaxJoints), so nothing allocates on the heap after set-up.
///
/// Notation (Drake's monogram notation): B is the chain base, which ik/ treats as the world;
/// J_i is the frame of joint i (its child link); T is the tip. X_BJ is the pose of J in B,
/// p_BP the position of point P in B. Jacobians are 6×n with rows [v; ω] (linear velocity of the
/// point, then angular velocity of the frame), both expressed in B.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ik/chain_description.h"

namespace reflex::ik {

/// The largest number of joints a chain may have. Fixed-capacity storage keeps the control tick
/// free of heap allocation.
inline constexpr int kMaxJoints = 16;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using JointMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxJoints>;

/// Workspace of one forward-kinematics evaluation.
struct KinematicsData {
  int num_joints = 0;
  std::array<Eigen::Isometry3d, kMaxJoints> X_BJ;          ///< Pose of each joint frame J_i in B.
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();  ///< Pose of the tip in B.
  /// Column i: the unit rotation axis of joint i, expressed in B.
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> axis_B;
  /// Column i: the origin of joint frame J_i, expressed in B.
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> origin_B;
};

/// The derivatives ∂J/∂q_k of a 6×n Jacobian, one 6×n matrix per joint k.
using JacobianDerivative = std::array<Jacobian, kMaxJoints>;

/// A serial chain of revolute joints.
class KinematicChain {
 public:
  /// Builds the chain and checks the description.
  /// @throws std::exception (reflex::ModelError) if the chain has no joint or more than
  /// kMaxJoints, an axis is zero or non-finite, a limit is non-finite or lower > upper, or a
  /// velocity limit is not positive.
  explicit KinematicChain(ChainDescription description);

  int num_joints() const { return num_joints_; }
  const ChainDescription& description() const { return description_; }
  const JointVector& lower_limits() const { return lower_; }
  const JointVector& upper_limits() const { return upper_; }
  const JointVector& velocity_limits() const { return velocity_; }

  /// A workspace sized for this chain.
  KinematicsData MakeData() const;

  /// Computes X_BJ of every joint frame, the tip pose, and the joint axes and origins in B.
  /// @pre q.size() == num_joints() and data was made by MakeData() of this chain.
  void ForwardKinematics(const Eigen::Ref<const Eigen::VectorXd>& q, KinematicsData* data) const;

  /// The geometric Jacobian of a point P fixed on frame `frame` (-1 for the base, i for J_i),
  /// given by its position p_BP in B at the current configuration. Columns of joints that do
  /// not move the frame are zero.
  /// @pre ForwardKinematics() was called on `data`; -1 <= frame < num_joints().
  void PointJacobian(const KinematicsData& data, int frame, const Eigen::Vector3d& p_BP,
                     Jacobian* J) const;

  /// The geometric Jacobian of the tip origin (PointJacobian on the last frame at the tip).
  void TipJacobian(const KinematicsData& data, Jacobian* J) const;

  /// The exact derivatives ∂J/∂q_k, k = 0…n−1, of the tip Jacobian J (the kinematic Hessian).
  /// With z_a the axis of joint a and J_a = [v_a; z_a] the columns of J:
  ///   ∂z_a/∂q_k = z_k × z_a for k < a, else 0;
  ///   ∂v_a/∂q_k = z_k × v_a for k ≤ a, and z_a × v_k for k > a.
  /// @pre J is TipJacobian(data) at the same configuration.
  void TipJacobianDerivative(const KinematicsData& data, const Jacobian& J,
                             JacobianDerivative* dJ) const;

  /// The second derivative ∂²J/∂q_i∂q_k of the tip Jacobian from J and dJ (symmetric in i, k).
  static void TipJacobianSecondDerivative(const Jacobian& J, const JacobianDerivative& dJ, int i,
                                          int k, Jacobian* ddJ);

 private:
  ChainDescription description_;
  int num_joints_ = 0;
  // Fixed transform of each joint (X_PJ) split into rotation and translation, plus its axis.
  std::array<Eigen::Matrix3d, kMaxJoints> R_PJ_;
  std::array<Eigen::Vector3d, kMaxJoints> p_PJ_;
  std::array<Eigen::Vector3d, kMaxJoints> axis_J_;
  std::array<bool, kMaxJoints> axis_is_z_{};
  Eigen::Matrix3d R_LT_;
  Eigen::Vector3d p_LT_;
  JointVector lower_, upper_, velocity_;
};

}  // namespace reflex::ik
