// Checks Reflex's Baxter URDF (assets/baxter/baxter.urdf), loaded through reflex::world, against
// the numbers of the Baxter facts sheet: joint names, limits, folded transforms, masses,
// reference forward kinematics and the coverage of the collision capsules.

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "ik/chain_description.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::world {
namespace {

const std::string kBaxterUrdf = std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";
// π/2 and π/4 as Baxter's URDF writes them.
constexpr double kHalfPi = 1.57079632679;
constexpr double kQuarterPi = 0.7854;

struct ExpectedJoint {
  const char* suffix;  // joint name without "left_" / "right_"
  const char* child;   // child link without the side prefix
  double lower;
  double upper;
  double velocity;
  double effort;
};

// Facts sheet, sections 2 and 3 (flat baxter.urdf variant: s1 effort 100).
const ExpectedJoint kArmJoints[7] = {
    {"s0", "upper_shoulder", -1.70167993878, 1.70167993878, 1.5, 50.0},
    {"s1", "lower_shoulder", -2.147, 1.047, 1.5, 100.0},
    {"e0", "upper_elbow", -3.05417993878, 3.05417993878, 1.5, 50.0},
    {"e1", "lower_elbow", -0.05, 2.618, 1.5, 50.0},
    {"w0", "upper_forearm", -3.059, 3.059, 4.0, 15.0},
    {"w1", "lower_forearm", -1.57079632679, 2.094, 4.0, 15.0},
    {"w2", "wrist", -3.059, 3.059, 4.0, 15.0},
};

// Facts sheet, section 5: the masses of upper_shoulder ... hand.
const double kArmLinkMasses[8] = {5.70044, 3.22698, 4.31272, 2.07206,
                                  2.24665, 1.60979, 0.35093, 0.19125};

const std::vector<double> kNeutral = {0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0};

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

Eigen::Isometry3d Rotation(double angle, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return X;
}

// Poses X_BJ_i of every joint frame at q, composing X_PJ · Rot(axis, q) (a tiny FK).
std::vector<Eigen::Isometry3d> FramePoses(const ik::ChainDescription& chain,
                                          const std::vector<double>& q) {
  std::vector<Eigen::Isometry3d> X_BJ;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    X = X * chain.joints[i].X_PJ * Rotation(q[i], chain.joints[i].axis_J);
    X_BJ.push_back(X);
  }
  return X_BJ;
}

Eigen::Isometry3d TipPose(const ik::ChainDescription& chain, const std::vector<double>& q) {
  return FramePoses(chain, q).back() * chain.X_LT;
}

std::vector<double> RandomConfiguration(const ik::ChainDescription& chain, std::mt19937* rng) {
  std::vector<double> q;
  for (const ik::JointDescription& joint : chain.joints) {
    std::uniform_real_distribution<double> angle(joint.limits.lower, joint.limits.upper);
    q.push_back(angle(*rng));
  }
  return q;
}

std::map<std::string, double> ByName(const ik::ChainDescription& chain,
                                     const std::vector<double>& q) {
  std::map<std::string, double> positions;
  for (std::size_t i = 0; i < chain.joints.size(); ++i) positions[chain.joints[i].name] = q[i];
  return positions;
}

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t =
      ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Whether point p_L (in the link frame) lies inside the primitive.
bool Contains(const Primitive& primitive, const Eigen::Vector3d& p_L) {
  const Eigen::Vector3d p = primitive.X_LG.inverse() * p_L;
  const double r = primitive.size(0);
  switch (primitive.type) {
    case Primitive::kSphere:
      return p.norm() <= r;
    case Primitive::kBox:
      return (p.cwiseAbs() - 0.5 * primitive.size).maxCoeff() <= 0.0;
    case Primitive::kCylinder:
      return std::hypot(p.x(), p.y()) <= r && std::abs(p.z()) <= 0.5 * primitive.size(1);
    case Primitive::kCapsule: {
      const Eigen::Vector3d half(0.0, 0.0, 0.5 * primitive.size(1));
      return SegmentDistance(p, -half, half) <= r;
    }
  }
  return false;
}

class BaxterUrdfTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadRobotModel(kBaxterUrdf);
    left_ = LoadChainFromUrdf(kBaxterUrdf, "base", "left_hand");
    right_ = LoadChainFromUrdf(kBaxterUrdf, "base", "right_hand");
  }

  const LinkModel& Link(const std::string& name) const {
    const int index = model_.FindLink(name);
    EXPECT_GE(index, 0) << name;
    return model_.links.at(index < 0 ? 0 : index);
  }

  RobotModel model_;
  ik::ChainDescription left_;
  ik::ChainDescription right_;
};

