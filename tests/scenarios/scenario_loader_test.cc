#include "scenarios/scenario_loader.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/limits.h"
#include "engine/simulator.h"
#include "ik/errors.h"

namespace reflex::scenarios {
namespace {

using engine::Scenario;

const std::string kBaxterDir = std::string(REFLEX_ASSET_DIR) + "/baxter";
const std::string kDataDir = REFLEX_SCENARIO_TEST_DATA;

// The smallest valid file (paths relative to assets/baxter, the base_dir of Load()).
const std::string kHeader =
    "robot:\n"
    "  urdf: baxter.urdf\n"
    "  manipulability_reference: left_arm_manipulability.yaml\n"
    "initial:\n"
    "  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]\n"
    "duration: 5.0\n";

std::vector<Scenario> Load(const std::string& text) {
  return LoadScenarioFromString(text, "test.yaml", kBaxterDir);
}

// 1-based line of the first line of `text` that contains `marker`.
int LineOf(const std::string& text, const std::string& marker) {
  const auto at = text.find(marker);
  EXPECT_NE(at, std::string::npos) << marker;
  int line = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

// The message of the InputError that loading `text` throws ("" if none).
std::string ErrorOf(const std::string& text) {
  try {
    Load(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

// Expects an error at the line of `marker` that names `path` (and says what is expected).
void ExpectError(const std::string& text, const std::string& marker, const std::string& path,
                 const std::string& detail = "") {
  const std::string message = ErrorOf(text);
  const std::string where = "test.yaml:" + std::to_string(LineOf(text, marker)) + ":";
  EXPECT_EQ(message.rfind(where, 0), 0u) << message << "\nexpected to start with " << where;
  EXPECT_NE(message.find(": error: " + path), std::string::npos) << message;
  EXPECT_NE(message.find("expected"), std::string::npos) << message;
  if (!detail.empty()) {
    EXPECT_NE(message.find(detail), std::string::npos) << message;
  }
}

TEST(ScenarioLoaderTest, CompleteFileParsesIntoTheStruct) {
  const std::string path = kDataDir + "/complete.yaml";
  const std::vector<Scenario> runs = LoadScenarioFile(path);
  ASSERT_EQ(runs.size(), 1u);
  const Scenario& s = runs[0];
  EXPECT_EQ(s.name, "paper_s1");
  EXPECT_EQ(s.run, "default");
  EXPECT_EQ(s.title, "Scenario 1 of the paper");
  EXPECT_EQ(s.description, "The left hand rises by 0.2 m while a ball passes by.\n");
  EXPECT_EQ(s.family, "paper_scenario_1");
  EXPECT_EQ(s.source, path);
  EXPECT_NE(s.urdf.find("assets/baxter/baxter.urdf"), std::string::npos) << s.urdf;
  EXPECT_EQ(s.base_link, "base");
  EXPECT_EQ(s.tip_link, "left_hand");
  ASSERT_EQ(s.fixed_joints.size(), 2u);
  EXPECT_EQ(s.fixed_joints.at("right_s0"), -0.5);
  EXPECT_EQ(s.fixed_joints.at("head_pan"), 0.0);
  EXPECT_TRUE(s.self_collision);
  EXPECT_NEAR(s.m_max, 0.26721475833496855, 1e-15);  // The translation estimate.
  EXPECT_EQ(s.controller.m_max, s.m_max);
  ASSERT_EQ(s.q0.size(), 7);
  EXPECT_EQ(s.q0(1), -0.55);
  ASSERT_EQ(s.qdot0.size(), 7);
  EXPECT_EQ(s.qdot0(6), 0.1);

  EXPECT_EQ(s.path.scaling, engine::TimeScaling::kQuintic);
  ASSERT_EQ(s.path.waypoints.size(), 2u);
  EXPECT_EQ(s.path.waypoints[0].time, 4.0);
  EXPECT_TRUE(s.path.waypoints[0].relative);
  EXPECT_EQ(s.path.waypoints[0].position, Eigen::Vector3d(0, 0, 0.2));
  EXPECT_EQ(s.path.waypoints[0].rotation, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_FALSE(s.path.waypoints[1].relative);
  EXPECT_EQ(s.path.waypoints[1].position, Eigen::Vector3d(0.7, 0.3, 0.4));
  EXPECT_EQ(s.duration, 7.0);

  ASSERT_EQ(s.obstacles.size(), 6u);
  EXPECT_EQ(s.obstacles[0].name, "ball");
  EXPECT_EQ(s.obstacles[0].radius, 0.08);
  EXPECT_EQ(s.obstacles[0].rgba, Eigen::Vector4d(0.1, 0.2, 0.3, 1.0));
  EXPECT_EQ(s.obstacles[0].StateAt(3.0).p_BSo, Eigen::Vector3d(0.8, 0.3, 0.3));
  EXPECT_EQ(s.obstacles[1].rgba, Eigen::Vector4d(0.9, 0.2, 0.2, 0.5));
  const double y = 0.2 + 0.1 * std::sin(2 * M_PI * 0.5 * 1.0 + 0.25);
  EXPECT_NEAR(s.obstacles[1].StateAt(1.0).p_BSo.y(), y, 1e-12);
  EXPECT_NEAR((s.obstacles[2].StateAt(0.7).p_BSo - Eigen::Vector3d(0.7, 0.2, 0.3)).norm(), 0.2,
              1e-12);
  EXPECT_NEAR((s.obstacles[3].StateAt(1.0).p_BSo - Eigen::Vector3d(1, 0.5, 0)).norm(), 0, 1e-12);
  EXPECT_EQ(s.obstacles[4].StateAt(0.0).p_BSo, Eigen::Vector3d(1.2, 0.5, 0.3));
  EXPECT_NEAR((s.obstacles[5].StateAt(1.5).p_BSo - Eigen::Vector3d(1, 0.9, 1)).norm(), 0, 1e-12);

  const ik::ControllerOptions& c = s.controller;
  EXPECT_EQ(c.dt, 0.005);
  EXPECT_EQ(c.alpha, 5000);
  EXPECT_EQ(c.epsilon, 1);
  EXPECT_EQ(c.derivatives, ik::DerivativeMethod::kFiniteDifference);
  EXPECT_EQ(c.manipulability.rows, ik::ManipulabilityRows::kTranslation);
  EXPECT_EQ(c.joint_weight, 2);
  EXPECT_EQ(c.position_gain, 10);
  EXPECT_EQ(c.orientation_gain, 12);
  EXPECT_EQ(c.influence_distance, 0.2);
  EXPECT_EQ(c.security_distance, 0.04);
  EXPECT_EQ(c.security_margin, 0.0005);
  EXPECT_EQ(c.collision_gain, 0.6);
  EXPECT_EQ(c.activation_blend, 0.3);
  EXPECT_EQ(c.max_collision_rows, 30);
  EXPECT_EQ(c.Parameter("manipulability_floor"), 0.01);
  EXPECT_EQ(c.Parameter("floor_gain"), 0.4);
  EXPECT_EQ(c.Parameter("hand_speed_cap"), 0.3);
  EXPECT_EQ(c.Parameter("hand_angular_speed_cap"), 0.9);
  EXPECT_EQ(c.min_hessian_eigenvalue, 0.002);
  EXPECT_EQ(c.violation_weight, 1e5);
  EXPECT_FALSE(s.obstacle_avoidance);
  EXPECT_EQ(c.joint_damper.influence, 0.2);
  EXPECT_EQ(c.joint_damper.security, 0.03);
  EXPECT_EQ(c.joint_damper.gain, 1.5);
  EXPECT_EQ(c.joint_damper.max_acceleration, 50);
  EXPECT_TRUE(c.relaxation.enabled);
  EXPECT_EQ(c.relaxation.stiffness.q_high, 1e5);
  EXPECT_EQ(c.relaxation.stiffness.q_low, 20);
  EXPECT_EQ(c.relaxation.stiffness.t_rho, 0.5);
  EXPECT_EQ(c.relaxation.stiffness.t_final, 5.5);
  EXPECT_EQ(c.relaxation.delta_lower(3), -0.3);
  EXPECT_EQ(c.relaxation.delta_upper(0), 0.2);
  EXPECT_EQ(c.qp.max_iterations, 500);

  EXPECT_EQ(s.plant, engine::plant::PlantKind::kSeriesElastic);
  EXPECT_EQ(s.plant_options.servo, engine::plant::ServoMode::kZeroTorque);
  EXPECT_EQ(s.plant_options.servo_time_constant, 0.01);
  EXPECT_EQ(s.plant_options.cvode.relative_tolerance, 1e-6);
  EXPECT_EQ(s.plant_options.cvode.absolute_tolerance, 1e-8);
  EXPECT_EQ(s.plant_options.cvode.max_steps, 2000);
  EXPECT_EQ(s.plant_options.num_step_samples, 10);
  EXPECT_FALSE(s.plant_options.joint_losses);
  EXPECT_FALSE(s.plant_options.clip_to_effort_limits);
  EXPECT_EQ(s.series_elastic.spring_damping_ratio, 0.7);
  EXPECT_EQ(s.safety_substeps, 20);

  ASSERT_EQ(s.faults.size(), 4u);
  EXPECT_EQ(s.faults[0].kind, engine::FaultSpec::Kind::kNonFiniteMeasurement);
  EXPECT_EQ(s.faults[0].ticks, 3);
  EXPECT_EQ(s.faults[1].kind, engine::FaultSpec::Kind::kFrozenSensor);
  EXPECT_EQ(s.faults[1].ticks, 1);
  EXPECT_EQ(s.faults[2].kind, engine::FaultSpec::Kind::kQpIterationLimit);
  EXPECT_EQ(s.faults[3].kind, engine::FaultSpec::Kind::kObstacleJump);
  EXPECT_EQ(s.faults[3].time, 3.0);
  EXPECT_EQ(s.faults[3].obstacle, 2);
  EXPECT_EQ(s.faults[3].offset, Eigen::Vector3d(0, 0, 0.1));

  EXPECT_FALSE(s.output.key_frames);
  EXPECT_EQ(s.output.frame_times, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(s.output.film_strip, 6);
  EXPECT_EQ(s.output.video_fps, 25);
  EXPECT_EQ(s.output.camera, "side");
  EXPECT_EQ(s.output.width, 800);
  EXPECT_EQ(s.output.height, 600);
  EXPECT_FALSE(s.output.show_shells);
}

TEST(ScenarioLoaderTest, DefaultsAreTheStructDefaults) {
  const std::vector<Scenario> runs = Load(kHeader);
  ASSERT_EQ(runs.size(), 1u);
  const Scenario& s = runs[0];
  const Scenario d;
  const ik::ControllerOptions dc;
  EXPECT_EQ(s.name, "test");  // The stem of the source name.
  EXPECT_EQ(s.run, "default");
  EXPECT_EQ(s.source, "test.yaml");
  // Without robot.base and robot.tip, the chain is the manipulability reference's.
  EXPECT_TRUE(d.base_link.empty());
  EXPECT_TRUE(d.tip_link.empty());
  EXPECT_EQ(s.base_link, "base");
  EXPECT_EQ(s.tip_link, "left_hand");
  EXPECT_TRUE(s.fixed_joints.empty());
  EXPECT_FALSE(s.self_collision);
  EXPECT_NEAR(s.m_max, 0.14017060321863059, 1e-15);  // The estimate for all six rows.
  EXPECT_EQ(s.qdot0.size(), 0);
  EXPECT_EQ(s.path.scaling, engine::TimeScaling::kCubic);
  EXPECT_TRUE(s.path.waypoints.empty());
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_EQ(s.controller.dt, dc.dt);
  EXPECT_EQ(s.controller.alpha, dc.alpha);
  EXPECT_EQ(s.controller.epsilon, dc.epsilon);
  EXPECT_EQ(s.controller.influence_distance, dc.influence_distance);
  EXPECT_EQ(s.controller.security_distance, dc.security_distance);
  EXPECT_EQ(s.controller.joint_damper.max_acceleration, dc.joint_damper.max_acceleration);
  EXPECT_FALSE(s.controller.relaxation.enabled);
  EXPECT_EQ(s.controller.qp.max_iterations, dc.qp.max_iterations);
  EXPECT_TRUE(s.obstacle_avoidance);
  EXPECT_EQ(s.plant, engine::plant::PlantKind::kKinematic);
  EXPECT_EQ(s.plant_options.servo, engine::plant::ServoMode::kGravityCompensatedPd);
  EXPECT_EQ(s.plant_options.num_step_samples, 20);
  EXPECT_EQ(s.safety_substeps, 10);
  EXPECT_TRUE(s.faults.empty());
  EXPECT_TRUE(s.output.key_frames);
  EXPECT_EQ(s.output.camera, "three_quarter");
  EXPECT_EQ(s.output.width, 640);
  EXPECT_EQ(s.output.height, 480);
  EXPECT_TRUE(s.output.show_shells);
}

TEST(ScenarioLoaderTest, RelaxationFinalTimeDefaultsToTheLastWaypoint) {
  const std::string waypoints =
      "path:\n  waypoints:\n    - {time: 2.0, offset: [0, 0, 0.1]}\n"
      "    - {time: 3.5, offset: [0, 0, 0.2]}\n";
  EXPECT_EQ(Load(kHeader + waypoints)[0].controller.relaxation.stiffness.t_final, 3.5);
  EXPECT_EQ(Load(kHeader)[0].controller.relaxation.stiffness.t_final, 5.0);  // duration
  EXPECT_EQ(Load(kHeader + waypoints + "controller: {relaxation: {t_final: 4.5}}\n")[0]
                .controller.relaxation.stiffness.t_final,
            4.5);
}

// delta_upper alone mirrors into delta_lower (one key sweeps symmetric bounds); both given stay
// as given.
TEST(ScenarioLoaderTest, DeltaUpperAloneGivesSymmetricBounds) {
  const ik::RelaxationOptions r =
      Load(kHeader +
           "controller: {relaxation: {delta_upper: [0.02, 0.02, 0.02, 0.04, 0.04, 0.04]}}\n")[0]
          .controller.relaxation;
  EXPECT_EQ(r.delta_upper(0), 0.02);
  EXPECT_EQ(r.delta_lower(0), -0.02);
  EXPECT_EQ(r.delta_lower(5), -0.04);
  const ik::RelaxationOptions both =
      Load(kHeader +
           "controller: {relaxation: {delta_lower: [-0.1, -0.1, -0.1, -0.2, -0.2, -0.2], "
           "delta_upper: [0.02, 0.02, 0.02, 0.04, 0.04, 0.04]}}\n")[0]
          .controller.relaxation;
  EXPECT_EQ(both.delta_lower(0), -0.1);
  EXPECT_EQ(both.delta_upper(0), 0.02);
}

TEST(ScenarioLoaderTest, YamlSyntaxErrorHasItsPosition) {
  const std::string text = kHeader + "controller:\n  alpha: [1, 2\n";
  const std::string message = ErrorOf(text);
  EXPECT_EQ(message.rfind("test.yaml:", 0), 0u) << message;
  EXPECT_NE(message.find("YAML syntax error"), std::string::npos) << message;
}

TEST(ScenarioLoaderTest, UnknownKeyListsTheAllowedKeysAndSuggests) {
  const std::string text = kHeader + "controller:\n  alpah: 5000\n";
  ExpectError(text, "alpah", "controller.alpah", "did you mean 'alpha'?");
  EXPECT_NE(ErrorOf(text).find("period, alpha, epsilon"), std::string::npos);
  // The allowed keys include every constraint kind's parameters, from their registry.
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    EXPECT_NE(ErrorOf(text).find(std::string(", ") + p->key + ","), std::string::npos) << p->key;
  }
  ExpectError(kHeader + "controller:\n  hand_angular_sped_cap: 1\n", "hand_angular_sped_cap",
              "controller.hand_angular_sped_cap", "did you mean 'hand_angular_speed_cap'?");
  ExpectError(kHeader + "obstacle:\n  - {}\n", "obstacle:", "obstacle",
              "did you mean 'obstacles'?");
}

TEST(ScenarioLoaderTest, MotionKeysDependOnTheType) {
  const std::string text = kHeader +
                           "obstacles:\n  - name: b\n    radius: 0.1\n"
                           "    motion: {type: static, position: [1, 0, 0], velocity: [0, 0, 0]}\n";
  ExpectError(text, "velocity", "obstacles[0].motion.velocity", "for motion type static");
}

TEST(ScenarioLoaderTest, DuplicateKeyIsAnError) {
  const std::string text = kHeader + "controller:\n  alpha: 1\n  epsilon: 0\n  alpha: 2\n";
  ExpectError(text, "alpha: 2", "controller.alpha",
              "duplicate key (first given at line " + std::to_string(LineOf(text, "alpha: 1")));
}

TEST(ScenarioLoaderTest, WrongTypeSaysWhatWasFound) {
  ExpectError(kHeader + "controller:\n  alpha: lots\n", "lots", "controller.alpha",
              "found 'lots'; expected a number");
  ExpectError(kHeader + "controller:\n  alpha: \"5\"\n", "\"5\"", "controller.alpha",
              "found the string '5'");
  ExpectError(kHeader + "plant: {joint_losses: 1}\n", "joint_losses", "plant.joint_losses",
              "expected true or false");
  ExpectError(kHeader + "output: [1, 2]\n", "output:", "output", "found a list");
  ExpectError(kHeader + "path: {scaling: cubc}\n", "cubc", "path.scaling", "did you mean 'cubic'?");
}

TEST(ScenarioLoaderTest, MissingRequiredKeys) {
  ExpectError(
      "robot:\n  urdf: baxter.urdf\n  manipulability_reference: left_arm_manipulability.yaml\n"
      "initial:\n  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]\n",
      "robot:", "duration", "missing required key");
  ExpectError("robot:\n  urdf: baxter.urdf\ninitial: {q: [0, 0, 0, 0, 0, 0, 0]}\nduration: 1\n",
              "urdf:", "robot.manipulability_reference", "missing required key");
  ExpectError(
      "robot:\n  urdf: baxter.urdf\n  manipulability_reference: left_arm_manipulability.yaml\n"
      "initial:\n  qdot: [0, 0, 0, 0, 0, 0, 0]\nduration: 1\n",
      "qdot", "initial.q", "7 joint angles");
  ExpectError(kHeader + "obstacles:\n  - {name: b, motion: {type: static, position: [1, 0, 0]}}\n",
              "name: b", "obstacles[0].radius", "missing required key");
}

TEST(ScenarioLoaderTest, OutOfRangeValues) {
  ExpectError(kHeader + "controller: {period: 0}\n", "period", "controller.period",
              "found 0; expected a finite period > 0 s");
  ExpectError(kHeader + "controller: {alpha: -1}\n", "alpha", "controller.alpha", "found -1");
  ExpectError(kHeader + "controller: {epsilon: 2}\n", "epsilon", "controller.epsilon", "[0, 1]");
  ExpectError(kHeader + "controller:\n  influence_distance: 0.03\n  security_distance: 0.05\n",
              "influence_distance", "controller.influence_distance",
              "found 0.03; expected d_i > d_s (security_distance = 0.05)");
  // Every range of ik::ControllerOptions::IsValid() is reported at its key, with what was found.
  ExpectError(kHeader + "controller: {joint_weight: 0}\n", "joint_weight",
              "controller.joint_weight", "found 0; expected a number > 0");
  ExpectError(kHeader + "controller:\n  floor_gain: 1.5\n", "floor_gain", "controller.floor_gain",
              "found 1.5; expected a number in (0, 1]");
  // The constraint kinds' parameters: their ranges are their schemas' (ik/constraints/).
  ExpectError(kHeader + "controller:\n  alpha: 1\n  hand_speed_cap: -0.1\n", "hand_speed_cap",
              "controller.hand_speed_cap", "found -0.1; expected a number >= 0 m/s (0: no cap)");
  ExpectError(kHeader + "controller:\n  alpha: 1\n  hand_angular_speed_cap: -2\n",
              "hand_angular_speed_cap", "controller.hand_angular_speed_cap",
              "found -2; expected a number >= 0 rad/s (0: no cap)");
  ExpectError(kHeader + "controller:\n  manipulability_floor: -1\n", "manipulability_floor",
              "controller.manipulability_floor", "found -1; expected a number >= 0 (0: no floor)");
  ExpectError(kHeader + "controller:\n  relaxation: {delta_lower: [0, 0, 0, 0, 0, 0.1]}\n",
              "delta_lower", "controller.relaxation.delta_lower", "expected 6 numbers <= 0");
  ExpectError(kHeader + "controller:\n  joint_damper: {gain: -1}\n", "gain",
              "controller.joint_damper", "gain must be positive");
  ExpectError("duration: -2\n" + kHeader.substr(0, kHeader.find("duration")), "duration",
              "duration", "expected a number > 0");
  ExpectError(kHeader + "safety_substeps: 5\n", "safety_substeps", "safety_substeps", "[10, 1000]");
  ExpectError(kHeader + "output: {height: 5000}\n", "height", "output.height", "[1, 4096]");
  ExpectError(kHeader + "output: {width: 99999999999999999999999}\n", "width", "output.width",
              "[1, 4096]");
  ExpectError(kHeader +
                  "obstacles:\n  - name: b\n    radius: 0\n"
                  "    motion: {type: static, position: [1, 0, 0]}\n",
              "radius: 0", "obstacles[0].radius", "expected a number > 0");
  ExpectError(kHeader +
                  "obstacles:\n  - name: b\n    radius: 0.1\n    color: [1, 2, 0]\n"
                  "    motion: {type: static, position: [1, 0, 0]}\n",
              "color", "obstacles[0].color", "[0, 1]");
}

TEST(ScenarioLoaderTest, NonFiniteNumbersAreRejected) {
  ExpectError(kHeader + "controller: {alpha: .nan}\n", "alpha", "controller.alpha",
              "found .nan; expected a finite number");
  ExpectError(kHeader + "controller: {collision_gain: .inf}\n", "collision_gain",
              "controller.collision_gain", "expected a finite number");
  ExpectError(kHeader + "controller: {alpha: 1e999}\n", "alpha", "controller.alpha", "too large");
  // The damper's acceleration limit is disabled by infinity, so .inf is allowed there.
  EXPECT_TRUE(std::isinf(Load(kHeader + "controller: {joint_damper: {max_acceleration: .inf}}\n")[0]
                             .controller.joint_damper.max_acceleration));
}

TEST(ScenarioLoaderTest, InitialJointAnglesAreChecked) {
  std::string text = kHeader;
  text.replace(text.find("0.9, 0.3"), 3, "9.0");
  ExpectError(text, "9.0", "initial.q[3]", "outside the limits of joint left_e1");
  ExpectError(kHeader.substr(0, kHeader.find("  q:")) + "  q: [0, 0, 0]\nduration: 1\n",
              "q:", "initial.q", "found a list of 3 values; expected a list of 7 numbers");
}

TEST(ScenarioLoaderTest, UnknownLinksAndJoints) {
  ExpectError(kHeader +
                  "obstacles:\n  - name: b\n    radius: 0.1\n"
                  "    motion: {type: intruder, position: [1, 0, 0], target: left_hnd, "
                  "speed: 0.1}\n",
              "left_hnd", "obstacles[0].motion.target", "did you mean 'left_hand'?");
  std::string tip = kHeader;
  tip.insert(tip.find("  manipulability"), "  tip: left_hnd\n");
  ExpectError(tip, "left_hnd", "robot.tip", "not a link of the URDF");
  std::string fixed = kHeader;
  fixed.insert(fixed.find("initial"), "  fixed_joints: {left_s0: 0}\n");
  ExpectError(fixed, "left_s0: 0", "robot.fixed_joints.left_s0", "is on the chain");
  fixed = kHeader;
  fixed.insert(fixed.find("initial"), "  fixed_joints: {right_s9: 0}\n");
  ExpectError(fixed, "right_s9", "robot.fixed_joints.right_s9", "not a joint of the URDF");
}

// Any arm: the Panda's chain (panda_link0 -> panda_link8) comes from its manipulability
// reference, as Baxter's does, and so does its m_max; a tip that is not the reference's is
// refused at the reference.
TEST(ScenarioLoaderTest, ThePandasChainComesFromItsReference) {
  const std::string text =
      "robot:\n"
      "  urdf: panda.urdf\n"
      "  manipulability_reference: panda_manipulability.yaml\n"
      "initial:\n"
      "  q: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]\n"
      "duration: 1.0\n";
  const std::string panda_dir = std::string(REFLEX_ASSET_DIR) + "/panda";
  const std::vector<Scenario> runs = LoadScenarioFromString(text, "panda.yaml", panda_dir);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].base_link, "panda_link0");
  EXPECT_EQ(runs[0].tip_link, "panda_link8");
  EXPECT_NEAR(runs[0].m_max, 0.13170079049606817, 1e-15);
  std::string wrong_tip = text;
  wrong_tip.insert(wrong_tip.find("  manipulability_reference"), "  tip: panda_link7\n");
  try {
    LoadScenarioFromString(wrong_tip, "panda.yaml", panda_dir);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("robot.manipulability_reference"), std::string::npos) << message;
    EXPECT_NE(message.find("panda_link8"), std::string::npos) << message;
  }
}

TEST(ScenarioLoaderTest, MissingFiles) {
  std::string urdf = kHeader;
  urdf.replace(urdf.find("baxter.urdf"), 11, "nope.urdf");
  ExpectError(urdf, "nope.urdf", "robot.urdf", "does not exist");
  std::string reference = kHeader;
  reference.replace(reference.find("left_arm_manipulability.yaml"), 28, "nope.yaml");
  ExpectError(reference, "nope.yaml", "robot.manipulability_reference", "does not exist");
  // A path that names a folder is called a folder, not a missing file.
  std::string folder = kHeader;
  folder.replace(folder.find("baxter.urdf"), 11, ".");
  ExpectError(folder, "urdf:", "robot.urdf", "is a folder, not a file");
  try {
    LoadScenarioFile(kDataDir + "/does_not_exist.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml: error:"), std::string::npos);
  }
}

TEST(ScenarioLoaderTest, UrdfModelErrorKeepsItsMessageBehindTheScenarioPosition) {
  const std::string text =
      "robot:\n  urdf: broken.urdf\n  manipulability_reference: ok.yaml\n"
      "initial: {q: [0]}\nduration: 1\n";
  try {
    LoadScenarioFromString(text, "test.yaml", kDataDir);
    ADD_FAILURE() << "no error";
  } catch (const ModelError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("test.yaml:2:9: error: robot.urdf: ", 0), 0u) << message;
    EXPECT_NE(message.find("broken.urdf"), std::string::npos) << message;
  }
}

TEST(ScenarioLoaderTest, ControllerIsValidIsReportedAtTheKeyOfTheField) {
  // Each value is in range on its own, but ξ·T > d_i − d_s: reported at collision_gain.
  const std::string text = kHeader +
                           "controller:\n  period: 0.1\n  collision_gain: 2\n"
                           "  position_gain: 5\n  orientation_gain: 5\n";
  ExpectError(text, "collision_gain", "controller.collision_gain", "collision_gain * dt");
  // The stiffness profile of an enabled relaxation needs 2·T_ρ ≤ T_f: reported at relaxation.
  ExpectError(kHeader + "controller:\n  relaxation: {enabled: true, t_rho: 3}\n", "relaxation",
              "controller.relaxation", "t_rho");
}

TEST(ScenarioLoaderTest, ObstacleValidationIsReportedAtTheObstacle) {
  const std::string text = kHeader +
                           "obstacles:\n  - name: ok\n    radius: 0.1\n"
                           "    motion: {type: static, position: [1, 0, 0]}\n"
                           "  - name: flat\n    radius: 0.1\n"
                           "    motion: {type: oscillation, centre: [1, 0, 0], axis: [0, 0, 0], "
                           "amplitude: 0.1, frequency: 1}\n";
  ExpectError(text, "name: flat", "obstacles[1]", "axis");
  ExpectError(kHeader +
                  "obstacles:\n  - name: w\n    radius: 0.1\n"
                  "    motion: {type: waypoints, times: [0, 1], positions: [[0, 0, 0]]}\n",
              "positions", "obstacles[0].motion.positions", "one position per time");
}

TEST(ScenarioLoaderTest, PathAndFaultChecks) {
  ExpectError(kHeader +
                  "path:\n  waypoints:\n    - {time: 2, offset: [0, 0, 0]}\n"
                  "    - {time: 1, offset: [0, 0, 0]}\n",
              "time: 1", "path.waypoints[1].time", "strictly increasing");
  ExpectError(kHeader +
                  "path:\n  waypoints:\n    - {time: 2, offset: [0, 0, 0], "
                  "position: [0, 0, 0]}\n",
              "time: 2", "path.waypoints[0].position", "exactly one");
  ExpectError(kHeader + "faults:\n  - {type: obstacle_jump, obstacle: ghost, offset: [0, 0, 1]}\n",
              "ghost", "faults[0].obstacle", "not an obstacle");
  ExpectError(kHeader + "faults:\n  - {type: frozen_sensor, ticks: 0}\n", "ticks",
              "faults[0].ticks", "[1, 1000000]");
}

// Every limit the Simulator checks is found at load time, at the key's line, with the fix
// (engine/limits.h): the examples of issue 13, which used to load and then fail in the
// Simulator with no position (or, for 10^7 ticks, end in std::bad_alloc).
TEST(ScenarioLoaderTest, LimitsOfTheSimulatorAreCheckedAtLoadTime) {
  const std::string head = kHeader.substr(0, kHeader.find("duration"));
  // Shorter than one tick (T = 0.01 s: 0.004 s rounds to 0 ticks).
  ExpectError(head + "duration: 0.004\n", "duration", "duration",
              "shorter than half a control period");
  // Longer than kMaxTicks (10^7 ticks here).
  ExpectError(head + "duration: 100000\n", "duration", "duration",
              "at most " + std::to_string(engine::kMaxTicks) + " ticks");
  // A long duration is also refused through a longer period... and accepted once it fits.
  EXPECT_EQ(Load(head + "duration: 1000\ncontroller: {period: 0.01}\n").size(), 1u);
  // safety_substeps between 1001 and 10000 (the loader used to allow 10000).
  ExpectError(kHeader + "safety_substeps: 1001\n", "safety_substeps", "safety_substeps",
              "[10, 1000]");
  // 4097 obstacles (the list limit is 10000, the Simulator's 4096).
  {
    std::string text = kHeader + "obstacles:\n";
    for (int i = 0; i <= engine::kMaxObstacles; ++i) {
      text += "  - {name: o" + std::to_string(i) +
              ", radius: 0.01, motion: {type: static, position: [5, " + std::to_string(i) +
              ", 0]}}\n";
    }
    // At the list's value (its first item).
    ExpectError(text, "  - {name: o0,", "obstacles", "at most 4096");
  }
  // An obstacle within d_s of the arm at t = 0 (a 0.4 m sphere at (1, 1, 0) comes within 6 mm of
  // the arm at this q0; 0.45 m overlaps it).
  ExpectError(kHeader +
                  "obstacles:\n  - name: far\n    radius: 0.05\n"
                  "    motion: {type: static, position: [3, 3, 3]}\n"
                  "  - name: touching\n    radius: 0.45\n"
                  "    motion: {type: static, position: [1, 1, 0]}\n",
              "name: touching", "obstacles[1]", "within the security distance");
  // A path rotation so large that the reference would be NaN (|r|² overflows above ~1e154).
  ExpectError(kHeader +
                  "path:\n  waypoints:\n    - {time: 1, offset: [0, 0, 0]}\n"
                  "    - {time: 2, offset: [0, 0, 0], rotation: [2e154, 0, 0]}\n",
              "2e154", "path.waypoints[1].rotation", "at most 1000 rad");
  ExpectError(kHeader + "path:\n  waypoints:\n    - {time: 1, offset: [1e200, 0, 0]}\n", "1e200",
              "path.waypoints[0].offset", "at most 1000 m");
  // A swept value names its run and the list item.
  ExpectError(kHeader + "safety_substeps: [10, 2000]\n", "safety_substeps", "safety_substeps",
              "[10, 1000]");
}

// What the loader accepts, the Simulator constructs: every limit is the same (a scenario that
// loads, runs). Checked on values at both sides of each limit.
TEST(ScenarioLoaderTest, WhatLoadsConstructs) {
  const std::string head = kHeader.substr(0, kHeader.find("duration"));
  for (const std::string& extra :
       {std::string("duration: 0.005\n"), std::string("duration: 0.01\nsafety_substeps: 10\n"),
        std::string("duration: 0.02\nsafety_substeps: 1000\n"),
        std::string("duration: 0.02\npath:\n  waypoints:\n    - {time: 0.01, offset: [0, 0, "
                    "0.001], rotation: [0, 0, 999]}\n")}) {
    const std::vector<Scenario> runs = Load(head + extra);
    ASSERT_EQ(runs.size(), 1u) << extra;
    EXPECT_NO_THROW(engine::Simulator(runs[0]).Run()) << extra;
  }
}

TEST(ScenarioLoaderTest, ProductSweepExpandsEveryCombination) {
  const std::string text = kHeader + "controller:\n  alpha: [0, 5000]\n  epsilon: [0, 1]\n";
  const std::vector<Scenario> runs = Load(text);
  ASSERT_EQ(runs.size(), 4u);
  const std::vector<std::string> names = {"alpha_0-epsilon_0", "alpha_0-epsilon_1",
                                          "alpha_5000-epsilon_0", "alpha_5000-epsilon_1"};
  const std::vector<double> alpha = {0, 0, 5000, 5000};
  const std::vector<double> epsilon = {0, 1, 0, 1};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].run, names[i]);
    EXPECT_EQ(runs[i].name, "test");
    EXPECT_EQ(runs[i].controller.alpha, alpha[i]);
    EXPECT_EQ(runs[i].controller.epsilon, epsilon[i]);
  }
}

