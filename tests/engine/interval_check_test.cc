// The certified between-tick check (engine/interval_check.h) against brute force, on worlds built
// so that dips below d_s happen between the sampled check's instants: fast spheres that graze a
// link of the moving arm at a random instant of a tick, with a random miss distance around d_s.
//
// The arm ignores the obstacles (obstacle_avoidance off), so every run follows the free lift's
// trajectory, which places the obstacles: at a random tick k, link and direction, a probe world at
// the free run's q_k gives the point c at a chosen distance d_s + δ from the link (δ uniform in
// [−1, 0.3] mm), and the sphere passes through c at t_k + φ T (φ uniform in (0, 1)), moving
// sideways at 1–6 m/s: a graze whose dip, when δ < 0, lasts ~2 √(2 D |δ|) / v (D the centre
// distance), often less than the 1 ms between the sampled check's instants. Laws: constant
// velocity, a linear oscillation through c (several grazes), piecewise-linear waypoints that kink
// at c (a velocity jump at the graze) and a circle through c.
//
// Per tick, on the kinematic and the rigid plant: every tick on which the sampled check at 10 or
// at kFineSamples instants sees a dip must be flagged by the certified check; the comparison is
// made non-vacuous by requiring dips, and ticks where only the fine brute force sees the dip
// (between the 10 instants).

#include "engine/interval_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/simulator.h"
#include "tests/engine/test_scenarios.h"
#include "world/collision/collision_world.h"

