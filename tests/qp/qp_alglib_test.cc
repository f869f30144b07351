// Cross-check of QpSolver against an independent solver, ALGLIB's dense interior-point QP
// (package libalglib-dev), on the same random problems as the KKT test. ALGLIB is used in tests
// and benchmarks only.
//
// Tolerances, from ALGLIB's own stopping rule: minqpsetalgodenseipm(eps) stops when the primal
// and dual infeasibilities and the complementarity gap are below eps; we use eps = 1e-12. Every
// problem here has H ⪰ I (H = I + MᵀM / 2), so the objective is 1-strongly convex, and a point
// with duality gap ε is within sqrt(2ε) ≈ 1.4e-6 of the optimum. So x must agree to 1e-6
// relative (to max(1, |x|∞)), and the objective, whose error is of the order of the gap, to
// 1e-9 relative (to max(1, |f|)), which leaves room for the problem scale. In practice ALGLIB
// lands within about 1e-10 (x) and 1e-11 (f) of our solution.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ik/qp/qp_solver.h"
#include "tests/qp/alglib_qp.h"
#include "tests/qp/random_qp.h"

namespace reflex::ik::qp {
namespace {

constexpr double kXTolerance = 1e-6;
constexpr double kObjectiveTolerance = 1e-9;

using test::AlglibSolution;
using test::SolveWithAlglib;

double Objective(const qp::QpProblem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(p.H * x) + p.g.dot(x);
}

TEST(QpAlglibTest, SameOptimumOnThousandRandomProblems) {
  std::mt19937_64 rng(20240601);  // the same stream as the KKT test
  qp::QpSolver solver(20, 60);
  double worst_x = 0.0;
  double worst_f = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, test::RandomIkSpec(rng));
    const qp::QpResult r = solver.Solve(p);
    ASSERT_EQ(r.status, qp::QpStatus::kOptimal) << "trial " << trial;
    const AlglibSolution a = SolveWithAlglib(p);
    ASSERT_GT(a.termination_type, 0) << "ALGLIB failed on trial " << trial;
    const Eigen::VectorXd x = solver.x();
    const double dx =
        (x - a.x).lpNorm<Eigen::Infinity>() / std::max(1.0, x.lpNorm<Eigen::Infinity>());
    const double fa = Objective(p, a.x);
    const double df = std::abs(fa - r.objective) / std::max(1.0, std::abs(r.objective));
    EXPECT_LE(dx, kXTolerance) << "trial " << trial;
    EXPECT_LE(df, kObjectiveTolerance) << "trial " << trial;
    // Ours is the exact optimum up to round-off: ALGLIB's point may not be better by more than
    // its own feasibility slack allows.
    EXPECT_GE(fa, r.objective - kObjectiveTolerance * std::max(1.0, std::abs(r.objective)));
    worst_x = std::max(worst_x, dx);
    worst_f = std::max(worst_f, df);
  }
  RecordProperty("worst_x_difference", std::to_string(worst_x));
  RecordProperty("worst_objective_difference", std::to_string(worst_f));
}

TEST(QpAlglibTest, BothReportInfeasibleProblems) {
  std::mt19937_64 rng(77);
  qp::QpSolver solver(20, 60);
  for (int trial = 0; trial < 50; ++trial) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
    // Row 0 ≥ 1 + its largest value on the box |x| ≤ 10, together with the bound box |x| ≤ 10.
    p.lb.setConstant(-10.0);
    p.ub.setConstant(10.0);
    p.lbA(0) = 1.0 + 10.0 * p.A.row(0).cwiseAbs().sum();
    p.ubA(0) = std::numeric_limits<double>::infinity();
    EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kInfeasible) << "trial " << trial;
    EXPECT_LT(SolveWithAlglib(p).termination_type, 0) << "trial " << trial;
  }
}

}  // namespace
}  // namespace reflex::ik::qp