TEST(ScenarioLoaderTest, AConstraintKindsParameterIsReadAndSweptLikeAnyKey) {
  // Not given: the kind's default, and nothing set in the store.
  const std::vector<Scenario> plain = Load(kHeader);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].controller.Parameter("hand_angular_speed_cap"), 0.0);
  EXPECT_TRUE(plain[0].controller.parameters.values().empty());
  const std::string text = kHeader + "controller:\n  hand_angular_speed_cap: [0, 0.5]\n";
  const std::vector<Scenario> runs = Load(text);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].run, "hand_angular_speed_cap_0");
  EXPECT_EQ(runs[1].run, "hand_angular_speed_cap_0.5");
  EXPECT_EQ(runs[0].controller.Parameter("hand_angular_speed_cap"), 0.0);
  EXPECT_EQ(runs[1].controller.Parameter("hand_angular_speed_cap"), 0.5);
  ExpectError(kHeader + "controller:\n  hand_angular_speed_cap: fast\n", "fast",
              "controller.hand_angular_speed_cap", "found 'fast'");
}

TEST(ScenarioLoaderTest, ZipSweepPairsTheLists) {
  const std::string text = kHeader +
                           "sweep: zip\ncontroller:\n  alpha: [0, 1000, 5000]\n"
                           "plant: {type: [kinematic, rigid, series_elastic]}\n";
  const std::vector<Scenario> runs = Load(text);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].run, "alpha_0-type_kinematic");
  EXPECT_EQ(runs[2].run, "alpha_5000-type_series_elastic");
  EXPECT_EQ(runs[1].controller.alpha, 1000);
  EXPECT_EQ(runs[1].plant, engine::plant::PlantKind::kRigid);
  EXPECT_EQ(runs[2].plant, engine::plant::PlantKind::kSeriesElastic);
}

