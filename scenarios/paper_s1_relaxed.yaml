name: paper_s1_relaxed
title: "Paper scenario 1 with the relaxed path"
description: >
  Scenario 1's path (from its start pose), strict and relaxed, at the paper's α = 5000 and at
  α = 25000, where this start pose's strict curve reaches its plateau (paper_s1_alpha); both
  presets. Relaxed: the stiffness of the path constraint falls from Q_high = 1e6 to Q_low = 100
  over T_ρ = 0.5 s and rises back to Q_high by 3.5 s, half a second before the last waypoint, so
  that the pose feedback has the hand back on the goal by the task's end; |δ| ≤ 0.02 m/s and
  0.04 rad/s. The paper gives none of these values; they sit at the knee of the Pareto front of
  relaxation_sweep_s1 (peak of m against the largest deviation over Q_low, T_ρ and the δ
  bounds), measured at α = 25000 (reflex preset): a peak of
  {{max_m@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_2}} against the strict
  {{max_m@preset_reflex-alpha_25000-relaxation_off}}, for
  {{deviation_cm@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_2}} cm and
  {{orientation_deg@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_2}}° of deviation, with
  {{fallback_ticks@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_2}} fallback ticks. The
  sweep's tighter bounds (delta_upper_1) give
  {{max_m@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_1}}
  ({{deviation_cm@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_1}} cm); the looser ones
  (delta_upper_3) {{max_m@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_3}}
  ({{deviation_cm@relaxation_sweep_s1/q_low_100-t_rho_0.5-delta_upper_3}} cm). Q_low matters
  little at this α (Q_low = 1: {{max_m@relaxation_sweep_s1/q_low_1-t_rho_0.5-delta_upper_2}},
  {{deviation_cm@relaxation_sweep_s1/q_low_1-t_rho_0.5-delta_upper_2}} cm). The paper reports a peak higher by about 0.05 and 0.8 reached in about half
  the time (Fig. 9, 10); the claims table compares the strict and relaxed runs at the α whose
  strict run peaks highest.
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
  relaxation:
    enabled: [false, true]
    q_low: 100
    t_rho: 0.5
    t_final: 3.5
    delta_upper: [0.02, 0.02, 0.02, 0.04, 0.04, 0.04]
report:
  part: paper  # in the report's part on the paper's reproduction
  claims:
    - id: C6
      check: relaxed_gain_and_speed
      statement: "Scenario 1 relaxed: peak about +0.05, 0.8 reached in about half the time, small deviations, the hand back on the goal by the task's end"
      paper: "+0.05 (to 0.96); 0.8 in 0.87 s instead of 1.72 s (Fig. 9, 10)"
      runs: {relaxed: paper_s1_relaxed}
      # The paper's figures with read-off tolerances.
      thresholds:
        min_peak_gain: 0.025      # at least half the paper's +0.05
        max_time_ratio: 0.75      # 0.8 reached in at most this of the strict time (paper: 0.51)
        max_deviation: 0.05       # m: "small", a quarter of the 0.2 m path
        max_orientation_deg: 10   # degrees
  figures:
    - figure: 9
      draw: m_relaxed_and_strict
      title: "Scenario 1 relaxed: m/m_max against time, with the strict runs"
      paper: "The paper's Fig. 9: relaxing the path raises the peak by about 0.05, to 0.96, and m reaches 0.80 in 0.87 s instead of 1.72 s."
      claims: [C6]
      runs: {relaxed: paper_s1_relaxed}
      plot_title: "Fig. 9 — scenario 1 relaxed and strict (paper preset)"
      paper_lines: [{value: 0.96, label: "paper: relaxed peak 0.96"}]
      paper_points:
        - {x: 0.87, y: 0.80, label: "paper: 0.80 at 0.87 s relaxed"}
        - {x: 1.72, y: 0.80, label: "paper: 0.80 at 1.72 s strict", size: 1.8}
    - figure: 10
      draw: hand_path_and_goal
      title: "Scenario 1 relaxed: the hand's path and orientation error"
      paper: "The paper's Fig. 10: the reference and computed hand trajectories; small deviations, and the hand back on the goal at the end."
      claims: [C6]
      runs: {relaxed: paper_s1_relaxed}
      plot_title: "Fig. 10 — scenario 1 relaxed: reference and computed hand path (paper preset)"
