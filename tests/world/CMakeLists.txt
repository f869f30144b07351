# Tests of reflex::world: the Baxter asset against the facts sheet, and the URDF loader on small
# hand-written files (including one test per kind of bad input).
reflex_add_test(reflex_baxter_urdf_test SOURCES baxter_urdf_test.cc DEPS reflex::world
  LABELS unit)
reflex_add_test(reflex_urdf_loader_test SOURCES urdf_loader_test.cc DEPS reflex::world GTest::gmock
  LABELS unit)
# The Panda asset against the numbers of its facts sheet (copied into the test as data).
reflex_add_test(reflex_panda_urdf_test SOURCES panda_urdf_test.cc DEPS reflex::world reflex::ik
  LABELS unit)
# Whole-file writes, and the tree copy that a signal (EINTR) does not fail.
reflex_add_test(reflex_atomic_file_test SOURCES atomic_file_test.cc DEPS reflex::world
  LABELS unit)
# The robots' named poses (assets/*/poses.yaml): the stored files against their facts sheets,
# and one test per kind of bad input (FILE:LINE and the fix).
reflex_add_test(reflex_named_poses_test SOURCES named_poses_test.cc
  DEPS reflex::world reflex::ik GTest::gmock LABELS unit)
# The UR5e asset against Universal Robots' DH table (the DH product computed in the test).
reflex_add_test(reflex_ur5e_urdf_test SOURCES ur5e_urdf_test.cc DEPS reflex::world reflex::ik
  LABELS unit)
