// Rigid-body dynamics (ours vs Orocos KDL on the same URDF: Bullet's inverse-dynamics library
// ships without its headers in Debian 12's libbullet-extras-dev, so KDL is the side-by-side
// reference) and one 10 ms plant step (rigid and series-elastic) on Baxter's left arm.

#include <algorithm>
#include <ctime>
#include <random>
#include <string>

#include <benchmark/benchmark.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "engine/plant/kinematic_plant.h"
#include "engine/plant/rigid_body_dynamics.h"
#include "engine/plant/rigid_plant.h"
#include "engine/plant/series_elastic_plant.h"
#include "world/urdf_loader.h"

namespace reflex::engine::plant {
namespace {

std::string UrdfPath() { return std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf"; }

Eigen::VectorXd Neutral() {
  Eigen::VectorXd q(7);
  q << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  return q;
}

struct States {
  std::vector<Eigen::VectorXd> q, qd, qdd;
  explicit States(int count) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < count; ++k) {
      Eigen::VectorXd a(7), b(7), c(7);
      for (int i = 0; i < 7; ++i) {
        a[i] = 1.5 * u(rng);
        b[i] = 2 * u(rng);
        c[i] = 5 * u(rng);
      }
      q.push_back(a);
      qd.push_back(b);
      qdd.push_back(c);
    }
  }
};

const States& RandomStates() {
  static const States states(64);
  return states;
}

void BM_InverseDynamics_Reflex(benchmark::State& state) {
  const plant::RigidBodyDynamics dyn(world::LoadChainFromUrdf(UrdfPath(), "base", "left_hand"));
  const States& s = RandomStates();
  ik::JointVector tau;
  size_t k = 0;
  for (auto _ : state) {
    dyn.InverseDynamics(s.q[k % 64], s.qd[k % 64], s.qdd[k % 64], &tau);
    benchmark::DoNotOptimize(tau.data());
    ++k;
  }
}
BENCHMARK(BM_InverseDynamics_Reflex);

void BM_MassMatrix_Reflex(benchmark::State& state) {
  const plant::RigidBodyDynamics dyn(world::LoadChainFromUrdf(UrdfPath(), "base", "left_hand"));
  const States& s = RandomStates();
  ik::JointMatrix M;
  size_t k = 0;
  for (auto _ : state) {
    dyn.MassMatrix(s.q[k % 64], &M);
    benchmark::DoNotOptimize(M.data());
    ++k;
  }
}
BENCHMARK(BM_MassMatrix_Reflex);

KDL::Chain KdlChain() {
  KDL::Tree tree;
  kdl_parser::treeFromFile(UrdfPath(), tree);
  KDL::Chain chain;
  tree.getChain("base", "left_gripper", chain);
  return chain;
}

void BM_InverseDynamics_Kdl(benchmark::State& state) {
  const KDL::Chain chain = KdlChain();
  KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(0, 0, -9.81));
  const States& s = RandomStates();
  std::vector<KDL::JntArray> q, qd, qdd;
  for (int k = 0; k < 64; ++k) {
    q.emplace_back(7);
    qd.emplace_back(7);
    qdd.emplace_back(7);
    q.back().data = s.q[k];
    qd.back().data = s.qd[k];
    qdd.back().data = s.qdd[k];
  }
  KDL::JntArray tau(7);
  KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  size_t k = 0;
  for (auto _ : state) {
    rne.CartToJnt(q[k % 64], qd[k % 64], qdd[k % 64], f_ext, tau);
    benchmark::DoNotOptimize(tau.data.data());
    ++k;
  }
}
BENCHMARK(BM_InverseDynamics_Kdl);

void BM_MassMatrix_Kdl(benchmark::State& state) {
  const KDL::Chain chain = KdlChain();
  KDL::ChainDynParam param(chain, KDL::Vector(0, 0, -9.81));
  const States& s = RandomStates();
  std::vector<KDL::JntArray> q;
  for (int k = 0; k < 64; ++k) {
    q.emplace_back(7);
    q.back().data = s.q[k];
  }
  KDL::JntSpaceInertiaMatrix M(7);
  size_t k = 0;
  for (auto _ : state) {
    param.JntToMass(q[k % 64], M);
    benchmark::DoNotOptimize(M.data.data());
    ++k;
  }
}
BENCHMARK(BM_MassMatrix_Kdl);

