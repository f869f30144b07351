#pragma once

// The Baxter chains of assets/baxter/baxter.urdf, for tests.

#include <string>

#include "world/urdf_loader.h"

namespace reflex::ik::testing {

inline std::string BaxterUrdfPath() {
  return std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";
}

inline ChainDescription BaxterLeftArm() {
  return world::LoadChainFromUrdf(BaxterUrdfPath(), "base", "left_hand");
}

/// The "neutral" pose of the facts sheet: (0, −0.55, 0, 0.75, 0, 1.26, 0).
inline Eigen::VectorXd BaxterNeutral() {
  Eigen::VectorXd q(7);
  q << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  return q;
}

}  // namespace reflex::ik::testing
