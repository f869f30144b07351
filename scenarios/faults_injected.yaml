name: faults_injected
title: "Injected faults: a NaN sensor, a frozen sensor, a QP at its iteration limit, an obstacle that jumps"
description: >
  From initial.q the hand moves {{reach_cm}} cm (the path's offset) in {{task_time}} s on the rigid plant while a
  sphere oscillates beside the forearm, and four faults are injected (times and lengths in
  faults): the measured q reads NaN for 5 ticks (the loop holds the last valid measurement for 3
  ticks, then commands a stop), the sensor freezes for 8 ticks (detected after 3 unchanged
  ticks: a 10-tick stop), the sphere jumps towards the arm, deep into the influence zone, and
  right after it the configured QP is cut off at its iteration limit for 20 ticks. The
  controller's relaxed fallback (reported on every tick it is used) pushes the arm out of the
  way at the cost of the path: the hand leaves it by up to {{deviation_cm@default}} cm
  ({{fallback_ticks@default}} fallback ticks) and ends {{final_error_mm@default}} mm from its goal
  (the goal test asks for 1 mm); the closest the arm comes to the sphere is
  {{min_distance_cm@default}} cm (d_s = 3 cm). Every reaction is in the
  records (events column); the figures here are checked by reflex_metric_test.
family: reliability
robot:
  urdf: ../assets/baxter/baxter.urdf
  manipulability_reference: ../assets/baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [-0.09, 0.12, -0.03]}
duration: 5.0
obstacles:
  - name: swinging
    radius: 0.05
    color: [0.2, 0.6, 0.9, 1.0]
    motion: {type: oscillation, centre: [0.45, 0.45, 0.62], axis: [0, 0, 1], amplitude: 0.08,
             frequency: 0.4}
controller:
  alpha: 5000
plant:
  type: rigid
faults:
  - {type: nan_measurement, time: 1.0, ticks: 5}
  - {type: frozen_sensor, time: 1.6, ticks: 8}
  - {type: qp_iteration_limit, time: 3.25, ticks: 20}
  - {type: obstacle_jump, time: 3.2, obstacle: swinging, offset: [-0.09, 0.12, -0.03]}
