# engine/: the simulation loop and its tools. For now: the reflex-qp replay format and command.

reflex_add_library(qp_file SOURCES qp_file.cc PUBLIC_DEPS reflex::qp)

reflex_add_executable(reflex_qp_replay SOURCES qp_replay_main.cc DEPS reflex::qp_file)
add_subdirectory(plant)
