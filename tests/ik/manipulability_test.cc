// The manipulability index and its exact and finite-difference derivatives.

#include "ik/manipulability.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "tests/ik/baxter.h"
#include "tests/ik/test_chains.h"

namespace reflex::ik {
namespace {

using testing::Uniform;

Eigen::VectorXd RandomQ(const KinematicChain& chain, std::mt19937_64* rng) {
  Eigen::VectorXd q(chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    q[i] = Uniform(rng, chain.lower_limits()[i], chain.upper_limits()[i]);
  }
  return q;
}

// Singular values of the selected rows of the tip Jacobian at q, by Eigen's JacobiSVD.
Eigen::VectorXd SingularValues(const KinematicChain& chain, const Eigen::VectorXd& q, int begin,
                               int count) {
  KinematicsData data = chain.MakeData();
  Jacobian J;
  chain.ForwardKinematics(q, &data);
  chain.TipJacobian(data, &J);
  const Eigen::MatrixXd Jr = J.middleRows(begin, count);
  return Eigen::JacobiSVD<Eigen::MatrixXd>(Jr).singularValues();
}

double SvdManipulability(const KinematicChain& chain, const Eigen::VectorXd& q, int begin,
                         int count) {
  return SingularValues(chain, q, begin, count).prod();
}

struct RowCase {
  ManipulabilityRows rows;
  int begin;
  int count;
};
const RowCase kRowCases[] = {{ManipulabilityRows::kAll, 0, 6},
                             {ManipulabilityRows::kTranslation, 0, 3},
                             {ManipulabilityRows::kRotation, 3, 3}};

class BaxterManipulabilityTest : public ::testing::Test {
 protected:
  KinematicChain chain_{testing::BaxterLeftArm()};
};

TEST_F(BaxterManipulabilityTest, ReferenceValuesOfTheFactsSheet) {
  // Facts sheet §7: m = 0.00233721 at q = 0 (stretched, near-singular) and 0.0824390 at the
  // neutral pose; translation rows only: 0.0438836 and 0.241594 (6 significant digits).
  ManipulabilityEvaluator all(chain_);
  ManipulabilityEvaluator trans(chain_, {ManipulabilityRows::kTranslation});
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  EXPECT_NEAR(all.Value(zero), 0.00233721, 5e-9);
  EXPECT_NEAR(all.Value(testing::BaxterNeutral()), 0.0824390, 5e-8);
  EXPECT_NEAR(trans.Value(zero), 0.0438836, 5e-8);
  EXPECT_NEAR(trans.Value(testing::BaxterNeutral()), 0.241594, 5e-7);
}

TEST_F(BaxterManipulabilityTest, ValueEqualsProductOfSingularValues) {
  std::mt19937_64 rng(21);
  for (const RowCase& rc : kRowCases) {
    ManipulabilityEvaluator eval(chain_, {rc.rows});
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::VectorXd q = RandomQ(chain_, &rng);
      const double expected = SvdManipulability(chain_, q, rc.begin, rc.count);
      EXPECT_NEAR(eval.Value(q), expected, 1e-13 + 1e-11 * expected);
    }
  }
}

// Finite differences lose accuracy near singular configurations: their truncation error grows
// like (δq/σ_min)², with σ_min the smallest singular value of J. So the exact derivatives are
// checked against Richardson-extrapolated central differences with a step scaled to σ_min
// (δq = 1e-3·σ_min: truncation ~1e-12 relative, round-off ~ε·σ_min/δq ≈ 1e-13 relative), and
// the paper's fixed-step formulas only where J is well conditioned.
double SmallestSingularValue(const KinematicChain& chain, const Eigen::VectorXd& q, int begin,
                             int count) {
  return SingularValues(chain, q, begin, count).minCoeff();
}

// Richardson extrapolation of central differences of f along e_k.
template <typename F>
auto Richardson(const F& f, const Eigen::VectorXd& q, int k, double h) {
  using Result = decltype(f(q));  // double or JointVector: concrete values, no expressions.
  Eigen::VectorXd a = q, b = q, c = q, d = q;
  a[k] += h;
  b[k] -= h;
  c[k] += 0.5 * h;
  d[k] -= 0.5 * h;
  const Result fa = f(a), fb = f(b), fc = f(c), fd = f(d);
  const Result coarse = (fa - fb) / (2 * h);
  const Result fine = (fc - fd) / h;
  return Result((4.0 * fine - coarse) / 3.0);
}

TEST_F(BaxterManipulabilityTest, ExactGradientMatchesExtrapolatedDifferences) {
  std::mt19937_64 rng(22);
  for (const RowCase& rc : kRowCases) {
    ManipulabilityEvaluator eval(chain_, {rc.rows});
    // The reference differentiates the product of singular values, which near a singularity is
    // more accurate than any route through J Jᵀ (that squares the condition number).
    auto value = [&](const Eigen::VectorXd& x) {
      return SvdManipulability(chain_, x, rc.begin, rc.count);
    };
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::VectorXd q = RandomQ(chain_, &rng);
      const double h = 1e-3 * SmallestSingularValue(chain_, q, rc.begin, rc.count);
      JointVector g;
      eval.GradientExact(q, &g);
      ASSERT_TRUE(g.allFinite());
      for (int k = 0; k < 7; ++k) {
        EXPECT_NEAR(g[k], Richardson(value, q, k, h), 1e-12 + 1e-8 * g.cwiseAbs().maxCoeff())
            << "k " << k << " q " << q.transpose();
      }
    }
  }
}

