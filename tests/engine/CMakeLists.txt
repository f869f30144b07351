# Tests of the closed loop (engine/): the Simulator on Baxter, its records, faults and dense
# safety check, and the reference path.
reflex_add_test(reflex_simulator_test SOURCES simulator_test.cc reference_path_test.cc
  DEPS reflex::engine LABELS unit)

# Closed-loop property campaign (500 seeded random runs, rigid and kinematic plants, moving
# obstacles below and above the documented speed bound): invariants at every tick and sub-step,
# KKT residuals of the controller's QPs. REFLEX_PROPERTY_SCALE scales the count (default 1.0,
# 0.1 under AddressSanitizer); see the top of the source.
reflex_add_test(reflex_property_test SOURCES property_test.cc DEPS reflex::engine
                LABELS property)

# Counts heap allocations in Simulator::Step (operator new, and Bullet's allocator: it needs
# Bullet's headers, the private interface target of world/collision).
reflex_add_test(reflex_simulator_alloc_test SOURCES simulator_alloc_test.cc
  DEPS reflex::engine reflex_bullet_float64 LABELS unit)
