#pragma once

// Chains and helpers for the plant tests: Baxter's left arm from the repository's URDF, and
// random chains with arbitrary axes and random (physically valid) inertials.

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "ik/chain_description.h"
#include "world/urdf_loader.h"

namespace reflex::engine::testing {

inline std::string BaxterUrdfPath() {
  return std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";
}

inline ik::ChainDescription BaxterLeftArm() {
  return world::LoadChainFromUrdf(BaxterUrdfPath(), "base", "left_hand");
}

/// Baxter's left arm with only the links on the path base → left_hand: the loader folds every
/// link rigidly attached to the wrist into the last body, including the two 1e-4 kg placeholder
/// links beyond the tip (left_gripper_base, left_gripper). KDL's chain base → left_hand, which
/// the facts sheet's gravity torques come from, leaves them out (≈ 0.002 N·m at s1). This
/// subtracts their mass properties from the last body again.
inline ik::ChainDescription BaxterLeftArmWithoutLinksBeyondTip() {
  ik::ChainDescription chain = BaxterLeftArm();
  const world::RobotModel model = world::LoadRobotModel(BaxterUrdfPath());
  const int tip = model.FindLink(chain.tip_link);
  ik::BodyInertia& body = chain.joints.back().body;
  for (const ik::AttachedLink& attached : chain.attached_links) {
    const int index = model.FindLink(attached.name);
    bool beyond_tip = false;
    for (int l = model.links[index].parent_link_index; l >= 0;
         l = model.links[l].parent_link_index) {
      if (l == tip) beyond_tip = true;
    }
    if (!beyond_tip || attached.frame != static_cast<int>(chain.joints.size()) - 1) continue;
    const world::LinkModel& link = model.links[index];
    // Remove (m2, c2, I2) from (m, c, I), all about J's origin in J's axes.
    auto about_origin = [](double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_cm) {
      return Eigen::Matrix3d(
          I_cm + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose()));
    };
    const Eigen::Matrix3d R = attached.X_FL.linear();
    const Eigen::Vector3d c2 = attached.X_FL * link.p_LoLcm_L;
    const Eigen::Matrix3d I2 = about_origin(link.mass, c2, R * link.I_Lcm_L * R.transpose());
    const Eigen::Matrix3d I = about_origin(body.mass, body.p_BoBcm_B, body.I_Bcm_B);
    const double m1 = body.mass - link.mass;
    const Eigen::Vector3d c1 = (body.mass * body.p_BoBcm_B - link.mass * c2) / m1;
    body.I_Bcm_B =
        I - I2 - m1 * (c1.squaredNorm() * Eigen::Matrix3d::Identity() - c1 * c1.transpose());
    body.mass = m1;
    body.p_BoBcm_B = c1;
  }
  return chain;
}

/// The "neutral" pose of the facts sheet: (0, −0.55, 0, 0.75, 0, 1.26, 0).
inline Eigen::VectorXd BaxterNeutral() {
  Eigen::VectorXd q(7);
  q << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  return q;
}

inline double Uniform(std::mt19937_64* rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(*rng);
}

inline Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1));
  } while (v.norm() < 0.1 || v.norm() > 1.0);
  return v.normalized();
}

inline Eigen::Matrix3d RandomRotation(std::mt19937_64* rng) {
  return Eigen::AngleAxisd(Uniform(rng, -M_PI, M_PI), RandomUnit(rng)).toRotationMatrix();
}

/// A random rotational inertia about the centre of mass: principal moments that satisfy the
/// triangle inequality, in random principal axes.
inline Eigen::Matrix3d RandomInertia(std::mt19937_64* rng, double mass) {
  Eigen::Vector3d d;
  do {
    d = Eigen::Vector3d(Uniform(rng, 0.001, 0.05), Uniform(rng, 0.001, 0.05),
                        Uniform(rng, 0.001, 0.05)) *
        mass;
  } while (d[0] + d[1] < d[2] || d[1] + d[2] < d[0] || d[0] + d[2] < d[1]);
  const Eigen::Matrix3d R = RandomRotation(rng);
  return R * d.asDiagonal() * R.transpose();
}

/// A chain of `n` revolute joints with random link transforms, random unit axes, and random
/// masses (0.5–5 kg), centres of mass and inertias.
inline ik::ChainDescription RandomChain(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  ik::ChainDescription d;
  d.source = "random chain";
  for (int i = 0; i < n; ++i) {
    ik::JointDescription j;
    j.name = "j" + std::to_string(i);
    j.child_link = "l" + std::to_string(i);
    j.X_PJ.linear() = RandomRotation(&rng);
    j.X_PJ.translation() = Eigen::Vector3d(Uniform(&rng, -0.2, 0.2), Uniform(&rng, -0.2, 0.2),
                                           Uniform(&rng, 0.05, 0.3));
    j.axis_J = RandomUnit(&rng);
    j.limits = {-2.5, 2.5, 2.0, 80.0};
    j.damping = 0.5;
    j.body.mass = Uniform(&rng, 0.5, 5.0);
    j.body.p_BoBcm_B = Eigen::Vector3d(Uniform(&rng, -0.1, 0.1), Uniform(&rng, -0.1, 0.1),
                                       Uniform(&rng, -0.1, 0.2));
    j.body.I_Bcm_B = RandomInertia(&rng, j.body.mass);
    d.joints.push_back(j);
  }
  return d;
}

/// ‖a − b‖∞ / ‖b‖∞ (normwise relative difference).
template <typename A, typename B>
double RelativeDifference(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace reflex::engine::testing