TEST_F(BaxterUrdfTest, WholeRobotLoads) {
  EXPECT_EQ(model_.name, "baxter");
  EXPECT_EQ(model_.source, kBaxterUrdf);
  ASSERT_FALSE(model_.links.empty());
  EXPECT_EQ(model_.links[0].name, "base");
  EXPECT_EQ(model_.links.size(), model_.joints.size() + 1);
  for (const char* name : {"torso", "pedestal", "head", "screen"}) {
    EXPECT_GE(model_.FindLink(name), 0) << name;
  }
  for (const std::string side : {"left", "right"}) {
    for (const char* link : {"_arm_mount", "_hand", "_gripper_base", "_gripper"}) {
      EXPECT_GE(model_.FindLink(side + link), 0) << side + link;
    }
    for (const char* joint : {"_torso_arm_mount", "_hand", "_gripper_base", "_endpoint"}) {
      const int index = model_.FindJoint(side + joint);
      ASSERT_GE(index, 0) << side + joint;
      EXPECT_EQ(model_.joints[index].type, JointModel::kFixed);
    }
  }
  // Parents come first.
  for (std::size_t i = 1; i < model_.links.size(); ++i) {
    EXPECT_LT(model_.links[i].parent_link_index, static_cast<int>(i));
    EXPECT_EQ(model_.joints[model_.links[i].parent_joint_index].child_link, model_.links[i].name);
  }
  const int head_pan = model_.FindJoint("head_pan");
  ASSERT_GE(head_pan, 0);
  EXPECT_EQ(model_.joints[head_pan].type, JointModel::kRevolute);
  EXPECT_EQ(model_.joints[head_pan].lower, -1.3963);
  EXPECT_EQ(model_.joints[head_pan].upper, 1.3963);
  const int head_nod = model_.FindJoint("head_nod");
  ASSERT_GE(head_nod, 0);
  EXPECT_EQ(model_.joints[head_nod].type, JointModel::kFixed);
}

TEST_F(BaxterUrdfTest, ArmChainsHaveTheFactsSheetJoints) {
  for (const auto& [side, chain] :
       {std::pair<std::string, const ik::ChainDescription&>{"left", left_}, {"right", right_}}) {
    SCOPED_TRACE(side);
    EXPECT_EQ(chain.source, kBaxterUrdf);
    EXPECT_EQ(chain.base_link, "base");
    EXPECT_EQ(chain.tip_link, side + "_hand");
    ASSERT_EQ(chain.joints.size(), 7u);
    for (int i = 0; i < 7; ++i) {
      const ik::JointDescription& joint = chain.joints[i];
      const ExpectedJoint& expected = kArmJoints[i];
      EXPECT_EQ(joint.name, side + "_" + expected.suffix);
      EXPECT_EQ(joint.child_link, side + "_" + expected.child);
      EXPECT_EQ(joint.limits.lower, expected.lower) << joint.name;
      EXPECT_EQ(joint.limits.upper, expected.upper) << joint.name;
      EXPECT_EQ(joint.limits.velocity, expected.velocity) << joint.name;
      EXPECT_EQ(joint.limits.effort, expected.effort) << joint.name;
      EXPECT_EQ(joint.damping, 0.7) << joint.name;
      EXPECT_EQ(joint.friction, 0.0) << joint.name;
      EXPECT_TRUE(joint.axis_J.isApprox(Eigen::Vector3d::UnitZ(), 1e-15)) << joint.name;
    }
  }
}

