# Tests of the set-up itself: a configure with a dependency missing must stop with one message that
# names the Debian package to install (not a CMake stack trace).
add_test(NAME setup_missing_package_message
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/missing_package
          -P ${CMAKE_CURRENT_SOURCE_DIR}/missing_package_test.cmake)
set_tests_properties(setup_missing_package_message PROPERTIES LABELS unit TIMEOUT 300)