TEST(ScenarioLoaderTest, ZipSweepOfUnequalListsFailsAtTheShorterOne) {
  const std::string text = kHeader +
                           "sweep: zip\ncontroller:\n  alpha: [0, 1000, 5000]\n"
                           "  epsilon: [0, 1]\n";
  ExpectError(text, "epsilon", "controller.epsilon", "has 2 values but controller.alpha");
}

TEST(ScenarioLoaderTest, BooleanSweepIsNamedOnOff) {
  const std::string text =
      kHeader +
      "controller:\n  relaxation: {enabled: [false, true]}\n  obstacle_avoidance: "
      "[true, false]\n";
  const std::vector<Scenario> runs = Load(text);
  ASSERT_EQ(runs.size(), 4u);
  // File order: relaxation.enabled first, so it varies slowest.
  EXPECT_EQ(runs[0].run, "relaxation_off-obstacle_avoidance_on");
  EXPECT_EQ(runs[1].run, "relaxation_off-obstacle_avoidance_off");
  EXPECT_EQ(runs[2].run, "relaxation_on-obstacle_avoidance_on");
  EXPECT_FALSE(runs[1].obstacle_avoidance);
  EXPECT_TRUE(runs[2].controller.relaxation.enabled);
  EXPECT_FALSE(runs[1].controller.relaxation.enabled);
}

