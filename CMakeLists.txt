cmake_minimum_required(VERSION 3.22)
project(Reflex VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(REFLEX_WERROR "Treat warnings as errors on Reflex's own targets" ON)
option(REFLEX_BUILD_TESTS "Build the test suite" ON)
option(REFLEX_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(REFLEX_SANITIZE "Build Reflex's targets with AddressSanitizer and UBSan (build-asan/)" OFF)
option(REFLEX_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang; build-fuzz/)" OFF)
if(REFLEX_SANITIZE AND REFLEX_FUZZ)
  message(FATAL_ERROR "REFLEX_SANITIZE and REFLEX_FUZZ are separate builds; enable one of them")
endif()
if(REFLEX_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "REFLEX_FUZZ=ON needs clang (libFuzzer): configure with CXX=clang++")
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(ReflexHelpers)

# The libraries every part needs (Debian package names beside them; a missing one is reported at
# the end of the configure, with the apt-get command that installs everything missing).
reflex_find_package(Eigen3 libeigen3-dev 3.4 NO_MODULE)
reflex_find_package(urdfdom liburdfdom-dev)
reflex_find_package(yaml-cpp libyaml-cpp-dev)

# KDL (tests and benchmarks only) is found here, at the top, so that its imported targets are
# visible in every folder below.
if(REFLEX_BUILD_TESTS OR REFLEX_BUILD_BENCHMARKS)
  reflex_find_kdl()
endif()

add_subdirectory(ik)
add_subdirectory(world)
add_subdirectory(engine)
add_subdirectory(render)
add_subdirectory(scenarios)

if(REFLEX_BUILD_TESTS)
  enable_testing()
  reflex_find_package(GTest libgtest-dev)
  # Debian 12's libgtest-dev does not bring GoogleMock: libgmock-dev adds GTest::gmock.
  if(GTest_FOUND AND NOT TARGET GTest::gmock)
    reflex_missing(GoogleMock libgmock-dev)
  endif()
  include(GoogleTest)
  add_subdirectory(tests)
endif()

# tests/fuzz/ (added by tests/ too) holds the libFuzzer targets and their crash regressions.
if(REFLEX_FUZZ AND NOT REFLEX_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()

if(REFLEX_BUILD_BENCHMARKS)
  reflex_find_package(benchmark libbenchmark-dev)
  add_subdirectory(benchmarks)
endif()

reflex_missing_message(missing)
if(missing)
  message(FATAL_ERROR "${missing}")
endif()
