// QP solve times on IK-like problems: Reflex's QpSolver cold and warm over a sequence of slowly
// changing problems (consecutive control ticks), and ALGLIB's dense QP solvers on the same
// problems as a peer.
//
// Problems (NEO-style manipulability-aware IK for a 7-joint arm): variables q̇ (n = 7) or
// [q̇; δ] with a 6-vector task slack δ (n = 13); 6 equality rows J q̇ (+ δ) = ν; `rows`
// inequality rows a_iᵀ q̇ ≤ b_i (velocity dampers); bounds |q̇| ≤ 1, |δ| ≤ 10. Everything
// varies smoothly and periodically over kTicks ticks, so the sequence wraps around without a
// jump. Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
//
// Timing: a controller assembles each tick's QP into the same QpProblem right before solving
// it, so the solver sees hot data. The benchmarks do the same: each iteration copies the tick
// into one working problem (untimed) and times the solve alone with a steady clock
// (UseManualTime). The ALGLIB peers get their input converted to ALGLIB's arrays beforehand, and
// their timed region holds everything ALGLIB needs for a solve (state creation, set-up, solve).

#include <optimization.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "ik/qp/qp_solver.h"

namespace reflex::ik::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr int kTicks = 1000;
constexpr int kJoints = 7;
constexpr int kTask = 6;

std::vector<qp::QpProblem> MakeIkSequence(int n, int rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  auto gaussian = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j) {
      for (int i = 0; i < r; ++i) M(i, j) = normal(rng);
    }
    return M;
  };
  const Eigen::MatrixXd J0 = gaussian(kTask, kJoints);
  const Eigen::MatrixXd J1 = gaussian(kTask, kJoints);
  const Eigen::MatrixXd A0 = gaussian(rows, kJoints);
  const Eigen::MatrixXd A1 = gaussian(rows, kJoints);
  const Eigen::MatrixXd M = gaussian(kJoints, kJoints);
  const Eigen::MatrixXd g0 = gaussian(kJoints, 1);
  Eigen::VectorXd qd_phase(kJoints), row_phase(rows);
  for (int j = 0; j < kJoints; ++j) qd_phase(j) = phase(rng);
  for (int i = 0; i < rows; ++i) row_phase(i) = phase(rng);

  std::vector<qp::QpProblem> ticks;
  for (int k = 0; k < kTicks; ++k) {
    const double s = 2.0 * kPi * k / kTicks;
    qp::QpProblem p;
    p.Resize(n, kTask + rows);
    // Cost: joint-velocity damping plus a manipulability-like curvature, slack weight 100.
    p.H.topLeftCorner(kJoints, kJoints) = Eigen::MatrixXd::Identity(kJoints, kJoints) +
                                          (0.05 + 0.02 * std::sin(s)) * M.transpose() * M;
    if (n > kJoints) p.H.bottomRightCorner(kTask, kTask).diagonal().setConstant(100.0);
    p.g.head(kJoints) = -(2.0 + std::cos(s)) * g0;  // the manipulability gradient, pushing out
    // Task equality J q̇ (+ δ) = ν, consistent with a feasible q̇_f.
    const Eigen::MatrixXd J = J0 + 0.3 * std::sin(s) * J1;
    Eigen::VectorXd qd_f(kJoints);
    for (int j = 0; j < kJoints; ++j) qd_f(j) = 0.3 * std::sin(s + qd_phase(j));
    p.A.topLeftCorner(kTask, kJoints) = J;
    if (n > kJoints) p.A.topRightCorner(kTask, kTask).setIdentity();
    p.lbA.head(kTask) = J * qd_f;
    p.ubA.head(kTask) = p.lbA.head(kTask);
    // Dampers a_iᵀ q̇ ≤ b_i with a margin from q̇_f that breathes between 0.02 and 0.62.
    const Eigen::MatrixXd A = A0 + 0.2 * std::sin(s) * A1;
    p.A.bottomLeftCorner(rows, kJoints) = A;
    for (int i = 0; i < rows; ++i) {
      p.ubA(kTask + i) = A.row(i).dot(qd_f) + 0.02 + 0.3 * (1.0 + std::sin(s + row_phase(i)));
      p.lbA(kTask + i) = -kInf;
    }
    p.lb.head(kJoints).setConstant(-1.0);
    p.ub.head(kJoints).setConstant(1.0);
    if (n > kJoints) {
      p.lb.tail(kTask).setConstant(-10.0);
      p.ub.tail(kTask).setConstant(10.0);
    }
    ticks.push_back(std::move(p));
  }
  return ticks;
}

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void ReportCounters(benchmark::State& state, double iterations, double active, double solves,
                    double failures) {
  state.counters["qp_iters"] = iterations / solves;
  state.counters["active"] = active / solves;
  state.counters["failures"] = failures;
}

