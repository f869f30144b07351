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
