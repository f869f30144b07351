# Tests of reflex::plant. Orocos KDL (with kdl_parser reading the same URDF) is the independent
# implementation the dynamics are checked against. kdl_parser ships a catkin-generated CMake
# config that drags in ROS packages, so it is found by hand.
reflex_find_kdl()

reflex_add_test(reflex_rigid_body_dynamics_test SOURCES rigid_body_dynamics_test.cc
  DEPS reflex::plant reflex::world reflex::kdl)

reflex_add_test(reflex_plant_test SOURCES plant_test.cc DEPS reflex::plant reflex::world)
