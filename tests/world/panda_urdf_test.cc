// Checks Reflex's Panda URDF (assets/panda/panda.urdf), loaded through reflex::world, against
// the numbers it was written from: the project's Panda facts sheet (Franka's franka_description
// joint origins and limits, the MuJoCo Menagerie inertials from Gaz et al., RA-L 2019), copied
// here as data. Its reference values (flange position, flange z axis and m at q = 0 and at the
// ready pose) are the facts sheet's section 4, computed there from the joint table alone; they
// are matched to 1e-6. The capsules (Reflex's own fit, assets/panda/README.md) are checked to run
// along the segments between the joint origins, to join up, and to cover the arm's skeleton.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "ik/chain_description.h"
#include "ik/kinematic_chain.h"
#include "ik/manipulability.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::world {
namespace {

const std::string kPandaUrdf = std::string(REFLEX_ASSET_DIR) + "/panda/panda.urdf";
constexpr double kPi = 3.14159265358979323846;

struct ExpectedJoint {
  const char* name;
  const char* parent;
  const char* child;
  double xyz[3];
  double roll;  // pitch and yaw are 0 on every Panda joint
  double lower, upper, velocity, effort;
};

// Facts sheet, section 1.
const ExpectedJoint kJoints[7] = {
    {"panda_joint1", "panda_link0", "panda_link1", {0, 0, 0.333}, 0, -2.8973, 2.8973, 2.1750, 87},
    {"panda_joint2",
     "panda_link1",
     "panda_link2",
     {0, 0, 0},
     -kPi / 2,
     -1.7628,
     1.7628,
     2.1750,
     87},
    {"panda_joint3",
     "panda_link2",
     "panda_link3",
     {0, -0.316, 0},
     kPi / 2,
     -2.8973,
     2.8973,
     2.1750,
     87},
    {"panda_joint4",
     "panda_link3",
     "panda_link4",
     {0.0825, 0, 0},
     kPi / 2,
     -3.0718,
     -0.0698,
     2.1750,
     87},
    {"panda_joint5",
     "panda_link4",
     "panda_link5",
     {-0.0825, 0.384, 0},
     -kPi / 2,
     -2.8973,
     2.8973,
     2.6100,
     12},
    {"panda_joint6", "panda_link5", "panda_link6", {0, 0, 0}, kPi / 2, -0.0175, 3.7525, 2.6100, 12},
    {"panda_joint7",
     "panda_link6",
     "panda_link7",
     {0.088, 0, 0},
     kPi / 2,
     -2.8973,
     2.8973,
     2.6100,
     12},
};

struct ExpectedInertial {
  const char* link;
  double mass;
  double com[3];
  double ixx, iyy, izz, ixy, ixz, iyz;
};

// Facts sheet, section 2.
const ExpectedInertial kInertials[8] = {
    {"panda_link0",
     0.629769,
     {-0.041018, -0.00014, 0.049974},
     0.00315,
     0.00388,
     0.004285,
     8.2904e-7,
     0.00015,
     8.2299e-6},
    {"panda_link1",
     4.970684,
     {0.003875, 0.002081, -0.04762},
     0.70337,
     0.70661,
     0.0091170,
     -0.000139,
     0.006772,
     0.019169},
    {"panda_link2",
     0.646926,
     {-0.003141, -0.02872, 0.003495},
     0.007962,
     0.02811,
     0.025995,
     -0.003925,
     0.010254,
     0.000704},
    {"panda_link3",
     3.228604,
     {0.027518, 0.039252, -0.066502},
     0.037242,
     0.036155,
     0.01083,
     -0.004761,
     -0.011396,
     -0.012805},
    {"panda_link4",
     3.587895,
     {-0.05317, 0.104419, 0.027454},
     0.025853,
     0.019552,
     0.028323,
     0.007796,
     -0.001332,
     0.008641},
    {"panda_link5",
     1.225946,
     {-0.011953, 0.041065, -0.038437},
     0.035549,
     0.029474,
     0.008627,
     -0.002117,
     -0.004037,
     0.000229},
    {"panda_link6",
     1.666555,
     {0.060149, -0.014117, -0.010517},
     0.001964,
     0.004354,
     0.005433,
     0.000109,
     -0.001158,
     0.000341},
    {"panda_link7",
     0.735522,
     {0.010517, -0.004252, 0.061597},
     0.012516,
     0.010027,
     0.004815,
     -0.000428,
     -0.001196,
     -0.000741},
};

// Facts sheet, section 4 (computed there with plain homogeneous transforms).
struct ReferencePose {
  const char* what;
  std::array<double, 7> q;
  Eigen::Vector3d flange;
  Eigen::Vector3d z_axis;
  double m;
};

std::vector<ReferencePose> ReferencePoses() {
  return {{"q = 0", {0, 0, 0, 0, 0, 0, 0}, {0.088, 0, 0.926}, {0, 0, -1}, 0.0},
          {"ready",
           {0, -kPi / 4, 0, -3 * kPi / 4, 0, kPi / 2, kPi / 4},
           {0.306891, 0, 0.590282},
           {0, 0, -1},
           0.080152}};
}

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t =
      ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

class PandaUrdfTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadRobotModel(kPandaUrdf);
    chain_ = LoadChainFromUrdf(kPandaUrdf, "panda_link0", "panda_link8");
  }

  const LinkModel& Link(const std::string& name) const {
    const int index = model_.FindLink(name);
    EXPECT_GE(index, 0) << name;
    return model_.links.at(index < 0 ? 0 : index);
  }

  // The capsule of an arm link (exactly one each), its segment's ends in the link frame.
  void CapsuleOf(const std::string& link, Eigen::Vector3d* a_L, Eigen::Vector3d* b_L,
                 double* radius) const {
    const LinkModel& l = Link(link);
    ASSERT_EQ(l.collision.size(), 1u) << link;
    const Primitive& c = l.collision[0];
    ASSERT_EQ(c.type, Primitive::kCapsule) << link;
    *a_L = c.X_LG * Eigen::Vector3d(0, 0, -0.5 * c.size(1));
    *b_L = c.X_LG * Eigen::Vector3d(0, 0, 0.5 * c.size(1));
    *radius = c.size(0);
  }

  RobotModel model_;
  ik::ChainDescription chain_;
};

