#include "ik/qp/qp_solver.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "tests/qp/random_qp.h"

namespace reflex::ik::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Every KKT residual of an optimal solution must be below this (relative, see
// ComputeKktResiduals).
constexpr double kKktTol = 1e-9;

qp::KktResiduals Kkt(const qp::QpProblem& p, const qp::QpSolver& s) {
  return qp::ComputeKktResiduals(p, s.x(), s.y_rows(), s.y_bounds());
}

void ExpectKkt(const qp::QpProblem& p, const qp::QpSolver& s, const std::string& what = "") {
  const qp::KktResiduals k = Kkt(p, s);
  EXPECT_LE(k.stationarity, kKktTol) << what;
  EXPECT_LE(k.primal_feasibility, kKktTol) << what;
  EXPECT_LE(k.dual_feasibility, kKktTol) << what;
  EXPECT_LE(k.complementarity, kKktTol) << what;
}

double RelDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

// Nocedal & Wright, Numerical Optimization (2nd ed.), Example 16.2: an equality-constrained QP
// with x* = (2, −1, 1) and λ* = (3, −2) (their multipliers satisfy Hx + g = Aᵀλ, our convention).
qp::QpProblem NocedalWright162() {
  qp::QpProblem p;
  p.Resize(3, 2);
  p.H << 6, 2, 1, 2, 5, 2, 1, 2, 4;
  p.g << -8, -3, -3;
  p.A << 1, 0, 1, 0, 1, 1;
  p.lbA << 3, 0;
  p.ubA << 3, 0;
  return p;
}

// Nocedal & Wright Example 16.4: min (x1 − 1)² + (x2 − 2.5)² subject to x1 − 2x2 + 2 ≥ 0,
// −x1 − 2x2 + 6 ≥ 0, −x1 + 2x2 + 2 ≥ 0, x ≥ 0. Optimum x* = (1.4, 1.7), only the first row
// active with multiplier 0.8 (2(x* − (1, 2.5)) = (0.8, −1.6) = 0.8 · (1, −2)). In our form
// H = 2I, g = (−2, −5), so the objective is 0.8 − 7.25 = −6.45.
qp::QpProblem NocedalWright164() {
  qp::QpProblem p;
  p.Resize(2, 3);
  p.H << 2, 0, 0, 2;
  p.g << -2, -5;
  p.A << 1, -2, -1, -2, -1, 2;
  p.lbA << -2, -6, -2;
  p.lb << 0, 0;
  return p;
}

TEST(QpSolverTest, NocedalWright162) {
  const qp::QpProblem p = NocedalWright162();
  qp::QpSolver solver(3, 2);
  const qp::QpResult r = solver.Solve(p);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector3d(2, -1, 1)), 1e-13);
  EXPECT_LE(RelDiff(solver.y_rows(), Eigen::Vector2d(3, -2)), 1e-13);
  EXPECT_EQ(solver.active_set().rows[0], qp::QpSide::kEquality);
  EXPECT_EQ(solver.active_set().rows[1], qp::QpSide::kEquality);
  // ½xᵀHx + gᵀx at (2, −1, 1): ½·(6·4 + 5 + 4 + 2·(2·2·(−1) + 2·1 + 2·(−1)·1)) − 16 + 3 − 3.
  EXPECT_NEAR(r.objective, 0.5 * (24 + 5 + 4 + 2 * (-4 + 2 - 2)) - 16, 1e-12);
  ExpectKkt(p, solver);
}

TEST(QpSolverTest, NocedalWright164) {
  const qp::QpProblem p = NocedalWright164();
  qp::QpSolver solver(2, 3);
  const qp::QpResult r = solver.Solve(p);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector2d(1.4, 1.7)), 1e-14);
  EXPECT_NEAR(r.objective, -6.45, 1e-13);
  EXPECT_NEAR(solver.y_rows()(0), 0.8, 1e-14);
  EXPECT_EQ(solver.y_rows()(1), 0.0);
  EXPECT_EQ(solver.y_rows()(2), 0.0);
  EXPECT_EQ(solver.y_bounds().lpNorm<Eigen::Infinity>(), 0.0);
  EXPECT_EQ(solver.active_set().rows[0], qp::QpSide::kLower);
  EXPECT_EQ(solver.active_set().rows[1], qp::QpSide::kInactive);
  EXPECT_EQ(solver.active_set().bounds[0], qp::QpSide::kInactive);
  EXPECT_EQ(r.num_active, 1);
  ExpectKkt(p, solver);
}

// min ½|x|² − 3x1 − 3x2 subject to −1 ≤ x1 + x2 ≤ 2 and x1 ≤ 0.5. The unconstrained minimum
// (3, 3) violates both upper sides. With both active, x = (0.5, 1.5) and
// x − (3, 3) = (−2.5, −1.5) = y_row (1, 1) + y_b (1, 0) gives y_row = −1.5, y_b = −1: both ≤ 0,
// so the upper sides are rightly active. Objective ½(0.25 + 2.25) − 6 = −4.75.
TEST(QpSolverTest, HandDerivedUpperSides) {
  qp::QpProblem p;
  p.Resize(2, 1);
  p.H.setIdentity();
  p.g << -3, -3;
  p.A << 1, 1;
  p.lbA << -1;
  p.ubA << 2;
  p.ub << 0.5, kInf;
  qp::QpSolver solver(2, 1);
  const qp::QpResult r = solver.Solve(p);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector2d(0.5, 1.5)), 1e-14);
  EXPECT_NEAR(solver.y_rows()(0), -1.5, 1e-14);
  EXPECT_NEAR(solver.y_bounds()(0), -1.0, 1e-14);
  EXPECT_EQ(solver.y_bounds()(1), 0.0);
  EXPECT_NEAR(r.objective, -4.75, 1e-13);
  EXPECT_EQ(solver.active_set().rows[0], qp::QpSide::kUpper);
  EXPECT_EQ(solver.active_set().bounds[0], qp::QpSide::kUpper);
  EXPECT_EQ(solver.active_set().bounds[1], qp::QpSide::kInactive);
}

