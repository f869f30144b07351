name: paper_s1_order
title: "Paper scenario 1: second order (ε = 1) against first order"
description: >
  Scenario 1's path (from its start pose) with the second-order model of m (ε = 1, the exact
  Hessian of m, clipped to keep the QP convex) for α = 1000, 5000 and 10000, under both presets,
  to compare with the best first-order run of paper_s1_alpha (the paper's Fig. 4).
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
  alpha: [1000, 5000, 10000]
  epsilon: 1
report:
  part: paper  # in the report's part on the paper's reproduction
  claims:
    - id: C2
      check: second_order_adds_nothing
      statement: "Scenario 1: the second order (ε = 1) adds nothing over the best first order"
      paper: "no improvement; the Hessian costs 4n² Jacobians (Fig. 4)"
      runs: {first_order: paper_s1_alpha, second_order: paper_s1_order}
      thresholds:
        # The second-order model changes the QP's Hessian, not the reachable set: it "adds
        # nothing" if its best peak is at most this much above the best first-order peak.
        max_gain: 0.01
  figures:
    - figure: 4
      draw: second_against_first_order
      title: "Scenario 1, second order (ε = 1): m/m_max against time, with the first order"
      paper: "The paper's Fig. 4: the second order does not improve on the best first-order run."
      claims: [C2]
      runs: {second_order: paper_s1_order, first_order: paper_s1_alpha}
      plot_title: "Fig. 4 — scenario 1, second order against first order (paper preset)"
      paper_lines: [{value: 0.91, label: "paper: best first order 0.91 (α = 5000)"}]
