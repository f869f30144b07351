// The hand angular speed cap: −ω_max ≤ (J_ω q̇)_k ≤ ω_max for each axis k of the base frame,
// three rows on the tip's angular velocity (a box around the norm ball: the rate itself is at
// most √3 · ω_max). Hard in every form, as the hand speed cap: a reference that turns faster
// makes the strict problem infeasible and the relaxed fallback slows the turn (δ takes up the
// difference). Its parameter: controller.hand_angular_speed_cap (ω_max [rad/s], 0: off).
//
// This kind is this file and its line in registry.cc, nothing else
// (tests/ik/constraint_kind_test.cc checks that no other source file names it).
#include <algorithm>
#include <cmath>
#include <limits>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr const char* kCapKey = "hand_angular_speed_cap";

class HandAngularSpeedCap final : public ConstraintBlock {
 public:
  HandAngularSpeedCap(int n, double cap) : ConstraintBlock("hand_angular_speed", 3), cap_(cap) {
    Jw_.setZero(3, n);
    size_ = 3;
  }

  void Build(const ConstraintInputs& in, TickDiagnostics*) override { Jw_ = in.J->bottomRows<3>(); }

  void Fill(const QpVariableLayout& v, QpForm, int first_row, qp::QpProblem* p) const override {
    p->A.block(first_row, 0, 3, v.n) = Jw_;
    p->lbA.segment(first_row, 3).setConstant(-cap_);
    p->ubA.segment(first_row, 3).setConstant(cap_);
  }

  double Violation(int r, const JointVector& qdot) const override {
    return std::max(0.0, std::abs(Jw_.row(r).dot(qdot)) - cap_);
  }
  qp::QpSide ViolatedSide(int r, const JointVector& qdot) const override {
    return Jw_.row(r).dot(qdot) < 0.0 ? qp::QpSide::kLower : qp::QpSide::kUpper;
  }
  RowCheck Check(QpForm) const override { return RowCheck::kChecked; }
  std::string RowName(int key, qp::QpSide side, const QpRowNames&) const override {
    const char* axis[3] = {"x", "y", "z"};
    std::string name = std::string("hand angular speed ") + (key >= 0 && key < 3 ? axis[key] : "?");
    if (side == qp::QpSide::kLower) name += " lower";
    if (side == qp::QpSide::kUpper) name += " upper";
    return name;
  }

 private:
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> Jw_;
  double cap_;
};

std::unique_ptr<ConstraintBlock> MakeHandAngularSpeedCap(const ControllerOptions& options,
                                                         const KinematicChain& chain) {
  const double cap = options.Parameter(kCapKey);
  if (!(cap > 0.0)) return nullptr;
  return std::make_unique<HandAngularSpeedCap>(chain.num_joints(), cap);
}

}  // namespace

const ConstraintKind& HandAngularSpeedCapKind() {
  static const ConstraintKind kind{
      "hand_angular_speed",
      {{kCapKey, 0.0, 0.0, true, std::numeric_limits<double>::infinity(), true, "rad/s", "no cap",
        "omega_max: |omega_k| <= omega_max for the hand's angular velocity about each base axis, "
        "hard in every form"}},
      MakeHandAngularSpeedCap};
  return kind;
}

}  // namespace reflex::ik::constraints