TEST(QpSolverTest, KktOnThousandsOfRandomFeasibleProblems) {
  std::mt19937_64 rng(20240601);
  qp::QpSolver solver(20, 60);
  int num_active_inequalities = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
    const qp::QpResult r = solver.Solve(p);
    ASSERT_EQ(r.status, qp::QpStatus::kOptimal) << "trial " << trial;
    ASSERT_LE(Kkt(p, solver).Max(), kKktTol) << "trial " << trial;
    EXPECT_FALSE(r.regularized);
    num_active_inequalities += r.num_active - spec.num_equalities - spec.num_fixed;
  }
  // The generator is meant to make inequalities active; make sure it does.
  EXPECT_GT(num_active_inequalities, 1500);
}

TEST(QpSolverTest, MultiplierSignConventionMatchesSides) {
  std::mt19937_64 rng(7);
  qp::QpSolver solver(20, 60);
  for (int trial = 0; trial < 200; ++trial) {
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, test::RandomIkSpec(rng));
    ASSERT_TRUE(solver.Solve(p).ok());
    const qp::QpWarmStart& as = solver.active_set();
    for (int i = 0; i < p.num_rows(); ++i) {
      if (as.rows[i] == qp::QpSide::kLower) {
        EXPECT_GE(solver.y_rows()(i), 0.0);
      }
      if (as.rows[i] == qp::QpSide::kUpper) {
        EXPECT_LE(solver.y_rows()(i), 0.0);
      }
      if (as.rows[i] == qp::QpSide::kInactive) {
        EXPECT_EQ(solver.y_rows()(i), 0.0);
      }
    }
    for (int j = 0; j < p.num_vars(); ++j) {
      if (as.bounds[j] == qp::QpSide::kLower) {
        EXPECT_GE(solver.y_bounds()(j), 0.0);
      }
      if (as.bounds[j] == qp::QpSide::kUpper) {
        EXPECT_LE(solver.y_bounds()(j), 0.0);
      }
      if (as.bounds[j] == qp::QpSide::kInactive) {
        EXPECT_EQ(solver.y_bounds()(j), 0.0);
      }
    }
  }
}

TEST(QpSolverTest, UnconstrainedAndInfiniteBounds) {
  std::mt19937_64 rng(3);
  test::RandomQpSpec spec;
  spec.n = 9;
  spec.m = 5;
  qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
  p.lbA.setConstant(-kInf);
  p.ubA.setConstant(kInf);
  p.lb.setConstant(-kInf);
  p.ub.setConstant(kInf);
  qp::QpSolver solver(9, 5);
  const qp::QpResult r = solver.Solve(p);
  ASSERT_TRUE(r.ok());
  const Eigen::VectorXd expected = -p.H.llt().solve(p.g);
  EXPECT_LE(RelDiff(solver.x(), expected), 1e-13);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.num_active, 0);
}

// ---------------------------------------------------------------------------------------------
// Unbounded and bounded semidefinite problems (see "Unboundedness" in qp_solver.h).

TEST(QpSolverTest, UnboundedProblemsHaveTheirOwnStatus) {
  struct Case {
    const char* what;
    qp::QpProblem p;
  };
  std::vector<Case> cases;
  qp::QpProblem p;
  p.Resize(2, 0);  // H = 0, g = (1, -2), nothing else: the case reflex_qp_replay called optimal
  p.g << 1, -2;
  cases.push_back({"H = 0, no constraint", p});
  p.H << 1, 0, 0, 0;  // curvature on x1 only; g pushes x2 to +inf
  p.g << 0, -1;
  cases.push_back({"semidefinite H, free null direction", p});
  p.lb << -kInf, 0;  // a lower bound on x2 does not stop x2 growing
  cases.push_back({"bound opening towards the null direction", p});
  qp::QpProblem q;
  q.Resize(2, 1);  // minimise x1 subject to x1 + x2 >= 0: along (-1, 1) forever
  q.g << 1, 0;
  q.A << 1, 1;
  q.lbA << 0;
  cases.push_back({"row opening towards (-1, 1)", q});
  qp::QpProblem e;
  e.Resize(3, 1);  // an equality x1 = x2 and g = (-1, -1, 0): along (1, 1, 0)
  e.H(2, 2) = 1.0;
  e.g << -1, -1, 0;
  e.A << 1, -1, 0;
  e.lbA << 0;
  e.ubA << 0;
  cases.push_back({"along an equality", e});
  qp::QpSolver solver(3, 1);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const qp::QpResult r = solver.Solve(c.p);
    EXPECT_EQ(r.status, qp::QpStatus::kUnbounded) << ToString(r.status);
    EXPECT_FALSE(r.ok());
    EXPECT_TRUE(r.regularized);
    EXPECT_TRUE(solver.x().allFinite());
    // The returned x is feasible (the regularised minimiser).
    EXPECT_LE(Kkt(c.p, solver).primal_feasibility, 1e-12);
  }
  EXPECT_STREQ(ToString(qp::QpStatus::kUnbounded), "unbounded");
}

