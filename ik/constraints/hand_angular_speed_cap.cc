// The hand angular speed cap: −ω_max ≤ (J_ω q̇)_k ≤ ω_max for each axis k of the base frame,
// three rows on the tip's angular velocity (HandTwistBox on rows 3–5 of J), hard in every form as
// the hand speed cap. Its parameter: controller.hand_angular_speed_cap (ω_max [rad/s], 0: off).
//
// This kind is this file and its line in registry.cc, nothing else
// (tests/ik/constraint_kind_test.cc checks that no other source file names it).
#include <limits>
#include <memory>

#include "ik/constraints/constraint_block.h"
#include "ik/constraints/hand_twist_box.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr const char* kCapKey = "hand_angular_speed_cap";

std::unique_ptr<ConstraintBlock> MakeHandAngularSpeedCap(const ControllerOptions& options,
                                                         const KinematicChain& chain) {
  const double cap = options.Parameter(kCapKey);
  if (!(cap > 0.0)) return nullptr;
  return std::make_unique<HandTwistBox>("hand_angular_speed", 3, "hand angular speed",
                                        chain.num_joints(), cap);
}

}  // namespace

const ConstraintKind& HandAngularSpeedCapKind() {
  static const ConstraintKind kind{
      "hand_angular_speed",
      {{kCapKey, 0.0, 0.0, true, std::numeric_limits<double>::infinity(), true, "rad/s", "no cap",
        "omega_max: |omega_k| <= omega_max for the hand's angular velocity about each base axis, "
        "hard in every form"}},
      MakeHandAngularSpeedCap};
  return kind;
}

}  // namespace reflex::ik::constraints
