# Benchmarks of reflex::engine: the whole closed-loop tick and a 10 s scenario without images.
reflex_add_benchmark(reflex_loop_benchmark SOURCES loop_benchmark.cc DEPS reflex::engine)
# Tail latency: p50/p99/max of every phase of the tick over a 10 s scenario file's run.
reflex_add_benchmark(reflex_latency_benchmark SOURCES latency_benchmark.cc
  DEPS reflex::engine reflex::scenario)
reflex_path_definitions(reflex_latency_benchmark
  REFLEX_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/scenarios")
