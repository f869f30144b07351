# Helpers shared by every Reflex target: warnings, sanitizers and the add_* wrappers.

set(REFLEX_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
    -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)

# REFLEX_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on every Reflex target (the CI's
# second build, build-asan/). Any report aborts the test (-fno-sanitize-recover=all).
# REFLEX_FUZZ: the libFuzzer build (clang only, build-fuzz/): Reflex code gets coverage
# instrumentation and ASan + UBSan; the fuzz targets in tests/fuzz/ link libFuzzer's main.
set(REFLEX_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
set(REFLEX_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)

function(reflex_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE ${REFLEX_WARNING_FLAGS})
  if(REFLEX_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(REFLEX_SANITIZE)
    target_compile_options(${target} PRIVATE ${REFLEX_SANITIZE_FLAGS})
    # GCC 12 with -fsanitize=address gives false -Wmaybe-uninitialized inside libstdc++'s
    # <regex> (the std::function of its NFA states; https://gcc.gnu.org/PR105616), so that
    # warning is off in this build only. The normal build keeps it as an error.
    # -Wmismatched-new-delete is also false here: at -O1 GCC inlines the tests' replaced global
    # operator delete (std::free, matching their replaced operator new's std::malloc) and then
    # warns that gtest's `new` is freed; ASan checks every allocation/deallocation pair at run
    # time instead (alloc_dealloc_mismatch).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-mismatched-new-delete)
    endif()
    target_link_options(${target} PRIVATE ${REFLEX_SANITIZE_FLAGS})
  endif()
  if(REFLEX_FUZZ)
    target_compile_options(${target} PRIVATE ${REFLEX_FUZZ_FLAGS})
    target_link_options(${target} PRIVATE ${REFLEX_FUZZ_FLAGS})
  endif()
endfunction()

# reflex_add_library(name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates target reflex_<name> with alias reflex::<name>; headers are included as
# "<folder>/<file>.h" from the repository root.
function(reflex_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(reflex_${name} ${ARG_SOURCES})
  add_library(reflex::${name} ALIAS reflex_${name})
  target_include_directories(reflex_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(reflex_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  reflex_target_defaults(reflex_${name})
endfunction()

# reflex_add_executable(name SOURCES ... [DEPS ...])
function(reflex_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  reflex_target_defaults(${name})
endfunction()

# reflex_add_test(name SOURCES ... [DEPS ...] [LABELS ...])
# One GoogleTest executable; each TEST becomes its own ctest case (gtest_discover_tests).
function(reflex_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE REFLEX_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
  reflex_target_defaults(${name})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # Tests that must not run under the sanitizers get the label no_sanitizer (the list and the
  # reasons are in tests/CMakeLists.txt; reflex.sh skips the label in build-asan/).
  if(name IN_LIST REFLEX_NO_SANITIZER_TESTS)
    list(APPEND ARG_LABELS no_sanitizer)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# reflex_add_benchmark(name SOURCES ... [DEPS ...])
function(reflex_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE REFLEX_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
  reflex_target_defaults(${name})
endfunction()

# reflex_find_kdl(): the interface target reflex::kdl (Orocos KDL with kdl_parser), used only by
# tests and benchmarks as an independent implementation. kdl_parser ships a catkin-generated
# CMake config that drags in ROS packages, so its header and library are found by hand.
function(reflex_find_kdl)
  if(TARGET reflex_kdl)
    return()
  endif()
  find_package(orocos_kdl REQUIRED)
  find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
  find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
  add_library(reflex_kdl INTERFACE)
  add_library(reflex::kdl ALIAS reflex_kdl)
  target_link_libraries(reflex_kdl INTERFACE ${KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
  target_include_directories(reflex_kdl SYSTEM INTERFACE ${KDL_PARSER_INCLUDE_DIR}
    ${orocos_kdl_INCLUDE_DIRS})
endfunction()
