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
///
/// Servo-response predictor (option servo_response_predictor, on by default), the
/// series-elastic counterpart of RigidPlant's. At each restart (t₀, y₀) with the new command,
/// each joint i alone is modelled by the linear 4-state system ẋ = A_i x of (q_i, q̇_i, θ_i, θ̇_i)
/// with the link inertia m_i = 1 / (M(q₀)⁻¹)_ii (the others held):
///   q̈ = (−K (q − θ) − (D_s + D) q̇ + D_s θ̇) / m,   θ̈ = (K (q − θ) + D_s q̇ − (D_s + K_v) θ̇) / B,
/// which holds the spring, spring-damper and motor-servo modes, the stiff ones. With f₀ the
/// true ẏ at t₀ and τ = t − t₀ the predictor is that model's exact response,
///   ŷ_i(t) = y₀,i + τ φ₁(A_i τ) f₀,i,   dŷ_i/dt = e^{A_i τ} f₀,i,
/// evaluated in the (complex) eigenbasis of each 4 × 4 A_i, with series for small |λτ|. CVODE
/// integrates the deviation u = y − ŷ(t), which starts at 0, with u̇ = f(t, ŷ + u) − dŷ/dt.
/// As for the rigid plant this is an exact change of variables for any A_i (test
/// SeriesElasticPredictorIsAnExactChangeOfVariables): the modes only decide how much is left to
/// CVODE (the coupling through M's off-diagonal terms, gravity, Coriolis, friction, clipping),
/// and the absolute tolerances act on the deviation. The angle rows keep u̇_q = u_q̇ and
/// u̇_θ = u_θ̇ (the model's first and third rows are q̇ and θ̇), so the structured Newton solver
/// applies unchanged. CVODE still restarts at every command change.

#include <array>
#include <complex>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "engine/plant/dynamic_plant.h"

namespace reflex::engine::plant {

/// SEA parameters; empty vectors take the defaults of the file comment.
struct SeriesElasticOptions {
  JointVector stiffness;       ///< K, N·m/rad.
  JointVector motor_inertia;   ///< B, kg·m².
  JointVector spring_damping;  ///< D_s, N·m·s/rad; empty: from spring_damping_ratio.
  double spring_damping_ratio = 0.5;
  /// rad: the servo-response predictor's modes are recomputed at a restart where some joint
  /// has moved by more than this since they last were (0: at every restart). A 28 × 28
  /// eigen-decomposition costs about as much as 8 internal steps; stale modes stay exact
  /// and only leave more to CVODE (measured: docs/design/plants.md).
  double modes_refresh_angle = 0.01;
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
  void OnReset() override { have_modes_ = false; }
  bool BeginIntegration(double t0, const double* y0, double* u0) override;
  void PhysicalState(double t, const double* u, double* y) const override;

 private:
  using StateMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;
  using StateMatrixC = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, 0,
                                     kMaxStates, kMaxStates>;
  using StateVectorC = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, 1, 0, kMaxStates, 1>;
  // ẏ at the physical state y; false if not finite or M is not positive definite.
  bool PhysicalRhs(double t, const double* y, double* ydot);
  // ∂ẏ/∂y at the physical state y (see Jacobian).
  bool PhysicalJacobian(double t, const double* y, double* J);
  // The predictor at time t: ŷ (4n, laid out as y) and, unless null, dŷ/dt.
  void Predictor(double t, double* y_hat, double* ydot_hat) const;
  // Sets the modes, basis_ and basis_lu_ from the linearisation at (t, y); false if that fails.
  bool ComputeModes(double t, const double* y);
  void MotorTorque(double t, const double* y, JointVector* tau_m);
  // MotorTorque given g(q), clipped or not.
  void MotorTorqueFromGravity(double t, const double* y, const JointVector& g, bool clip,
                              JointVector* tau_m) const;

  JointVector K_, B_, Ds_;
  JointMatrix M_;
  Eigen::LLT<JointMatrix> llt_;
  // The predictor of the current integration: active, its origin (t₀, y₀), the modes
  // A = V diag(λ) V⁻¹ (computed at the pose modes_q_) and β = V⁻¹ f₀.
  bool predictor_active_ = false;
  bool have_modes_ = false;
  double modes_refresh_angle_ = 0.0;
  double origin_t_ = 0.0;
  StateVector origin_y_;
  JointVector modes_q_;
  // The modes kept (real ones and one of each conjugate pair): λ, 1/λ (0 for λ = 0), β.
  int num_modes_ = 0;
  StateVectorC rates_, inverse_rates_, beta_;
  StateMatrix basis_;  // The real basis R (see ComputeModes).
  Eigen::EigenSolver<StateMatrix> eigen_;
  Eigen::PartialPivLU<StateMatrix> basis_lu_;
};

}  // namespace reflex::engine::plant
