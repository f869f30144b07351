// The whole controller tick (kinematics, manipulability derivatives, QP build and warm solve) on
// Baxter's left arm, with 0, 4 and 20 collision rows, for the paper's variants: exact and
// finite-difference gradient, first and second order. Run build/benchmarks/ik/
// reflex_controller_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Counters per tick, from the controller's diagnostics: solve_ns (wall time of the QP solves
// alone), qp_iters, qp_rows (the QP's rows: 6 task + the collision rows in use, no padding).

#include <vector>

#include <benchmark/benchmark.h>

#include "ik/ik_controller.h"
#include "world/urdf_loader.h"

namespace reflex::ik {
namespace {

const KinematicChain& Chain() {
  static const KinematicChain chain(world::LoadChainFromUrdf(
      std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf", "base", "left_hand"));
  return chain;
}

// A slowly rising tip path from an asymmetric pose, with `rows` obstacles near the arm's frames:
// consecutive ticks change a little, as in a real loop, so the QP warm start is representative.
void RunTicks(benchmark::State& state, ControllerOptions options) {
  const int num_rows = static_cast<int>(state.range(0));
  const KinematicChain& chain = Chain();
  options.alpha = 5000;
  IkController controller(chain, options);
  KinematicsData data = chain.MakeData();
  Eigen::VectorXd q(7);
  q << 0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2;
  chain.ForwardKinematics(q, &data);
  const Eigen::Isometry3d X0 = data.X_BT;
  std::vector<CollisionRow> rows(num_rows);
  Jacobian J;
  int k = 0;
  double solve_s = 0.0, iterations = 0.0, qp_rows = 0.0;
  for (auto _ : state) {
    const double t = 0.01 * (k % 200);
    TipReference ref;
    ref.X_BT = X0;
    ref.X_BT.translation().z() += 0.05 * t;
    ref.V[2] = 0.05;
    state.PauseTiming();
    chain.ForwardKinematics(q, &data);
    for (int r = 0; r < num_rows; ++r) {
      const int frame = 1 + r % 6;
      const Eigen::Vector3d p = data.X_BJ[frame].translation();
      chain.PointJacobian(data, frame, p, &J);
      rows[r].J_p1 = J.topRows<3>();
      rows[r].distance = 0.06 + 0.005 * r;
      rows[r].normal = Eigen::Vector3d(0.0, std::cos(0.3 * r), std::sin(0.3 * r));
      rows[r].obstacle_velocity.setZero();
    }
    state.ResumeTiming();
    const JointVector& cmd = controller.Tick(t, q, ref, rows.data(), num_rows);
    benchmark::DoNotOptimize(cmd.data());
    const TickDiagnostics& d = controller.diagnostics();
    solve_s += d.solve_time_s;
    iterations += d.iterations;
    qp_rows += d.qp_rows;
    q += 0.01 * cmd;
    if (++k % 200 == 0) {
      q << 0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2;
      controller.Reset();
    }
  }
  const double ticks = static_cast<double>(state.iterations());
  state.counters["solve_ns"] = 1e9 * solve_s / ticks;
  state.counters["qp_iters"] = iterations / ticks;
  state.counters["qp_rows"] = qp_rows / ticks;
}

void BM_Tick_ExactFirstOrder(benchmark::State& state) { RunTicks(state, {}); }
BENCHMARK(BM_Tick_ExactFirstOrder)->Arg(0)->Arg(4)->Arg(20);

void BM_Tick_FiniteDifferenceFirstOrder(benchmark::State& state) {
  ControllerOptions o;
  o.derivatives = DerivativeMethod::kFiniteDifference;
  RunTicks(state, o);
}
BENCHMARK(BM_Tick_FiniteDifferenceFirstOrder)->Arg(4);

void BM_Tick_ExactSecondOrder(benchmark::State& state) {
  ControllerOptions o;
  o.epsilon = 1.0;
  RunTicks(state, o);
}
BENCHMARK(BM_Tick_ExactSecondOrder)->Arg(4);

void BM_Tick_FiniteDifferenceSecondOrder(benchmark::State& state) {
  ControllerOptions o;
  o.epsilon = 1.0;
  o.derivatives = DerivativeMethod::kFiniteDifference;
  RunTicks(state, o);
}
BENCHMARK(BM_Tick_FiniteDifferenceSecondOrder)->Arg(4);

void BM_Tick_RelaxedExactFirstOrder(benchmark::State& state) {
  ControllerOptions o;
  o.relaxation.enabled = true;
  RunTicks(state, o);
}
BENCHMARK(BM_Tick_RelaxedExactFirstOrder)->Arg(4);

}  // namespace
}  // namespace reflex::ik
