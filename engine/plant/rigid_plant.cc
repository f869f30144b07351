#include "engine/plant/rigid_plant.h"

#include <cmath>

namespace reflex::engine::plant {

RigidPlant::RigidPlant(const ik::ChainDescription& chain, const DynamicPlantOptions& options)
    : DynamicPlant(chain, options, 2 * static_cast<int>(chain.joints.size()), 30.0) {
  M_.setZero(n_, n_);
  llt_.compute(JointMatrix::Identity(n_, n_));
  CreateIntegrator();
}

void RigidPlant::InitialState(const JointVector& q0, const JointVector& qdot0,
                              StateVector* y) const {
  y->resize(2 * n_);
  y->head(n_) = q0;
  y->segment(n_, n_) = qdot0;
}

void RigidPlant::JointState(const double* y, JointVector* q, JointVector* qdot) const {
  *q = Eigen::Map<const Eigen::VectorXd>(y, n_);
  *qdot = Eigen::Map<const Eigen::VectorXd>(y + n_, n_);
}

void RigidPlant::ServoTorque(double t, const JointVector& q, const JointVector& v, bool clip,
                             JointVector* tau) {
  JointVector b, g;
  switch (options_.servo) {
    case ServoMode::kZeroTorque:
      break;
    case ServoMode::kGravityCompensatedPd:
      dynamics_.GravityTorques(q, &g);
      break;
    case ServoMode::kComputedTorque:
      dynamics_.Bias(q, v, &b);
      dynamics_.MassMatrix(q, &M_);
      break;
  }
  ServoTorqueFromTerms(t, q, v, b, g, M_, clip, tau);
}

void RigidPlant::ServoTorqueFromTerms(double t, const JointVector& q, const JointVector& v,
                                      const JointVector& b, const JointVector& g,
                                      const JointMatrix& M, bool clip, JointVector* tau) const {
  switch (options_.servo) {
    case ServoMode::kZeroTorque:
      tau->setZero(n_);
      break;
    case ServoMode::kGravityCompensatedPd: {
      *tau = g + kv_.cwiseProduct(command_ - v);
      if (kp_.size() == n_ && (kp_.array() != 0.0).any()) {
        JointVector q_ref;
        ReferencePosition(t, &q_ref);
        *tau += kp_.cwiseProduct(q_ref - q);
      }
      if (options_.feedforward_losses) {
        JointVector f;
        FrictionTorque(command_, &f);
        *tau += damping_.cwiseProduct(command_) + f;
      }
      break;
    }
    case ServoMode::kComputedTorque: {
      JointVector u = kv_.cwiseProduct(command_ - v);
      if ((kp_.array() != 0.0).any()) {
        JointVector q_ref;
        ReferencePosition(t, &q_ref);
        u += kp_.cwiseProduct(q_ref - q);
      }
      u = u.cwiseQuotient(mass_nominal_diag_);
      JointVector f;
      FrictionTorque(v, &f);
      *tau = b + M * u + damping_.cwiseProduct(v) + f;
      break;
    }
  }
  if (clip) Clip(tau);
}

void RigidPlant::ActuatorTorque(double t, const double* y, JointVector* tau) {
  JointVector q, v;
  JointState(y, &q, &v);
  ServoTorque(t, q, v, true, tau);
}

bool RigidPlant::Acceleration(double t, const JointVector& q, const JointVector& v,
                              JointVector* a) {
  JointVector b, g, f;
  dynamics_.BiasGravityAndMassMatrix(q, v, &b, &g, &M_);
  ServoTorqueFromTerms(t, q, v, b, g, M_, true, a);
  FrictionTorque(v, &f);
  *a -= b + damping_.cwiseProduct(v) + f;
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) return false;
  llt_.solveInPlace(*a);
  return a->allFinite();
}