void BM_QpSolverCold(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int rows = static_cast<int>(state.range(1));
  const std::vector<qp::QpProblem> ticks = MakeIkSequence(n, rows, 42);
  qp::QpSolver solver(n, kTask + rows);
  std::size_t k = 0;
  double iterations = 0, active = 0, solves = 0, failures = 0;
  qp::QpProblem work = ticks.back();
  for (auto _ : state) {
    work = ticks[k];  // same sizes: no allocation
    const Clock::time_point t0 = Clock::now();
    const qp::QpResult r = solver.Solve(work);
    benchmark::DoNotOptimize(r.objective);
    state.SetIterationTime(Seconds(t0, Clock::now()));
    iterations += r.iterations;
    active += r.num_active;
    failures += r.ok() ? 0 : 1;
    solves += 1;
    k = (k + 1) % ticks.size();
  }
  ReportCounters(state, iterations, active, solves, failures);
}

// Warm over the sequence; with range(2) = 1 every tick has the first tick's H (the controller's
// first-order QP, whose cost Q = I and slack weight do not change from tick to tick: the solver
// then reuses its factorisation of H).
void BM_QpSolverWarm(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int rows = static_cast<int>(state.range(1));
  std::vector<qp::QpProblem> ticks = MakeIkSequence(n, rows, 42);
  if (state.range(2) != 0) {
    for (qp::QpProblem& p : ticks) p.H = ticks.front().H;
  }
  qp::QpSolver solver(n, kTask + rows);
  (void)solver.Solve(ticks.back());
  std::size_t k = 0;
  double iterations = 0, active = 0, solves = 0, failures = 0;
  qp::QpProblem work = ticks.back();
  for (auto _ : state) {
    work = ticks[k];  // same sizes: no allocation
    const Clock::time_point t0 = Clock::now();
    const qp::QpResult r = solver.Solve(work, &solver.active_set());
    benchmark::DoNotOptimize(r.objective);
    state.SetIterationTime(Seconds(t0, Clock::now()));
    iterations += r.iterations;
    active += r.num_active;
    failures += r.ok() ? 0 : 1;
    solves += 1;
    k = (k + 1) % ticks.size();
  }
  ReportCounters(state, iterations, active, solves, failures);
}

// The controller's QP before and after issue 16: every tick's QP had kPaddedRows rows (6 task,
// 40 collision, 1 floor), the rows of pairs not in use and the floor row being all-zero with
// infinite bounds; now only the rows in use are solved, as a view of the first rows of the same
// storage (QpProblemView, leading dimension kPaddedRows, as in ik::IkController). Both variants
// solve the same tick, warm-started from their own previous solve, alternately in one timing
// loop, so that both see the same load: counters padded_ns and unpadded_ns (wall time per solve,
// medians over repetitions with --benchmark_repetitions) and ratio = padded_ns / unpadded_ns.
// The iteration counts and objectives of the two must agree (zero rows change nothing but the
// work): `mismatches` counts ticks where they do not (0 expected).
constexpr int kPaddedRows = 6 + 40 + 1;

void BM_PaddingRatio(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int rows = static_cast<int>(state.range(1));
  const std::vector<qp::QpProblem> ticks = MakeIkSequence(n, rows, 42);
  const int m = kTask + rows;
  // The same ticks in kPaddedRows-row storage: zero rows after the first m.
  std::vector<qp::QpProblem> padded;
  for (const qp::QpProblem& p : ticks) {
    qp::QpProblem q;
    q.Resize(n, kPaddedRows);
    q.H = p.H;
    q.g = p.g;
    q.lb = p.lb;
    q.ub = p.ub;
    q.A.topRows(m) = p.A;
    q.lbA.head(m) = p.lbA;
    q.ubA.head(m) = p.ubA;
    padded.push_back(std::move(q));
  }
  qp::QpSolver padded_solver(n, kPaddedRows);
  qp::QpSolver unpadded_solver(n, kPaddedRows);
  (void)padded_solver.Solve(padded.back());
  (void)unpadded_solver.Solve(qp::QpProblemView(padded.back(), m));
  qp::QpProblem work = padded.back();
  double padded_s = 0, unpadded_s = 0, solves = 0, mismatches = 0, iterations = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    work = padded[k];  // same sizes: no allocation
    Clock::time_point t0 = Clock::now();
    const qp::QpResult a = padded_solver.Solve(work, &padded_solver.active_set());
    Clock::time_point t1 = Clock::now();
    benchmark::DoNotOptimize(a.objective);
    padded_s += Seconds(t0, t1);
    work = padded[k];
    t0 = Clock::now();
    const qp::QpResult b =
        unpadded_solver.Solve(qp::QpProblemView(work, m), &unpadded_solver.active_set());
    t1 = Clock::now();
    benchmark::DoNotOptimize(b.objective);
    unpadded_s += Seconds(t0, t1);
    state.SetIterationTime(Seconds(t0, t1));
    mismatches += (a.iterations != b.iterations || a.objective != b.objective || !a.ok());
    iterations += b.iterations;
    solves += 1;
    k = (k + 1) % ticks.size();
  }
  state.counters["padded_ns"] = 1e9 * padded_s / solves;
  state.counters["unpadded_ns"] = 1e9 * unpadded_s / solves;
  state.counters["ratio"] = padded_s / unpadded_s;
  state.counters["qp_iters"] = iterations / solves;
  state.counters["mismatches"] = mismatches;
}

