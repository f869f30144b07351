// The optional manipulability floor: ∇mᵀ q̇ ≥ −λ (m − m_min)/T, one row (m_min > 0). Its
// parameters: controller.manipulability_floor (m_min, 0: off) and controller.floor_gain (λ).
#include <algorithm>
#include <limits>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kFloorKey = "manipulability_floor";
constexpr const char* kGainKey = "floor_gain";

class ManipulabilityFloor final : public ConstraintBlock {
 public:
  ManipulabilityFloor(int n, double floor, double gain)
      : ConstraintBlock("manipulability_floor", 1), floor_(floor), gain_(gain) {
    grad_.setZero(n);
    size_ = 1;
  }

  void Build(const ConstraintInputs& in, TickDiagnostics*) override {
    grad_ = *in.gradient;
    lower_ = -gain_ * (in.m - floor_) / in.options->dt;
  }

  void Fill(const QpVariableLayout& v, QpForm, int first_row, qp::QpProblem* p) const override {
    p->A.row(first_row).head(v.n) = grad_.transpose();
    p->lbA[first_row] = lower_;
    p->ubA[first_row] = kInf;
  }

  double Violation(int, const JointVector& qdot) const override {
    return std::max(0.0, lower_ - grad_.dot(qdot));
  }
  qp::QpSide ViolatedSide(int, const JointVector&) const override { return qp::QpSide::kLower; }
  // A hard row of every form; listed if broken, but (as before the rows had names) not part of
  // the check_violation figure.
  RowCheck Check(QpForm) const override { return RowCheck::kReportedOnly; }
  std::string RowName(int, qp::QpSide, const QpRowNames&) const override {
    return "manipulability floor";
  }

 private:
  JointVector grad_;
  double floor_;
  double gain_;
  double lower_ = 0.0;
};

std::unique_ptr<ConstraintBlock> MakeManipulabilityFloor(const ControllerOptions& options,
                                                         const KinematicChain& chain) {
  const double floor = options.Parameter(kFloorKey);
  if (!(floor > 0.0)) return nullptr;
  return std::make_unique<ManipulabilityFloor>(chain.num_joints(), floor,
                                               options.Parameter(kGainKey));
}

}  // namespace

const ConstraintKind& ManipulabilityFloorKind() {
  static const ConstraintKind kind{
      "manipulability_floor",
      {{kFloorKey, 0.0, 0.0, true, kInf, true, "", "no floor",
        "m_min: the floor row keeps the manipulability m above it"},
       {kGainKey, 0.5, 0.0, false, 1.0, true, "", "",
        "lambda: the share of m - m_min the floor row lets go per period"}},
      MakeManipulabilityFloor};
  return kind;
}

}  // namespace reflex::ik::constraints
