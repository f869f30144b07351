#pragma once

/// @file
/// The common part of the CVODE-integrated plants (RigidPlant, SeriesElasticPlant): options,
/// servo gains, the tick loop with sub-step sampling, and error reporting. Units: SI (rad, rad/s,
/// N·m, s); joint vectors are ordered as the chain's joints (ik::ChainDescription).
///
/// Contract of Step(command, dt):
///  - Pre: Reset was called. A wrong size, a non-finite command or a dt that is not finite and
///    positive is reported as PlantStepStatus::Code::kInvalidInput (nothing is stepped).
///  - The command is held constant over [t, t + dt]. CVODE's stop time is the tick end, so no
///    internal step straddles a tick boundary. At a boundary where the command changed (bitwise)
///    the plant either continues (ContinueIntegration: RigidPlant's re-based predictor, option
///    continue_across_command_changes) or restarts CVODE with CVodeReInit (BDF from order 1, first
///    step cvode.initial_step). An unchanged command continues the integration.
///  - Post on success: the state at t + dt, and num_step_samples samples of (q, q̇) inside the
///    step for Plant::SampleWithinLastStep (CVode called at each sample time in CV_NORMAL mode:
///    no extra internal steps). At most cvode.max_steps internal steps per tick, summed over
///    the tick's CVode calls; a failure (too many steps, non-finite state, CVODE error) is
///    returned as a PlantStepStatus, never thrown.
///
/// Accuracy: rtol 1e-6; absolute tolerance 1e-8 rad on angles and, on rates, that times
/// rate_tolerance_factor (30 s⁻¹ rigid, 100 s⁻¹ series-elastic). Over 1 s of closed-loop-like
/// commands replayed open loop, q stays within 1e-6 rad and q̇ within 3e-5 rad/s of a
/// tight-tolerance reference (asserted by DefaultTolerancesStayWithinTheDocumentedBoundOfATight-
/// Reference). Why these values, the alternatives that were measured and not kept, and the cost
/// of the restarts: docs/design/plants.md.

#include <cmath>
#include <memory>

#include <Eigen/Core>

#include "engine/plant/cvode_integrator.h"
#include "engine/plant/plant.h"
#include "engine/plant/rigid_body_dynamics.h"
#include "ik/chain_description.h"

