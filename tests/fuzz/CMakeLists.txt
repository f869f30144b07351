# Fuzzing of every parser of outside input (see README.md, "Sanitizers and fuzzing").
#
# Each fuzz target <name> has its body in <name>_fuzz.cc (REFLEX_FUZZ_TARGET(<name>) { ... }, see
# fuzz_target.h), its seed corpus in corpus/<name>/ and the inputs it once crashed on in
# regressions/<name>/. With REFLEX_FUZZ=ON (clang) each becomes the libFuzzer program
# reflex_fuzz_<name> (all of them: target reflex_fuzzers); in every build with tests,
# reflex_fuzz_regression_test replays all seeds and regressions through the same bodies.

set(REFLEX_FUZZ_TARGETS "")
# reflex_fuzz_target(<name> <libraries the body links>...)
macro(reflex_fuzz_target name)
  list(APPEND REFLEX_FUZZ_TARGETS ${name})
  set(REFLEX_FUZZ_DEPS_${name} ${ARGN})
endmacro()

# ---- The fuzz targets, one line each. ----------------------------------------------------------
reflex_fuzz_target(urdf_loader reflex::world reflex::ik)
reflex_fuzz_target(qp_file reflex::qp_file)
reflex_fuzz_target(manipulability_reference reflex::world)
reflex_fuzz_target(scenario_yaml reflex::scenario)
# The command lines of reflex and reflex_render, in-process, in a scratch folder (cli_sandbox.h).
reflex_fuzz_target(reflex_cli reflex::suite)
reflex_fuzz_target(render_cli reflex::render_command reflex::render)
# ------------------------------------------------------------------------------------------------

if(REFLEX_BUILD_TESTS)
  set(sources fuzz_regression_test.cc fuzz_target.cc cli_sandbox.cc)
  set(deps "")
  foreach(name IN LISTS REFLEX_FUZZ_TARGETS)
    list(APPEND sources ${name}_fuzz.cc)
    list(APPEND deps ${REFLEX_FUZZ_DEPS_${name}})
  endforeach()
  list(REMOVE_DUPLICATES deps)
  reflex_add_test(reflex_fuzz_regression_test SOURCES ${sources} DEPS ${deps} LABELS unit)
  reflex_path_definitions(reflex_fuzz_regression_test
  REFLEX_FUZZ_DIR "${CMAKE_CURRENT_SOURCE_DIR}"
  REFLEX_FUZZ_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")
endif()

if(REFLEX_FUZZ)
  add_custom_target(reflex_fuzzers)
  foreach(name IN LISTS REFLEX_FUZZ_TARGETS)
    # cli_sandbox.cc, compiled into every target, copies trees with world/atomic_file.h.
    reflex_add_executable(reflex_fuzz_${name}
      SOURCES fuzz_main.cc fuzz_target.cc cli_sandbox.cc ${name}_fuzz.cc
      DEPS ${REFLEX_FUZZ_DEPS_${name}} reflex::world)
    target_link_options(reflex_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    reflex_path_definitions(reflex_fuzz_${name}
  REFLEX_FUZZ_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios"
  REFLEX_ASSET_DIR "${PROJECT_SOURCE_DIR}/assets")
    add_dependencies(reflex_fuzzers reflex_fuzz_${name})
  endforeach()
  # For reflex.sh: the target names, one a line.
  list(JOIN REFLEX_FUZZ_TARGETS "\n" lines)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.txt "${lines}\n")
endif()
