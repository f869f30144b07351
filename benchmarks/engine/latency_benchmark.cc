// Tail latency of the closed-loop tick: p50, p99 and maximum of every phase of
// engine::Simulator::Step() (engine::kTickPhases: world, distances, controller, solve, record,
// plant, check, tick) over a whole 10 s scenario, for each plant.
//
// The scenario is scenarios/moving_several.yaml (four spheres moving around the arm while the
// hand rises 0.2 m: oscillating, circling, drifting and static), with its duration set to 10 s
// (1,000 ticks) and its plant replaced by the one benchmarked. One benchmark iteration is one
// whole run, timed by the Simulator's own TickTiming (the numbers every run's timing.json holds);
// each benchmark makes kRuns runs. Goal (issue 16, item 6): the tick's p99 ≤ 2× its median.
//
// Counters, per phase:
//  - <phase>_p50_us, <phase>_p99_us, <phase>_max_us: over every tick of every run (what a loop
//    on this machine sees);
//  - <phase>_min_p50_us, <phase>_min_p99_us, <phase>_min_max_us: the same statistics of each
//    tick's smallest time over the runs. The runs are bit-identical (the same QPs, the same
//    integrator steps, the same pairs), so the minimum keeps what the tick itself costs and
//    drops what happened to it on this machine (an interrupt, a preemption by another process,
//    a cache flushed meanwhile), which strikes a different tick in every run;
//  - tick_p99_over_p50 and tick_min_p99_over_p50: the goal's ratio, both ways.
//
// Run:
//   build/benchmarks/engine/reflex_latency_benchmark

#include <algorithm>
#include <array>
#include <exception>
#include <limits>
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

constexpr int kRuns = 7;

Scenario TenSecondScenario(plant::PlantKind plant) {
  std::vector<Scenario> runs =
      scenarios::LoadScenarioFile(std::string(REFLEX_SCENARIO_DIR) + "/moving_several.yaml");
  Scenario s = std::move(runs.front());
  s.duration = 10.0;
  s.plant = plant;
  return s;
}

void BM_TickPhases(benchmark::State& state, plant::PlantKind plant) {
  std::unique_ptr<Simulator> sim;
  try {
    sim = std::make_unique<Simulator>(TenSecondScenario(plant));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  SimulationResult all;           // every tick of every run (timing only)
  std::vector<TickTiming> least;  // per tick, each phase's smallest time over the runs
  for (auto _ : state) {
    const SimulationResult& r = sim->Run();
    if (!r.completed) {
      state.SkipWithError(("the run did not complete: " + r.failure).c_str());
      return;
    }
    state.PauseTiming();
    if (least.empty()) {
      least = r.timing;
    } else {
      for (std::size_t k = 0; k < least.size() && k < r.timing.size(); ++k) {
        for (const TickPhase& p : kTickPhases) {
          least[k].*p.field = std::min(least[k].*p.field, r.timing[k].*p.field);
        }
      }
    }
    all.timing.insert(all.timing.end(), r.timing.begin(), r.timing.end());
    state.ResumeTiming();
  }
  SimulationResult minima;
  minima.timing = least;
  const auto raw = PhaseStats(all);
  const auto intrinsic = PhaseStats(minima);
  for (std::size_t p = 0; p < kTickPhases.size(); ++p) {
    const std::string name = kTickPhases[p].name;
    state.counters[name + "_p50_us"] = raw[p].median * 1e6;
    state.counters[name + "_p99_us"] = raw[p].p99 * 1e6;
    state.counters[name + "_max_us"] = raw[p].max * 1e6;
    state.counters[name + "_min_p50_us"] = intrinsic[p].median * 1e6;
    state.counters[name + "_min_p99_us"] = intrinsic[p].p99 * 1e6;
    state.counters[name + "_min_max_us"] = intrinsic[p].max * 1e6;
    if (name == "tick") {
      state.counters["tick_p99_over_p50"] = raw[p].p99 / raw[p].median;
      state.counters["tick_min_p99_over_p50"] = intrinsic[p].p99 / intrinsic[p].median;
    }
  }
  state.counters["ticks"] = static_cast<double>(least.size());
}

BENCHMARK_CAPTURE(BM_TickPhases, kinematic, plant::PlantKind::kKinematic)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(kRuns)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TickPhases, rigid, plant::PlantKind::kRigid)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(kRuns)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TickPhases, series_elastic, plant::PlantKind::kSeriesElastic)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(kRuns)
    ->UseRealTime();

}  // namespace
}  // namespace reflex::engine
