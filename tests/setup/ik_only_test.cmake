# ik alone needs Eigen alone: configures Reflex with -DREFLEX_BUILD_WORLD=OFF (which switches off
# everything above ik) while every find_package but Eigen3's, and every find_library, find_path,
# find_program and pkg_check_modules, stops the configure (ik_only_poison.cmake); builds it; checks
# that exactly libreflex_ik.a and libreflex_qp.a were built and the message names what was
# switched off; installs it and checks that find_package(Reflex COMPONENTS ik) works from the
# prefix while COMPONENTS world fails with a message naming the option.
#   cmake -DSOURCE_DIR=<repo> -DWORK_DIR=<scratch> -DCXX=<compiler> [-DLAUNCHER=ccache]
#         -P ik_only_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${out}${err}")
  endif()
  set(out "${out}${err}" PARENT_SCOPE)
endfunction()
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run("the ik-only configure" ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build"
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} ${launcher}
  -DREFLEX_BUILD_WORLD=OFF
  -DCMAKE_PROJECT_INCLUDE=${CMAKE_CURRENT_LIST_DIR}/ik_only_poison.cmake)
string(REGEX REPLACE "[ \n]+" " " flat "${out}")
foreach(expected "COLLISION (needs WORLD)" "ENGINE (needs WORLD)" "RENDER (needs WORLD)"
        "SCENARIOS (needs ENGINE)" "TESTS (need every part)")
  string(FIND "${flat}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the ik-only configure does not say '${expected}':\n${out}")
  endif()
endforeach()
run("the ik-only build" ${CMAKE_COMMAND} --build "${WORK_DIR}/build" -j 2)
file(GLOB_RECURSE built RELATIVE "${WORK_DIR}/build" "${WORK_DIR}/build/*.a"
  "${WORK_DIR}/build/*.so")
list(SORT built)
if(NOT built STREQUAL "ik/libreflex_ik.a;ik/qp/libreflex_qp.a")
  message(FATAL_ERROR "the ik-only build made ${built}, expected ik/libreflex_ik.a and "
    "ik/qp/libreflex_qp.a")
endif()
run("installing the ik-only build" ${CMAKE_COMMAND} --install "${WORK_DIR}/build" --prefix
  "${WORK_DIR}/prefix")
foreach(c ik world)
  file(MAKE_DIRECTORY "${WORK_DIR}/use_${c}")
  file(WRITE "${WORK_DIR}/use_${c}/CMakeLists.txt"
    "cmake_minimum_required(VERSION 3.22)\nproject(use LANGUAGES CXX)\n"
    "find_package(Reflex CONFIG REQUIRED COMPONENTS ${c})\n"
    "if(NOT TARGET Reflex::ik OR NOT TARGET Reflex::qp OR NOT TARGET Reflex::errors)\n"
    "  message(FATAL_ERROR \"Reflex::ik, Reflex::qp or Reflex::errors missing\")\nendif()\n")
  execute_process(COMMAND ${CMAKE_COMMAND} -S "${WORK_DIR}/use_${c}" -B "${WORK_DIR}/use_${c}/b"
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_CXX_COMPILER=${CXX}
    RESULT_VARIABLE result OUTPUT_VARIABLE cout ERROR_VARIABLE cerr)
  if(c STREQUAL "ik" AND NOT result EQUAL 0)
    message(FATAL_ERROR "find_package(Reflex COMPONENTS ik) failed:\n${cout}${cerr}")
  endif()
  if(c STREQUAL "world")
    string(REGEX REPLACE "[ \n]+" " " flat "${cerr}")
    string(FIND "${flat}" "-DREFLEX_BUILD_WORLD=ON" at)
    if(result EQUAL 0 OR at EQUAL -1)
      message(FATAL_ERROR "find_package(Reflex COMPONENTS world) on the ik-only package did not "
        "fail with the option to switch on:\n${cout}${cerr}")
    endif()
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