namespace reflex::engine {
namespace {

// The fine brute force: the largest safety_substeps a scenario may ask for (engine/limits.h).
constexpr int kFineSamples = kMaxSafetySubsteps;
constexpr int kObstaclesPerRun = 10;

struct Counts {
  long certified = 0, sampled = 0, fine = 0, fine_only = 0, certified_only = 0;
  long evaluations = 0, possible_dips = 0, ticks = 0;
};

Scenario GrazingScenario(plant::PlantKind plant, unsigned seed) {
  Scenario s = testing::BaxterLiftScenario(plant);
  s.obstacle_avoidance = false;
  Simulator free_run(s);
  const SimulationResult& free = free_run.Run();
  const double T = s.controller.dt;
  const double d_s = s.controller.security_distance;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  world::collision::CollisionWorldOptions options;
  options.influence_distance = s.controller.influence_distance;
  world::collision::CollisionWorld probe(free_run.model(), free_run.chain(), options);
  probe.AddObstacle(world::collision::SphereObstacle(
      "probe", 0.05, world::collision::MakeStaticMotion(Eigen::Vector3d(9, 9, 9))));
  ik::KinematicsData data = free_run.chain().MakeData();
  const int ticks = static_cast<int>(free.ticks.size());
  for (int i = 0; i < kObstaclesPerRun; ++i) {
    // Spread over the run, after the first second (the obstacles start far from the arm).
    const int k = 100 + (ticks - 110) * i / kObstaclesPerRun +
                  static_cast<int>(uniform(rng) * (ticks - 110) / kObstaclesPerRun);
    free_run.chain().ForwardKinematics(free.ticks[static_cast<std::size_t>(k)].q, &data);
    probe.Update(data);
    const int link = 2 + static_cast<int>(uniform(rng) * (probe.num_arm_links() - 2));
    const Eigen::Vector3d origin = probe.FindLinkPose(probe.arm_link_name(link))->translation();
    Eigen::Vector3d u(uniform(rng) - 0.5, uniform(rng) - 0.5, uniform(rng) - 0.5);
    u.normalize();
    const double radius = 0.02 + 0.04 * uniform(rng);
    const double target = d_s + (-1e-3 + 1.3e-3 * uniform(rng));
    probe.SetObstacleMotion(0, world::collision::MakeStaticMotion(Eigen::Vector3d(9, 9, 9)));
    auto distance_at = [&](double along) {
      probe.SetObstacleMotion(0, world::collision::MakeStaticMotion(origin + along * u));
      double d = 0.0;
      probe.ObstacleDistances(&d);
      return d;
    };
    // Outwards from the link origin until the distance is above the target, then bisect.
    double lo = 0.0, hi = 0.05;
    while (distance_at(hi) < target && hi < 2.0) hi *= 2.0;
    if (!(distance_at(hi) >= target)) continue;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (distance_at(mid) < target ? lo : hi) = mid;
    }
    const Eigen::Vector3d c = origin + hi * u;
    const Eigen::Vector3d side = u.unitOrthogonal();
    const double speed = 1.0 + 5.0 * uniform(rng);
    const double t_c = (k + uniform(rng)) * T;
    const std::string name = "graze" + std::to_string(i);
    std::unique_ptr<world::collision::MotionLaw> law;
    switch (i % 4) {
      case 0:
        law = world::collision::MakeConstantVelocityMotion(c - speed * t_c * side, speed * side);
        break;
      case 1: {
        // c + A sin(ω (t − t_c)) side: through c at t_c at speed A ω.
        const double amplitude = 0.25;
        const double omega = speed / amplitude;
        law = world::collision::MakeLinearOscillation(c, side, amplitude, omega / (2.0 * M_PI),
                                                      -omega * t_c);
        break;
      }
      case 2: {
        // In along `side`, out along `side` turned by 90° about u: a kink at c at t_c.
        const Eigen::Vector3d out = u.cross(side);
        law = world::collision::MakeWaypointMotion(
            {0.0, t_c, t_c + 2.0}, {c - speed * t_c * side, c, c + 2.0 * speed * out},
            world::collision::WaypointInterpolation::kPiecewiseLinear);
        break;
      }
      default: {
        // A circle of radius 0.3 m tangent to `side` at c, through c at t_c.
        const double r = 0.3;
        const double omega = speed / r;
        // p = centre + r (cos θ e1 + sin θ e2), e1 = n.unitOrthogonal(): at θ = 0 (t = t_c)
        // the sphere is at centre + r e1 = c.
        const Eigen::Vector3d normal = side.cross(u).normalized();
        const Eigen::Vector3d centre = c - r * normal.unitOrthogonal();
        law = world::collision::MakeCircularMotion(centre, normal, r, omega / (2.0 * M_PI),
                                                   -omega * t_c);
        break;
      }
    }
    // The Simulator refuses an obstacle that starts within d_s: keep only those 1 cm beyond.
    free_run.chain().ForwardKinematics(s.q0, &data);
    probe.Update(data);
    probe.SetObstacleMotion(0, law->Clone());
    double d0 = 0.0;
    probe.ObstacleDistances(&d0);
    if (d0 > d_s + 0.01) s.obstacles.emplace_back(name, radius, std::move(law));
  }
  return s;
}

Counts Compare(const Scenario& s) {
  Counts counts;
  Simulator certified(s);
  Simulator sampled(s);
  sampled.set_safety_check(Simulator::SafetyCheck::kSampled);
  Scenario fine_scenario = s;
  fine_scenario.safety_substeps = kFineSamples;
  Simulator fine(fine_scenario);
  fine.set_safety_check(Simulator::SafetyCheck::kSampled);
  certified.Reset();
  while (certified.Step()) {
    counts.evaluations += certified.interval_check_stats().evaluations;
    counts.possible_dips += certified.interval_check_stats().possible_dips;
  }
  EXPECT_TRUE(certified.result().completed) << certified.result().failure;
  const std::vector<TickRecord>& a = certified.result().ticks;
  const std::vector<TickRecord>& b = sampled.Run().ticks;
  const std::vector<TickRecord>& x = fine.Run().ticks;
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.size(), x.size());
  const double d_s = s.controller.security_distance;
  for (std::size_t k = 0; k < a.size() && k < b.size() && k < x.size(); ++k) {
    EXPECT_TRUE(a[k].q == x[k].q) << "the runs diverge at tick " << k;
    const bool flag = (a[k].events & kEventSecurityViolation) != 0;
    const bool flag10 = (b[k].events & kEventSecurityViolation) != 0;
    const bool flag_fine = (x[k].events & kEventSecurityViolation) != 0;
    EXPECT_EQ(flag, a[k].dense_min_distance < d_s) << k;
    EXPECT_FALSE(flag10 && !flag) << s.name << ": tick " << k
                                  << ": the 10-sample check sees a dip the certified one misses ("
                                  << b[k].dense_min_distance << " m)";
    EXPECT_FALSE(flag_fine && !flag) << s.name << ": tick " << k << ": the " << kFineSamples
                                     << "-sample check sees a dip the certified one misses ("
                                     << x[k].dense_min_distance << " m)";
    ++counts.ticks;
    counts.certified += flag;
    counts.sampled += flag10;
    counts.fine += flag_fine;
    counts.fine_only += flag_fine && !flag10;
    counts.certified_only += flag && !flag_fine;
  }
  return counts;
}