TEST_F(BaxterManipulabilityTest, PaperFiniteDifferenceGradientAgreesWhereWellConditioned) {
  std::mt19937_64 rng(25);
  int compared = 0;
  for (const RowCase& rc : kRowCases) {
    ManipulabilityEvaluator eval(chain_, {rc.rows});
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::VectorXd q = RandomQ(chain_, &rng);
      if (SmallestSingularValue(chain_, q, rc.begin, rc.count) < 0.05) continue;
      ++compared;
      JointVector g_exact, g_fd;
      const double m1 = eval.GradientExact(q, &g_exact);
      const double m2 = eval.GradientFiniteDifference(q, &g_fd);
      EXPECT_DOUBLE_EQ(m1, m2);
      // δq = 1e-6 with σ_min ≥ 0.05: truncation δq²·|m'''|/6 with |m'''| ≲ m/σ_min³, and
      // round-off ε·m/δq: both below 2e-9 for m ≤ 4 on this arm.
      EXPECT_LT((g_exact - g_fd).cwiseAbs().maxCoeff(), 2e-9) << q.transpose();
    }
  }
  EXPECT_GT(compared, 300);
}

TEST_F(BaxterManipulabilityTest, ExactHessianMatchesExtrapolatedDifferencesOfTheGradient) {
  std::mt19937_64 rng(23);
  int compared = 0;
  for (const RowCase& rc : kRowCases) {
    ManipulabilityEvaluator eval(chain_, {rc.rows});
    auto gradient = [&](const Eigen::VectorXd& x) {
      JointVector g;
      eval.GradientExact(x, &g);
      return g;
    };
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = RandomQ(chain_, &rng);
      // The gradient itself carries round-off of about ε·cond(J)·|∇m|, so the
      // step is larger here (Richardson truncation ~(δq/σ_min)⁴ = 1e-8 relative).
      const double sigma_min = SmallestSingularValue(chain_, q, rc.begin, rc.count);
      // The Hessian of m does not exist at a singularity and its accuracy degrades like
      // ε·cond(J)² near one; the controller only uses it through a clipped, regularised cost.
      // Checked here to 1e-7 relative where cond(J) ≲ 400.
      if (sigma_min < 5e-3) continue;
      ++compared;
      const double h = 1e-2 * sigma_min;
      JointVector g;
      JointMatrix H;
      eval.HessianExact(q, &g, &H);
      ASSERT_TRUE(H.allFinite());
      EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-15);
      const double scale = H.cwiseAbs().maxCoeff();
      for (int k = 0; k < 7; ++k) {
        const JointVector column = Richardson(gradient, q, k, h);
        EXPECT_LT((column - H.col(k)).cwiseAbs().maxCoeff(), 1e-12 + 1e-7 * scale)
            << "k " << k << " rows " << rc.begin << "+" << rc.count << " h " << h;
      }
    }
  }
  EXPECT_GT(compared, 250);
}

TEST_F(BaxterManipulabilityTest, PaperFiniteDifferenceHessianAgreesWhereWellConditioned) {
  std::mt19937_64 rng(24);
  ManipulabilityEvaluator eval(chain_);
  int compared = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomQ(chain_, &rng);
    if (SmallestSingularValue(chain_, q, 0, 6) < 0.05) continue;
    ++compared;
    JointVector g;
    JointMatrix H_exact, H_fd;
    eval.HessianExact(q, &g, &H_exact);
    eval.HessianFiniteDifference(q, &H_fd);
    // Nested differences with δq = 1e-4: truncation ~δq²·|m''''| with |m''''| ≲ m/σ_min⁴, about
    // 1e-7 at σ_min = 0.05, and round-off ~ε·m/δq² ≈ 1e-9.
    EXPECT_LT((H_exact - H_fd).cwiseAbs().maxCoeff(), 1e-6);
  }
  EXPECT_GT(compared, 20);
}

