# ik/: kinematics, manipulability and its derivatives, the QP solver and the controller.
# Eigen only: no Bullet, no file or console I/O.
add_subdirectory(qp)

reflex_add_library(ik
  SOURCES
    kinematic_chain.cc
    manipulability.cc
    max_manipulability.cc
  PUBLIC_DEPS Eigen3::Eigen reflex::qp)
