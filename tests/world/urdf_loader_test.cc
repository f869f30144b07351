// Unit tests of the URDF loader on small hand-written URDFs: what it folds and merges, and one
// test per kind of bad input, each checking that the message names the file, the element and the
// fix.

#include "world/urdf_loader.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ik/chain_description.h"
#include "ik/errors.h"
#include "world/robot_model.h"

namespace reflex::world {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A scratch folder per test, removed afterwards.
class UrdfLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    folder_ =
        fs::temp_directory_path() / ("reflex_world_" + name + "_" + std::to_string(::getpid()));
    fs::create_directories(folder_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }

  // Writes `text` to <folder>/<file_name> and returns the path.
  std::string Write(const std::string& text, const std::string& file_name = "robot.urdf") {
    const fs::path path = folder_ / file_name;
    std::ofstream(path) << text;
    return path.string();
  }

  fs::path folder_;
};

std::string Robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"test_robot\">\n" + body + "</robot>\n";
}

std::string Revolute(
    const std::string& name, const std::string& parent, const std::string& child,
    const std::string& xyz = "0 0 0.1", const std::string& axis = "0 0 1",
    const std::string& limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"10\"/>") {
  return "  <joint name=\"" + name + "\" type=\"revolute\">\n    <parent link=\"" + parent +
         "\"/>\n    <child link=\"" + child + "\"/>\n    <origin xyz=\"" + xyz +
         "\" rpy=\"0 0 0\"/>\n    <axis xyz=\"" + axis + "\"/>\n    " + limit + "\n  </joint>\n";
}

std::string Fixed(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& xyz = "0 0 0.1", const std::string& rpy = "0 0 0") {
  return "  <joint name=\"" + name + "\" type=\"fixed\">\n    <parent link=\"" + parent +
         "\"/>\n    <child link=\"" + child + "\"/>\n    <origin xyz=\"" + xyz + "\" rpy=\"" + rpy +
         "\"/>\n  </joint>\n";
}

std::string Link(const std::string& name, const std::string& content = "") {
  return "  <link name=\"" + name + "\">" + content + "</link>\n";
}

// A valid two-joint chain a -> b -> c.
std::string TwoJointChain() {
  return Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") +
               Revolute("j2", "b", "c"));
}