TEST(QpSolverTest, BoundedSemidefiniteProblemsStayOptimal) {
  qp::QpSolver solver(2, 1);
  qp::QpProblem p;
  p.Resize(2, 0);  // H = 0, g = (1, -2), -1 <= x <= 1: the corner (-1, 1)
  p.g << 1, -2;
  p.lb << -1, -1;
  p.ub << 1, 1;
  qp::QpResult r = solver.Solve(p);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_EQ(solver.x()(0), -1.0);
  EXPECT_EQ(solver.x()(1), 1.0);
  p.H << 1, 0, 0, 0;  // the null direction x2 blocked by the bound x2 >= 0 against g = (0, 1)
  p.g << 0, 1;
  p.lb << -kInf, 0;
  p.ub << kInf, kInf;
  r = solver.Solve(p);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_NEAR(solver.x()(1), 0.0, 1e-15);
  qp::QpProblem q;
  q.Resize(2, 1);  // minimise x1 + x2 subject to x1 + x2 >= 0: flat along (1, -1), bounded below
  q.g << 1, 1;
  q.A << 1, 1;
  q.lbA << 0;
  r = solver.Solve(q);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_NEAR(r.objective, 0.0, 1e-12);
  // g in the range of H: the minimiser exists and the regularisation hardly moves it.
  qp::QpProblem h;
  h.Resize(2, 0);
  h.H << 1, 1, 1, 1;
  h.g << -1, -1;
  r = solver.Solve(h);
  ASSERT_EQ(r.status, qp::QpStatus::kOptimal);
  EXPECT_TRUE(r.regularized);
  EXPECT_NEAR(r.objective, -0.5, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Infeasible, non-convex, invalid.

TEST(QpSolverTest, ContradictoryBoundAndRowIsInfeasible) {
  qp::QpProblem p;
  p.Resize(2, 1);
  p.H.setIdentity();
  p.ub << 0, kInf;  // x1 ≤ 0
  p.A << 1, 0;      // but x1 ≥ 1
  p.lbA << 1;
  qp::QpSolver solver(2, 1);
  const qp::QpResult r = solver.Solve(p);
  EXPECT_EQ(r.status, qp::QpStatus::kInfeasible);
  EXPECT_TRUE(solver.x().allFinite());
  EXPECT_TRUE(std::isfinite(r.objective));
}

TEST(QpSolverTest, ContradictoryRowsAreInfeasible) {
  qp::QpProblem p;
  p.Resize(3, 2);
  p.H.setIdentity();
  p.g << 1, -2, 0.5;
  p.A << 1, 1, 0, 2, 2, 0;  // x1 + x2 ≥ 3 and 2x1 + 2x2 ≤ 2
  p.lbA << 3, -kInf;
  p.ubA << kInf, 2;
  qp::QpSolver solver(3, 2);
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kInfeasible);
  EXPECT_TRUE(solver.x().allFinite());
}

TEST(QpSolverTest, InfeasibleThroughSeveralConstraints) {
  // x1 ≥ 1, x2 ≥ 1 (bounds) and x1 + x2 ≤ 1.5 (row): only a combination proves it.
  qp::QpProblem p;
  p.Resize(2, 1);
  p.H.setIdentity();
  p.lb << 1, 1;
  p.A << 1, 1;
  p.ubA << 1.5;
  qp::QpSolver solver(2, 1);
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kInfeasible);
}

TEST(QpSolverTest, InconsistentEqualitiesAreInfeasible) {
  qp::QpProblem p;
  p.Resize(3, 2);
  p.H.setIdentity();
  p.A << 1, 1, 0, 1, 1, 0;
  p.lbA << 1, 2;
  p.ubA << 1, 2;
  qp::QpSolver solver(3, 2);
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kInfeasible);
  EXPECT_TRUE(solver.x().allFinite());
}

TEST(QpSolverTest, TooManyIndependentEqualitiesInconsistentIsInfeasible) {
  // 3 equalities in 2 variables: the third is implied by the first two and contradicts them.
  qp::QpProblem p;
  p.Resize(2, 3);
  p.H.setIdentity();
  p.A << 1, 0, 0, 1, 1, 1;
  p.lbA << 1, 1, 3;
  p.ubA = p.lbA;
  qp::QpSolver solver(2, 3);
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kInfeasible);
  p.lbA(2) = p.ubA(2) = 2;  // now consistent
  const qp::QpResult r = solver.Solve(p);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector2d(1, 1)), 1e-14);
  ExpectKkt(p, solver);
}

TEST(QpSolverTest, IndefiniteHessianIsNotConvex) {
  qp::QpProblem p;
  p.Resize(2, 0);
  p.H << 1, 0, 0, -1;
  qp::QpSolver solver(2, 0);
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kNotConvex);
  EXPECT_EQ(solver.x().lpNorm<Eigen::Infinity>(), 0.0);
  // A negative eigenvalue hidden by off-diagonal terms: eigenvalues 1 ± 1.001.
  p.H << 1, 1.001, 1.001, 1;
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kNotConvex);
  // Slightly negative but beyond the tolerance (1e-11 relative).
  p.H << 1, 0, 0, -1e-8;
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kNotConvex);
}

TEST(QpSolverTest, NaNInputIsInvalid) {
  const qp::QpProblem base = NocedalWright164();
  qp::QpSolver solver(2, 3);
  std::vector<qp::QpProblem> bad(7, base);
  bad[0].H(0, 1) = kNaN;
  bad[1].g(1) = kNaN;
  bad[2].A(2, 0) = kNaN;
  bad[3].lbA(0) = kNaN;
  bad[4].ubA(1) = kNaN;
  bad[5].lb(0) = kNaN;
  bad[6].ub(1) = kNaN;
  for (const qp::QpProblem& p : bad) {
    std::string error;
    EXPECT_FALSE(p.Validate(&error));
    EXPECT_FALSE(error.empty());
    const qp::QpResult r = solver.Solve(p);
    EXPECT_EQ(r.status, qp::QpStatus::kInvalidInput) << error;
    EXPECT_EQ(solver.x().size(), 2);
    EXPECT_TRUE(solver.x().allFinite());
    EXPECT_FALSE(std::isnan(r.objective));
  }
}

TEST(QpSolverTest, ValidateReportsSizesAndOrder) {
  qp::QpProblem p = NocedalWright164();
  std::string error;
  EXPECT_TRUE(p.Validate(&error));
  EXPECT_TRUE(error.empty());
  p.lb(1) = 2;
  p.ub(1) = 1;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("lb(1)"), std::string::npos) << error;
  p = NocedalWright164();
  p.lbA(2) = 5;
  p.ubA(2) = 4;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("lbA(2)"), std::string::npos) << error;
  p = NocedalWright164();
  p.A.resize(3, 3);
  p.A.setZero();
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_EQ(error, "A is 3 x 3 (expected 3 x 2)");
  p = NocedalWright164();
  p.H(0, 1) = 1.0;  // not symmetric
  EXPECT_FALSE(p.Validate(&error));
  p = NocedalWright164();
  p.lb(0) = kInf;
  EXPECT_FALSE(p.Validate(&error));
  qp::QpSolver solver(2, 3);
  EXPECT_EQ(solver.Solve(p).status, qp::QpStatus::kInvalidInput);
}

