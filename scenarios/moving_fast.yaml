name: moving_fast
title: "A sphere faster than the arm can dodge: the fallback shows (rigid plant)"
description: >
  A sphere of radius 6 cm flies at (1.07, -1.05, 0) m/s straight through the forearm. No joint velocity
  within Baxter's limits can keep the forearm outside the security distance: the strict problem
  becomes infeasible, the relaxed fallback gives up the path, and when even that cannot keep
  every distance the collision rows are softened with their largest violation minimised. The
  dip below d_s is reported by the dense check with its time and size, never hidden.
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
  - name: fast
    radius: 0.06
    color: [0.9, 0.1, 0.1, 1.0]
    motion: {type: constant_velocity, position: [-1.87, 2.93, 0.5], velocity: [1.07, -1.05, 0]}
controller:
  alpha: 5000
plant:
  type: rigid