TEST_F(PandaUrdfTest, WholeRobotLoads) {
  EXPECT_EQ(model_.name, "panda");
  ASSERT_EQ(model_.links.size(), 9u);
  ASSERT_EQ(model_.joints.size(), 8u);
  EXPECT_EQ(model_.links[0].name, "panda_link0");
  const int flange = model_.FindJoint("panda_joint8");
  ASSERT_GE(flange, 0);
  EXPECT_EQ(model_.joints[flange].type, JointModel::kFixed);
  EXPECT_TRUE(model_.joints[flange].X_PC.isApprox(
      Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.107)), 1e-15));
  EXPECT_TRUE(Link("panda_link8").collision.empty());  // No hand is modelled.
}

TEST_F(PandaUrdfTest, JointsMatchTheFactsSheet) {
  ASSERT_EQ(chain_.joints.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    const ExpectedJoint& e = kJoints[i];
    SCOPED_TRACE(e.name);
    const int j = model_.FindJoint(e.name);
    ASSERT_GE(j, 0);
    const JointModel& joint = model_.joints[j];
    EXPECT_EQ(joint.type, JointModel::kRevolute);
    EXPECT_EQ(joint.parent_link, e.parent);
    EXPECT_EQ(joint.child_link, e.child);
    EXPECT_EQ(joint.axis_C, Eigen::Vector3d::UnitZ());
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(e.xyz[0], e.xyz[1], e.xyz[2]);
    X.linear() = Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_LT((joint.X_PC.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(joint.lower, e.lower);
    EXPECT_EQ(joint.upper, e.upper);
    EXPECT_EQ(joint.velocity, e.velocity);
    EXPECT_EQ(joint.effort, e.effort);
    EXPECT_EQ(chain_.joints[i].name, e.name);
    EXPECT_EQ(chain_.joints[i].limits.lower, e.lower);
    EXPECT_EQ(chain_.joints[i].limits.upper, e.upper);
  }
  // The flange is folded into the tip transform.
  EXPECT_TRUE(chain_.X_LT.isApprox(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.107)), 1e-15));
}

