# Every key of the schema, with values that differ from the defaults.
name: paper_s1
title: "Scenario 1 of the paper"
description: >
  The left hand rises by 0.2 m while a ball passes by.
family: paper_scenario_1
robot:
  urdf: ../../../assets/baxter/baxter.urdf
  base: base
  tip: left_hand
  manipulability_reference: ../../../assets/baxter/left_arm_manipulability.yaml
  fixed_joints: {right_s0: -0.5, head_pan: 0}
  self_collision: true
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
  qdot: [0, 0, 0, 0, 0, 0, 0.1]
path:
  scaling: quintic
  waypoints:
    - {time: 4.0, offset: [0, 0, 0.2], rotation: [0, 0, 0.1]}
    - {time: 6.0, position: [0.7, 0.3, 0.4]}
duration: 7.0
obstacles:
  - name: ball
    radius: 0.08
    color: [0.1, 0.2, 0.3]
    motion: {type: static, position: [0.8, 0.3, 0.3]}
  - name: swing
    radius: 0.05
    color: [0.9, 0.2, 0.2, 0.5]
    motion: {type: oscillation, centre: [0.7, 0.2, 0.3], axis: [0, 1, 0], amplitude: 0.1,
             frequency: 0.5, phase: 0.25}
  - name: orbit
    radius: 0.04
    motion: {type: circle, centre: [0.7, 0.2, 0.3], normal: [0, 0, 1], radius: 0.2,
             frequency: 0.2}
  - name: path
    radius: 0.04
    motion:
      type: waypoints
      interpolation: catmull_rom
      times: [0, 1, 2]
      positions: [[1, 0, 0], [1, 0.5, 0], [1, 1, 0]]
  - name: intruder
    radius: 0.06
    motion: {type: intruder, position: [1.2, 0.5, 0.3], target: left_hand, speed: 0.3, t0: 1.0}
  - name: drift
    radius: 0.03
    motion: {type: constant_velocity, position: [1, 1, 1], velocity: [0, -0.1, 0], t0: 0.5}
controller:
  period: 0.005
  alpha: 5000
  epsilon: 1
  derivatives: finite_difference
  manipulability_rows: translation
  joint_weight: 2
  position_gain: 10
  orientation_gain: 12
  influence_distance: 0.2
  security_distance: 0.04
  security_margin: 0.0005
  collision_gain: 0.6
  activation_blend: 0.3
  max_collision_rows: 30
  manipulability_floor: 0.01
  floor_gain: 0.4
  hand_speed_cap: 0.3
  hand_angular_speed_cap: 0.9
  min_hessian_eigenvalue: 0.002
  violation_weight: 1.0e5
  obstacle_avoidance: false
  joint_damper: {influence: 0.2, security: 0.03, gain: 1.5, max_acceleration: 50}
  relaxation:
    enabled: true
    q_high: 1.0e5
    q_low: 20
    t_rho: 0.5
    t_final: 5.5
    delta_lower: [-0.2, -0.2, -0.2, -0.3, -0.3, -0.3]
    delta_upper: [0.2, 0.2, 0.2, 0.3, 0.3, 0.3]
  qp: {max_iterations: 500}
plant:
  type: series_elastic
  servo: zero_torque
  servo_time_constant: 0.01
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  max_steps: 2000
  samples_per_step: 10
  joint_losses: false
  clip_to_effort_limits: false
  spring_damping_ratio: 0.7
safety_substeps: 20
faults:
  - {type: nan_measurement, time: 1.0, ticks: 3}
  - {type: frozen_sensor, time: 2.0}
  - {type: qp_iteration_limit, time: 2.5, ticks: 4}
  - {type: obstacle_jump, time: 3.0, obstacle: orbit, offset: [0, 0, 0.1]}
output:
  key_frames: false
  frame_times: [1.0, 2.0]
  film_strip: 6
  video_fps: 25
  camera: side
  width: 800
  height: 600
  shells: false