TEST(ScenarioLoaderTest, VectorFieldIsSweptByAListOfLists) {
  const std::string text = kHeader +
                           "path:\n  waypoints:\n"
                           "    - {time: 4.0, offset: [[0, 0, 0.2], [0, -0.1, 0.1]]}\n";
  const std::vector<Scenario> runs = Load(text);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].run, "offset_0_0_0.2");
  EXPECT_EQ(runs[1].run, "offset_0_m0.1_0.1");
  EXPECT_EQ(runs[1].path.waypoints[0].position, Eigen::Vector3d(0, -0.1, 0.1));
  // A long vector is named by its index in the sweep.
  std::string q = kHeader;
  const std::string q_text = "[0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]";
  q.replace(q.find(q_text), q_text.size(),
            "[[0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2], [0, 0, 0, 0, 0, 0, 0]]");
  const std::vector<Scenario> q_runs = Load(q);
  ASSERT_EQ(q_runs.size(), 2u);
  EXPECT_EQ(q_runs[1].run, "q_2");
  EXPECT_EQ(q_runs[1].q0, Eigen::VectorXd::Zero(7));
}

TEST(ScenarioLoaderTest, SweepErrors) {
  ExpectError(kHeader + "controller:\n  alpha: [0, 1, 0]\n", "alpha", "controller.alpha[2]",
              "repeats value 1");
  ExpectError(kHeader + "controller:\n  alpha: []\n", "alpha", "controller.alpha", "empty list");
  // A swept value out of range: at the value, naming the run.
  ExpectError(kHeader + "controller:\n  alpha: [0, -1]\n", "alpha", "controller.alpha",
              "found -1; expected a finite number >= 0 [run alpha_m1]");
  ExpectError(kHeader + "name: [a, b]\n", "name", "name", "cannot be swept");
  ExpectError(kHeader +
                  "controller:\n  alpha: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n"
                  "  epsilon: [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]\n"
                  "  joint_weight: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n",
              "joint_weight", "controller.joint_weight", "at most 256");
}