// The ModelError message `load` throws; a test failure if it throws none.
std::string ModelErrorOf(const std::function<void()>& load) {
  try {
    load();
  } catch (const ModelError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a reflex::ModelError";
  return "";
}

std::string ChainErrorOf(const std::string& path, const std::string& base = "a",
                         const std::string& tip = "c") {
  return ModelErrorOf([&] { LoadChainFromUrdf(path, base, tip); });
}

std::string ModelErrorOfRobot(const std::string& path) {
  return ModelErrorOf([&] { LoadRobotModel(path); });
}

// -------------------------------------------------------------------------------------------------
// What valid files load into.

TEST_F(UrdfLoaderTest, FoldsFixedJointsAndInertia) {
  // b (revolute j1) carries c through a fixed joint at x 0.3. b: 1 kg at its origin with
  // inertia diag(0.01, 0.02, 0.03) in an inertial frame turned 90° about z; c: 2 kg point mass.
  const std::string b_inertial =
      "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 1.5707963267948966\"/><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.03\"/></inertial>";
  const std::string c_inertial =
      "<inertial><mass value=\"2\"/>"
      "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>";
  const std::string path =
      Write(Robot(Link("a") + Link("b", b_inertial) + Link("c", c_inertial) + Link("d") +
                  Link("e") + Revolute("j1", "a", "b", "0 0 0.5") +
                  Fixed("f1", "b", "c", "0.3 0 0") + Revolute("j2", "c", "d", "0 0.2 0") +
                  Fixed("f2", "d", "e", "0 0 0.05", "0 0 1.5707963267948966")));
  const ik::ChainDescription chain = LoadChainFromUrdf(path, "a", "e");
  ASSERT_EQ(chain.joints.size(), 2u);
  EXPECT_EQ(chain.joints[0].name, "j1");
  EXPECT_EQ(chain.joints[1].name, "j2");
  EXPECT_EQ(chain.joints[1].child_link, "d");
  EXPECT_TRUE(chain.joints[0].X_PJ.translation().isApprox(Eigen::Vector3d(0, 0, 0.5)));
  // j2's X_PJ folds f1: (0.3, 0, 0) + (0, 0.2, 0).
  EXPECT_TRUE(chain.joints[1].X_PJ.translation().isApprox(Eigen::Vector3d(0.3, 0.2, 0.0)));
  EXPECT_TRUE(chain.X_LT.translation().isApprox(Eigen::Vector3d(0, 0, 0.05)));
  EXPECT_NEAR(chain.X_LT.linear()(1, 0), 1.0, 1e-15);  // yaw 90°: x_T = y_L
  // Hand-computed: m = 3, com = (0.2, 0, 0); b's inertia turned 90° about z is
  // diag(0.02, 0.01, 0.03), plus 1·0.2² on y and z; c adds 2·0.1² on y and z.
  const ik::BodyInertia& body = chain.joints[0].body;
  EXPECT_DOUBLE_EQ(body.mass, 3.0);
  EXPECT_LT((body.p_BoBcm_B - Eigen::Vector3d(0.2, 0.0, 0.0)).norm(), 1e-15);
  const Eigen::Matrix3d expected =
      Eigen::Vector3d(0.02, 0.01 + 0.04 + 0.02, 0.03 + 0.04 + 0.02).asDiagonal();
  EXPECT_LT((body.I_Bcm_B - expected).cwiseAbs().maxCoeff(), 1e-15) << body.I_Bcm_B;
  // d and e carry no inertial.
  EXPECT_EQ(chain.joints[1].body.mass, 0.0);
  // Attached links: a to the base, b and c to frame 0, d and e to frame 1.
  std::map<std::string, ik::AttachedLink> attached;
  for (const ik::AttachedLink& link : chain.attached_links) attached[link.name] = link;
  ASSERT_EQ(attached.size(), 5u);
  EXPECT_EQ(attached["a"].frame, -1);
  EXPECT_EQ(attached["b"].frame, 0);
  EXPECT_EQ(attached["c"].frame, 0);
  EXPECT_TRUE(attached["c"].X_FL.translation().isApprox(Eigen::Vector3d(0.3, 0, 0)));
  EXPECT_EQ(attached["e"].frame, 1);
}

TEST_F(UrdfLoaderTest, ParallelAxisProducesProductsOfInertia) {
  // Three 1 kg point masses rigidly joined: b at its origin, p and n on fixed joints. Their
  // inertia about the common centre of mass follows from the definition Σ m (|r|² E - r rᵀ).
  const std::string point =
      "<inertial><mass value=\"1\"/>"
      "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>";
  const std::string path =
      Write(Robot(Link("a") + Link("b", point) + Link("p", point) + Link("n", point) +
                  Revolute("j1", "a", "b") + Fixed("fp", "b", "p", "0.2 0.4 0") +
                  Fixed("fn", "b", "n", "-0.4 -0.8 0")));
  const std::vector<Eigen::Vector3d> points = {
      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0.4, 0), Eigen::Vector3d(-0.4, -0.8, 0)};
  const Eigen::Vector3d com = (points[0] + points[1] + points[2]) / 3.0;
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d r = p - com;
    expected += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
  }
  const ik::ChainDescription chain = LoadChainFromUrdf(path, "a", "b");
  const ik::BodyInertia& body = chain.joints[0].body;
  EXPECT_DOUBLE_EQ(body.mass, 3.0);
  EXPECT_LT((body.p_BoBcm_B - com).norm(), 1e-15);
  EXPECT_LT((body.I_Bcm_B - expected).cwiseAbs().maxCoeff(), 1e-15) << body.I_Bcm_B;
  EXPECT_NE(body.I_Bcm_B(0, 1), 0.0);
}

TEST_F(UrdfLoaderTest, NormalisesANonUnitAxis) {
  const std::string path =
      Write(Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b", "0 0 0.1", "0 0 2") +
                  Revolute("j2", "b", "c", "0 0 0.1", "1 1 0")));
  const ik::ChainDescription chain = LoadChainFromUrdf(path, "a", "c");
  EXPECT_TRUE(chain.joints[0].axis_J.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  EXPECT_TRUE(chain.joints[1].axis_J.isApprox(Eigen::Vector3d(1, 1, 0).normalized(), 1e-15));
  EXPECT_NEAR(chain.joints[1].axis_J.norm(), 1.0, 1e-15);
}

TEST_F(UrdfLoaderTest, ChainMayStartBelowTheRoot) {
  const std::string path =
      Write(Robot(Link("a") + Link("b") + Link("c") + Link("d") + Revolute("j1", "a", "b") +
                  Revolute("j2", "b", "c") + Revolute("j3", "c", "d")));
  const ik::ChainDescription chain = LoadChainFromUrdf(path, "b", "d");
  ASSERT_EQ(chain.joints.size(), 2u);
  EXPECT_EQ(chain.joints[0].name, "j2");
  EXPECT_EQ(chain.attached_links.front().name, "b");
  EXPECT_EQ(chain.attached_links.front().frame, -1);
}

