name: paper_s1_obstacle
title: "Paper scenario 1 with a sphere near the elbow"
description: >
  Scenario 1's path (the hand rises {{reach_cm}} cm in {{task_time}} s) from its start pose, with a static sphere of
  radius 6 cm placed above the elbow's path, as in the paper's Fig. 5–7: without the distance
  constraint the rising elbow runs into it. Run with and without the distance constraint, and
  with and without the manipulability term (α = 0 and 5000), under both presets. The dense check
  evaluates the true distance 10 times per tick.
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
obstacles:
  - name: sphere
    radius: 0.06
    color: [0.2, 0.75, 0.3, 1.0]
    motion: {type: static, position: [0.26, 0.61, 0.70]}
controller:
  preset: [paper, reflex]
  obstacle_avoidance: [true, false]
  alpha: [0, 5000]
report:
  part: paper  # in the report's part on the paper's reproduction
  claims:
    - id: C3
      check: distance_constraint
      statement: "Scenario 1 with a sphere near the elbow: with the distance constraint never within d_s and the goal reached; without it, within d_s"
      paper: "never crosses d_s, goal reached (Fig. 5, 7)"
      # d_s is a hard constraint of the method: no tolerance below it.
      runs: {obstacle: paper_s1_obstacle}
    - id: C4
      check: m_falls_back_near_obstacle
      statement: "While the obstacle is within d_i, m falls back to its non-optimised value (α = 0)"
      paper: "near the obstacle m has the non-optimised value (Fig. 6)"
      runs: {obstacle: paper_s1_obstacle}
      thresholds:
        # |m_α − m_0| on every tick within d_i: a line width on the paper's 0–1 axis of Fig. 6,
        # where the two curves are drawn on top of each other.
        max_gap: 0.02
  figures:
    - figure: 5
      draw: distance_to_obstacle
      title: "Scenario 1 with a sphere: distance to it against time"
      paper: "The paper's Fig. 5: with the distance constraint the arm never crosses d_s and still reaches the goal."
      claims: [C3]
      runs: {obstacle: paper_s1_obstacle}
      plot_title: "Fig. 5 — minimum distance to the sphere (paper preset)"
    - figure: 6
      draw: m_near_obstacle
      title: "Scenario 1 with a sphere: m/m_max against time"
      paper: "The paper's Fig. 6: far from the obstacle m rises; within d_i the distance constraint wins and m has its non-optimised value."
      claims: [C4]
      runs: {obstacle: paper_s1_obstacle}
      plot_title: "Fig. 6 — m/m_max with the sphere (paper preset)"
    - figure: 7
      draw: configurations_at_closest_approach
      title: "Scenario 1 with a sphere: the arm at the closest approach"
      paper: "The paper's Fig. 7: (a) without and (b) with the obstacle constraint at the same instant; the elbow is pushed away from the green sphere while the hand keeps its pose."
      claims: [C3]
      runs: {obstacle: paper_s1_obstacle}