TEST(ScenarioLoaderTest, SameLeafKeyInTwoSweepsUsesTheFullPath) {
  const std::string text = kHeader +
                           "obstacles:\n"
                           "  - {name: a, radius: [0.1, 0.2], motion: {type: static, "
                           "position: [1, 0, 0]}}\n"
                           "  - {name: b, radius: [0.3, 0.4], motion: {type: static, "
                           "position: [1, 1.5, 0]}}\n";
  const std::vector<Scenario> runs = Load(text);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[1].run, "obstacles.0.radius_0.1-obstacles.1.radius_0.4");
  EXPECT_EQ(runs[1].obstacles[1].radius, 0.4);
}

TEST(ScenarioLoaderTest, HostileInputOnlyThrowsReflexErrors) {
  const std::vector<std::string> inputs = {
      "",
      "just a string",
      "- 1\n- 2\n",
      std::string(5000, '[') + std::string(5000, ']'),
      "a: &x [*x]\n",
      kHeader + "controller: &c {alpha: *c}\n",
      kHeader + "initial: &q {q: *q}\n",
      kHeader + "output: {width: -99999999999999999999}\n",
      kHeader + "? [a, b]\n: 1\n",
      kHeader + "---\nname: second\n",
      "robot: {urdf: /dev/null, manipulability_reference: /dev/null}\n",
      kHeader + "obstacles: [[[[[]]]]]\n",
      kHeader + "\t\x01\x02\xff: 3\n",
      kHeader + "controller: {max_collision_rows: 1e3}\n",
      [] {
        std::string deep;
        for (int i = 0; i < 3000; ++i)
          deep += std::string(static_cast<std::size_t>(i), ' ') + "-\n";
        return deep;
      }(),
      std::string(100000, '{'),
      kHeader + "controller: {alpha: " + std::string(150, '[') + "1" + std::string(150, ']') +
          "}\n",
      kHeader + std::string(500, ' ') + "- x\n",
      // Aliases that multiply a long list: stopped by the budget of values, not by memory.
      [] {
        std::string positions = "[";
        for (int i = 0; i < 10000; ++i) positions += "[0, 0, 0],";
        positions.back() = ']';
        std::string times = "[";
        for (int i = 0; i < 10000; ++i) times += std::to_string(i) + ",";
        times.back() = ']';
        std::string text = kHeader + "obstacles:\n  - name: o0\n    radius: 0.1\n" +
                           "    motion: &m {type: waypoints, times: " + times +
                           ", positions: " + positions + "}\n";
        for (int i = 1; i < 400; ++i) {
          text += "  - {name: o" + std::to_string(i) + ", radius: 0.1, motion: *m}\n";
        }
        return text;
      }(),
  };
  for (const auto& text : inputs) {
    try {
      Load(text);
      ADD_FAILURE() << "accepted:\n" << text.substr(0, 200);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
    }
  }
}