TEST_F(UrdfLoaderTest, MergesCapsuleTriplesAndKeepsOtherShapes) {
  const std::string geometry =
      "<collision name=\"arm_capsule\"><origin xyz=\"0.05 0 0\" rpy=\"0 1.5707963267948966 0\"/>"
      "<geometry><cylinder radius=\"0.1\" length=\"0.2\"/></geometry></collision>"
      "<collision name=\"arm_capsule_cap0\"><origin xyz=\"-0.05 0 0\"/>"
      "<geometry><sphere radius=\"0.1\"/></geometry></collision>"
      "<collision name=\"arm_capsule_cap1\"><origin xyz=\"0.15 0 0\"/>"
      "<geometry><sphere radius=\"0.1\"/></geometry></collision>"
      "<collision name=\"plain\"><geometry><cylinder radius=\"0.02\" length=\"0.3\"/></geometry>"
      "</collision>"
      "<visual name=\"shell\"><geometry><box size=\"0.1 0.2 0.3\"/></geometry>"
      "<material name=\"blue\"><color rgba=\"0 0 1 0.5\"/></material></visual>";
  const std::string path = Write(Robot(Link("a") + Link("b", geometry) + Link("c") +
                                       Revolute("j1", "a", "b") + Revolute("j2", "b", "c")));
  const RobotModel model = LoadRobotModel(path);
  const LinkModel& b = model.links[model.FindLink("b")];
  ASSERT_EQ(b.collision.size(), 2u);
  EXPECT_EQ(b.collision[0].type, Primitive::kCapsule);
  EXPECT_EQ(b.collision[0].name, "arm_capsule");
  EXPECT_EQ(b.collision[0].size(0), 0.1);
  EXPECT_EQ(b.collision[0].size(1), 0.2);
  EXPECT_TRUE(b.collision[0].X_LG.translation().isApprox(Eigen::Vector3d(0.05, 0, 0)));
  EXPECT_TRUE((b.collision[0].X_LG.linear() * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_EQ(b.collision[1].type, Primitive::kCylinder);
  EXPECT_EQ(b.collision[1].name, "plain");
  ASSERT_EQ(b.visual.size(), 1u);
  EXPECT_EQ(b.visual[0].type, Primitive::kBox);
  EXPECT_TRUE(b.visual[0].size.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(b.visual[0].rgba.isApprox(Eigen::Vector4d(0, 0, 1, 0.5)));
}

TEST_F(UrdfLoaderTest, ChainLoaderIgnoresMeshesButRobotModelRejectsThem) {
  const std::string mesh =
      "<collision name=\"shell\"><geometry><mesh filename=\"package://x/y.stl\"/></geometry>"
      "</collision>";
  const std::string path = Write(Robot(Link("a") + Link("b", mesh) + Link("c") +
                                       Revolute("j1", "a", "b") + Revolute("j2", "b", "c")));
  EXPECT_EQ(LoadChainFromUrdf(path, "a", "c").joints.size(), 2u);
  const std::string message = ModelErrorOfRobot(path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("link 'b'"));
  EXPECT_THAT(message, HasSubstr("'shell'"));
  EXPECT_THAT(message, HasSubstr("mesh"));
  EXPECT_THAT(message, HasSubstr("Fix: replace the <mesh>"));
}

TEST_F(UrdfLoaderTest, ComputeLinkPosesChecksItsInput) {
  const RobotModel model = LoadRobotModel(Write(TwoJointChain()));
  EXPECT_THROW(ComputeLinkPoses(model, std::vector<double>{1.0}), InputError);
  EXPECT_THROW(ComputeLinkPoses(model, std::map<std::string, double>{{"nope", 1.0}}), InputError);
  EXPECT_THROW(ComputeLinkPoses(model, std::map<std::string, double>{{"j1", std::nan("")}}),
               InputError);
  const std::vector<Eigen::Isometry3d> X =
      ComputeLinkPoses(model, std::map<std::string, double>{{"j2", 0.5}});
  EXPECT_TRUE(X[model.FindLink("c")].translation().isApprox(Eigen::Vector3d(0, 0, 0.2)));
  EXPECT_NEAR(X[model.FindLink("c")].linear()(1, 0), std::sin(0.5), 1e-15);
}

// -------------------------------------------------------------------------------------------------
// Bad input: every message names the file, the element and a fix.

TEST_F(UrdfLoaderTest, MissingFile) {
  const std::string path = (folder_ / "no_such_robot.urdf").string();
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("cannot open"));
  EXPECT_THAT(message, HasSubstr("Fix: check the path"));
  EXPECT_THAT(ModelErrorOfRobot(path), HasSubstr(path));
}

TEST_F(UrdfLoaderTest, MalformedXmlReportsTheLineAndStaysQuiet) {
  // Line 4 closes <link> with </joint>.
  const std::string path = Write(
      "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  <link name=\"a\">\n  </joint>\n</robot>\n");
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const std::string message = ChainErrorOf(path);
  const std::string err = ::testing::internal::GetCapturedStderr();
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(message, HasSubstr(path + ":4:"));
  EXPECT_THAT(message, HasSubstr("malformed XML"));
  EXPECT_THAT(message, HasSubstr("Fix: correct the XML syntax"));
  EXPECT_EQ(err, "");
  EXPECT_EQ(out, "");
}

TEST_F(UrdfLoaderTest, UrdfdomRejectionIsReportedNotPrinted) {
  // j2 has a type urdfdom does not know: urdfdom refuses the file (the graph checks pass).
  std::string text = TwoJointChain();
  const std::string from = "name=\"j2\" type=\"revolute\"";
  text.replace(text.find(from), from.size(), "name=\"j2\" type=\"hinge\"");
  const std::string path = Write(text);
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const std::string message = ChainErrorOf(path, "a", "b");
  const std::string err = ::testing::internal::GetCapturedStderr();
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(message, HasSubstr(path + ":13:"));
  EXPECT_THAT(message, HasSubstr("urdfdom rejected the file"));
  EXPECT_THAT(message, HasSubstr("hinge"));
  EXPECT_THAT(message, HasSubstr("Fix:"));
  EXPECT_EQ(err, "");
  EXPECT_EQ(out, "");
}

// -------------------------------------------------------------------------------------------------
// Bad graphs: the links and joints must form one tree. Each case is refused, with the line of the
// offending element, before urdfdom (which accepts some of them) sees the file, by both loaders
// and without printing anything.

// The line of the first occurrence of `needle` in `text` (1-based); 0 if absent.
int LineIn(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

class UrdfGraphTest : public UrdfLoaderTest {
 protected:
  // Writes `text` and returns the message that both file loaders throw (they must agree); the
  // in-memory loader refuses it too, and nothing is printed.
  std::string ErrorOf(const std::string& text) {
    path_ = Write(text);
    ::testing::internal::CaptureStderr();
    ::testing::internal::CaptureStdout();
    const std::string message = ModelErrorOfRobot(path_);
    const std::string chain_message = ChainErrorOf(path_, "a", "b");
    const std::string from_string =
        ModelErrorOf([&] { LoadRobotModelFromString(text, "memory.urdf"); });
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
    EXPECT_EQ(chain_message, message);
    EXPECT_THAT(from_string, HasSubstr("memory.urdf:"));
    return message;
  }
  std::string path_;
};

TEST_F(UrdfGraphTest, SecondParentJointClosesALoop) {
  // a -> b -> d and a -> c -> d: d gets a second parent joint, j4 (the case that crashed).
  const std::string text =
      Robot(Link("a") + Link("b") + Link("c") + Link("d") + Revolute("j1", "a", "b") +
            Revolute("j2", "a", "c") + Revolute("j3", "b", "d") + Revolute("j4", "c", "d"));
  const std::string message = ErrorOf(text);
  EXPECT_THAT(message, HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<joint name=\"j4\"")) +
                                 ": error: joint 'j4': "));
  EXPECT_THAT(message, HasSubstr("link 'd' already has the parent joint 'j3' (line " +
                                 std::to_string(LineIn(text, "<joint name=\"j3\"")) + ")"));
  EXPECT_THAT(message, HasSubstr("closes a kinematic loop"));
  EXPECT_THAT(message, HasSubstr("Fix: remove joint 'j4' or 'j3'"));
}