bool RigidPlant::Rhs(double t, const double* u, double* udot) {
  const Eigen::Map<const Eigen::VectorXd> u_map(u, 2 * n_);
  if (!u_map.allFinite()) return false;
  JointVector q, v, a, q_hat, v_hat, a_hat;
  JointState(u, &q, &v);
  if (predictor_active_) {
    Predictor(t, &q_hat, &v_hat, &a_hat);
    q += q_hat;
    v += v_hat;
  }
  const bool ok = Acceleration(t, q, v, &a);
  Eigen::Map<Eigen::VectorXd> udot_map(udot, 2 * n_);
  if (predictor_active_) {
    udot_map.head(n_) = u_map.tail(n_);  // ṗ = q̇ − q̂̇ = w.
    udot_map.tail(n_) = a - a_hat;       // ẇ = q̈ − q̂̈.
  } else {
    udot_map.head(n_) = v;
    udot_map.tail(n_) = a;
  }
  return ok && udot_map.allFinite();
}

bool RigidPlant::ComputeServoModes(const JointVector& q) {
  modes_.setIdentity(n_, n_);
  modes_inverse_.setIdentity(n_, n_);
  rates_.setZero(n_);
  switch (options_.servo) {
    case ServoMode::kZeroTorque:  // λ = 0: q̂ is the Taylor polynomial q₀ + q̇₀ τ + q̈₀ τ²/2.
      break;
    case ServoMode::kComputedTorque:  // Each joint an exact first-order lag (until clipping).
      rates_ = kv_.cwiseQuotient(mass_nominal_diag_);
      break;
    case ServoMode::kGravityCompensatedPd: {
      // A = M⁻¹ (K_v + D) = K^-½ S K^½ with S = K^½ M⁻¹ K^½ = V Λ Vᵀ symmetric.
      const JointVector k = kv_ + damping_;
      if (!(k.array() > 0.0).all()) break;  // No velocity loop on some joint: Taylor predictor.
      const JointVector sqrt_k = k.cwiseSqrt();
      dynamics_.MassMatrix(q, &M_);
      llt_.compute(M_);
      if (llt_.info() != Eigen::Success) return false;
      JointMatrix S = sqrt_k.asDiagonal();
      llt_.solveInPlace(S);
      S = sqrt_k.asDiagonal() * S;
      eigen_.compute(0.5 * (S + S.transpose()));
      if (eigen_.info() != Eigen::Success) return false;
      rates_ = eigen_.eigenvalues();
      modes_ = sqrt_k.cwiseInverse().asDiagonal() * eigen_.eigenvectors();
      modes_inverse_ = eigen_.eigenvectors().transpose() * sqrt_k.asDiagonal();
      break;
    }
  }
  return modes_.allFinite() && modes_inverse_.allFinite() && rates_.allFinite() &&
         (rates_.array() >= 0.0).all();
}

bool RigidPlant::BeginIntegration(double t0, const double* y0, double* u0) {
  predictor_active_ = false;
  for (int i = 0; i < 2 * n_; ++i) u0[i] = y0[i];
  if (!options_.servo_response_predictor) return true;
  JointVector q, v, a;
  JointState(y0, &q, &v);
  // A failure here is left to CVODE's first right-hand side, which reports it by name.
  if (!Acceleration(t0, q, v, &a)) return true;
  // The modes change with M(q). Any A gives an exact change of variables (a stale one only
  // leaves a larger deviation to integrate), but modes kept while q moves by 0.01 rad cost more
  // internal steps than the 7 × 7 eigen-decomposition they save: computed at every restart.
  if (!ComputeServoModes(q)) return true;
  origin_t_ = t0;
  origin_q_ = q;
  origin_v_ = v;
  alpha_ = modes_inverse_ * a;
  predictor_active_ = alpha_.allFinite();
  if (predictor_active_) {
    for (int i = 0; i < 2 * n_; ++i) u0[i] = 0.0;
  }
  return true;
}

