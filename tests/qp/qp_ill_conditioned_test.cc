// The solver's verdicts on hard problems (tests/qp/ill_conditioned_qp.h): ill-conditioned
// Hessians (κ = 1e10, or nearly singular ones regularised to κ ≈ 1e10), 20 to 300 variables and
// as many linearly dependent rows as independent ones, tight at a feasible point, so that many
// dependent constraints are active together. ALGLIB's dense IPM (libalglib-dev, test-only) is
// the independent oracle of the optimal value.
//
// What must hold:
//  - feasible by construction: never kInfeasible nor kUnbounded. kOptimal answers are feasible
//    and their objective is no worse than ALGLIB's (see kObjectiveTolerance). kMaxIterations is
//    counted, not failed: on the largest of these degenerate problems the dual method can need
//    more than the default 1000 iterations (measured: 9 of the 84 here; the solver did so before
//    this change as well), which is reported as such, never as a false verdict;
//  - infeasible by construction (a row that contradicts a positive combination of tight rows by
//    1e-6 relative, 10⁴ times the feasibility tolerance): never kOptimal nor kUnbounded, always
//    kInfeasible unless cut by max_iterations as above (measured: 8 of the 84);
//  - unbounded by construction (H d = 0, gᵀd ≤ −1, d opening every row and bound): always
//    kUnbounded, and the objective falls along d from the returned point; with one row that
//    blocks d added, the same problem is bounded: kOptimal and ALGLIB's optimal value.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ik/qp/qp_solver.h"
#include "tests/qp/alglib_qp.h"
#include "tests/qp/ill_conditioned_qp.h"

