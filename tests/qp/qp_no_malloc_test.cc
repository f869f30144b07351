// QpSolver::Solve must not touch the heap.
//
// How this is checked, and why the target is built the way it is (tests/qp/CMakeLists.txt):
//  - EIGEN_RUNTIME_NO_MALLOC is defined for the whole target on the command line, so it comes
//    before every Eigen include in every translation unit. It changes Eigen's inline allocation
//    code, so the solver source ik/qp/qp_solver.cc is compiled into this test target directly:
//    linking reflex::qp, built without the macro, would mix two definitions of the same inline
//    functions (an ODR violation) and the linker could keep the unchecked ones.
//  - Eigen reports a forbidden allocation through eigen_assert, which NDEBUG (Release) turns
//    off; the target is compiled with -UNDEBUG so that the check aborts the test. The death test
//    GuardIsLive proves the check is armed in this build.
//  - Eigen allocates with malloc, everything else (std::vector, std::string) with operator
//    new: this file replaces the global operator new to count calls made while Solve runs.

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ik/qp/qp_solver.h"
#include "tests/qp/random_qp.h"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "EIGEN_RUNTIME_NO_MALLOC must be defined for this target (see tests/qp/CMakeLists.txt)"
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_new_calls{0};
}  // namespace

// Never inlined: gcc 12 otherwise pairs an inlined std::free with a call of this operator new (or
// the reverse) and reports a false -Wmismatched-new-delete, depending on its inlining choices.
[[gnu::noinline]] void* operator new(std::size_t size) {
  if (g_counting.load()) g_new_calls.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t size) { return ::operator new(size); }
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace reflex::ik::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Unbounded along -e0: no curvature, no bound and no row on x0, g0 > 0.
void MakeUnboundedAlongFirstVariable(qp::QpProblem* p) {
  p->H.row(0).setZero();
  p->H.col(0).setZero();
  p->A.col(0).setZero();
  p->g(0) = 1.0;
  p->lb(0) = -kInf;
  p->ub(0) = kInf;
}

// Runs solver.Solve with both guards armed and returns the result; counts operator new calls.
qp::QpResult GuardedSolve(qp::QpSolver* solver, const qp::QpProblemView& p,
                          const qp::QpWarmStart* warm, long* new_calls) {
  g_new_calls = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  const qp::QpResult r = solver->Solve(p, warm);
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  *new_calls = g_new_calls.load();
  return r;
}

TEST(QpNoMallocTest, GuardIsLive) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::VectorXd v(64);
        v.setZero();
      },
      "heap allocation is forbidden");
  long calls = 0;
  g_new_calls = 0;
  g_counting = true;
  std::vector<int>* v = new std::vector<int>(10);
  g_counting = false;
  calls = g_new_calls.load();
  delete v;
  EXPECT_EQ(calls, 2);
}

TEST(QpNoMallocTest, SolveDoesNotAllocate) {
  std::mt19937_64 rng(31);
  qp::QpSolver solver(20, 60);
  qp::QpWarmStart previous;
  std::vector<qp::QpStatus> seen;
  for (int trial = 0; trial < 300; ++trial) {
    const test::RandomQpSpec spec = test::RandomIkSpec(rng);
    qp::QpProblem p = test::MakeRandomFeasibleQp(rng, spec);
    // Cover every path: optimal, infeasible (whose verdict rebuilds the factors first),
    // regularised, unbounded (its certificate), not convex, invalid input, a zero row,
    // dependent equalities, an over-long warm start.
    switch (trial % 8) {
      case 1:  // infeasible through a row and the bounds
        p.lb.setConstant(-1.0);
        p.ub.setConstant(1.0);
        p.lbA(0) = 1.0 + p.A.row(0).cwiseAbs().sum();
        p.ubA(0) = kInf;
        break;
      case 2:  // semidefinite H
        p.H.row(0).setZero();
        p.H.col(0).setZero();
        p.lb(0) = -1.0;
        p.ub(0) = 1.0;
        break;
      case 3:  // not convex
        p.H(0, 0) = -1.0;
        break;
      case 4:  // invalid
        p.g(1) = std::numeric_limits<double>::quiet_NaN();
        break;
      case 5:  // zero row and a duplicated equality
        p.A.row(1).setZero();
        p.lbA(1) = -1.0;
        p.ubA(1) = 1.0;
        if (spec.num_equalities > 0) {
          p.A.row(2) = p.A.row(0);
          p.lbA(2) = p.lbA(0);
          p.ubA(2) = p.ubA(0);
        }
        break;
      case 6:  // unbounded
        MakeUnboundedAlongFirstVariable(&p);
        break;
      default:
        break;
    }
    long calls = -1;
    const bool sizes_match = static_cast<int>(previous.rows.size()) == p.num_rows() &&
                             static_cast<int>(previous.bounds.size()) == p.num_vars();
    const qp::QpResult cold = GuardedSolve(&solver, p, nullptr, &calls);
    EXPECT_EQ(calls, 0) << "trial " << trial << " " << ToString(cold.status);
    seen.push_back(cold.status);
    // Warm from the solver's own active set, and from the previous problem's.
    const qp::QpResult warm = GuardedSolve(&solver, p, &solver.active_set(), &calls);
    EXPECT_EQ(calls, 0) << "trial " << trial;
    EXPECT_EQ(warm.status, cold.status);
    (void)GuardedSolve(&solver, p, sizes_match ? &previous : nullptr, &calls);
    EXPECT_EQ(calls, 0) << "trial " << trial;
    previous = solver.active_set();
  }
  for (qp::QpStatus s :
       {qp::QpStatus::kOptimal, qp::QpStatus::kInfeasible, qp::QpStatus::kNotConvex,
        qp::QpStatus::kInvalidInput, qp::QpStatus::kUnbounded}) {
    EXPECT_NE(std::find(seen.begin(), seen.end(), s), seen.end()) << ToString(s);
  }
}

// The controller's use: one problem allocated for the most rows, solved tick by tick as a view
// of its first m rows, m changing (a cold start when it does, warm otherwise). No allocation,
// and the view itself (Eigen::Ref onto blocks of the storage) copies nothing.
TEST(QpNoMallocTest, SolvingTheFirstRowsOfALargerProblemDoesNotAllocate) {
  std::mt19937_64 rng(5);
  test::RandomQpSpec spec;
  spec.n = 13;
  spec.m = 47;
  spec.num_equalities = 6;
  const qp::QpProblem storage = test::MakeRandomFeasibleQp(rng, spec);
  qp::QpSolver solver(13, 47);
  int solved = 0;
  for (int k = 0; k < 40; ++k) {
    const int m = 6 + (k / 3) % 42;  // 6 … 47 rows, each count three ticks in a row
    long calls = -1;
    g_new_calls = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
    const qp::QpProblemView view(storage, m);
    g_counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(g_new_calls.load(), 0) << "the view, tick " << k;
    const qp::QpResult r = GuardedSolve(&solver, view, &solver.active_set(), &calls);
    EXPECT_EQ(calls, 0) << "tick " << k;
    solved += r.ok();
  }
  EXPECT_EQ(solved, 40);  // a feasible problem's first rows are feasible
}

}  // namespace
}  // namespace reflex::ik::qp
