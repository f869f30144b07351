reflex_add_test(reflex_kinematics_test SOURCES kinematics_test.cc DEPS reflex::ik)
reflex_add_test(reflex_manipulability_test SOURCES manipulability_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_baxter_reference_test SOURCES baxter_reference_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_ik_controller_test SOURCES ik_controller_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_constraint_rows_test SOURCES constraint_rows_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_max_manipulability_test SOURCES max_manipulability_test.cc
  DEPS reflex::ik reflex::world yaml-cpp)

# Orocos KDL with kdl_parser, used only here as an independent implementation to check against.
# kdl_parser ships a catkin-generated CMake config that drags in ROS packages, so it is found by
# hand: its header and its library, plus KDL's own CMake config.
reflex_find_kdl()
reflex_add_test(reflex_kdl_crosscheck_test SOURCES kdl_crosscheck_test.cc
  DEPS reflex::ik reflex::world reflex::kdl)

# The control tick must not allocate: the ik sources are compiled again here with Eigen's
# runtime malloc guard, which changes Eigen's inline code, so the library built without the macro
# cannot be reused. The ik headers come through reflex::world (which links reflex::ik); the
# objects compiled here come first on the link line, so none of libreflex_ik's is used.
reflex_add_test(reflex_ik_no_malloc_test
  SOURCES no_malloc_test.cc ${PROJECT_SOURCE_DIR}/ik/kinematic_chain.cc
    ${PROJECT_SOURCE_DIR}/ik/manipulability.cc ${PROJECT_SOURCE_DIR}/ik/ik_controller.cc
    ${PROJECT_SOURCE_DIR}/ik/joint_limit_damper.cc ${PROJECT_SOURCE_DIR}/ik/stiffness_profile.cc
    ${PROJECT_SOURCE_DIR}/ik/qp/qp_solver.cc
    ${PROJECT_SOURCE_DIR}/ik/constraints/collision_rows.cc
    ${PROJECT_SOURCE_DIR}/ik/constraints/hand_speed_cap.cc
    ${PROJECT_SOURCE_DIR}/ik/constraints/manipulability_floor.cc
    ${PROJECT_SOURCE_DIR}/ik/constraints/registry.cc
    ${PROJECT_SOURCE_DIR}/ik/constraints/task_rows.cc
  DEPS Eigen3::Eigen reflex::world)
target_compile_definitions(reflex_ik_no_malloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
# Eigen's allocation check is an eigen_assert: arm it in Release builds too.
target_compile_options(reflex_ik_no_malloc_test PRIVATE -UNDEBUG)
