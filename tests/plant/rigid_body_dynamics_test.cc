// RigidBodyDynamics against Orocos KDL (ChainIdSolver_RNE and ChainDynParam), an independent
// implementation: for Baxter, KDL reads the URDF itself through kdl_parser (an independent
// parse too); for random chains with arbitrary axes, the KDL chain is built from the same
// ChainDescription. Plus Baxter's gravity torques from the facts sheet and energy identities.

#include "engine/plant/rigid_body_dynamics.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "ik/errors.h"
#include "tests/plant/plant_test_util.h"

namespace reflex::engine::plant {
namespace {

using testing::RelativeDifference;
using testing::Uniform;

// Agreement threshold: both sides are O(n) sums of products of O(1)…O(10) terms, so rounding
// differences are ~1e-14 relative; 1e-9 leaves room for kdl_parser's own float parsing of the
// URDF (the inputs agree to the last digit) while catching any modelling error.
constexpr double kRelTol = 1e-9;

KDL::Chain ToKdl(const ik::ChainDescription& d) {
  KDL::Chain chain;
  for (const ik::JointDescription& j : d.joints) {
    const Eigen::Matrix3d R = j.X_PJ.linear();
    const Eigen::Vector3d p = j.X_PJ.translation();
    KDL::Frame f(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                               R(2, 1), R(2, 2)),
                 KDL::Vector(p.x(), p.y(), p.z()));
    chain.addSegment(KDL::Segment(j.name + "_fixed", KDL::Joint(KDL::Joint::Fixed), f));
    const Eigen::Vector3d& a = j.axis_J;
    const Eigen::Matrix3d& I = j.body.I_Bcm_B;
    const Eigen::Vector3d& c = j.body.p_BoBcm_B;
    KDL::RigidBodyInertia inertia(
        j.body.mass, KDL::Vector(c.x(), c.y(), c.z()),
        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    chain.addSegment(KDL::Segment(j.name,
                                  KDL::Joint(j.name, KDL::Vector::Zero(),
                                             KDL::Vector(a.x(), a.y(), a.z()), KDL::Joint::RotAxis),
                                  KDL::Frame::Identity(), inertia));
  }
  return chain;
}

KDL::JntArray ToKdl(const Eigen::VectorXd& v) {
  KDL::JntArray a(v.size());
  for (int i = 0; i < v.size(); ++i) a(i) = v[i];
  return a;
}

Eigen::VectorXd FromKdl(const KDL::JntArray& a) {
  Eigen::VectorXd v(a.rows());
  for (unsigned i = 0; i < a.rows(); ++i) v[i] = a(i);
  return v;
}

struct Worst {
  double id = 0, mass = 0, gravity = 0, coriolis = 0;
};

// Compares ID, M, g and C q̇ with KDL at `trials` random states.
Worst CompareWithKdl(const KDL::Chain& kdl_chain, const plant::RigidBodyDynamics& dyn, int trials,
                     std::uint64_t seed, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper) {
  const int n = dyn.num_joints();
  EXPECT_EQ(static_cast<int>(kdl_chain.getNrOfJoints()), n);
  const KDL::Vector gravity(0, 0, -9.81);
  KDL::ChainIdSolver_RNE rne(kdl_chain, gravity);
  KDL::ChainDynParam param(kdl_chain, gravity);
  std::mt19937_64 rng(seed);
  Worst worst;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::VectorXd q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      q[i] = Uniform(&rng, lower[i], upper[i]);
      qd[i] = Uniform(&rng, -2.0, 2.0);
      qdd[i] = Uniform(&rng, -5.0, 5.0);
    }
    KDL::JntArray tau_kdl(n), g_kdl(n), c_kdl(n);
    KDL::Wrenches f_ext(kdl_chain.getNrOfSegments(), KDL::Wrench::Zero());
    EXPECT_GE(rne.CartToJnt(ToKdl(q), ToKdl(qd), ToKdl(qdd), f_ext, tau_kdl), 0);
    KDL::JntSpaceInertiaMatrix M_kdl(n);
    EXPECT_GE(param.JntToMass(ToKdl(q), M_kdl), 0);
    EXPECT_GE(param.JntToGravity(ToKdl(q), g_kdl), 0);
    EXPECT_GE(param.JntToCoriolis(ToKdl(q), ToKdl(qd), c_kdl), 0);

    ik::JointVector tau, g, b;
    ik::JointMatrix M;
    dyn.InverseDynamics(q, qd, qdd, &tau);
    dyn.MassMatrix(q, &M);
    dyn.GravityTorques(q, &g);
    dyn.Bias(q, qd, &b);
    worst.id = std::max(worst.id, RelativeDifference(tau, FromKdl(tau_kdl)));
    worst.mass = std::max(worst.mass, RelativeDifference(M, Eigen::MatrixXd(M_kdl.data)));
    worst.gravity = std::max(worst.gravity, RelativeDifference(g, FromKdl(g_kdl)));
    worst.coriolis =
        std::max(worst.coriolis, RelativeDifference(ik::JointVector(b - g), FromKdl(c_kdl)));
  }
  return worst;
}

