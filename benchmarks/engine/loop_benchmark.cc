// The whole closed loop (engine::Simulator): one control tick, and a whole 10 s scenario without
// images or files, on Baxter's left arm lifting the hand 0.2 m in 4 s (the engine tests'
// BaxterLiftScenario, α = 5000) for the kinematic, rigid and series-elastic plants.
//
// Run:
//   build/benchmarks/engine/reflex_loop_benchmark --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true   (one command line)
// (--benchmark_filter=BM_Tick/ for the ticks only). Times are wall-clock (UseRealTime).
//
// Goals (issue "the whole closed-loop tick"):
//  - BM_Tick/<plant>/4near: the whole tick (measurement, world update, distances with 4
//    obstacles near the arm, controller, plant step, dense safety check, records) ≤ 100 µs median.
//  - BM_Scenario10s/<plant>: a 10 s scenario without images ≥ 100× faster than real time
//    (counter real_time_factor = 10 s / wall time per run ≥ 100).
//  - 1,000 far obstacles (2–5 m from the robot) add ≤ 2× to the tick of 4:
//    BM_Tick/<plant>/4near_1000far against BM_Tick/<plant>/4near. The Simulator accepts at most
//    engine::kMaxObstacles (16) obstacles today, so that case reports the constructor's error;
//    BM_TickComposed runs the same tick assembled from the Simulator's public parts (FK,
//    CollisionWorld, IkController, Plant, the dense check on the culled pairs) with 0 or 1,000
//    far obstacles, with and without the per-tick exact distance of every obstacle that the
//    Simulator records (CollisionWorld::ObstacleDistances, unculled, linear in the obstacles).
//
// Counters of BM_Tick (medians over every measured tick of the Simulator's own TickTiming):
// control_us (world + distances + controller phases), plant_us, monitor_us (the
// check), tick_us (all, recording included); rows = mean collision rows given to the QP.
// The four near spheres (radius 5 cm) are placed from the link origins (FindLinkPose at q0),
// sideways, each 6 cm from the arm's surface at the start pose (d_s = 0.03 m < 6 cm < d_i =
// 0.15 m), so their rows are active.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <exception>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/plant/kinematic_plant.h"
#include "engine/plant/rigid_plant.h"
#include "engine/plant/series_elastic_plant.h"
#include "engine/reference_path.h"
#include "engine/scenario.h"
#include "engine/simulator.h"
#include "ik/ik_controller.h"
#include "tests/engine/test_scenarios.h"
#include "world/collision/collision_world.h"

namespace reflex::engine {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kAlpha = 5000.0;
constexpr double kNearRadius = 0.05;           // [m]
constexpr double kNearSurfaceDistance = 0.06;  // From the arm at q0 [m]: d_s < this < d_i.
constexpr int kFarObstacles = 1000;

Scenario LiftScenario(plant::PlantKind plant, double duration) {
  Scenario s = testing::BaxterLiftScenario(plant);
  s.name = "loop_benchmark";
  s.controller.alpha = kAlpha;
  s.duration = duration;
  return s;
}

double Micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Four spheres beside the elbow, forearm and wrist, each kNearSurfaceDistance from the arm at q0:
// from the link origin (Simulator::world().FindLinkPose) outwards along a horizontal direction,
// bisecting on the exact distance of a probe world.
std::vector<world::collision::SphereObstacle> NearObstacles() {
  const Scenario s = LiftScenario(plant::PlantKind::kKinematic, 1.0);
  const Simulator probe(s);
  world::collision::CollisionWorldOptions options;
  options.influence_distance = s.controller.influence_distance;
  world::collision::CollisionWorld world(probe.model(), probe.chain(), options);
  ik::KinematicsData data = probe.chain().MakeData();
  probe.chain().ForwardKinematics(s.q0, &data);
  world.Update(data);
  world.AddObstacle(world::collision::SphereObstacle(
      "probe", kNearRadius, world::collision::MakeStaticMotion(Eigen::Vector3d(9, 9, 9))));

  const std::array<const char*, 4> links = {"left_upper_elbow", "left_upper_forearm",
                                            "left_lower_forearm", "left_wrist"};
  const std::array<Eigen::Vector3d, 4> directions = {
      Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(1, 0, 0),
      Eigen::Vector3d(0, 1, 0)};
  std::vector<world::collision::SphereObstacle> obstacles;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const Eigen::Isometry3d* X_BL = probe.world().FindLinkPose(links[i]);
    if (X_BL == nullptr) throw std::runtime_error(std::string("no link ") + links[i]);
    auto distance_at = [&](double s_along) {
      const Eigen::Vector3d p = X_BL->translation() + s_along * directions[i];
      world.SetObstacleMotion(0, world::collision::MakeStaticMotion(p));
      double d = 0.0;
      world.ObstacleDistances(&d);
      return d;
    };
    double lo = 0.0, hi = 0.5;  // d(lo) < target ≤ d(hi) along the ray.
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (distance_at(mid) < kNearSurfaceDistance ? lo : hi) = mid;
    }
    obstacles.emplace_back(
        "near" + std::to_string(i), kNearRadius,
        world::collision::MakeStaticMotion(X_BL->translation() + hi * directions[i]));
  }
  return obstacles;
}

