# Tests of reflex::scenario: a complete file, the defaults, one test per kind of bad input (file,
# line and key path of the message), sweeps in product and zip modes, on the Baxter asset.
reflex_add_test(reflex_scenario_loader_test SOURCES scenario_loader_test.cc
  DEPS reflex::scenario LABELS unit)
target_compile_definitions(reflex_scenario_loader_test PRIVATE
  REFLEX_SCENARIO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