TEST(IntervalCheckTest, FindsEveryDipTheBruteForceFindsOnGrazingWorlds) {
  Counts total;
  for (plant::PlantKind plant : {plant::PlantKind::kKinematic, plant::PlantKind::kRigid}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      Scenario s = GrazingScenario(plant, seed);
      s.name = std::string("grazing_") + ToString(plant) + "_" + std::to_string(seed);
      const Counts c = Compare(s);
      total.certified += c.certified;
      total.sampled += c.sampled;
      total.fine += c.fine;
      total.fine_only += c.fine_only;
      total.certified_only += c.certified_only;
      total.evaluations += c.evaluations;
      total.possible_dips += c.possible_dips;
      total.ticks += c.ticks;
    }
  }
  std::printf(
      "grazing worlds: %ld ticks; ticks with a dip: certified %ld, 10 samples %ld, %d samples %ld "
      "(%ld of them between the 10), certified only %ld; %.2f evaluations per tick, %ld possible "
      "dips\n",
      total.ticks, total.certified, total.sampled, kFineSamples, total.fine, total.fine_only,
      total.certified_only, static_cast<double>(total.evaluations) / total.ticks,
      total.possible_dips);
  // Not vacuous: dips that both brute forces see, and dips only the fine one sees.
  EXPECT_GT(total.sampled, 0);
  EXPECT_GT(total.fine_only, 0);
  // The bound never had to give up on a gap (the header's claim).
  EXPECT_EQ(total.possible_dips, 0);
}

// The joint bounds the certification rests on hold for every plant's dense output: over random
// sub-intervals of every tick, every finite-difference slope of q (an average of q̇) is within
// V_j and every second difference (an average of q̈) within A_j.
TEST(IntervalCheckTest, JointBoundsHoldOnEveryPlant) {
  for (plant::PlantKind plant :
       {plant::PlantKind::kKinematic, plant::PlantKind::kRigid, plant::PlantKind::kSeriesElastic}) {
    Scenario s = testing::BaxterLiftScenario(plant);
    s.duration = 1.0;
    Simulator sim(s);
    world::collision::CollisionWorldOptions options;
    options.influence_distance = s.controller.influence_distance;
    world::collision::CollisionWorld world(sim.model(), sim.chain(), options);
    IntervalCheck check(sim.chain(), &world, s.controller.security_distance, s.safety_substeps);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const double T = s.controller.dt;
    const int n = sim.chain().num_joints();
    int checked = 0;
    double worst_v = 0.0, worst_a = 0.0;  // The largest slope / bound ratios (A > 1 rad/s²).
    sim.Reset();
    while (sim.Step()) {
      const double t0 = sim.result().ticks.back().t;
      ASSERT_TRUE(check.Run(sim.plant(), t0, T, sim.result().ticks.back().q, {}, false, nullptr));
      for (int trial = 0; trial < 20; ++trial) {
        double s0 = uniform(rng), s1 = uniform(rng);
        if (s0 > s1) std::swap(s0, s1);
        ik::JointVector V, A;
        check.JointBounds(s0, s1, &V, &A);
        constexpr int kPoints = 64;
        ik::JointVector q_prev, q, q_next;
        const double h = (s1 - s0) / kPoints;
        if (!(h > 1e-4)) continue;  // h·T ≥ 1 µs: the differences' rounding stays tiny.
        for (int i = 1; i < kPoints; ++i) {
          ASSERT_TRUE(sim.plant().SampleWithinLastStep(s0 + (i - 1) * h, &q_prev));
          ASSERT_TRUE(sim.plant().SampleWithinLastStep(s0 + i * h, &q));
          ASSERT_TRUE(sim.plant().SampleWithinLastStep(s0 + (i + 1) * h, &q_next));
          for (int j = 0; j < n; ++j) {
            const double slope = std::abs(q_next[j] - q[j]) / (h * T);
            const double second = std::abs(q_next[j] - 2.0 * q[j] + q_prev[j]) / (h * h * T * T);
            // Rounding of the differences: ~1e-15 rad, over h·T ≥ 1e-6 s (≤ 1e-9 rad/s) and
            // (h·T)² ≥ 1e-12 s² (≤ 1e-3 rad/s²).
            EXPECT_LE(slope, V[j] + 1e-8) << ToString(plant) << " joint " << j;
            EXPECT_LE(second, A[j] + 1e-2) << ToString(plant) << " joint " << j;
            if (V[j] > 1e-6) worst_v = std::max(worst_v, slope / V[j]);
            if (A[j] > 1.0) worst_a = std::max(worst_a, second / A[j]);
            ++checked;
          }
        }
      }
    }
    EXPECT_GT(checked, 1000);
    std::printf("%s: %d differences, largest slope / V %.3f, second difference / A %.3f\n",
                ToString(plant), checked, worst_v, worst_a);
  }
}

}  // namespace
}  // namespace reflex::engine