TEST_F(UrdfGraphTest, JointBackToTheRootIsASecondParentOrACycle) {
  // a -> b -> c and c -> a: no link has two parents, but there is no root and a cycle.
  const std::string text = Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") +
                                 Revolute("j2", "b", "c") + Revolute("j3", "c", "a"));
  const std::string message = ErrorOf(text);
  // Reported at the cycle's last joint in the file.
  EXPECT_THAT(message, HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<joint name=\"j3\"")) +
                                 ": error: "));
  EXPECT_THAT(message, HasSubstr("form a cycle: link 'a' -> 'b' -> 'c' -> 'a'"));
  EXPECT_THAT(message,
              HasSubstr("'j1' (line " + std::to_string(LineIn(text, "<joint name=\"j1\"")) + ")"));
  EXPECT_THAT(message, HasSubstr("Fix: remove one joint of the cycle"));
}

TEST_F(UrdfGraphTest, CycleBesideAValidTree) {
  // a -> b is a tree; c -> d -> c is a separate cycle (each link has one parent joint).
  const std::string text =
      Robot(Link("a") + Link("b") + Link("c") + Link("d") + Revolute("j1", "a", "b") +
            Fixed("f1", "c", "d") + Fixed("f2", "d", "c"));
  const std::string message = ErrorOf(text);
  EXPECT_THAT(message, HasSubstr("form a cycle: link 'c' -> 'd' -> 'c'"));
  EXPECT_THAT(message, HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<joint name=\"f2\"")) +
                                 ": error: "));
}

TEST_F(UrdfGraphTest, JointConnectingALinkToItself) {
  const std::string text =
      Robot(Link("a") + Link("b") + Revolute("j1", "a", "b") + Revolute("j2", "b", "b"));
  const std::string message = ErrorOf(text);
  EXPECT_THAT(message, HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<joint name=\"j2\"")) +
                                 ": error: joint 'j2': "));
  EXPECT_THAT(message, HasSubstr("parent and child are the same link 'b'"));
  EXPECT_THAT(message, HasSubstr("Fix: connect two different links"));
}

