#pragma once

/// @file
/// Rigid-body dynamics of a serial chain of revolute joints,
///
///   M(q) q̈ + C(q, q̇) q̇ + g(q) = τ,
///
/// from the mass properties of ik::ChainDescription (each body's inertia expressed in its joint
/// frame J_i, fixed links folded in). The chain base B is fixed (it is the world of the plant)
/// and gravity is a constant vector expressed in B, by default g_B = (0, 0, −9.81) m/s².
///
/// Algorithms (Featherstone, "Rigid Body Dynamics Algorithms", 2008; Luh–Walker–Paul 1980):
///  - InverseDynamics: the recursive Newton–Euler algorithm (RNEA), with body-frame recursions
///    on 3-vectors. Gravity enters as a fictitious upward acceleration −g of the base.
///  - MassMatrix: the composite-rigid-body algorithm (CRBA), O(n²), one backward sweep that
///    accumulates composite inertias (m, m·p_JoCcm, rotational inertia about J_o).
///  - Bias: RNEA with q̈ = 0, i.e. b = C(q, q̇) q̇ + g(q).
///  - GravityTorques: RNEA with q̇ = q̈ = 0, i.e. g(q).
///
/// Sign convention: g(q) is the generalized force that appears on the left-hand side of the
/// equation above, i.e. the torque the joints must apply to hold the chain still against
/// gravity (the same convention as Orocos KDL's ChainDynParam::JntToGravity). For Baxter's left
/// arm at q = 0 it is negative at s1 (−52.88 N·m): gravity pulls s1 positive (down).
///
/// Nothing here allocates on the heap: every workspace is fixed-capacity storage on the stack
/// (ik::kMaxJoints). All methods are const, so one object may be shared between threads.

#include <array>

#include <Eigen/Core>

#include "ik/chain_description.h"
#include "ik/kinematic_chain.h"

namespace reflex::engine::plant {

using ik::JointMatrix;
using ik::JointVector;
using ik::kMaxJoints;

/// The standard gravity vector in the chain base, m/s².
inline const Eigen::Vector3d kDefaultGravity_B(0.0, 0.0, -9.81);

/// The joint-space dynamics of a serial revolute chain.
class RigidBodyDynamics {
 public:
  /// Builds the model from a chain description.
  /// @param description The chain; its bodies' mass properties are used, fixed links folded in.
  /// @param gravity_B The gravitational acceleration expressed in the base B.
  /// @throws std::exception (reflex::ModelError) if the chain has no joint or more than
  /// kMaxJoints, a joint axis is zero or non-finite, a mass is negative or non-finite, an
  /// inertia is non-finite, or gravity is non-finite.
  explicit RigidBodyDynamics(const ik::ChainDescription& description,
                             const Eigen::Vector3d& gravity_B = kDefaultGravity_B);

  int num_joints() const { return n_; }
  const Eigen::Vector3d& gravity_B() const { return gravity_B_; }

  /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) by the recursive Newton–Euler algorithm.
  /// @pre every argument has num_joints() entries (checked only by Eigen assertions).
  void InverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qdot,
                       const Eigen::Ref<const Eigen::VectorXd>& qddot, JointVector* tau) const;

  /// The joint-space mass matrix M(q) (symmetric positive definite for a chain whose bodies
  /// have mass), by the composite-rigid-body algorithm. Only one RNEA-free sweep, O(n²).
  void MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q, JointMatrix* M) const;

  /// The bias b(q, q̇) = C(q, q̇) q̇ + g(q) (RNEA with q̈ = 0).
  void Bias(const Eigen::Ref<const Eigen::VectorXd>& q,
            const Eigen::Ref<const Eigen::VectorXd>& qdot, JointVector* b) const;

  /// The gravity torques g(q) (RNEA with q̇ = q̈ = 0); see the file comment for the sign.
  void GravityTorques(const Eigen::Ref<const Eigen::VectorXd>& q, JointVector* g) const;

  /// Bias(q, q̇), GravityTorques(q) and MassMatrix(q) at once, with the joint rotations
  /// computed once (what the plants' right-hand sides need).
  void BiasGravityAndMassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qdot, JointVector* b,
                                JointVector* g, JointMatrix* M) const;

  /// Kinetic energy Σ_i ½ (m_i |v_Bcm_i|² + ω_iᵀ I_Bcm_i ω_i), computed from the body
  /// velocities (not from M), J.
  double KineticEnergy(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qdot) const;

  /// Potential energy −Σ_i m_i g_Bᵀ p_BBcm_i, J (zero when every centre of mass is at the base
  /// origin's height for the default gravity).
  double PotentialEnergy(const Eigen::Ref<const Eigen::VectorXd>& q) const;

 private:
  using Rotations = std::array<Eigen::Matrix3d, kMaxJoints>;
  // R_PJ of every joint at q.
  void JointRotations(const Eigen::Ref<const Eigen::VectorXd>& q, Rotations* R) const;
  // RNEA core: the torques for (q̇, q̈) at the rotations R, with or without gravity.
  void Rnea(const Rotations& R, const double* qdot, const double* qddot, bool with_gravity,
            JointVector* tau) const;
  // CRBA core at the rotations R.
  void Crba(const Rotations& R, JointMatrix* M) const;
  // Rotation from J_i to its parent frame at angle q_i.
  Eigen::Matrix3d JointRotation(int i, double q_i) const;

  int n_ = 0;
  Eigen::Vector3d gravity_B_;
  std::array<Eigen::Matrix3d, kMaxJoints> R_PJ0_;  // Parent-from-joint rotation at q_i = 0.
  std::array<Eigen::Vector3d, kMaxJoints> p_PJ_;   // Joint origin in the parent frame.
  std::array<Eigen::Vector3d, kMaxJoints> axis_J_;
  std::array<bool, kMaxJoints> axis_is_z_{};
  std::array<double, kMaxJoints> mass_{};
  std::array<Eigen::Vector3d, kMaxJoints> p_JoBcm_J_;  // Centre of mass in J_i.
  std::array<Eigen::Matrix3d, kMaxJoints> I_Bcm_J_;    // Inertia about the centre of mass.
  std::array<Eigen::Matrix3d, kMaxJoints> I_Jo_J_;     // Inertia about J_i's origin.
};

}  // namespace reflex::engine::plant
