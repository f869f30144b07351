# Benchmarks of reflex::render: one 640x480 frame of the Baxter scene (goal: <= 50 ms).
reflex_add_benchmark(reflex_render_benchmark SOURCES render_benchmark.cc
  DEPS reflex::render reflex::world)
