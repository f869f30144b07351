# Benchmarks of reflex::collision: distance queries against 1 to 1,000 obstacles.
reflex_add_benchmark(reflex_collision_benchmark SOURCES collision_benchmark.cc
  DEPS reflex::collision)
