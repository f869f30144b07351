name: self_collision
title: "The hand reaches across the chest: with and without self-collision rows"
description: >
  From scenario 1's start pose the left hand moves 0.1 m back, 0.55 m to the right and 0.2 m up
  in 6 s (cubic), in front of the chest, at α = 5000 (reflex preset, kinematic plant). Without
  self-collision rows (robot.self_collision: false) nothing keeps the upper elbow off the torso:
  it reaches {{self_penetration_cm@self_collision_off}} cm inside the torso's collision box. With them, the arm's links and the torso,
  pedestal, head and right arm (held at its zero pose) give distance rows like obstacles, and the
  self motion keeps the arm {{min_self_distance_cm@self_collision_on}} cm from the robot's other bodies (d_s = 3 cm) while the hand stays on
  its path (no fallback, the goal reached). Both runs
  record the distance from the arm to the robot's other bodies (self_distance in
  timeseries.csv, min_self_distance and the closest pair in summary.json); the claims test
  reflex_metric_test checks the two minima against d_s.
family: self_collision
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
  self_collision: [false, true]
initial:
  # Scenario 1's start pose (assets/baxter/scenario1_start_pose.yaml).
  q: [0.31080525126071357, -0.24950171079849293, -0.57557927407378795, 1.2573486314325031, 0.18559540758673787, 0.47830763859241188, 1.6538270060077425]
path:
  scaling: cubic
  waypoints:
    - {time: 6.0, offset: [-0.1, -0.55, 0.2]}
duration: 7.0
controller:
  alpha: 5000
output:
  key_frames: true
  camera: top                  # from above, the upper elbow against the torso box
