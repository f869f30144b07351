name: paper_s1_alpha
title: "Paper scenario 1: a cubic vertical path, first order, α swept"
description: >
  The paper's first scenario (its exact start is not published): the left hand, in front of the
  robot, rises {{reach_cm}} cm in {{task_time}} s along a cubic and is held for 1 s. The start pose is the one
  reflex_find_start_pose found (assets/baxter/scenario1_start_pose.yaml, which lists the hand
  position, m/m_max at the start and the margin of every joint to its limits): one where the
  maximum of m over the self-motion manifold along the path lies strictly inside the joint
  limits, so that no joint pins the high-α curves. Strict tracking (no slack), first order
  (ε = 0), exact gradient, ideal kinematic plant as in the paper's simulation; α from 0 over
  the paper's values (1000, 5000, 10000, 25000) and on, up to 10⁶, to look for the fall of the
  peak and the onset of infeasibility; both presets.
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
  alpha: [0, 1000, 2500, 5000, 10000, 25000, 50000, 100000, 250000, 1000000]
report:
  part: paper  # in the report's part on the paper's reproduction
  claims:
    - id: C1
      check: alpha_optimum
      statement: "Scenario 1, first order: the peak of m against α has an optimum inside the sweep and falls beyond it; too high an α makes the strict QP infeasible"
      paper: "0.91 at α = 5000, lower at α = 25000; infeasible when α is too high (Fig. 3)"
      runs: {sweep: paper_s1_alpha, infeasible_elsewhere: paper_s2_alpha}
      thresholds:
        # The optimum must beat α = 0 by more than this: a visible gain on the paper's 0–1 axis.
        min_gain: 0.01
        # The largest α must peak lower than the optimum by more than this: five times the 1e-3
        # accuracy of the m_max estimate, far above the run-to-run noise (runs are
        # deterministic), so that a plateau does not count as a fall.
        min_fall: 0.005
    - id: C8
      check: alpha_improves_m
      statement: "m is improved for every α in [0, 250/T] (strict, first order, both scenarios)"
      paper: "improved whatever α in [0, 250/T] (conclusion)"
      runs: {sweeps: [paper_s1_alpha, paper_s2_alpha]}
      thresholds:
        # "Improved": the mean of m/m_max above the α = 0 run's by more than the 1e-3 accuracy
        # of the m_max estimate (identical runs differ by 0).
        min_gain: 1.0e-3
        # The paper's range of α, as α · T.
        max_alpha_dt: 250
    - id: C9
      check: real_time
      statement: "First order is real-time at T = 0.01 s: tick median and QP-solve p99 below T"
      paper: "real-time compatible (conclusion)"
      # The strict first-order runs of the paper's scenarios; the bound is each run's period T.
      runs:
        scenarios: [paper_s1_alpha, paper_s1_order, paper_s1_obstacle, paper_s1_relaxed,
                    paper_s2_alpha, paper_s2_relaxed]
  # The paper's figures drawn from this file's runs (scenarios/README.md, `report: figures:`);
  # the α-sweep table and plots of the report read this figure's `sweep` too.
  figures:
    - figure: 3
      draw: m_against_time_per_alpha
      title: "Scenario 1, first order: m/m_max against time for each α"
      paper: "The paper's Fig. 3: the peak of m/m_max is 0.91 at α = 5000, lower at α = 25000; too high an α makes the QP infeasible."
      claims: [C1, C8]
      runs: {sweep: paper_s1_alpha}
      plot_title: "Fig. 3 — scenario 1, first order (paper preset)"
      paper_lines: [{value: 0.91, label: "paper: peak 0.91 at α = 5000"}]
