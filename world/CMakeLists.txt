# reflex::world: the URDF loader (urdfdom -> ik::ChainDescription and RobotModel), the stored
# manipulability reference and the robots' named poses (YAML).
# Its headers include ik/chain_description.h and ik/kinematic_chain.h (for the constant kMaxJoints),
# so it links reflex::ik (Eigen only) and reflex::errors PUBLIC: world sits above ik.
# Third-party libraries are linked PRIVATE so their headers never reach dependents (a static
# library's private dependencies are still needed at link time: the package config finds them,
# cmake/ReflexConfig.cmake.in):
# urdfdom parses the URDF; TinyXML (which urdfdom's parser API is built on, and which
# urdfdom::urdfdom_model brings along) gives XML line numbers; console_bridge lets the loader
# capture urdfdom's console output; yaml-cpp reads and writes the manipulability reference.
reflex_find_package(console_bridge libconsole-bridge-dev)

reflex_add_library(world
  SOURCES
    manipulability_reference.cc
    named_poses.cc
    robot_model.cc
    urdf_loader.cc
  PUBLIC_DEPS
    Eigen3::Eigen
    reflex::ik
    reflex::errors
  PRIVATE_DEPS
    urdfdom::urdfdom_model
    console_bridge::console_bridge
    yaml-cpp
  INSTALL world
)
if(REFLEX_BUILD_COLLISION)
  add_subdirectory(collision)
endif()
