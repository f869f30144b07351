// `reflex run --dump-config` and scenarios::DumpScenario: every run of every scenario file in
// scenarios/ is dumped (paths relative to the dump's folder, no absolute path), loaded back and
// compared field by field with the original (load -> dump -> load -> equal), and dumped again
// byte-identical; the registry drives the loader's messages
// and the schema document; the CLI writes one loadable file per run and nothing on bad input.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include "engine/scenario.h"
#include "engine/simulator.h"
#include "ik/errors.h"
#include "scenarios/loader/registry.h"
#include "scenarios/scenario_loader.h"
#include "tests/run_command.h"
#include "world/collision/obstacles.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> ScenarioFiles() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(REFLEX_SCENARIO_DIR)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string Canonical(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// Every field of a run, the controller's and the plant's options included (also those the
// schema does not name: they come from the preset and must come out the same).
void ExpectSameRun(const engine::Scenario& a, const engine::Scenario& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.run, b.run);
  EXPECT_EQ(a.title, b.title);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.family, b.family);
  EXPECT_EQ(Canonical(a.urdf), Canonical(b.urdf));
  EXPECT_EQ(Canonical(a.manipulability_reference), Canonical(b.manipulability_reference));
  EXPECT_EQ(a.base_link, b.base_link);
  EXPECT_EQ(a.tip_link, b.tip_link);
  EXPECT_EQ(a.fixed_joints, b.fixed_joints);
  EXPECT_EQ(a.m_max, b.m_max);
  EXPECT_EQ(a.q0, b.q0);
  EXPECT_EQ(a.qdot0.size(), b.qdot0.size());
  if (a.qdot0.size() == b.qdot0.size()) {
    EXPECT_EQ(a.qdot0, b.qdot0);
  }
  EXPECT_EQ(a.path.scaling, b.path.scaling);
  ASSERT_EQ(a.path.waypoints.size(), b.path.waypoints.size());
  for (std::size_t i = 0; i < a.path.waypoints.size(); ++i) {
    EXPECT_EQ(a.path.waypoints[i].time, b.path.waypoints[i].time);
    EXPECT_EQ(a.path.waypoints[i].position, b.path.waypoints[i].position);
    EXPECT_EQ(a.path.waypoints[i].relative, b.path.waypoints[i].relative);
    EXPECT_EQ(a.path.waypoints[i].rotation, b.path.waypoints[i].rotation);
  }
  EXPECT_EQ(a.duration, b.duration);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_TRUE(a.obstacles[i] == b.obstacles[i]) << "obstacle " << a.obstacles[i].name;
    // The laws built from equal specs move the same way.
    for (const double t : {0.0, 0.37, 1.0, 2.5}) {
      EXPECT_EQ(a.obstacles[i].StateAt(t).p_BSo, b.obstacles[i].StateAt(t).p_BSo);
    }
  }
  EXPECT_EQ(a.self_collision, b.self_collision);
  EXPECT_EQ(a.preset, b.preset);
  const ik::ControllerOptions& c = a.controller;
  const ik::ControllerOptions& d = b.controller;
  EXPECT_EQ(c.dt, d.dt);
  EXPECT_EQ(c.alpha, d.alpha);
  EXPECT_EQ(c.epsilon, d.epsilon);
  EXPECT_EQ(c.derivatives, d.derivatives);
  EXPECT_EQ(c.manipulability.rows, d.manipulability.rows);
  EXPECT_EQ(c.m_max, d.m_max);
  EXPECT_EQ(c.joint_weight, d.joint_weight);
  EXPECT_EQ(c.position_gain, d.position_gain);
  EXPECT_EQ(c.orientation_gain, d.orientation_gain);
  EXPECT_EQ(c.max_feedback_speed, d.max_feedback_speed);
  EXPECT_EQ(c.max_feedback_rate, d.max_feedback_rate);
  EXPECT_EQ(c.joint_damper.influence, d.joint_damper.influence);
  EXPECT_EQ(c.joint_damper.security, d.joint_damper.security);
  EXPECT_EQ(c.joint_damper.gain, d.joint_damper.gain);
  EXPECT_EQ(c.joint_damper.max_acceleration, d.joint_damper.max_acceleration);
  EXPECT_EQ(c.influence_distance, d.influence_distance);
  EXPECT_EQ(c.security_distance, d.security_distance);
  EXPECT_EQ(c.collision_gain, d.collision_gain);
  EXPECT_EQ(c.security_margin, d.security_margin);
  EXPECT_EQ(c.activation_blend, d.activation_blend);
  EXPECT_EQ(c.max_collision_rows, d.max_collision_rows);
  // Every constraint kind's parameters (ik/constraints/registry.cc), and nothing else set.
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    EXPECT_EQ(c.Parameter(p->key), d.Parameter(p->key)) << p->key;
  }
  for (const auto& [key, value] : d.parameters.values()) {
    EXPECT_NE(ik::constraints::FindParameter(key), nullptr) << key;
    EXPECT_EQ(c.Parameter(key), value) << key;
  }
  EXPECT_EQ(c.relaxation.enabled, d.relaxation.enabled);
  EXPECT_EQ(c.relaxation.stiffness.q_high, d.relaxation.stiffness.q_high);
  EXPECT_EQ(c.relaxation.stiffness.q_low, d.relaxation.stiffness.q_low);
  EXPECT_EQ(c.relaxation.stiffness.t_rho, d.relaxation.stiffness.t_rho);
  EXPECT_EQ(c.relaxation.stiffness.t_final, d.relaxation.stiffness.t_final);
  EXPECT_EQ(c.relaxation.delta_lower, d.relaxation.delta_lower);
  EXPECT_EQ(c.relaxation.delta_upper, d.relaxation.delta_upper);
  EXPECT_EQ(c.min_hessian_eigenvalue, d.min_hessian_eigenvalue);
  EXPECT_EQ(c.violation_weight, d.violation_weight);
  EXPECT_EQ(c.check_tolerance, d.check_tolerance);
  EXPECT_EQ(c.qp.max_iterations, d.qp.max_iterations);
  EXPECT_EQ(a.obstacle_avoidance, b.obstacle_avoidance);
  EXPECT_EQ(a.plant, b.plant);
  const engine::plant::DynamicPlantOptions& p = a.plant_options;
  const engine::plant::DynamicPlantOptions& q = b.plant_options;
  EXPECT_EQ(p.servo, q.servo);
  EXPECT_EQ(p.servo_time_constant, q.servo_time_constant);
  EXPECT_EQ(p.joint_losses, q.joint_losses);
  EXPECT_EQ(p.feedforward_losses, q.feedforward_losses);
  EXPECT_EQ(p.clip_to_effort_limits, q.clip_to_effort_limits);
  EXPECT_EQ(p.num_step_samples, q.num_step_samples);
  EXPECT_EQ(p.cvode.relative_tolerance, q.cvode.relative_tolerance);
  EXPECT_EQ(p.cvode.absolute_tolerance, q.cvode.absolute_tolerance);
  EXPECT_EQ(p.cvode.max_steps, q.cvode.max_steps);
  EXPECT_EQ(a.series_elastic.spring_damping_ratio, b.series_elastic.spring_damping_ratio);
  EXPECT_EQ(a.safety_substeps, b.safety_substeps);
  EXPECT_TRUE(a.faults == b.faults);
  EXPECT_EQ(a.output.key_frames, b.output.key_frames);
  EXPECT_EQ(a.output.frame_times, b.output.frame_times);
  EXPECT_EQ(a.output.film_strip, b.output.film_strip);
  EXPECT_EQ(a.output.video, b.output.video);
  EXPECT_EQ(a.output.video_fps, b.output.video_fps);
  EXPECT_EQ(a.output.camera, b.output.camera);
  EXPECT_EQ(a.output.width, b.output.width);
  EXPECT_EQ(a.output.height, b.output.height);
  EXPECT_EQ(a.output.show_shells, b.output.show_shells);
}