// A deterministic mutation run over the complete file (the fuzz target does this at scale):
// every result is a success or a reflex error naming the file.
TEST(ScenarioLoaderTest, MutatedFilesOnlyThrowReflexErrors) {
  std::string original;
  {
    std::ifstream in(kDataDir + "/complete.yaml");
    std::stringstream buffer;
    buffer << in.rdbuf();
    original = buffer.str();
  }
  ASSERT_FALSE(original.empty());
  const std::string alphabet = "[]{}:,-&*!|>?#'\"\n\t .0123456789e~abz";
  std::uint64_t state = 12345;
  const auto next = [&state]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::size_t>(state >> 33);
  };
  for (int trial = 0; trial < 200; ++trial) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = next() % text.size();
      switch (next() % 3) {
        case 0:
          text.erase(at, 1 + next() % 8);
          break;
        case 1:
          text.insert(at, 1, alphabet[next() % alphabet.size()]);
          break;
        default:
          text[at] = alphabet[next() % alphabet.size()];
          break;
      }
    }
    try {
      LoadScenarioFromString(text, "mutated.yaml", kDataDir);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("mutated.yaml", 0), 0u) << e.what();
    } catch (const ModelError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("mutated.yaml", 0), 0u) << e.what();
    }
  }
}

// A UTF-8 byte-order mark (as some editors write it) is skipped: the file loads as without it,
// and what follows it is still checked (an indented root after a BOM is refused at line 1).
TEST(ScenarioLoaderTest, Utf8ByteOrderMarkIsSkipped) {
  const std::string bom = "\xEF\xBB\xBF";
  const std::vector<Scenario> plain = Load("name: bom\n" + kHeader);
  const std::vector<Scenario> marked = Load(bom + "name: bom\n" + kHeader);
  ASSERT_EQ(marked.size(), 1u);
  EXPECT_EQ(marked[0].name, "bom");
  EXPECT_EQ(marked[0].duration, plain[0].duration);
  EXPECT_EQ(marked[0].q0, plain[0].q0);
  const std::string message = ErrorOf(bom + "  name: bom\n" + kHeader);
  EXPECT_EQ(message.rfind("test.yaml:1:", 0), 0u) << message;
  EXPECT_NE(message.find("does not start with a key"), std::string::npos) << message;
}

