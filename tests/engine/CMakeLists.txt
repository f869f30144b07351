# Tests of the closed loop (engine/): the Simulator on Baxter, its records, faults and dense
# safety check, and the reference path.
reflex_add_test(reflex_simulator_test SOURCES simulator_test.cc reference_path_test.cc
  DEPS reflex::engine LABELS unit)
