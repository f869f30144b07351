name: panda_moving_several
title: "Panda: four spheres at once, oscillating, circling, drifting and static (rigid plant)"
description: >
  The Panda from its ready pose: the flange moves {{reach_cm}} cm forwards, sideways and up in
  {{task_time}} s (cubic) while four obstacles move around the arm: one oscillates up and down
  beside the elbow, one circles above the wrist, one drifts slowly towards the forearm and one
  stands still beside the flange's path. Every pair within the influence distance becomes a
  constraint row; the closest approach is {{min_distance_cm@default}} cm (d_s = 3 cm) and the
  flange ends {{final_error_mm@default}} mm from its goal.
family: panda
robot:
  urdf: ../assets/panda/panda.urdf
  manipulability_reference: ../assets/panda/panda_manipulability.yaml
initial:
  q: [0, -0.7853981633974483, 0, -2.356194490192345, 0, 1.5707963267948966, 0.7853981633974483]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [0.1, -0.15, 0.05]}
duration: 5.0
obstacles:
  - name: bobbing
    radius: 0.05
    color: [0.2, 0.6, 0.9, 1.0]
    motion: {type: oscillation, centre: [-0.17, 0.17, 0.66], axis: [0, 0, 1], amplitude: 0.08,
             frequency: 0.4}
  - name: circling
    radius: 0.04
    color: [0.9, 0.6, 0.1, 1.0]
    motion: {type: circle, centre: [0.25, -0.05, 0.86], normal: [0, 0, 1], radius: 0.1,
             frequency: 0.25}
  - name: drifting
    radius: 0.05
    color: [0.6, 0.3, 0.8, 1.0]
    motion: {type: constant_velocity, position: [0.05, -0.35, 0.72], velocity: [0, 0.04, 0]}
  - name: standing
    radius: 0.05
    color: [0.5, 0.5, 0.5, 1.0]
    motion: {type: static, position: [0.47, -0.05, 0.52]}
controller:
  alpha: 5000
plant:
  type: rigid