TEST_F(UrdfGraphTest, DisconnectedLink) {
  const std::string text = Robot(Link("a") + Link("b") + Link("c") + Link("island") +
                                 Revolute("j1", "a", "b") + Revolute("j2", "b", "c"));
  const std::string message = ErrorOf(text);
  EXPECT_THAT(message,
              HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<link name=\"island\"")) +
                        ": error: link 'island': "));
  EXPECT_THAT(message, HasSubstr("not connected to the tree of root link 'a'"));
  EXPECT_THAT(message, HasSubstr("2 separate trees, with roots 'a', 'island'"));
  EXPECT_THAT(message, HasSubstr("Fix: connect 'island' to the robot with a joint"));
}

TEST_F(UrdfGraphTest, DisconnectedSubtreeIsNamedByItsRoot) {
  // The larger tree (x -> y -> z) is the robot; a -> b is the disconnected part.
  const std::string text =
      Robot(Link("a") + Link("b") + Link("x") + Link("y") + Link("z") + Revolute("j1", "a", "b") +
            Revolute("j2", "x", "y") + Revolute("j3", "y", "z"));
  const std::string message = ErrorOf(text);
  EXPECT_THAT(message, HasSubstr("link 'a': the link and its 1 descendant link(s) are not "
                                 "connected to the tree of root link 'x'"));
}

TEST_F(UrdfGraphTest, JointNamingAMissingLink) {
  for (const bool parent : {true, false}) {
    SCOPED_TRACE(parent ? "parent" : "child");
    const std::string text =
        Robot(Link("a") + Link("b") + Revolute("j1", "a", "b") +
              (parent ? Revolute("j2", "ghost", "b") : Revolute("j2", "b", "ghost")));
    const std::string message = ErrorOf(text);
    EXPECT_THAT(message,
                HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<joint name=\"j2\"")) +
                          ": error: joint 'j2': "));
    EXPECT_THAT(message, HasSubstr(std::string("the ") + (parent ? "parent" : "child") +
                                   " link 'ghost' is not defined by any <link> (the links are "
                                   "'a', 'b')"));
    EXPECT_THAT(message, HasSubstr("Fix: add <link name=\"ghost\"/> or correct the link name"));
  }
}

TEST_F(UrdfGraphTest, JointWithoutChildElement) {
  const std::string joint =
      "  <joint name=\"j2\" type=\"fixed\">\n    <parent link=\"b\"/>\n  </joint>\n";
  const std::string text = Robot(Link("a") + Link("b") + Revolute("j1", "a", "b") + joint);
  const std::string message = ErrorOf(text);
  EXPECT_THAT(message, HasSubstr(path_ + ":" + std::to_string(LineIn(text, "<joint name=\"j2\"")) +
                                 ": error: joint 'j2': the joint has no <child link=\"...\"/>"));
  EXPECT_THAT(message, HasSubstr("Fix: add <child link=\"NAME\"/>"));
}

TEST_F(UrdfGraphTest, DuplicateLinkAndJointNames) {
  const std::string links = Robot(Link("a") + Link("b") + Link("a") + Revolute("j1", "a", "b"));
  const std::string link_message = ErrorOf(links);
  EXPECT_THAT(link_message, HasSubstr(path_ + ":5: error: link 'a': a second link has this name "
                                              "(the first is at line 3)"));
  EXPECT_THAT(link_message, HasSubstr("Fix: give every <link> a unique name"));
  const std::string joints = Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") +
                                   Revolute("j1", "b", "c"));
  EXPECT_THAT(ErrorOf(joints), HasSubstr(":13: error: joint 'j1': a second joint has this name "
                                         "(the first is at line 6)"));
}

TEST_F(UrdfGraphTest, RobotWithoutLinks) {
  EXPECT_THAT(ErrorOf(Robot("")), HasSubstr(": error: the robot has no <link>"));
}

// A chain a0 -> a1 -> ... -> a<joints> of revolute joints j1 ... j<joints>.
std::string LongChain(int joints) {
  std::string body;
  for (int i = 0; i <= joints; ++i) body += Link("a" + std::to_string(i));
  for (int i = 1; i <= joints; ++i) {
    body += Revolute("j" + std::to_string(i), "a" + std::to_string(i - 1), "a" + std::to_string(i));
  }
  return Robot(body);
}

TEST_F(UrdfLoaderTest, ChainOfSixteenJointsLoadsAndSeventeenIsRefusedWithTheLimit) {
  const std::string sixteen = Write(LongChain(16), "sixteen.urdf");
  EXPECT_EQ(LoadChainFromUrdf(sixteen, "a0", "a16").joints.size(), 16u);
  const std::string text = LongChain(17);
  const std::string path = Write(text, "seventeen.urdf");
  EXPECT_NO_THROW(LoadRobotModel(path));  // the tree is fine; the chain is too long
  EXPECT_EQ(LoadChainFromUrdf(path, "a1", "a17").joints.size(), 16u);
  const std::string message = ChainErrorOf(path, "a0", "a17");
  EXPECT_THAT(message,
              HasSubstr(path + ":" + std::to_string(LineIn(text, "<joint name=\"j17\"")) +
                        ": error: joint 'j17': the chain from 'a0' to 'a17' has 17 revolute "
                        "joints, more than the 16 Reflex supports (ik::kMaxJoints"));
  EXPECT_THAT(message, HasSubstr("Fix: choose a base and tip at most 16 revolute joints apart"));
}