TEST_F(BaxterUrdfTest, MountIsFoldedIntoS0) {
  const Eigen::Isometry3d X_expected = Translation(0.024645, 0.219645, 0.118588) *
                                       Rotation(kQuarterPi, Eigen::Vector3d::UnitZ()) *
                                       Translation(0.055695, 0.0, 0.011038);
  EXPECT_TRUE(left_.joints[0].X_PJ.isApprox(X_expected, 1e-14)) << left_.joints[0].X_PJ.matrix();
  // Facts sheet 2.1: the s0 origin in base.
  EXPECT_LT(
      (left_.joints[0].X_PJ.translation() - Eigen::Vector3d(0.064027, 0.259027, 0.129626)).norm(),
      1e-6);
  const Eigen::Isometry3d X_right = Translation(0.024645, -0.219645, 0.118588) *
                                    Rotation(-kQuarterPi, Eigen::Vector3d::UnitZ()) *
                                    Translation(0.055695, 0.0, 0.011038);
  EXPECT_TRUE(right_.joints[0].X_PJ.isApprox(X_right, 1e-14));
  // No fixed joint between s0 and s1: X_PJ of s1 is its own URDF origin.
  const Eigen::Isometry3d X_s1 =
      Translation(0.069, 0.0, 0.27035) * Rotation(-kHalfPi, Eigen::Vector3d::UnitX());
  EXPECT_TRUE(left_.joints[1].X_PJ.isApprox(X_s1, 1e-14));
  // The tip left_hand is folded into X_LT.
  EXPECT_TRUE(left_.X_LT.isApprox(Translation(0.0, 0.0, 0.11355), 1e-15));
}