TEST(QpSolverTest, ProblemLargerThanReservedIsInvalid) {
  qp::QpSolver solver(2, 2);
  EXPECT_EQ(solver.Solve(NocedalWright162()).status, qp::QpStatus::kInvalidInput);  // n = 3
  EXPECT_EQ(solver.Solve(NocedalWright164()).status, qp::QpStatus::kInvalidInput);  // m = 3
  solver.Reserve(3, 3);
  EXPECT_TRUE(solver.Solve(NocedalWright164()).ok());
}

TEST(QpSolverTest, OptionsAreValidated) {
  qp::QpSolverOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.regularization = 1e-12;  // below convexity_tolerance
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_FALSE(error.empty());
  EXPECT_THROW(qp::QpSolver(3, 3, o), std::exception);
  o = qp::QpSolverOptions();
  o.feasibility_tolerance = kNaN;
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_THROW(qp::QpSolver(0, 3), std::exception);
}

TEST(QpSolverTest, IterationLimit) {
  std::mt19937_64 rng(11);
  test::RandomQpSpec spec;
  spec.n = 15;
  spec.m = 50;
  const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
  qp::QpSolver solver(15, 50);
  const qp::QpResult full = solver.Solve(p);
  ASSERT_TRUE(full.ok());
  ASSERT_GE(full.iterations, 3);
  qp::QpSolverOptions o;
  o.max_iterations = full.iterations - 1;
  solver.set_options(o);
  const qp::QpResult cut = solver.Solve(p);
  EXPECT_EQ(cut.status, qp::QpStatus::kMaxIterations);
  EXPECT_EQ(cut.iterations, full.iterations - 1);
  EXPECT_TRUE(solver.x().allFinite());
  o.max_iterations = full.iterations;
  solver.set_options(o);
  EXPECT_TRUE(solver.Solve(p).ok());
}

// ---------------------------------------------------------------------------------------------
// Degenerate input.

// Solves `p` and `reference` (the same problem without the degeneracy) and expects the same x.
void ExpectSameSolution(const qp::QpProblem& p, const qp::QpProblem& reference,
                        double tol = 1e-10) {
  qp::QpSolver a(std::max(p.num_vars(), 1), std::max(p.num_rows(), 1));
  qp::QpSolver b(std::max(reference.num_vars(), 1), std::max(reference.num_rows(), 1));
  const qp::QpResult ra = a.Solve(p);
  const qp::QpResult rb = b.Solve(reference);
  ASSERT_EQ(rb.status, qp::QpStatus::kOptimal);
  ASSERT_EQ(ra.status, qp::QpStatus::kOptimal);
  EXPECT_LE(RelDiff(a.x(), b.x()), tol);
  EXPECT_NEAR(ra.objective, rb.objective, tol * std::max(1.0, std::abs(rb.objective)));
  ExpectKkt(p, a);
}

// `p` with its rows `rows` appended again (scaled by `scale`, bounds too).
qp::QpProblem WithRepeatedRows(const qp::QpProblem& p, const std::vector<int>& rows,
                               double scale = 1.0) {
  qp::QpProblem q = p;
  const int m = p.num_rows();
  const int extra = static_cast<int>(rows.size());
  q.A.conservativeResize(m + extra, Eigen::NoChange);
  q.lbA.conservativeResize(m + extra);
  q.ubA.conservativeResize(m + extra);
  for (int e = 0; e < extra; ++e) {
    q.A.row(m + e) = scale * p.A.row(rows[e]);
    q.lbA(m + e) = scale > 0 ? scale * p.lbA(rows[e]) : scale * p.ubA(rows[e]);
    q.ubA(m + e) = scale > 0 ? scale * p.ubA(rows[e]) : scale * p.lbA(rows[e]);
  }
  return q;
}

TEST(QpSolverTest, DuplicatedInequalityRows) {
  std::mt19937_64 rng(21);
  qp::QpSolver solver(20, 60);
  for (int trial = 0; trial < 50; ++trial) {
    test::RandomQpSpec spec = test::RandomIkSpec(rng);
    spec.m = std::min(spec.m, 30);
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
    // Duplicate the rows active at the optimum (and a few others), once as is and once negated.
    ASSERT_TRUE(solver.Solve(p).ok());
    std::vector<int> rows;
    for (int i = 0; i < p.num_rows(); ++i) {
      if (solver.active_set().rows[i] != qp::QpSide::kInactive || i % 3 == 0) rows.push_back(i);
    }
    ExpectSameSolution(WithRepeatedRows(p, rows), p);
    ExpectSameSolution(WithRepeatedRows(p, rows, -2.0), p);
  }
}

TEST(QpSolverTest, DuplicatedEqualities) {
  qp::QpProblem p = NocedalWright162();
  ExpectSameSolution(WithRepeatedRows(p, {0, 1, 0}), p, 1e-13);
  ExpectSameSolution(WithRepeatedRows(p, {1}, -3.0), p, 1e-13);
  qp::QpProblem inconsistent = WithRepeatedRows(p, {1});
  inconsistent.lbA(2) = inconsistent.ubA(2) = 0.5;
  qp::QpSolver solver(3, 3);
  EXPECT_EQ(solver.Solve(inconsistent).status, qp::QpStatus::kInfeasible);
}

