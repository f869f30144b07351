# reflex::world: the URDF loader (urdfdom -> ik::ChainDescription and RobotModel) and the stored
# manipulability reference (YAML).
# It uses only the headers ik/chain_description.h, ik/errors.h and ik/kinematic_chain.h (for the
# constant kMaxJoints) of ik/, not the reflex::ik library. Third-party libraries are linked PRIVATE so their headers never reach dependents:
# urdfdom parses the URDF; TinyXML (which urdfdom's parser API is built on, and which
# urdfdom::urdfdom_model brings along) gives XML line numbers; console_bridge lets the loader
# capture urdfdom's console output; yaml-cpp reads and writes the manipulability reference.
reflex_find_package(console_bridge libconsole-bridge-dev)

reflex_add_library(world
  SOURCES
    manipulability_reference.cc
    robot_model.cc
    urdf_loader.cc
  PUBLIC_DEPS
    Eigen3::Eigen
  PRIVATE_DEPS
    urdfdom::urdfdom_model
    console_bridge::console_bridge
    yaml-cpp
)
add_subdirectory(collision)
