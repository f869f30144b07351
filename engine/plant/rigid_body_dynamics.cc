#include "engine/plant/rigid_body_dynamics.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "ik/errors.h"

namespace reflex::engine::plant {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d Skew(const Vector3d& v) {
  Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

[[noreturn]] void ThrowModel(const ik::ChainDescription& d, const std::string& what) {
  throw ModelError((d.source.empty() ? std::string("<chain>") : d.source) +
                   ": error: RigidBodyDynamics: " + what);
}

}  // namespace

RigidBodyDynamics::RigidBodyDynamics(const ik::ChainDescription& description,
                                     const Eigen::Vector3d& gravity_B)
    : gravity_B_(gravity_B) {
  n_ = static_cast<int>(description.joints.size());
  if (n_ == 0 || n_ > kMaxJoints) {
    ThrowModel(description, "the chain has " + std::to_string(n_) + " joints; between 1 and " +
                                std::to_string(kMaxJoints) +
                                " are supported. Fix: choose another base or tip link.");
  }
  if (!gravity_B.allFinite()) {
    throw InputError("RigidBodyDynamics: gravity_B must be finite.");
  }
  for (int i = 0; i < n_; ++i) {
    const ik::JointDescription& j = description.joints[i];
    const std::string where = "joint '" + j.name + "': ";
    const double norm = j.axis_J.norm();
    if (!std::isfinite(norm) || norm < 1e-12) {
      ThrowModel(description, where + "the axis is zero or non-finite. Fix: give a unit axis.");
    }
    if (!j.X_PJ.matrix().allFinite()) {
      ThrowModel(description, where + "the origin is non-finite. Fix: correct the origin.");
    }
    const ik::BodyInertia& b = j.body;
    if (!std::isfinite(b.mass) || b.mass < 0.0 || !b.p_BoBcm_B.allFinite() ||
        !b.I_Bcm_B.allFinite()) {
      ThrowModel(description, where +
                                  "the mass is negative or the inertial is non-finite. Fix: "
                                  "correct the <inertial> of link '" +
                                  j.child_link + "'.");
    }
    R_PJ0_[i] = j.X_PJ.linear();
    p_PJ_[i] = j.X_PJ.translation();
    axis_J_[i] = j.axis_J / norm;
    axis_is_z_[i] = axis_J_[i].x() == 0.0 && axis_J_[i].y() == 0.0 && axis_J_[i].z() == 1.0;
    mass_[i] = b.mass;
    p_JoBcm_J_[i] = b.p_BoBcm_B;
    I_Bcm_J_[i] = 0.5 * (b.I_Bcm_B + b.I_Bcm_B.transpose());
    // Parallel-axis theorem: I_Jo = I_Bcm + m (|c|² 1 − c cᵀ) = I_Bcm − m [c]×².
    const Matrix3d S = Skew(b.p_BoBcm_B);
    I_Jo_J_[i] = I_Bcm_J_[i] - b.mass * S * S;
  }
}

Eigen::Matrix3d RigidBodyDynamics::JointRotation(int i, double q_i) const {
  const double c = std::cos(q_i);
  const double s = std::sin(q_i);
  if (axis_is_z_[i]) {
    const Matrix3d& R0 = R_PJ0_[i];
    Matrix3d R;
    R.col(0) = c * R0.col(0) + s * R0.col(1);
    R.col(1) = c * R0.col(1) - s * R0.col(0);
    R.col(2) = R0.col(2);
    return R;
  }
  return R_PJ0_[i] * Eigen::AngleAxisd(q_i, axis_J_[i]).toRotationMatrix();
}

void RigidBodyDynamics::JointRotations(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       Rotations* R) const {
  for (int i = 0; i < n_; ++i) (*R)[i] = JointRotation(i, q[i]);
}

void RigidBodyDynamics::Rnea(const Rotations& R, const double* qdot, const double* qddot,
                             bool with_gravity, JointVector* tau) const {
  std::array<Vector3d, kMaxJoints> F, N;
  // Base: at rest; gravity is a fictitious upward acceleration of the base.
  Vector3d w = Vector3d::Zero(), wdot = Vector3d::Zero();
  Vector3d a = with_gravity ? Vector3d(-gravity_B_) : Vector3d::Zero();
  for (int i = 0; i < n_; ++i) {
    const Matrix3d Rt = R[i].transpose();
    const Vector3d& z = axis_J_[i];
    const double qd = qdot != nullptr ? qdot[i] : 0.0;
    const double qdd = qddot != nullptr ? qddot[i] : 0.0;
    // Linear acceleration of the origin of J_i (fixed on the parent body), in J_i.
    const Vector3d a_i = Rt * (a + wdot.cross(p_PJ_[i]) + w.cross(w.cross(p_PJ_[i])));
    const Vector3d w_in = Rt * w;
    const Vector3d w_i = w_in + z * qd;
    const Vector3d wdot_i = Rt * wdot + z * qdd + w_in.cross(z * qd);
    const Vector3d& c = p_JoBcm_J_[i];
    const Vector3d a_cm = a_i + wdot_i.cross(c) + w_i.cross(w_i.cross(c));
    F[i] = mass_[i] * a_cm;
    N[i] = I_Bcm_J_[i] * wdot_i + w_i.cross(I_Bcm_J_[i] * w_i);
    w = w_i;
    wdot = wdot_i;
    a = a_i;
  }
  tau->resize(n_);
  Vector3d f = Vector3d::Zero(), n = Vector3d::Zero();  // Wrench from child on i, in J_{i+1}.
  for (int i = n_ - 1; i >= 0; --i) {
    Vector3d f_i = F[i];
    Vector3d n_i = N[i] + p_JoBcm_J_[i].cross(F[i]);
    if (i + 1 < n_) {
      const Vector3d f_child = R[i + 1] * f;
      f_i += f_child;
      n_i += R[i + 1] * n + p_PJ_[i + 1].cross(f_child);
    }
    (*tau)[i] = axis_J_[i].dot(n_i);
    f = f_i;
    n = n_i;
  }
}

void RigidBodyDynamics::InverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                        const Eigen::Ref<const Eigen::VectorXd>& qddot,
                                        JointVector* tau) const {
  Rotations R;
  JointRotations(q, &R);
  Rnea(R, qdot.data(), qddot.data(), true, tau);
}

