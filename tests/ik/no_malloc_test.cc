// Kinematics and manipulability derivatives run without touching the heap once set up: Eigen's
// runtime malloc guard aborts the test on any allocation inside the guarded region.

#include <gtest/gtest.h>

#include "ik/manipulability.h"
#include "tests/ik/baxter.h"

namespace reflex::ik {
namespace {

TEST(IkNoMallocTest, KinematicsAndDerivativesDoNotAllocate) {
  const KinematicChain chain(testing::BaxterLeftArm());
  ManipulabilityEvaluator eval(chain);
  KinematicsData data = chain.MakeData();
  Jacobian J;
  JointVector g(7);
  JointMatrix H(7, 7);
  Eigen::VectorXd q = testing::BaxterNeutral();
  // Also a near-singular configuration, which takes the singular-value route.
  Eigen::VectorXd q_singular = Eigen::VectorXd::Zero(7);
  q_singular[3] = 1e-9;
  double sum = 0.0;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 3; ++i) {
    chain.ForwardKinematics(q, &data);
    chain.TipJacobian(data, &J);
    sum += eval.DerivativesFromJacobian(data, J, &g, &H);
    sum += eval.GradientFiniteDifference(q, &g);
    sum += eval.HessianExact(q_singular, &g, &H);
    sum += eval.HessianFiniteDifference(q, &H);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace reflex::ik
