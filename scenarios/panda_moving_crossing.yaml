name: panda_moving_crossing
title: "Panda: a sphere crosses over the forearm while the hand moves sideways (rigid plant)"
description: >
  The second robot, the Franka Emika Panda (assets/panda/panda.urdf), from its ready pose
  q0 = (0, −π/4, 0, −3π/4, 0, π/2, π/4): the flange moves {{reach_cm}} cm sideways and down in
  {{task_time}} s (cubic) while a sphere of radius 5 cm flies across just above the forearm
  (velocity (0, −0.16, 0) m/s), low enough that it would come within the security distance of
  the forearm. The distance constraint (with the obstacle's velocity fed forward) bends the arm
  out of its way: the closest approach is {{min_distance_cm@default}} cm (d_s = 3 cm), and the
  flange ends {{final_error_mm@default}} mm from its goal. The arm is the rigid-body plant
  under joint velocity servos, integrated by CVODE, with the Panda's inertials.
family: panda
robot:
  urdf: ../assets/panda/panda.urdf
  manipulability_reference: ../assets/panda/panda_manipulability.yaml
initial:
  q: [0, -0.7853981633974483, 0, -2.356194490192345, 0, 1.5707963267948966, 0.7853981633974483]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0, 0.2, -0.1]}
duration: 5.0
obstacles:
  - name: crossing
    radius: 0.05
    color: [0.2, 0.7, 0.3, 1.0]
    motion: {type: constant_velocity, position: [0.05, 0.5, 0.80], velocity: [0, -0.16, 0]}
controller:
  alpha: 5000
plant:
  type: rigid
output:
  film_strip: 6
