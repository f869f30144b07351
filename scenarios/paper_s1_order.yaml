name: paper_s1_order
title: "Paper scenario 1: second order (ε = 1) against first order"
description: >
  Scenario 1's path with the second-order model of m (ε = 1, the exact Hessian of m, clipped to
  keep the QP convex) for α = 1000, 5000 and 10000, to compare with the best first-order run
  (the paper's Fig. 4). The paper's finite-difference Hessian (4n² Jacobians) is run at α = 5000
  to show its cost.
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
  alpha: [1000, 5000, 10000]
  epsilon: 1
