// Tail latency of the closed-loop tick: p50, p99 and maximum of every phase of
// engine::Simulator::Step() (engine::kTickPhases: world, distances, controller, solve, record,
// plant, check, tick) over a whole 10 s scenario, for each plant.
//
// The scenario is scenarios/moving_several.yaml (four spheres moving around the arm while the
// hand rises 0.2 m: oscillating, circling, drifting and static), with its duration set to 10 s
// and its plant replaced by the one benchmarked; one benchmark iteration is one whole run (1,000
// ticks), and the counters are that run's order statistics from the Simulator's own TickTiming
// (the same numbers every run's timing.json holds). Goal (issue 16, item 6): the tick's
// p99 ≤ 2× its median (counter tick_p99_over_p50).
//
// Each plant runs twice: `wall` times the phases by the wall clock (what timing.json holds),
// `thread_cpu` by the thread's CPU time, which leaves out the time the benchmark waited while
// another process had the core: on a shared machine the wall-clock tail is mostly the
// scheduler's (a preempted tick lasts a time slice, milliseconds), the CPU-time tail is the
// tick's own (more QP iterations, more integrator steps, more pairs near).
//
// Run:
//   build/benchmarks/engine/reflex_latency_benchmark --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true   (one command line)
// The aggregates' median row gives the median over the repetitions of each counter.

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/recording.h"
#include "engine/scenario.h"
#include "engine/simulator.h"
#include "scenarios/scenario_loader.h"

namespace reflex::engine {
namespace {

Scenario TenSecondScenario(PlantKind plant) {
  std::vector<Scenario> runs =
      scenario::LoadScenarioFile(std::string(REFLEX_SCENARIO_DIR) + "/moving_several.yaml");
  Scenario s = std::move(runs.front());
  s.duration = 10.0;
  s.plant = plant;
  return s;
}

void BM_TickPhases(benchmark::State& state, PlantKind plant, Simulator::TimingClock clock) {
  std::unique_ptr<Simulator> sim;
  try {
    sim = std::make_unique<Simulator>(TenSecondScenario(plant));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  sim->set_timing_clock(clock);
  for (auto _ : state) {
    const SimulationResult& r = sim->Run();
    if (!r.completed) {
      state.SkipWithError(("the run did not complete: " + r.failure).c_str());
      return;
    }
  }
  const auto stats = PhaseStats(sim->result());
  for (std::size_t p = 0; p < kTickPhases.size(); ++p) {
    const std::string name = kTickPhases[p].name;
    state.counters[name + "_p50_us"] = stats[p].median * 1e6;
    state.counters[name + "_p99_us"] = stats[p].p99 * 1e6;
    state.counters[name + "_max_us"] = stats[p].max * 1e6;
    if (name == "tick") state.counters["tick_p99_over_p50"] = stats[p].p99 / stats[p].median;
  }
  state.counters["ticks"] = static_cast<double>(sim->result().timing.size());
}

#define REFLEX_TICK_PHASES(plant, kind)                                                          \
  BENCHMARK_CAPTURE(BM_TickPhases, plant / wall, kind, Simulator::TimingClock::kWall)            \
      ->Unit(benchmark::kMillisecond)                                                            \
      ->Iterations(1)                                                                            \
      ->UseRealTime();                                                                           \
  BENCHMARK_CAPTURE(BM_TickPhases, plant / thread_cpu, kind, Simulator::TimingClock::kThreadCpu) \
      ->Unit(benchmark::kMillisecond)                                                            \
      ->Iterations(1)                                                                            \
      ->UseRealTime()

REFLEX_TICK_PHASES(kinematic, PlantKind::kKinematic);
REFLEX_TICK_PHASES(rigid, PlantKind::kRigid);
REFLEX_TICK_PHASES(series_elastic, PlantKind::kSeriesElastic);

}  // namespace
}  // namespace reflex::engine
