// Forward kinematics, Jacobians and Jacobian derivatives on random chains with arbitrary axes,
// checked against central finite differences of the forward kinematics.

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "ik/kinematic_chain.h"
#include "tests/ik/test_chains.h"

namespace reflex::ik {
namespace {

using testing::RandomChain;
using testing::Uniform;

// Rotation vector of R (the log map), exact away from angle π (not reached by small steps).
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::VectorXd RandomQ(const KinematicChain& chain, std::mt19937_64* rng) {
  Eigen::VectorXd q(chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    q[i] = Uniform(rng, chain.lower_limits()[i], chain.upper_limits()[i]);
  }
  return q;
}

// Central differences of the pose of a point fixed on `frame`: column k holds
// [∂p/∂q_k; ω_k] where ω_k is the angular velocity from ∂R/∂q_k.
Jacobian NumericPointJacobian(const KinematicChain& chain, const Eigen::VectorXd& q, int frame,
                              const Eigen::Vector3d& p_JP) {
  const double h = 1e-6;
  KinematicsData data = chain.MakeData();
  Jacobian J(6, chain.num_joints());
  for (int k = 0; k < chain.num_joints(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    chain.ForwardKinematics(qp, &data);
    const Eigen::Isometry3d Xp = data.X_BJ[frame];
    chain.ForwardKinematics(qm, &data);
    const Eigen::Isometry3d Xm = data.X_BJ[frame];
    J.col(k).head<3>() = (Xp * p_JP - Xm * p_JP) / (2 * h);
    J.col(k).tail<3>() = RotationVector(Xp.linear() * Xm.linear().transpose()) / (2 * h);
  }
  return J;
}

TEST(KinematicChainTest, PointJacobianMatchesFiniteDifferencesOnRandomChains) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const KinematicChain chain(RandomChain(3 + trial % 6, 100 + trial));
    KinematicsData data = chain.MakeData();
    const Eigen::VectorXd q = RandomQ(chain, &rng);
    const int frame = static_cast<int>(rng() % chain.num_joints());
    const Eigen::Vector3d p_JP(Uniform(&rng, -0.3, 0.3), Uniform(&rng, -0.3, 0.3),
                               Uniform(&rng, -0.3, 0.3));
    chain.ForwardKinematics(q, &data);
    Jacobian J;
    chain.PointJacobian(data, frame, data.X_BJ[frame] * p_JP, &J);
    const Jacobian J_numeric = NumericPointJacobian(chain, q, frame, p_JP);
    EXPECT_LT((J - J_numeric).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    // Columns of joints after the frame do not move it.
    for (int k = frame + 1; k < chain.num_joints(); ++k) EXPECT_EQ(J.col(k).norm(), 0.0);
  }
}

TEST(KinematicChainTest, TipPoseComposesLastFrameAndTipOffset) {
  const ChainDescription d = RandomChain(7, 3);
  const KinematicChain chain(d);
  KinematicsData data = chain.MakeData();
  std::mt19937_64 rng(11);
  const Eigen::VectorXd q = RandomQ(chain, &rng);
  chain.ForwardKinematics(q, &data);
  // Independent composition with Eigen's own AngleAxis.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    X = X * d.joints[i].X_PJ * Eigen::AngleAxisd(q[i], d.joints[i].axis_J.normalized());
    EXPECT_LT((X.matrix() - data.X_BJ[i].matrix()).cwiseAbs().maxCoeff(), 1e-14);
  }
  X = X * d.X_LT;
  EXPECT_LT((X.matrix() - data.X_BT.matrix()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(KinematicChainTest, JacobianDerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const KinematicChain chain(RandomChain(4 + trial % 5, 300 + trial));
    const int n = chain.num_joints();
    KinematicsData data = chain.MakeData();
    const Eigen::VectorXd q = RandomQ(chain, &rng);
    Jacobian J;
    JacobianDerivative dJ;
    chain.ForwardKinematics(q, &data);
    chain.TipJacobian(data, &J);
    chain.TipJacobianDerivative(data, J, &dJ);
    // Second derivatives at q, kept to compare with differences of dJ.
    std::vector<Jacobian> ddJ(n * n);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < n; ++k) {
        KinematicChain::TipJacobianSecondDerivative(J, dJ, i, k, &ddJ[i * n + k]);
      }
    }
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      Jacobian Jp, Jm;
      JacobianDerivative dJp, dJm;
      chain.ForwardKinematics(qp, &data);
      chain.TipJacobian(data, &Jp);
      chain.TipJacobianDerivative(data, Jp, &dJp);
      chain.ForwardKinematics(qm, &data);
      chain.TipJacobian(data, &Jm);
      chain.TipJacobianDerivative(data, Jm, &dJm);
      const Jacobian numeric = (Jp - Jm) / (2 * h);
      EXPECT_LT((numeric - dJ[k]).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial << " k " << k;
      for (int i = 0; i < n; ++i) {
        const Jacobian numeric2 = (dJp[i] - dJm[i]) / (2 * h);
        EXPECT_LT((numeric2 - ddJ[i * n + k]).cwiseAbs().maxCoeff(), 1e-7)
            << "trial " << trial << " i " << i << " k " << k;
        EXPECT_LT((ddJ[i * n + k] - ddJ[k * n + i]).cwiseAbs().maxCoeff(), 1e-14);
      }
    }
  }
}

TEST(KinematicChainTest, RejectsBadDescriptions) {
  ChainDescription d = RandomChain(3, 1);
  d.source = "bad.urdf";
  {
    ChainDescription e = d;
    e.joints.clear();
    EXPECT_THROW(KinematicChain{e}, ModelError);
  }
  {
    ChainDescription e = d;
    e.joints[1].axis_J.setZero();
    try {
      KinematicChain chain(e);
      FAIL() << "expected ModelError";
    } catch (const ModelError& err) {
      EXPECT_NE(std::string(err.what()).find("bad.urdf: joint 'j1'"), std::string::npos);
      EXPECT_NE(std::string(err.what()).find("axis"), std::string::npos);
    }
  }
  {
    ChainDescription e = d;
    e.joints[2].limits.lower = 1.0;
    e.joints[2].limits.upper = -1.0;
    EXPECT_THROW(KinematicChain{e}, ModelError);
  }
  {
    ChainDescription e = d;
    e.joints[0].limits.velocity = 0.0;
    EXPECT_THROW(KinematicChain{e}, ModelError);
  }
  {
    ChainDescription e = RandomChain(kMaxJoints + 1, 2);
    EXPECT_THROW(KinematicChain{e}, ModelError);
  }
}

}  // namespace
}  // namespace reflex::ik