bool RigidPlant::ContinueIntegration(double t0, const JointVector& previous_command) {
  if (!predictor_active_ || !options_.continue_across_command_changes) return false;
  JointVector q, v, q_hat, v_hat, a_hat;
  JointState(y_.data(), &q, &v);
  Predictor(t0, &q_hat, &v_hat, &a_hat);
  // CVODE weighs u's error by rtol·|u| + atol. Keep rtol·|u| within a tenth of atol, so that
  // the tolerance stays on the error of q and q̇ (a model the plant has left, e.g. after
  // clipping at a restart, drifts away linearly): restart (re-base) otherwise.
  const double rtol = options_.cvode.relative_tolerance;
  const double atol_q = options_.cvode.absolute_tolerance;
  const double atol_v = atol_q * options_.rate_tolerance_factor;
  if (rtol * (q - q_hat).cwiseAbs().maxCoeff() > 0.1 * atol_q ||
      rtol * (v - v_hat).cwiseAbs().maxCoeff() > 0.1 * atol_v) {
    return false;
  }
  // The modes at q(t0) (stale ones are exact too but cost more steps, see the file comment);
  // this also leaves M(q(t0)) in M_ and its factor in llt_.
  if (!ComputeServoModes(q)) return false;
  // The jump of q̈ at (t0, y(t0)): only τ changes with the command, so Δq̈ = M⁻¹ Δτ with Δτ
  // the difference of the clipped servo torques under the new and the old command.
  // ComputeServoModes factorised M(q) for the decentralised PD; the other modes need it here.
  const bool have_mass =
      options_.servo == ServoMode::kGravityCompensatedPd && ((kv_ + damping_).array() > 0.0).all();
  if (!have_mass) {
    dynamics_.MassMatrix(q, &M_);
    llt_.compute(M_);
    if (llt_.info() != Eigen::Success) return false;
  }
  JointVector b, g, tau_new, tau_old;
  if (options_.servo == ServoMode::kComputedTorque) dynamics_.Bias(q, v, &b);
  if (options_.servo == ServoMode::kGravityCompensatedPd) dynamics_.GravityTorques(q, &g);
  ServoTorqueFromTerms(t0, q, v, b, g, M_, true, &tau_new);
  const JointVector new_command = command_;
  command_ = previous_command;
  ServoTorqueFromTerms(t0, q, v, b, g, M_, true, &tau_old);
  command_ = new_command;
  JointVector jump = tau_new - tau_old;
  llt_.solveInPlace(jump);
  // The new predictor starts where the old one is at t0, with its acceleration jumping by
  // exactly the plant's: u = y − ŷ and u̇ stay continuous, so CVODE's history stays valid.
  const JointVector alpha = modes_inverse_ * (a_hat + jump);
  if (!alpha.allFinite() || !q_hat.allFinite() || !v_hat.allFinite()) return false;
  origin_t_ = t0;
  origin_q_ = q_hat;
  origin_v_ = v_hat;
  alpha_ = alpha;
  return true;
}

void RigidPlant::Predictor(double t, JointVector* q_hat, JointVector* v_hat,
                           JointVector* a_hat) const {
  const double tau = t - origin_t_;
  // Per mode: e^{−λτ}, (1 − e^{−λτ})/λ and (λτ − 1 + e^{−λτ})/λ², by series for small λτ.
  JointVector e(n_), phi1(n_), phi2(n_);
  for (int i = 0; i < n_; ++i) {
    const double lambda = rates_[i];
    const double x = lambda * tau;
    const double em1 = std::expm1(-x);
    e[i] = 1.0 + em1;
    if (x > 1e-4) {
      phi1[i] = -em1 / lambda;
      phi2[i] = (x + em1) / (lambda * lambda);
    } else {
      phi1[i] = tau * (1.0 - x / 2.0 + x * x / 6.0);
      phi2[i] = tau * tau * (0.5 - x / 6.0 + x * x / 24.0);
    }
  }
  if (a_hat != nullptr) *a_hat = modes_ * e.cwiseProduct(alpha_);
  *v_hat = origin_v_ + modes_ * phi1.cwiseProduct(alpha_);
  *q_hat = origin_q_ + tau * origin_v_ + modes_ * phi2.cwiseProduct(alpha_);
}

