// Reflex's forward kinematics and Jacobians against Orocos KDL reading the same URDF through
// kdl_parser: an independent implementation of both the parsing and the kinematics, on the three
// robots (Baxter, the Panda and the UR5e).

#include <cstdio>
#include <ostream>
#include <string>

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "ik/kinematic_chain.h"
#include "tests/ik/baxter.h"
#include "tests/ik/panda.h"
#include "tests/ik/test_chains.h"

namespace reflex::ik {
namespace {

struct TipCase {
  std::string urdf;
  const char* base;
  const char* tip;
};

// Names the test instances by their chain (gtest would print the struct's bytes).
void PrintTo(const TipCase& tc, std::ostream* os) { *os << tc.base << "->" << tc.tip; }

class KdlCrossCheckTest : public ::testing::TestWithParam<TipCase> {};

TEST_P(KdlCrossCheckTest, ForwardKinematicsAndJacobianAgreeAt250RandomConfigurations) {
  const TipCase tc = GetParam();
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(tc.urdf, tree));
  KDL::Chain kdl_chain;
  ASSERT_TRUE(tree.getChain(tc.base, tc.tip, kdl_chain));
  const KinematicChain chain(world::LoadChainFromUrdf(tc.urdf, tc.base, tc.tip));
  ASSERT_EQ(static_cast<int>(kdl_chain.getNrOfJoints()), chain.num_joints());

  KDL::ChainFkSolverPos_recursive fk(kdl_chain);
  KDL::ChainJntToJacSolver jac(kdl_chain);
  KinematicsData data = chain.MakeData();
  Jacobian J;
  std::mt19937_64 rng(2024);
  const int n = chain.num_joints();
  double worst_p = 0, worst_R = 0, worst_J = 0;
  for (int trial = 0; trial < 250; ++trial) {
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) {
      q[i] = testing::Uniform(&rng, chain.lower_limits()[i], chain.upper_limits()[i]);
    }
    KDL::JntArray q_kdl(n);
    for (int i = 0; i < n; ++i) q_kdl(i) = q[i];
    KDL::Frame frame;
    ASSERT_GE(fk.JntToCart(q_kdl, frame), 0);
    KDL::Jacobian J_kdl(n);
    ASSERT_GE(jac.JntToJac(q_kdl, J_kdl), 0);

    chain.ForwardKinematics(q, &data);
    chain.TipJacobian(data, &J);
    for (int r = 0; r < 3; ++r) {
      worst_p = std::max(worst_p, std::abs(frame.p(r) - data.X_BT.translation()[r]));
      for (int c = 0; c < 3; ++c) {
        worst_R = std::max(worst_R, std::abs(frame.M(r, c) - data.X_BT.linear()(r, c)));
      }
    }
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < n; ++c) worst_J = std::max(worst_J, std::abs(J_kdl(r, c) - J(r, c)));
    }
  }
  std::printf("%s -> %s: worst |Δp| %.2g m, |ΔR| %.2g, |ΔJ| %.2g over 250 configurations\n",
              tc.base, tc.tip, worst_p, worst_R, worst_J);
  EXPECT_LT(worst_p, 1e-10);
  EXPECT_LT(worst_R, 1e-10);
  EXPECT_LT(worst_J, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(
    Baxter, KdlCrossCheckTest,
    ::testing::Values(TipCase{testing::BaxterUrdfPath(), "base", "left_hand"},
                      TipCase{testing::BaxterUrdfPath(), "base", "right_hand"},
                      TipCase{testing::BaxterUrdfPath(), "base", "left_gripper"},
                      TipCase{testing::BaxterUrdfPath(), "torso", "left_wrist"}));

// The second robot: the Panda's base to its flange, and to its last moving link.
INSTANTIATE_TEST_SUITE_P(
    Panda, KdlCrossCheckTest,
    ::testing::Values(TipCase{testing::PandaUrdfPath(), "panda_link0", "panda_link8"},
                      TipCase{testing::PandaUrdfPath(), "panda_link0", "panda_link7"}));

// The third robot, 6 joints: the UR5e's base to its flange, and to its last moving link.
INSTANTIATE_TEST_SUITE_P(
    Ur5e, KdlCrossCheckTest,
    ::testing::Values(
        TipCase{std::string(REFLEX_ASSET_DIR) + "/ur5e/ur5e.urdf", "base_link", "flange"},
        TipCase{std::string(REFLEX_ASSET_DIR) + "/ur5e/ur5e.urdf", "base_link", "wrist_3_link"}));

}  // namespace
}  // namespace reflex::ik
