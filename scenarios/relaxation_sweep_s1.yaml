name: relaxation_sweep_s1
title: "Scenario 1 relaxed: sensitivity to Q_low, T_ρ and the δ bounds (α = 25000)"
description: >
  Scenario 1's path from its start pose at α = 25000 (the α whose strict run peaks highest),
  relaxed, with Q_low ∈ {1, 100}, T_ρ ∈ {0.25, 0.5, 1} s and symmetric δ bounds of (0.01, 0.02),
  (0.02, 0.04), (0.05, 0.1) and (0.1, 0.2) (m/s, rad/s): 24 runs (reflex preset, no key frames).
  The stiffness ramp ends at 3.5 s, half a second before the last waypoint, so the hand is back
  on the path by the task's end. The report plots the peak of m against the largest position
  and orientation deviation (relaxation_pareto), with the strict run and the paper's reported
  peak; the defaults of paper_s1_relaxed sit at the knee of that front.
family: relaxation_sweep
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
initial:
  q: [0.31080525126071357, -0.24950171079849293, -0.57557927407378795, 1.2573486314325031, 0.18559540758673787, 0.47830763859241188, 1.6538270060077425]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0, 0, 0.2]}
duration: 5.0
controller:
  alpha: 25000
  relaxation:
    enabled: true
    t_final: 3.5
    q_low: [1, 100]
    t_rho: [0.25, 0.5, 1.0]
    delta_upper: [[0.01, 0.01, 0.01, 0.02, 0.02, 0.02], [0.02, 0.02, 0.02, 0.04, 0.04, 0.04], [0.05, 0.05, 0.05, 0.1, 0.1, 0.1], [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]]
output:
  key_frames: false
report:
  part: paper  # in the report's part on the paper's reproduction
  # The Pareto plot (relaxation_pareto.png): the peak of m against the largest deviations, with
  # the strict and the chosen runs of each α of the sweep and the paper's value.
  pareto:
    merit: peak_m
    strict: paper_s1_relaxed/preset_reflex-alpha_{alpha}-relaxation_off
    chosen: paper_s1_relaxed/preset_reflex-alpha_{alpha}-relaxation_on
    chosen_label: the defaults (paper_s1_relaxed)
    paper_lines:
      - {value: 0.96, label: "paper: 0.96 relaxed (deviation not given)"}
