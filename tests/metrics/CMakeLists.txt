# Metric assertions on the scenario suite (label `metric`): one ctest case runs every scenario
# file of scenarios/ (no images, no plots) into the build tree as a fixture; the gtest cases then
# read the runs' summary.json files.
set(REFLEX_METRIC_OUT ${CMAKE_CURRENT_BINARY_DIR}/suite)
file(GLOB REFLEX_SCENARIO_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
add_test(NAME metric_suite_run
  COMMAND reflex run ${REFLEX_SCENARIO_FILES} --out ${REFLEX_METRIC_OUT} --no-images --no-plots
          --quiet)
set_tests_properties(metric_suite_run PROPERTIES FIXTURES_SETUP metric_suite LABELS metric
  TIMEOUT 900)

add_executable(reflex_metric_test metric_test.cc)
target_link_libraries(reflex_metric_test PRIVATE yaml-cpp GTest::gtest GTest::gtest_main)
target_compile_definitions(reflex_metric_test PRIVATE REFLEX_METRIC_OUT="${REFLEX_METRIC_OUT}")
reflex_target_defaults(reflex_metric_test)
gtest_discover_tests(reflex_metric_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS metric FIXTURES_REQUIRED metric_suite)