TEST_F(PandaUrdfTest, InertialsMatchTheFactsSheet) {
  double chain_mass = 0.0;
  for (const ExpectedInertial& e : kInertials) {
    SCOPED_TRACE(e.link);
    const LinkModel& l = Link(e.link);
    EXPECT_EQ(l.mass, e.mass);
    EXPECT_LT((l.p_LoLcm_L - Eigen::Vector3d(e.com[0], e.com[1], e.com[2])).norm(), 1e-15);
    Eigen::Matrix3d I;
    I << e.ixx, e.ixy, e.ixz, e.ixy, e.iyy, e.iyz, e.ixz, e.iyz, e.izz;
    EXPECT_LT((l.I_Lcm_L - I).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues().minCoeff(), 0.0);
    if (std::string(e.link) != "panda_link0") chain_mass += e.mass;
  }
  double folded = 0.0;
  for (const ik::JointDescription& j : chain_.joints) folded += j.body.mass;
  EXPECT_NEAR(folded, chain_mass, 1e-12);
  EXPECT_NEAR(chain_.joints.back().body.mass, 0.735522, 1e-15);  // link8 carries no mass
}

TEST_F(PandaUrdfTest, ReferenceValuesOfTheFactsSheet) {
  const ik::KinematicChain chain(chain_);
  ik::KinematicsData data = chain.MakeData();
  ik::Jacobian J;
  for (const ReferencePose& r : ReferencePoses()) {
    SCOPED_TRACE(r.what);
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(r.q.data(), 7);
    chain.ForwardKinematics(q, &data);
    chain.TipJacobian(data, &J);
    EXPECT_LT((data.X_BT.translation() - r.flange).cwiseAbs().maxCoeff(), 1e-6)
        << data.X_BT.translation().transpose();
    EXPECT_LT((data.X_BT.linear().col(2) - r.z_axis).cwiseAbs().maxCoeff(), 1e-6)
        << data.X_BT.linear().col(2).transpose();
    const double m = ik::ManipulabilityFromJacobian(J, ik::ManipulabilityRows::kAll);
    std::printf("%s: flange (%.9f, %.9f, %.9f), z (%.9f, %.9f, %.9f), m %.9f\n", r.what,
                data.X_BT.translation().x(), data.X_BT.translation().y(),
                data.X_BT.translation().z(), data.X_BT.linear()(0, 2), data.X_BT.linear()(1, 2),
                data.X_BT.linear()(2, 2), m);
    EXPECT_NEAR(m, r.m, 1e-6);
  }
}

TEST_F(PandaUrdfTest, OneCapsulePerArmLinkWithTheChosenRadii) {
  for (int i = 1; i <= 7; ++i) {
    const std::string link = "panda_link" + std::to_string(i);
    SCOPED_TRACE(link);
    Eigen::Vector3d a, b;
    double r = 0.0;
    CapsuleOf(link, &a, &b, &r);
    EXPECT_EQ(r, i <= 4 ? 0.06 : 0.05);
    ASSERT_EQ(Link(link).visual.size(), 1u);  // Drawn as it collides.
    EXPECT_EQ(Link(link).visual[0].type, Primitive::kCapsule);
    EXPECT_TRUE(Link(link).visual[0].X_LG.isApprox(Link(link).collision[0].X_LG, 1e-15));
    EXPECT_EQ(Link(link).visual[0].size, Link(link).collision[0].size);
  }
  // The base: a flat-bottomed cylinder standing on z = 0 of panda_link0.
  const LinkModel& base = Link("panda_link0");
  ASSERT_EQ(base.collision.size(), 1u);
  EXPECT_EQ(base.collision[0].type, Primitive::kCylinder);
  EXPECT_NEAR(base.collision[0].X_LG.translation().z() - 0.5 * base.collision[0].size(1), 0.0,
              1e-15);
}