namespace reflex::engine::plant {

/// What the joint servo does.
enum class ServoMode {
  /// Decentralised velocity PD with gravity compensation:
  ///   τ = g(q) + τ_ff + K_v (q̇_cmd − q̇) + K_p (q_ref − q),
  /// with τ_ff = D q̇_cmd + F tanh(q̇_cmd / v_s) (URDF damping and friction fed forward on the
  /// command, so the steady-state velocity equals the command) when feedforward_losses, and
  /// q_ref(t) the integral of the command from the pose at Reset.
  kGravityCompensatedPd,
  /// Full computed torque (rigid plant only): τ = b(q, q̇) + D q̇ + F tanh(q̇ / v_s) + M(q) u,
  /// u = N⁻¹ (K_v (q̇_cmd − q̇) + K_p (q_ref − q)) with N = diag M(q_nominal). With the default
  /// gains u = (q̇_cmd − q̇)/τ_servo: every joint is an exact first-order lag (until clipping).
  kComputedTorque,
  /// No actuation, τ = 0 (passive arm; with joint_losses = false the system is conservative).
  kZeroTorque,
};

/// Options shared by the dynamic plants.
struct DynamicPlantOptions {
  ServoMode servo = ServoMode::kGravityCompensatedPd;
  /// τ_servo, s: the velocity loop's design time constant. Default gains
  /// K_v,i = M_ii(q_nominal) / τ_servo: with the damping fed forward, joint i alone (the others
  /// held) obeys M_ii v̇ = −(K_v,i + d_i)(v − v_cmd), time constant M_ii / (K_v,i + d_i),
  /// i.e. τ_servo / (1 + d_i τ_servo / M_ii).
  double servo_time_constant = 0.005;
  /// The pose whose mass-matrix diagonal sets the default gains; empty: all zeros.
  JointVector nominal_q;
  /// Velocity gains, N·m·s/rad; empty: the default above.
  JointVector kv;
  /// Position gains on the integrated command, N·m/rad; empty: zero (a pure velocity servo).
  JointVector kp;
  /// Apply the URDF viscous damping D and (smoothed) Coulomb friction F in the dynamics.
  bool joint_losses = true;
  /// Feed the losses forward on the command (kGravityCompensatedPd; see ServoMode).
  bool feedforward_losses = true;
  /// v_s, rad/s: Coulomb friction is F tanh(q̇ / v_s), a smooth stand-in for F sign(q̇).
  double friction_velocity_scale = 1e-3;
  /// Clip the actuator torque at ±effort (URDF <limit effort>; effort ≤ 0 means no limit).
  bool clip_to_effort_limits = true;
  /// Gravity in the base frame, m/s².
  Eigen::Vector3d gravity_B = kDefaultGravity_B;
  /// Integrator settings; defaults rtol 1e-6, atol 1e-8 (see the file comment), 5000 steps
  /// per tick, analytic Jacobian, first step 0.1 ms after each restart.
  /// cvode.absolute_tolerance applies to the angle states (q, θ), rad.
  CvodeOptions cvode;
  /// 1/s: the absolute tolerance of the rate states (q̇, θ̇) is
  /// cvode.absolute_tolerance · rate_tolerance_factor, rad/s. 0: the plant's default, 30 s⁻¹
  /// for RigidPlant (which continues through command changes), 100 s⁻¹ for SeriesElasticPlant
  /// (which restarts at each; see the file comment).
  double rate_tolerance_factor = 0.0;
  /// Samples per step recorded for SampleWithinLastStep (1…kMaxStepSamples).
  int num_step_samples = 20;
  /// See the file comment.
  bool reinitialize_on_command_change = true;
  /// Integrate the deviation from the servo-response predictor (see rigid_plant.h and
  /// series_elastic_plant.h).
  bool servo_response_predictor = true;
  /// RigidPlant with the predictor: at a command change, re-base the predictor so that it
  /// absorbs the jump of the acceleration and continue the integration instead of restarting
  /// CVODE (see rigid_plant.h, "Continuation across command changes"). False: restart.
  bool continue_across_command_changes = true;
};

/// Integrator statistics, cumulative since construction.
struct PlantStatistics {
  long steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
  long reinitializations = 0;
  long continuations = 0;  ///< Command changes integrated through without a restart.
};

/// Base of the CVODE plants. The state vector y is laid out by the subclass.
class DynamicPlant : public Plant, protected OdeSystem {
 public:
  ~DynamicPlant() override;

  int num_joints() const override { return n_; }
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
             const Eigen::Ref<const Eigen::VectorXd>& qdot0) override;
  PlantStepStatus Step(const Eigen::Ref<const Eigen::VectorXd>& command_qdot, double dt) override;

  const RigidBodyDynamics& dynamics() const { return dynamics_; }
  const DynamicPlantOptions& options() const { return options_; }
  /// The velocity gains K_v in use, N·m·s/rad.
  const JointVector& kv() const { return kv_; }
  const JointVector& kp() const { return kp_; }
  /// Effort limits in use (+∞ where none), N·m.
  const JointVector& effort_limits() const { return effort_; }
  const JointVector& damping() const { return damping_; }
  const JointVector& friction() const { return friction_; }
  PlantStatistics statistics() const;

 protected:
  static constexpr int kMaxStates = 4 * kMaxJoints;
  using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;

  /// @throws std::exception (reflex::ModelError, reflex::InputError) if the chain or an option
  /// is unusable.
  /// @param default_rate_tolerance_factor Used when options.rate_tolerance_factor is 0.
  DynamicPlant(const ik::ChainDescription& chain, const DynamicPlantOptions& options,
               int num_states, double default_rate_tolerance_factor);

