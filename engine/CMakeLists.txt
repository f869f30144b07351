# engine/: the closed loop (the Simulator: world, controller and plant, tick by tick, with the
# dense safety check and the records), the scenario description it runs, the recording formats,
# and the QP replay format and command.

# qp_file.cc writes through world/atomic_file.h (header only).
reflex_add_library(qp_file SOURCES qp_file.cc PUBLIC_DEPS reflex::qp PRIVATE_DEPS reflex::world)

reflex_add_executable(reflex_qp_replay SOURCES qp_replay_main.cc DEPS reflex::qp_file)
add_subdirectory(plant)

reflex_add_library(engine
  SOURCES
    interval_check.cc
    recording.cc
    reference_path.cc
    simulator.cc
  PUBLIC_DEPS
    reflex::plant
    reflex::collision
    reflex::ik
    reflex::world
  INSTALL engine
)
