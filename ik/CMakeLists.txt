# ik/: kinematics, manipulability and its derivatives, the QP solver and the controller.
# Eigen only: no Bullet, no file or console I/O.
add_subdirectory(qp)

reflex_add_library(ik
  SOURCES
    constraints/collision_rows.cc
    constraints/hand_speed_cap.cc
    constraints/manipulability_floor.cc
    constraints/registry.cc
    constraints/task_rows.cc
    ik_controller.cc
    joint_limit_damper.cc
    kinematic_chain.cc
    manipulability.cc
    max_manipulability.cc
    stiffness_profile.cc
  PUBLIC_DEPS Eigen3::Eigen reflex::qp)
