// Distance queries of Baxter's left arm against many spheres: the broadphase cull makes far
// obstacles nearly free. Run with
//   --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <array>
#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "world/collision/collision_world.h"
#include "world/urdf_loader.h"

namespace reflex::world::collision {
namespace {

struct Scene {
  Scene()
      : model(LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf")),
        chain(ExtractChain(model, "base", "left_hand")),
        data(chain.MakeData()),
        world(model, chain, Options()) {
    q0.resize(7);
    q0 << 0, -0.55, 0, 0.75, 0, 1.26, 0;
    SetQ(q0);
  }

  static collision::CollisionWorldOptions Options() {
    collision::CollisionWorldOptions options;
    options.influence_distance = 0.3;
    return options;
  }

  void SetQ(const Eigen::VectorXd& q) {
    chain.ForwardKinematics(q, &data);
    world.Update(data);
  }

  // Four spheres 0.1–0.25 m from the wrist, elbow and forearm: always within d_i.
  void AddNear(bool moving) {
    const int frames[] = {2, 4, 5, 6};
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p =
          data.X_BJ[frames[i]].translation() + Eigen::Vector3d(0.0, 0.0, 0.25 + 0.02 * i);
      auto motion =
          moving ? collision::MakeCircularMotion(p, Eigen::Vector3d(1, 0, 1), 0.05, 0.5 + 0.1 * i)
                 : collision::MakeStaticMotion(p);
      world.AddObstacle(
          collision::SphereObstacle("near" + std::to_string(i), 0.05, std::move(motion)));
    }
  }

  // Spheres scattered in a 6 m × 6 m × 3 m box around the robot, except within 1.5 m of the
  // left arm's shoulder (far: beyond d_i of every link).
  void AddFar(int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(-3, 3), z(-1.5, 1.5);
    const Eigen::Vector3d shoulder = data.X_BJ[0].translation();
    for (int i = 0; i < count;) {
      const Eigen::Vector3d p(x(rng), x(rng), z(rng));
      if ((p - shoulder).norm() < 1.5) continue;
      world.AddObstacle(collision::SphereObstacle("far" + std::to_string(i), 0.05,
                                                  collision::MakeStaticMotion(p)));
      ++i;
    }
  }

  // Spheres scattered uniformly in a 4 m cube around the shoulder: most far, a few near.
  void AddScattered(int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-2, 2);
    const Eigen::Vector3d shoulder = data.X_BJ[0].translation();
    for (int i = 0; i < count; ++i) {
      world.AddObstacle(collision::SphereObstacle(
          "s" + std::to_string(i), 0.05,
          collision::MakeStaticMotion(shoulder + Eigen::Vector3d(u(rng), u(rng), u(rng)))));
    }
  }

  RobotModel model;
  ik::KinematicChain chain;
  ik::KinematicsData data;
  collision::CollisionWorld world;
  Eigen::VectorXd q0;
};

// The arm moves a little every iteration (so its AABBs move in the broadphase), then queries.
void RunArmQuery(benchmark::State& state, Scene* scene) {
  std::vector<collision::ProximityPair> pairs;
  Eigen::VectorXd q = scene->q0;
  int k = 0;
  std::size_t rows = 0;
  for (auto _ : state) {
    q(0) = scene->q0(0) + 0.02 * (k++ % 2);
    scene->SetQ(q);
    scene->world.ComputeProximity(&pairs);
    rows += pairs.size();
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["rows"] = static_cast<double>(rows) / static_cast<double>(state.iterations());
  state.counters["candidates"] = scene->world.last_candidate_pairs();
}

// Update + ComputeProximity with 4 near obstacles and range(0) far ones.
void BM_UpdateQuery_4Near_PlusFar(benchmark::State& state) {
  Scene scene;
  scene.AddNear(false);
  scene.AddFar(static_cast<int>(state.range(0)), 1);
  RunArmQuery(state, &scene);
}
BENCHMARK(BM_UpdateQuery_4Near_PlusFar)->Arg(0)->Arg(10)->Arg(100)->Arg(1000);

// Update + ComputeProximity against range(0) obstacles scattered in the workspace.
void BM_UpdateQuery_Scattered(benchmark::State& state) {
  Scene scene;
  scene.AddScattered(static_cast<int>(state.range(0)), 2);
  RunArmQuery(state, &scene);
}
BENCHMARK(BM_UpdateQuery_Scattered)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);

// The dense check without the cull, for comparison (the safety monitor's MinimumDistance()).
void BM_MinimumDistance_Scattered(benchmark::State& state) {
  Scene scene;
  scene.AddScattered(static_cast<int>(state.range(0)), 2);
  for (auto _ : state) benchmark::DoNotOptimize(scene.world.MinimumDistance());
}
BENCHMARK(BM_MinimumDistance_Scattered)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);

