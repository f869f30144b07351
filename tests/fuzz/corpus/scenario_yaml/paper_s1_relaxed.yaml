name: paper_s1_relaxed
title: "Paper scenario 1 with the relaxed path"
description: >
  Scenario 1's path at α = 5000, strict and relaxed. Relaxed: the stiffness of the path
  constraint falls from Q_high = 1e6 to Q_low = 1 over T_ρ = 1 s and rises back over the last
  second of the 4 s task (the paper gives neither value; Q_low = 1 weighs a hand deviation of
  1 m/s like a joint velocity of 1 rad/s), |δ| ≤ 0.1 m/s and 0.2 rad/s. The paper reports a peak
  higher by about 0.05 and 0.8 reached in about half the time (Fig. 9, 10).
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
  alpha: 5000
  relaxation: {enabled: [false, true], q_low: 1, t_rho: 1.0}