// No absolute path of this machine in a dump: no value starts with '/' (the asset folder's path
// among them).
void ExpectNoAbsolutePath(const std::string& text, const std::string& what) {
  EXPECT_EQ(text.find(std::string("\"") + REFLEX_ASSET_DIR), std::string::npos) << what << "\n"
                                                                                << text;
  std::vector<YAML::Node> nodes = {YAML::Load(text)};
  std::size_t scalars = 0;
  while (!nodes.empty()) {
    const YAML::Node n = nodes.back();
    nodes.pop_back();
    if (n.IsScalar()) {
      ++scalars;
      EXPECT_NE(n.Scalar().rfind('/', 0), 0u) << what << ": " << n.Scalar();
    } else if (n.IsSequence()) {
      for (const YAML::Node& c : n) nodes.push_back(c);
    } else if (n.IsMap()) {
      for (const auto& kv : n) nodes.push_back(kv.second);
    }
  }
  EXPECT_GT(scalars, 50u) << what;
}

TEST(DumpConfigTest, EveryRunOfEveryScenarioFileRoundTrips) {
  // Dumped for another folder than the assets' (paths are written relative to it).
  const std::string folder = REFLEX_SCENARIO_DIR;
  const std::vector<fs::path> files = ScenarioFiles();
  ASSERT_GE(files.size(), 10u);
  std::size_t runs = 0;
  std::set<std::string> laws;
  for (const fs::path& file : files) {
    for (const engine::Scenario& run : LoadScenarioFile(file.string())) {
      const std::string what = file.filename().string() + " run " + run.run;
      const std::string text = DumpScenario(run, folder);
      ExpectNoAbsolutePath(text, what);
      std::vector<engine::Scenario> back;
      ASSERT_NO_THROW(back = LoadScenarioFromString(text, "dump.yaml", folder)) << what << "\n"
                                                                                << text;
      ASSERT_EQ(back.size(), 1u) << what;
      ExpectSameRun(run, back.front(), what);
      EXPECT_EQ(DumpScenario(back.front(), folder), text) << what;  // byte-identical
      for (const auto& o : run.obstacles) laws.insert(o.motion.type);
      ++runs;
    }
  }
  EXPECT_GE(runs, 50u);
  // The suite's files exercise most motion laws; each is round-tripped below as well.
  EXPECT_GE(laws.size(), 3u);
}