void RigidPlant::ToPhysical(double t, const double* u, JointVector* q, JointVector* v) const {
  JointState(u, q, v);
  if (!predictor_active_) return;
  JointVector q_hat, v_hat;
  Predictor(t, &q_hat, &v_hat, nullptr);
  *q += q_hat;
  *v += v_hat;
}

void RigidPlant::PhysicalState(double t, const double* u, double* y) const {
  JointVector q, v;
  ToPhysical(t, u, &q, &v);
  Eigen::Map<Eigen::VectorXd> y_map(y, 2 * n_);
  y_map.head(n_) = q;
  y_map.tail(n_) = v;
}

bool RigidPlant::Jacobian(double t, const double* u, const double* /*fu*/, double* J) {
  // ∂f/∂u = ∂f/∂y: the predictor depends on t only.
  const Eigen::Map<const Eigen::VectorXd> u_map(u, 2 * n_);
  if (!u_map.allFinite()) return false;
  JointVector q, v;
  ToPhysical(t, u, &q, &v);
  dynamics_.MassMatrix(q, &M_);
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) return false;
  JointVector tau;
  ServoTorque(t, q, v, false, &tau);
  bool any_clipped = false;
  for (int i = 0; i < n_; ++i) any_clipped = any_clipped || IsClipped(tau, i);
  // Rows of P = ∂(τ − g)/∂q and V = ∂(τ − D q̇ − f(q̇))/∂q̇ (Coriolis and ∂M/∂q terms dropped),
  // so that ∂q̈/∂q ≈ M⁻¹ P and ∂q̈/∂q̇ ≈ M⁻¹ V. A clipped joint's torque is constant.
  JointVector slope;
  FrictionSlope(v, &slope);
  const JointVector losses = damping_ + slope;
  JointMatrix P = JointMatrix::Zero(n_, n_);
  JointMatrix V = JointMatrix::Zero(n_, n_);
  switch (options_.servo) {
    case ServoMode::kZeroTorque:
      break;
    case ServoMode::kGravityCompensatedPd:  // τ = g + K_v (q̇_cmd − q̇) + K_p (q_ref − q) + τ_ff.
      P.diagonal() = -kp_;
      V.diagonal() = -kv_;
      break;
    case ServoMode::kComputedTorque: {  // τ = b + D q̇ + f(q̇) + M N⁻¹ (K_v (…) + K_p (…)).
      const JointVector inv_n = mass_nominal_diag_.cwiseInverse();
      P = -M_ * (inv_n.cwiseProduct(kp_)).asDiagonal();
      V = -M_ * (inv_n.cwiseProduct(kv_)).asDiagonal();
      V.diagonal() += losses;
      break;
    }
  }
  if (any_clipped || options_.servo == ServoMode::kZeroTorque) {
    JointVector g;
    JointMatrix G;
    dynamics_.GravityTorques(q, &g);
    GravityStiffness(q, g, &G);
    for (int i = 0; i < n_; ++i) {
      if (options_.servo == ServoMode::kZeroTorque || IsClipped(tau, i)) {
        P.row(i) = -G.row(i);
        V.row(i).setZero();
      }
    }
  }
  V.diagonal() -= losses;
  llt_.solveInPlace(P);
  llt_.solveInPlace(V);
  const int N = 2 * n_;
  Eigen::Map<Eigen::MatrixXd> jac(J, N, N);
  jac.topLeftCorner(n_, n_).setZero();
  jac.topRightCorner(n_, n_).setIdentity();
  jac.bottomLeftCorner(n_, n_) = P;
  jac.bottomRightCorner(n_, n_) = V;
  return jac.allFinite();
}

}  // namespace reflex::engine::plant
