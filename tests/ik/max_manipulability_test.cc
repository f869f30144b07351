// The stored maximum-manipulability estimates of Baxter's left arm, the Panda and the UR5e: each is
// current (rerunning the estimator with the stored settings finds the same value), it is
// attained at its stored q, and no configuration sampled within the limits beats it.

#include "ik/max_manipulability.h"

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "tests/ik/baxter.h"
#include "tests/ik/panda.h"
#include "tests/ik/test_chains.h"
#include "world/manipulability_reference.h"

namespace reflex::ik {
namespace {

const std::string kReference =
    std::string(REFLEX_ASSET_DIR) + "/baxter/left_arm_manipulability.yaml";

struct Stored {
  std::string urdf, reference;
};

std::vector<Stored> StoredEstimates() {
  return {{testing::BaxterUrdfPath(), kReference},
          {testing::PandaUrdfPath(),
           std::string(REFLEX_ASSET_DIR) + "/panda/panda_manipulability.yaml"},
          {std::string(REFLEX_ASSET_DIR) + "/ur5e/ur5e.urdf",
           std::string(REFLEX_ASSET_DIR) + "/ur5e/ur5e_manipulability.yaml"}};
}

ManipulabilityRows RowsByName(const std::string& name) {
  if (name == "translation") return ManipulabilityRows::kTranslation;
  if (name == "rotation") return ManipulabilityRows::kRotation;
  return ManipulabilityRows::kAll;
}

TEST(MaxManipulabilityTest, StoredEstimateIsAttainedWithinLimitsAndUnbeatenBySampling) {
  for (const Stored& stored : StoredEstimates()) {
    SCOPED_TRACE(stored.reference);
    const auto ref = world::ReadManipulabilityReference(stored.reference);
    const KinematicChain chain(world::LoadChainFromUrdf(stored.urdf, ref.base_link, ref.tip_link));
    ASSERT_EQ(ref.estimates.size(), 3u);
    std::mt19937_64 rng(99);
    for (const auto& e : ref.estimates) {
      ManipulabilityEvaluator eval(chain, {RowsByName(e.rows)});
      ASSERT_EQ(static_cast<int>(e.q_best.size()), chain.num_joints());
      const int n = chain.num_joints();
      const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(e.q_best.data(), n);
      EXPECT_TRUE((q.array() >= chain.lower_limits().array()).all());
      EXPECT_TRUE((q.array() <= chain.upper_limits().array()).all());
      EXPECT_NEAR(eval.Value(q), e.m_max, 1e-12 * e.m_max) << e.rows;
      double best_sample = 0.0;
      for (int s = 0; s < 20000; ++s) {
        Eigen::VectorXd qs(n);
        for (int i = 0; i < n; ++i) {
          qs[i] = testing::Uniform(&rng, chain.lower_limits()[i], chain.upper_limits()[i]);
        }
        best_sample = std::max(best_sample, eval.Value(qs));
      }
      EXPECT_LE(best_sample, e.m_max) << e.rows;
    }
  }
}

TEST(MaxManipulabilityTest, RotationEstimateReachesTheBoundForUnitAxes) {
  // The rotation rows of J are the joint axes z_i (unit vectors), so J_ω J_ωᵀ = Σ z_i z_iᵀ has
  // trace n and det ≤ (n/3)³, with equality when the axes are spread isotropically. Baxter's
  // arm can reach that within its limits; the estimate must find it.
  const auto ref = world::ReadManipulabilityReference(kReference);
  EXPECT_NEAR(ref.Find("rotation").m_max, std::pow(7.0 / 3.0, 1.5), 1e-9);
}

TEST(MaxManipulabilityTest, StoredEstimateIsCurrent) {
  for (const Stored& stored : StoredEstimates()) {
    SCOPED_TRACE(stored.reference);
    const auto ref = world::ReadManipulabilityReference(stored.reference);
    const KinematicChain chain(world::LoadChainFromUrdf(stored.urdf, ref.base_link, ref.tip_link));
    ManipulabilityEvaluator eval(chain);
    MaxManipulabilityOptions options;
    options.seed = ref.seed;
    options.starts = ref.starts;
    options.max_iterations = ref.max_iterations;
    const MaxManipulabilityResult result = EstimateMaxManipulability(&eval, options);
    // The same seeded starts converge to the same local maximum; a change to the URDF or to the
    // kinematics moves it, and then the asset must be regenerated (see assets/baxter/README.md).
    EXPECT_NEAR(result.m_max, ref.Find("all").m_max, 1e-7 * result.m_max);
  }
}

TEST(MaxManipulabilityTest, AscentFindsTheKnownMaximumOfAPlanarArm) {
  // A base yaw and two pitch joints with unit links. The yaw does not change the singular
  // values, so the maximum of the translational index over the limits is a 2-D search over the
  // pitches, which a dense grid settles independently of the ascent.
  ChainDescription d;
  d.source = "planar test arm";
  for (int i = 0; i < 3; ++i) {
    JointDescription j;
    j.name = "j" + std::to_string(i);
    j.X_PJ = Eigen::Isometry3d::Identity();
    if (i > 0) j.X_PJ.translation() = Eigen::Vector3d(i == 1 ? 0.0 : 1.0, 0, 0);
    j.axis_J = i == 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
    j.limits = {-3.0, 3.0, 1.0, 1.0};
    d.joints.push_back(j);
  }
  d.X_LT = Eigen::Translation3d(1.0, 0, 0) * Eigen::Isometry3d::Identity();
  const KinematicChain chain(d);
  ManipulabilityEvaluator eval(chain, {ManipulabilityRows::kTranslation});
  MaxManipulabilityOptions options;
  options.starts = 16;
  const auto result = EstimateMaxManipulability(&eval, options);
  double grid_best = 0.0;
  for (int a = 0; a <= 600; ++a) {
    for (int b = 0; b <= 600; ++b) {
      Eigen::VectorXd q(3);
      q << 0.0, -3.0 + 6.0 * a / 600, -3.0 + 6.0 * b / 600;
      grid_best = std::max(grid_best, eval.Value(q));
    }
  }
  EXPECT_GE(result.m_max, grid_best - 1e-9);
  EXPECT_LT(result.m_max, grid_best * 1.001);
}

TEST(MaxManipulabilityTest, RejectsNonPositiveSettings) {
  const KinematicChain chain(testing::RandomChain(3, 1));
  ManipulabilityEvaluator eval(chain);
  MaxManipulabilityOptions options;
  options.starts = 0;
  EXPECT_THROW(EstimateMaxManipulability(&eval, options), InputError);
}

}  // namespace
}  // namespace reflex::ik
