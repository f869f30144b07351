// Checks Reflex's UR5e URDF (assets/ur5e/ur5e.urdf), loaded through reflex::world, against the
// numbers it was written from: Universal Robots' published standard DH parameters of the UR5e
// (copied here as data) and the data sheet's joint ranges, speeds and torques. The forward
// kinematics of the chain base_link -> flange must equal the DH product
// Π Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i), computed here independently, at 200 random configurations;
// the capsules (Reflex's own fit, assets/ur5e/README.md) must run along the DH segments between
// the joint origins and join up; the masses are the README's estimates.

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ik/chain_description.h"
#include "ik/kinematic_chain.h"
#include "world/named_poses.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::world {
namespace {

const std::string kUrdf = std::string(REFLEX_ASSET_DIR) + "/ur5e/ur5e.urdf";
constexpr double kPi = 3.14159265358979323846;

// Universal Robots' DH table of the UR5e.
constexpr double kD[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
constexpr double kA[6] = {0, -0.425, -0.3922, 0, 0, 0};
constexpr double kAlpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
const char* const kJoints[6] = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
const char* const kLinks[7] = {"base_link",    "shoulder_link", "upper_arm_link", "forearm_link",
                               "wrist_1_link", "wrist_2_link",  "wrist_3_link"};
constexpr double kEffort[6] = {150, 150, 150, 28, 28, 28};  // N·m, the data sheet
// The estimates of assets/ur5e/README.md.
constexpr double kMass[6] = {3.761, 8.058, 2.846, 1.37, 1.3, 0.365};

// Frame i of the DH convention in the base, for q: DH frames 0..6 (6 is the flange).
std::vector<Eigen::Isometry3d> DhFrames(const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> frames{Eigen::Isometry3d::Identity()};
  for (int i = 0; i < 6; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.rotate(Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()));
    T.translate(Eigen::Vector3d(0, 0, kD[i]));
    T.translate(Eigen::Vector3d(kA[i], 0, 0));
    T.rotate(Eigen::AngleAxisd(kAlpha[i], Eigen::Vector3d::UnitX()));
    frames.push_back(frames.back() * T);
  }
  return frames;
}

Eigen::VectorXd RandomQ(std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-2 * kPi, 2 * kPi);
  Eigen::VectorXd q(6);
  for (int i = 0; i < 6; ++i) q[i] = u(*rng);
  return q;
}

TEST(Ur5eUrdfTest, JointsAndLimitsAreTheDataSheets) {
  const RobotModel model = LoadRobotModel(kUrdf);
  EXPECT_EQ(model.name, "ur5e");
  const ik::ChainDescription chain = LoadChainFromUrdf(kUrdf, "base_link", "flange");
  ASSERT_EQ(chain.joints.size(), 6u);
  double mass = 0.0;
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(kJoints[i]);
    const int j = model.FindJoint(kJoints[i]);
    ASSERT_GE(j, 0);
    EXPECT_EQ(model.joints[j].parent_link, kLinks[i]);
    EXPECT_EQ(model.joints[j].child_link, kLinks[i + 1]);
    EXPECT_EQ(chain.joints[i].name, kJoints[i]);
    EXPECT_EQ(chain.joints[i].limits.lower, -2 * kPi);
    EXPECT_EQ(chain.joints[i].limits.upper, 2 * kPi);
    EXPECT_EQ(chain.joints[i].limits.velocity, kPi);
    EXPECT_EQ(chain.joints[i].limits.effort, kEffort[i]);
    EXPECT_EQ(model.links[model.FindLink(kLinks[i + 1])].mass, kMass[i]);
    mass += chain.joints[i].body.mass;
  }
  EXPECT_NEAR(mass, 17.7, 1e-12);  // the six moving links; the flange carries nothing
  EXPECT_TRUE(chain.X_LT.isApprox(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.0996)), 1e-15));
}

TEST(Ur5eUrdfTest, ForwardKinematicsIsTheDhProduct) {
  const ik::KinematicChain chain(LoadChainFromUrdf(kUrdf, "base_link", "flange"));
  ik::KinematicsData data = chain.MakeData();
  std::mt19937_64 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? Eigen::VectorXd::Zero(6) : RandomQ(&rng);
    chain.ForwardKinematics(q, &data);
    const Eigen::Isometry3d dh = DhFrames(q).back();
    worst = std::max(worst, (data.X_BT.matrix() - dh.matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
  // At q = 0 the arm lies stretched along -x: the flange at (a2 + a3, -(d4 + d6), d1 - d5).
  chain.ForwardKinematics(Eigen::VectorXd::Zero(6), &data);
  EXPECT_LT((data.X_BT.translation() - Eigen::Vector3d(-0.8172, -0.2329, 0.0628)).norm(), 1e-12)
      << data.X_BT.translation().transpose();
}

TEST(Ur5eUrdfTest, CapsulesRunAlongTheDhSegmentsAndJoinUp) {
  const RobotModel model = LoadRobotModel(kUrdf);
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = RandomQ(&rng);
    std::map<std::string, double> by_name;
    for (int i = 0; i < 6; ++i) by_name[kJoints[i]] = q[i];
    const std::vector<Eigen::Isometry3d> X = ComputeLinkPoses(model, by_name);
    const std::vector<Eigen::Isometry3d> dh = DhFrames(q);
    for (int i = 1; i <= 6; ++i) {
      SCOPED_TRACE(kLinks[i]);
      const LinkModel& link = model.links[model.FindLink(kLinks[i])];
      ASSERT_EQ(link.collision.size(), 1u);
      const Primitive& c = link.collision[0];
      ASSERT_EQ(c.type, Primitive::kCapsule);
      const Eigen::Isometry3d& X_BL = X[model.FindLink(kLinks[i])];
      const Eigen::Vector3d a = X_BL * (c.X_LG * Eigen::Vector3d(0, 0, -0.5 * c.size(1)));
      const Eigen::Vector3d b = X_BL * (c.X_LG * Eigen::Vector3d(0, 0, 0.5 * c.size(1)));
      // The segment from DH origin i-1 (joint i) to DH origin i (joint i + 1 or the flange);
      // the shoulder's starts 0.06 m up joint 1's axis, inside the base cylinder.
      const Eigen::Vector3d from =
          i == 1 ? Eigen::Vector3d(0, 0, 0.06) : Eigen::Vector3d(dh[i - 1].translation());
      const Eigen::Vector3d to = dh[i].translation();
      const double ends =
          std::min((a - from).norm() + (b - to).norm(), (a - to).norm() + (b - from).norm());
      EXPECT_LT(ends, 1e-12);
    }
  }
}

// The named pose of assets/ur5e/poses.yaml is a pose of this chain, within the limits, and the
// DH product puts the flange where its comment says.
TEST(Ur5eUrdfTest, TheNamedPoseIsOnTheChain) {
  const NamedPoses poses = ReadNamedPoses(std::string(REFLEX_ASSET_DIR) + "/ur5e/poses.yaml");
  const Eigen::VectorXd q =
      PoseOnChain(poses, poses.Find("elbow_up"), LoadChainFromUrdf(kUrdf, "base_link", "flange"));
  ASSERT_EQ(q.size(), 6);
  EXPECT_LT((DhFrames(q).back().translation() - Eigen::Vector3d(-0.3545, -0.1333, 0.4651)).norm(),
            1e-4);
}

}  // namespace
}  // namespace reflex::world
