#pragma once

/// @file
/// The rigid arm: state (q, q̇), M(q) q̈ + b(q, q̇) + D q̇ + F tanh(q̇ / v_s) = τ, with τ from a
/// joint velocity servo (see ServoMode) clipped at the effort limits, integrated with CVODE.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "engine/plant/dynamic_plant.h"

namespace reflex::engine {

/// A rigid-body arm under joint velocity servos; see DynamicPlant for the tick handling and
/// DynamicPlantOptions for the servo and the defaults.
class RigidPlant final : public DynamicPlant {
 public:
  /// @throws std::exception (reflex::ModelError, reflex::InputError) if the chain's inertials
  /// or an option are unusable, or std::runtime_error if CVODE cannot be set up.
  explicit RigidPlant(const ik::ChainDescription& chain,
                      const DynamicPlantOptions& options = DynamicPlantOptions());

  /// The servo torque τ(q, q̇) for the current command at time t (before clipping if clip is
  /// false). Exposed for tests.
  void ServoTorque(double t, const JointVector& q, const JointVector& qdot, bool clip,
                   JointVector* tau);

 protected:
  bool Rhs(double t, const double* y, double* ydot) override;
  void InitialState(const JointVector& q0, const JointVector& qdot0, StateVector* y) const override;
  void JointState(const double* y, JointVector* q, JointVector* qdot) const override;
  void ActuatorTorque(double t, const double* y, JointVector* tau) override;

 private:
  JointMatrix M_;
  Eigen::LLT<JointMatrix> llt_;
};

}  // namespace reflex::engine
