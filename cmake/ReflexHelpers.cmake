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

# ---- Finding dependencies ----------------------------------------------------------------------
# Every third-party dependency is found through reflex_find_package() (or, where there is no CMake
# config, by hand followed by reflex_missing()). A dependency that is not there does not stop the
# configure at once: it is collected, and the end of the top-level CMakeLists.txt stops with one message that names every missing Debian package and the one
# apt-get command that installs them all, instead of a CMake stack trace per package.

# reflex_missing(<what> <debian package>): record a missing dependency.
function(reflex_missing what debian)
  set_property(GLOBAL APPEND PROPERTY REFLEX_MISSING_PACKAGES "${debian}")
  set_property(GLOBAL APPEND PROPERTY REFLEX_MISSING_WHAT "${what} (${debian})")
endfunction()

# reflex_find_package(<Name> <debian package> [find_package arguments...]): find_package(<Name>
# ... QUIET); when <Name> is not found, record <debian package> as missing. A macro, so that the
# package's variables and imported targets land in the caller's scope as with find_package.
macro(reflex_find_package name debian)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    reflex_missing("${name}" "${debian}")
  endif()
endmacro()

# reflex_missing_message(<var>): set <var> to the message that names everything recorded missing
# (empty when nothing is). The top-level CMakeLists.txt stops with it, so that the error is one
# message without a call stack.
function(reflex_missing_message var)
  get_property(packages GLOBAL PROPERTY REFLEX_MISSING_PACKAGES)
  get_property(what GLOBAL PROPERTY REFLEX_MISSING_WHAT)
  set(text "")
  if(packages)
    list(REMOVE_DUPLICATES packages)
    list(REMOVE_DUPLICATES what)
    list(JOIN packages " " packages)
    list(JOIN what ", " what)
    set(text "missing dependencies: ${what}. Install them with `apt-get install ${packages}` "
      "(./reflex.sh installs what each of its commands needs), or switch off the part that "
      "needs them (-DREFLEX_BUILD_TESTS=OFF, -DREFLEX_BUILD_BENCHMARKS=OFF).")
    string(CONCAT text ${text})
  endif()
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# reflex_find_kdl(): the interface target reflex::kdl (Orocos KDL with kdl_parser), used only by
# tests and benchmarks as an independent implementation. kdl_parser ships a catkin-generated
# CMake config that drags in ROS packages, so its header and library are found by hand.
function(reflex_find_kdl)
  if(TARGET reflex_kdl)
    return()
  endif()
  reflex_find_package(orocos_kdl liborocos-kdl-dev)
  find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
  find_library(KDL_PARSER_LIBRARY kdl_parser)
  if(NOT KDL_PARSER_INCLUDE_DIR OR NOT KDL_PARSER_LIBRARY)
    reflex_missing(kdl_parser libkdl-parser-dev)
  endif()
  add_library(reflex_kdl INTERFACE)
  add_library(reflex::kdl ALIAS reflex_kdl)
  if(orocos_kdl_FOUND AND KDL_PARSER_INCLUDE_DIR AND KDL_PARSER_LIBRARY)
    target_link_libraries(reflex_kdl INTERFACE ${KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
    target_include_directories(reflex_kdl SYSTEM INTERFACE ${KDL_PARSER_INCLUDE_DIR}
      ${orocos_kdl_INCLUDE_DIRS})
  endif()
endfunction()

# reflex_find_pkg_config(<prefix> <module> <debian package>): pkg_check_modules(<prefix>
# IMPORTED_TARGET <module>), recording <debian package> as missing when the module (or pkg-config
# itself) is not there.
macro(reflex_find_pkg_config prefix module debian)
  if(NOT PKG_CONFIG_FOUND)
    find_package(PkgConfig QUIET)
  endif()
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})
    if(NOT ${prefix}_FOUND)
      reflex_missing("${module}" "${debian}")
    endif()
  else()
    reflex_missing(pkg-config pkg-config)
  endif()
endmacro()
