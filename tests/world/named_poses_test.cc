// The robots' named poses (world/named_poses.h): the stored files of assets/baxter and
// assets/panda reproduce their facts sheets' reference values; a good file reads back with its
// lines; a wrong joint name, a value outside the limits, malformed YAML, NaN, a non-number, a
// duplicate and an unknown key are refused naming FILE:LINE and the fix.

#include "world/named_poses.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ik/errors.h"
#include "ik/kinematic_chain.h"
#include "ik/manipulability.h"
#include "world/urdf_loader.h"

namespace reflex::world {
namespace {

using ::testing::HasSubstr;

const std::string kAssets = std::string(REFLEX_ASSET_DIR);

class NamedPosesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("reflex_named_poses_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& text) {
    const std::string path = (dir_ / ("poses" + std::to_string(count_++) + ".yaml")).string();
    std::ofstream(path) << text;
    return path;
  }

  // The message of the InputError that `read` throws ("" and a failure if none).
  template <typename F>
  static std::string ErrorOf(F read) {
    try {
      read();
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no InputError";
    return "";
  }

  std::filesystem::path dir_;
  int count_ = 0;
};

TEST_F(NamedPosesTest, BaxterNeutralIsTheFactsSheetsPose) {
  const NamedPoses poses = ReadNamedPoses(kAssets + "/baxter/poses.yaml");
  const ik::ChainDescription left =
      LoadChainFromUrdf(kAssets + "/baxter/baxter.urdf", "base", "left_hand");
  const Eigen::VectorXd q = PoseOnChain(poses, poses.Find("neutral"), left);
  ASSERT_EQ(q.size(), 7);
  Eigen::VectorXd expected(7);
  expected << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  EXPECT_EQ(q, expected);
  const ik::KinematicChain chain(left);
  ik::KinematicsData data = chain.MakeData();
  chain.ForwardKinematics(q, &data);
  // Baxter facts sheet §7.2.
  EXPECT_LT((data.X_BT.translation() - Eigen::Vector3d(0.633928, 0.828931, 0.219351)).norm(), 1e-6)
      << data.X_BT.translation().transpose();
  // The whole model takes the same pose by joint name.
  const RobotModel model = LoadRobotModel(kAssets + "/baxter/baxter.urdf");
  const auto joints = PoseJoints(poses, poses.Find("neutral"), model);
  EXPECT_EQ(joints.size(), 7u);
  EXPECT_EQ(joints.at("left_e1"), 0.75);
}

TEST_F(NamedPosesTest, PandaReadyIsTheFactsSheetsPose) {
  const NamedPoses poses = ReadNamedPoses(kAssets + "/panda/poses.yaml");
  const ik::ChainDescription arm =
      LoadChainFromUrdf(kAssets + "/panda/panda.urdf", "panda_link0", "panda_link8");
  const Eigen::VectorXd q = PoseOnChain(poses, poses.Find("ready"), arm);
  const ik::KinematicChain chain(arm);
  ik::KinematicsData data = chain.MakeData();
  ik::Jacobian J;
  chain.ForwardKinematics(q, &data);
  chain.TipJacobian(data, &J);
  // Panda facts sheet §4.
  EXPECT_LT((data.X_BT.translation() - Eigen::Vector3d(0.306891, 0, 0.590282)).norm(), 1e-6)
      << data.X_BT.translation().transpose();
  EXPECT_NEAR(ik::ManipulabilityFromJacobian(J, ik::ManipulabilityRows::kAll), 0.080152, 1e-6);
}

TEST_F(NamedPosesTest, AGoodFileReadsBackWithItsLines) {
  const std::string path = Write(
      "# two poses\n"
      "poses:\n"
      "  up:\n"
      "    panda_joint2: -0.5\n"
      "    panda_joint4: -1.5\n"
      "  bent-1: {panda_joint4: -2}\n");
  const NamedPoses poses = ReadNamedPoses(path);
  ASSERT_EQ(poses.poses.size(), 2u);
  EXPECT_EQ(poses.poses[0].name, "up");
  EXPECT_EQ(poses.poses[0].line, 3);
  ASSERT_EQ(poses.poses[0].joints.size(), 2u);
  EXPECT_EQ(poses.poses[0].joints[1].name, "panda_joint4");
  EXPECT_EQ(poses.poses[0].joints[1].value, -1.5);
  EXPECT_EQ(poses.poses[0].joints[1].line, 5);
  EXPECT_EQ(poses.Find("bent-1").joints[0].value, -2.0);
  const ik::ChainDescription arm =
      LoadChainFromUrdf(kAssets + "/panda/panda.urdf", "panda_link0", "panda_link8");
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(7);
  expected[1] = -0.5;
  expected[3] = -1.5;
  EXPECT_EQ(PoseOnChain(poses, poses.Find("up"), arm), expected);
  const std::string missing = ErrorOf([&] { poses.Find("ready"); });
  EXPECT_THAT(missing, HasSubstr(path + ": error: no pose 'ready'; the file has: up, bent-1"));
}

TEST_F(NamedPosesTest, AWrongJointNameIsRefusedAtItsLineListingTheJoints) {
  const std::string path = Write(
      "poses:\n"
      "  neutral:\n"
      "    left_s1: -0.55\n"
      "    left_e9: 0.75\n");
  const NamedPoses poses = ReadNamedPoses(path);
  const ik::ChainDescription left =
      LoadChainFromUrdf(kAssets + "/baxter/baxter.urdf", "base", "left_hand");
  const std::string on_chain = ErrorOf([&] { PoseOnChain(poses, poses.Find("neutral"), left); });
  EXPECT_THAT(on_chain, HasSubstr(path + ":4: error: pose 'neutral': 'left_e9' is not a joint of "
                                         "the chain base -> left_hand"));
  EXPECT_THAT(on_chain, HasSubstr("its joints are: left_s0 left_s1 left_e0 left_e1"));
  // A joint of the other arm is not on the left arm's chain either.
  const NamedPoses right = ReadNamedPoses(Write("poses:\n  r: {right_s0: 0.1}\n"));
  EXPECT_THAT(ErrorOf([&] { PoseOnChain(right, right.poses[0], left); }),
              HasSubstr(":2: error: pose 'r': 'right_s0' is not a joint of the chain"));
  // Against the whole model: a name that is no joint, and a fixed joint.
  const RobotModel model = LoadRobotModel(kAssets + "/baxter/baxter.urdf");
  EXPECT_THAT(ErrorOf([&] { PoseJoints(poses, poses.Find("neutral"), model); }),
              HasSubstr(path + ":4: error: pose 'neutral': 'left_e9' is not a joint of baxter"));
  const NamedPoses fixed = ReadNamedPoses(Write("poses:\n  f:\n    torso_t0: 0.1\n"));
  const std::string fixed_error = ErrorOf([&] { PoseJoints(fixed, fixed.poses[0], model); });
  EXPECT_THAT(fixed_error, HasSubstr(":3: error: pose 'f': 'torso_t0' is not a movable joint"));
  EXPECT_THAT(fixed_error, HasSubstr("its movable joints are: "));
  EXPECT_THAT(fixed_error, HasSubstr("left_s0"));
}

TEST_F(NamedPosesTest, AValueOutsideTheLimitsIsRefused) {
  const std::string path = Write("poses:\n  bad:\n    panda_joint4: 0.5\n");
  const NamedPoses poses = ReadNamedPoses(path);
  const ik::ChainDescription arm =
      LoadChainFromUrdf(kAssets + "/panda/panda.urdf", "panda_link0", "panda_link8");
  const std::string error = ErrorOf([&] { PoseOnChain(poses, poses.poses[0], arm); });
  EXPECT_THAT(error, HasSubstr(path + ":3: error: pose 'bad': panda_joint4 = 0.5 lies outside "
                                      "the joint's limits [-3.0718, -0.0698]"));
  const RobotModel model = LoadRobotModel(kAssets + "/panda/panda.urdf");
  EXPECT_THAT(ErrorOf([&] { PoseJoints(poses, poses.poses[0], model); }),
              HasSubstr(path + ":3: error: pose 'bad': panda_joint4 = 0.5 lies outside"));
}

TEST_F(NamedPosesTest, MalformedFilesAreRefusedNamingTheLineAndTheFix) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"poses:\n  a: {j: 1\n", ":3: error: not valid YAML"},  // unclosed flow map
      {"poses:\n  a:\n    j: .nan\n", ":3: error: pose 'a': j = '.nan' is not a finite number"},
      {"poses:\n  a:\n    j: .inf\n", ":3: error: pose 'a': j = '.inf' is not a finite number"},
      {"poses:\n  a:\n    j: fast\n", ":3: error: pose 'a': j = 'fast' is not a finite number"},
      {"poses:\n  a:\n    j: [1, 2]\n", ":3: error: pose 'a': j = '' is not a finite number"},
      {"poses:\n  a:\n    j: 1\n    j: 2\n", ":4: error: pose 'a': joint 'j' given twice"},
      {"poses:\n  a: {j: 1}\n  a: {k: 1}\n", ":3: error: pose 'a' given twice"},
      {"poses:\n  a: 1\n", ":2: error: pose 'a' must be a non-empty map of joint: value"},
      {"poses:\n  a b: {j: 1}\n", ":2: error: pose name 'a b' is not a name"},
      {"pose:\n  a: {j: 1}\n", ":1: error: unknown key 'pose'; the only top-level key is 'poses'"},
      {"poses: []\n", ":1: error: 'poses' must be a non-empty map of pose names"},
      {"- 1\n", ":1: error: not a map of keys"},
      {"", ":1: error: not a map of keys"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string path = Write(c.text);
    EXPECT_THAT(ErrorOf([&] { ReadNamedPoses(path); }), HasSubstr(path + c.expected));
  }
  EXPECT_THAT(ErrorOf([&] { ReadNamedPoses((dir_ / "missing.yaml").string()); }),
              HasSubstr("missing.yaml: error: cannot read the poses file"));
}

}  // namespace
}  // namespace reflex::world
