reflex_add_test(reflex_kinematics_test SOURCES kinematics_test.cc DEPS reflex::ik)
reflex_add_test(reflex_manipulability_test SOURCES manipulability_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_baxter_reference_test SOURCES baxter_reference_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_ik_controller_test SOURCES ik_controller_test.cc
  DEPS reflex::ik reflex::world)
reflex_add_test(reflex_constraint_rows_test SOURCES constraint_rows_test.cc
  DEPS reflex::ik reflex::world)
# The claim "a constraint kind is one file and one registration line", checked on the sources.
reflex_add_test(reflex_constraint_kind_test SOURCES constraint_kind_test.cc DEPS reflex::ik)
reflex_path_definitions(reflex_constraint_kind_test REFLEX_SOURCE_ROOT "${PROJECT_SOURCE_DIR}")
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
# objects compiled here come first on the link line, so none of libreflex_ik's is used. The
# constraint kinds are globbed as in ik/CMakeLists.txt: a new kind needs no line here.
file(GLOB ik_constraint_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ik/constraints/*.cc)
reflex_add_test(reflex_ik_no_malloc_test
  SOURCES no_malloc_test.cc ${PROJECT_SOURCE_DIR}/ik/kinematic_chain.cc
    ${PROJECT_SOURCE_DIR}/ik/manipulability.cc ${PROJECT_SOURCE_DIR}/ik/ik_controller.cc
    ${PROJECT_SOURCE_DIR}/ik/joint_limit_damper.cc ${PROJECT_SOURCE_DIR}/ik/stiffness_profile.cc
    ${PROJECT_SOURCE_DIR}/ik/qp/qp_solver.cc
    ${ik_constraint_sources}
  DEPS Eigen3::Eigen reflex::world)
target_compile_definitions(reflex_ik_no_malloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
# Eigen's allocation check is an eigen_assert: arm it in Release builds too.
target_compile_options(reflex_ik_no_malloc_test PRIVATE -UNDEBUG)
