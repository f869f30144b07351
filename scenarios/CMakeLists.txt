reflex_add_executable(reflex_max_manipulability SOURCES max_manipulability_main.cc
  DEPS reflex::ik reflex::world)
reflex_add_executable(reflex_kinematics_report SOURCES kinematics_report_main.cc
  DEPS reflex::ik reflex::world)
reflex_add_executable(reflex_track SOURCES track_main.cc
  DEPS reflex::ik reflex::world reflex::qp_file)
