#include "engine/plant/series_elastic_plant.h"

#include <cmath>
#include <string>

#include "ik/errors.h"

namespace reflex::engine::plant {
namespace {

void CheckPositive(const JointVector& v, int n, const char* name, bool allow_zero) {
  if (v.size() != n) {
    throw InputError(std::string("SeriesElasticOptions: ") + name + " has " +
                     std::to_string(v.size()) + " entries; expected 0 (default) or " +
                     std::to_string(n) + ".");
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0 || (!allow_zero && v[i] == 0.0)) {
      throw InputError(std::string("SeriesElasticOptions: ") + name + "[" + std::to_string(i) +
                       "] = " + std::to_string(v[i]) + " must be finite and " +
                       (allow_zero ? "non-negative." : "positive."));
    }
  }
}

}  // namespace

SeriesElasticPlant::SeriesElasticPlant(const ik::ChainDescription& chain,
                                       const DynamicPlantOptions& options,
                                       const SeriesElasticOptions& sea)
    : DynamicPlant(chain, options, 4 * static_cast<int>(chain.joints.size()), 100.0) {
  if (options.servo == ServoMode::kComputedTorque) {
    throw InputError(
        "SeriesElasticPlant: ServoMode::kComputedTorque is not supported; use "
        "kGravityCompensatedPd or kZeroTorque.");
  }
  if (!std::isfinite(sea.spring_damping_ratio) || sea.spring_damping_ratio < 0.0) {
    throw InputError("SeriesElasticOptions: spring_damping_ratio must be finite and >= 0.");
  }
  K_.resize(n_);
  B_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const bool large = chain.joints[i].limits.effort >= 30.0;
    K_[i] = large ? 3000.0 : 1000.0;
    B_[i] = large ? 0.3 : 0.1;
  }
  if (sea.stiffness.size() != 0) {
    CheckPositive(sea.stiffness, n_, "stiffness", false);
    K_ = sea.stiffness;
  }
  if (sea.motor_inertia.size() != 0) {
    CheckPositive(sea.motor_inertia, n_, "motor_inertia", false);
    B_ = sea.motor_inertia;
  }
  if (sea.spring_damping.size() != 0) {
    CheckPositive(sea.spring_damping, n_, "spring_damping", true);
    Ds_ = sea.spring_damping;
  } else {
    Ds_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      Ds_[i] = 2.0 * sea.spring_damping_ratio * std::sqrt(K_[i] * mass_nominal_diag_[i]);
    }
  }
  if (options.kv.size() == 0) {
    kv_ = (B_ + mass_nominal_diag_) / options.servo_time_constant;
  }
  M_.setZero(n_, n_);
  llt_.compute(JointMatrix::Identity(n_, n_));
  CreateIntegrator();
}

void SeriesElasticPlant::InitialState(const JointVector& q0, const JointVector& qdot0,
                                      StateVector* y) const {
  // The spring preloaded with what the link needs at (q0, q̇0) quasi-statically.
  JointVector g, f;
  dynamics_.GravityTorques(q0, &g);
  FrictionTorque(qdot0, &f);
  const JointVector tau_s = g + damping_.cwiseProduct(qdot0) + f;
  y->resize(4 * n_);
  y->segment(0, n_) = q0;
  y->segment(n_, n_) = qdot0;
  y->segment(2 * n_, n_) = q0 + tau_s.cwiseQuotient(K_);
  y->segment(3 * n_, n_) = qdot0;
}

void SeriesElasticPlant::JointState(const double* y, JointVector* q, JointVector* qdot) const {
  *q = Eigen::Map<const Eigen::VectorXd>(y, n_);
  *qdot = Eigen::Map<const Eigen::VectorXd>(y + n_, n_);
}

void SeriesElasticPlant::MotorTorque(double t, const double* y, JointVector* tau_m) {
  JointVector g;
  if (options_.servo != ServoMode::kZeroTorque) {
    dynamics_.GravityTorques(Eigen::Map<const Eigen::VectorXd>(y, n_), &g);
  }
  MotorTorqueFromGravity(t, y, g, true, tau_m);
}

void SeriesElasticPlant::MotorTorqueFromGravity(double t, const double* y, const JointVector& g,
                                                bool clip, JointVector* tau_m) const {
  if (options_.servo == ServoMode::kZeroTorque) {
    tau_m->setZero(n_);
    return;
  }
  const Eigen::Map<const Eigen::VectorXd> q(y, n_);
  const Eigen::Map<const Eigen::VectorXd> theta_dot(y + 3 * n_, n_);
  *tau_m = g + kv_.cwiseProduct(command_ - theta_dot);
  if ((kp_.array() != 0.0).any()) {
    JointVector q_ref;
    ReferencePosition(t, &q_ref);
    *tau_m += kp_.cwiseProduct(q_ref - q);
  }
  if (options_.feedforward_losses) {
    JointVector f;
    FrictionTorque(command_, &f);
    *tau_m += damping_.cwiseProduct(command_) + f;
  }
  if (clip) Clip(tau_m);
}

