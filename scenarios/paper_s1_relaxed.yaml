name: paper_s1_relaxed
title: "Paper scenario 1 with the relaxed path"
description: >
  Scenario 1's path (from its start pose), strict and relaxed, at the paper's α = 5000 and at
  α = 25000, where this start pose's strict curve reaches its plateau (paper_s1_alpha); both
  presets. Relaxed: the stiffness of the path constraint falls from Q_high = 1e6 to Q_low = 1
  over T_ρ = 0.5 s and rises back over the last half second of the 4 s task (the paper gives
  neither value; Q_low = 1 weighs a hand deviation of 1 m/s like a joint velocity of 1 rad/s),
  |δ| ≤ 0.1 m/s and 0.2 rad/s. The paper reports a peak higher by about 0.05 and 0.8 reached in
  about half the time (Fig. 9, 10); the claims table compares the strict and relaxed runs at the
  α whose strict run peaks highest.
family: paper_scenario_1
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
initial:
  # The start pose found by reflex_find_start_pose (assets/baxter/scenario1_start_pose.yaml;
  # reflex_start_pose_test checks that they agree).
  q: [0.31080525126071357, -0.24950171079849293, -0.57557927407378795, 1.2573486314325031, 0.18559540758673787, 0.47830763859241188, 1.6538270060077425]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0, 0, 0.2]}
duration: 5.0
controller:
  preset: [paper, reflex]
  alpha: [5000, 25000]
  relaxation: {enabled: [false, true], q_low: 1, t_rho: 0.5}
