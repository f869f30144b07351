# Tests of reflex::collision: distance queries against closed forms, the broadphase cut, the
# rows' Jacobians by finite differences on Baxter, the motion laws, and allocation counts.
reflex_add_test(reflex_collision_world_test SOURCES collision_world_test.cc
  DEPS reflex::collision LABELS unit)
reflex_add_test(reflex_obstacles_test SOURCES obstacles_test.cc
  DEPS reflex::collision LABELS unit)
# Counts heap allocations, including Bullet's own (btAlignedAllocSetCustom), so it needs Bullet's
# headers: the private interface target of world/collision.
reflex_add_test(reflex_collision_alloc_test SOURCES collision_alloc_test.cc
  DEPS reflex::collision Reflex::bullet_float64 LABELS unit)