// Block installation (QpSolverOptions::install_in_block, the default since 2026-12-24) against
// the Givens installation before it, warm, on the same ticks, alternately in one timing loop so
// that both see the same load: counters givens_ns and block_ns (wall time per solve) and ratio
// = givens_ns / block_ns; range(2) = 1 gives every tick the first tick's H, as BM_QpSolverWarm.
// `mismatches` counts ticks whose statuses, iteration counts or active sets differ or whose
// solutions differ by more than 1e-12 relative (0 expected); max_rel_dx is the largest
// |x_block − x_givens|∞ / max(1, |x_givens|∞) seen.
void BM_BlockInstallRatio(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int rows = static_cast<int>(state.range(1));
  std::vector<qp::QpProblem> ticks = MakeIkSequence(n, rows, 42);
  if (state.range(2) != 0) {
    for (qp::QpProblem& p : ticks) p.H = ticks.front().H;
  }
  qp::QpSolverOptions givens_options;
  givens_options.install_in_block = false;
  qp::QpSolver givens(n, kTask + rows, givens_options);
  qp::QpSolver block(n, kTask + rows);
  (void)givens.Solve(ticks.back());
  (void)block.Solve(ticks.back());
  qp::QpProblem work = ticks.back();
  double givens_s = 0, block_s = 0, solves = 0, mismatches = 0, max_rel_dx = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    work = ticks[k];  // same sizes: no allocation
    Clock::time_point t0 = Clock::now();
    const qp::QpResult a = givens.Solve(work, &givens.active_set());
    Clock::time_point t1 = Clock::now();
    benchmark::DoNotOptimize(a.objective);
    givens_s += Seconds(t0, t1);
    work = ticks[k];
    t0 = Clock::now();
    const qp::QpResult b = block.Solve(work, &block.active_set());
    t1 = Clock::now();
    benchmark::DoNotOptimize(b.objective);
    block_s += Seconds(t0, t1);
    state.SetIterationTime(Seconds(t0, t1));
    const double scale = std::max(1.0, givens.x().lpNorm<Eigen::Infinity>());
    const double rel_dx = (block.x() - givens.x()).lpNorm<Eigen::Infinity>() / scale;
    max_rel_dx = std::max(max_rel_dx, rel_dx);
    mismatches += (a.status != b.status || a.iterations != b.iterations || rel_dx > 1e-12 ||
                   givens.active_set().rows != block.active_set().rows ||
                   givens.active_set().bounds != block.active_set().bounds);
    solves += 1;
    k = (k + 1) % ticks.size();
  }
  state.counters["givens_ns"] = 1e9 * givens_s / solves;
  state.counters["block_ns"] = 1e9 * block_s / solves;
  state.counters["ratio"] = givens_s / block_s;
  state.counters["mismatches"] = mismatches;
  state.counters["max_rel_dx"] = max_rel_dx;
}

// The problem in ALGLIB's types, converted once outside the timed loop.
struct AlglibProblem {
  alglib::real_2d_array H, A;
  alglib::real_1d_array g, lb, ub, lbA, ubA, scale;
  int n = 0, m = 0;
};

