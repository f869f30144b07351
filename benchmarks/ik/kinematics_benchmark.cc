// Kinematics and manipulability derivatives of Baxter's left arm, with KDL's FK + Jacobian on
// the same URDF as the peer. Run: build/benchmarks/ik/reflex_kinematics_benchmark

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

}  // namespace
}  // namespace reflex::ik
