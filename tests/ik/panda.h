#pragma once

// The Panda chain of assets/panda/panda.urdf (base panda_link0, tip the flange panda_link8), for
// tests.

#include <string>

#include "world/urdf_loader.h"

namespace reflex::ik::testing {

inline std::string PandaUrdfPath() { return std::string(REFLEX_ASSET_DIR) + "/panda/panda.urdf"; }

inline ChainDescription PandaArm() {
  return world::LoadChainFromUrdf(PandaUrdfPath(), "panda_link0", "panda_link8");
}

/// The common "ready" pose of the facts sheet: (0, −π/4, 0, −3π/4, 0, π/2, π/4).
inline Eigen::VectorXd PandaReady() {
  constexpr double kPi = 3.14159265358979323846;
  Eigen::VectorXd q(7);
  q << 0, -kPi / 4, 0, -3 * kPi / 4, 0, kPi / 2, kPi / 4;
  return q;
}

}  // namespace reflex::ik::testing