TEST_F(BaxterUrdfTest, ReferenceForwardKinematics) {
  const std::vector<double> zero(7, 0.0);
  const Eigen::Isometry3d X_BT = TipPose(left_, zero);
  EXPECT_LT((X_BT.translation() - Eigen::Vector3d(0.797462, 0.992465, 0.320976)).norm(), 1e-5);
  Eigen::Matrix3d R_expected;
  R_expected << 0.0, -0.707108, 0.707105,  //
      0.0, 0.707105, 0.707108,             //
      -1.0, 0.0, 0.0;
  EXPECT_LT((X_BT.linear() - R_expected).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((TipPose(left_, kNeutral).translation() - Eigen::Vector3d(0.633928, 0.828931, 0.219351))
                .norm(),
            1e-5);
  EXPECT_LT(
      (TipPose(right_, zero).translation() - Eigen::Vector3d(0.797462, -0.992465, 0.320976)).norm(),
      1e-5);
  EXPECT_LT(
      (TipPose(right_, kNeutral).translation() - Eigen::Vector3d(0.633928, -0.828931, 0.219351))
          .norm(),
      1e-5);
  // The gripper frame of the flat URDF is 0.025 further along the hand's z axis.
  const ik::ChainDescription gripper = LoadChainFromUrdf(kBaxterUrdf, "base", "left_gripper");
  EXPECT_LT(
      (TipPose(gripper, kNeutral).translation() - Eigen::Vector3d(0.635883, 0.830885, 0.194505))
          .norm(),
      1e-5);
}

TEST_F(BaxterUrdfTest, RightArmMirrorsLeftArm) {
  // Facts sheet section 3: q_right = (-s0, s1, -e0, e1, -w0, w1, -w2) mirrors the left arm in
  // the x-z plane.
  const Eigen::Matrix3d M = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q_left = RandomConfiguration(left_, &rng);
    std::vector<double> q_right = q_left;
    for (int i : {0, 2, 4, 6}) q_right[i] = -q_left[i];
    const Eigen::Isometry3d X_left = TipPose(left_, q_left);
    const Eigen::Isometry3d X_right = TipPose(right_, q_right);
    EXPECT_LT((X_right.translation() - M * X_left.translation()).norm(), 1e-9);
    EXPECT_LT((X_right.linear() - M * X_left.linear() * M).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST_F(BaxterUrdfTest, FoldedArmMassMatchesTheFactsSheet) {
  double link_sum = 0.0;
  for (double mass : kArmLinkMasses) link_sum += mass;
  // left_gripper_base and left_gripper are 0.1 g placeholders fixed to the hand.
  const double placeholders = 2 * 1e-4;
  for (const ik::ChainDescription* chain : {&left_, &right_}) {
    double folded = 0.0;
    for (const ik::JointDescription& joint : chain->joints) folded += joint.body.mass;
    EXPECT_NEAR(folded, link_sum + placeholders, 1e-12);
    EXPECT_NEAR(folded, 19.7108, 1e-3);
  }
  // s0 moves only upper_shoulder: its body is that link's inertial, unchanged.
  const ik::BodyInertia& s0 = left_.joints[0].body;
  EXPECT_EQ(s0.mass, 5.70044);
  EXPECT_TRUE(s0.p_BoBcm_B.isApprox(Eigen::Vector3d(0.01783, 0.00086, 0.19127), 1e-15));
  Eigen::Matrix3d I_s0;
  I_s0 << 0.04709102262, 0.00012787556, 0.00614870039,  //
      0.00012787556, 0.03766976455, 0.00078086899,      //
      0.00614870039, 0.00078086899, 0.03595988478;
  EXPECT_TRUE(s0.I_Bcm_B.isApprox(I_s0, 1e-14));
  // w2 moves wrist, hand (z 0.11355), gripper_base (z 0.11355) and gripper (z 0.13855).
  const ik::BodyInertia& w2 = left_.joints[6].body;
  const double m_wrist = 0.35093;
  const double m_hand = 0.19125;
  const Eigen::Vector3d first_moment =
      m_wrist * Eigen::Vector3d(0.00198, 0.00125, 0.01855) +
      m_hand * Eigen::Vector3d(0.01093, 0.00042, -0.01532 + 0.11355) +
      1e-4 * Eigen::Vector3d(0.0, 0.0, 0.11355) + 1e-4 * Eigen::Vector3d(0.0, 0.0, 0.13855);
  const double m_w2 = m_wrist + m_hand + 2e-4;
  EXPECT_NEAR(w2.mass, m_w2, 1e-15);
  EXPECT_LT((w2.p_BoBcm_B - first_moment / m_w2).norm(), 1e-12);
  EXPECT_TRUE(w2.I_Bcm_B.isApprox(w2.I_Bcm_B.transpose(), 1e-15));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(w2.I_Bcm_B).eigenvalues().minCoeff(),
            0.0);
}

TEST_F(BaxterUrdfTest, AttachedLinks) {
  std::map<std::string, ik::AttachedLink> attached;
  for (const ik::AttachedLink& link : left_.attached_links) {
    EXPECT_TRUE(attached.emplace(link.name, link).second) << "listed twice: " << link.name;
  }
  for (const char* name : {"base", "torso", "pedestal", "left_arm_mount", "right_arm_mount"}) {
    ASSERT_EQ(attached.count(name), 1u) << name;
    EXPECT_EQ(attached[name].frame, -1) << name;
  }
  EXPECT_TRUE(attached["left_arm_mount"].X_FL.isApprox(
      Translation(0.024645, 0.219645, 0.118588) * Rotation(kQuarterPi, Eigen::Vector3d::UnitZ()),
      1e-14));
  // Links moved by other joints are not attached to the left chain.
  for (const char* name : {"head", "screen", "right_upper_shoulder", "right_hand"}) {
    EXPECT_EQ(attached.count(name), 0u) << name;
  }
  for (int i = 0; i < 7; ++i) {
    const ik::AttachedLink& own = attached.at(left_.joints[i].child_link);
    EXPECT_EQ(own.frame, i);
    EXPECT_TRUE(own.X_FL.isApprox(Eigen::Isometry3d::Identity(), 1e-15));
  }
  EXPECT_EQ(attached["left_hand"].frame, 6);
  EXPECT_TRUE(attached["left_hand"].X_FL.isApprox(Translation(0, 0, 0.11355), 1e-15));
  EXPECT_EQ(attached["left_gripper"].frame, 6);
  EXPECT_TRUE(attached["left_gripper"].X_FL.isApprox(Translation(0, 0, 0.13855), 1e-15));

  // A chain based at the mount: the links above it (through fixed joints) move with the base.
  const ik::ChainDescription from_mount =
      LoadChainFromUrdf(kBaxterUrdf, "left_arm_mount", "left_hand");
  ASSERT_EQ(from_mount.joints.size(), 7u);
  EXPECT_TRUE(from_mount.joints[0].X_PJ.isApprox(Translation(0.055695, 0.0, 0.011038), 1e-15));
  std::map<std::string, ik::AttachedLink> to_mount;
  for (const ik::AttachedLink& link : from_mount.attached_links) to_mount[link.name] = link;
  ASSERT_EQ(to_mount.count("base"), 1u);
  EXPECT_EQ(to_mount["base"].frame, -1);
  EXPECT_TRUE(to_mount["base"].X_FL.isApprox(attached["left_arm_mount"].X_FL.inverse(), 1e-14));
  EXPECT_EQ(to_mount["right_arm_mount"].frame, -1);
}

TEST_F(BaxterUrdfTest, LinkPosesAgreeWithTheChain) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 25; ++trial) {
    for (const ik::ChainDescription* chain : {&left_, &right_}) {
      const std::vector<double> q = trial == 0 ? kNeutral : RandomConfiguration(*chain, &rng);
      const std::vector<Eigen::Isometry3d> X_BJ = FramePoses(*chain, q);
      const std::vector<Eigen::Isometry3d> X_BL = ComputeLinkPoses(model_, ByName(*chain, q));
      ASSERT_EQ(X_BL.size(), model_.links.size());
      for (std::size_t i = 0; i < chain->joints.size(); ++i) {
        const int link = model_.FindLink(chain->joints[i].child_link);
        EXPECT_TRUE(X_BL[link].isApprox(X_BJ[i], 1e-12)) << chain->joints[i].child_link;
      }
      EXPECT_TRUE(
          X_BL[model_.FindLink(chain->tip_link)].isApprox(X_BJ.back() * chain->X_LT, 1e-12));
      for (const ik::AttachedLink& attached : chain->attached_links) {
        const Eigen::Isometry3d X_BF =
            attached.frame < 0 ? Eigen::Isometry3d::Identity() : X_BJ[attached.frame];
        EXPECT_TRUE(X_BL[model_.FindLink(attached.name)].isApprox(X_BF * attached.X_FL, 1e-12))
            << attached.name;
      }
    }
  }
}