// Each capsule runs between joint origins (or the corner of an offset): at random
// configurations the capsules' ends meet the joint origins and each other, so the segments
// between the joint origins (the 0.333, 0.316, 0.0825, 0.0825, 0.384, 0.088 and 0.107 m of the
// joint table) are the capsules' axes.
TEST_F(PandaUrdfTest, CapsulesRunAlongTheSegmentsBetweenTheJointOrigins) {
  std::mt19937 rng(7);
  const int j1 = model_.FindLink("panda_link1");
  ASSERT_GE(j1, 0);
  for (int trial = 0; trial < 100; ++trial) {
    std::map<std::string, double> q;
    for (const ik::JointDescription& j : chain_.joints) {
      q[j.name] = std::uniform_real_distribution<double>(j.limits.lower, j.limits.upper)(rng);
    }
    const std::vector<Eigen::Isometry3d> X = ComputeLinkPoses(model_, q);
    auto pose = [&](int i) { return X[model_.FindLink("panda_link" + std::to_string(i))]; };
    std::vector<Eigen::Vector3d> a(8), b(8);
    for (int i = 1; i <= 7; ++i) {
      double r = 0.0;
      CapsuleOf("panda_link" + std::to_string(i), &a[i], &b[i], &r);
      a[i] = pose(i) * a[i];
      b[i] = pose(i) * b[i];
    }
    const double tol = 1e-12;
    // The base cylinder's top, at 0.2 m, is where link1's capsule starts; link1 ends at the
    // shoulder (joints 1 and 2), where link2's begins.
    EXPECT_NEAR((a[1] - Eigen::Vector3d(0, 0, 0.2)).norm(), 0.0, tol);
    EXPECT_NEAR((b[1] - pose(2).translation()).norm(), 0.0, tol);
    EXPECT_NEAR((a[2] - pose(2).translation()).norm(), 0.0, tol);
    EXPECT_NEAR((b[2] - pose(3).translation()).norm(), 0.0, tol);  // upper arm, 0.316 m
    EXPECT_NEAR((a[3] - pose(3).translation()).norm(), 0.0, tol);
    EXPECT_NEAR((b[3] - pose(4).translation()).norm(), 0.0, tol);  // elbow offset 0.0825 m
    EXPECT_NEAR((a[4] - pose(4).translation()).norm(), 0.0, tol);
    EXPECT_NEAR((b[4] - a[5]).norm(), 0.0, tol);  // the corner where the forearm starts
    EXPECT_NEAR((b[5] - pose(5).translation()).norm(), 0.0, tol);  // forearm 0.384 m, to j5/j6
    EXPECT_NEAR((a[6] - pose(6).translation()).norm(), 0.0, tol);
    EXPECT_NEAR((b[6] - pose(7).translation()).norm(), 0.0, tol);  // 0.088 m to joint 7
    EXPECT_NEAR((a[7] - pose(7).translation()).norm(), 0.0, tol);
    EXPECT_NEAR((b[7] - pose(8).translation()).norm(), 0.0, tol);  // 0.107 m to the flange
    // The skeleton, the joint origins joined along the links (with the elbow's corner, where
    // the 0.0825 m offset meets the forearm), lies inside the union of the capsules and the base
    // cylinder, by at least the smaller radius.
    const std::vector<Eigen::Vector3d> skeleton = {Eigen::Vector3d::Zero(),
                                                   pose(1).translation(),
                                                   pose(3).translation(),
                                                   pose(4).translation(),
                                                   a[5],
                                                   pose(5).translation(),
                                                   pose(7).translation(),
                                                   pose(8).translation()};
    double worst = -1e9;
    for (std::size_t k = 0; k + 1 < skeleton.size(); ++k) {
      for (int s = 0; s <= 20; ++s) {
        const Eigen::Vector3d p = skeleton[k] + (s / 20.0) * (skeleton[k + 1] - skeleton[k]);
        double inside = 1e9;  // signed distance to the nearest surface (negative: inside)
        for (int i = 1; i <= 7; ++i) {
          inside = std::min(inside, SegmentDistance(p, a[i], b[i]) - (i <= 4 ? 0.06 : 0.05));
        }
        if (p.z() >= 0.0 && p.z() <= 0.2 + 1e-12) {
          inside = std::min(inside, std::hypot(p.x(), p.y()) - 0.06);
        }
        worst = std::max(worst, inside);
      }
    }
    EXPECT_LT(worst, -0.05 + 1e-9) << trial;
  }
}

}  // namespace
}  // namespace reflex::world