namespace reflex::ik::qp {
namespace {

using test::HardQpKind;
using test::HardQpSpec;
using test::MakeHardQp;

// Relative primal feasibility of an optimal answer (ComputeKktResiduals' measure). The solver
// meets rows to 1e-10 of their normalised size; 1e-8 leaves room for the scaling of the
// dependent rows (positive combinations of up to three rows, norms up to about 6).
constexpr double kPrimalTolerance = 1e-8;
// Our objective may exceed ALGLIB's by at most this, relative to max(1, |f|). With κ(H) = 1e10 an
// x error δ along the flattest direction changes f by only 1e-10 δ², while along the steepest
// one the IPM's own stopping rule (eps = 1e-12) and round-off in f ~ 1e3 give about 1e-9
// relative; 1e-7 is a hundred times that and still far below any real difference between two
// vertices of these problems (their objective values differ by ≥ 1e-3 relative).
constexpr double kObjectiveTolerance = 1e-7;

std::string Sci(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

double Objective(const qp::QpProblem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(p.H * x) + p.g.dot(x);
}

struct Size {
  int n;
  int trials;
};
// Trials per size: 300-variable problems take about 0.3 s each (and ALGLIB longer).
constexpr Size kSizes[] = {{20, 12}, {50, 8}, {100, 4}, {200, 2}, {300, 2}};

HardQpSpec Spec(int n, int variant, HardQpKind kind) {
  HardQpSpec spec;
  spec.n = n;
  spec.kind = kind;
  spec.log10_condition = 10.0;                                  // κ = 1e10 ...
  spec.num_tiny = variant == 0 ? 0 : variant == 1 ? 5 : n / 2;  // ... or regularised to it
  return spec;
}

TEST(QpIllConditionedTest, FeasibleProblemsAreNeverCalledInfeasible) {
  int optimal = 0;
  int cut = 0;
  double worst_primal = 0.0;
  double worst_objective = 0.0;
  for (const Size& size : kSizes) {
    qp::QpSolver solver(size.n, size.n);
    for (int variant = 0; variant < 3; ++variant) {
      for (int trial = 0; trial < size.trials; ++trial) {
        std::mt19937_64 rng(7000 + 100 * size.n + 10 * variant + trial);
        const qp::QpProblem p = MakeHardQp(rng, Spec(size.n, variant, HardQpKind::kFeasible));
        const qp::QpResult r = solver.Solve(p);
        const std::string where = "n " + std::to_string(size.n) + " variant " +
                                  std::to_string(variant) + " trial " + std::to_string(trial);
        ASSERT_NE(r.status, qp::QpStatus::kInfeasible) << where;
        ASSERT_NE(r.status, qp::QpStatus::kUnbounded) << where;
        if (r.status == qp::QpStatus::kMaxIterations) {
          ++cut;
          continue;
        }
        ASSERT_EQ(r.status, qp::QpStatus::kOptimal) << where << ": " << ToString(r.status);
        ++optimal;
        const qp::KktResiduals k =
            qp::ComputeKktResiduals(p, solver.x(), solver.y_rows(), solver.y_bounds());
        EXPECT_LE(k.primal_feasibility, kPrimalTolerance) << where;
        worst_primal = std::max(worst_primal, k.primal_feasibility);
        const test::AlglibSolution a = test::SolveWithAlglib(p);
        if (a.termination_type <= 0) continue;  // ALGLIB gave up: no oracle for this one
        const double fa = Objective(p, a.x);
        const double excess = (r.objective - fa) / std::max(1.0, std::abs(fa));
        EXPECT_LE(excess, kObjectiveTolerance)
            << where << ": ours " << r.objective << ", ALGLIB " << fa;
        worst_objective = std::max(worst_objective, excess);
      }
    }
  }
  // Most of them must be solved, or the test checks little.
  EXPECT_GE(optimal, 3 * cut) << optimal << " optimal, " << cut << " cut by max_iterations";
  RecordProperty("optimal", optimal);
  RecordProperty("max_iterations", cut);
  RecordProperty("worst_primal_feasibility", Sci(worst_primal));
  RecordProperty("worst_objective_excess_over_alglib", Sci(worst_objective));
}

TEST(QpIllConditionedTest, InfeasibleProblemsStayInfeasible) {
  int infeasible = 0;
  int cut = 0;
  for (const Size& size : kSizes) {
    qp::QpSolver solver(size.n, size.n + 1);
    for (int variant = 0; variant < 3; ++variant) {
      for (int trial = 0; trial < size.trials; ++trial) {
        std::mt19937_64 rng(8000 + 100 * size.n + 10 * variant + trial);
        const qp::QpProblem p = MakeHardQp(rng, Spec(size.n, variant, HardQpKind::kInfeasible));
        const std::string where = "n " + std::to_string(size.n) + " variant " +
                                  std::to_string(variant) + " trial " + std::to_string(trial);
        const qp::QpResult r = solver.Solve(p);
        if (r.status == qp::QpStatus::kMaxIterations) {  // no verdict (see the file comment)
          ++cut;
          continue;
        }
        ASSERT_EQ(r.status, qp::QpStatus::kInfeasible) << where << ": " << ToString(r.status);
        ++infeasible;
        // A warm start from the final active set reaches the same verdict.
        EXPECT_EQ(solver.Solve(p, &solver.active_set()).status, qp::QpStatus::kInfeasible) << where;
      }
    }
  }
  EXPECT_GE(infeasible, 3 * cut) << infeasible << " infeasible, " << cut << " cut";
  RecordProperty("infeasible", infeasible);
  RecordProperty("max_iterations", cut);
}

// Unbounded problems: every nonzero curvature ≥ 1e-8 (a hundred times the regularisation, so
// that the null direction d is the only one the shift dominates) and d's own curvature 0, so the
// regularised H has κ = 1e10. (With curvatures in (0, 1e-10] mixed in, directions that are
// bounded only 1e10 away are indistinguishable from unbounded ones; see qp_solver.h.)
HardQpSpec UnboundedSpec(int n, int variant) {
  HardQpSpec spec;
  spec.n = n;
  spec.kind = HardQpKind::kUnbounded;
  spec.log10_condition = 8.0;
  spec.num_tiny = 1;
  (void)variant;
  return spec;
}

TEST(QpIllConditionedTest, UnboundedProblemsAreUnboundedAndBlockingMakesThemOptimal) {
  for (const Size& size : kSizes) {
    qp::QpSolver solver(size.n, size.n + 1);
    for (int trial = 0; trial < 3 * size.trials; ++trial) {
      std::mt19937_64 rng(9000 + 100 * size.n + trial);
      Eigen::VectorXd x0, d;
      qp::QpProblem p = MakeHardQp(rng, UnboundedSpec(size.n, trial), &x0, &d);
      const std::string where = "n " + std::to_string(size.n) + " trial " + std::to_string(trial);
      const qp::QpResult r = solver.Solve(p);
      ASSERT_EQ(r.status, qp::QpStatus::kUnbounded) << where << ": " << ToString(r.status);
      const Eigen::VectorXd x = solver.x();
      // The objective keeps falling along d from the returned point.
      const double f = Objective(p, x);
      EXPECT_LT(Objective(p, x + 1e3 * x.norm() * d), f) << where;
      // Block d: dᵀx ≤ dᵀx0 + 1. Now bounded, and ALGLIB agrees on the optimal value.
      qp::QpProblem blocked;
      blocked.Resize(size.n, p.num_rows() + 1);
      blocked.H = p.H;
      blocked.g = p.g;
      blocked.lb = p.lb;
      blocked.ub = p.ub;
      blocked.A.topRows(p.num_rows()) = p.A;
      blocked.lbA.head(p.num_rows()) = p.lbA;
      blocked.ubA.head(p.num_rows()) = p.ubA;
      blocked.A.row(p.num_rows()) = d.transpose();
      blocked.ubA(p.num_rows()) = d.dot(x0) + 1.0;
      qp::QpSolver bounded_solver(size.n, blocked.num_rows());
      const qp::QpResult rb = bounded_solver.Solve(blocked);
      if (rb.status == qp::QpStatus::kMaxIterations) continue;  // see the file comment
      ASSERT_EQ(rb.status, qp::QpStatus::kOptimal) << where << ": " << ToString(rb.status);
      const test::AlglibSolution a = test::SolveWithAlglib(blocked);
      if (a.termination_type <= 0) continue;
      const double fa = Objective(blocked, a.x);
      EXPECT_LE((rb.objective - fa) / std::max(1.0, std::abs(fa)), kObjectiveTolerance)
          << where << ": ours " << rb.objective << ", ALGLIB " << fa;
    }
  }
}

}  // namespace
}  // namespace reflex::ik::qp
