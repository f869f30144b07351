# Included after project() in the ik-only configure (CMAKE_PROJECT_INCLUDE): any look-up of a
# dependency other than Eigen stops the configure, naming it.
macro(find_package name)
  if(NOT "${name}" STREQUAL "Eigen3")
    message(FATAL_ERROR "the ik-only configure looked for ${name}")
  endif()
  _find_package(${ARGV})
endmacro()
foreach(command find_library find_path find_file find_program pkg_check_modules)
  cmake_language(EVAL CODE "
    macro(${command})
      message(FATAL_ERROR \"the ik-only configure called ${command}(\${ARGV})\")
    endmacro()")
endforeach()
