#pragma once

/// @file
/// The rigid arm: state (q, q̇), M(q) q̈ + b(q, q̇) + D q̇ + F tanh(q̇ / v_s) = τ, with τ from a
/// joint velocity servo (see ServoMode) clipped at the effort limits, integrated with CVODE.
///
/// Servo-response predictor (option servo_response_predictor, on by default). At each restart
/// (t₀, q₀, q̇₀), with the new command, the velocity servo makes q̈ ≈ −A (q̇ − q̇_∞): A =
/// M(q₀)⁻¹ (K_v + D) for the decentralised PD, diag(K_v / N) for computed torque, 0 without
/// torque. With q̈₀ the true acceleration at t₀ and τ = t − t₀ the predictor is the solution of
/// that linear model (an exponential-Euler step),
///   q̂̇(t) = q̇₀ + τ φ₁(−Aτ) q̈₀,   q̂(t) = q₀ + q̇₀ τ + τ² φ₂(−Aτ) q̈₀,   q̂̈(t) = e^{−Aτ} q̈₀,
/// φ₁(z) = (e^z − 1)/z, φ₂(z) = (e^z − 1 − z)/z², evaluated in the eigenbasis of the symmetric
/// S = K^½ M⁻¹ K^½ = V Λ Vᵀ (K = K_v + D), A = K^-½ V Λ Vᵀ K^½, so per mode and with
/// series for small λτ. CVODE integrates the deviation u = (p, w) = (q − q̂, q̇ − q̂̇), which
/// starts at 0 with zero derivative:
///   ṗ = w,   ẇ = q̈(t, q̂ + p, q̂̇ + w) − q̂̈(t).
/// This is an exact change of variables for any A: the plant's trajectory is the same (test
/// ServoResponsePredictorIsAnExactChangeOfVariables); A only decides how much is left for CVODE
/// (the effect of M(q) changing, Coriolis terms and clipping). The absolute tolerances then act
/// on the deviation, i.e. directly on the error of q and q̇. Held commands continue with the
/// predictor of the last restart (still exact).
///
/// Continuation across command changes (option continue_across_command_changes, on by
/// default). At a boundary t₀ where the command changes, instead of restarting CVODE the
/// predictor is re-based: its new origin is the old predictor's own (q̂, q̂̇)(t₀), and its new
/// initial acceleration is the old q̂̈(t₀) plus the plant's exact jump Δq̈ = M(q)⁻¹ Δτ (Δτ the
/// change of the clipped servo torque at the state y(t₀) under the new and the old command:
/// nothing else in q̈ depends on the command), with the modes recomputed at q(t₀). Then u = y −
/// ŷ and u̇ are continuous at t₀, so CVODE's history of u stays valid and it keeps its order and
/// step size. It remains an exact change of variables (test
/// ContinuationAcrossCommandChangesIsAnExactChangeOfVariables). Postcondition that keeps the
/// tolerances meaningful: when rtol·|u| exceeds a tenth of atol (|p| > 1e-3 rad or |w| > 3e-2
/// rad/s with the defaults) the plant restarts instead.
///
/// Jacobian (for CVODE's Newton iteration; equal for u and y since the predictor depends on t
/// only): ∂q̇/∂q̇ = 1, ∂q̈/∂q ≈ M⁻¹ ∂(τ − g)/∂q, ∂q̈/∂q̇ ≈ M⁻¹ ∂(τ − D q̇ − f(q̇))/∂q̇, with the
/// Coriolis and ∂M/∂q terms dropped (they are O(|q̇|) against K_v); for a clipped joint τ is
/// constant and the gravity stiffness ∂g/∂q (by forward differences of g, n gravity sweeps)
/// enters.
///
/// Measured costs (steps per tick, what was tried and not kept): docs/design/plants.md.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "engine/plant/dynamic_plant.h"

namespace reflex::engine::plant {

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
  bool HasJacobian() const override { return true; }
  bool Jacobian(double t, const double* y, const double* fy, double* J) override;
  void InitialState(const JointVector& q0, const JointVector& qdot0, StateVector* y) const override;
  void JointState(const double* y, JointVector* q, JointVector* qdot) const override;
  void ActuatorTorque(double t, const double* y, JointVector* tau) override;
  bool BeginIntegration(double t0, const double* y0, double* u0) override;
  void PhysicalState(double t, const double* u, double* y) const override;
  bool ContinueIntegration(double t0, const JointVector& previous_command) override;

 private:
  // ServoTorque given b(q, q̇), g(q) and M(q) (only those the servo mode uses are read).
  void ServoTorqueFromTerms(double t, const JointVector& q, const JointVector& v,
                            const JointVector& b, const JointVector& g, const JointMatrix& M,
                            bool clip, JointVector* tau) const;
  // q̈ at (t, q, q̇) with the current command; false if M is not positive definite or q̈ is not
  // finite.
  bool Acceleration(double t, const JointVector& q, const JointVector& v, JointVector* a);
  // The servo-response predictor at time t (see the file comment): q̂, q̂̇ and q̂̈ (skipped if
  // a_hat is null).
  void Predictor(double t, JointVector* q_hat, JointVector* v_hat, JointVector* a_hat) const;
  // (q, q̇) from the integration variables u.
  void ToPhysical(double t, const double* u, JointVector* q, JointVector* v) const;
  // Sets modes_, modes_inverse_ and rates_ for the pose q; false if that fails.
  bool ComputeServoModes(const JointVector& q);

  JointMatrix M_;
  Eigen::LLT<JointMatrix> llt_;
  // The change of variables of the current integration: active, its origin (t_0, q_0, q̇_0), the
  // servo modes A = T diag(λ) T⁻¹ and α = T⁻¹ q̈(t_0).
  bool predictor_active_ = false;
  double origin_t_ = 0.0;
  JointVector origin_q_, origin_v_, alpha_, rates_;
  JointMatrix modes_, modes_inverse_;
  Eigen::SelfAdjointEigenSolver<JointMatrix> eigen_;
};

}  // namespace reflex::engine::plant
