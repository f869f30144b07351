name: relaxation_sweep_s2
title: "Scenario 2 relaxed: sensitivity to Q_low, T_ρ and the δ bounds (α = 15000 and 90000)"
description: >
  Scenario 2's path at α = 15000 and 90000, relaxed, with Q_low ∈ {1, 100}, T_ρ ∈ {0.25, 0.5,
  1} s and symmetric δ bounds of (0.01, 0.02), (0.02, 0.04), (0.05, 0.1) and (0.1, 0.2) (m/s,
  rad/s): 48 runs (reflex preset, no key frames). The stiffness ramp ends at 4.5 s, half a
  second before the hand is back at its start. The report plots m near the singularity (at the
  time of the strict α = 0 run's minimum) against the largest position and orientation
  deviation (relaxation_pareto), with the strict runs and the paper's reported values.
family: relaxation_sweep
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
  alpha: [15000, 90000]
  relaxation:
    enabled: true
    t_final: 4.5
    q_low: [1, 100]
    t_rho: [0.25, 0.5, 1.0]
    delta_upper: [[0.01, 0.01, 0.01, 0.02, 0.02, 0.02], [0.02, 0.02, 0.02, 0.04, 0.04, 0.04], [0.05, 0.05, 0.05, 0.1, 0.1, 0.1], [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]]
output:
  key_frames: false
report:
  part: paper  # in the report's part on the paper's reproduction
  # The Pareto plot (relaxation_pareto.png): m at the time of the strict α = 0 run's minimum (near
  # the singularity) against the largest deviations, as in claim C7.
  pareto:
    merit: m_at_singularity
    singularity_of: paper_s2_alpha/preset_reflex-alpha_0
    strict: paper_s2_alpha/preset_reflex-alpha_{alpha}
    chosen: paper_s2_relaxed/preset_reflex-alpha_{alpha}
    chosen_label: the defaults (paper_s2_relaxed)
    paper_lines:
      - {value: 0.82, label: "paper: 0.82 at α = 15000"}
      - {value: 0.93, label: "paper: 0.93 at α = 90000"}