// A dumped run runs the same: the records of every tick are identical (moving and stateful
// obstacles, injected faults, a rigid plant, a sweep's runs).
TEST(DumpConfigTest, ADumpedRunGivesTheSameRecords) {
  for (const char* name : {"faults_injected.yaml", "moving_intruder.yaml", "moving_several.yaml",
                           "self_collision.yaml"}) {
    for (const engine::Scenario& run :
         LoadScenarioFile((fs::path(REFLEX_SCENARIO_DIR) / name).string())) {
      SCOPED_TRACE(std::string(name) + " run " + run.run);
      const std::vector<engine::Scenario> back =
          LoadScenarioFromString(DumpScenario(run, "."), "dump.yaml", ".");
      ASSERT_EQ(back.size(), 1u);
      engine::Simulator a(run);
      engine::Simulator b(back.front());
      const engine::SimulationResult& ra = a.Run();
      const engine::SimulationResult& rb = b.Run();
      ASSERT_EQ(ra.ticks.size(), rb.ticks.size());
      ASSERT_GT(ra.ticks.size(), 100u);
      for (std::size_t k = 0; k < ra.ticks.size(); ++k) {
        const engine::TickRecord& x = ra.ticks[k];
        const engine::TickRecord& y = rb.ticks[k];
        ASSERT_EQ(x.t, y.t) << "tick " << k;
        ASSERT_EQ(x.q, y.q) << "tick " << k;
        ASSERT_EQ(x.command, y.command) << "tick " << k;
        ASSERT_EQ(x.p_ref, y.p_ref) << "tick " << k;
        ASSERT_EQ(x.dense_min_distance, y.dense_min_distance) << "tick " << k;
        ASSERT_EQ(x.num_obstacles, y.num_obstacles) << "tick " << k;
        for (int o = 0; o < x.num_obstacles; ++o) {
          ASSERT_EQ(x.obstacles[static_cast<std::size_t>(o)].p_BSo,
                    y.obstacles[static_cast<std::size_t>(o)].p_BSo)
              << "tick " << k << " obstacle " << o;
        }
      }
    }
  }
}

