#pragma once

// Scenarios built in code for the engine tests: Baxter's left arm on the paper's first path.

#include <string>

#include "engine/scenario.h"

namespace reflex::engine::testing {

/// Baxter's left arm from q0 = (0.3, −0.55, −0.4, 0.9, 0.3, 1.0, 0.2), the hand lifted 0.2 m in
/// 4 s (cubic), 5 s in all, α = 0, no obstacle, on `plant`.
inline Scenario BaxterLiftScenario(plant::PlantKind plant = plant::PlantKind::kKinematic) {
  Scenario s;
  s.name = "test_lift";
  s.urdf = std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";
  s.base_link = "base";
  s.tip_link = "left_hand";
  s.m_max = 0.14017060321863059;  // assets/baxter/left_arm_manipulability.yaml, rows: all
  s.q0.resize(7);
  s.q0 << 0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2;
  PathWaypoint w;
  w.time = 4.0;
  w.position = Eigen::Vector3d(0.0, 0.0, 0.2);
  s.path.waypoints.push_back(w);
  s.duration = 5.0;
  s.plant = plant;
  s.plant_options.nominal_q = s.q0;
  return s;
}

}  // namespace reflex::engine::testing
