name: paper_s2_relaxed
title: "Paper scenario 2 with the relaxed path: α = 15000 and 90000"
description: >
  Scenario 2 again with the slack variables, at α = 15000 and 90000, both presets, with the
  defaults of paper_s1_relaxed: the stiffness of the path constraint falls from Q_high = 1e6 to
  Q_low = 100 over T_ρ = 0.5 s and is back at Q_high by 4.5 s, half a second before the hand is
  back at its start (5 s); |δ| ≤ 0.02 m/s and 0.04 rad/s. The hand may leave the path where that
  buys manipulability and must be back on the goal by the task's end. relaxation_sweep_s2 shows
  that this scenario's front has no knee at small deviations: these defaults deviate by
  {{deviation_cm@preset_reflex-alpha_15000}} cm (α = 15000) and
  {{deviation_cm@preset_reflex-alpha_90000}} cm (α = 90000), and the loosest bounds of the sweep,
  {{deviation_cm@relaxation_sweep_s2/alpha_15000-q_low_100-t_rho_0.5-delta_upper_4}} cm and
  {{deviation_cm@relaxation_sweep_s2/alpha_90000-q_low_100-t_rho_0.5-delta_upper_4}} cm.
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
  relaxation:
    enabled: true
    q_low: 100
    t_rho: 0.5
    t_final: 4.5
    delta_upper: [0.02, 0.02, 0.02, 0.04, 0.04, 0.04]
report:
  part: paper  # in the report's part on the paper's reproduction
  claims:
    - id: C7
      check: relaxed_near_singularity
      statement: "Scenario 2 relaxed: near the singularity m ≈ 0.93 (α = 90000) and ≈ 0.82 (α = 15000); the deviation grows with α"
      paper: "≈ 0.93 at α = 90000, 0.82 at α = 15000; deviations grow with α (Fig. 11, 12)"
      runs: {relaxed: paper_s2_relaxed, strict: paper_s2_alpha}
      # Values read off the paper's Fig. 11 ("close to 0.93", "0.82"), within the tolerance.
      thresholds: {alpha_low: 15000, m_low: 0.82, alpha_high: 90000, m_high: 0.93, tolerance: 0.05}
  figures:
    - figure: 11
      draw: m_relaxed_near_singularity
      title: "Scenario 2 relaxed: m/m_max against time, with the strict runs"
      paper: "The paper's Fig. 11: near the singularity m/m_max ≈ 0.93 at α = 90000 and ≈ 0.82 at α = 15000."
      claims: [C7]
      runs: {relaxed: paper_s2_relaxed, strict: paper_s2_alpha}
      plot_title: "Fig. 11 — scenario 2 relaxed and strict (paper preset)"
      # The paper does not give the time of its singularity: its values are drawn at this
      # path's (the minimum of m of the strict α = 0 run).
      paper_points:
        - {x: singularity, y: 0.93, label: "paper: ≈ 0.93 near the singularity, α = 90000"}
        - {x: singularity, y: 0.82, label: "paper: ≈ 0.82 near the singularity, α = 15000", size: 1.8}
    - figure: 12
      draw: hand_path
      title: "Scenario 2 relaxed: the hand's path and orientation error"
      paper: "The paper's Fig. 12: the deviation from the reference grows with α; even the smaller deviation of α = 15000 gives a high m."
      claims: [C7]
      runs: {relaxed: paper_s2_relaxed}
      plot_title: "Fig. 12 — scenario 2 relaxed: reference and computed hand path (paper preset)"
    - figure: 13
      draw: final_configurations
      title: "Scenario 2: the final configurations"
      paper: "The paper's Fig. 13: I) without relaxation nor manipulability term, II) with both; a different arm configuration, the same hand pose."
      claims: [C7]
      runs: {strict: paper_s2_alpha, relaxed: paper_s2_relaxed}
