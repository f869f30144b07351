#include "engine/plant/series_elastic_plant.h"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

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
  if (!std::isfinite(sea.modes_refresh_angle) || sea.modes_refresh_angle < 0.0) {
    throw InputError("SeriesElasticOptions: modes_refresh_angle must be finite and >= 0.");
  }
  modes_refresh_angle_ = sea.modes_refresh_angle;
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

bool SeriesElasticPlant::PhysicalRhs(double t, const double* y, double* ydot) {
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

bool SeriesElasticPlant::PhysicalJacobian(double t, const double* y, double* J) {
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

bool SeriesElasticPlant::Rhs(double t, const double* u, double* udot) {
  if (!predictor_active_) return PhysicalRhs(t, u, udot);
  const int N = 4 * n_;
  StateVector y(N), ydot_hat(N);
  Predictor(t, y.data(), ydot_hat.data());
  y += Eigen::Map<const Eigen::VectorXd>(u, N);
  if (!PhysicalRhs(t, y.data(), udot)) return false;
  Eigen::Map<Eigen::VectorXd> udot_map(udot, N);
  udot_map -= ydot_hat;
  // The angle rows exactly: dq̂/dt = q̂̇ and dθ̂/dt = θ̂̇ hold for the model, so u̇_q = u_q̇.
  udot_map.segment(0, n_) = Eigen::Map<const Eigen::VectorXd>(u + n_, n_);
  udot_map.segment(2 * n_, n_) = Eigen::Map<const Eigen::VectorXd>(u + 3 * n_, n_);
  return udot_map.allFinite();
}

bool SeriesElasticPlant::Jacobian(double t, const double* u, const double* /*fu*/, double* J) {
  // ∂f/∂u = ∂f/∂y: the predictor depends on t only.
  if (!predictor_active_) return PhysicalJacobian(t, u, J);
  const int N = 4 * n_;
  StateVector y(N);
  PhysicalState(t, u, y.data());
  return PhysicalJacobian(t, y.data(), J);
}

void SeriesElasticPlant::PhysicalState(double t, const double* u, double* y) const {
  const int N = 4 * n_;
  if (!predictor_active_) {
    for (int i = 0; i < N; ++i) y[i] = u[i];
    return;
  }
  Predictor(t, y, nullptr);
  for (int i = 0; i < N; ++i) y[i] += u[i];
}

void SeriesElasticPlant::Predictor(double t, double* y_hat, double* ydot_hat) const {
  const double tau = t - origin_t_;
  const int N = 4 * n_;
  // Coefficients in the real basis R: ŷ − y₀ = R c_φ, dŷ/dt = R c_e.
  Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxStates, 2> c(N, 2);
  int column = 0;
  for (int k = 0; k < num_modes_; ++k) {
    const std::complex<double> lambda = rates_[k];
    const std::complex<double> z = lambda * tau;
    const std::complex<double> e = std::exp(z);
    // τ φ₁(λτ) = (e^{λτ} − 1)/λ, by series for small |λτ|.
    const std::complex<double> p1 =
        std::norm(z) < 1e-8 ? tau * (1.0 + z * (0.5 + z / 6.0)) : (e - 1.0) * inverse_rates_[k];
    const std::complex<double> xe = e * beta_[k], xp = p1 * beta_[k];
    c(column, 0) = xp.real();
    c(column, 1) = xe.real();
    ++column;
    if (lambda.imag() != 0.0) {
      c(column, 0) = xp.imag();
      c(column, 1) = xe.imag();
      ++column;
    }
  }
  Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxStates, 2> r(N, 2);
  r.noalias() = basis_ * c;
  Eigen::Map<Eigen::VectorXd>(y_hat, N) = origin_y_ + r.col(0);
  if (ydot_hat != nullptr) Eigen::Map<Eigen::VectorXd>(ydot_hat, N) = r.col(1);
}

bool SeriesElasticPlant::ComputeModes(double t, const double* y) {
  const int N = 4 * n_;
  StateMatrix A(N, N);
  if (!PhysicalJacobian(t, y, A.data())) return false;
  eigen_.compute(A, true);
  if (eigen_.info() != Eigen::Success) return false;
  const auto& lambda = eigen_.eigenvalues();
  const auto& V = eigen_.eigenvectors();
  if (!lambda.allFinite() || !V.allFinite()) return false;
  // A stable model only: a mode growing faster than 1/s would make ŷ run away over a held
  // command (a passive arm balanced upright).
  if ((lambda.real().array() > 1.0).any()) return false;
  // The real basis: a real mode's eigenvector; for each conjugate pair (one kept, Im λ > 0),
  // 2 Re v and −2 Im v, so that R (Re x, Im x) = 2 Re(v x), the pair's real contribution.
  basis_.resize(N, N);
  rates_.resize(N);
  inverse_rates_.resize(N);
  num_modes_ = 0;
  int column = 0;
  for (int k = 0; k < N; ++k) {
    if (lambda[k].imag() < 0.0) continue;
    if (lambda[k].imag() == 0.0) {
      basis_.col(column++) = V.col(k).real();
    } else {
      basis_.col(column++) = 2.0 * V.col(k).real();
      basis_.col(column++) = -2.0 * V.col(k).imag();
    }
    rates_[num_modes_] = lambda[k];
    inverse_rates_[num_modes_] = lambda[k] == 0.0 ? std::complex<double>(0.0) : 1.0 / lambda[k];
    ++num_modes_;
  }
  if (column != N) return false;  // Unpaired complex eigenvalues: not a real matrix's.
  basis_lu_.compute(basis_);
  if (!(std::abs(basis_lu_.determinant()) > 0.0)) return false;
  modes_q_ = Eigen::Map<const Eigen::VectorXd>(y, n_);
  return true;
}

bool SeriesElasticPlant::BeginIntegration(double t0, const double* y0, double* u0) {
  predictor_active_ = false;
  const int N = 4 * n_;
  for (int i = 0; i < N; ++i) u0[i] = y0[i];
  if (!options_.servo_response_predictor) return true;
  StateVector f0(N);
  // A failure here is left to CVODE's first right-hand side, which reports it by name.
  if (!PhysicalRhs(t0, y0, f0.data())) return true;
  // The modes change with M(q) and g(q): recomputed when q has moved by more than
  // kModesRefreshAngle since they were (any A is exact; stale modes only leave more to CVODE).
  const Eigen::Map<const Eigen::VectorXd> q0(y0, n_);
  if (!have_modes_ || (q0 - modes_q_).cwiseAbs().maxCoeff() > modes_refresh_angle_) {
    have_modes_ = ComputeModes(t0, y0);
    if (!have_modes_) return true;
  }
  // f₀ = R b: each mode's β from its coordinates (b_k, or b_k + i b_k+1 for a pair).
  const StateVector b = basis_lu_.solve(f0);
  if (!b.allFinite()) return true;
  beta_.resize(num_modes_);
  for (int k = 0, column = 0; k < num_modes_; ++k) {
    if (rates_[k].imag() == 0.0) {
      beta_[k] = b[column++];
    } else {
      beta_[k] = std::complex<double>(b[column], b[column + 1]);
      column += 2;
    }
  }
  origin_t_ = t0;
  origin_y_ = Eigen::Map<const Eigen::VectorXd>(y0, N);
  predictor_active_ = true;
  for (int i = 0; i < N; ++i) u0[i] = 0.0;
  return true;
}

}  // namespace reflex::engine::plant