TEST(QpSolverTest, LinearlyDependentInequalityRows) {
  // Row 2 = row 0 + row 1, with bounds that make all three active together.
  qp::QpProblem p;
  p.Resize(3, 3);
  p.H.setIdentity();
  p.g << -5, -5, -5;
  p.A << 1, 0, 0, 0, 1, 0, 1, 1, 0;
  p.ubA << 1, 1, 2;
  qp::QpSolver solver(3, 3);
  const qp::QpResult r = solver.Solve(p);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector3d(1, 1, 5)), 1e-13);
  ExpectKkt(p, solver);
}

// The translational and rotational Jacobian rows of a 7-joint arm at a singularity: six rows
// of rank five (the last row is a combination of two others).
qp::QpProblem SingularIkProblem(bool consistent) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  qp::QpProblem p;
  p.Resize(7, 6);
  p.H.setIdentity();
  for (int j = 0; j < 7; ++j) p.g(j) = normal(rng);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 7; ++j) p.A(i, j) = normal(rng);
  }
  p.A.row(5) = 0.3 * p.A.row(1) - 1.7 * p.A.row(4);
  Eigen::VectorXd qdot(7);
  for (int j = 0; j < 7; ++j) qdot(j) = normal(rng);
  p.lbA = p.A * qdot;
  if (!consistent) p.lbA(5) += 1e-3;
  p.ubA = p.lbA;
  p.lb.setConstant(-2.0);
  p.ub.setConstant(2.0);
  return p;
}

TEST(QpSolverTest, RankDeficientEqualitiesConsistent) {
  const qp::QpProblem p = SingularIkProblem(true);
  qp::QpProblem reference = p;  // the first five rows only
  reference.A.conservativeResize(5, Eigen::NoChange);
  reference.lbA.conservativeResize(5);
  reference.ubA.conservativeResize(5);
  ExpectSameSolution(p, reference, 1e-12);
  qp::QpSolver solver(7, 6);
  ASSERT_TRUE(solver.Solve(p).ok());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(solver.active_set().rows[i], qp::QpSide::kEquality);
}

TEST(QpSolverTest, RankDeficientEqualitiesInconsistent) {
  qp::QpSolver solver(7, 6);
  const qp::QpResult r = solver.Solve(SingularIkProblem(false));
  EXPECT_EQ(r.status, qp::QpStatus::kInfeasible);
  EXPECT_TRUE(solver.x().allFinite());
}

TEST(QpSolverTest, FixedVariables) {
  std::mt19937_64 rng(8);
  qp::QpSolver solver(20, 60);
  for (int trial = 0; trial < 50; ++trial) {
    test::RandomQpSpec spec = test::RandomIkSpec(rng);
    spec.num_fixed = 3;
    spec.num_equalities = std::min(spec.num_equalities, spec.n - 5);
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
    ASSERT_TRUE(solver.Solve(p).ok());
    for (int j = spec.n - 3; j < spec.n; ++j) {
      EXPECT_NEAR(solver.x()(j), p.lb(j), 1e-12 * (1 + std::abs(p.lb(j))));
      EXPECT_EQ(solver.active_set().bounds[j], qp::QpSide::kEquality);
    }
    ExpectKkt(p, solver);
  }
}

TEST(QpSolverTest, BadlyScaledRows) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0);
  qp::QpSolver solver(20, 60);
  for (int trial = 0; trial < 200; ++trial) {
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, test::RandomIkSpec(rng));
    qp::QpProblem scaled = p;
    for (int i = 0; i < p.num_rows(); ++i) {
      const double s = std::pow(10.0, exponent(rng));
      scaled.A.row(i) *= s;
      scaled.lbA(i) *= s;
      scaled.ubA(i) *= s;
    }
    ASSERT_TRUE(solver.Solve(p).ok());
    const Eigen::VectorXd x = solver.x();
    const qp::QpResult r = solver.Solve(scaled);
    ASSERT_TRUE(r.ok()) << "trial " << trial;
    EXPECT_LE(RelDiff(solver.x(), x), 1e-9) << "trial " << trial;
    ASSERT_LE(Kkt(scaled, solver).Max(), kKktTol) << "trial " << trial;
  }
}

TEST(QpSolverTest, AllZeroRow) {
  const qp::QpProblem p = NocedalWright164();
  qp::QpProblem with_zero = p;
  with_zero.A.conservativeResize(4, Eigen::NoChange);
  with_zero.A.row(3).setZero();
  with_zero.lbA.conservativeResize(4);
  with_zero.ubA.conservativeResize(4);
  for (const auto& [lo, hi] : {std::pair{-1.0, 1.0}, {0.0, 0.0}, {-kInf, 0.0}, {0.0, kInf}}) {
    with_zero.lbA(3) = lo;
    with_zero.ubA(3) = hi;
    ExpectSameSolution(with_zero, p, 1e-14);
  }
  qp::QpSolver solver(2, 4);
  for (const auto& [lo, hi] : {std::pair{0.5, 1.0}, {-2.0, -1.0}, {1.0, 1.0}, {1e-3, kInf}}) {
    with_zero.lbA(3) = lo;
    with_zero.ubA(3) = hi;
    EXPECT_EQ(solver.Solve(with_zero).status, qp::QpStatus::kInfeasible) << lo << " " << hi;
    EXPECT_TRUE(solver.x().allFinite());
  }
}

