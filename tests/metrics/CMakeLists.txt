# Metric assertions on the scenario suite (label `metric`): one ctest case runs every scenario
# file of scenarios/ (no images, no plots) into the build tree as a fixture; the gtest cases then
# read the runs' summary.json files.
set(REFLEX_METRIC_OUT ${CMAKE_CURRENT_BINARY_DIR}/suite)
file(GLOB REFLEX_SCENARIO_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
# The suite runs into an empty folder: the assertions must read this build's runs only, never run
# folders left by an earlier build whose scenario files expanded differently (folders made before
# the runner marked its own are not removed by a rerun).
add_test(NAME metric_suite_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${REFLEX_METRIC_OUT})
set_tests_properties(metric_suite_clean PROPERTIES FIXTURES_SETUP metric_suite_clean LABELS metric)
add_test(NAME metric_suite_run
  COMMAND reflex run ${REFLEX_SCENARIO_FILES} --out ${REFLEX_METRIC_OUT} --no-images --no-plots
          --quiet)
set_tests_properties(metric_suite_run PROPERTIES FIXTURES_SETUP metric_suite
  FIXTURES_REQUIRED metric_suite_clean LABELS metric TIMEOUT 900)

add_executable(reflex_metric_test metric_test.cc)
target_link_libraries(reflex_metric_test PRIVATE yaml-cpp Eigen3::Eigen GTest::gtest GTest::gtest_main)
reflex_path_definitions(reflex_metric_test
  REFLEX_METRIC_OUT "${REFLEX_METRIC_OUT}"
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")
reflex_target_defaults(reflex_metric_test)
gtest_discover_tests(reflex_metric_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS metric FIXTURES_REQUIRED metric_suite)

# The paper's claims recomputed from the run files against summary.md's verdicts, and README.md's
# claims table against summary.md's.
add_executable(reflex_claims_test claims_test.cc)
target_link_libraries(reflex_claims_test PRIVATE yaml-cpp GTest::gtest GTest::gtest_main)
reflex_path_definitions(reflex_claims_test
  REFLEX_METRIC_OUT "${REFLEX_METRIC_OUT}"
  REFLEX_README "${PROJECT_SOURCE_DIR}/README.md")
reflex_target_defaults(reflex_claims_test)
gtest_discover_tests(reflex_claims_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS metric FIXTURES_REQUIRED metric_suite)
