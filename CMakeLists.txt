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

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(ReflexHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)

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
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(REFLEX_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