TEST_F(BaxterManipulabilityTest, DerivativesFromJacobianReuseTheCallersJacobian) {
  ManipulabilityEvaluator eval(chain_);
  KinematicsData data = chain_.MakeData();
  Jacobian J;
  const Eigen::VectorXd q = testing::BaxterNeutral();
  chain_.ForwardKinematics(q, &data);
  chain_.TipJacobian(data, &J);
  JointVector g1, g2;
  JointMatrix H1, H2;
  const double m1 = eval.DerivativesFromJacobian(data, J, &g1, &H1);
  const double m2 = eval.HessianExact(q, &g2, &H2);
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(g1, g2);
  EXPECT_EQ(H1, H2);
}

TEST(ManipulabilitySingularTest, ValueIsZeroAndGradientOneSidedAtWristSingularity) {
  const KinematicChain chain(testing::SphericalWristArm());
  ManipulabilityEvaluator eval(chain);
  Eigen::VectorXd q(6);
  q << 0.3, 0.5, 1.0, 0.4, 0.0, 0.7;  // q5 = 0: axes 4 and 6 coincide.
  JointVector g;
  const double m = eval.GradientExact(q, &g);
  EXPECT_LT(m, 1e-15);
  ASSERT_TRUE(g.allFinite());
  const double h = 1e-7;
  Eigen::VectorXd step = q;
  double largest = 0.0;
  for (int k = 0; k < 6; ++k) {
    step = q;
    step[k] += h;
    const double one_sided = (eval.Value(step) - m) / h;
    largest = std::max(largest, std::abs(one_sided));
    EXPECT_NEAR(g[k], one_sided, 1e-5 * (1.0 + std::abs(one_sided))) << "k " << k;
  }
  // Moving the wrist joint 5 off zero is the direction that leaves the singularity.
  EXPECT_GT(largest, 1e-3);
  EXPECT_GT(g[4], 1e-3);
}

TEST(ManipulabilitySingularTest, GradientStaysCorrectNearTheSingularity) {
  const KinematicChain chain(testing::SphericalWristArm());
  ManipulabilityEvaluator eval(chain);
  for (double q5 : {1e-2, 1e-4, 1e-6}) {
    Eigen::VectorXd q(6);
    q << 0.3, 0.5, 1.0, 0.4, q5, 0.7;
    JointVector g;
    eval.GradientExact(q, &g);
    ASSERT_TRUE(g.allFinite());
    // Central differences with a step well below q5, where m is smooth.
    const double h = q5 * 1e-3;
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const double numeric = (eval.Value(qp) - eval.Value(qm)) / (2 * h);
      EXPECT_NEAR(g[k], numeric, 1e-6 * (1.0 + std::abs(numeric))) << "q5 " << q5 << " k " << k;
    }
  }
}

TEST(ManipulabilityRandomChainTest, GradientAndHessianOnRandomAxes) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const KinematicChain chain(testing::RandomChain(7, 500 + trial));
    ManipulabilityEvaluator eval(chain);
    const Eigen::VectorXd q = RandomQ(chain, &rng);
    JointVector g, g_fd;
    JointMatrix H, H_fd;
    eval.HessianExact(q, &g, &H);
    eval.GradientFiniteDifference(q, &g_fd);
    eval.HessianFiniteDifference(q, &H_fd);
    const double scale = 1.0 + H.cwiseAbs().maxCoeff();
    EXPECT_LT((g - g_fd).cwiseAbs().maxCoeff(), 1e-8 * scale);
    EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-5 * scale);
  }
}

// The fixed-size kernels (the default) against the general route, which forms ∂J/∂q_k and
// ∂²J/∂q_i∂q_k explicitly and evaluates the formulas of the header term by term (the route every
// call took before the kernels existed). Compared where cond(J) ≤ 30: there the Cholesky pivots'
// ratio is ≥ σ_min/σ_max ≥ 1/30 > kCholeskyPivotRatio, so the fast route is certainly taken. Both
// routes work through J Jᵀ and S = (J Jᵀ)⁻¹, so each carries round-off of about
// ε·cond(J)² ≈ 2e-13 relative in m; the Hessian's terms (b_i b_k, tr(C_i C_k), ...) are each up
// to cond(J)² times larger than the Hessian's largest entry, and up to 4n² of them are summed,
// hence 1e-12 for m and the gradient (one solve with S) and 1e-10 for the Hessian, all relative to
// the largest entry. At cond(J) ≤ 100 the same comparison differs by up to 2e-10 (n = 3).
struct KernelErrors {
  double value = 0.0, gradient = 0.0, hessian = 0.0;
  int compared = 0;
};