TEST(RigidBodyDynamicsTest, BaxterLeftArmAgreesWithKdlAt250RandomStates) {
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(testing::BaxterUrdfPath(), tree));
  KDL::Chain kdl_chain;
  // The loader folds every link rigidly attached to the wrist into the last body, including
  // the placeholder gripper links beyond left_hand; KDL's chain to left_gripper carries them as
  // fixed segments, so both model the same masses.
  ASSERT_TRUE(tree.getChain("base", "left_gripper", kdl_chain));
  const ik::ChainDescription chain = testing::BaxterLeftArm();
  const plant::RigidBodyDynamics dyn(chain);
  Eigen::VectorXd lower(7), upper(7);
  for (int i = 0; i < 7; ++i) {
    lower[i] = chain.joints[i].limits.lower;
    upper[i] = chain.joints[i].limits.upper;
  }
  const Worst w = CompareWithKdl(kdl_chain, dyn, 250, 7, lower, upper);
  EXPECT_LT(w.id, kRelTol);
  EXPECT_LT(w.mass, kRelTol);
  EXPECT_LT(w.gravity, kRelTol);
  EXPECT_LT(w.coriolis, kRelTol);
}

// The second robot: the Panda (assets/panda/panda.urdf) from panda_link0 to its flange
// panda_link8, which carries no mass, so KDL's chain to the flange holds the same bodies.
TEST(RigidBodyDynamicsTest, PandaAgreesWithKdlAt250RandomStates) {
  const std::string urdf = std::string(REFLEX_ASSET_DIR) + "/panda/panda.urdf";
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(urdf, tree));
  KDL::Chain kdl_chain;
  ASSERT_TRUE(tree.getChain("panda_link0", "panda_link8", kdl_chain));
  const ik::ChainDescription chain = world::LoadChainFromUrdf(urdf, "panda_link0", "panda_link8");
  const plant::RigidBodyDynamics dyn(chain);
  Eigen::VectorXd lower(7), upper(7);
  for (int i = 0; i < 7; ++i) {
    lower[i] = chain.joints[i].limits.lower;
    upper[i] = chain.joints[i].limits.upper;
  }
  const Worst w = CompareWithKdl(kdl_chain, dyn, 250, 7, lower, upper);
  std::printf("Panda vs KDL, worst relative difference: ID %.2g, M %.2g, g %.2g, C q̇ %.2g\n", w.id,
              w.mass, w.gravity, w.coriolis);
  EXPECT_LT(w.id, kRelTol);
  EXPECT_LT(w.mass, kRelTol);
  EXPECT_LT(w.gravity, kRelTol);
  EXPECT_LT(w.coriolis, kRelTol);
  // The mass matrix at the ready pose is positive definite (the rigid plant needs it).
  Eigen::VectorXd ready(7);
  ready << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  ik::JointMatrix M;
  dyn.MassMatrix(ready, &M);
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(Eigen::MatrixXd(M)).info(), Eigen::Success);
}

TEST(RigidBodyDynamicsTest, RandomChainsWithArbitraryAxesAgreeWithKdlAt400RandomStates) {
  for (int n : {1, 3, 7, 12}) {
    SCOPED_TRACE(n);
    const ik::ChainDescription chain = testing::RandomChain(n, 100 + n);
    const plant::RigidBodyDynamics dyn(chain);
    const Worst w = CompareWithKdl(ToKdl(chain), dyn, 100, n, Eigen::VectorXd::Constant(n, -M_PI),
                                   Eigen::VectorXd::Constant(n, M_PI));
    EXPECT_LT(w.id, kRelTol);
    EXPECT_LT(w.mass, kRelTol);
    EXPECT_LT(w.gravity, kRelTol);
    if (n > 1) {
      EXPECT_LT(w.coriolis, kRelTol);  // n = 1 about a fixed axis: C q̇ ≡ 0.
    }
  }
}

// The facts sheet (KDL ChainDynParam on the URDF chain base → left_hand, g = −9.81 ẑ), to the
// 4 decimals given (±5e-5, half a unit of the last decimal). Our g has KDL's sign: the torque
// that holds the arm (the g of M q̈ + C q̇ + g = τ). KDL's chain omits the 2 × 1e-4 kg
// placeholder links beyond the tip, so they are taken out of our model too (see the helper).
TEST(RigidBodyDynamicsTest, BaxterGravityTorquesMatchTheFactsSheet) {
  const plant::RigidBodyDynamics dyn(testing::BaxterLeftArmWithoutLinksBeyondTip());
  Eigen::VectorXd g0_ref(7), gn_ref(7);
  g0_ref << 0, -52.8759, 0.0300, -15.6094, 0.2012, -1.8190, 0.0051;
  gn_ref << 0, -47.5825, 0.0256, -13.5390, 0.1972, -0.0646, 0.0006;
  ik::JointVector g;
  dyn.GravityTorques(Eigen::VectorXd::Zero(7), &g);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(g[i], g0_ref[i], 5e-5) << "joint " << i << " at 0";
  dyn.GravityTorques(testing::BaxterNeutral(), &g);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(g[i], gn_ref[i], 5e-5) << "joint " << i << " neutral";
}

