# The installed package, used from outside the tree: installs this build into a scratch prefix
# (<build>/tests/setup/package/prefix), checks that no installed CMake file names the source or
# build folder, then configures and builds examples/track_step against the prefix alone
# (find_package(Reflex CONFIG REQUIRED COMPONENTS ik world)) and runs it on the Baxter URDF: it
# must print a final position error below 1 mm and exit 0.
#   cmake -DSOURCE_DIR=<repo> -DBUILD_DIR=<build> -DWORK_DIR=<scratch> -DCXX=<compiler>
#         [-DLAUNCHER=ccache] [-DCXX_FLAGS=...] [-DBUILD_TYPE=Release] -P package_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${out}${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(expected include/ik/ik_controller.h include/ik/errors.h include/ik/qp/qp_solver.h
        include/world/urdf_loader.h include/world/collision/collision_world.h
        include/engine/simulator.h include/engine/plant/plant.h include/render/renderer.h)
  if(NOT EXISTS "${prefix}/${expected}")
    message(FATAL_ERROR "cmake --install did not install ${expected} into ${prefix}")
  endif()
endforeach()
# The library folder is lib/ or, with a /usr prefix at configure time, lib/<multiarch>/.
foreach(expected cmake/Reflex/ReflexConfig.cmake cmake/Reflex/ReflexConfigVersion.cmake
        cmake/Reflex/Reflex-ik-targets.cmake cmake/Reflex/Reflex-render-targets.cmake
        libreflex_ik.a libreflex_qp.a libreflex_world.a libreflex_collision.a libreflex_plant.a
        libreflex_engine.a libreflex_render.a)
  file(GLOB_RECURSE found "${prefix}/lib*/${expected}")
  if(NOT found)
    message(FATAL_ERROR "cmake --install did not install ${expected} into ${prefix}/lib")
  endif()
endforeach()
# Nothing of the tree the package was built in may leak into it (it would not work elsewhere).
file(GLOB_RECURSE cmake_files "${prefix}/*.cmake")
foreach(f IN LISTS cmake_files)
  file(READ "${f}" text)
  foreach(tree "${SOURCE_DIR}" "${BUILD_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}")
    endif()
  endforeach()
endforeach()
# Only what was built as a library is installed: no test, scenario or render CLI library.
foreach(unexpected libreflex_suite.a libreflex_scenario.a libreflex_render_command.a)
  file(GLOB_RECURSE found "${prefix}/*${unexpected}")
  if(found)
    message(FATAL_ERROR "the package holds ${unexpected}")
  endif()
endforeach()

set(args -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX}
  -DCMAKE_BUILD_TYPE=${BUILD_TYPE} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}")
if(LAUNCHER)
  list(APPEND args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run("configuring examples/track_step" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/track_step"
  -B "${WORK_DIR}/example" ${args})
run("building examples/track_step" ${CMAKE_COMMAND} --build "${WORK_DIR}/example")
# The example's compile lines see the installed headers, never the source tree's folders nor the
# build tree's staging folders (the prefix itself is inside the build tree).
file(GLOB_RECURSE flags_files "${WORK_DIR}/example/*flags.make")
foreach(f IN LISTS flags_files)
  file(READ "${f}" text)
  foreach(tree "${SOURCE_DIR}/ik" "${SOURCE_DIR}/world" "${BUILD_DIR}/reflex_include")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}:\n${text}")
    endif()
  endforeach()
endforeach()
run("track_step" "${WORK_DIR}/example/track_step" "${SOURCE_DIR}/assets/baxter/baxter.urdf" base
  left_hand)
message(STATUS "${out}")
if(NOT out MATCHES "final position error: ([0-9.e+-]+) m")
  message(FATAL_ERROR "track_step did not print its final error:\n${out}")
endif()
set(error "${CMAKE_MATCH_1}")
# CMake's if() does not read 1e-3: the printed exponent must be -4 or below.
if(NOT error MATCHES "e-0*([0-9]+)$" OR CMAKE_MATCH_1 LESS 4)
  message(FATAL_ERROR "track_step's final error ${error} m is not below 1e-3 m")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
