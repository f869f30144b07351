# The memory measurement of README.md ("Bounded memory"): 32 runs of 2000 ticks (20 s at
# T = 0.01 s) of paper scenario 1's path with a sphere near the elbow, α swept. Run with
#   /usr/bin/time -v build/scenarios/reflex run benchmarks/memory/sweep_256.yaml --out /tmp/m \
#     --no-images --no-plots --jobs 2
# and read "Maximum resident set size".
name: memory_sweep_32
title: "Memory: 32 runs of 2000 ticks"
robot:
  urdf: ../../assets/baxter/baxter.urdf
  manipulability_reference: ../../assets/baxter/left_arm_manipulability.yaml
initial:
  q: [-1.147, 0.111, 0.791, 1.205, -2.089, -0.869, -0.489]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0, 0, 0.2]}
duration: 20.0
obstacles:
  - name: sphere
    radius: 0.06
    motion: {type: static, position: [0.47, 0.10, 0.60]}
controller:
  alpha: [0, 800, 1600, 2400, 3200, 4000, 4800, 5600, 6400, 7200, 8000, 8800, 9600, 10400, 11200, 12000, 12800, 13600, 14400, 15200, 16000, 16800, 17600, 18400, 19200, 20000, 20800, 21600, 22400, 23200, 24000, 24800]
