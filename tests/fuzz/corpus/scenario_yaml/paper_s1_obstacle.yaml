name: paper_s1_obstacle
title: "Paper scenario 1 with a sphere near the elbow"
description: >
  Scenario 1's path (the hand rises 0.2 m in 4 s) with a static sphere of radius 6 cm placed
  above the elbow's path, as in the paper's Fig. 5–7: the rising elbow would come within the
  security distance d_s = 3 cm. Run with and without the distance constraint, and with and
  without the manipulability term (α = 0 and 5000). The dense check evaluates the true
  distance 10 times per tick.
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
obstacles:
  - name: sphere
    radius: 0.06
    color: [0.2, 0.75, 0.3, 1.0]
    motion: {type: static, position: [0.47, 0.10, 0.60]}
controller:
  obstacle_avoidance: [true, false]
  alpha: [0, 5000]
