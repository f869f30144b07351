name: paper_s2_alpha
title: "Paper scenario 2: a path that drives the arm towards a singularity, α swept"
description: >
  The paper's second scenario (its exact path is not published): from initial.q the left hand
  moves {{reach_cm}} cm horizontally (the path's offset) in 2.5 s, so that the elbow nearly straightens
  (the arm's stretched-out singularity), then comes back in 2.5 s (cubic segments) and is held
  for 1 s. Without the manipulability term m/m_max falls from {{start_m@preset_paper-alpha_0}} to
  {{min_m@preset_paper-alpha_0}} at t = {{t_min_m@preset_paper-alpha_0}} s. Strict
  tracking; α swept over the paper's values; both presets. The paper reports that α raises m
  along the path but barely near the singularity.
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
  alpha: [0, 5000, 15000, 90000]
report:
  part: paper  # in the report's part on the paper's reproduction
  claims:
    - id: C5
      check: little_gain_near_singularity
      statement: "Scenario 2 (towards a singularity), runs without fallbacks: α raises m along the path but hardly near the singularity"
      paper: "very slight impact near the singularity (Fig. 8)"
      runs: {sweep: paper_s2_alpha}
      thresholds:
        # "Raises m along the path": the best run's mean of m above α = 0's by at least this
        # (a visible gap on a 0–1 axis).
        min_mean_gain: 0.02
        # "Hardly near the singularity": at the α = 0 run's minimum of m the same run gains at
        # most this (a quarter of what the relaxed form gains there in the paper, 0.82 − ~0.6).
        max_singularity_gain: 0.05
        # Runs whose m stays this close to α = 0's at every tick are reported as identical.
        identical_within: 1.0e-4
  figures:
    - figure: 8
      draw: m_towards_singularity
      title: "Scenario 2 (towards a singularity): m/m_max against time for each α"
      paper: "The paper's Fig. 8: α raises m along the path but has a very slight impact near the singularity."
      claims: [C5, C8]
      runs: {sweep: paper_s2_alpha}
      plot_title: "Fig. 8 — scenario 2, strict, first order (paper preset)"
