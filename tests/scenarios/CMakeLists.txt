# Tests of reflex::scenario: a complete file, the defaults, one test per kind of bad input (file,
# line and key path of the message), sweeps in product and zip modes, on the Baxter asset.
reflex_add_test(reflex_scenario_loader_test SOURCES scenario_loader_test.cc
  DEPS reflex::scenario LABELS unit)
reflex_path_definitions(reflex_scenario_loader_test
  REFLEX_SCENARIO_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")

# The scenario writer (reflex run --dump-config): every run of every scenarios/*.yaml file loads
# back to the same run and dumps byte-identically; every motion law and fault round-trips; the
# registry drives the loader's messages and the schema document; the command's files and exits.
reflex_add_test(reflex_dump_config_test SOURCES dump_config_test.cc DEPS reflex::scenario yaml-cpp
  LABELS unit)
reflex_path_definitions(reflex_dump_config_test
  REFLEX_COMMAND "$<TARGET_FILE:reflex>"
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(reflex_dump_config_test reflex)

# The runner and the reflex command: determinism across thread counts, atomic run folders, the
# key frame rendered twice, bad input refused; run outcomes and exit codes, SIGINT/SIGTERM, a
# killed run's leftovers, reruns, colliding names, a full disk (a tmpfs when run as root) and
# /dev/full.
reflex_add_test(reflex_runner_test SOURCES runner_test.cc DEPS reflex::suite LABELS unit)
reflex_path_definitions(reflex_runner_test
  REFLEX_COMMAND "$<TARGET_FILE:reflex>"
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(reflex_runner_test reflex)

# The runs' videos (video.mp4 through ffmpeg; ffprobe checks them): by default for moving
# obstacles, output.video, no ffmpeg or a failing one, odd sizes, a folder name with quotes.
reflex_add_test(reflex_video_test SOURCES video_test.cc DEPS reflex::suite reflex::render
  LABELS unit)

# reflex_render's command line: exit codes and messages, nothing written on bad input.
reflex_add_test(reflex_render_cli_test SOURCES render_cli_test.cc DEPS reflex::render_command
  reflex::render LABELS unit)
reflex_path_definitions(reflex_render_cli_test
  REFLEX_RENDER_COMMAND "$<TARGET_FILE:reflex_render_cli>")
add_dependencies(reflex_render_cli_test reflex_render_cli)

# reflex_kinematics_report on the Panda asset: its poses, the facts sheet's values, bad poses.
reflex_add_test(reflex_kinematics_report_test SOURCES kinematics_report_test.cc DEPS yaml-cpp
  LABELS unit)
reflex_path_definitions(reflex_kinematics_report_test
  REFLEX_KINEMATICS_REPORT_COMMAND "$<TARGET_FILE:reflex_kinematics_report>")
add_dependencies(reflex_kinematics_report_test reflex_kinematics_report)

# The controller presets and the controller.preset key.
reflex_add_test(reflex_preset_test SOURCES preset_test.cc DEPS reflex::scenario LABELS unit)

# The stored start pose of scenario 1 is what reflex_find_start_pose finds, and the paper_s1
# scenario files start there.
reflex_add_test(reflex_start_pose_test SOURCES start_pose_test.cc
  DEPS reflex::start_pose reflex::scenario yaml-cpp LABELS unit)
reflex_path_definitions(reflex_start_pose_test
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")

# Scenario descriptions: placeholders for measured figures, and no stale literal figure in any
# scenario file (scenarios/description.h).
reflex_add_test(reflex_description_test SOURCES description_test.cc DEPS reflex::scenario
  LABELS unit)
reflex_path_definitions(reflex_description_test
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")

# The paper's figures: runs named in words, every claim linked to its figures.
reflex_add_test(reflex_paper_figures_test SOURCES paper_figures_test.cc DEPS reflex::suite
  LABELS unit)
reflex_path_definitions(reflex_paper_figures_test
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")

# Sweeps past one machine and the QPs of any run: --shard K/N, `reflex report DIR...` (the merged
# runs equal the local ones exactly), --dump-qp replayed by reflex_qp_replay.
reflex_add_test(reflex_sweep_test SOURCES sweep_test.cc DEPS reflex::suite LABELS unit)
reflex_path_definitions(reflex_sweep_test
  REFLEX_COMMAND "$<TARGET_FILE:reflex>"
  REFLEX_QP_REPLAY "$<TARGET_FILE:reflex_qp_replay>"
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(reflex_sweep_test reflex reflex_qp_replay)
