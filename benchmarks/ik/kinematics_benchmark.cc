// Kinematics and manipulability derivatives of Baxter's left arm, with KDL's FK + Jacobian on
// the same URDF as the peer. Run: build/benchmarks/ik/reflex_kinematics_benchmark
//
// BM_GradientRatio and BM_HessianRatio time the exact derivative and the paper's finite
// differences alternately inside one loop, so that both sides see the same load of a shared
// machine, and report the times per call and their ratio as counters:
//   reflex_kinematics_benchmark --benchmark_filter=Ratio --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true
// (the "_median" rows give the medians over the repetitions).

#include <chrono>
#include <cstdint>

#include <benchmark/benchmark.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "ik/manipulability.h"
#include "world/urdf_loader.h"

namespace reflex::ik {
namespace {

const std::string kUrdf = std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";

const KinematicChain& Chain() {
  static const KinematicChain chain(world::LoadChainFromUrdf(kUrdf, "base", "left_hand"));
  return chain;
}

Eigen::VectorXd Neutral() {
  Eigen::VectorXd q(7);
  q << 0.1, -0.55, 0.2, 0.75, -0.1, 1.26, 0.3;
  return q;
}

void BM_Reflex_FkAndJacobian(benchmark::State& state) {
  const KinematicChain& chain = Chain();
  KinematicsData data = chain.MakeData();
  Jacobian J;
  Eigen::VectorXd q = Neutral();
  for (auto _ : state) {
    q[0] += 1e-9;
    chain.ForwardKinematics(q, &data);
    chain.TipJacobian(data, &J);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_Reflex_FkAndJacobian);

void BM_Kdl_FkAndJacobian(benchmark::State& state) {
  KDL::Tree tree;
  kdl_parser::treeFromFile(kUrdf, tree);
  KDL::Chain chain;
  tree.getChain("base", "left_hand", chain);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray q(7);
  const Eigen::VectorXd q0 = Neutral();
  for (int i = 0; i < 7; ++i) q(i) = q0[i];
  KDL::Frame frame;
  KDL::Jacobian J(7);
  for (auto _ : state) {
    q(0) += 1e-9;
    fk.JntToCart(q, frame);
    jac.JntToJac(q, J);
    benchmark::DoNotOptimize(J.data.data());
    benchmark::DoNotOptimize(&frame);
  }
}
BENCHMARK(BM_Kdl_FkAndJacobian);

void BM_Manipulability(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(eval.Value(q));
  }
}
BENCHMARK(BM_Manipulability);

void BM_GradientExact(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  JointVector g;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(eval.GradientExact(q, &g));
  }
}
BENCHMARK(BM_GradientExact);

void BM_GradientFiniteDifference(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  JointVector g;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(eval.GradientFiniteDifference(q, &g));
  }
}
BENCHMARK(BM_GradientFiniteDifference);

void BM_HessianExact(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  JointVector g;
  JointMatrix H;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(eval.HessianExact(q, &g, &H));
  }
}
BENCHMARK(BM_HessianExact);

void BM_HessianFiniteDifference(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  JointMatrix H;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(eval.HessianFiniteDifference(q, &H));
  }
}
BENCHMARK(BM_HessianFiniteDifference);

// Runs `exact` exact_calls times, then `reference` once, per iteration, and reports the mean
// time per call of each and reference/exact. exact_calls makes the two blocks about equally long
// (~the expected ratio), so that the clock's own cost weighs the same on both.
template <typename Exact, typename Reference>
void RatioBenchmark(benchmark::State& state, int exact_calls, const Exact& exact,
                    const Reference& reference) {
  using Clock = std::chrono::steady_clock;
  Clock::duration exact_time{}, reference_time{};
  std::int64_t exact_count = 0, reference_count = 0;
  for (auto _ : state) {
    const Clock::time_point t0 = Clock::now();
    for (int i = 0; i < exact_calls; ++i) exact();
    const Clock::time_point t1 = Clock::now();
    reference();
    const Clock::time_point t2 = Clock::now();
    exact_time += t1 - t0;
    reference_time += t2 - t1;
    exact_count += exact_calls;
    ++reference_count;
  }
  const double exact_ns = std::chrono::duration<double, std::nano>(exact_time).count() /
                          static_cast<double>(exact_count);
  const double reference_ns = std::chrono::duration<double, std::nano>(reference_time).count() /
                              static_cast<double>(reference_count);
  state.counters["exact_ns"] = exact_ns;
  state.counters["fd_ns"] = reference_ns;
  state.counters["ratio"] = reference_ns / exact_ns;
}

void BM_GradientRatio(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  JointVector g_exact, g_fd;
  RatioBenchmark(
      state, 10,
      [&] {
        q[0] += 1e-9;
        benchmark::DoNotOptimize(eval.GradientExact(q, &g_exact));
      },
      [&] {
        q[0] += 1e-9;
        benchmark::DoNotOptimize(eval.GradientFiniteDifference(q, &g_fd));
      });
}
BENCHMARK(BM_GradientRatio);

void BM_HessianRatio(benchmark::State& state) {
  ManipulabilityEvaluator eval(Chain());
  Eigen::VectorXd q = Neutral();
  JointVector g;
  JointMatrix H_exact, H_fd;
  RatioBenchmark(
      state, 30,
      [&] {
        q[0] += 1e-9;
        benchmark::DoNotOptimize(eval.HessianExact(q, &g, &H_exact));
      },
      [&] {
        q[0] += 1e-9;
        benchmark::DoNotOptimize(eval.HessianFiniteDifference(q, &H_fd));
      });
}
BENCHMARK(BM_HessianRatio);

}  // namespace
}  // namespace reflex::ik