TEST(QpSolverTest, SemidefiniteHessianIsRegularized) {
  // min ½x1² − x1 − x2 subject to x2 ≤ 1: H = diag(1, 0), optimum (1, 1), objective −1.5.
  qp::QpProblem p;
  p.Resize(2, 0);
  p.H << 1, 0, 0, 0;
  p.g << -1, -1;
  p.ub << kInf, 1;
  qp::QpSolver solver(2, 0);
  const qp::QpResult r = solver.Solve(p);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.regularized);
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector2d(1, 1)), 1e-9);
  EXPECT_NEAR(r.objective, -1.5, 1e-9);
  ExpectKkt(p, solver);
  // A zero Hessian (a linear program) with a bounded optimum: min −x1 − x2 on the unit box
  // intersected with x1 + x2 ≤ 1.5: objective −1.5.
  qp::QpProblem lp;
  lp.Resize(2, 1);
  lp.g << -1, -1;
  lp.lb << 0, 0;
  lp.ub << 1, 1;
  lp.A << 1, 1;
  lp.ubA << 1.5;
  qp::QpSolver lp_solver(2, 1);
  const qp::QpResult lr = lp_solver.Solve(lp);
  ASSERT_TRUE(lr.ok());
  EXPECT_TRUE(lr.regularized);
  EXPECT_NEAR(lr.objective, -1.5, 1e-9);
  ExpectKkt(lp, lp_solver);
  // A tiny negative eigenvalue within the tolerance counts as semidefinite.
  p.H << 1, 0, 0, -1e-13;
  const qp::QpResult rn = solver.Solve(p);
  ASSERT_TRUE(rn.ok());
  EXPECT_TRUE(rn.regularized);
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector2d(1, 1)), 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Warm start.

// A sequence of slowly changing IK-like problems: the base problem with g, the row bounds and
// the variable bounds drifting by a few percent per tick.
std::vector<qp::QpProblem> SlowSequence(std::mt19937_64& rng, const test::RandomQpSpec& spec,
                                        int ticks) {
  const qp::QpProblem base = test::MakeRandomFeasibleQp(rng, spec);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd dg(spec.n), db(spec.m);
  for (int j = 0; j < spec.n; ++j) dg(j) = normal(rng);
  for (int i = 0; i < spec.m; ++i) db(i) = normal(rng);
  std::vector<qp::QpProblem> out;
  for (int t = 0; t < ticks; ++t) {
    qp::QpProblem p = base;
    const double phase = 0.02 * t;
    p.g += 0.5 * std::sin(phase) * dg;
    for (int i = 0; i < spec.m; ++i) {
      // Shift both sides together, so equalities stay equalities and feasibility is kept
      // for slacks larger than the shift.
      const double shift = 0.02 * std::sin(phase + i) * db(i);
      p.lbA(i) += shift;
      p.ubA(i) += shift;
    }
    out.push_back(p);
  }
  return out;
}

TEST(QpSolverTest, WarmStartSameOptimumInFewerIterations) {
  std::mt19937_64 rng(99);
  for (int sequence = 0; sequence < 10; ++sequence) {
    test::RandomQpSpec spec;
    spec.n = sequence % 2 == 0 ? 7 : 13;
    spec.m = 6 + 4 * sequence;
    spec.num_equalities = 6 - (sequence % 2 == 0 ? 2 : 0);
    const std::vector<qp::QpProblem> ticks = SlowSequence(rng, spec, 100);
    qp::QpSolver cold(spec.n, spec.m);
    qp::QpSolver warm(spec.n, spec.m);
    int cold_iterations = 0;
    int warm_iterations = 0;
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      const qp::QpResult rc = cold.Solve(ticks[t]);
      // Warm start from the solver's own previous active set (aliasing is allowed).
      const qp::QpResult rw = warm.Solve(ticks[t], t == 0 ? nullptr : &warm.active_set());
      if (rc.status == qp::QpStatus::kInfeasible) {
        EXPECT_EQ(rw.status, qp::QpStatus::kInfeasible);
        continue;
      }
      ASSERT_EQ(rc.status, qp::QpStatus::kOptimal);
      ASSERT_EQ(rw.status, qp::QpStatus::kOptimal) << "tick " << t;
      EXPECT_LE(RelDiff(warm.x(), cold.x()), 1e-10) << "tick " << t;
      EXPECT_NEAR(rw.objective, rc.objective, 1e-10 * std::max(1.0, std::abs(rc.objective)));
      ASSERT_LE(Kkt(ticks[t], warm).Max(), kKktTol);
      cold_iterations += rc.iterations;
      warm_iterations += rw.iterations;
    }
    EXPECT_LT(warm_iterations, cold_iterations) << "sequence " << sequence;
    EXPECT_GT(cold_iterations, 0);
  }
}

TEST(QpSolverTest, WarmStartAfterInfeasibleProblem) {
  std::mt19937_64 rng(1234);
  qp::QpSolver solver(20, 60);
  qp::QpSolver reference(20, 60);
  for (int trial = 0; trial < 100; ++trial) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    const qp::QpProblem feasible = test::MakeRandomFeasibleQp(rng, spec);
    ASSERT_TRUE(solver.Solve(feasible).ok());
    // Next tick: two rows contradict each other (row 0 pushed beyond row 1's opposite side).
    qp::QpProblem infeasible = feasible;
    infeasible.A.row(0) = infeasible.A.row(spec.m - 1);
    infeasible.lbA(0) = 1.0 + feasible.A.row(spec.m - 1).cwiseAbs().sum() * 10.0;
    infeasible.ubA(0) = kInf;
    infeasible.ubA(spec.m - 1) = 0.0;
    infeasible.lbA(spec.m - 1) = std::min(infeasible.lbA(spec.m - 1), 0.0);
    const qp::QpResult ri = solver.Solve(infeasible, &solver.active_set());
    ASSERT_EQ(ri.status, qp::QpStatus::kInfeasible) << "trial " << trial;
    const qp::QpWarmStart after_infeasible = solver.active_set();
    // The tick after: feasible again (slightly changed), warm-started from the failure.
    qp::QpProblem next = feasible;
    next.g *= 1.01;
    const qp::QpResult rn = solver.Solve(next, &after_infeasible);
    const qp::QpResult rr = reference.Solve(next);
    ASSERT_EQ(rr.status, qp::QpStatus::kOptimal);
    ASSERT_EQ(rn.status, qp::QpStatus::kOptimal) << "trial " << trial;
    EXPECT_LE(RelDiff(solver.x(), reference.x()), 1e-10);
    ASSERT_LE(Kkt(next, solver).Max(), kKktTol);
  }
}

