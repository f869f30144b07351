// The optional manipulability floor: ∇mᵀ q̇ ≥ −λ (m − m_min)/T, one row (m_min > 0).
#include <algorithm>
#include <limits>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class ManipulabilityFloor final : public ConstraintBlock {
 public:
  explicit ManipulabilityFloor(int n) : ConstraintBlock("manipulability_floor", 1) {
    grad_.setZero(n);
    size_ = 1;
  }

  void Build(const ConstraintInputs& in, TickDiagnostics*) override {
    const ControllerOptions& o = *in.options;
    grad_ = *in.gradient;
    lower_ = -o.floor_gain * (in.m - o.manipulability_floor) / o.dt;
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
  double lower_ = 0.0;
};

}  // namespace

std::unique_ptr<ConstraintBlock> MakeManipulabilityFloor(const ControllerOptions& options,
                                                         const KinematicChain& chain) {
  if (!(options.manipulability_floor > 0.0)) return nullptr;
  return std::make_unique<ManipulabilityFloor>(chain.num_joints());
}

}  // namespace reflex::ik::constraints
