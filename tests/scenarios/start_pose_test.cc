// The stored start pose of the paper's scenario 1 (assets/baxter/scenario1_start_pose.yaml): it
// is current (the search, rerun with the stored settings, finds the same draw, pose and sweep),
// its margins are those of its pose, and every paper_s1 scenario file starts there on the path
// the search used.

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "ik/errors.h"
#include "scenarios/scenario_loader.h"
#include "scenarios/start_pose_search.h"

namespace reflex::scenarios {
namespace {

const std::string kAssets = std::string(REFLEX_ASSET_DIR) + "/baxter";
const std::string kStored = kAssets + "/scenario1_start_pose.yaml";

StartPoseSearchOptions StoredOptions(const YAML::Node& y) {
  StartPoseSearchOptions o;
  o.urdf = kAssets + "/baxter.urdf";
  o.reference = kAssets + "/left_arm_manipulability.yaml";
  const YAML::Node s = y["settings"];
  o.seed = s["seed"].as<std::uint64_t>();
  o.max_candidates = s["max_candidates"].as<int>();
  o.start_margin = s["start_margin"].as<double>();
  for (int i = 0; i < 3; ++i) {
    o.box_lower[i] = s["box_lower"][i].as<double>();
    o.box_upper[i] = s["box_upper"][i].as<double>();
  }
  o.min_start_m = s["start_m"][0].as<double>();
  o.max_start_m = s["start_m"][1].as<double>();
  o.lift = s["lift"].as<double>();
  o.rise_time = s["rise_time"].as<double>();
  o.duration = s["duration"].as<double>();
  o.follow_alpha = s["follow_alpha"].as<double>();
  o.alphas = s["alphas"].as<std::vector<double>>();
  o.limit_zone = s["limit_zone"].as<double>();
  o.min_fall = s["min_fall"].as<double>();
  return o;
}

Eigen::VectorXd StoredQ(const YAML::Node& y) {
  const auto v = y["q"].as<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

TEST(StartPoseTest, StoredResultIsWhatTheSearchFinds) {
  const YAML::Node y = YAML::LoadFile(kStored);
  ASSERT_TRUE(y["found"].as<bool>());
  const StartPoseSearchOptions o = StoredOptions(y);
  // The program's defaults are the stored settings (a change of either needs a regeneration).
  const StartPoseSearchOptions d;
  EXPECT_EQ(o.seed, d.seed);
  EXPECT_EQ(o.max_candidates, d.max_candidates);
  EXPECT_EQ(o.alphas, d.alphas);
  EXPECT_EQ(o.follow_alpha, d.follow_alpha);
  const StartPoseSearchResult r = FindStartPose(o);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.candidate, y["candidate"].as<int>());
  EXPECT_EQ(r.draws, y["draws"].as<int>());
  EXPECT_EQ(r.in_box, y["draws_in_box"].as<int>());
  EXPECT_EQ(r.followed, y["draws_followed_inside"].as<int>());
  // Deterministic draws and runs: the same numbers to the last printed digit (17 significant).
  const Eigen::VectorXd q = StoredQ(y);
  ASSERT_EQ(q.size(), r.q.size());
  EXPECT_LT((q - r.q).cwiseAbs().maxCoeff(), 1e-15);
  const YAML::Node sweep = y["sweep"];
  ASSERT_EQ(sweep.size(), r.sweep.size());
  for (std::size_t i = 0; i < r.sweep.size(); ++i) {
    EXPECT_EQ(sweep[i]["alpha"].as<double>(), r.sweep[i].alpha);
    EXPECT_NEAR(sweep[i]["peak_m_normalised"].as<double>(), r.sweep[i].peak_m, 1e-12);
    EXPECT_EQ(sweep[i]["infeasible_ticks"].as<int>(), r.sweep[i].infeasible_ticks);
  }
  EXPECT_EQ(y["best_alpha"].as<double>(), r.best_alpha);
  // The stored header, method and settings are what the program writes (the numbers after them
  // are compared above, to their last digits).
  std::ifstream in(kStored);
  std::stringstream stored;
  stored << in.rdbuf();
  const std::string written = StartPoseYaml(o, r);
  ASSERT_NE(written.find("\nfound: "), std::string::npos);
  EXPECT_EQ(written.substr(0, written.find("\nfound: ")),
            stored.str().substr(0, stored.str().find("\nfound: ")));
}

// The hand box is the robot's and the task's: no default; a missing or empty box is refused.
TEST(StartPoseTest, TheHandBoxHasNoDefault) {
  StartPoseSearchOptions o = StoredOptions(YAML::LoadFile(kStored));
  const StartPoseSearchOptions d;
  EXPECT_FALSE(d.box_lower.allFinite());
  EXPECT_FALSE(d.box_upper.allFinite());
  o.box_lower = d.box_lower;
  try {
    FindStartPose(o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a hand box"), std::string::npos) << e.what();
  }
  o.box_lower = o.box_upper;  // empty
  EXPECT_THROW(FindStartPose(o), InputError);
}

TEST(StartPoseTest, StoredMarginsAreThoseOfThePoseAndStrictlyInside) {
  const YAML::Node y = YAML::LoadFile(kStored);
  const Eigen::VectorXd q = StoredQ(y);
  const YAML::Node joints = y["joints"];
  ASSERT_EQ(joints.size(), static_cast<std::size_t>(q.size()));
  const double zone = y["settings"]["limit_zone"].as<double>();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const YAML::Node j = joints[i];
    const auto k = static_cast<Eigen::Index>(i);
    EXPECT_NEAR(j["start_lower_margin"].as<double>(), q[k] - j["lower"].as<double>(), 1e-12);
    EXPECT_NEAR(j["start_upper_margin"].as<double>(), j["upper"].as<double>() - q[k], 1e-12);
    // What the search promises: no joint within the dampers' influence distance of a limit
    // while the arm rides the maximum of m at the follow α.
    EXPECT_GT(j["follow_lower_margin"].as<double>(), zone) << j["name"].as<std::string>();
    EXPECT_GT(j["follow_upper_margin"].as<double>(), zone) << j["name"].as<std::string>();
  }
}

TEST(StartPoseTest, PaperScenarioOneFilesStartThereOnTheSearchedPath) {
  const YAML::Node y = YAML::LoadFile(kStored);
  const Eigen::VectorXd q = StoredQ(y);
  const StartPoseSearchOptions o = StoredOptions(y);
  for (const char* file :
       {"paper_s1_alpha", "paper_s1_order", "paper_s1_obstacle", "paper_s1_relaxed"}) {
    const auto runs =
        scenarios::LoadScenarioFile(std::string(REFLEX_SCENARIO_DIR) + "/" + file + ".yaml");
    for (const engine::Scenario& s : runs) {
      SCOPED_TRACE(std::string(file) + "/" + s.run);
      ASSERT_EQ(s.q0.size(), q.size());
      // The files carry the pose to 17 significant digits.
      EXPECT_LT((s.q0 - q).cwiseAbs().maxCoeff(), 1e-15);
      ASSERT_EQ(s.path.waypoints.size(), 1u);
      EXPECT_EQ(s.path.scaling, engine::TimeScaling::kCubic);
      EXPECT_EQ(s.path.waypoints[0].time, o.rise_time);
      EXPECT_EQ(s.path.waypoints[0].position, Eigen::Vector3d(0, 0, o.lift));
      EXPECT_EQ(s.duration, o.duration);
    }
  }
}

}  // namespace
}  // namespace reflex::scenarios
