#include "engine/plant/rigid_plant.h"

namespace reflex::engine {

RigidPlant::RigidPlant(const ik::ChainDescription& chain, const DynamicPlantOptions& options)
    : DynamicPlant(chain, options, 2 * static_cast<int>(chain.joints.size())) {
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
  switch (options_.servo) {
    case ServoMode::kZeroTorque:
      tau->setZero(n_);
      break;
    case ServoMode::kGravityCompensatedPd: {
      dynamics_.GravityTorques(q, tau);
      *tau += kv_.cwiseProduct(command_ - v);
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
      dynamics_.MassMatrix(q, &M_);
      JointVector f;
      FrictionTorque(v, &f);
      dynamics_.Bias(q, v, tau);
      *tau += M_ * u + damping_.cwiseProduct(v) + f;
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

bool RigidPlant::Rhs(double t, const double* y, double* ydot) {
  const Eigen::Map<const Eigen::VectorXd> y_map(y, 2 * n_);
  if (!y_map.allFinite()) return false;
  JointVector q, v, tau, b, f;
  JointState(y, &q, &v);
  ServoTorque(t, q, v, true, &tau);
  dynamics_.Bias(q, v, &b);
  FrictionTorque(v, &f);
  tau -= b + damping_.cwiseProduct(v) + f;
  dynamics_.MassMatrix(q, &M_);
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) return false;
  llt_.solveInPlace(tau);
  Eigen::Map<Eigen::VectorXd> ydot_map(ydot, 2 * n_);
  ydot_map.head(n_) = v;
  ydot_map.tail(n_) = tau;
  return tau.allFinite();
}

}  // namespace reflex::engine