TEST_F(UrdfLoaderTest, DeepChainOfFixedJointsLoads) {
  // 3000 links deep: the tree walk uses no recursion, so depth is bounded by memory only.
  std::string body;
  constexpr int kDepth = 3000;
  for (int i = 0; i <= kDepth; ++i) body += Link("a" + std::to_string(i));
  for (int i = 1; i <= kDepth; ++i) {
    body += Fixed("f" + std::to_string(i), "a" + std::to_string(i - 1), "a" + std::to_string(i));
  }
  const RobotModel model = LoadRobotModel(Write(Robot(body)));
  ASSERT_EQ(model.links.size(), static_cast<std::size_t>(kDepth + 1));
  EXPECT_EQ(model.links.back().name, "a" + std::to_string(kDepth));
  EXPECT_EQ(model.links.back().parent_link_index, kDepth - 1);
}

TEST_F(UrdfLoaderTest, PathThatIsAFolder) {
  const std::string path = folder_.string();
  const std::string message = ModelErrorOfRobot(path);
  EXPECT_THAT(message, HasSubstr(path + ": error: the URDF path is a folder, not a file"));
  EXPECT_THAT(message, HasSubstr("Fix: give the path of the .urdf file itself"));
  EXPECT_THAT(ChainErrorOf(path), HasSubstr("is a folder"));
}

TEST_F(UrdfLoaderTest, UnknownBaseLink) {
  const std::string path = Write(TwoJointChain());
  const std::string message = ChainErrorOf(path, "nope", "c");
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("link 'nope'"));
  EXPECT_THAT(message, HasSubstr("valid link names include 'a', 'b', 'c'"));
  EXPECT_THAT(message, HasSubstr("Fix: pass one of the model's link names as base_link"));
}

TEST_F(UrdfLoaderTest, UnknownTipLink) {
  const std::string path = Write(TwoJointChain());
  const std::string message = ChainErrorOf(path, "a", "left_hand");
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("link 'left_hand'"));
  EXPECT_THAT(message, HasSubstr("valid link names include"));
  EXPECT_THAT(message, HasSubstr("as tip_link"));
}

TEST_F(UrdfLoaderTest, TipNotADescendantOfBase) {
  const std::string path = Write(TwoJointChain());
  const std::string message = ChainErrorOf(path, "c", "a");
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("link 'a'"));
  EXPECT_THAT(message, HasSubstr("not a descendant of base link 'c'"));
  EXPECT_THAT(message, HasSubstr("Fix: choose a base link among the tip's ancestors"));
}

class UnsupportedJointTest : public UrdfLoaderTest,
                             public ::testing::WithParamInterface<std::string> {};

TEST_P(UnsupportedJointTest, OnTheChainIsRejected) {
  const std::string type = GetParam();
  const std::string odd = "  <joint name=\"odd\" type=\"" + type +
                          "\">\n    <parent link=\"b\"/>\n    <child link=\"c\"/>\n"
                          "    <axis xyz=\"0 1 0\"/>\n"
                          "    <limit lower=\"0\" upper=\"0.1\" velocity=\"1\" effort=\"1\"/>\n"
                          "  </joint>\n";
  const std::string path =
      Write(Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") + odd));
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path + ":"));
  EXPECT_THAT(message, HasSubstr("joint 'odd'"));
  EXPECT_THAT(message, HasSubstr("a " + type + " joint lies on the chain"));
  EXPECT_THAT(message, HasSubstr("supports only revolute joints"));
  EXPECT_THAT(message, HasSubstr("Fix: make the joint revolute"));
  // Off the chain the same joint is fine.
  EXPECT_EQ(LoadChainFromUrdf(path, "a", "b").joints.size(), 1u);
  EXPECT_NO_THROW(LoadRobotModel(path));
}

INSTANTIATE_TEST_SUITE_P(Types, UnsupportedJointTest,
                         ::testing::Values("prismatic", "continuous", "floating", "planar"));

TEST_F(UrdfLoaderTest, RevoluteWithoutLimit) {
  const std::string path =
      Write(Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") +
                  Revolute("j2", "b", "c", "0 0 0.1", "0 0 1", "")));
  const std::string message = ChainErrorOf(path);
  // j2 starts on line 13 of the generated file (2 header lines, 3 links, 7 lines for j1).
  EXPECT_THAT(message, HasSubstr(path + ":13:"));
  EXPECT_THAT(message, HasSubstr("joint 'j2'"));
  EXPECT_THAT(message, HasSubstr("has no <limit> element"));
  EXPECT_THAT(message, HasSubstr("Fix: add <limit lower="));
}

