#pragma once

// Chains for tests that need no URDF: random chains with arbitrary axes, and a 6R arm with a
// spherical wrist whose wrist singularity (q5 = 0) is known in closed form.

#include <cmath>
#include <random>

#include "ik/chain_description.h"
#include "ik/max_manipulability.h"

namespace reflex::ik::testing {

inline double Uniform(std::mt19937_64* rng, double lo, double hi) {
  return lo + (hi - lo) * UnitInterval((*rng)());
}

inline Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1));
  } while (v.norm() < 0.1 || v.norm() > 1.0);
  return v.normalized();
}

/// A chain of `n` revolute joints with random link transforms (0.05–0.4 m) and random axes.
inline ChainDescription RandomChain(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  ChainDescription d;
  d.source = "random chain";
  for (int i = 0; i < n; ++i) {
    JointDescription j;
    j.name = "j" + std::to_string(i);
    j.child_link = "l" + std::to_string(i);
    j.X_PJ = Eigen::Translation3d(Uniform(&rng, -0.2, 0.2), Uniform(&rng, -0.2, 0.2),
                                  Uniform(&rng, 0.05, 0.3)) *
             Eigen::AngleAxisd(Uniform(&rng, -M_PI, M_PI), RandomUnit(&rng));
    j.axis_J = RandomUnit(&rng);
    j.limits = {-2.5, 2.5, 2.0, 50.0};
    d.joints.push_back(j);
  }
  d.X_LT = Eigen::Translation3d(0.01, -0.02, 0.1) * Eigen::AngleAxisd(0.3, RandomUnit(&rng));
  return d;
}

/// A 6R arm with a spherical wrist (axes z, y, y, z, y, z; the last three meet at one point).
/// With q5 = 0 the axes of joints 4 and 6 coincide: a wrist singularity where rank J = 5.
inline ChainDescription SphericalWristArm() {
  ChainDescription d;
  d.source = "spherical-wrist arm";
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  const Eigen::Vector3d offsets[6] = {{0, 0, 0.3},    {0, 0.1, 0.1}, {0, 0, 0.4},
                                      {0.05, 0, 0.3}, {0, 0, 0.1},   {0, 0, 0.0}};
  for (int i = 0; i < 6; ++i) {
    JointDescription j;
    j.name = "j" + std::to_string(i + 1);
    j.child_link = "l" + std::to_string(i + 1);
    j.X_PJ = Eigen::Translation3d(offsets[i]) * Eigen::Isometry3d::Identity();
    j.axis_J = axes[i];
    j.limits = {-3.0, 3.0, 2.0, 50.0};
    d.joints.push_back(j);
  }
  d.X_LT = Eigen::Translation3d(0, 0, 0.1) * Eigen::Isometry3d::Identity();
  return d;
}

}  // namespace reflex::ik::testing
