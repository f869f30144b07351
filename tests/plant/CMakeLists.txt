# Tests of reflex::plant. Orocos KDL (with kdl_parser reading the same URDF) is the independent
# implementation the dynamics are checked against. kdl_parser ships a catkin-generated CMake
# config that drags in ROS packages, so it is found by hand.
find_package(orocos_kdl REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)

reflex_add_test(reflex_rigid_body_dynamics_test SOURCES rigid_body_dynamics_test.cc
  DEPS reflex::plant reflex::world ${KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
target_include_directories(reflex_rigid_body_dynamics_test SYSTEM PRIVATE
  ${KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})

reflex_add_test(reflex_plant_test SOURCES plant_test.cc DEPS reflex::plant reflex::world)
