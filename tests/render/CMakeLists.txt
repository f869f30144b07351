# Tests of reflex::render: unit tests (camera, scene, renderer, PNG, text) and the image snapshot
# tests against the goldens in tests/snapshots (ctest label `snapshot`).
#
# Regenerate the goldens after an intended visual change with
#   cmake --build <build> --target reflex_update_render_goldens
# (it runs reflex_render_snapshots --write-goldens <repo>/tests/snapshots).
set(REFLEX_SNAPSHOT_DIR ${PROJECT_SOURCE_DIR}/tests/snapshots)
set(REFLEX_SNAPSHOT_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/snapshot_failures)

add_library(reflex_render_snapshot_cases STATIC snapshot_cases.cc)
target_link_libraries(reflex_render_snapshot_cases PUBLIC reflex::render reflex::world)
reflex_tests_include_dir(tests_staging)
target_include_directories(reflex_render_snapshot_cases PUBLIC ${tests_staging})
reflex_path_definitions(reflex_render_snapshot_cases
  REFLEX_ASSET_DIR "${PROJECT_SOURCE_DIR}/assets"
  REFLEX_SNAPSHOT_DIR "${REFLEX_SNAPSHOT_DIR}"
  REFLEX_SNAPSHOT_OUT_DIR "${REFLEX_SNAPSHOT_OUT_DIR}")
reflex_target_defaults(reflex_render_snapshot_cases)

reflex_add_test(reflex_render_test SOURCES render_test.cc
  DEPS reflex::render reflex::render_command reflex::world
  LABELS unit)
reflex_path_definitions(reflex_render_test
  REFLEX_TEST_OUT_DIR "${CMAKE_CURRENT_BINARY_DIR}")

# render/text.h: FreeType text, the caption font found through fontconfig.
reflex_add_test(reflex_text_test SOURCES text_test.cc DEPS reflex::render LABELS unit)
reflex_path_definitions(reflex_text_test
  REFLEX_TEST_OUT_DIR "${CMAKE_CURRENT_BINARY_DIR}")

# reflex::plot (render/plot.h); ReadPng comes from reflex::render. The demo figures land in
# <build>/tests/render/plot_test/.
reflex_add_test(reflex_plot_test SOURCES plot_test.cc DEPS reflex::plot reflex::render LABELS unit)
reflex_path_definitions(reflex_plot_test
  REFLEX_TEST_OUT_DIR "${CMAKE_CURRENT_BINARY_DIR}")

reflex_add_test(reflex_render_snapshot_test SOURCES snapshot_test.cc
  DEPS reflex_render_snapshot_cases LABELS snapshot)

reflex_add_executable(reflex_render_snapshots SOURCES render_snapshots_main.cc
  DEPS reflex_render_snapshot_cases)

add_custom_target(reflex_update_render_goldens
  COMMAND reflex_render_snapshots --write-goldens ${REFLEX_SNAPSHOT_DIR}
  COMMENT "Regenerating the render snapshot goldens in ${REFLEX_SNAPSHOT_DIR}"
  VERBATIM)
