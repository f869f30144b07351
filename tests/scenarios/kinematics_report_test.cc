// reflex_kinematics_report on the Panda: the zero pose, the poses of assets/panda/poses.yaml and
// the maximum estimate, with the facts sheet's values at the ready pose; without --poses only the
// zero pose and the estimate; a poses file of another robot is refused naming FILE:LINE, exit 2,
// nothing written.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include "tests/run_command.h"

namespace {

namespace fs = std::filesystem;

const std::string kAssets = REFLEX_ASSET_DIR;

int RunReport(const std::string& args, std::string* output) {
  return reflex::tests::RunCommand(std::string(REFLEX_KINEMATICS_REPORT_COMMAND) + " " + args,
                                   output);
}

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("reflex_kinematics_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

const std::string kPanda = "--urdf " + kAssets + "/panda/panda.urdf --reference " + kAssets +
                           "/panda/panda_manipulability.yaml";

TEST(KinematicsReportTest, ListsTheZeroPoseTheNamedPosesAndTheEstimate) {
  const fs::path dir = Fresh("panda");
  std::string output;
  ASSERT_EQ(RunReport(kPanda + " --poses " + kAssets + "/panda/poses.yaml --out " + dir.string(),
                      &output),
            0)
      << output;
  const YAML::Node report = YAML::LoadFile((dir / "kinematics_report.json").string());
  EXPECT_EQ(report["tip_link"].as<std::string>(), "panda_link8");
  const double m_max = report["m_max"].as<double>();
  const YAML::Node poses = report["poses"];
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0]["name"].as<std::string>(), "zero");
  EXPECT_EQ(poses[1]["name"].as<std::string>(), "ready");
  EXPECT_EQ(poses[2]["name"].as<std::string>(), "max_estimate");
  // Panda facts sheet §4: q = 0 is singular with the flange at (0.088, 0, 0.926); at the ready
  // pose the flange is at (0.306891, 0, 0.590282) with m = 0.080152.
  EXPECT_NEAR(poses[0]["m"].as<double>(), 0.0, 1e-9);
  EXPECT_NEAR(poses[0]["position"][0].as<double>(), 0.088, 1e-6);
  EXPECT_NEAR(poses[0]["position"][2].as<double>(), 0.926, 1e-6);
  EXPECT_NEAR(poses[1]["position"][0].as<double>(), 0.306891, 1e-6);
  EXPECT_NEAR(poses[1]["position"][1].as<double>(), 0.0, 1e-6);
  EXPECT_NEAR(poses[1]["position"][2].as<double>(), 0.590282, 1e-6);
  EXPECT_NEAR(poses[1]["m"].as<double>(), 0.080152, 1e-6);
  EXPECT_NEAR(poses[1]["m_normalised"].as<double>(), 0.080152 / m_max, 1e-5);
  EXPECT_NEAR(poses[2]["m_normalised"].as<double>(), 1.0, 1e-9);
  const std::string md = output.substr(0, output.find("\nwrote "));
  EXPECT_NE(md.find("| ready | [0, -0.7854, 0, -2.356, 0, 1.571, 0.7854] |"), std::string::npos)
      << md;
  EXPECT_TRUE(fs::exists(dir / "kinematics_report.md"));
}

TEST(KinematicsReportTest, WithoutPosesOnlyTheZeroPoseAndTheEstimate) {
  const fs::path dir = Fresh("bare");
  std::string output;
  ASSERT_EQ(RunReport(kPanda + " --out " + dir.string(), &output), 0) << output;
  const YAML::Node poses = YAML::LoadFile((dir / "kinematics_report.json").string())["poses"];
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0]["name"].as<std::string>(), "zero");
  EXPECT_EQ(poses[1]["name"].as<std::string>(), "max_estimate");
}

TEST(KinematicsReportTest, PosesOfAnotherRobotAreRefusedNamingTheLine) {
  const fs::path dir = Fresh("baxter_poses");
  std::string output;
  const std::string poses = kAssets + "/baxter/poses.yaml";
  EXPECT_EQ(RunReport(kPanda + " --poses " + poses + " --out " + dir.string(), &output), 2)
      << output;
  EXPECT_NE(output.find(poses + ":"), std::string::npos) << output;
  EXPECT_NE(output.find(": error: pose 'neutral': 'left_s0' is not a joint of the chain "
                        "panda_link0 -> panda_link8"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("its joints are: panda_joint1"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(RunReport(kPanda + " --poses " + kAssets + "/panda/missing.yaml --out " + dir.string(),
                      &output),
            2)
      << output;
  EXPECT_NE(output.find("missing.yaml: error: cannot read the poses file"), std::string::npos)
      << output;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
