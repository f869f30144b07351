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

# The parts to build. ik (the controller: Eigen only) is always built; each other part needs the
# ones named beside it, and is switched off, with a message, when one of them is off. The tests,
# the benchmarks and the fuzz targets need every part. `-DREFLEX_BUILD_WORLD=OFF` alone builds ik
# with Eigen alone.
option(REFLEX_BUILD_WORLD "Build reflex::world (URDF loader; urdfdom, yaml-cpp, console_bridge)" ON)
option(REFLEX_BUILD_COLLISION "Build reflex::collision (world/collision; Bullet); needs world" ON)
option(REFLEX_BUILD_ENGINE "Build reflex::engine (closed loop, plants; SUNDIALS); needs collision"
  ON)
option(REFLEX_BUILD_RENDER "Build reflex::render (OSMesa, libpng, FreeType); needs world" ON)
option(REFLEX_BUILD_SCENARIOS "Build the scenario suite (scenarios/; PLplot); needs engine, render"
  ON)
set(reflex_parts WORLD COLLISION ENGINE RENDER SCENARIOS)
set(reflex_needs_COLLISION WORLD)
set(reflex_needs_ENGINE WORLD COLLISION)
set(reflex_needs_RENDER WORLD)
set(reflex_needs_SCENARIOS ENGINE RENDER)
set(reflex_switched_off "")
set(reflex_all_parts TRUE)
foreach(part IN LISTS reflex_parts)
  if(REFLEX_BUILD_${part})
    foreach(need IN LISTS reflex_needs_${part})
      if(NOT REFLEX_BUILD_${need})
        # A normal variable of the same name hides the cache entry here and below; the cache keeps
        # what was asked for, so the part comes back when its prerequisite does.
        set(REFLEX_BUILD_${part} OFF)
        list(APPEND reflex_switched_off "${part} (needs ${need})")
        break()
      endif()
    endforeach()
  endif()
  if(NOT REFLEX_BUILD_${part})
    set(reflex_all_parts FALSE)
  endif()
endforeach()
if(NOT reflex_all_parts)
  foreach(what TESTS BENCHMARKS)
    if(REFLEX_BUILD_${what})
      set(REFLEX_BUILD_${what} OFF)
      list(APPEND reflex_switched_off "${what} (need every part)")
    endif()
  endforeach()
  if(REFLEX_FUZZ)
    message(FATAL_ERROR "REFLEX_FUZZ=ON needs every part: leave REFLEX_BUILD_WORLD, _COLLISION, "
      "_ENGINE, _RENDER and _SCENARIOS on")
  endif()
endif()
if(reflex_switched_off)
  list(JOIN reflex_switched_off ", " text)
  message(NOTICE "Reflex: not built because a part they need is off: ${text}")
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(ReflexHelpers)

# The libraries every part needs (Debian package names beside them; a missing one is reported at
# the end of the configure, with the apt-get command that installs everything missing). They are
# found here, at the top, so that their imported targets are visible in every folder below.
reflex_find_package(Eigen3 libeigen3-dev 3.4 NO_MODULE)
if(REFLEX_BUILD_WORLD)
  reflex_find_package(urdfdom liburdfdom-dev)
  reflex_find_package(yaml-cpp libyaml-cpp-dev)
endif()

# KDL (tests and benchmarks only) is found here, at the top, so that its imported targets are
# visible in every folder below.
if(REFLEX_BUILD_TESTS OR REFLEX_BUILD_BENCHMARKS)
  reflex_find_kdl()
endif()

add_subdirectory(ik)
if(REFLEX_BUILD_WORLD)
  add_subdirectory(world)
endif()
if(REFLEX_BUILD_ENGINE)
  add_subdirectory(engine)
endif()
if(REFLEX_BUILD_RENDER)
  add_subdirectory(render)
endif()
if(REFLEX_BUILD_SCENARIOS)
  add_subdirectory(scenarios)
endif()

# The CMake package (cmake --install): ReflexConfig.cmake with one component per installed part.
include(ReflexPackage)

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
