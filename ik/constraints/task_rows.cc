// The tip task (paper eq. 2): J q̇ (+ δ) = V_ref + K e, six equality rows.
#include <algorithm>
#include <cmath>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

const char* const kComponent[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

// Rotation vector of R (log map), robust near 0 and π.
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

class TaskRows final : public ConstraintBlock {
 public:
  explicit TaskRows(int n) : ConstraintBlock("task", 6) {
    J_.setZero(6, n);
    size_ = 6;
  }

  void Build(const ConstraintInputs& in, TickDiagnostics* diagnostics) override {
    const ControllerOptions& o = *in.options;
    const KinematicsData& data = *in.data;
    const TipReference& reference = *in.reference;
    J_ = *in.J;
    const Eigen::Vector3d e_p = reference.X_BT.translation() - data.X_BT.translation();
    const Eigen::Vector3d e_o =
        RotationVector(reference.X_BT.linear() * data.X_BT.linear().transpose());
    diagnostics->position_error = e_p.norm();
    diagnostics->orientation_error = e_o.norm();
    auto capped = [](Eigen::Vector3d v, double cap) {
      const double norm = v.norm();
      if (cap > 0.0 && norm > cap) v *= cap / norm;
      return v;
    };
    const double feedback = in.task_feedback;
    rhs_.head<3>() =
        reference.V.head<3>() + capped(feedback * o.position_gain * e_p, o.max_feedback_speed);
    rhs_.tail<3>() =
        reference.V.tail<3>() + capped(feedback * o.orientation_gain * e_o, o.max_feedback_rate);
  }

  void Fill(const QpVariableLayout& v, QpForm, int first_row, qp::QpProblem* p) const override {
    p->A.block(first_row, 0, 6, v.n) = J_;
    if (v.slack >= 0) p->A.block(first_row, v.slack, 6, 6).setIdentity();
    p->lbA.segment(first_row, 6) = rhs_;
    p->ubA.segment(first_row, 6) = rhs_;
  }

  double Violation(int r, const JointVector& qdot) const override {
    return std::abs(J_.row(r).dot(qdot) - rhs_[r]);
  }
  qp::QpSide ViolatedSide(int, const JointVector&) const override { return qp::QpSide::kEquality; }
  // In the relaxed forms δ takes up the difference: only the strict form is held to the task.
  RowCheck Check(QpForm form) const override {
    return form == QpForm::kStrict ? RowCheck::kChecked : RowCheck::kIgnored;
  }
  std::string RowName(int key, qp::QpSide, const QpRowNames&) const override {
    return std::string("task ") + (key >= 0 && key < 6 ? kComponent[key] : "?");
  }

 private:
  Jacobian J_;
  Vector6d rhs_ = Vector6d::Zero();
};

std::unique_ptr<ConstraintBlock> MakeTaskRows(const ControllerOptions&,
                                              const KinematicChain& chain) {
  return std::make_unique<TaskRows>(chain.num_joints());
}

}  // namespace

// Always on; its gains are the controller's (position_gain, orientation_gain, …).
const ConstraintKind& TaskRowsKind() {
  static const ConstraintKind kind{"task", {}, MakeTaskRows};
  return kind;
}

}  // namespace reflex::ik::constraints