KernelErrors CompareKernels(const KinematicChain& chain, const RowCase& rc, int trials,
                            std::mt19937_64* rng) {
  ManipulabilityEvaluator fast(chain, {rc.rows});
  ManipulabilityOptions reference_options{rc.rows};
  reference_options.fast_kernels = false;
  ManipulabilityEvaluator reference(chain, reference_options);
  KernelErrors e;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = RandomQ(chain, rng);
    const Eigen::VectorXd sigma = SingularValues(chain, q, rc.begin, rc.count);
    if (30.0 * sigma.minCoeff() < sigma.maxCoeff()) continue;
    ++e.compared;
    JointVector g_fast, g_ref, g_only;
    JointMatrix H_fast, H_ref;
    const double m_fast = fast.HessianExact(q, &g_fast, &H_fast);
    const double m_ref = reference.HessianExact(q, &g_ref, &H_ref);
    const double m_grad = fast.GradientExact(q, &g_only);
    EXPECT_EQ(m_grad, m_fast);
    EXPECT_EQ(g_only, g_fast);
    EXPECT_EQ(fast.Value(q), m_fast);
    EXPECT_EQ(H_fast, H_fast.transpose());
    e.value = std::max(e.value, std::abs(m_fast - m_ref) / m_ref);
    e.gradient =
        std::max(e.gradient, (g_fast - g_ref).cwiseAbs().maxCoeff() / g_ref.cwiseAbs().maxCoeff());
    e.hessian =
        std::max(e.hessian, (H_fast - H_ref).cwiseAbs().maxCoeff() / H_ref.cwiseAbs().maxCoeff());
  }
  return e;
}

TEST_F(BaxterManipulabilityTest, FixedSizeKernelsMatchTheGeneralRoute) {
  std::mt19937_64 rng(41);
  for (const RowCase& rc : kRowCases) {
    const KernelErrors e = CompareKernels(chain_, rc, 300, &rng);
    EXPECT_GT(e.compared, 100) << "rows " << rc.begin << "+" << rc.count;
    EXPECT_LT(e.value, 1e-12) << "rows " << rc.begin << "+" << rc.count;
    EXPECT_LT(e.gradient, 1e-12) << "rows " << rc.begin << "+" << rc.count;
    EXPECT_LT(e.hessian, 1e-10) << "rows " << rc.begin << "+" << rc.count;
  }
}

TEST(ManipulabilityRandomChainTest, KernelsMatchTheGeneralRouteForThreeToSixteenJoints) {
  std::mt19937_64 rng(42);
  for (int n = 3; n <= kMaxJoints; ++n) {
    for (const RowCase& rc : kRowCases) {
      if (n < rc.count) continue;  // m = 0 by construction: the general route only.
      KernelErrors total;
      for (int c = 0; c < 4; ++c) {
        const KinematicChain chain(testing::RandomChain(n, 700 + 10 * n + c));
        const KernelErrors e = CompareKernels(chain, rc, 25, &rng);
        total.compared += e.compared;
        total.value = std::max(total.value, e.value);
        total.gradient = std::max(total.gradient, e.gradient);
        total.hessian = std::max(total.hessian, e.hessian);
      }
      const std::string where = "n " + std::to_string(n) + " rows " + std::to_string(rc.begin) +
                                "+" + std::to_string(rc.count);
      EXPECT_GT(total.compared, 10) << where;
      EXPECT_LT(total.value, 1e-12) << where;
      EXPECT_LT(total.gradient, 1e-12) << where;
      EXPECT_LT(total.hessian, 1e-10) << where;
      std::printf("%s: %d configurations, max relative difference m %.1e, grad %.1e, H %.1e\n",
                  where.c_str(), total.compared, total.value, total.gradient, total.hessian);
    }
  }
}

TEST(ManipulabilityFromJacobianTest, FewerJointsThanRowsGivesZero) {
  Jacobian J(6, 4);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 4; ++j) J(i, j) = std::sin(1.0 + 3.0 * i + 7.0 * j);
  }
  EXPECT_EQ(ManipulabilityFromJacobian(J, ManipulabilityRows::kAll), 0.0);
  EXPECT_GT(ManipulabilityFromJacobian(J, ManipulabilityRows::kTranslation), 0.0);
}

}  // namespace
}  // namespace reflex::ik