// `count` static spheres 2–5 m from the chain base, in random directions (fixed seed).
std::vector<world::collision::SphereObstacle> FarObstacles(int count) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> range(2.0, 5.0);
  std::vector<world::collision::SphereObstacle> obstacles;
  obstacles.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d u = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    obstacles.emplace_back("far" + std::to_string(i), kNearRadius,
                           world::collision::MakeStaticMotion(range(rng) * u));
  }
  return obstacles;
}

const std::vector<world::collision::SphereObstacle>& CachedNearObstacles() {
  static const std::vector<world::collision::SphereObstacle> near = NearObstacles();
  return near;
}

Scenario TickScenario(plant::PlantKind plant, int far) {
  Scenario s = LiftScenario(plant, 5.0);
  for (const world::collision::SphereObstacle& o : CachedNearObstacles())
    s.obstacles.emplace_back(o);
  for (const world::collision::SphereObstacle& o : FarObstacles(far)) s.obstacles.emplace_back(o);
  return s;
}

// Simulator::Step() per iteration over the 5 s lift; when the run ends, Reset() untimed.
void BM_Tick(benchmark::State& state, plant::PlantKind plant_kind, int far) {
  std::unique_ptr<Simulator> sim;
  try {
    sim = std::make_unique<Simulator>(TickScenario(plant_kind, far));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::vector<double> control, plant, monitor, tick;
  double rows = 0.0;
  auto harvest = [&]() {
    const SimulationResult& r = sim->result();
    for (const TickTiming& t : r.timing) {
      control.push_back((t.world_s + t.distances_s + t.controller_s) * 1e6);
      plant.push_back(t.plant_s * 1e6);
      monitor.push_back(t.check_s * 1e6);
      tick.push_back(t.tick_s * 1e6);
    }
    for (const TickRecord& t : r.ticks) rows += t.diagnostics.collision_rows;
  };
  for (auto _ : state) {
    if (!sim->Step()) {
      state.PauseTiming();
      if (!sim->result().completed) {
        state.SkipWithError(("plant failure: " + sim->result().failure).c_str());
        break;
      }
      harvest();
      sim->Reset();
      state.ResumeTiming();
    }
  }
  harvest();
  state.counters["obstacles"] = static_cast<double>(sim->world().num_obstacles());
  state.counters["rows"] = tick.empty() ? 0.0 : rows / static_cast<double>(tick.size());
  state.counters["control_us"] = Median(control);
  state.counters["plant_us"] = Median(plant);
  state.counters["monitor_us"] = Median(monitor);
  state.counters["tick_us"] = Median(tick);
}

// The Simulator's tick assembled from its public parts, for obstacle counts beyond
// kMaxObstacles: measurement, FK, world update, distances, rows, controller, plant step and the
// dense check on the culled pairs (as Simulator::Step and CheckDensely do), optionally with the
// per-tick exact distance of every obstacle that the Simulator records; no other recording.
class ComposedLoop {
 public:
  ComposedLoop(const Scenario& s, const Simulator& sim)
      : s_(s),
        chain_(sim.chain()),
        world_(sim.model(), chain_, WorldOptions(s)),
        controller_(chain_, ControllerOptionsOf(s)),
        data_(chain_.MakeData()),
        monitor_data_(chain_.MakeData()) {
    for (const ObstacleSpec& o : s.obstacles) world_.AddObstacle(o.Build());
    chain_.ForwardKinematics(s.q0, &data_);
    path_ = std::make_unique<ReferencePath>(data_.X_BT, s.path);
    switch (s.plant) {
      case plant::PlantKind::kKinematic:
        plant_ = std::make_unique<plant::KinematicPlant>(chain_.num_joints(),
                                                         s.plant_options.num_step_samples);
        break;
      case plant::PlantKind::kRigid:
        plant_ = std::make_unique<plant::RigidPlant>(chain_.description(), s.plant_options);
        break;
      case plant::PlantKind::kSeriesElastic:
        plant_ = std::make_unique<plant::SeriesElasticPlant>(chain_.description(), s.plant_options,
                                                             s.series_elastic);
        break;
    }
    const std::size_t pairs = static_cast<std::size_t>(world_.num_arm_links()) *
                              (s.obstacles.size() + world_.num_body_links() + 1);
    pairs_.reserve(pairs);
    rows_.reserve(pairs);
    distances_.resize(s.obstacles.size());
    num_ticks_ = static_cast<int>(std::llround(s.duration / s.controller.dt));
    Reset();
  }

  void Reset() {
    plant_->Reset(s_.q0, Eigen::VectorXd::Zero(chain_.num_joints()));
    controller_.Reset();
    world_.SetObstaclesTime(0.0);
    k_ = 0;
  }

  // Wall time of each part of the ticks run so far [µs].
  struct Parts {
    std::vector<double> world;           // FK, Update, ComputeProximity, MakeCollisionRows.
    std::vector<double> obstacles_time;  // SetObstaclesTime (every obstacle's motion law).
    std::vector<double> controller;      // Reference and IkController::Tick.
    std::vector<double> distances;       // ObstacleDistances (records; 0 when off).
    std::vector<double> plant;           // Plant::Step.
    std::vector<double> monitor;         // Dense check, SetQueryPose included.
    std::vector<double> query_pose;      // Of which SetQueryPose (every obstacle, each sub-step).
  };

  // One tick; false when the run is over (then Reset() is due) or the plant failed.
  bool Step(bool record_distances, double* min_distance) {
    const double dt = s_.controller.dt;
    const double t = k_ * dt;
    const Clock::time_point t0 = Clock::now();
    const ik::JointVector q = plant_->q();
    chain_.ForwardKinematics(q, &data_);
    world_.Update(data_);
    const Clock::time_point t1 = Clock::now();
    world_.SetObstaclesTime(t);
    const Clock::time_point t2 = Clock::now();
    world_.ComputeProximity(&pairs_);
    world_.MakeCollisionRows(data_, pairs_, &rows_);
    const Clock::time_point t3 = Clock::now();
    const ik::JointVector& command =
        controller_.Tick(t, q, path_->Evaluate(t), rows_.data(), static_cast<int>(rows_.size()));
    const Clock::time_point t4 = Clock::now();
    if (record_distances) world_.ObstacleDistances(distances_.data());
    const Clock::time_point t5 = Clock::now();
    if (!plant_->Step(command, dt).ok()) {
      failed_ = true;
      return false;
    }
    const Clock::time_point t6 = Clock::now();
    const int S = s_.safety_substeps;
    ik::JointVector q_sample;
    double query_pose = 0.0;
    for (int j = 1; j <= S && !pairs_.empty(); ++j) {
      const double s = static_cast<double>(j) / S;
      if (!plant_->SampleWithinLastStep(s, &q_sample)) break;
      chain_.ForwardKinematics(q_sample, &monitor_data_);
      const Clock::time_point pose_start = Clock::now();
      world_.SetQueryPose(monitor_data_, t + s * dt);
      query_pose += Micros(pose_start, Clock::now());
      for (const world::collision::ProximityPair& pair : pairs_) {
        if (pair.kind != world::collision::ProximityPair::kObstacle) continue;
        world_.PairDistance(pair, &scratch_);
        *min_distance = std::min(*min_distance, scratch_.distance);
      }
    }
    const Clock::time_point t7 = Clock::now();
    parts_.world.push_back(Micros(t0, t1) + Micros(t2, t3));
    parts_.obstacles_time.push_back(Micros(t1, t2));
    parts_.controller.push_back(Micros(t3, t4));
    parts_.distances.push_back(Micros(t4, t5));
    parts_.plant.push_back(Micros(t5, t6));
    parts_.monitor.push_back(Micros(t6, t7));
    parts_.query_pose.push_back(query_pose);
    return ++k_ < num_ticks_;
  }

  const Parts& parts() const { return parts_; }
  int num_rows() const { return static_cast<int>(rows_.size()); }
  bool failed() const { return failed_; }

 private:
  static world::collision::CollisionWorldOptions WorldOptions(const Scenario& s) {
    world::collision::CollisionWorldOptions options;
    options.influence_distance = s.controller.influence_distance;
    return options;
  }
  static ik::ControllerOptions ControllerOptionsOf(const Scenario& s) {
    ik::ControllerOptions options = s.controller;
    options.m_max = s.m_max;
    return options;
  }

  const Scenario& s_;
  const ik::KinematicChain& chain_;
  world::collision::CollisionWorld world_;
  ik::IkController controller_;
  ik::KinematicsData data_, monitor_data_;
  std::unique_ptr<ReferencePath> path_;
  std::unique_ptr<plant::Plant> plant_;
  std::vector<world::collision::ProximityPair> pairs_;
  std::vector<ik::CollisionRow> rows_;
  std::vector<double> distances_;
  world::collision::ProximityPair scratch_;
  int num_ticks_ = 0;
  int k_ = 0;
  bool failed_ = false;
  Parts parts_;
};

// BM_TickComposed/<plant>/<obstacles>/<records>: "with_distances" adds ObstacleDistances over
// every obstacle, as the Simulator's records do.
void BM_TickComposed(benchmark::State& state, plant::PlantKind plant_kind, int far,
                     bool record_distances) {
  const Scenario s = TickScenario(plant_kind, far);
  const Simulator sim(LiftScenario(s.plant, 1.0));  // Owns the model and chain.
  ComposedLoop loop(s, sim);
  double min_distance = std::numeric_limits<double>::infinity();
  double rows = 0.0;
  for (auto _ : state) {
    const bool more = loop.Step(record_distances, &min_distance);
    rows += loop.num_rows();
    if (!more) {
      state.PauseTiming();
      if (loop.failed()) {
        state.SkipWithError("plant failure");
        break;
      }
      loop.Reset();
      state.ResumeTiming();
    }
  }
  state.counters["obstacles"] = static_cast<double>(s.obstacles.size());
  state.counters["rows"] = benchmark::Counter(rows, benchmark::Counter::kAvgIterations);
  state.counters["min_distance_mm"] = 1e3 * min_distance;
  const ComposedLoop::Parts& parts = loop.parts();
  state.counters["world_us"] = Median(parts.world);
  state.counters["obstacles_time_us"] = Median(parts.obstacles_time);
  state.counters["controller_us"] = Median(parts.controller);
  state.counters["distances_us"] = Median(parts.distances);
  state.counters["plant_us"] = Median(parts.plant);
  state.counters["monitor_us"] = Median(parts.monitor);
  state.counters["query_pose_us"] = Median(parts.query_pose);
}

// BM_CheckRatio/<plant>/<obstacles>: the certified between-tick check against the former sampled
// one, side by side in one timing loop: two Simulators of the same scenario, one per check, are
// stepped alternately (the check only records, so both follow the same trajectory bit for bit),
// and a ComposedLoop of the same scenario is stepped with them for the controller's time.
// Counters (medians over the ticks): certified_us and sampled_us (TickTiming::check_s: the
// check, joint samples included), ratio = sampled / certified, tick_us (the whole kinematic tick
// with the certified check), controller_us (reference + IkController::Tick, from the
// ComposedLoop), control_us (TickTiming's world + distances + controller phases: measurement,
// world, distances and controller,
// the "controller" figure), check_share = certified_us / tick_us (goal ≤ 0.1),
// tick_over_control = tick_us / control_us (goal ≤ 2), tick_over_controller = tick_us /
// controller_us, evaluations = mean narrowphase evaluations per tick of the certified check.
void BM_CheckRatio(benchmark::State& state, plant::PlantKind plant_kind, int far) {
  const Scenario s = TickScenario(plant_kind, far);
  std::unique_ptr<Simulator> certified, sampled;
  try {
    certified = std::make_unique<Simulator>(s);
    sampled = std::make_unique<Simulator>(s);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  sampled->set_safety_check(Simulator::SafetyCheck::kSampled);
  const Simulator owner(LiftScenario(s.plant, 1.0));  // Owns the model and chain.
  ComposedLoop loop(s, owner);
  std::vector<double> a, b, tick, control, controller;
  double evaluations = 0.0;
  long ticks = 0;
  auto harvest = [&]() {
    const SimulationResult& x = certified->result();
    const SimulationResult& y = sampled->result();
    for (std::size_t k = 0; k < x.timing.size() && k < y.timing.size(); ++k) {
      const TickTiming& t = x.timing[k];
      a.push_back(t.check_s * 1e6);
      b.push_back(y.timing[k].check_s * 1e6);
      tick.push_back(t.tick_s * 1e6);
      control.push_back((t.world_s + t.distances_s + t.controller_s) * 1e6);
    }
  };
  double min_distance = std::numeric_limits<double>::infinity();
  for (auto _ : state) {
    const bool more = certified->Step();
    sampled->Step();
    evaluations += certified->interval_check_stats().evaluations;
    ++ticks;
    const bool loop_more = loop.Step(false, &min_distance);
    if (!more || !loop_more) {
      state.PauseTiming();
      if (!certified->result().completed || loop.failed()) {
        state.SkipWithError("plant failure");
        break;
      }
      harvest();
      certified->Reset();
      sampled->Reset();
      loop.Reset();
      state.ResumeTiming();
    }
  }
  harvest();
  const std::vector<double>& c = loop.parts().controller;
  controller.assign(c.begin(), c.end());
  const double ma = Median(a), mb = Median(b), mt = Median(tick), mc = Median(controller);
  state.counters["certified_us"] = ma;
  state.counters["sampled_us"] = mb;
  state.counters["ratio"] = ma > 0.0 ? mb / ma : 0.0;
  state.counters["tick_us"] = mt;
  state.counters["controller_us"] = mc;
  state.counters["check_share"] = mt > 0.0 ? ma / mt : 0.0;
  state.counters["tick_over_controller"] = mc > 0.0 ? mt / mc : 0.0;
  const double mk = Median(control);
  state.counters["control_us"] = mk;
  state.counters["tick_over_control"] = mk > 0.0 ? mt / mk : 0.0;
  state.counters["evaluations"] = ticks > 0 ? evaluations / static_cast<double>(ticks) : 0.0;
}

// BM_FarRatio/<plant>: the tick with 4 near obstacles against the same tick with 1,000 far ones
// added, side by side in one timing loop (two Simulators stepped alternately). Counters (medians
// of TickTiming::tick_s): near_us, far_us, ratio = far_us / near_us (goal ≤ 1.2), epochs = the
// far world's NearestObstacles epochs per tick.
void BM_FarRatio(benchmark::State& state, plant::PlantKind plant_kind) {
  std::unique_ptr<Simulator> near, far;
  try {
    near = std::make_unique<Simulator>(TickScenario(plant_kind, 0));
    far = std::make_unique<Simulator>(TickScenario(plant_kind, kFarObstacles));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::vector<double> a, b;
  long ticks = 0;
  auto harvest = [&]() {
    for (const TickTiming& t : near->result().timing) a.push_back(t.tick_s * 1e6);
    for (const TickTiming& t : far->result().timing) b.push_back(t.tick_s * 1e6);
  };
  const int epochs_before = far->world().selection_epochs();
  for (auto _ : state) {
    const bool more = near->Step();
    far->Step();
    ++ticks;
    if (!more) {
      state.PauseTiming();
      if (!near->result().completed || !far->result().completed) {
        state.SkipWithError("plant failure");
        break;
      }
      harvest();
      near->Reset();
      far->Reset();
      state.ResumeTiming();
    }
  }
  harvest();
  const double ma = Median(a), mb = Median(b);
  state.counters["near_us"] = ma;
  state.counters["far_us"] = mb;
  state.counters["ratio"] = ma > 0.0 ? mb / ma : 0.0;
  state.counters["epochs"] =
      ticks > 0 ? static_cast<double>(far->world().selection_epochs() - epochs_before) /
                      static_cast<double>(ticks)
                : 0.0;
}

// A whole 10 s run (Reset + Run; no files, no images) with the 4 near obstacles per iteration.
void BM_Scenario10s(benchmark::State& state, plant::PlantKind plant_kind) {
  constexpr double kDuration = 10.0;
  Scenario s = LiftScenario(plant_kind, kDuration);
  for (const world::collision::SphereObstacle& o : CachedNearObstacles())
    s.obstacles.emplace_back(o);
  Simulator sim(s);
  const Clock::time_point start = Clock::now();
  const std::clock_t cpu_start = std::clock();
  for (auto _ : state) {
    const SimulationResult& result = sim.Run();
    if (!result.completed) {
      state.SkipWithError(("plant failure: " + result.failure).c_str());
      break;
    }
    benchmark::DoNotOptimize(result.ticks.data());
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  state.counters["ticks"] = sim.num_ticks();
  state.counters["real_time_factor"] = kDuration * static_cast<double>(state.iterations()) / wall;
  // The same against the process's CPU time: what a machine not shared with others would give.
  state.counters["cpu_real_time_factor"] =
      kDuration * static_cast<double>(state.iterations()) / cpu;
}

constexpr std::array<plant::PlantKind, 3> kPlants = {
    plant::PlantKind::kKinematic, plant::PlantKind::kRigid, plant::PlantKind::kSeriesElastic};

std::string ObstaclesName(int far) {
  return far == 0 ? "4near" : "4near_" + std::to_string(far) + "far";
}

int RegisterBenchmarks() {
  for (plant::PlantKind plant : kPlants) {
    for (int far : {0, kFarObstacles}) {
      const std::string name = std::string("BM_Tick/") + ToString(plant) + "/" + ObstaclesName(far);
      benchmark::RegisterBenchmark(name.c_str(), BM_Tick, plant, far)
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (plant::PlantKind plant : kPlants) {
    for (int far : {0, kFarObstacles}) {
      for (bool records : {false, true}) {
        const std::string name = std::string("BM_TickComposed/") + ToString(plant) + "/" +
                                 ObstaclesName(far) + (records ? "/with_distances" : "/culled");
        benchmark::RegisterBenchmark(name.c_str(), BM_TickComposed, plant, far, records)
            ->UseRealTime()
            ->Unit(benchmark::kMicrosecond);
      }
    }
  }
  for (plant::PlantKind plant : kPlants) {
    for (int far : {0, kFarObstacles}) {
      const std::string name =
          std::string("BM_CheckRatio/") + ToString(plant) + "/" + ObstaclesName(far);
      benchmark::RegisterBenchmark(name.c_str(), BM_CheckRatio, plant, far)
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (plant::PlantKind plant : kPlants) {
    const std::string name = std::string("BM_FarRatio/") + ToString(plant);
    benchmark::RegisterBenchmark(name.c_str(), BM_FarRatio, plant)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
  for (plant::PlantKind plant : kPlants) {
    const std::string name = std::string("BM_Scenario10s/") + ToString(plant);
    benchmark::RegisterBenchmark(name.c_str(), BM_Scenario10s, plant)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  return 0;
}
[[maybe_unused]] const int kRegistered = RegisterBenchmarks();

}  // namespace
}  // namespace reflex::engine
