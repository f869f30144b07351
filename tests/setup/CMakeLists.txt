# Tests of the set-up itself: a configure with a dependency missing must stop with one message that
# names the Debian package to install (not a CMake stack trace).
add_test(NAME setup_missing_package_message
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/missing_package
          -P ${CMAKE_CURRENT_SOURCE_DIR}/missing_package_test.cmake)
set_tests_properties(setup_missing_package_message PROPERTIES LABELS unit TIMEOUT 300)

# ---- The package (label `package`) -------------------------------------------------------------
# examples/track_step built out of tree against this build installed into a scratch prefix, and
# run on Baxter (package_test.cmake). In the sanitizer build the example is built with the same
# sanitizer flags, which the installed static libraries need at link time.
set(reflex_example_flags "")
if(REFLEX_SANITIZE)
  list(JOIN REFLEX_SANITIZE_FLAGS " " reflex_example_flags)
elseif(REFLEX_FUZZ)
  list(JOIN REFLEX_FUZZ_FLAGS " " reflex_example_flags)
endif()
set(reflex_launcher "")
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(reflex_launcher "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
endif()
add_test(NAME package_install_and_use
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package -DCXX=${CMAKE_CXX_COMPILER}
          ${reflex_launcher} "-DCXX_FLAGS=${reflex_example_flags}"
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
set_tests_properties(package_install_and_use PROPERTIES LABELS package TIMEOUT 600)

# ik alone configures and builds with Eigen alone (ik_only_test.cmake).
add_test(NAME package_ik_only
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/ik_only -DCXX=${CMAKE_CXX_COMPILER}
          ${reflex_launcher} -P ${CMAKE_CURRENT_SOURCE_DIR}/ik_only_test.cmake)
set_tests_properties(package_ik_only PROPERTIES LABELS package TIMEOUT 900)

# ---- The layers (label `layering`) -------------------------------------------------------------
# The #include lines of ik/ world/ engine/ render/ scenarios/ against the allowed graph.
add_test(NAME layering_includes
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.cmake)
set_tests_properties(layering_includes PROPERTIES LABELS "layering;unit")
# The same check on a scratch tree with three crossing includes must fail and name each one.
add_test(NAME layering_includes_detects_violations
  COMMAND ${CMAKE_COMMAND} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/layering_fixture
          -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/layering_check.cmake
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_fixture_test.cmake)
set_tests_properties(layering_includes_detects_violations PROPERTIES LABELS "layering;unit")
# The `namespace reflex...` openings of ik/ world/ engine/ render/ scenarios/ against their folders
# (ik/qp/ is reflex::ik::qp; ik/errors.h, the project-wide error types, is reflex).
add_test(NAME layering_namespaces
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/namespace_check.cmake)
set_tests_properties(layering_namespaces PROPERTIES LABELS "layering;unit")
# The same check on a scratch tree with five wrong namespaces must fail and name each one.
add_test(NAME layering_namespaces_detects_violations
  COMMAND ${CMAKE_COMMAND} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/namespace_fixture
          -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/namespace_check.cmake
          -P ${CMAKE_CURRENT_SOURCE_DIR}/namespace_fixture_test.cmake)
set_tests_properties(layering_namespaces_detects_violations PROPERTIES LABELS "layering;unit")

# The build enforces the layers: each probe is one #include compiled with the include path of the
# library it links (EXCLUDE_FROM_ALL object libraries); layering_compile_test.cmake builds them and
# expects the "no" probes to fail on exactly that header and the "yes" probes to compile.
set(reflex_probes
  "no ik world/robot_model.h" "no ik engine/simulator.h" "no ik render/scene.h"
  "no errors ik/kinematic_chain.h" "no qp ik/ik_controller.h"
  "no world world/collision/collision_world.h" "no world engine/plant/plant.h"
  "no collision engine/simulator.h"
  "no render engine/simulator.h" "no render world/collision/obstacles.h"
  "no render scenarios/runner.h"
  "no engine render/scene.h" "no engine scenarios/runner.h"
  "yes ik ik/ik_controller.h" "yes world ik/kinematic_chain.h"
  "yes render world/robot_model.h" "yes engine world/collision/collision_world.h")
set(reflex_probe_list "")
foreach(probe IN LISTS reflex_probes)
  separate_arguments(probe)
  list(GET probe 0 expect)
  list(GET probe 1 lib)
  list(GET probe 2 header)
  string(MAKE_C_IDENTIFIER "layering_probe_${lib}_${header}" target)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/layering_probes/${target}.cc)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n")
  add_library(${target} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${target} PRIVATE reflex::${lib})
  list(APPEND reflex_probe_list "${expect}:${target}:${header}")
endforeach()
add_test(NAME layering_compile
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} "-DPROBES=${reflex_probe_list}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_compile_test.cmake)
set_tests_properties(layering_compile PROPERTIES LABELS "layering;unit" TIMEOUT 600
  RUN_SERIAL TRUE)

# ---- No Baxter assumption in the code (label `layering`) -----------------------------------------
# No code line (comments excepted) of ik/ world/ engine/ render/ scenarios/ names Baxter or one of
# its left_*/right_* joints and links (read from assets/baxter/baxter.urdf); the scanner's own
# test runs it on a text with every case. FILE:LINE of each hit in the failure.
reflex_add_test(reflex_robot_neutral_test SOURCES robot_neutral_test.cc DEPS reflex::world
  LABELS "layering;unit")
reflex_path_definitions(reflex_robot_neutral_test REFLEX_SOURCE_DIR "${PROJECT_SOURCE_DIR}")