TEST_F(UrdfLoaderTest, LowerLimitAboveUpper) {
  const std::string path =
      Write(Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") +
                  Revolute("j2", "b", "c", "0 0 0.1", "0 0 1",
                           "<limit lower=\"0.5\" upper=\"-0.5\" velocity=\"1\" effort=\"1\"/>")));
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path + ":13:"));
  EXPECT_THAT(message, HasSubstr("joint 'j2'"));
  EXPECT_THAT(message, HasSubstr("lower 0.5 is greater than upper -0.5"));
  EXPECT_THAT(message, HasSubstr("Fix: swap them"));
}

class VelocityLimitTest : public UrdfLoaderTest,
                          public ::testing::WithParamInterface<std::string> {};

TEST_P(VelocityLimitTest, NonPositiveIsRejected) {
  const std::string path = Write(Robot(
      Link("a") + Link("b") + Link("c") +
      Revolute("j1", "a", "b", "0 0 0.1", "0 0 1",
               "<limit lower=\"-1\" upper=\"1\" velocity=\"" + GetParam() + "\" effort=\"1\"/>") +
      Revolute("j2", "b", "c")));
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("joint 'j1'"));
  EXPECT_THAT(message, HasSubstr("velocity " + GetParam() + " is not positive"));
  EXPECT_THAT(message, HasSubstr("Fix: give the joint's maximum speed as a positive velocity"));
}

INSTANTIATE_TEST_SUITE_P(Values, VelocityLimitTest, ::testing::Values("0", "-1.5"));

struct BadNumber {
  std::string label;
  std::string attribute_text;  // replaces a well-formed attribute in the file
  std::string element;         // expected in the message
  std::string what;            // expected in the message
};

void PrintTo(const BadNumber& bad, std::ostream* os) { *os << bad.label; }

class BadNumberTest : public UrdfLoaderTest, public ::testing::WithParamInterface<BadNumber> {};

TEST_P(BadNumberTest, IsRejectedWithTheLine) {
  const BadNumber& bad = GetParam();
  std::string text =
      Robot(Link("a") +
            Link("b",
                 "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" "
                 "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>") +
            Link("c") + Revolute("j1", "a", "b") + Revolute("j2", "b", "c"));
  // Replace the first occurrence of the attribute's name="..." with the bad text.
  const std::string name = bad.attribute_text.substr(0, bad.attribute_text.find('='));
  const std::size_t found = text.find(" " + name + "=\"");
  ASSERT_NE(found, std::string::npos);
  const std::size_t start = found + 1;
  const std::size_t end = text.find('"', text.find('"', start) + 1) + 1;
  text.replace(start, end - start, bad.attribute_text);
  const std::string path = Write(text);
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path + ":"));
  EXPECT_THAT(message, HasSubstr(bad.element));
  EXPECT_THAT(message, HasSubstr(bad.what));
  EXPECT_THAT(message, HasSubstr("Fix: write"));
}

INSTANTIATE_TEST_SUITE_P(
    Values, BadNumberTest,
    ::testing::Values(BadNumber{"NanInOrigin", "xyz=\"0 nan 0.1\"",
                                "joint 'j1', <origin xyz=\"0 nan 0.1\">",
                                "'nan' is not a finite number"},
                      BadNumber{"InfInInertia", "ixx=\"inf\"", "link 'b', <inertia ixx=\"inf\">",
                                "'inf' is not a finite number"},
                      BadNumber{"OverflowInLimit", "upper=\"1e999\"",
                                "joint 'j1', <limit upper=\"1e999\">", "out of the range"},
                      BadNumber{"WordAsMass", "value=\"heavy\"", "link 'b', <mass value=\"heavy\">",
                                "'heavy' is not a number"},
                      BadNumber{"TooFewRpy", "rpy=\"0 0\"", "joint 'j1', <origin rpy=\"0 0\">",
                                "expected 3 number(s), found 2"}));

TEST_F(UrdfLoaderTest, ChainWithoutRevoluteJoints) {
  const std::string path = Write(
      Robot(Link("a") + Link("b") + Link("c") + Fixed("f", "a", "b") + Revolute("j", "a", "c")));
  const std::string message = ChainErrorOf(path, "a", "b");
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, HasSubstr("chain 'a' -> 'b'"));
  EXPECT_THAT(message, HasSubstr("has no revolute joint"));
  EXPECT_THAT(message, HasSubstr("Fix: choose a tip link"));
  EXPECT_THAT(ChainErrorOf(path, "a", "a"), HasSubstr("has no revolute joint"));
}

TEST_F(UrdfLoaderTest, ZeroAxis) {
  const std::string path =
      Write(Robot(Link("a") + Link("b") + Link("c") + Revolute("j1", "a", "b") +
                  Revolute("j2", "b", "c", "0 0 0.1", "0 0 0")));
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path + ":13:"));
  EXPECT_THAT(message, HasSubstr("joint 'j2'"));
  EXPECT_THAT(message, HasSubstr("is the zero vector"));
  EXPECT_THAT(message, HasSubstr("Fix: give a non-zero axis"));
}

