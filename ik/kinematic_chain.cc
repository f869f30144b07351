#include "ik/kinematic_chain.h"

#include <cmath>
#include <string>
#include <utility>

#include "ik/errors.h"

namespace reflex::ik {
namespace {

bool AllFinite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

[[noreturn]] void Fail(const ChainDescription& d, const std::string& joint,
                       const std::string& what) {
  throw ModelError((d.source.empty() ? std::string("chain") : d.source) + ": joint '" + joint +
                   "': " + what);
}

// Rotation about a unit axis by angle q (Rodrigues), specialised for the +z axis, which every
// Baxter joint uses.
inline Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, bool is_z, double q) {
  const double c = std::cos(q);
  const double s = std::sin(q);
  Eigen::Matrix3d R;
  if (is_z) {
    R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    return R;
  }
  const double t = 1.0 - c;
  const double x = axis.x(), y = axis.y(), z = axis.z();
  R << t * x * x + c, t * x * y - s * z, t * x * z + s * y,  //
      t * x * y + s * z, t * y * y + c, t * y * z - s * x,   //
      t * x * z - s * y, t * y * z + s * x, t * z * z + c;
  return R;
}

}  // namespace

KinematicChain::KinematicChain(ChainDescription description)
    : description_(std::move(description)) {
  const auto& joints = description_.joints;
  if (joints.empty()) {
    throw ModelError(description_.source + ": the chain from '" + description_.base_link +
                     "' to '" + description_.tip_link +
                     "' has no revolute joint; pick base and tip links with joints between them");
  }
  if (static_cast<int>(joints.size()) > kMaxJoints) {
    throw ModelError(description_.source + ": the chain has " + std::to_string(joints.size()) +
                     " joints; at most " + std::to_string(kMaxJoints) + " are supported");
  }
  num_joints_ = static_cast<int>(joints.size());
  lower_.resize(num_joints_);
  upper_.resize(num_joints_);
  velocity_.resize(num_joints_);
  for (int i = 0; i < num_joints_; ++i) {
    const JointDescription& j = joints[i];
    if (!AllFinite(j.X_PJ)) Fail(description_, j.name, "the origin transform is not finite");
    const double norm = j.axis_J.norm();
    if (!std::isfinite(norm) || norm < 1e-12) {
      Fail(description_, j.name, "the axis is zero or not finite; give a unit vector");
    }
    const JointLimits& l = j.limits;
    if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || l.lower > l.upper) {
      Fail(description_, j.name, "the position limits must be finite with lower <= upper");
    }
    if (!(l.velocity > 0.0) || !std::isfinite(l.velocity)) {
      Fail(description_, j.name, "the velocity limit must be positive and finite");
    }
    R_PJ_[i] = j.X_PJ.linear();
    p_PJ_[i] = j.X_PJ.translation();
    axis_J_[i] = j.axis_J / norm;
    axis_is_z_[i] = (axis_J_[i] - Eigen::Vector3d::UnitZ()).norm() < 1e-15;
    lower_[i] = l.lower;
    upper_[i] = l.upper;
    velocity_[i] = l.velocity;
  }
  if (!AllFinite(description_.X_LT)) {
    throw ModelError(description_.source + ": the tip transform is not finite");
  }
  R_LT_ = description_.X_LT.linear();
  p_LT_ = description_.X_LT.translation();
}

KinematicsData KinematicChain::MakeData() const {
  KinematicsData data;
  data.num_joints = num_joints_;
  data.X_BJ.fill(Eigen::Isometry3d::Identity());
  data.axis_B.setZero(3, num_joints_);
  data.origin_B.setZero(3, num_joints_);
  return data;
}

void KinematicChain::ForwardKinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       KinematicsData* data) const {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_joints_; ++i) {
    p.noalias() += R * p_PJ_[i];
    const Eigen::Matrix3d R_fixed = R * R_PJ_[i];
    data->axis_B.col(i).noalias() = R_fixed * axis_J_[i];
    R.noalias() = R_fixed * AxisRotation(axis_J_[i], axis_is_z_[i], q[i]);
    data->origin_B.col(i) = p;
    data->X_BJ[i].linear() = R;
    data->X_BJ[i].translation() = p;
  }
  data->X_BT.translation().noalias() = p + R * p_LT_;
  data->X_BT.linear().noalias() = R * R_LT_;
}

void KinematicChain::PointJacobian(const KinematicsData& data, int frame,
                                   const Eigen::Vector3d& p_BP, Jacobian* J) const {
  J->setZero(6, num_joints_);
  for (int j = 0; j <= frame; ++j) {
    const Eigen::Vector3d z = data.axis_B.col(j);
    J->col(j).head<3>() = z.cross(p_BP - data.origin_B.col(j));
    J->col(j).tail<3>() = z;
  }
}

void KinematicChain::TipJacobian(const KinematicsData& data, Jacobian* J) const {
  PointJacobian(data, num_joints_ - 1, data.X_BT.translation(), J);
}

void KinematicChain::TipJacobianDerivative(const KinematicsData& data, const Jacobian& J,
                                           JacobianDerivative* dJ) const {
  const int n = num_joints_;
  for (int k = 0; k < n; ++k) {
    Jacobian& D = (*dJ)[k];
    D.setZero(6, n);
    const Eigen::Vector3d z_k = data.axis_B.col(k);
    for (int a = 0; a < n; ++a) {
      const Eigen::Vector3d z_a = J.col(a).tail<3>();
      if (k <= a) {
        D.col(a).head<3>() = z_k.cross(J.col(a).head<3>());
        if (k < a) D.col(a).tail<3>() = z_k.cross(z_a);
      } else {
        D.col(a).head<3>() = z_a.cross(J.col(k).head<3>());
      }
    }
  }
}

void KinematicChain::TipJacobianSecondDerivative(const Jacobian& J, const JacobianDerivative& dJ,
                                                 int i, int k, Jacobian* ddJ) {
  // Differentiate ∂J_a/∂q_i (see TipJacobianDerivative) once more with respect to q_k, using
  // ∂z_a/∂q_k and ∂v_a/∂q_k from dJ[k].
  const int n = static_cast<int>(J.cols());
  ddJ->setZero(6, n);
  const Jacobian& Dk = dJ[k];
  const Eigen::Vector3d z_i = J.col(i).tail<3>();
  const Eigen::Vector3d dz_i = Dk.col(i).tail<3>();
  for (int a = 0; a < n; ++a) {
    const Eigen::Vector3d z_a = J.col(a).tail<3>();
    const Eigen::Vector3d dz_a = Dk.col(a).tail<3>();
    if (i <= a) {
      ddJ->col(a).head<3>() = dz_i.cross(J.col(a).head<3>()) + z_i.cross(Dk.col(a).head<3>());
      if (i < a) ddJ->col(a).tail<3>() = dz_i.cross(z_a) + z_i.cross(dz_a);
    } else {
      ddJ->col(a).head<3>() = dz_a.cross(J.col(i).head<3>()) + z_a.cross(Dk.col(i).head<3>());
    }
  }
}

}  // namespace reflex::ik
