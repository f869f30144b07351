# Named poses of baxter.urdf (world/named_poses.h): joint angles in rad; joints a pose does not
# list are at 0. Used by reflex_render (--poses/--pose) and reflex_kinematics_report (--poses).
poses:
  # The left arm's "neutral" pose of the Baxter facts sheet (§7.2: left_hand at
  # (0.633928, 0.828931, 0.219351) in base; tests/world/named_poses_test.cc checks it).
  neutral:
    left_s0: 0
    left_s1: -0.55
    left_e0: 0
    left_e1: 0.75
    left_w0: 0
    left_w1: 1.26
    left_w2: 0
