// The scenario runner and the `reflex` command: byte-identical records whatever the number of
// worker threads, atomic run folders, a clean replacement on a second run, the key frame
// rendered identically twice, and bad input refused before anything is written.

#include "scenarios/runner.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "render/renderer.h"
#include "scenarios/frames.h"
#include "scenarios/scenario_loader.h"

namespace reflex::suite {
namespace {

namespace fs = std::filesystem;

// Two short obstacle scenarios (one swept twice) on the rigid and kinematic plants.
constexpr const char* kScenario = R"(
name: runner_test
robot:
  urdf: baxter/baxter.urdf
  manipulability_reference: baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  waypoints:
    - {time: 0.8, offset: [0, 0, 0.05]}
duration: 1.0
obstacles:
  - name: ball
    radius: 0.05
    motion: {type: oscillation, centre: [0.45, 0.45, 0.62], axis: [0, 0, 1], amplitude: 0.05,
             frequency: 1.0}
controller:
  alpha: [0, 5000]
plant:
  type: [kinematic, rigid]
)";

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<engine::Scenario> Load() {
  return scenario::LoadScenarioFromString(kScenario, "runner_test.yaml", REFLEX_ASSET_DIR);
}

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("reflex_runner_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(RunnerTest, RecordsAreByteIdenticalWithOneOrTwoThreads) {
  const auto runs = Load();
  ASSERT_EQ(runs.size(), 4u);
  RunOptions one;
  one.out = Fresh("one");
  one.jobs = 1;
  one.images = one.plots = false;
  one.quiet = true;
  RunOptions two = one;
  two.out = Fresh("two");
  two.jobs = 2;
  const auto a = RunAll(runs, one);
  const auto b = RunAll(runs, two);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ASSERT_TRUE(a[i].ok) << a[i].error;
    ASSERT_TRUE(b[i].ok) << b[i].error;
    for (const char* file : {"timeseries.csv", "summary.json"}) {
      const std::string x = Slurp(a[i].dir / file), y = Slurp(b[i].dir / file);
      EXPECT_FALSE(x.empty());
      EXPECT_EQ(x, y) << a[i].dir / file;
    }
  }
}

TEST(RunnerTest, SecondRunReplacesTheFolderCleanlyAndLeavesNoPartialFolder) {
  auto runs = Load();
  runs.resize(1);
  RunOptions options;
  options.out = Fresh("replace");
  options.images = options.plots = false;
  options.quiet = true;
  const auto first = RunAll(runs, options);
  ASSERT_TRUE(first[0].ok);
  std::ofstream(first[0].dir / "stale.txt") << "from an older run\n";
  const auto second = RunAll(runs, options);
  ASSERT_TRUE(second[0].ok);
  EXPECT_FALSE(fs::exists(second[0].dir / "stale.txt"));
  EXPECT_TRUE(fs::exists(second[0].dir / "summary.json"));
  for (const auto& entry : fs::directory_iterator(second[0].dir.parent_path())) {
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
  }
}

TEST(RunnerTest, AFailingRunLeavesNoFolder) {
  auto runs = Load();
  runs.resize(1);
  runs[0].urdf = "/nonexistent/baxter.urdf";  // fails inside the run, after validation
  RunOptions options;
  options.out = Fresh("failing");
  options.images = options.plots = false;
  options.quiet = true;
  const auto outcome = RunAll(runs, options);
  EXPECT_FALSE(outcome[0].ok);
  EXPECT_NE(outcome[0].error.find("/nonexistent/baxter.urdf"), std::string::npos)
      << outcome[0].error;
  EXPECT_FALSE(fs::exists(RunFolder(options.out, runs[0])));
  for (const auto& entry : fs::directory_iterator(options.out / runs[0].name)) {
    ADD_FAILURE() << "left behind: " << entry.path();
  }
}

TEST(RunnerTest, KeyFrameRendersIdenticallyTwice) {
  auto runs = Load();
  engine::Simulator a(runs[1]), b(runs[1]);
  a.Run();
  b.Run();
  render::Renderer renderer;
  const int k = static_cast<int>(a.result().ticks.size()) / 2;
  const render::Image x = RenderTick(&renderer, a, k, 320, 240, Caption(a, k));
  const render::Image y = RenderTick(&renderer, b, k, 320, 240, Caption(b, k));
  ASSERT_EQ(x.rgba.size(), y.rgba.size());
  EXPECT_TRUE(x.rgba == y.rgba);
  // And it shows something: the robot and the sphere leave most pixels non-background.
  int differing = 0;
  for (std::size_t i = 0; i < x.rgba.size(); i += 4) differing += x.rgba[i] != x.rgba[0];
  EXPECT_GT(differing, 320 * 240 / 20);
}

// The command: bad input exits 2 and writes nothing.
int Reflex(const std::string& args, std::string* output) {
  const std::string command = std::string(REFLEX_COMMAND) + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  char buf[4096];
  output->clear();
  while (std::fgets(buf, sizeof(buf), pipe) != nullptr) *output += buf;
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ReflexCommandTest, UnknownKeyIsRefusedWithFileLineAndNothingIsWritten) {
  const fs::path dir = Fresh("cli_bad");
  fs::create_directories(dir);
  std::string text = kScenario;
  text.replace(text.find("alpha:"), 6, "alpah:");
  const fs::path file = dir / "bad.yaml";
  std::ofstream(file) << text;
  fs::copy(fs::path(REFLEX_ASSET_DIR) / "baxter", dir / "baxter", fs::copy_options::recursive);
  std::string output;
  EXPECT_EQ(Reflex("run " + file.string() + " --out " + (dir / "out").string(), &output), 2)
      << output;
  EXPECT_NE(output.find("bad.yaml:"), std::string::npos) << output;
  EXPECT_NE(output.find("alpah"), std::string::npos) << output;
  EXPECT_NE(output.find("alpha"), std::string::npos) << output;  // the suggestion
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(ReflexCommandTest, UnwritableOutputFolderIsAClearError) {
  const fs::path dir = Fresh("cli_unwritable");
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "x";
  std::string output;
  const std::string scenario = std::string(REFLEX_SCENARIO_DIR) + "/paper_s1_relaxed.yaml";
  EXPECT_EQ(Reflex("run " + scenario + " --out " + (dir / "file" / "out").string(), &output), 2)
      << output;
  EXPECT_NE(output.find("output folder"), std::string::npos) << output;
}

TEST(ReflexCommandTest, HelpAndUnknownFlag) {
  std::string output;
  EXPECT_EQ(Reflex("--help", &output), 0);
  EXPECT_NE(output.find("usage: reflex run FILE"), std::string::npos) << output;
  EXPECT_EQ(Reflex("run --frobnicate", &output), 2);
  EXPECT_NE(output.find("--frobnicate"), std::string::npos) << output;
}

}  // namespace
}  // namespace reflex::suite
