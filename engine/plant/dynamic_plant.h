#pragma once

/// @file
/// The common part of the CVODE-integrated plants (RigidPlant, SeriesElasticPlant): options,
/// servo gains, the tick loop with sub-step sampling, and error reporting.
///
/// Tick boundaries. The velocity command is held constant over a tick, so a command change is a
/// discontinuity of the right-hand side at the tick boundary. Every tick sets CVODE's stop time
/// to the tick end (CVodeSetStopTime + CV_NORMAL), so no internal step ever straddles a
/// boundary. If the command changed (bitwise) since the last tick, the plant either continues
/// (ContinueIntegration: RigidPlant with its predictor, option continue_across_command_changes)
/// or restarts CVODE with CVodeReInit at the boundary (BDF restarts at order 1 with a small
/// first step). A plain continuation would be wrong-footed: CVODE's Nordsieck history would
/// extrapolate the solution's derivatives across the jump of ẏ, so the error test rejects steps
/// until the history is flushed, and its error estimate is unreliable at the kink (option
/// reinitialize_on_command_change = false does that; measured not cheaper and 10–100 times less
/// accurate). RigidPlant's continuation instead re-bases its predictor so that the integrated
/// deviation u and its derivative u̇ stay continuous through the jump (rigid_plant.h), which is
/// what BDF's history needs; CVODE keeps its order and step size. If the command did not change
/// (holding a pose, constant-velocity segments), the integration just continues.
///
/// Cost of a restart. After each command change the servo modes (time constants from 5 ms for
/// the shoulder down to ≈ 0.7 ms for the light wrist, whose URDF damping dominates its inertia)
/// relax to the new command. Resolving that transient from order 1 and a small step is what
/// made a tick with a changing command cost 50–100 internal steps at rtol 1e-8. What is done
/// about it (figures: Baxter's left arm, the benchmark's command; see README):
///  - RigidPlant integrates the deviation from a servo-response predictor, an exact change of
///    variables that removes the transient from what CVODE integrates (see rigid_plant.h): 3–5
///    times fewer internal steps at equal accuracy; and it continues through command changes
///    instead of restarting (7.3 instead of 9.1 internal steps per tick on the benchmark's
///    command, at equal or better accuracy). Neither is done for the series-elastic plant (its
///    spring modes would need the exponential of the full 28-state linearisation).
///  - CVODE's Newton systems are solved with the angle states eliminated (q = b_q + γ q̇ from
///    the rows q̇ = v; CvodeOptions::structured_linear_solver): a 7 × 7 LU for the rigid arm and
///    14 × 14 for the series-elastic one instead of SUNDIALS' dense 14 × 14 and 28 × 28
///    (measured: the series-elastic step 2 times faster).
///  - Both plants give CVODE an analytic Jacobian (the 14 or 28 right-hand sides of a
///    difference quotient cost about as much as 10 internal steps).
///  - Tolerances: rtol 1e-6 and absolute 1e-8 rad on angles; on rates 3e-7 rad/s for the rigid
///    plant, 1e-6 rad/s for the series-elastic one (rate_tolerance_factor 30 and 100 s⁻¹). Why:
///    a local velocity error e is damped by the servo modes, the slowest of which (Baxter's s0,
///    λ ≈ 87 s⁻¹) lets it move the joint by e/λ ≈ e · 11.5 ms, 1.15 atol at 100 s⁻¹ and 0.35
///    atol at 30 s⁻¹. 100 s⁻¹ is enough when CVODE restarts at every command change (the
///    series-elastic plant: q within 8.1e-8 rad of the reference below; 30 s⁻¹ costs it 19 %
///    more steps for no gain in q); the rigid plant's continuation has a less reliable error
///    estimate right after each re-based boundary, and at 100 s⁻¹ its velocity errors added up
///    to 3.1e-6 rad over the 1 s tracking sequence, above the test's bound: hence 30 s⁻¹. What the
///    angle error means: 1e-6 rad per joint moves a point at Baxter's ≈ 1 m reach by ≤ 7 µm over
///    the 7 joints, 1/4000 of the default security distance d_s = 0.03 m and far below the
///    controller's 1e-4 m drift budget and any joint-limit margin. Against a tight reference
///    over 1 s of closed-loop-like commands replayed open loop (no feedback corrects the
///    errors): q within 1.9e-7 rad, q̇ within 1.6e-6 rad/s (rigid), 8.1e-8 rad and 4.6e-6 rad/s
///    (series-elastic); the test DefaultTolerancesStayWithinTheDocumentedBoundOfATightReference
///    asserts 1e-6 rad and 3e-5 rad/s. The old defaults (rtol 1e-8, atol 1e-10) were 100 times
///    more accurate than any use of the plant needs, at 5–10 times the cost.
///  - The first step after a restart is cvode.initial_step = 0.1 ms (2 % of the servo time
///    constant) instead of CVODE's estimate, which costs extra right-hand sides per restart.
///  - Not kept: a lower BDF order limit (2 or 3: as many or more steps); a larger
///    CVodeSetDeltaGammaMaxLSetup (2 instead of 0.3: fewer LU factorisations, 5 % more steps,
///    5–8 % faster, within the noise of a shared machine); a larger first step (0.2–1 ms: a step
///    or two fewer, but up to 1.7e-6 rad error on the tracking sequence); sampling the dense
///    output with CVodeGetDky instead of CVode calls (no measurable gain).
///  - The right-hand sides compute b(q, q̇), g(q) and M(q) with one set of joint rotations.
///
/// Sub-step sampling: a tick is split into num_step_samples equal intervals; CVode is called
/// with tout at each interval end, which in CV_NORMAL mode costs no extra internal steps (CVODE
/// steps past tout up to the stop time and interpolates its dense output there). The samples
/// feed Plant::SampleWithinLastStep.
///
/// The per-tick limit of internal steps is cvode.max_steps, summed over the tick's CVode calls.

#include <cmath>
#include <memory>

#include <Eigen/Core>

#include "engine/plant/cvode_integrator.h"
#include "engine/plant/plant.h"
#include "engine/plant/rigid_body_dynamics.h"
#include "ik/chain_description.h"

namespace reflex::engine {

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
  /// RigidPlant: integrate the deviation from the servo-response predictor (see rigid_plant.h).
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

}  // namespace reflex::engine
