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
  DEPS reflex::engine Reflex::bullet_float64 LABELS unit)

# The records as files: timeseries.csv, obstacles.csv and joint_events.csv read back with an
# RFC 4180 reader (0, 1, 16, 17, 4096 obstacles, hostile names); joint-limit events.
reflex_add_test(reflex_recording_test SOURCES recording_test.cc DEPS reflex::engine LABELS unit)

# The certified between-tick check against the sampled one at 10 and at 1000 instants per tick, on
# worlds where fast spheres graze the arm between the instants.
reflex_add_test(reflex_interval_check_test SOURCES interval_check_test.cc DEPS reflex::engine
  LABELS unit)