TEST_F(BaxterUrdfTest, OneCapsulePerArmLink) {
  // Facts sheet 6.3: radius and segment length of each link's capsule.
  const std::map<std::string, std::pair<double, double>> kCapsules = {
      {"upper_shoulder", {0.150, 0.215}}, {"lower_shoulder", {0.120, 0.050}},
      {"upper_elbow", {0.120, 0.175}},    {"lower_elbow", {0.115, 0.010}},
      {"upper_forearm", {0.085, 0.240}},  {"lower_forearm", {0.100, 0.100}},
      {"wrist", {0.060, 0.050}}};
  for (const std::string side : {"left", "right"}) {
    for (const auto& [suffix, radius_length] : kCapsules) {
      const LinkModel& link = Link(side + "_" + suffix);
      for (const std::vector<Primitive>* geometry : {&link.collision, &link.visual}) {
        ASSERT_EQ(geometry->size(), 1u) << link.name;
        const Primitive& capsule = geometry->front();
        EXPECT_EQ(capsule.type, Primitive::kCapsule) << link.name;
        EXPECT_EQ(capsule.name, link.name + "_capsule");
        EXPECT_NEAR(capsule.size(0), radius_length.first, 1e-12) << link.name;
        EXPECT_NEAR(capsule.size(1), radius_length.second, 1e-12) << link.name;
      }
    }
    // The hand, gripper and mount have no collision geometry of their own (section 6.3: the
    // wrist capsule covers the flat URDF's hand; the torso covers the mount).
    for (const char* suffix : {"_hand", "_gripper_base", "_gripper", "_arm_mount"}) {
      EXPECT_TRUE(Link(side + suffix).collision.empty()) << side + suffix;
    }
  }
}

TEST_F(BaxterUrdfTest, CapsulesContainTheirJointOrigins) {
  // Section 6.3, last column: each capsule spans from its own joint to the next one, except the
  // wrist capsule, which starts 0.065 above w2 and covers the hand.
  const std::map<std::string, std::vector<std::string>> kContains = {
      {"upper_shoulder", {"s0", "s1"}}, {"lower_shoulder", {"s1", "e0"}},
      {"upper_elbow", {"e0", "e1"}},    {"lower_elbow", {"e1", "w0"}},
      {"upper_forearm", {"w0", "w1"}},  {"lower_forearm", {"w1", "w2"}},
      {"wrist", {"hand", "endpoint"}}};
  const std::vector<Eigen::Isometry3d> X_BL =
      ComputeLinkPoses(model_, std::vector<double>(model_.joints.size(), 0.0));
  for (const std::string side : {"left", "right"}) {
    for (const auto& [suffix, joints] : kContains) {
      const LinkModel& link = Link(side + "_" + suffix);
      ASSERT_EQ(link.collision.size(), 1u);
      const int link_index = model_.FindLink(link.name);
      for (const std::string& joint_suffix : joints) {
        const int joint = model_.FindJoint(side + "_" + joint_suffix);
        ASSERT_GE(joint, 0);
        // The joint's origin is its child link's frame origin; express it in `link`.
        const Eigen::Vector3d p_B = X_BL[model_.joints[joint].child_link_index].translation();
        const Eigen::Vector3d p_L = X_BL[link_index].inverse() * p_B;
        EXPECT_TRUE(Contains(link.collision[0], p_L)) << link.name << " / " << joint_suffix;
      }
    }
    const Eigen::Vector3d w2_origin = Eigen::Vector3d::Zero();
    EXPECT_FALSE(Contains(Link(side + "_wrist").collision[0], w2_origin));
  }
}