TEST(QpSolverTest, ArbitraryWarmStartsGiveTheColdOptimum) {
  std::mt19937_64 rng(4321);
  std::uniform_int_distribution<int> side(0, 3);
  qp::QpSolver solver(20, 60);
  qp::QpSolver reference(20, 60);
  for (int trial = 0; trial < 300; ++trial) {
    const qp::QpProblem p = test::MakeRandomFeasibleQp(rng, test::RandomIkSpec(rng));
    qp::QpWarmStart garbage;
    for (int i = 0; i < p.num_rows(); ++i)
      garbage.rows.push_back(static_cast<qp::QpSide>(side(rng)));
    for (int j = 0; j < p.num_vars(); ++j) {
      garbage.bounds.push_back(static_cast<qp::QpSide>(side(rng)));
    }
    const qp::QpResult rr = reference.Solve(p);
    const qp::QpResult rg = solver.Solve(p, &garbage);
    ASSERT_EQ(rr.status, qp::QpStatus::kOptimal);
    ASSERT_EQ(rg.status, qp::QpStatus::kOptimal) << "trial " << trial;
    EXPECT_LE(RelDiff(solver.x(), reference.x()), 1e-10) << "trial " << trial;
    // The exact optimal active set as warm start: no iteration at all.
    const qp::QpResult again = solver.Solve(p, &reference.active_set());
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again.iterations, 0) << "trial " << trial;
    EXPECT_LE(RelDiff(solver.x(), reference.x()), 1e-10);
  }
}

TEST(QpSolverTest, WarmStartOfWrongSizeIsIgnored) {
  const qp::QpProblem p = NocedalWright164();
  qp::QpSolver solver(3, 3);
  qp::QpWarmStart wrong;
  wrong.rows.assign(2, qp::QpSide::kUpper);
  wrong.bounds.assign(2, qp::QpSide::kUpper);
  const qp::QpResult r = solver.Solve(p, &wrong);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.initial_active, 0);
  EXPECT_LE(RelDiff(solver.x(), Eigen::Vector2d(1.4, 1.7)), 1e-14);
}

}  // namespace
}  // namespace reflex::ik::qp

namespace reflex::ik::qp {
namespace {

// A view of the first m rows of a larger problem (the controller's storage) is solved exactly
// as the compact m-row problem and as the problem padded with all-zero rows of infinite bounds:
// the zero rows are ignored, the others are processed in the same order, so the three give
// bitwise the same x, iterations and active set, cold and warm. Random IK-like problems with
// equalities, two-sided rows and bounds.
TEST(QpSolverTest, ViewOfTheFirstRowsSolvesLikeTheCompactAndThePaddedProblem) {
  std::mt19937_64 rng(77);
  constexpr int kStorageRows = 70;
  qp::QpSolver compact_solver(20, kStorageRows), view_solver(20, kStorageRows),
      padded_solver(20, kStorageRows);
  int optimal = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    const qp::QpProblem compact = test::MakeRandomFeasibleQp(rng, spec);
    const int n = compact.num_vars(), m = compact.num_rows();
    qp::QpProblem storage;  // compact in its first m rows, garbage after them
    storage.Resize(n, kStorageRows);
    storage.H = compact.H;
    storage.g = compact.g;
    storage.lb = compact.lb;
    storage.ub = compact.ub;
    storage.A.setConstant(std::numeric_limits<double>::quiet_NaN());
    storage.A.topRows(m) = compact.A;
    storage.lbA.head(m) = compact.lbA;
    storage.ubA.head(m) = compact.ubA;
    qp::QpProblem padded = storage;  // zero rows of infinite bounds after the first m
    padded.A.bottomRows(kStorageRows - m).setZero();
    padded.lbA.tail(kStorageRows - m).setConstant(-kInf);
    padded.ubA.tail(kStorageRows - m).setConstant(kInf);
    const qp::QpProblemView view(storage, m);
    ASSERT_EQ(view.num_rows(), m);
    ASSERT_EQ(view.num_vars(), n);
    for (int pass = 0; pass < 2; ++pass) {  // cold, then warm from each one's own active set
      const bool warm = pass == 1;
      const qp::QpWarmStart compact_ws = compact_solver.active_set();
      const qp::QpWarmStart view_ws = view_solver.active_set();
      const qp::QpWarmStart padded_ws = padded_solver.active_set();
      const qp::QpResult a = compact_solver.Solve(compact, warm ? &compact_ws : nullptr);
      const qp::QpResult b = view_solver.Solve(view, warm ? &view_ws : nullptr);
      const qp::QpResult c = padded_solver.Solve(padded, warm ? &padded_ws : nullptr);
      ASSERT_EQ(a.status, b.status) << "trial " << trial;
      ASSERT_EQ(a.status, c.status) << "trial " << trial;
      EXPECT_EQ(a.iterations, b.iterations) << "trial " << trial;
      EXPECT_EQ(a.iterations, c.iterations) << "trial " << trial;
      EXPECT_TRUE(compact_solver.x() == view_solver.x()) << "trial " << trial;
      EXPECT_TRUE(compact_solver.x() == padded_solver.x()) << "trial " << trial;
      EXPECT_TRUE(compact_solver.y_rows() == view_solver.y_rows()) << "trial " << trial;
      EXPECT_TRUE(compact_solver.y_rows() == padded_solver.y_rows().head(m)) << "trial " << trial;
      EXPECT_TRUE(compact_solver.active_set().rows == view_solver.active_set().rows);
      optimal += a.ok();
    }
  }
  EXPECT_GT(optimal, 550);  // feasible by construction: optimal, so the comparison has teeth
}

// The factorisation of H is reused when the next problem has bitwise the same H (a controller's
// constant cost): the result must be bitwise that of a fresh solver, whatever came between
// (other H, other sizes, a regularised or non-convex H, new options), cold and warm.
TEST(QpSolverTest, ReusedFactorisationGivesBitwiseTheFreshResult) {
  std::mt19937_64 rng(91);
  qp::QpSolver reusing(20, 60);
  int reused = 0;
  qp::QpProblem previous;
  for (int trial = 0; trial < 400; ++trial) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
    const int kind = trial % 5;
    if (kind != 0 && previous.num_vars() > 0) {
      // The previous H with new rows, bounds and g (feasible: x = 0 satisfies the rows here).
      test::RandomQpSpec same = spec;
      same.n = previous.num_vars();
      p = test::MakeRandomFeasibleQp(rng, same);
      p.H = previous.H;
      ++reused;
    }
    if (kind == 3) p.H(0, 0) = 0.0, p.H.row(0).setZero(), p.H.col(0).setZero();  // semidefinite
    if (kind == 4 && trial % 10 == 4) {
      qp::QpSolverOptions o;
      o.max_iterations = 500;
      reusing.set_options(o);
    }
    const qp::QpWarmStart warm = reusing.active_set();
    const bool sizes_match = static_cast<int>(warm.rows.size()) == p.num_rows() &&
                             static_cast<int>(warm.bounds.size()) == p.num_vars();
    for (const qp::QpWarmStart* ws :
         {static_cast<const qp::QpWarmStart*>(nullptr), sizes_match ? &warm : nullptr}) {
      qp::QpSolver fresh(20, 60, reusing.options());
      const qp::QpResult a = reusing.Solve(p, ws);
      const qp::QpResult b = fresh.Solve(p, ws);
      ASSERT_EQ(a.status, b.status) << "trial " << trial;
      EXPECT_EQ(a.iterations, b.iterations) << "trial " << trial;
      EXPECT_EQ(a.regularized, b.regularized) << "trial " << trial;
      EXPECT_TRUE(reusing.x() == fresh.x()) << "trial " << trial;
      EXPECT_TRUE(reusing.y_rows() == fresh.y_rows()) << "trial " << trial;
      EXPECT_TRUE(reusing.y_bounds() == fresh.y_bounds()) << "trial " << trial;
    }
    previous = p;
  }
  EXPECT_GT(reused, 300);
}