// A file that sets keys away from their defaults (every motion law, every fault kind, a rigid
// plant, a paper preset) round-trips as well.
TEST(DumpConfigTest, EveryMotionLawAndFaultRoundTrips) {
  const std::string text = std::string(R"(robot:
  urdf: )") + REFLEX_ASSET_DIR +
                           R"(/baxter/baxter.urdf
  manipulability_reference: )" +
                           REFLEX_ASSET_DIR + R"(/baxter/left_arm_manipulability.yaml
initial: {q: [0.31080525126071357, -0.24950171079849293, -0.57557927407378795, 1.2573486314325031,
                0.18559540758673787, 0.47830763859241188, 1.6538270060077425]}
duration: 2
title: "a 'quoted' title: with colons"
description: |
  Two lines,
  the second one.
controller: {preset: paper, alpha: 12.5, epsilon: 0.25, hand_speed_cap: 0.4}
plant: {type: rigid, servo: computed_torque, samples_per_step: 3}
path:
  scaling: quintic
  waypoints:
    - {time: 1, offset: [0.01, 0, 0.02], rotation: [0, 0, 0.1]}
    - {time: 1.5, position: [0.6, 0.3, 0.2]}
obstacles:
  - {name: a, radius: 0.05, motion: {type: static, position: [1.5, 0, 0]}}
  - {name: b, radius: 0.05, color: [0.1, 0.2, 0.3],
     motion: {type: constant_velocity, position: [1.5, 1, 0], velocity: [0, 0.1, 0], t0: 0.5}}
  - {name: c, radius: 0.05, motion: {type: oscillation, centre: [1.5, -1, 0], axis: [0, 0, 1],
     amplitude: 0.1, frequency: 0.5, phase: 0.3}}
  - {name: d, radius: 0.05, motion: {type: circle, centre: [-1.5, 0, 0], normal: [0, 0, 1],
     radius: 0.2, frequency: 0.25}}
  - {name: e, radius: 0.05, motion: {type: waypoints, interpolation: catmull_rom,
     times: [0, 1, 2], positions: [[2, 0, 0], [2, 0.5, 0], [2, 0.5, 0.5]]}}
  - {name: f, radius: 0.05, motion: {type: intruder, position: [2, 2, 0], target: left_hand,
     speed: 0.01}}
faults:
  - {type: nan_measurement, time: 0.5, ticks: 2}
  - {type: frozen_sensor, time: 0.6}
  - {type: qp_iteration_limit, time: 0.7, ticks: 3}
  - {type: obstacle_jump, time: 0.8, obstacle: e, offset: [0, 0, 0.1]}
output: {frame_times: [0.5, 1], video: true, camera: top}
)";
  const std::vector<engine::Scenario> runs = LoadScenarioFromString(text, "all_laws.yaml", ".");
  ASSERT_EQ(runs.size(), 1u);
  const std::string dumped = DumpScenario(runs.front(), ".");
  const std::vector<engine::Scenario> back = LoadScenarioFromString(dumped, "d.yaml", ".");
  ASSERT_EQ(back.size(), 1u);
  ExpectSameRun(runs.front(), back.front(), "all laws");
  EXPECT_EQ(DumpScenario(back.front(), "."), dumped);
  std::set<std::string> laws;
  for (const auto& o : runs.front().obstacles) laws.insert(o.motion.type);
  EXPECT_EQ(laws.size(), loader::MotionLaws().size());
  EXPECT_EQ(runs.front().faults.size(), loader::Faults().size());
}

