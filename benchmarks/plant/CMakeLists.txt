# Benchmarks of reflex::plant, with Orocos KDL (through kdl_parser, found by hand as in
# benchmarks/ik) as the side-by-side reference for the dynamics.
reflex_find_kdl()
reflex_add_benchmark(reflex_plant_benchmark SOURCES plant_benchmark.cc
  DEPS reflex::plant reflex::world reflex::kdl)
