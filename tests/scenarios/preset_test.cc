// The controller presets (ik::ControllerOptions::Paper / Reflex) and the scenario key that
// selects them: what each preset contains, that explicit keys override it, that it can be swept,
// and that a wrong name is refused with the file, line and the accepted names.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "ik/ik_controller.h"
#include "scenarios/scenario_loader.h"

namespace reflex::scenarios {
namespace {

const std::string kBaxterDir = std::string(REFLEX_ASSET_DIR) + "/baxter";
const std::string kHeader =
    "robot:\n"
    "  urdf: baxter.urdf\n"
    "  manipulability_reference: left_arm_manipulability.yaml\n"
    "initial:\n"
    "  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]\n"
    "duration: 1.0\n";

std::vector<engine::Scenario> Load(const std::string& text) {
  return LoadScenarioFromString(text, "test.yaml", kBaxterDir);
}

TEST(PresetTest, PaperPresetHasOnlyThePapersTerms) {
  const ik::ControllerOptions p = ik::ControllerOptions::Paper();
  EXPECT_EQ(p.security_margin, 0.0);   // μ = 0: the damper of eq. (5) as printed
  EXPECT_EQ(p.activation_blend, 0.0);  // hard activation at d_i
  EXPECT_TRUE(std::isinf(p.joint_damper.max_acceleration));  // no acceleration limit
  EXPECT_EQ(p.max_feedback_speed, 0.0);                      // 0: no cap
  EXPECT_EQ(p.max_feedback_rate, 0.0);
  EXPECT_EQ(p.Parameter("manipulability_floor"), 0.0);  // no floor row
  EXPECT_EQ(p.joint_weight, 1.0);                       // Q = I
  EXPECT_EQ(p.dt, 0.01);                                // T = 0.01 s
  std::string error;
  EXPECT_TRUE(p.IsValid(7, &error)) << error;
}

TEST(PresetTest, ReflexPresetIsTodaysDefaults) {
  const ik::ControllerOptions r = ik::ControllerOptions::Reflex();
  const ik::ControllerOptions d;
  EXPECT_EQ(r.security_margin, d.security_margin);
  EXPECT_EQ(r.activation_blend, d.activation_blend);
  EXPECT_EQ(r.joint_damper.max_acceleration, d.joint_damper.max_acceleration);
  EXPECT_EQ(r.max_feedback_speed, d.max_feedback_speed);
  EXPECT_GT(r.security_margin, 0.0);  // the two presets really differ
  EXPECT_GT(r.activation_blend, 0.0);
  EXPECT_TRUE(std::isfinite(r.joint_damper.max_acceleration));
}

TEST(PresetTest, KeySelectsThePresetAndExplicitKeysOverrideIt) {
  auto s = Load(kHeader + "controller:\n  preset: paper\n  security_margin: 0.002\n");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].preset, "paper");
  EXPECT_EQ(s[0].controller.security_margin, 0.002);  // overridden
  EXPECT_EQ(s[0].controller.activation_blend, 0.0);   // from the preset
  EXPECT_TRUE(std::isinf(s[0].controller.joint_damper.max_acceleration));
  // The default is reflex.
  s = Load(kHeader);
  EXPECT_EQ(s[0].preset, "reflex");
  EXPECT_EQ(s[0].controller.activation_blend, ik::ControllerOptions().activation_blend);
}

TEST(PresetTest, PresetCanBeSwept) {
  const auto s = Load(kHeader + "controller:\n  preset: [paper, reflex]\n  alpha: [0, 5000]\n");
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].run, "preset_paper-alpha_0");
  EXPECT_EQ(s[0].preset, "paper");
  EXPECT_EQ(s[3].run, "preset_reflex-alpha_5000");
  EXPECT_EQ(s[3].preset, "reflex");
  EXPECT_EQ(s[3].controller.alpha, 5000.0);
  EXPECT_EQ(s[0].controller.security_margin, 0.0);
  EXPECT_EQ(s[3].controller.security_margin, ik::ControllerOptions().security_margin);
}

TEST(PresetTest, UnknownPresetIsRefusedWithItsPlace) {
  try {
    Load(kHeader + "controller:\n  preset: papr\n");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("test.yaml:8:", 0), 0u) << m;
    EXPECT_NE(m.find("controller.preset"), std::string::npos) << m;
    EXPECT_NE(m.find("paper"), std::string::npos) << m;
    EXPECT_NE(m.find("reflex"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace reflex::scenarios
