#include "engine/plant/dynamic_plant.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "ik/errors.h"

namespace reflex::engine::plant {
namespace {

void CheckGainVector(const JointVector& v, int n, const char* name) {
  if (v.size() != 0 && v.size() != n) {
    throw InputError(std::string("DynamicPlantOptions: ") + name + " has " +
                     std::to_string(v.size()) + " entries; expected 0 (default) or " +
                     std::to_string(n) + ".");
  }
  if (v.size() != 0 && (!v.allFinite() || (v.array() < 0.0).any())) {
    throw InputError(std::string("DynamicPlantOptions: ") + name +
                     " must be finite and non-negative.");
  }
}

}  // namespace

DynamicPlant::DynamicPlant(const ik::ChainDescription& chain, const DynamicPlantOptions& options,
                           int num_states, double default_rate_tolerance_factor)
    : Plant(static_cast<int>(chain.joints.size()), options.num_step_samples),
      num_states_(num_states),
      options_(options),
      dynamics_(chain, options.gravity_B) {
  n_ = dynamics_.num_joints();
  if (num_states > kMaxStates) throw InputError("DynamicPlant: too many states.");
  if (!(options.servo_time_constant > 0.0) || !std::isfinite(options.servo_time_constant)) {
    throw InputError("DynamicPlantOptions: servo_time_constant must be finite and positive.");
  }
  if (!(options.friction_velocity_scale > 0.0) || !std::isfinite(options.friction_velocity_scale)) {
    throw InputError("DynamicPlantOptions: friction_velocity_scale must be finite and positive.");
  }
  if (!(options.rate_tolerance_factor >= 0.0) || !std::isfinite(options.rate_tolerance_factor)) {
    throw InputError(
        "DynamicPlantOptions: rate_tolerance_factor must be finite and positive (or 0 for the "
        "plant's default).");
  }
  if (options_.rate_tolerance_factor == 0.0) {
    options_.rate_tolerance_factor = default_rate_tolerance_factor;
  }
  CheckGainVector(options.kv, n_, "kv");
  CheckGainVector(options.kp, n_, "kp");
  if (options.nominal_q.size() != 0 &&
      (options.nominal_q.size() != n_ || !options.nominal_q.allFinite())) {
    throw InputError(
        "DynamicPlantOptions: nominal_q must be empty or have one finite entry per "
        "joint.");
  }
  const JointVector q_nominal =
      options.nominal_q.size() == n_ ? options.nominal_q : JointVector(JointVector::Zero(n_));
  JointMatrix M;
  dynamics_.MassMatrix(q_nominal, &M);
  mass_nominal_diag_ = M.diagonal();
  kv_ = options.kv.size() == n_ ? options.kv
                                : JointVector(mass_nominal_diag_ / options.servo_time_constant);
  kp_ = options.kp.size() == n_ ? options.kp : JointVector(JointVector::Zero(n_));
  effort_.resize(n_);
  damping_.resize(n_);
  friction_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const ik::JointDescription& j = chain.joints[i];
    effort_[i] = j.limits.effort > 0.0 ? j.limits.effort : std::numeric_limits<double>::infinity();
    damping_[i] = options.joint_losses ? j.damping : 0.0;
    friction_[i] = options.joint_losses ? j.friction : 0.0;
  }
  command_.setZero(n_);
  last_command_.setZero(n_);
  q_ref_start_.setZero(n_);
  y_.setZero(num_states);
}

DynamicPlant::~DynamicPlant() = default;

void DynamicPlant::CreateIntegrator() {
  OdeSystem* system = this;
  integrator_ = std::make_unique<CvodeIntegrator>(system, options_.cvode);
  InitialState(q_, qdot_, &y_);
  need_reinit_ = true;
}

PlantStatistics DynamicPlant::statistics() const {
  PlantStatistics s = banked_;
  s.steps += integrator_->num_steps();
  s.rhs_evaluations += integrator_->num_rhs_evaluations();
  s.jacobian_evaluations += integrator_->num_jacobian_evaluations();
  s.reinitializations = reinitializations_;
  s.continuations = continuations_;
  return s;
}

void DynamicPlant::Reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                         const Eigen::Ref<const Eigen::VectorXd>& qdot0) {
  CheckResetInput(q0, qdot0);
  q_ = q0;
  qdot_ = qdot0;
  time_ = 0.0;
  tick_start_ = 0.0;
  q_ref_start_ = q_;
  command_.setZero();
  last_command_.setZero(n_);
  // A fresh integrator: CVODE keeps its Newton matrix across CVodeReInit, so a reused one would
  // make a second run differ from the first in the last bits (runs must be reproducible).
  if (integrator_ != nullptr) {
    const PlantStatistics s = statistics();
    banked_ = s;
    OdeSystem* system = this;
    integrator_ = std::make_unique<CvodeIntegrator>(system, options_.cvode);
  }
  OnReset();
  InitialState(q_, qdot_, &y_);
  ActuatorTorque(0.0, y_.data(), &tau_);
  need_reinit_ = true;
  EndSamples(false);
}

void DynamicPlant::ReferencePosition(double t, JointVector* q_ref) const {
  *q_ref = q_ref_start_ + (t - tick_start_) * command_;
}

void DynamicPlant::FrictionTorque(const JointVector& v, JointVector* f) const {
  const double inv_scale = 1.0 / options_.friction_velocity_scale;
  *f = friction_.cwiseProduct((v * inv_scale).array().tanh().matrix());
}

bool DynamicPlant::BeginIntegration(double /*t0*/, const double* y0, double* u0) {
  for (int i = 0; i < num_states_; ++i) u0[i] = y0[i];
  return true;
}