void SeriesElasticPlant::ActuatorTorque(double t, const double* y, JointVector* tau) {
  MotorTorque(t, y, tau);
}

bool SeriesElasticPlant::Rhs(double t, const double* y, double* ydot) {
  const Eigen::Map<const Eigen::VectorXd> y_map(y, 4 * n_);
  if (!y_map.allFinite()) return false;
  JointVector q, v, tau_m, b, g, f;
  JointState(y, &q, &v);
  const Eigen::Map<const Eigen::VectorXd> theta(y + 2 * n_, n_);
  const Eigen::Map<const Eigen::VectorXd> theta_dot(y + 3 * n_, n_);
  const JointVector tau_s = K_.cwiseProduct(theta - q) + Ds_.cwiseProduct(theta_dot - v);
  dynamics_.BiasGravityAndMassMatrix(q, v, &b, &g, &M_);
  MotorTorqueFromGravity(t, y, g, true, &tau_m);
  FrictionTorque(v, &f);
  JointVector a = tau_s - b - damping_.cwiseProduct(v) - f;
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) return false;
  llt_.solveInPlace(a);
  Eigen::Map<Eigen::VectorXd> ydot_map(ydot, 4 * n_);
  ydot_map.segment(0, n_) = v;
  ydot_map.segment(n_, n_) = a;
  ydot_map.segment(2 * n_, n_) = theta_dot;
  ydot_map.segment(3 * n_, n_) = (tau_m - tau_s).cwiseQuotient(B_);
  return ydot_map.allFinite();
}

bool SeriesElasticPlant::Jacobian(double t, const double* y, const double* /*fy*/, double* J) {
  const Eigen::Map<const Eigen::VectorXd> y_map(y, 4 * n_);
  if (!y_map.allFinite()) return false;
  JointVector q, v;
  JointState(y, &q, &v);
  dynamics_.MassMatrix(q, &M_);
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) return false;
  JointVector g, slope;
  JointMatrix G;
  dynamics_.GravityTorques(q, &g);
  GravityStiffness(q, g, &G);
  FrictionSlope(v, &slope);
  // The unclipped motor torque, to know which joints are clipped (their τ_m is constant).
  JointVector tau_m;
  MotorTorqueFromGravity(t, y, g, false, &tau_m);
  // Link: q̈ ≈ M⁻¹ (K (θ − q) + D_s (θ̇ − q̇) − g(q) − D q̇ − f(q̇)) (Coriolis and ∂M/∂q terms
  // dropped). Motor: θ̈ = (τ_m − τ_s) / B.
  JointMatrix Aq = -G;
  Aq.diagonal() -= K_;
  JointMatrix Av = JointMatrix::Zero(n_, n_);
  Av.diagonal() = -(Ds_ + damping_ + slope);
  JointMatrix At = K_.asDiagonal();
  JointMatrix Atd = Ds_.asDiagonal();
  llt_.solveInPlace(Aq);
  llt_.solveInPlace(Av);
  llt_.solveInPlace(At);
  llt_.solveInPlace(Atd);
  const int N = 4 * n_;
  Eigen::Map<Eigen::MatrixXd> jac(J, N, N);
  jac.setZero();
  jac.block(0, n_, n_, n_).setIdentity();
  jac.block(n_, 0, n_, n_) = Aq;
  jac.block(n_, n_, n_, n_) = Av;
  jac.block(n_, 2 * n_, n_, n_) = At;
  jac.block(n_, 3 * n_, n_, n_) = Atd;
  jac.block(2 * n_, 3 * n_, n_, n_).setIdentity();
  const bool actuated = options_.servo != ServoMode::kZeroTorque;
  for (int i = 0; i < n_; ++i) {
    const double inv_b = 1.0 / B_[i];
    const bool servo = actuated && !IsClipped(tau_m, i);
    for (int j = 0; j < n_; ++j) jac(3 * n_ + i, j) = servo ? inv_b * G(i, j) : 0.0;
    jac(3 * n_ + i, i) += inv_b * (K_[i] - (servo ? kp_[i] : 0.0));
    jac(3 * n_ + i, n_ + i) = inv_b * Ds_[i];
    jac(3 * n_ + i, 2 * n_ + i) = -inv_b * K_[i];
    jac(3 * n_ + i, 3 * n_ + i) = -inv_b * (Ds_[i] + (servo ? kv_[i] : 0.0));
  }
  return jac.allFinite();
}

}  // namespace reflex::engine::plant
