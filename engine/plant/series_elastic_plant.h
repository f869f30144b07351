#pragma once

/// @file
/// The series-elastic arm: Baxter's joints are series-elastic actuators, a geared motor driving
/// the link through a torsion spring. Per joint i, with θ the motor angle (after the gearbox,
/// in link units) and q the link angle:
///
///   link:   M(q) q̈ + b(q, q̇) + D q̇ + F tanh(q̇ / v_s) = τ_s,
///   motor:  B θ̈ = τ_m − τ_s,
///   spring: τ_s = K (θ − q) + D_s (θ̇ − q̇),
///
/// state (q, q̇, θ, θ̇). The velocity servo acts on the motor (collocated):
///   τ_m = g(q) + τ_ff + K_v (q̇_cmd − θ̇) + K_p (q_ref − q), clipped at ±effort,
/// with τ_ff as in ServoMode::kGravityCompensatedPd. At rest the spring carries gravity:
/// θ − q = g(q)/K and τ_m = g(q).
///
/// Parameters (assumptions: Rethink publishes no spring rates or rotor inertias in the URDF):
///  - K: 3000 N·m/rad for the large actuators (URDF effort ≥ 30 N·m: s0, s1, e0, e1 on Baxter),
///    1000 N·m/rad for the small ones (w0, w1, w2); stiff torsion springs of the order reported
///    for Baxter-class SEAs, chosen so the spring modes (≈ 50–500 rad/s) are far faster than
///    the servo yet make the ODE stiff at a 10 ms tick.
///  - B (reflected motor inertia): 0.3 kg·m² (large), 0.1 kg·m² (small).
///  - D_s: a passive spring damping that gives the link-on-spring mode a damping ratio ζ_s
///    (default 0.5) at the nominal pose, D_s = 2 ζ_s √(K M_ii). The stiff motor velocity loop
///    holds the motor nearly still against the link's oscillation, so the mode is the link
///    alone on the spring, ω = √(K / M_ii) (≈ 30 rad/s for s0, ≈ 1300 rad/s for w2). Without
///    D_s it would ring for seconds: a velocity-controlled motor cannot damp it.
///  - K_v default: (B_i + M_ii(q_nominal)) / τ_servo, so the slow (rigid) mode, in which
///    motor and link move together, has time constant ≈ τ_servo.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "engine/plant/dynamic_plant.h"

namespace reflex::engine::plant {

/// SEA parameters; empty vectors take the defaults of the file comment.
struct SeriesElasticOptions {
  JointVector stiffness;       ///< K, N·m/rad.
  JointVector motor_inertia;   ///< B, kg·m².
  JointVector spring_damping;  ///< D_s, N·m·s/rad; empty: from spring_damping_ratio.
  double spring_damping_ratio = 0.5;
};

/// A series-elastic arm under motor-side velocity servos, integrated with CVODE.
class SeriesElasticPlant final : public DynamicPlant {
 public:
  /// @throws std::exception (reflex::InputError) if options.servo is kComputedTorque (not
  /// supported for the SEA), a parameter is non-finite or not positive, or a size is wrong;
  /// reflex::ModelError if the chain's inertials are unusable.
  SeriesElasticPlant(const ik::ChainDescription& chain,
                     const DynamicPlantOptions& options = DynamicPlantOptions(),
                     const SeriesElasticOptions& sea = SeriesElasticOptions());

  const JointVector& stiffness() const { return K_; }
  const JointVector& motor_inertia() const { return B_; }
  const JointVector& spring_damping() const { return Ds_; }
  /// Motor angles θ and velocities θ̇ at the end of the last step.
  JointVector motor_angles() const { return y_.segment(2 * n_, n_); }
  JointVector motor_velocities() const { return y_.segment(3 * n_, n_); }
  /// θ − q, rad.
  JointVector spring_deflection() const { return motor_angles() - q_; }

 protected:
  bool Rhs(double t, const double* y, double* ydot) override;
  bool HasJacobian() const override { return true; }
  bool Jacobian(double t, const double* y, const double* fy, double* J) override;
  void InitialState(const JointVector& q0, const JointVector& qdot0, StateVector* y) const override;
  void JointState(const double* y, JointVector* q, JointVector* qdot) const override;
  void ActuatorTorque(double t, const double* y, JointVector* tau) override;

 private:
  void MotorTorque(double t, const double* y, JointVector* tau_m);
  // MotorTorque given g(q), clipped or not.
  void MotorTorqueFromGravity(double t, const double* y, const JointVector& g, bool clip,
                              JointVector* tau_m) const;

  JointVector K_, B_, Ds_;
  JointMatrix M_;
  Eigen::LLT<JointMatrix> llt_;
};

}  // namespace reflex::engine::plant