void RigidBodyDynamics::Bias(const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& qdot, JointVector* b) const {
  Rotations R;
  JointRotations(q, &R);
  Rnea(R, qdot.data(), nullptr, true, b);
}

void RigidBodyDynamics::GravityTorques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       JointVector* g) const {
  Rotations R;
  JointRotations(q, &R);
  Rnea(R, nullptr, nullptr, true, g);
}

void RigidBodyDynamics::BiasGravityAndMassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                 const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                                 JointVector* b, JointVector* g,
                                                 JointMatrix* M) const {
  Rotations R;
  JointRotations(q, &R);
  Rnea(R, qdot.data(), nullptr, true, b);
  Rnea(R, nullptr, nullptr, true, g);
  Crba(R, M);
}

void RigidBodyDynamics::MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   JointMatrix* M) const {
  Rotations R;
  JointRotations(q, &R);
  Crba(R, M);
}

void RigidBodyDynamics::Crba(const Rotations& R, JointMatrix* M) const {
  // Composite inertia of bodies i…n−1 in J_i: mass, first moment m·p_JoCcm, inertia about J_o.
  std::array<double, kMaxJoints> m_c;
  std::array<Vector3d, kMaxJoints> h_c;
  std::array<Matrix3d, kMaxJoints> I_c;
  for (int i = 0; i < n_; ++i) {
    m_c[i] = mass_[i];
    h_c[i] = mass_[i] * p_JoBcm_J_[i];
    I_c[i] = I_Jo_J_[i];
  }
  M->resize(n_, n_);
  for (int i = n_ - 1; i >= 0; --i) {
    const Vector3d& z = axis_J_[i];
    // Spatial force [n; f] of the composite body moving at unit rate about axis i, in J_i.
    Vector3d n = I_c[i] * z;
    Vector3d f = z.cross(h_c[i]);
    (*M)(i, i) = z.dot(n);
    for (int j = i; j > 0; --j) {
      f = R[j] * f;
      n = R[j] * n + p_PJ_[j].cross(f);
      const double Mij = axis_J_[j - 1].dot(n);
      (*M)(i, j - 1) = Mij;
      (*M)(j - 1, i) = Mij;
    }
    if (i > 0) {
      // Fold composite i into its parent: rotate, then shift the origin by p = p_PJ.
      const Vector3d& p = p_PJ_[i];
      const Vector3d hr = R[i] * h_c[i];
      const Matrix3d Sp = Skew(p);
      const Matrix3d Sh = Skew(hr);
      m_c[i - 1] += m_c[i];
      h_c[i - 1] += hr + m_c[i] * p;
      I_c[i - 1] += R[i] * I_c[i] * R[i].transpose() - m_c[i] * Sp * Sp - Sp * Sh - Sh * Sp;
    }
  }
}

double RigidBodyDynamics::KineticEnergy(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qdot) const {
  Vector3d w = Vector3d::Zero(), v = Vector3d::Zero();
  double energy = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Matrix3d Rt = JointRotation(i, q[i]).transpose();
    v = Rt * (v + w.cross(p_PJ_[i]));
    w = Rt * w + axis_J_[i] * qdot[i];
    const Vector3d v_cm = v + w.cross(p_JoBcm_J_[i]);
    energy += 0.5 * (mass_[i] * v_cm.squaredNorm() + w.dot(I_Bcm_J_[i] * w));
  }
  return energy;
}

double RigidBodyDynamics::PotentialEnergy(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Matrix3d R_BJ = Matrix3d::Identity();
  Vector3d p_BJ = Vector3d::Zero();
  double energy = 0.0;
  for (int i = 0; i < n_; ++i) {
    p_BJ += R_BJ * p_PJ_[i];
    R_BJ = R_BJ * JointRotation(i, q[i]);
    const Vector3d p_Bcm = p_BJ + R_BJ * p_JoBcm_J_[i];
    energy -= mass_[i] * gravity_B_.dot(p_Bcm);
  }
  return energy;
}

}  // namespace reflex::engine::plant
