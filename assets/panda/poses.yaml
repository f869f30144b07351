# Named poses of panda.urdf (world/named_poses.h): joint angles in rad; joints a pose does not
# list are at 0. Used by reflex_render (--poses/--pose) and reflex_kinematics_report (--poses).
poses:
  # The common "ready" pose of the Panda facts sheet, (0, −π/4, 0, −3π/4, 0, π/2, π/4): the
  # flange at (0.306891, 0, 0.590282) in panda_link0, pointing down, m = 0.080152 (facts sheet
  # §4; tests/world/named_poses_test.cc checks it).
  ready:
    panda_joint1: 0
    panda_joint2: -0.7853981633974483
    panda_joint3: 0
    panda_joint4: -2.356194490192345
    panda_joint5: 0
    panda_joint6: 1.5707963267948966
    panda_joint7: 0.7853981633974483
