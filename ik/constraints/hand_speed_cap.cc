// The hand speed cap: −v_max ≤ (J_v q̇)_k ≤ v_max for each axis k of the base frame, three rows
// on the tip's linear velocity (HandTwistBox on rows 0–2 of J).
// Its parameter: controller.hand_speed_cap (v_max [m/s], 0: off).
#include <limits>
#include <memory>

#include "ik/constraints/constraint_block.h"
#include "ik/constraints/hand_twist_box.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr const char* kCapKey = "hand_speed_cap";

std::unique_ptr<ConstraintBlock> MakeHandSpeedCap(const ControllerOptions& options,
                                                  const KinematicChain& chain) {
  const double cap = options.Parameter(kCapKey);
  if (!(cap > 0.0)) return nullptr;
  return std::make_unique<HandTwistBox>("hand_speed", 0, "hand speed", chain.num_joints(), cap);
}

}  // namespace

const ConstraintKind& HandSpeedCapKind() {
  static const ConstraintKind kind{
      "hand_speed",
      {{kCapKey, 0.0, 0.0, true, std::numeric_limits<double>::infinity(), true, "m/s", "no cap",
        "v_max: |v_k| <= v_max for the hand's linear velocity along each base axis, hard in "
        "every form"}},
      MakeHandSpeedCap};
  return kind;
}

}  // namespace reflex::ik::constraints
