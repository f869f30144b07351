// Simulator::Step() makes no heap allocation once set up: neither through operator new (Reflex,
// std::vector, std::string) nor through Bullet's allocator (btAlignedAllocSetCustom), over a
// whole run on the rigid plant with two moving spheres near the arm, after a warm-up run and a
// Reset() (Bullet's pair cache keeps its capacity). Eigen's own allocations go through malloc
// and are checked by the controller's malloc-guard test; the records are reserved by Reset().

#include <atomic>
#include <cstdlib>
#include <new>

#include <LinearMath/btAlignedAllocator.h>
#include <gtest/gtest.h>

#include "engine/simulator.h"
#include "tests/engine/test_scenarios.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<int> g_new_calls{0};
std::atomic<int> g_bullet_calls{0};

void* CountingBulletAlloc(std::size_t size) {
  if (g_counting.load()) g_bullet_calls.fetch_add(1);
  return std::malloc(size);
}
void CountingBulletFree(void* p) { std::free(p); }
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load()) g_new_calls.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace reflex::engine {
namespace {

TEST(SimulatorAllocTest, StepDoesNotAllocateAfterSetUp) {
  btAlignedAllocSetCustom(CountingBulletAlloc, CountingBulletFree);
  // Both counters are live (otherwise the zeros below would prove nothing).
  g_counting = true;
  int* volatile probe = new int(1);  // volatile: the allocation cannot be elided
  delete probe;
  btAlignedFree(btAlignedAlloc(64, 16));
  g_counting = false;
  ASSERT_EQ(g_new_calls.load(), 1);
  ASSERT_EQ(g_bullet_calls.load(), 1);
  g_new_calls = 0;
  g_bullet_calls = 0;

  Scenario s = testing::BaxterLiftScenario(PlantKind::kRigid);
  s.controller.alpha = 5000;
  s.obstacles.emplace_back("bobbing", 0.05,
                           world::MakeLinearOscillation(Eigen::Vector3d(0.45, 0.45, 0.62),
                                                        Eigen::Vector3d::UnitZ(), 0.08, 0.4));
  s.obstacles.emplace_back(
      "intruder", 0.07,
      world::MakeIntruderMotion(Eigen::Vector3d(0.2, 1.0, 0.9), "left_lower_elbow", 0.12));
  Simulator sim(s);
  sim.Run();  // warm-up: Bullet's pair cache and the plant reach their sizes
  sim.Reset();
  int rows = 0;
  g_counting = true;
  while (sim.Step()) rows += sim.result().ticks.back().diagnostics.collision_rows;
  g_counting = false;
  EXPECT_TRUE(sim.result().completed);
  EXPECT_GT(rows, 100);  // the spheres were near: the rows and the dense check did work
  EXPECT_EQ(g_new_calls.load(), 0);
  EXPECT_EQ(g_bullet_calls.load(), 0);
}

}  // namespace
}  // namespace reflex::engine
