# Configures Reflex in a scratch folder with four dependencies hidden from find_package (ALGLIB, a
# test-only one; yaml-cpp, which every part needs; FreeType and fontconfig, the renderer's
# captions) and checks that the configure fails with one message naming all four Debian packages
# and the apt-get line (in the order the packages are looked for), without a call stack.
#   cmake -DSOURCE_DIR=<repo> -DWORK_DIR=<scratch> -P missing_package_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}" -DREFLEX_BUILD_BENCHMARKS=OFF
          -DCMAKE_DISABLE_FIND_PACKAGE_ALGLIB=ON -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON
          -DCMAKE_DISABLE_FIND_PACKAGE_Freetype=ON -DCMAKE_DISABLE_FIND_PACKAGE_Fontconfig=ON
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REMOVE_RECURSE "${WORK_DIR}")
set(all "${out}${err}")
string(REGEX REPLACE "[ \n]+" " " flat "${all}")
if(result EQUAL 0)
  message(FATAL_ERROR "the configure succeeded with ALGLIB, yaml-cpp, FreeType and fontconfig "
    "hidden:\n${all}")
endif()
string(CONCAT apt_line "Install them with `apt-get install libyaml-cpp-dev libfreetype-dev "
  "libfontconfig-dev libalglib-dev`")
foreach(expected "libalglib-dev" "libyaml-cpp-dev" "Freetype (libfreetype-dev)"
        "Fontconfig (libfontconfig-dev)" "${apt_line}")
  string(FIND "${flat}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the configure's message does not say '${expected}':\n${all}")
  endif()
endforeach()
foreach(unexpected "Call Stack" "Could NOT find" "By not providing")
  string(FIND "${all}" "${unexpected}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the configure's message has '${unexpected}':\n${all}")
  endif()
endforeach()
string(REGEX MATCHALL "CMake Error" errors "${all}")
list(LENGTH errors count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "expected exactly one CMake error, got ${count}:\n${all}")
endif()