  /// Must be called at the end of the subclass constructor (needs the virtual size()).
  void CreateIntegrator();

  /// Called by Reset before the first step of a new run (a plant that caches data between
  /// restarts drops it here, so that every run is reproducible).
  virtual void OnReset() {}
  /// The full state for joint state (q0, q̇0) at rest-equilibrium of the internal states.
  virtual void InitialState(const JointVector& q0, const JointVector& qdot0,
                            StateVector* y) const = 0;
  /// Extracts (q, q̇) from a state.
  virtual void JointState(const double* y, JointVector* q, JointVector* qdot) const = 0;
  /// The actuator torque at (t, y) with the current command (for tau()).
  virtual void ActuatorTorque(double t, const double* y, JointVector* tau) = 0;

  /// The integration variables u that CVODE integrates (Rhs and Jacobian take u). Called at
  /// every (re)initialisation, at time t0 with the physical state y0 and the tick's command;
  /// writes u0. The default is u = y.
  /// @returns false if the change of variables cannot be set up (non-finite values).
  virtual bool BeginIntegration(double t0, const double* y0, double* u0);
  /// The physical state y at time t from the integration variables u (default: y = u).
  virtual void PhysicalState(double t, const double* u, double* y) const;
  /// Called at a tick boundary t0 where the command changed from previous_command to command_
  /// (the physical state y_ is continuous there), instead of a restart: a plant whose
  /// integration variables can be kept valid across the jump (RigidPlant's predictor) updates
  /// its change of variables and returns true, and CVODE continues with its history. The
  /// default returns false: restart.
  virtual bool ContinueIntegration(double /*t0*/, const JointVector& /*previous_command*/) {
    return false;
  }

  int size() const override { return num_states_; }
  /// Angle states (even blocks of n: q, θ) get cvode.absolute_tolerance, rate states (odd
  /// blocks: q̇, θ̇) that times rate_tolerance_factor.
  void AbsoluteTolerances(double scalar_atol, double* atol) const override;
  /// Angle states (even blocks: q, θ) have the next block's rates as their derivatives.
  int RateStateOf(int i) const override { return (i / n_) % 2 == 0 ? i + n_ : -1; }

  /// The reference position q_ref(t) = q_ref at tick start + q̇_cmd (t − tick start).
  void ReferencePosition(double t, JointVector* q_ref) const;
  /// Friction torque F tanh(v / v_s) per joint (zero if joint_losses is off).
  void FrictionTorque(const JointVector& v, JointVector* f) const;
  /// Clips at the effort limits if enabled.
  void Clip(JointVector* tau) const;
  /// Whether Clip changes entry i of an unclipped torque.
  bool IsClipped(const JointVector& tau, int i) const {
    return options_.clip_to_effort_limits && std::abs(tau[i]) > effort_[i];
  }
  /// ∂/∂v of FrictionTorque, per joint: F / v_s · (1 − tanh²(v / v_s)).
  void FrictionSlope(const JointVector& v, JointVector* slope) const;
  /// G = ∂g/∂q (gravity-torque stiffness) by forward differences of GravityTorques, given
  /// g = g(q): n gravity sweeps.
  void GravityStiffness(const JointVector& q, const JointVector& g, JointMatrix* G) const;

  int n_ = 0;
  int num_states_ = 0;
  DynamicPlantOptions options_;
  RigidBodyDynamics dynamics_;
  JointVector kv_, kp_, effort_, damping_, friction_, mass_nominal_diag_;
  JointVector command_;      // Held over the current tick.
  JointVector q_ref_start_;  // q_ref at the start of the current tick.
  double tick_start_ = 0.0;
  StateVector y_;

 private:
  std::unique_ptr<CvodeIntegrator> integrator_;
  JointVector last_command_;
  bool need_reinit_ = true;
  long reinitializations_ = 0;
  long continuations_ = 0;
  PlantStatistics banked_;  // Counters of CVODE runs before the last CVodeReInit.
};

}  // namespace reflex::engine::plant