AlglibProblem ToAlglib(const qp::QpProblem& p) {
  AlglibProblem a;
  a.n = p.num_vars();
  a.m = p.num_rows();
  a.H.setlength(a.n, a.n);
  a.A.setlength(a.m, a.n);
  a.g.setlength(a.n);
  a.lb.setlength(a.n);
  a.ub.setlength(a.n);
  a.scale.setlength(a.n);
  a.lbA.setlength(a.m);
  a.ubA.setlength(a.m);
  for (int i = 0; i < a.n; ++i) {
    for (int j = 0; j < a.n; ++j) a.H[i][j] = p.H(i, j);
    a.g[i] = p.g(i);
    a.lb[i] = p.lb(i);
    a.ub[i] = p.ub(i);
    a.scale[i] = 1.0;
  }
  for (int i = 0; i < a.m; ++i) {
    for (int j = 0; j < a.n; ++j) a.A[i][j] = p.A(i, j);
    a.lbA[i] = p.lbA(i);
    a.ubA[i] = p.ubA(i);
  }
  return a;
}

// ALGLIB dense IPM (eps 1e-10): cold only, interior-point methods do not warm start.
// ALGLIB BLEIC started from the previous tick's x: ALGLIB's warm-start facility.
void BM_Alglib(benchmark::State& state, bool bleic_warm) {
  const int n = static_cast<int>(state.range(0));
  const int rows = static_cast<int>(state.range(1));
  const std::vector<qp::QpProblem> ticks = MakeIkSequence(n, rows, 42);
  std::vector<AlglibProblem> converted;
  for (const qp::QpProblem& p : ticks) converted.push_back(ToAlglib(p));
  alglib::real_1d_array x;
  x.setlength(n);
  for (int j = 0; j < n; ++j) x[j] = 0.0;
  std::size_t k = 0;
  double failures = 0, solves = 0, iterations = 0;
  for (auto _ : state) {
    const AlglibProblem& a = converted[k];
    const Clock::time_point t0 = Clock::now();
    alglib::minqpstate qp;
    alglib::minqpcreate(a.n, qp);
    alglib::minqpsetquadraticterm(qp, a.H, false);
    alglib::minqpsetlinearterm(qp, a.g);
    alglib::minqpsetbc(qp, a.lb, a.ub);
    alglib::minqpsetlc2dense(qp, a.A, a.lbA, a.ubA, a.m);
    alglib::minqpsetscale(qp, a.scale);
    if (bleic_warm) {
      alglib::minqpsetstartingpoint(qp, x);
      alglib::minqpsetalgobleic(qp, 0.0, 0.0, 1e-10, 0);
    } else {
      alglib::minqpsetalgodenseipm(qp, 1e-10);
    }
    alglib::minqpoptimize(qp);
    alglib::minqpreport rep;
    alglib::minqpresults(qp, x, rep);
    benchmark::DoNotOptimize(x[0]);
    state.SetIterationTime(Seconds(t0, Clock::now()));
    failures += rep.terminationtype > 0 ? 0 : 1;
    iterations += static_cast<double>(rep.inneriterationscount);
    solves += 1;
    k = (k + 1) % converted.size();
  }
  state.counters["qp_iters"] = iterations / solves;
  state.counters["failures"] = failures;
}

void BM_AlglibDenseIpm(benchmark::State& state) { BM_Alglib(state, false); }
void BM_AlglibBleicWarm(benchmark::State& state) { BM_Alglib(state, true); }

void IkSizes(benchmark::internal::Benchmark* b) {
  for (int n : {7, 13}) {
    for (int rows : {14, 40}) b->Args({n, rows});
  }
  b->ArgNames({"n", "ineq_rows"});
}

BENCHMARK(BM_QpSolverCold)->Apply(IkSizes)->UseManualTime();
void WarmSizes(benchmark::internal::Benchmark* b) {
  for (int n : {7, 13}) {
    for (int rows : {14, 40}) b->Args({n, rows, 0});
  }
  b->Args({7, 14, 1});
  b->Args({13, 14, 1});
  b->ArgNames({"n", "ineq_rows", "constant_H"});
}

BENCHMARK(BM_QpSolverWarm)->Apply(WarmSizes)->UseManualTime();
BENCHMARK(BM_PaddingRatio)
    ->Args({7, 14})
    ->Args({13, 4})
    ->Args({13, 14})
    ->ArgNames({"n", "ineq_rows"})
    ->UseManualTime();
// The fastest repetition as well as the median: on a machine shared with other builds the
// minimum over repetitions is the steadier figure.
double Fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_BlockInstallRatio)
    ->Apply(WarmSizes)
    ->UseManualTime()
    ->ComputeStatistics("min", Fastest);
BENCHMARK(BM_AlglibDenseIpm)->Apply(IkSizes)->UseManualTime();
BENCHMARK(BM_AlglibBleicWarm)->Apply(IkSizes)->UseManualTime();

}  // namespace
}  // namespace reflex::ik::qp