// Every constraint kind's parameters (ik/constraints/registry.cc), set away from their defaults,
// are written by --dump-config and read back; the hand angular speed cap's key by name.
TEST(DumpConfigTest, EveryConstraintParameterRoundTrips) {
  const fs::path file = fs::path(REFLEX_SCENARIO_DIR) / "self_collision.yaml";
  std::vector<engine::Scenario> runs = LoadScenarioFile(file.string());
  ASSERT_FALSE(runs.empty());
  engine::Scenario s = runs.front();
  ASSERT_GE(ik::constraints::RegisteredParameters().size(), 4u);
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    // A value within the range, not the default.
    const double low = std::isfinite(p->min) ? p->min : 0.0;
    double v = std::isfinite(p->max) ? low + 0.3 * (p->max - low) : low + 0.3;
    if (v == p->fallback) v = std::isfinite(p->max) ? low + 0.7 * (p->max - low) : low + 0.7;
    ASSERT_TRUE(p->Accepts(v)) << p->key;
    s.controller.SetParameter(p->key, v);
  }
  s.controller.SetParameter("hand_angular_speed_cap", 1.25);
  const std::string dumped = DumpScenario(s, file.parent_path().string());
  EXPECT_NE(dumped.find("\n  hand_angular_speed_cap: 1.25\n"), std::string::npos) << dumped;
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    EXPECT_NE(dumped.find(std::string("\n  ") + p->key + ": "), std::string::npos) << p->key;
  }
  const std::vector<engine::Scenario> back =
      LoadScenarioFromString(dumped, "d.yaml", file.parent_path().string());
  ASSERT_EQ(back.size(), 1u);
  ExpectSameRun(s, back.front(), "constraint parameters");
  EXPECT_EQ(back.front().controller.Parameter("hand_angular_speed_cap"), 1.25);
  EXPECT_EQ(DumpScenario(back.front(), file.parent_path().string()), dumped);
}

// Obstacles built in code (tests, benchmarks, examples) describe their laws as registered specs,
// so a run built in code dumps and loads back to the same obstacles.
TEST(DumpConfigTest, CodeBuiltObstaclesAreDumpable) {
  const fs::path file = fs::path(REFLEX_SCENARIO_DIR) / "self_collision.yaml";
  std::vector<engine::Scenario> runs = LoadScenarioFile(file.string());
  ASSERT_FALSE(runs.empty());
  engine::Scenario s = runs.front();
  s.obstacles.clear();
  s.faults.clear();
  const Eigen::Vector3d far(2.0, 2.0, 0.5);
  s.obstacles.emplace_back("still", 0.05, world::collision::MakeStaticMotion(far));
  s.obstacles.emplace_back(
      "swing", 0.05,
      world::collision::MakeLinearOscillation(-far, Eigen::Vector3d(0, 0, 3), 0.1, 0.5));
  s.obstacles.emplace_back(world::collision::SphereObstacle(
      "path", 0.04,
      world::collision::MakeWaypointMotion(
          {0.0, 1.0}, {far, far + Eigen::Vector3d::UnitZ()},
          world::collision::WaypointInterpolation::kPiecewiseLinear),
      Eigen::Vector4d(0.1, 0.2, 0.3, 0.4)));
  const std::string dumped = DumpScenario(s, ".");
  const std::vector<engine::Scenario> back = LoadScenarioFromString(dumped, "d.yaml", ".");
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back.front().obstacles.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(back.front().obstacles[i] == s.obstacles[i]) << s.obstacles[i].name;
    EXPECT_EQ(back.front().obstacles[i].StateAt(0.6).p_BSo, s.obstacles[i].StateAt(0.6).p_BSo);
  }
  EXPECT_EQ(DumpScenario(back.front(), "."), dumped);
}

