reflex_find_kdl()
reflex_add_benchmark(reflex_kinematics_benchmark SOURCES kinematics_benchmark.cc
  DEPS reflex::ik reflex::world reflex::kdl)
reflex_add_benchmark(reflex_controller_benchmark SOURCES controller_benchmark.cc
  DEPS reflex::ik reflex::world)
