name: ur5e_relaxed
title: "UR5e (6 joints): the hand moves out and up, strict and relaxed (rigid plant)"
description: >
  The third robot, a 6-joint Universal Robots UR5e (assets/ur5e/ur5e.urdf, written from UR's
  DH table), from the elbow-up pose q0 = (0, −1.9, 1.9, −π/2, −π/2, 0), where m/m_max =
  {{start_m@relaxation_off}}: the flange moves {{reach_cm}} cm outwards and up in {{task_time}} s
  (cubic) at α = 5000. With six joints and a six-row task the arm has no self-motion, so a strict
  run can only follow the path (m/m_max peaks at {{max_m@relaxation_off}}); the manipulability
  term acts only through the slack δ of the relaxed run, which lets the hand leave the path
  (at most {{deviation_cm@relaxation_on}} cm and {{orientation_deg@relaxation_on}}°) for a peak of
  {{max_m@relaxation_on}}, and ends {{final_error_mm@relaxation_on}} mm from the goal (strict:
  {{final_error_mm@relaxation_off}} mm). Relaxation as in paper_s1_relaxed: Q falls from 1e6 to
  Q_low = 100 over T_ρ = 0.5 s and rises back by 3.5 s; |δ| ≤ 0.02 m/s and 0.04 rad/s. The arm is
  the rigid-body plant under joint velocity servos with the UR5e's estimated inertials.
family: ur5e
robot:
  urdf: ../assets/ur5e/ur5e.urdf
  manipulability_reference: ../assets/ur5e/ur5e_manipulability.yaml
initial:
  q: [0, -1.9, 1.9, -1.5707963267948966, -1.5707963267948966, 0]
path:
  scaling: cubic
  waypoints:
    - {time: 4.0, offset: [-0.1, -0.1, 0.1]}
duration: 5.0
controller:
  alpha: 5000
  relaxation:
    enabled: [false, true]
    q_low: 100
    t_rho: 0.5
    t_final: 3.5
    delta_upper: [0.02, 0.02, 0.02, 0.04, 0.04, 0.04]
plant:
  type: rigid