TEST(DumpConfigTest, ARunOfASweepKeepsItsNameAndTheRunKeyIsRefusedInASweep) {
  const fs::path file = fs::path(REFLEX_SCENARIO_DIR) / "paper_s1_alpha.yaml";
  const std::vector<engine::Scenario> runs = LoadScenarioFile(file.string());
  ASSERT_GT(runs.size(), 1u);
  const std::string text = DumpScenario(runs.back(), ".");
  EXPECT_NE(text.find("run: \"" + runs.back().run + "\""), std::string::npos) << text;
  EXPECT_EQ(LoadScenarioFromString(text, "d.yaml", ".").front().run, runs.back().run);
  std::ifstream in(file);
  std::stringstream original;
  original << in.rdbuf();
  try {
    LoadScenarioFromString("run: one\n" + original.str(), "s.yaml", file.parent_path().string());
    FAIL() << "a `run` key in a sweep was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:1:6: error: run: names the run of a file "
                                         "without sweeps"),
              std::string::npos)
        << e.what();
  }
}

TEST(DumpConfigTest, TheReportKeyIsAcceptedAndIgnored) {
  const fs::path file = fs::path(REFLEX_SCENARIO_DIR) / "self_collision.yaml";
  std::ifstream in(file);
  std::stringstream original;
  original << in.rdbuf();
  const auto plain = LoadScenarioFromString(original.str(), "s.yaml", file.parent_path().string());
  const auto with = LoadScenarioFromString(
      original.str() + "report:\n  claims: [{metric: min_distance, at_least: 0.03}]\n", "s.yaml",
      file.parent_path().string());
  ASSERT_EQ(plain.size(), with.size());
  EXPECT_EQ(DumpScenario(plain.front(), "."), DumpScenario(with.front(), "."));
}

// The motion-law registry drives the loader: the list of types in a message, the keys allowed for
// a type and the required ones, each named in the message with the registry's doc string.
TEST(DumpConfigTest, TheRegistryDrivesTheMotionMessages) {
  const fs::path file = fs::path(REFLEX_SCENARIO_DIR) / "self_collision.yaml";
  std::ifstream in(file);
  std::stringstream original;
  original << in.rdbuf();
  std::string names;
  for (const auto& law : loader::MotionLaws()) {
    names += (names.empty() ? "" : " | ") + law.name;
    EXPECT_FALSE(law.doc.empty()) << law.name;
    ASSERT_NE(law.build, nullptr) << law.name;
    for (const auto& p : law.params) {
      EXPECT_FALSE(p.doc.empty()) << law.name << "." << p.key;
      if (!p.required) continue;
      // An obstacle of this type with only `type`: the first required key is reported missing.
      const std::string text = original.str() + "obstacles:\n  - name: x\n    radius: 0.1\n" +
                               "    motion: {type: " + law.name + "}\n";
      try {
        LoadScenarioFromString(text, "m.yaml", file.parent_path().string());
        ADD_FAILURE() << law.name << " without parameters was accepted";
      } catch (const InputError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("obstacles[0].motion." + p.key +
                               ": missing required key; expected " + p.doc),
                  std::string::npos)
            << message;
      }
      break;  // the first required key is the one reported
    }
  }
  try {
    LoadScenarioFromString(
        original.str() + "obstacles:\n  - {name: x, radius: 0.1, motion: " + "{type: spiral}}\n",
        "m.yaml", file.parent_path().string());
    ADD_FAILURE() << "an unknown motion type was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of " + names), std::string::npos)
        << e.what();
  }
}

