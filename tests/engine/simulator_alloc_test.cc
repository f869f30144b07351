// Simulator::Step() makes no heap allocation once set up: neither through operator new (Reflex,
// std::vector, std::string) nor through Bullet's allocator (btAlignedAllocSetCustom), over a
// whole run on the rigid plant with two moving spheres near the arm, after a warm-up run and a
// Reset() (Bullet's pair cache keeps its capacity). Eigen's own allocations go through malloc
// and are checked by the controller's malloc-guard test; the records are reserved by Reset().

#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "engine/simulator.h"
#include "tests/alloc_counter.h"
#include "tests/engine/test_scenarios.h"

REFLEX_COUNTING_OPERATOR_NEW()

namespace reflex::engine {
namespace {

TEST(SimulatorAllocTest, StepDoesNotAllocateAfterSetUp) {
  test::InstallBulletCounter();
  ASSERT_TRUE(test::CountersAreLive());

  Scenario s = testing::BaxterLiftScenario(plant::PlantKind::kRigid);
  s.controller.alpha = 5000;
  s.obstacles.emplace_back(
      "bobbing", 0.05,
      world::collision::MakeLinearOscillation(Eigen::Vector3d(0.45, 0.45, 0.62),
                                              Eigen::Vector3d::UnitZ(), 0.08, 0.4));
  s.obstacles.emplace_back("intruder", 0.07,
                           world::collision::MakeIntruderMotion(Eigen::Vector3d(0.2, 1.0, 0.9),
                                                                "left_lower_elbow", 0.12));
  Simulator sim(s);
  sim.Run();  // warm-up: Bullet's pair cache and the plant reach their sizes
  sim.Reset();
  int rows = 0;
  test::StartCounting();
  while (sim.Step()) rows += sim.result().ticks.back().diagnostics.collision_rows;
  test::StopCounting();
  EXPECT_TRUE(sim.result().completed);
  EXPECT_GT(rows, 100);  // the spheres were near: the rows and the dense check did work
  EXPECT_EQ(test::g_new_calls.load(), 0);
  EXPECT_EQ(test::g_bullet_calls.load(), 0);
}

// More obstacles than a record holds: every tick measures all of them and keeps the 16 nearest
// (a partial selection over a reserved index array), still without allocating; kinematic plant,
// 40 static spheres far from the arm and the two moving ones above.
TEST(SimulatorAllocTest, RecordingTheNearestObstaclesDoesNotAllocate) {
  test::InstallBulletCounter();
  ASSERT_TRUE(test::CountersAreLive());
  Scenario s = testing::BaxterLiftScenario(plant::PlantKind::kKinematic);
  s.duration = 2.0;
  s.obstacles.emplace_back(
      "bobbing", 0.05,
      world::collision::MakeLinearOscillation(Eigen::Vector3d(0.45, 0.45, 0.62),
                                              Eigen::Vector3d::UnitZ(), 0.08, 0.4));
  for (int i = 0; i < 40; ++i) {
    s.obstacles.emplace_back(
        "far " + std::to_string(i), 0.02,
        world::collision::MakeStaticMotion(Eigen::Vector3d(3.0, 0.05 * i, 0.0)));
  }
  s.obstacles.emplace_back("intruder", 0.07,
                           world::collision::MakeIntruderMotion(Eigen::Vector3d(0.2, 1.0, 0.9),
                                                                "left_lower_elbow", 0.12));
  ASSERT_GT(static_cast<int>(s.obstacles.size()), kMaxRecordedObstacles);
  Simulator sim(s);
  sim.Run();
  sim.Reset();
  test::StartCounting();
  while (sim.Step()) {
  }
  test::StopCounting();
  EXPECT_TRUE(sim.result().completed);
  // The two near ones (index 0 and 41) are among the recorded ones at every tick.
  for (const TickRecord& t : sim.result().ticks) {
    ASSERT_EQ(t.num_obstacles, kMaxRecordedObstacles);
    EXPECT_EQ(t.obstacles[0].index, 0);
    EXPECT_EQ(t.obstacles[kMaxRecordedObstacles - 1].index, 41);
  }
  EXPECT_EQ(test::g_new_calls.load(), 0);
  EXPECT_EQ(test::g_bullet_calls.load(), 0);
}

}  // namespace
}  // namespace reflex::engine