void DynamicPlant::PhysicalState(double /*t*/, const double* u, double* y) const {
  for (int i = 0; i < num_states_; ++i) y[i] = u[i];
}

void DynamicPlant::AbsoluteTolerances(double scalar_atol, double* atol) const {
  for (int i = 0; i < num_states_; ++i) {
    atol[i] = (i / n_) % 2 == 0 ? scalar_atol : scalar_atol * options_.rate_tolerance_factor;
  }
}

void DynamicPlant::FrictionSlope(const JointVector& v, JointVector* slope) const {
  const double inv_scale = 1.0 / options_.friction_velocity_scale;
  const auto th = (v * inv_scale).array().tanh();
  *slope = (friction_.array() * inv_scale * (1.0 - th * th)).matrix();
}

void DynamicPlant::GravityStiffness(const JointVector& q, const JointVector& g,
                                    JointMatrix* G) const {
  const double sqrt_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  G->resize(n_, n_);
  JointVector q_pert = q, g_pert;
  for (int j = 0; j < n_; ++j) {
    const double inc = sqrt_eps * std::max(std::abs(q[j]), 1.0);
    q_pert[j] = q[j] + inc;
    dynamics_.GravityTorques(q_pert, &g_pert);
    G->col(j) = (g_pert - g) / (q_pert[j] - q[j]);
    q_pert[j] = q[j];
  }
}

void DynamicPlant::Clip(JointVector* tau) const {
  if (!options_.clip_to_effort_limits) return;
  *tau = tau->cwiseMax(-effort_).cwiseMin(effort_);
}

PlantStepStatus DynamicPlant::Step(const Eigen::Ref<const Eigen::VectorXd>& command_qdot,
                                   double dt) {
  PlantStepStatus status = CheckStepInput(command_qdot, dt);
  if (!status.ok()) return status;
  command_ = command_qdot;
  const bool changed = (command_.array() != last_command_.array()).any();
  const double t0 = time_;
  const double t_end = t0 + dt;
  tick_start_ = t0;
  auto fail = [&](PlantStepStatus::Code code, int flag, double t_reached) {
    status.code = code;
    status.cvode_flag = flag;
    status.time = t_reached;
    char text[160];
    if (code == PlantStepStatus::Code::kIntegratorFailure) {
      status.cvode_flag_name = CvodeIntegrator::FlagName(flag);
      std::snprintf(text, sizeof(text), "at t = %.9g s (tick [%.9g, %.9g] s)", t_reached, t0,
                    t_end);
      status.message = "Plant::Step: CVODE failed with " + status.cvode_flag_name + " " + text +
                       ". " + integrator_->LastMessage();
    } else {
      std::snprintf(text, sizeof(text), "at t = %.9g s (tick [%.9g, %.9g] s)", t_reached, t0,
                    t_end);
      status.message =
          std::string("Plant::Step: the integrated state became non-finite ") + text + ".";
    }
    need_reinit_ = true;
    EndSamples(false);
    return status;
  };
  if (!y_.allFinite()) return fail(PlantStepStatus::Code::kNonFiniteState, 0, t0);
  bool restart = need_reinit_ || (changed && options_.reinitialize_on_command_change);
  if (restart && !need_reinit_ && ContinueIntegration(t0, last_command_)) {
    restart = false;
    ++continuations_;
  }
  if (restart) {
    // CVodeReInit zeroes CVODE's counters: bank them first.
    banked_.steps += integrator_->num_steps();
    banked_.rhs_evaluations += integrator_->num_rhs_evaluations();
    banked_.jacobian_evaluations += integrator_->num_jacobian_evaluations();
    StateVector u0(num_states_);
    if (!BeginIntegration(t0, y_.data(), u0.data())) {
      return fail(PlantStepStatus::Code::kNonFiniteState, 0, t0);
    }
    const int flag = integrator_->Reinitialize(t0, u0.data());
    ++reinitializations_;
    if (flag < 0) return fail(PlantStepStatus::Code::kIntegratorFailure, flag, t0);
    need_reinit_ = false;
  }
  last_command_ = command_;

  BeginSamples(dt);
  RecordSample(0, q_, qdot_);
  const int samples = num_step_samples();
  const long steps_at_start = integrator_->num_steps();
  StateVector u_sample(num_states_), y_sample(num_states_);
  JointVector q_k(n_), v_k(n_);
  for (int k = 1; k <= samples; ++k) {
    const double tout = k == samples ? t_end : t0 + dt * k / samples;
    const long remaining = integrator_->max_steps() - (integrator_->num_steps() - steps_at_start);
    double t_reached = t0;
    const int flag = integrator_->Advance(tout, t_end, remaining, u_sample.data(), &t_reached);
    PhysicalState(t_reached, u_sample.data(), y_sample.data());
    if (flag < 0) {
      if (y_sample.allFinite()) {
        y_ = y_sample;
        JointState(y_.data(), &q_, &qdot_);
        q_ref_start_ += (t_reached - t0) * command_;
        time_ = t_reached;
      }
      return fail(PlantStepStatus::Code::kIntegratorFailure, flag, t_reached);
    }
    if (!y_sample.allFinite()) {
      return fail(PlantStepStatus::Code::kNonFiniteState, 0, t_reached);
    }
    JointState(y_sample.data(), &q_k, &v_k);
    RecordSample(k, q_k, v_k);
  }
  y_ = y_sample;
  JointState(y_.data(), &q_, &qdot_);
  time_ = t_end;
  ActuatorTorque(t_end, y_.data(), &tau_);
  q_ref_start_ += dt * command_;
  tick_start_ = t_end;
  EndSamples(true);
  status.time = time_;
  return status;
}

}  // namespace reflex::engine::plant
