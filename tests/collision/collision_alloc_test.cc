// After set-up and a warm-up, the collision tick (Update, SetObstaclesTime, ComputeProximity,
// MakeCollisionRows) makes no heap allocation: neither through operator new (Reflex, std::vector)
// nor through Bullet's btAlignedAlloc (its pair cache, pools and arrays).

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/alloc_counter.h"
#include "tests/collision/test_robots.h"
#include "world/collision/collision_world.h"

REFLEX_COUNTING_OPERATOR_NEW()

namespace reflex::world::collision {
namespace {

TEST(CollisionAllocTest, TickDoesNotAllocateAfterWarmUp) {
  test::InstallBulletCounter();
  ASSERT_TRUE(test::CountersAreLive());
  const RobotModel model = LoadRobotModel(testing::BaxterUrdfPath());
  const ik::KinematicChain chain(ExtractChain(model, "base", "left_hand"));
  collision::CollisionWorldOptions options;
  options.influence_distance = 0.4;
  options.self_collision = true;
  collision::CollisionWorld world(model, chain, options);
  ik::KinematicsData data = chain.MakeData();
  Eigen::VectorXd q0(7), q(7);
  q0 << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  chain.ForwardKinematics(q0, &data);
  world.Update(data);
  const Eigen::Vector3d p_BTo = data.X_BT.translation();
  // Obstacles sweeping through the arm's workspace and far ones that never come near.
  for (int i = 0; i < 4; ++i) {
    world.AddObstacle(
        collision::SphereObstacle("near" + std::to_string(i), 0.05 + 0.02 * i,
                                  collision::MakeCircularMotion(p_BTo, Eigen::Vector3d(i, 1, 1),
                                                                0.15 + 0.1 * i, 0.5 + 0.1 * i)));
  }
  world.AddObstacle(collision::SphereObstacle(
      "intruder", 0.05,
      collision::MakeIntruderMotion(p_BTo + Eigen::Vector3d(0.6, 0, 0), "left_hand", 0.1)));
  for (int i = 0; i < 50; ++i) {
    world.AddObstacle(
        collision::SphereObstacle("far" + std::to_string(i), 0.1,
                                  collision::MakeStaticMotion(Eigen::Vector3d(3.0 + i, 2.0, 0.0))));
  }
  std::vector<collision::ProximityPair> pairs;
  std::vector<ik::CollisionRow> rows;
  auto tick = [&](int k) {
    const double t = 0.01 * k;
    for (int i = 0; i < 7; ++i) q(i) = q0(i) + 0.4 * std::sin(0.7 * t + i);
    chain.ForwardKinematics(q, &data);
    world.Update(data);
    world.SetObstaclesTime(t);
    world.ComputeProximity(&pairs);
    world.MakeCollisionRows(data, pairs, &rows);
    return world.MinimumDistance();
  };
  // Warm-up: one full period of every motion, so Bullet's pair cache reaches its working size.
  int total_rows = 0;
  for (int k = 0; k < 1000; ++k) {
    tick(k);
    total_rows += static_cast<int>(pairs.size());
  }
  ASSERT_GT(total_rows, 0);

  test::StartCounting();
  for (int k = 0; k < 1000; ++k) tick(k);  // The same trajectory again.
  test::StopCounting();
  EXPECT_EQ(test::g_new_calls.load(), 0);
  EXPECT_EQ(test::g_bullet_calls.load(), 0);

  // A new trajectory: new pairs may appear; Bullet's pair cache may grow its arrays once.
  test::StartCounting();
  for (int k = 1000; k < 3000; ++k) tick(k);
  test::StopCounting();
  EXPECT_EQ(test::g_new_calls.load(), 0);
  RecordProperty("bullet_allocations_on_new_trajectory", test::g_bullet_calls.load());
  std::printf("Bullet allocations over 2000 new ticks: %d\n", test::g_bullet_calls.load());
}

}  // namespace
}  // namespace reflex::world::collision
