name: moving_several
title: "Four spheres at once: oscillating, circling, drifting and static (rigid plant)"
description: >
  The hand rises 0.2 m while four obstacles move around the arm: one oscillates up and down
  beside the forearm, one circles above the shoulder, one drifts slowly towards the forearm and
  one stands still below the wrist's path. Every pair within the influence distance becomes a
  constraint row.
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
  - name: bobbing
    radius: 0.05
    color: [0.2, 0.6, 0.9, 1.0]
    motion: {type: oscillation, centre: [0.45, 0.45, 0.62], axis: [0, 0, 1], amplitude: 0.08,
             frequency: 0.4}
  - name: circling
    radius: 0.05
    color: [0.9, 0.6, 0.1, 1.0]
    motion: {type: circle, centre: [0.1, 0.35, 0.72], normal: [0, 0, 1], radius: 0.12,
             frequency: 0.25}
  - name: drifting
    radius: 0.05
    color: [0.6, 0.3, 0.8, 1.0]
    motion: {type: constant_velocity, position: [0.75, 0.6, 0.75], velocity: [-0.03, 0.02, -0.02]}
  - name: standing
    radius: 0.06
    color: [0.5, 0.5, 0.5, 1.0]
    motion: {type: static, position: [0.62, 0.95, 0.02]}
controller:
  alpha: 5000
plant:
  type: rigid
report:
  claims:
    - id: R1
      check: distance_kept_or_reported
      statement: "Reflex: every run with the distance constraint (moving obstacles included) keeps the arm outside d_s, or reports the fallback that let it in"
      paper: "static sphere only: never below d_s"
      # Every run with obstacles and the distance constraint, of every scenario file run.