// The block installation of a warm start (QpSolverOptions::install_in_block, the default) and
// the Givens installation before it, each warm-started from its own previous active set over
// slowly changing sequences (H constant or changing every tick; some with a duplicated
// inequality row, whose dependence sends the block installation back to the Givens phases):
// the same statuses, iterations and active sets, and the same solutions and multipliers to
// 1e-12 relative.
TEST(QpSolverTest, BlockInstallationMatchesTheGivensInstallation) {
  std::mt19937_64 rng(2412);
  qp::QpSolverOptions givens_options;
  givens_options.install_in_block = false;
  double worst_dx = 0.0;
  double worst_dy = 0.0;
  int solves = 0;
  int duplicated = 0;
  for (int sequence = 0; sequence < 60; ++sequence) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    std::vector<qp::QpProblem> ticks = SlowSequence(rng, spec, 40);
    const bool changing_h = sequence % 2 == 1;
    const bool duplicate = sequence % 3 == 2 && spec.m - 2 >= spec.num_equalities;
    duplicated += duplicate ? 1 : 0;
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      qp::QpProblem& p = ticks[t];
      if (changing_h) {
        p.H.diagonal().array() += 0.2 * (1.0 + std::sin(0.1 * static_cast<double>(t)));
      }
      if (duplicate) {
        p.A.row(spec.m - 1) = p.A.row(spec.m - 2);
        p.lbA(spec.m - 1) = p.lbA(spec.m - 2);
        p.ubA(spec.m - 1) = p.ubA(spec.m - 2);
      }
    }
    qp::QpSolver givens(spec.n, spec.m, givens_options);
    qp::QpSolver block(spec.n, spec.m);
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      const std::string what =
          "sequence " + std::to_string(sequence) + " tick " + std::to_string(t);
      const qp::QpResult a = givens.Solve(ticks[t], t == 0 ? nullptr : &givens.active_set());
      const qp::QpResult b = block.Solve(ticks[t], t == 0 ? nullptr : &block.active_set());
      ASSERT_EQ(a.status, b.status) << what;
      EXPECT_EQ(a.iterations, b.iterations) << what;
      EXPECT_EQ(a.initial_active, b.initial_active) << what;
      ASSERT_TRUE(givens.active_set().rows == block.active_set().rows) << what;
      ASSERT_TRUE(givens.active_set().bounds == block.active_set().bounds) << what;
      const double dx = RelDiff(block.x(), givens.x());
      const double dy = std::max(RelDiff(block.y_rows(), givens.y_rows()),
                                 RelDiff(block.y_bounds(), givens.y_bounds()));
      EXPECT_LE(dx, 1e-12) << what;
      EXPECT_LE(dy, 1e-12) << what;
      worst_dx = std::max(worst_dx, dx);
      worst_dy = std::max(worst_dy, dy);
      ++solves;
    }
  }
  EXPECT_GT(duplicated, 10);
  std::printf("block vs Givens installation: %d solves, max relative |dx| %.3g, |dy| %.3g\n",
              solves, worst_dx, worst_dy);
}

TEST(QpSolverTest, ViewRowCountIsClampedIntoTheStorage) {
  qp::QpProblem p;
  p.Resize(3, 5);
  EXPECT_EQ(qp::QpProblemView(p, 2).num_rows(), 2);
  EXPECT_EQ(qp::QpProblemView(p, 0).num_rows(), 0);
  EXPECT_EQ(qp::QpProblemView(p, 9).num_rows(), 5);
  EXPECT_EQ(qp::QpProblemView(p, -1).num_rows(), 0);
  EXPECT_EQ(qp::QpProblemView(p).num_rows(), 5);
  const qp::QpProblem copy = qp::QpProblemView(p, 2).ToProblem();
  EXPECT_EQ(copy.num_rows(), 2);
  EXPECT_EQ(copy.A.rows(), 2);
  EXPECT_TRUE(copy.Validate(nullptr));
}

}  // namespace
}  // namespace reflex::ik::qp
