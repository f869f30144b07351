name: paper_s2_relaxed
title: "Paper scenario 2 with the relaxed path: α = 15000 and 90000"
description: >
  Scenario 2 again with the slack variables: the stiffness of the path constraint falls from
  Q_high = 1e6 to Q_low = 1 over T_ρ = 0.5 s and rises again before the end (the paper gives
  neither value; Q_low = 1 weighs a hand deviation of 1 m/s like a joint velocity of 1 rad/s),
  with |δ| ≤ 0.1 m/s and 0.2 rad/s. The hand may leave the path where that buys manipulability
  and must return to the goal at the end.
family: paper_scenario_2
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
initial:
  q: [0.920, -1.188, -0.192, 1.629, -0.417, 0.440, 2.101]
path:
  scaling: cubic
  waypoints:
    - {time: 2.5, offset: [0.127, -0.326, 0]}
    - {time: 5.0, offset: [0, 0, 0]}
duration: 6.0
controller:
  preset: [paper, reflex]
  alpha: [15000, 90000]
  relaxation: {enabled: true, q_low: 1, t_rho: 0.5, t_final: 5.0}
