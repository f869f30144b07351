#pragma once

/// @file
/// The simulated plant the IK loop is closed on: the controller sends a joint-velocity command
/// once per tick, the plant advances its state over the tick with that command held constant
/// and reports the joint angles and velocities it reached.
///
/// Implementations: KinematicPlant (q advances by exactly q̇·T; the paper's idealised setting),
/// RigidPlant (rigid-body arm with joint velocity servos, integrated with CVODE) and
/// SeriesElasticPlant (motor, spring and link per joint, integrated with CVODE).
///
/// Step() never throws and never crashes on bad numbers: a wrong size, a non-finite command or
/// time step, a non-finite state or an integrator failure gives a PlantStepStatus that says what
/// happened and when.

#include <array>
#include <string>

#include <Eigen/Core>

#include "ik/kinematic_chain.h"

namespace reflex::engine::plant {

using ik::JointVector;

/// The outcome of Plant::Step.
struct PlantStepStatus {
  enum class Code {
    kOk,                 ///< The state was advanced to the end of the tick.
    kInvalidInput,       ///< Wrong size, non-finite command, dt not finite and > 0; not stepped.
    kNonFiniteState,     ///< The integrated state became NaN or infinite.
    kIntegratorFailure,  ///< CVODE returned an error flag (see cvode_flag_name).
  };
  Code code = Code::kOk;
  /// CVODE's return flag (0 unless kIntegratorFailure) and its name, e.g. "CV_TOO_MUCH_WORK".
  int cvode_flag = 0;
  std::string cvode_flag_name;
  /// Simulation time, s, at which the step ended (the tick end on success, else where the state
  /// was left).
  double time = 0.0;
  /// Empty on success; otherwise a sentence with the flag name, the time and the cause.
  std::string message;

  bool ok() const { return code == Code::kOk; }
};

/// The largest number of samples a plant records inside one step.
inline constexpr int kMaxStepSamples = 64;

/// A simulated arm driven by joint-velocity commands.
class Plant {
 public:
  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  virtual int num_joints() const = 0;

  /// Puts the plant in state (q0, q̇0) at time 0; internal states (motor angles
  /// of a series-elastic plant) are put at the equilibrium that goes with it.
  /// @throws std::exception (reflex::InputError) if a size is wrong or a value is non-finite.
  virtual void Reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                     const Eigen::Ref<const Eigen::VectorXd>& qdot0) = 0;

  /// Advances the plant by dt seconds with the velocity command held constant over the step.
  /// Does not allocate on success. On failure the state is left where the integrator stopped
  /// (if that is finite; else it is unchanged) and the next Step starts from there.
  virtual PlantStepStatus Step(const Eigen::Ref<const Eigen::VectorXd>& command_qdot,
                               double dt) = 0;

  /// The joint angles, rad, velocities, rad/s, and the last applied joint torques, N·m (the
  /// actuator torque at the end of the last step: servo output after effort clipping; zero for
  /// the kinematic plant).
  const JointVector& q() const { return q_; }
  const JointVector& qdot() const { return qdot_; }
  const JointVector& tau() const { return tau_; }
  /// Simulation time, s.
  double time() const { return time_; }

  /// The state at fraction s ∈ [0, 1] of the last successful step (s = 0 its start, s = 1 its
  /// end), for safety checks between ticks. The plant records the integrator's solution at
  /// num_step_samples() + 1 equally spaced times (CVODE's dense output, CVodeGetDky-backed
  /// interpolation in CV_NORMAL mode, at no extra integration steps) and interpolates between
  /// them with cubic Hermite polynomials on (q, q̇), so the error is O((dt/samples)⁴).
  /// @returns false (and leaves the outputs unchanged) if there is no last step or s is not in
  /// [0, 1].
  bool SampleWithinLastStep(double s, JointVector* q, JointVector* qdot = nullptr) const;

  /// The number of sub-intervals recorded per step.
  int num_step_samples() const { return num_samples_; }

 protected:
  /// @throws std::exception (reflex::InputError) if num_samples is not in [1, kMaxStepSamples].
  Plant(int num_joints, int num_samples);

  /// Starts the record of a step of length dt at the current state.
  void BeginSamples(double dt);
  /// Records sample k (0…num_samples) of the current step.
  void RecordSample(int k, const JointVector& q, const JointVector& qdot);
  /// Marks the record complete (SampleWithinLastStep works) or invalid.
  void EndSamples(bool valid) { samples_valid_ = valid; }

  /// Checks the arguments of Step; returns a non-OK status if they are unusable.
  PlantStepStatus CheckStepInput(const Eigen::Ref<const Eigen::VectorXd>& command_qdot,
                                 double dt) const;
  /// Checks the arguments of Reset. @throws std::exception (reflex::InputError) if unusable.
  void CheckResetInput(const Eigen::Ref<const Eigen::VectorXd>& q0,
                       const Eigen::Ref<const Eigen::VectorXd>& qdot0) const;

  JointVector q_, qdot_, tau_;
  double time_ = 0.0;

 private:
  int num_samples_ = 0;
  double sample_dt_ = 0.0;
  bool samples_valid_ = false;
  std::array<JointVector, kMaxStepSamples + 1> sample_q_, sample_qdot_;
};

}  // namespace reflex::engine::plant