// Internal identities: M from CRBA equals the columns ID(q, 0, e_j) − g(q); M is symmetric
// positive definite; ½ q̇ᵀ M q̇ equals the kinetic energy summed over bodies.
TEST(RigidBodyDynamicsTest, MassMatrixKineticEnergyAndRneaAreConsistent) {
  const ik::ChainDescription chain = testing::RandomChain(7, 5);
  const plant::RigidBodyDynamics dyn(chain);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(7), qd(7);
    for (int i = 0; i < 7; ++i) {
      q[i] = Uniform(&rng, -M_PI, M_PI);
      qd[i] = Uniform(&rng, -2, 2);
    }
    ik::JointMatrix M;
    dyn.MassMatrix(q, &M);
    ik::JointVector g, col;
    dyn.GravityTorques(q, &g);
    for (int j = 0; j < 7; ++j) {
      dyn.InverseDynamics(q, Eigen::VectorXd::Zero(7), Eigen::VectorXd::Unit(7, j), &col);
      EXPECT_LT((ik::JointVector(col - g) - M.col(j)).cwiseAbs().maxCoeff(),
                1e-12 * M.cwiseAbs().maxCoeff());
    }
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-14 * M.cwiseAbs().maxCoeff());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
    const double T = dyn.KineticEnergy(q, qd);
    EXPECT_NEAR(T, 0.5 * qd.dot(M * qd), 1e-12 * T);
  }
}

// Energy identities along the exact dynamics q̈ = M⁻¹(τ − b):
//  (1) dE/dt = q̇ᵀ τ for E = T + V (no friction or damping here);
//  (2) q̇ᵀ Ṁ q̇ = 2 q̇ᵀ (b − g), i.e. q̇ᵀ(Ṁ − 2C)q̇ = 0, the skew-symmetry of Ṁ − 2C along q̇.
// Both derivatives by central differences with step h = 1e-5 s along the second-order Taylor
// path: truncation error O(h²·|d³E/dt³|) ≈ 1e-10·E-scale, rounding ε·|E|/h ≈ 1e-10·|E|, so a
// 1e-6 relative threshold is far above the numerical noise and far below any model error.
TEST(RigidBodyDynamicsTest, EnergyRateEqualsPowerAndMdotMinus2CIsSkewAlongQdot) {
  for (const bool baxter : {true, false}) {
    const ik::ChainDescription chain =
        baxter ? testing::BaxterLeftArm() : testing::RandomChain(6, 9);
    const plant::RigidBodyDynamics dyn(chain);
    const int n = dyn.num_joints();
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd q(n), qd(n), tau(n);
      for (int i = 0; i < n; ++i) {
        q[i] = Uniform(&rng, -1.5, 1.5);
        qd[i] = Uniform(&rng, -2, 2);
        tau[i] = Uniform(&rng, -10, 10);
      }
      ik::JointMatrix M;
      ik::JointVector b, g;
      dyn.MassMatrix(q, &M);
      dyn.Bias(q, qd, &b);
      dyn.GravityTorques(q, &g);
      const Eigen::VectorXd qdd = M.llt().solve(tau - b);
      const double h = 1e-5;
      auto energy = [&](double t) {
        const Eigen::VectorXd qt = q + t * qd + 0.5 * t * t * qdd;
        const Eigen::VectorXd vt = qd + t * qdd;
        return dyn.KineticEnergy(qt, vt) + dyn.PotentialEnergy(qt);
      };
      const double dE = (energy(h) - energy(-h)) / (2 * h);
      const double power = qd.dot(tau);
      const double scale = qd.cwiseAbs().dot(tau.cwiseAbs() + b.cwiseAbs());
      EXPECT_NEAR(dE, power, 1e-6 * scale);

      ik::JointMatrix M_plus, M_minus;
      dyn.MassMatrix(q + h * qd, &M_plus);
      dyn.MassMatrix(q - h * qd, &M_minus);
      const double qMdotq = qd.dot((M_plus - M_minus) * qd) / (2 * h);
      EXPECT_NEAR(qMdotq, 2 * qd.dot(b - g), 1e-6 * scale);
    }
  }
}

TEST(RigidBodyDynamicsTest, RejectsBadModels) {
  ik::ChainDescription chain = testing::RandomChain(3, 1);
  chain.joints[1].body.mass = -1;
  EXPECT_THROW(plant::RigidBodyDynamics{chain}, ModelError);
  chain = testing::RandomChain(3, 1);
  chain.joints[0].axis_J.setZero();
  EXPECT_THROW(plant::RigidBodyDynamics{chain}, ModelError);
  EXPECT_THROW(plant::RigidBodyDynamics{ik::ChainDescription{}}, ModelError);
}

}  // namespace
}  // namespace reflex::engine::plant
