# Named poses of ur5e.urdf (world/named_poses.h): joint angles in rad; joints a pose does not
# list are at 0. Used by reflex_render (--poses/--pose) and reflex_kinematics_report (--poses).
poses:
  # Reflex's choice, not a published pose: elbow up, the flange at (-0.3545, -0.1333, 0.4651) m,
  # m/m_max = 0.46 (reflex_kinematics_report); the start of scenarios/ur5e_relaxed.yaml.
  elbow_up:
    shoulder_pan_joint: 0
    shoulder_lift_joint: -1.9
    elbow_joint: 1.9
    wrist_1_joint: -1.5707963267948966
    wrist_2_joint: -1.5707963267948966
    wrist_3_joint: 0
