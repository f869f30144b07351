name: paper_s1_alpha
title: "Paper scenario 1: a cubic vertical path, first order, α swept"
description: >
  The paper's first scenario (its exact start is not published): the left hand rises 0.2 m in
  4 s along a cubic, from q0 = (-1.147, 0.111, 0.791, 1.205, -2.089, -0.869, -0.489), in front of the
  robot at (0.72, 0.56, 0.04) m, where m is
  already three quarters of its maximum, and is held for 1 s. Strict tracking (no slack), first
  order (ε = 0), exact gradient, α = 0 … 25000 as in the paper's Fig. 3, ideal kinematic plant
  as in the paper's simulation.
family: paper_scenario_1
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
initial:
  q: [-1.147, 0.111, 0.791, 1.205, -2.089, -0.869, -0.489]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0, 0, 0.2]}
duration: 5.0
controller:
  alpha: [0, 1000, 5000, 10000, 25000]