TEST_F(UrdfLoaderTest, NegativeMass) {
  const std::string path =
      Write(Robot(Link("a") +
                  Link("b",
                       "<inertial><mass value=\"-2\"/><inertia ixx=\"1\" ixy=\"0\" "
                       "ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>") +
                  Link("c") + Revolute("j1", "a", "b") + Revolute("j2", "b", "c")));
  const std::string message = ChainErrorOf(path);
  EXPECT_THAT(message, HasSubstr(path + ":4:"));
  EXPECT_THAT(message, HasSubstr("link 'b'"));
  EXPECT_THAT(message, HasSubstr("-2 is negative"));
  EXPECT_THAT(message, HasSubstr("Fix: give a non-negative mass"));
}

struct BadCapsule {
  std::string label;
  std::string cylinder;  // the <n>_capsule element's geometry
  std::string cap0;      // origin xyz and geometry of cap0, or "" to omit it
  std::string cap1;
  std::string element;  // expected in the message
  std::string what;     // expected in the message
};

void PrintTo(const BadCapsule& bad, std::ostream* os) { *os << bad.label; }

class BadCapsuleTest : public UrdfLoaderTest, public ::testing::WithParamInterface<BadCapsule> {};

TEST_P(BadCapsuleTest, IsRejected) {
  const BadCapsule& bad = GetParam();
  auto element = [](const std::string& name, const std::string& xyz, const std::string& geometry) {
    return "\n    <collision name=\"" + name + "\"><origin xyz=\"" + xyz + "\"/><geometry>" +
           geometry + "</geometry></collision>";
  };
  std::string geometry;
  if (!bad.cylinder.empty()) geometry += element("arm_capsule", "0 0 0.1", bad.cylinder);
  if (!bad.cap0.empty()) {
    geometry += element("arm_capsule_cap0", bad.cap0.substr(0, bad.cap0.find('|')),
                        bad.cap0.substr(bad.cap0.find('|') + 1));
  }
  if (!bad.cap1.empty()) {
    geometry += element("arm_capsule_cap1", bad.cap1.substr(0, bad.cap1.find('|')),
                        bad.cap1.substr(bad.cap1.find('|') + 1));
  }
  const std::string path = Write(Robot(Link("a") + Link("b", geometry + "\n  ") + Link("c") +
                                       Revolute("j1", "a", "b") + Revolute("j2", "b", "c")));
  const std::string message = ModelErrorOfRobot(path);
  EXPECT_THAT(message, HasSubstr(path + ":"));
  EXPECT_THAT(message, HasSubstr("link 'b', collision '" + bad.element + "'"));
  EXPECT_THAT(message, HasSubstr(bad.what));
  EXPECT_THAT(message, HasSubstr("Fix:"));
  EXPECT_THAT(message, HasSubstr("a capsule is a <cylinder> named <n>_capsule"));
  // The chain loader reads no geometry.
  EXPECT_NO_THROW(LoadChainFromUrdf(path, "a", "c"));
}

const char kCylinder[] = "<cylinder radius=\"0.05\" length=\"0.2\"/>";
const char kSphere[] = "<sphere radius=\"0.05\"/>";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadCapsuleTest,
    ::testing::Values(BadCapsule{"MissingCap", kCylinder, std::string("0 0 0|") + kSphere, "",
                                 "arm_capsule", "has no sphere 'arm_capsule_cap1'"},
                      BadCapsule{"RadiusMismatch", kCylinder, std::string("0 0 0|") + kSphere,
                                 "0 0 0.2|<sphere radius=\"0.06\"/>", "arm_capsule_cap1",
                                 "cap radius 0.06 differs from the cylinder radius 0.05"},
                      BadCapsule{"MisplacedCap", kCylinder, std::string("0 0 0.05|") + kSphere,
                                 std::string("0 0 0.2|") + kSphere, "arm_capsule_cap0",
                                 "is not at the cylinder's -z end (0, 0, 0)"},
                      BadCapsule{"OrphanCap", "", std::string("0 0 0|") + kSphere, "",
                                 "arm_capsule_cap0", "has no cylinder 'arm_capsule'"},
                      BadCapsule{"CapNotASphere", kCylinder, std::string("0 0 0|") + kSphere,
                                 "0 0 0.2|<box size=\"0.1 0.1 0.1\"/>", "arm_capsule_cap1",
                                 "must be a <sphere>"},
                      BadCapsule{"CapsuleNotACylinder", "<box size=\"0.1 0.1 0.2\"/>",
                                 std::string("0 0 0|") + kSphere, std::string("0 0 0.2|") + kSphere,
                                 "arm_capsule", "must be a <cylinder>"}));

}  // namespace
}  // namespace reflex::world
