reflex_add_executable(reflex_max_manipulability SOURCES max_manipulability_main.cc
  DEPS reflex::ik reflex::world)
reflex_add_executable(reflex_kinematics_report SOURCES kinematics_report_main.cc
  DEPS reflex::ik reflex::world)

# reflex::scenario: the scenario file loader (YAML -> engine::Scenario, validation, sweeps).
reflex_add_library(scenario SOURCES description.cc scenario_loader.cc loader/reader.cc
    loader/registry.cc loader/sweeps.cc loader/writer.cc
  PUBLIC_DEPS reflex::engine reflex::plant reflex::collision reflex::ik
  PRIVATE_DEPS yaml-cpp reflex::world)

# reflex::suite: running scenarios (threads, atomic run folders, plots, key frames) and the
# suite report (summary.md, the paper's claims, figures 7 and 13, report.html).
reflex_add_library(suite
  SOURCES claims.cc command.cc frames.cc paper_figures.cc run_record.cc runner.cc
    suite_report.cc video_encoder.cc
  PUBLIC_DEPS reflex::engine reflex::render reflex::plot reflex::scenario
  PRIVATE_DEPS yaml-cpp reflex::qp_file
)
reflex_path_definitions(reflex_suite
  REFLEX_SCENARIO_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
find_package(Threads REQUIRED)
target_link_libraries(reflex_suite PRIVATE Threads::Threads)

# The start-pose search for scenario 1 (scenarios/start_pose_search.h), its program and its test.
reflex_add_library(start_pose SOURCES start_pose_search.cc
  PUBLIC_DEPS reflex::engine PRIVATE_DEPS reflex::world)
reflex_add_executable(reflex_find_start_pose SOURCES reflex_find_start_pose_main.cc
  DEPS reflex::start_pose)

reflex_add_executable(reflex SOURCES reflex_main.cc DEPS reflex::suite)
foreach(family paper_scenarios moving_obstacles)
  reflex_add_executable(reflex_${family} SOURCES ${family}_main.cc DEPS reflex::suite)
  reflex_path_definitions(reflex_${family}
  REFLEX_SCENARIO_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()