TEST_F(BaxterUrdfTest, CollisionGeometryCoversTheArmSkeleton) {
  // At any configuration, every point of the polyline mount -> s0 -> s1 -> ... -> w2 -> hand
  // lies inside some collision primitive of the robot.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    for (const ik::ChainDescription* chain : {&left_, &right_}) {
      const std::vector<double> q = trial == 0   ? std::vector<double>(7, 0.0)
                                    : trial == 1 ? kNeutral
                                                 : RandomConfiguration(*chain, &rng);
      const std::vector<Eigen::Isometry3d> X_BL = ComputeLinkPoses(model_, ByName(*chain, q));
      const std::vector<Eigen::Isometry3d> X_BJ = FramePoses(*chain, q);
      const std::string side = chain->tip_link.substr(0, chain->tip_link.find('_'));
      std::vector<Eigen::Vector3d> polyline = {
          X_BL[model_.FindLink(side + "_arm_mount")].translation()};
      for (const Eigen::Isometry3d& X : X_BJ) polyline.push_back(X.translation());
      polyline.push_back((X_BJ.back() * chain->X_LT).translation());
      for (std::size_t k = 0; k + 1 < polyline.size(); ++k) {
        for (int s = 0; s <= 20; ++s) {
          const Eigen::Vector3d p_B = polyline[k] + (s / 20.0) * (polyline[k + 1] - polyline[k]);
          bool covered = false;
          for (std::size_t l = 0; l < model_.links.size() && !covered; ++l) {
            for (const Primitive& primitive : model_.links[l].collision) {
              if (Contains(primitive, X_BL[l].inverse() * p_B)) covered = true;
            }
          }
          EXPECT_TRUE(covered) << chain->tip_link << " trial " << trial << " segment " << k
                               << " point " << p_B.transpose();
        }
      }
    }
  }
}

TEST_F(BaxterUrdfTest, BodyPrimitives) {
  const LinkModel& torso = Link("torso");
  EXPECT_EQ(torso.collision.size(), 5u);
  const LinkModel& pedestal = Link("pedestal");
  EXPECT_EQ(pedestal.collision.size(), 2u);
  for (const LinkModel* link : {&torso, &pedestal}) {
    for (const Primitive& box : link->collision) EXPECT_EQ(box.type, Primitive::kBox);
  }
  // Section 6.4: the shoulder band spans x -0.220 ... 0.200, y +-0.340, z 0.053 ... 0.215.
  const Primitive* band = nullptr;
  for (const Primitive& box : torso.collision) {
    if (box.name == "torso_shoulder_band") band = &box;
  }
  ASSERT_NE(band, nullptr);
  EXPECT_LT((band->X_LG.translation() - Eigen::Vector3d(-0.01, 0.0, 0.134)).norm(), 1e-12);
  EXPECT_LT((band->size - Eigen::Vector3d(0.42, 0.68, 0.162)).norm(), 1e-12);
  // The head sphere stays at (0.06, 0, 0.7225) in base whatever head_pan does.
  const LinkModel& head = Link("head");
  ASSERT_EQ(head.collision.size(), 1u);
  EXPECT_EQ(head.collision[0].type, Primitive::kSphere);
  EXPECT_EQ(head.collision[0].size(0), 0.2);
  for (double pan : {-1.3963, 0.0, 0.7, 1.3963}) {
    const std::vector<Eigen::Isometry3d> X_BL =
        ComputeLinkPoses(model_, std::map<std::string, double>{{"head_pan", pan}});
    const Eigen::Vector3d centre =
        X_BL[model_.FindLink("head")] * head.collision[0].X_LG.translation();
    EXPECT_LT((centre - Eigen::Vector3d(0.06, 0.0, 0.7225)).norm(), 1e-12) << pan;
  }
}

TEST_F(BaxterUrdfTest, EveryVisualHasAMaterialColour) {
  const Eigen::Vector4d loader_default = Primitive().rgba;
  int visuals = 0;
  for (const LinkModel& link : model_.links) {
    for (const Primitive& visual : link.visual) {
      ++visuals;
      EXPECT_FALSE(visual.rgba.isApprox(loader_default)) << link.name << " / " << visual.name;
      EXPECT_EQ(visual.rgba(3), 1.0) << link.name << " / " << visual.name;
    }
  }
  EXPECT_GT(visuals, 20);
}

}  // namespace
}  // namespace reflex::world