// The schema document lists every registered motion law, plant, fault and preset.
TEST(DumpConfigTest, TheSchemaDocumentNamesEveryRegisteredPart) {
  std::ifstream in(fs::path(REFLEX_SCENARIO_DIR) / "README.md");
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  // One table row per motion law, naming each of its parameters, and no row for another law.
  std::size_t rows = 0;
  for (std::size_t at = text.find("\n| `"); at != std::string::npos;
       at = text.find("\n| `", at + 1)) {
    const std::string row = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
    const std::string name = row.substr(3, row.find('`', 3) - 3);
    const loader::MotionLawEntry* law = loader::FindMotionLaw(name);
    if (law == nullptr) continue;  // a row of another table
    ++rows;
    for (const auto& p : law->params) {
      EXPECT_NE(row.find("`" + p.key + "`"), std::string::npos) << law->name << "." << p.key;
      if (!p.required && p.kind != loader::ParamKind::kChoice) {
        EXPECT_NE(row.find("`" + p.key + "` = "), std::string::npos)
            << law->name << "." << p.key << ": the default is not given";
      }
    }
  }
  EXPECT_EQ(rows, loader::MotionLaws().size());
  for (const auto& p : loader::Plants()) {
    EXPECT_NE(text.find(std::string("`") + engine::plant::ToString(p.kind) + "`"),
              std::string::npos);
  }
  for (const auto& f : loader::Faults()) {
    EXPECT_NE(text.find(std::string("`") + engine::ToString(f.kind) + "`"), std::string::npos);
  }
  for (const auto& p : loader::Presets()) {
    EXPECT_NE(text.find("`" + p.name + "`"), std::string::npos) << p.name;
  }
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    EXPECT_NE(text.find(p->key), std::string::npos) << p->key;
  }
  EXPECT_NE(text.find("`report`"), std::string::npos);
  EXPECT_NE(text.find("--dump-config"), std::string::npos);
}

int Reflex(const std::string& args, std::string* output) {
  return tests::RunCommand(std::string(REFLEX_COMMAND) + " " + args, output);
}

TEST(DumpConfigTest, TheCommandWritesOneLoadableFilePerRunAndRunsNothing) {
  const fs::path dir = fs::temp_directory_path() / ("reflex_dump_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path file = fs::path(REFLEX_SCENARIO_DIR) / "paper_s1_order.yaml";
  std::string output;
  ASSERT_EQ(Reflex("run --dump-config " + (dir / "cfg").string() + " --out " +
                       (dir / "out").string() + " " + file.string(),
                   &output),
            0)
      << output;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a dump ran the scenarios";
  const std::vector<engine::Scenario> runs = LoadScenarioFile(file.string());
  for (const engine::Scenario& run : runs) {
    const fs::path dumped = dir / "cfg" / run.name / (run.run + ".yaml");
    ASSERT_TRUE(fs::is_regular_file(dumped)) << dumped << "\n" << output;
    const std::vector<engine::Scenario> back = LoadScenarioFile(dumped.string());
    ASSERT_EQ(back.size(), 1u);
    ExpectSameRun(run, back.front(), dumped.string());
    std::ifstream in(dumped);
    std::stringstream text;
    text << in.rdbuf();
    ExpectNoAbsolutePath(text.str(), dumped.string());
  }
  // The dumped file validates and dumps to itself.
  const fs::path first = dir / "cfg" / runs.front().name / (runs.front().run + ".yaml");
  EXPECT_EQ(Reflex("validate " + first.string(), &output), 0) << output;
  ASSERT_EQ(Reflex("run --dump-config " + (dir / "cfg2").string() + " " + first.string(), &output),
            0)
      << output;
  std::ifstream a(first), b(dir / "cfg2" / runs.front().name / (runs.front().run + ".yaml"));
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());

  // Bad input: nothing written (exit 2); an unwritable folder: exit 3.
  EXPECT_EQ(Reflex("run --dump-config " + (dir / "bad").string() + " " + file.string() +
                       " /nonexistent.yaml",
                   &output),
            2)
      << output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  EXPECT_EQ(Reflex("run --dump-config", &output), 2) << output;
  EXPECT_EQ(Reflex("run --dump-config /dev/null/x " + file.string(), &output), 3) << output;
  EXPECT_NE(output.find("/dev/null/x"), std::string::npos) << output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace reflex::scenarios
