// The forward kinematics of Baxter's hands at the reference poses of the facts sheet (§7),
// which were computed from Rethink's URDF and cross-checked there with KDL. Values are given to
// 6 significant digits, so the tolerances are half a unit in the last digit.

#include <gtest/gtest.h>

#include "ik/kinematic_chain.h"
#include "tests/ik/baxter.h"

namespace reflex::ik {
namespace {

struct Reference {
  const char* tip;
  Eigen::VectorXd q;
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
};

void ExpectPose(const Reference& ref) {
  const KinematicChain chain(world::LoadChainFromUrdf(testing::BaxterUrdfPath(), "base", ref.tip));
  KinematicsData data = chain.MakeData();
  chain.ForwardKinematics(ref.q, &data);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(data.X_BT.translation()[r], ref.p[r], 1e-6) << ref.tip << " p[" << r << "]";
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(data.X_BT.linear()(r, c), ref.R(r, c), 1e-6) << ref.tip << " R(" << r << c << ")";
    }
  }
}

Eigen::Matrix3d Rows(double a, double b, double c, double d, double e, double f, double g, double h,
                     double i) {
  Eigen::Matrix3d R;
  R << a, b, c, d, e, f, g, h, i;
  return R;
}

TEST(BaxterReferenceTest, LeftHandAtZero) {
  ExpectPose({"left_hand",
              Eigen::VectorXd::Zero(7),
              {0.797462, 0.992465, 0.320976},
              Rows(0, -0.707108, 0.707105, 0, 0.707105, 0.707108, -1, 0, 0)});
}

TEST(BaxterReferenceTest, LeftHandAtNeutral) {
  ExpectPose({"left_hand",
              testing::BaxterNeutral(),
              {0.633928, 0.828931, 0.219351},
              Rows(-0.702770, -0.707108, 0.0781845, -0.702772, 0.707105, 0.0781848, -0.110570, 0,
                   -0.993868)});
}

TEST(BaxterReferenceTest, RightHandMirrorsTheLeftAtBothPoses) {
  ExpectPose({"right_hand",
              Eigen::VectorXd::Zero(7),
              {0.797462, -0.992465, 0.320976},
              Rows(0, 0.707108, 0.707105, 0, 0.707105, -0.707108, -1, 0, 0)});
  ExpectPose({"right_hand",
              testing::BaxterNeutral(),
              {0.633928, -0.828931, 0.219351},
              Rows(-0.702770, 0.707108, 0.0781845, 0.702772, 0.707105, -0.0781848, -0.110570, 0,
                   -0.993868)});
}

TEST(BaxterReferenceTest, LeftGripperIsTheHandPlusTheFlatUrdfOffset) {
  // baxter.urdf: left_gripper = left_hand + 0.025 along the hand's z axis.
  const KinematicChain chain(
      world::LoadChainFromUrdf(testing::BaxterUrdfPath(), "base", "left_gripper"));
  KinematicsData data = chain.MakeData();
  chain.ForwardKinematics(Eigen::VectorXd::Zero(7), &data);
  EXPECT_NEAR((data.X_BT.translation() - Eigen::Vector3d(0.815139, 1.010142, 0.320976)).norm(), 0.0,
              2e-6);
  chain.ForwardKinematics(testing::BaxterNeutral(), &data);
  EXPECT_NEAR((data.X_BT.translation() - Eigen::Vector3d(0.635883, 0.830885, 0.194505)).norm(), 0.0,
              2e-6);
}

TEST(BaxterReferenceTest, LeftHandJacobianAtNeutral) {
  const KinematicChain chain(testing::BaxterLeftArm());
  KinematicsData data = chain.MakeData();
  chain.ForwardKinematics(testing::BaxterNeutral(), &data);
  Jacobian J;
  chain.TipJacobian(data, &J);
  Eigen::Matrix<double, 6, 7> expected;
  expected << -0.569903, -0.127721, -0.381264, -0.220814, -0.161594, -0.161303, 0.000000,  //
      0.569901, -0.127721, 0.381263, -0.220814, 0.161594, -0.161304, 0.000000,             //
      0.000000, -0.736963, 0.000000, -0.390221, 0.000000, -0.025379, 0.000000,             //
      0.000000, -0.707108, 0.602825, -0.707108, 0.693010, -0.707108, 0.078184,             //
      0.000000, 0.707105, 0.602827, 0.707105, 0.693013, 0.707105, 0.078185,                //
      1.000000, 0.000000, 0.522687, 0.000000, -0.198669, 0.000000, -0.993868;
  EXPECT_LT((J - expected).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace reflex::ik