// One 10 ms tick with a command that changes every tick (so CVODE is re-initialised at every
// boundary, the worst case) or is held (integration continues).
template <typename PlantType>
void RunPlantTick(benchmark::State& state, PlantType* plant, bool changing) {
  plant->Reset(Neutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 0.2, -0.1, 0.3, 0.2, -0.3, 0.3, 0.4;
  int k = 0;
  for (auto _ : state) {
    // A smooth command: a slow sinusoid, as from the IK loop; the arm stays within ±0.2 rad.
    const Eigen::VectorXd c = changing ? Eigen::VectorXd(std::cos(0.05 * k) * command) : command;
    const plant::PlantStepStatus status = plant->Step(c, 0.01);
    if (!status.ok()) {
      state.SkipWithError(status.message.c_str());
      break;
    }
    if (++k % 2000 == 0) plant->Reset(Neutral(), Eigen::VectorXd::Zero(7));
  }
  const plant::PlantStatistics stats = plant->statistics();
  state.counters["cvode_steps_per_tick"] =
      benchmark::Counter(static_cast<double>(stats.steps), benchmark::Counter::kAvgIterations);
  state.counters["jac_per_tick"] = benchmark::Counter(
      static_cast<double>(stats.jacobian_evaluations), benchmark::Counter::kAvgIterations);
  state.counters["rhs_per_tick"] = benchmark::Counter(static_cast<double>(stats.rhs_evaluations),
                                                      benchmark::Counter::kAvgIterations);
}

// The plant options of a configuration, cumulative: 0 the oldest defaults (rtol 1e-8, atol 1e-10
// on every state, difference-quotient Jacobian, CVODE's initial step), 1 + the analytic
// Jacobian, 2 + the tolerances and initial step of 2026-12-16 (rtol 1e-6, atol 1e-8 rad /
// 1e-6 rad/s, h0 = 0.1 ms), 3 + the servo-response predictor (rigid only; the previous
// defaults: CVODE restarted at every command change, SUNDIALS' dense LU), 4 today's defaults
// (rigid: continuation across command changes; both: the structured linear solver, rate
// tolerance 3e-7 rad/s; series-elastic: the servo-response predictor of 2026-12-24), 5 today's
// defaults without the predictor (the series-elastic defaults before 2026-12-24).
plant::DynamicPlantOptions ConfigOptions(int config) {
  plant::DynamicPlantOptions options;
  options.nominal_q = Neutral();
  if (config == 5) options.servo_response_predictor = false;
  if (config >= 4) return options;
  if (config < 2) {
    options.cvode.relative_tolerance = 1e-8;
    options.cvode.absolute_tolerance = 1e-10;
    options.rate_tolerance_factor = 1.0;
    options.cvode.initial_step = 0.0;
  } else {
    options.rate_tolerance_factor = 100.0;
  }
  options.cvode.use_system_jacobian = config >= 1;
  options.servo_response_predictor = config >= 3;
  options.continue_across_command_changes = false;
  options.cvode.structured_linear_solver = false;
  return options;
}

// One 10 ms step of a CVODE plant; arguments: command changing (0/1) and the configuration
// (ConfigOptions).
template <typename PlantType>
void RunDynamicPlantStep(benchmark::State& state) {
  PlantType plant(world::LoadChainFromUrdf(UrdfPath(), "base", "left_hand"),
                  ConfigOptions(static_cast<int>(state.range(1))));
  RunPlantTick(state, &plant, state.range(0) != 0);
}

void BM_RigidPlantStep10ms(benchmark::State& state) {
  RunDynamicPlantStep<plant::RigidPlant>(state);
}
BENCHMARK(BM_RigidPlantStep10ms)
    ->ArgNames({"changing", "config"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({1, 3})
    ->Args({1, 4})
    ->Args({0, 0})
    ->Args({0, 3})
    ->Args({0, 4})
    ->Unit(benchmark::kMicrosecond);

void BM_SeriesElasticPlantStep10ms(benchmark::State& state) {
  RunDynamicPlantStep<plant::SeriesElasticPlant>(state);
}
BENCHMARK(BM_SeriesElasticPlantStep10ms)
    ->ArgNames({"changing", "config"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({1, 4})
    ->Args({0, 0})
    ->Args({0, 2})
    ->Args({0, 4})
    ->Unit(benchmark::kMicrosecond);

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Side by side in one timing loop (the machine is shared: compare within the run): each
// iteration steps plant a (configuration old_config) and plant b (today's defaults) through
// the same 10 ms tick of the benchmark's changing command, timing each with the thread's CPU
// clock. Counters: a_us and b_us per tick, ratio = a / b, and each plant's internal steps,
// restarts and continuations per tick.
template <typename A, typename B>
void RunRatio(benchmark::State& state, int old_config, int b_samples = 0) {
  A a(world::LoadChainFromUrdf(UrdfPath(), "base", "left_hand"), ConfigOptions(old_config));
  plant::DynamicPlantOptions b_options = ConfigOptions(4);
  if (b_samples > 0) b_options.num_step_samples = b_samples;
  B b(world::LoadChainFromUrdf(UrdfPath(), "base", "left_hand"), b_options);
  a.Reset(Neutral(), Eigen::VectorXd::Zero(7));
  b.Reset(Neutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 0.2, -0.1, 0.3, 0.2, -0.3, 0.3, 0.4;
  double a_seconds = 0.0, b_seconds = 0.0;
  long ticks = 0;
  for (auto _ : state) {
    const Eigen::VectorXd c = std::cos(0.05 * static_cast<double>(ticks)) * command;
    const double t0 = ThreadCpuSeconds();
    const plant::PlantStepStatus sa = a.Step(c, 0.01);
    const double t1 = ThreadCpuSeconds();
    const plant::PlantStepStatus sb = b.Step(c, 0.01);
    const double t2 = ThreadCpuSeconds();
    if (!sa.ok() || !sb.ok()) {
      state.SkipWithError((sa.message + sb.message).c_str());
      break;
    }
    a_seconds += t1 - t0;
    b_seconds += t2 - t1;
    if (++ticks % 2000 == 0) {
      a.Reset(Neutral(), Eigen::VectorXd::Zero(7));
      b.Reset(Neutral(), Eigen::VectorXd::Zero(7));
    }
  }
  const double n = static_cast<double>(std::max(1L, ticks));
  state.counters["a_us"] = 1e6 * a_seconds / n;
  state.counters["b_us"] = 1e6 * b_seconds / n;
  state.counters["ratio"] = b_seconds > 0.0 ? a_seconds / b_seconds : 0.0;
  const plant::PlantStatistics x = a.statistics(), y = b.statistics();
  state.counters["a_steps"] = static_cast<double>(x.steps) / n;
  state.counters["b_steps"] = static_cast<double>(y.steps) / n;
  state.counters["b_restarts"] = static_cast<double>(y.reinitializations) / n;
  state.counters["b_continued"] = static_cast<double>(y.continuations) / n;
}

// Rigid: the previous defaults (config 3) vs today's.
void BM_RigidPlantStepRatio(benchmark::State& state) {
  RunRatio<plant::RigidPlant, plant::RigidPlant>(state, 3);
}
BENCHMARK(BM_RigidPlantStepRatio)->Unit(benchmark::kMicrosecond);

// Series-elastic: the previous defaults (config 5: no predictor) vs today's.
void BM_SeriesElasticPlantStepRatio(benchmark::State& state) {
  RunRatio<plant::SeriesElasticPlant, plant::SeriesElasticPlant>(state, 5);
}
BENCHMARK(BM_SeriesElasticPlantStepRatio)->Unit(benchmark::kMicrosecond);

// The cost of the dense output: today's rigid plant with its 20 samples per step (a) against
// the same plant recording range(0) samples (b); both integrate the same trajectory.
void BM_RigidPlantSamplesRatio(benchmark::State& state) {
  RunRatio<plant::RigidPlant, plant::RigidPlant>(state, 4, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_RigidPlantSamplesRatio)
    ->ArgName("samples")
    ->Arg(1)
    ->Arg(5)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);

// The goal's ratio: today's series-elastic step (a) over today's rigid step (b), ≤ 3.
void BM_SeriesElasticOverRigidRatio(benchmark::State& state) {
  RunRatio<plant::SeriesElasticPlant, plant::RigidPlant>(state, 4);
}
BENCHMARK(BM_SeriesElasticOverRigidRatio)->Unit(benchmark::kMicrosecond);

void BM_KinematicPlantStep10ms(benchmark::State& state) {
  plant::KinematicPlant plant(7);
  plant.Reset(Neutral(), Eigen::VectorXd::Zero(7));
  const Eigen::VectorXd command = Eigen::VectorXd::Constant(7, 0.1);
  for (auto _ : state) {
    plant.Step(command, 0.01);
    benchmark::DoNotOptimize(plant.q().data());
  }
}
BENCHMARK(BM_KinematicPlantStep10ms);

}  // namespace
}  // namespace reflex::engine::plant
