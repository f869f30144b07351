// The hand speed cap: −v_max ≤ (J_v q̇)_k ≤ v_max for each axis k of the base frame, three rows
// on the tip's linear velocity (a box around the norm ball: the speed itself is at most
// √3 · v_max). Hard in every form: a reference faster than the cap makes the strict problem
// infeasible and the relaxed fallback slows the hand down (δ takes up the difference).
// Its parameter: controller.hand_speed_cap (v_max [m/s], 0: off).
#include <algorithm>
#include <cmath>
#include <limits>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr const char* kCapKey = "hand_speed_cap";

class HandSpeedCap final : public ConstraintBlock {
 public:
  HandSpeedCap(int n, double cap) : ConstraintBlock("hand_speed", 3), cap_(cap) {
    Jv_.setZero(3, n);
    size_ = 3;
  }

  void Build(const ConstraintInputs& in, TickDiagnostics*) override { Jv_ = in.J->topRows<3>(); }

  void Fill(const QpVariableLayout& v, QpForm, int first_row, qp::QpProblem* p) const override {
    p->A.block(first_row, 0, 3, v.n) = Jv_;
    p->lbA.segment(first_row, 3).setConstant(-cap_);
    p->ubA.segment(first_row, 3).setConstant(cap_);
  }

  double Violation(int r, const JointVector& qdot) const override {
    return std::max(0.0, std::abs(Jv_.row(r).dot(qdot)) - cap_);
  }
  qp::QpSide ViolatedSide(int r, const JointVector& qdot) const override {
    return Jv_.row(r).dot(qdot) < 0.0 ? qp::QpSide::kLower : qp::QpSide::kUpper;
  }
  RowCheck Check(QpForm) const override { return RowCheck::kChecked; }
  std::string RowName(int key, qp::QpSide side, const QpRowNames&) const override {
    const char* axis[3] = {"x", "y", "z"};
    std::string name = std::string("hand speed ") + (key >= 0 && key < 3 ? axis[key] : "?");
    if (side == qp::QpSide::kLower) name += " lower";
    if (side == qp::QpSide::kUpper) name += " upper";
    return name;
  }

 private:
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> Jv_;
  double cap_;
};

std::unique_ptr<ConstraintBlock> MakeHandSpeedCap(const ControllerOptions& options,
                                                  const KinematicChain& chain) {
  const double cap = options.Parameter(kCapKey);
  if (!(cap > 0.0)) return nullptr;
  return std::make_unique<HandSpeedCap>(chain.num_joints(), cap);
}

}  // namespace

const ConstraintKind& HandSpeedCapKind() {
  static const ConstraintKind kind{
      "hand_speed",
      {{kCapKey, 0.0, 0.0, true, std::numeric_limits<double>::infinity(), true, "m/s", "no cap",
        "v_max: |v_k| <= v_max for the hand's linear velocity along each base axis, hard in "
        "every form"}},
      MakeHandSpeedCap};
  return kind;
}

}  // namespace reflex::ik::constraints
