# Benchmarks of reflex::engine: the whole closed-loop tick and a 10 s scenario without images.
reflex_add_benchmark(reflex_loop_benchmark SOURCES loop_benchmark.cc DEPS reflex::engine)