// output.video: auto (the default: a video when an obstacle moves), true or false; the frame rate
// defaults to 25 frames/s and must be > 0 (the video is switched off by video: false).
TEST(ScenarioLoaderTest, OutputVideoIsAutoTrueOrFalseWithAPositiveFrameRate) {
  using Video = engine::OutputSpec::Video;
  const Scenario defaults = Load(kHeader)[0];
  EXPECT_EQ(defaults.output.video, Video::kAuto);
  EXPECT_EQ(defaults.output.video_fps, 25.0);
  EXPECT_EQ(Load(kHeader + "output: {video: true}\n")[0].output.video, Video::kOn);
  EXPECT_EQ(Load(kHeader + "output: {video: false}\n")[0].output.video, Video::kOff);
  EXPECT_EQ(Load(kHeader + "output: {video: auto}\n")[0].output.video, Video::kAuto);
  EXPECT_EQ(Load(kHeader + "output: {video_fps: 12.5}\n")[0].output.video_fps, 12.5);
  ExpectError(kHeader + "output:\n  video: yes please\n", "video: yes", "output.video",
              "expected auto (a video when an obstacle moves), true or false");
  ExpectError(kHeader + "output:\n  video: aut\n", "video: aut", "output.video", "'auto'");
  ExpectError(kHeader + "output:\n  video: [true]\n", "video: [", "output.video", "found a list");
  ExpectError(kHeader + "output:\n  video_fps: 0\n", "video_fps", "output.video_fps",
              "write video: false");
  ExpectError(kHeader + "output:\n  video_fps: 1001\n", "video_fps", "output.video_fps",
              "(0, 1000]");
}

}  // namespace
}  // namespace reflex::scenarios