// A whole collision tick: forward kinematics, Update, SetObstaclesTime (4 near obstacles on
// circles), ComputeProximity and MakeCollisionRows.
void BM_Tick_4NearMoving(benchmark::State& state) {
  Scene scene;
  scene.AddNear(true);
  std::vector<collision::ProximityPair> pairs;
  std::vector<ik::CollisionRow> rows;
  Eigen::VectorXd q = scene.q0;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.01;
    q(0) = scene.q0(0) + 0.1 * std::sin(t);
    scene.SetQ(q);
    scene.world.SetObstaclesTime(t);
    scene.world.ComputeProximity(&pairs);
    scene.world.MakeCollisionRows(scene.data, pairs, &rows);
    benchmark::DoNotOptimize(rows.data());
  }
}
BENCHMARK(BM_Tick_4NearMoving);

// The records' query, side by side in one timing loop on a slowly moving arm: NearestObstacles(16)
// with the 4 near obstacles alone (near_ns) and with `far` far ones added (far_ns, ratio =
// far_ns / near_ns), and, on the world with the far ones, the exact distance of every obstacle
// (ObstacleDistances, what the records computed before NearestObstacles; all_ns, and
// all_over_nearest = all_ns / far_ns). Each side runs SetObstaclesTime first (every obstacle's
// lazy update), as a tick does. ranged_ns: on the world with the far ones, NearestObstacles(16)
// with the Simulator's recording range (0.5 m: what its records use beyond 16 obstacles),
// ranged_ratio = ranged_ns / near_ns.
void BM_NearestRatio(benchmark::State& state) {
  const int far = static_cast<int>(state.range(0));
  Scene a, b;
  a.AddNear(false);
  b.AddNear(false);
  b.AddFar(far, 3);
  std::vector<double> all(static_cast<std::size_t>(b.world.num_obstacles()));
  std::array<int, 16> index{};
  std::array<double, 16> distance{};
  std::array<Eigen::Vector3d, 16> p_link, p_obstacle;
  Eigen::VectorXd q = a.q0;
  std::array<char, 16> exact{};
  double t = 0.0, near_s = 0.0, far_s = 0.0, all_s = 0.0, ranged_s = 0.0;
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point x, Clock::time_point y) {
    return std::chrono::duration<double>(y - x).count();
  };
  for (auto _ : state) {
    t += 0.01;
    q(0) = a.q0(0) + 0.1 * std::sin(t);
    a.SetQ(q);
    b.SetQ(q);
    double min_distance = 0.0;
    const Clock::time_point t0 = Clock::now();
    a.world.SetObstaclesTime(t);
    a.world.NearestObstacles(16, index.data(), distance.data(), p_link.data(), p_obstacle.data(),
                             &min_distance);
    const Clock::time_point t1 = Clock::now();
    b.world.SetObstaclesTime(t);
    b.world.NearestObstacles(16, index.data(), distance.data(), p_link.data(), p_obstacle.data(),
                             &min_distance);
    const Clock::time_point t2 = Clock::now();
    b.world.ObstacleDistances(all.data());
    const Clock::time_point t3 = Clock::now();
    b.world.NearestObstacles(16, 0.5, index.data(), distance.data(), p_link.data(),
                             p_obstacle.data(), exact.data(), &min_distance);
    const Clock::time_point t4 = Clock::now();
    benchmark::DoNotOptimize(min_distance);
    near_s += seconds(t0, t1);
    far_s += seconds(t1, t2);
    all_s += seconds(t2, t3);
    ranged_s += seconds(t3, t4);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["near_ns"] = 1e9 * near_s / n;
  state.counters["far_ns"] = 1e9 * far_s / n;
  state.counters["ratio"] = near_s > 0.0 ? far_s / near_s : 0.0;
  state.counters["all_ns"] = 1e9 * all_s / n;
  state.counters["all_over_nearest"] = far_s > 0.0 ? all_s / far_s : 0.0;
  state.counters["ranged_ns"] = 1e9 * ranged_s / n;
  state.counters["ranged_ratio"] = near_s > 0.0 ? ranged_s / near_s : 0.0;
  state.counters["epochs"] = b.world.selection_epochs() / n;
}
BENCHMARK(BM_NearestRatio)->Arg(1000)->UseRealTime();

}  // namespace
}  // namespace reflex::world::collision
