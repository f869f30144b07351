name: moving_intruder
title: "An intruder heads for the elbow (rigid plant)"
description: >
  While the hand rises 0.2 m, a sphere of radius 7 cm starts {{start_distance_cm@default}} cm from the arm and heads for
  the origin of left_lower_elbow at 0.12 m/s, re-aiming at it every tick and pressing on. The
  arm first uses its redundancy; once the sphere keeps coming, safety wins over the task: the
  relaxed fallback (reported) gives up the path, the elbow stays outside the security distance,
  and the hand ends short of its goal, as it should with a person leaning on the arm.
family: moving_obstacles
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0, 0, 0.2]}
duration: 5.0
obstacles:
  - name: intruder
    radius: 0.07
    color: [0.85, 0.2, 0.2, 1.0]
    motion: {type: intruder, position: [0.2, 1.0, 0.9], target: left_lower_elbow, speed: 0.12}
controller:
  alpha: 5000
plant:
  type: rigid
