name: moving_crossing
title: "A sphere crosses the elbow's path while the hand rises (rigid plant)"
description: >
  The left hand rises {{reach_cm}} cm in {{task_time}} s (cubic) from q0 = (0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2). A
  sphere of radius 6 cm flies horizontally (velocity (0.18, -0.17, 0) m/s) across the region the elbow rises
  through, above it, so that it would come within the security distance of the rising elbow;
  the distance constraint (with the obstacle's velocity fed forward) pushes the elbow out of its
  way. For {{infeasible_ticks@default}} ticks no joint motion can both clear the sphere and keep the
  hand on its path: the strict QP is infeasible, the relaxed fallback (reported on every such
  tick) lets the hand leave the path by up to {{deviation_cm@default}} cm, and the hand returns
  to end {{final_error_mm@default}} mm from the goal. The arm is the
  rigid-body plant under joint velocity servos, integrated by CVODE; a film strip is written,
  and, as for every run with a moving obstacle, a video (video.mp4, 25 frames/s).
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
  - name: crossing
    radius: 0.06
    color: [0.2, 0.7, 0.3, 1.0]
    motion: {type: constant_velocity, position: [-0.08, 0.93, 0.66], velocity: [0.18, -0.17, 0]}
controller:
  alpha: 5000
plant:
  type: rigid
output:
  film_strip: 6
