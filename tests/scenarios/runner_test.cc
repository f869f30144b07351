// The scenario runner and the `reflex` command: byte-identical records whatever the number of
// worker threads, atomic run folders, a clean replacement on a second run, the key frame
// rendered identically twice, and bad input refused before anything is written; run outcomes
// (completed, stopped safely, failed) in the console, summary.md, report.html, summary.json and
// the exit status; SIGINT and SIGTERM, a killed run's leftovers, reruns with fewer runs, names
// that would collide with the suite's files, a full disk and an unwritable folder.

#include "scenarios/runner.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>

#include "render/renderer.h"
#include "scenarios/command.h"
#include "scenarios/frames.h"
#include "scenarios/scenario_loader.h"
#include "scenarios/suite_report.h"
#include "tests/run_command.h"

namespace reflex::scenarios {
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
  return scenarios::LoadScenarioFromString(kScenario, "runner_test.yaml", REFLEX_ASSET_DIR);
}

fs::path Fresh(const std::string& name) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("reflex_runner_" + name + "_" + std::to_string(::getpid()));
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
    for (const char* file :
         {"timeseries.csv", "obstacles.csv", "joint_events.csv", "summary.json"}) {
      const std::string x = Slurp(a[i].dir / file), y = Slurp(b[i].dir / file);
      EXPECT_FALSE(x.empty()) << a[i].dir / file;  // at least the header line
      EXPECT_EQ(x, y) << a[i].dir / file;
    }
    // What the suite keeps of a run: one value per tick, the tick count of timeseries.csv (one
    // line a tick after the header).
    ASSERT_NE(a[i].series, nullptr);
    const std::string csv = Slurp(a[i].dir / "timeseries.csv");
    const auto lines = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n'));
    EXPECT_EQ(a[i].series->t.size() + 1, lines);
    EXPECT_EQ(a[i].series->m_normalised.size(), a[i].series->t.size());
    EXPECT_EQ(a[i].series->p_hand.size(), a[i].series->t.size());
    EXPECT_EQ(a[i].series->t, b[i].series->t);
    EXPECT_EQ(a[i].series->m_normalised, b[i].series->m_normalised);
  }
  // Replay (for the figures that need a whole run) gives the run again, bit for bit.
  const std::unique_ptr<engine::Simulator> replay = Replay(a[1]);
  std::vector<double> m;
  for (const engine::TickRecord& k : replay->result().ticks)
    m.push_back(k.diagnostics.m_normalised);
  EXPECT_EQ(m, a[1].series->m_normalised);
}

// The tick's phases (engine::kTickPhases) in every run's timing.csv and timing.json and in the
// suite's summary.md: the six consecutive phases tile the tick (the same clock reads end one and
// start the next), the solves lie within the controller's phase, and each phase's statistics
// are ordered (median ≤ p99 ≤ max).
TEST(RunnerTest, TickPhasesTileTheTickAndAreSummarisedPerRun) {
  const auto runs = Load();
  RunOptions options;
  options.out = Fresh("phases");
  options.images = options.plots = false;
  options.quiet = true;
  const auto outcomes = RunAll(runs, options);
  WriteSuiteReport(outcomes, options.out, 1.0, false, false);
  const std::string md = Slurp(options.out / "summary.md");
  const auto table = md.find("## Tick phases");
  ASSERT_NE(table, std::string::npos) << md;
  for (const RunOutcome& o : outcomes) {
    ASSERT_TRUE(o.ok) << o.error;
    EXPECT_NE(md.find("| " + o.scenario.name + " | " + o.scenario.run + " | ", table),
              std::string::npos)
        << o.scenario.run;
    std::istringstream csv(Slurp(o.dir / "timing.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line,
              "t,world_us,distances_us,controller_us,solve_us,record_us,plant_us,check_us,tick_us");
    int rows = 0;
    while (std::getline(csv, line)) {
      std::vector<double> v;
      std::istringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
      ASSERT_EQ(v.size(), 9u) << line;
      const double tiled = v[1] + v[2] + v[3] + v[5] + v[6] + v[7];
      // 10 significant digits per value: the sum is exact to well under a nanosecond.
      EXPECT_NEAR(tiled, v[8], 1e-3 + 1e-8 * v[8]) << line;
      EXPECT_LE(v[4], v[3] + 1e-3) << line;  // solve within controller
      for (std::size_t k = 1; k < v.size(); ++k) EXPECT_GE(v[k], 0.0) << line;
      ++rows;
    }
    EXPECT_EQ(rows, o.summary.ticks);
    const std::string json = Slurp(o.dir / "timing.json");
    for (std::size_t p = 0; p < engine::kTickPhases.size(); ++p) {
      const std::string name = engine::kTickPhases[p].name;
      for (const char* suffix : {"_median_us", "_p99_us", "_max_us", "_p99_over_median"}) {
        EXPECT_NE(json.find("\"" + name + suffix + "\""), std::string::npos) << name << suffix;
      }
      const engine::TimeStats& st = o.phases[p];
      EXPECT_LE(st.median, st.p99) << name;
      EXPECT_LE(st.p99, st.max) << name;
    }
    EXPECT_EQ(o.tick.max, o.phases.back().max);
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
  return tests::RunCommand(std::string(REFLEX_COMMAND) + " " + args, output);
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

// `list` without a folder lists the repository's scenario files, one line each with its number
// of runs; a folder without scenario files is refused (it used to print nothing).
TEST(ReflexCommandTest, ListNamesEveryScenarioFileAndRefusesAnEmptyFolder) {
  std::string output;
  ASSERT_EQ(Reflex("list", &output), 0) << output;
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(REFLEX_SCENARIO_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    EXPECT_NE(output.find(entry.path().stem().string() + " "), std::string::npos)
        << entry.path() << " is not listed:\n"
        << output;
  }
  EXPECT_GT(files, 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(output.begin(), output.end(), '\n')), files)
      << output;
  const fs::path empty = Fresh("cli_list_empty");
  fs::create_directories(empty);
  EXPECT_EQ(Reflex("list " + empty.string(), &output), 2) << output;
  EXPECT_NE(output.find("no scenario files"), std::string::npos) << output;
}

// An output folder that cannot be made is an output error (3), not bad input, and the message
// names the folder.
TEST(ReflexCommandTest, UnwritableOutputFolderIsAClearError) {
  const fs::path dir = Fresh("cli_unwritable");
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "x";
  std::string output;
  const std::string scenario = std::string(REFLEX_SCENARIO_DIR) + "/paper_s1_relaxed.yaml";
  const fs::path out = dir / "file" / "out";
  EXPECT_EQ(Reflex("run " + scenario + " --out " + out.string(), &output), 3) << output;
  EXPECT_NE(output.find("output folder"), std::string::npos) << output;
  EXPECT_NE(output.find(out.string()), std::string::npos) << output;
}

TEST(ReflexCommandTest, HelpListsTheExitCodesAndUnknownFlagIsRefused) {
  std::string output;
  EXPECT_EQ(Reflex("--help", &output), 0);
  EXPECT_NE(output.find("usage: reflex run FILE"), std::string::npos) << output;
  for (const char* code : {"\n  0 ", "\n  1 ", "\n  2 ", "\n  3 ", "\n  130 ", "143"}) {
    EXPECT_NE(output.find(code), std::string::npos) << "exit code " << code << " in\n" << output;
  }
  EXPECT_EQ(Reflex("run --frobnicate", &output), 2);
  EXPECT_NE(output.find("--frobnicate"), std::string::npos) << output;
}

// The paper's figures are written from the runs that ran, with images and plots: one file of
// scenario 1 with the sphere gives Figs. 5, 6 (plots) and 7 (renders) under out/paper, linked
// from report.html; the figures whose runs did not run say so instead of showing stale files.
TEST(ReflexCommandTest, PaperFiguresAreWrittenFromTheRunsThatRan) {
  const fs::path out = Fresh("paper_figures");
  std::string output;
  ASSERT_EQ(Reflex("run " + std::string(REFLEX_SCENARIO_DIR) + "/paper_s1_obstacle.yaml --out " +
                       out.string() + " --quiet",
                   &output),
            0)
      << output;
  for (const char* file :
       {"fig5_distance.png", "fig5_distance.svg", "fig6_m.png", "fig7_configurations.png"}) {
    EXPECT_TRUE(fs::exists(out / "paper" / file)) << file;
  }
  EXPECT_FALSE(fs::exists(out / "paper" / "fig3_m.png"));
  std::ifstream in(out / "report.html");
  std::stringstream html;
  html << in.rdbuf();
  const std::string h = html.str();
  EXPECT_NE(h.find("<img src=\"paper/fig7_configurations.png\""), std::string::npos);
  const std::size_t fig3 = h.find("<figure id=\"fig3\">");
  ASSERT_NE(fig3, std::string::npos);
  EXPECT_NE(h.find("not drawn: paper_s1_alpha did not run", fig3), std::string::npos);
  // The robots are named from the runs' scenarios (only the paper's ran here).
  EXPECT_NE(h.find("reproduced on <code>baxter.urdf</code> (base → left_hand). Summary"),
            std::string::npos);
  // No broken link: every file the report links exists, every in-page link has its target.
  const std::regex link(R"re((href|src)="([^"]+)")re");
  for (auto it = std::sregex_iterator(h.begin(), h.end(), link); it != std::sregex_iterator();
       ++it) {
    const std::string target = (*it)[2].str();
    if (target[0] == '#') {
      EXPECT_NE(h.find("id=\"" + target.substr(1) + "\""), std::string::npos) << target;
    } else {
      EXPECT_TRUE(fs::exists(out / target)) << target;
    }
  }
  // A second run into the same folder without plots leaves no stale figure behind.
  ASSERT_EQ(Reflex("run " + std::string(REFLEX_SCENARIO_DIR) + "/paper_s1_obstacle.yaml --out " +
                       out.string() + " --quiet --no-plots --no-images",
                   &output),
            0)
      << output;
  EXPECT_FALSE(fs::exists(out / "paper" / "fig5_distance.png"));
}

// The progress bar: counts, elapsed and time left, within its width.
TEST(ProgressBarTest, CountsElapsedAndTimeLeftWithinTheWidth) {
  const std::string none = ProgressBar(0, 0, 4, 0.0, 78);
  EXPECT_NE(none.find("0/4 runs  0 failed  0 s elapsed  ~? left"), std::string::npos) << none;
  const std::string half = ProgressBar(2, 1, 4, 10.0, 78);
  EXPECT_NE(half.find("2/4 runs  1 failed  10 s elapsed  ~10 s left"), std::string::npos) << half;
  EXPECT_LE(half.size(), 78u);
  const std::size_t hashes = static_cast<std::size_t>(std::count(half.begin(), half.end(), '#'));
  const std::size_t dots = static_cast<std::size_t>(std::count(half.begin(), half.end(), '.'));
  EXPECT_EQ(hashes, (hashes + dots) / 2);  // half the cells for half the runs
  EXPECT_NE(ProgressBar(1, 0, 3, 150.0, 78).find("2 min 30 s elapsed  ~5 min 00 s left"),
            std::string::npos);
  const std::string all = ProgressBar(3, 0, 3, 5.0, 78);
  EXPECT_EQ(std::count(all.begin(), all.begin() + static_cast<long>(all.find(']')), '.'), 0)
      << all;  // every cell full
  EXPECT_NE(all.find("~0 s left"), std::string::npos) << all;
}

// ---- Outcomes ----------------------------------------------------------------------------------

// A short kinematic scenario (0.3 s) for the command tests; `extra` is appended.
std::string Quick(const std::string& name, const std::string& extra = "") {
  return "name: " + name + R"(
robot:
  urdf: baxter/baxter.urdf
  manipulability_reference: baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  waypoints:
    - {time: 0.2, offset: [0, 0, 0.01]}
duration: 0.3
)" + extra;
}

// --progress bar draws the bar in place (carriage return, clear line) between the run lines and
// clears it at the end; --progress lines (and a pipe with the default) never do.
TEST(ReflexCommandTest, ProgressBarOnRequestPlainLinesOtherwise) {
  const fs::path dir = Fresh("progress");
  fs::create_directories(dir);
  std::ofstream(dir / "a.yaml") << Quick("a");
  fs::copy(fs::path(REFLEX_ASSET_DIR) / "baxter", dir / "baxter", fs::copy_options::recursive);
  std::string output;
  ASSERT_EQ(Reflex("run " + (dir / "a.yaml").string() + " --out " + (dir / "out").string() +
                       " --no-images --no-plots --progress bar",
                   &output),
            0)
      << output;
  EXPECT_NE(output.find("\r\033[K[#"), std::string::npos) << output;
  EXPECT_NE(output.find("1/1 runs  0 failed"), std::string::npos) << output;
  EXPECT_NE(output.find("[  1/1] a"), std::string::npos) << output;  // the run line stays
  ASSERT_EQ(Reflex("run " + (dir / "a.yaml").string() + " --out " + (dir / "out").string() +
                       " --no-images --no-plots",
                   &output),
            0)
      << output;
  EXPECT_EQ(output.find('\r'), std::string::npos) << output;  // a pipe: plain lines
  EXPECT_EQ(Reflex("run " + (dir / "a.yaml").string() + " --progress fancy", &output), 2);
  EXPECT_NE(output.find("expected auto, bar or lines"), std::string::npos) << output;
}

// reflex validate: every file checked as `run` would, one verdict per file, nothing written.
TEST(ReflexCommandTest, ValidateChecksEveryFileAndRunsNothing) {
  const fs::path dir = Fresh("validate");
  fs::create_directories(dir);
  std::ofstream(dir / "good.yaml") << Quick("good");
  std::string bad = Quick("bad");
  bad.replace(bad.find("duration:"), 9, "duraton:");
  std::ofstream(dir / "bad.yaml") << bad;
  fs::copy(fs::path(REFLEX_ASSET_DIR) / "baxter", dir / "baxter", fs::copy_options::recursive);
  std::string output;
  EXPECT_EQ(Reflex("validate " + (dir / "good.yaml").string(), &output), 0) << output;
  EXPECT_NE(output.find("good.yaml: ok, 1 run"), std::string::npos) << output;
  EXPECT_EQ(Reflex("validate " + (dir / "bad.yaml").string() + " " + (dir / "good.yaml").string(),
                   &output),
            2)
      << output;
  EXPECT_NE(output.find("bad.yaml:"), std::string::npos) << output;
  EXPECT_NE(output.find("duraton"), std::string::npos) << output;
  EXPECT_NE(output.find("good.yaml: ok"), std::string::npos) << output;  // the others still checked
  EXPECT_NE(output.find("1 of 2 files invalid"), std::string::npos) << output;
  EXPECT_EQ(Reflex("validate " + (dir / "missing.yaml").string(), &output), 2) << output;
  std::set<std::string> entries;  // nothing run or written beside the files
  for (const auto& e : fs::directory_iterator(dir)) entries.insert(e.path().filename().string());
  EXPECT_EQ(entries, (std::set<std::string>{"bad.yaml", "baxter", "good.yaml"}));
  EXPECT_FALSE(fs::exists("out/good"));
}

// A folder with the Baxter assets and `files` (name → text) in it.
fs::path Workspace(const std::string& name, const std::map<std::string, std::string>& files) {
  const fs::path dir = Fresh(name);
  fs::create_directories(dir);
  fs::copy(fs::path(REFLEX_ASSET_DIR) / "baxter", dir / "baxter", fs::copy_options::recursive);
  for (const auto& [file, text] : files) std::ofstream(dir / file) << text;
  return dir;
}

// Every entry below `dir` whose name marks it as half-written (a partial folder, a temporary
// file of an atomic writer).
std::vector<std::string> HiddenLeftovers(const fs::path& dir) {
  std::vector<std::string> found;
  if (!fs::exists(dir)) return found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".partial-") != std::string::npos || name.find(".tmp.") != std::string::npos ||
        name.find(".tmp-") != std::string::npos) {
      found.push_back(e.path().string());
    }
  }
  return found;
}

// Every file below `dir` with its bytes (for "left exactly as it was").
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = Slurp(e.path());
  }
  return files;
}

// The plant cannot take a single CVODE step: the run ends at the first tick.
const char* kPlantFails = "plant: {type: rigid, max_steps: 1}\n";

TEST(RunOutcomeTest, APlantFailureFailsTheRunWithItsReasonAndClaimsNoGoal) {
  auto runs = scenarios::LoadScenarioFromString(Quick("plant_fails", kPlantFails), "p.yaml",
                                                REFLEX_ASSET_DIR);
  RunOptions options;
  options.out = Fresh("plant_fails");
  options.images = options.plots = false;
  options.quiet = true;
  const auto outcome = RunAll(runs, options);
  ASSERT_EQ(outcome.size(), 1u);
  EXPECT_EQ(outcome[0].outcome, Outcome::kFailed);
  EXPECT_FALSE(outcome[0].ok);
  EXPECT_NE(outcome[0].reason.find("ended early"), std::string::npos) << outcome[0].reason;
  EXPECT_EQ(outcome[0].error, outcome[0].reason);
  EXPECT_FALSE(outcome[0].summary.goal_reached);
  const std::string json = Slurp(outcome[0].dir / "summary.json");
  EXPECT_NE(json.find("\"outcome\": \"failed\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"outcome_reason\": \"ended early"), std::string::npos) << json;
  EXPECT_NE(json.find("\"goal_reached\": false"), std::string::npos) << json;
  // Its folder holds every record file (the failed records are kept to show what happened),
  // but the suite keeps no series of it for its figures.
  for (const char* file : {"timeseries.csv", "obstacles.csv", "joint_events.csv", "timing.csv"}) {
    EXPECT_TRUE(fs::exists(outcome[0].dir / file)) << file;
  }
  EXPECT_EQ(outcome[0].series, nullptr);
}

// A non-finite value in a record fails a run that otherwise reached its duration; a run that
// ends under a safety stop is "stopped safely"; otherwise it completed.
TEST(RunOutcomeTest, ClassifyFromTheSummaryAndTheRecords) {
  engine::RunSummary s;
  s.completed = true;
  engine::SimulationResult r;
  r.ticks.resize(5);
  for (int k = 0; k < 5; ++k) r.ticks[static_cast<std::size_t>(k)].t = 0.01 * k;
  std::string reason;
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kCompleted);
  EXPECT_TRUE(reason.empty());
  s.non_finite_values = 2;
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kFailed);
  EXPECT_NE(reason.find("non-finite"), std::string::npos) << reason;
  s.non_finite_values = 0;
  r.ticks[3].events = engine::kEventSafeStop | engine::kEventHeldMeasurement;
  r.ticks[4].events = engine::kEventSafeStop | engine::kEventHeldMeasurement;
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kStoppedSafely);
  EXPECT_NE(reason.find("t = 0.030 s"), std::string::npos) << reason;
  EXPECT_NE(reason.find("2 ticks"), std::string::npos) << reason;
  r.ticks[4].events = 0;  // the arm moved again after the stop
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kCompleted);
  r.ticks[4].diagnostics.fallback = ik::Fallback::kSafeStop;
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kStoppedSafely);
  EXPECT_NE(reason.find("controller"), std::string::npos) << reason;
  s.completed = false;
  s.failure = "CVODE: too much work";
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kFailed);
  EXPECT_NE(reason.find("CVODE: too much work"), std::string::npos) << reason;
  r.ticks.clear();
  s.completed = true;
  EXPECT_EQ(Classify(s, r, &reason), Outcome::kFailed);
}

// A sensor that reads NaN until the end: the loop holds the last measurement for 3 ticks, then
// stops the arm; the run reaches its duration stopped safely (exit 0, not a failure).
TEST(RunOutcomeTest, ASafeStopAtTheEndIsStoppedSafely) {
  auto runs = scenarios::LoadScenarioFromString(
      Quick("safe_stop", "faults:\n  - {type: nan_measurement, time: 0.2, ticks: 20}\n"), "s.yaml",
      REFLEX_ASSET_DIR);
  RunOptions options;
  options.out = Fresh("safe_stop");
  options.images = options.plots = false;
  options.quiet = true;
  const auto outcome = RunAll(runs, options);
  ASSERT_EQ(outcome.size(), 1u);
  EXPECT_EQ(outcome[0].outcome, Outcome::kStoppedSafely) << outcome[0].reason;
  EXPECT_TRUE(outcome[0].ok);
  EXPECT_NE(outcome[0].reason.find("non-finite measurement"), std::string::npos)
      << outcome[0].reason;
  EXPECT_NE(Slurp(outcome[0].dir / "summary.json").find("\"outcome\": \"stopped safely\""),
            std::string::npos);
}

// The command: a failed run is FAILED on the console (with --quiet too), in summary.md and
// report.html (no "goal yes", the simulated time is what ran), and the exit status is 1.
TEST(ReflexCommandTest, AFailedRunIsFailedEverywhereAndExitsOne) {
  const fs::path dir = Workspace(
      "cli_failed", {{"ok.yaml", Quick("fine")}, {"bad.yaml", Quick("broken", kPlantFails)}});
  for (const char* quiet : {"", " --quiet"}) {
    SCOPED_TRACE(quiet);
    std::string output;
    const fs::path out = dir / "out";
    EXPECT_EQ(Reflex("run " + (dir / "ok.yaml").string() + " " + (dir / "bad.yaml").string() +
                         " --no-images --no-plots --out " + out.string() + quiet,
                     &output),
              1)
        << output;
    EXPECT_NE(output.find("broken / default"), std::string::npos) << output;
    EXPECT_NE(output.find("FAILED: ended early"), std::string::npos) << output;
    EXPECT_NE(output.find("1 of 2 runs FAILED"), std::string::npos) << output;
    const std::string md = Slurp(out / "summary.md");
    EXPECT_NE(md.find("1 completed, 0 stopped safely, 1 failed"), std::string::npos) << md;
    EXPECT_NE(md.find("| broken | default | **FAILED**: ended early"), std::string::npos) << md;
    EXPECT_NE(md.find("| fine | default | completed |"), std::string::npos) << md;
    EXPECT_EQ(md.find("5.0 s simulated"), std::string::npos) << md;
    EXPECT_NE(md.find("0.3 s simulated"), std::string::npos) << md;  // 0.30 s + one tick
    const std::string html = Slurp(out / "report.html");
    EXPECT_NE(html.find("FAILED</b> broken / default: ended early"), std::string::npos);
    const std::size_t row = html.find("<tr><td>default</td><td class=\"not\" colspan");
    ASSERT_NE(row, std::string::npos) << html;
    EXPECT_EQ(html.substr(row, html.find("</tr>", row) - row).find("yes"), std::string::npos);
  }
}

// ---- Interruption and reruns -------------------------------------------------------------------

// `reflex` with `args`, stdout and stderr into `log`; returns its pid.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(REFLEX_COMMAND));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(REFLEX_COMMAND, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits until `log` contains `text` (or 120 s pass: the test then fails).
bool WaitFor(const fs::path& log, const std::string& text) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < end) {
    if (Slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

int ExitStatus(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status)
                           : 1000 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Six runs of the same names, quick (kinematic, 0.3 s) or slow (series-elastic, 30 s each: a
// few seconds in all even on an idle machine, so a signal sent when the first has finished
// finds the next one running).
std::string Sweep(bool slow) {
  std::string text = Quick("sweep_test", std::string("controller: {alpha: [0, 1000, 2000, 3000, "
                                                     "4000, 5000]}\n") +
                                             (slow ? "plant: {type: series_elastic}\n" : ""));
  if (slow) text.replace(text.find("duration: 0.3"), 13, "duration: 30");
  return text;
}

void InterruptedBySignal(int signal, int expected_status) {
  const fs::path dir = Workspace("cli_signal_" + std::to_string(signal),
                                 {{"quick.yaml", Sweep(false)}, {"slow.yaml", Sweep(true)}});
  const fs::path out = dir / "out";
  std::string output;
  ASSERT_EQ(Reflex("run " + (dir / "quick.yaml").string() + " --no-images --no-plots --out " +
                       out.string() + " --quiet",
                   &output),
            0)
      << output;
  const auto before = Snapshot(out);
  const fs::path log = dir / "log.txt";
  const pid_t pid = Spawn({"run", (dir / "slow.yaml").string(), "--no-images", "--no-plots",
                           "--jobs", "1", "--out", out.string()},
                          log);
  ASSERT_TRUE(WaitFor(log, "[  1/6]")) << Slurp(log);  // one run finished, five to go
  ::kill(pid, signal);
  EXPECT_EQ(ExitStatus(pid), expected_status) << Slurp(log);
  const std::string text = Slurp(log);
  EXPECT_NE(text.find(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("left as it was"), std::string::npos) << text;
  EXPECT_TRUE(HiddenLeftovers(out).empty()) << HiddenLeftovers(out).front();
  // The previous output, the finished run included, is byte for byte what it was.
  EXPECT_TRUE(Snapshot(out) == before);
}

TEST(ReflexCommandTest, SigintStopsCleanlyWithExit130AndLeavesThePreviousOutput) {
  InterruptedBySignal(SIGINT, 130);
}

TEST(ReflexCommandTest, SigtermStopsCleanlyWithExit143AndLeavesThePreviousOutput) {
  InterruptedBySignal(SIGTERM, 143);
}

// A stop request (what the handlers do) makes RunAll throw Interrupted with no hidden folder
// left, whatever was running.
TEST(RunnerTest, AStopRequestLeavesNoPartialFolder) {
  auto runs = Load();
  RunOptions options;
  options.out = Fresh("stop_request");
  options.images = options.plots = false;
  options.quiet = true;
  RequestStop(SIGINT);
  try {
    RunAll(runs, options);
    ADD_FAILURE() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGINT);
  }
  ClearStopRequest();
  EXPECT_TRUE(HiddenLeftovers(options.out).empty());
  EXPECT_FALSE(fs::exists(RunFolder(options.out, runs[0])));
}

// What a SIGKILL leaves (a marked hidden partial folder, an empty one, temporary files of a dead
// process) is removed at the next start; hidden folders without the marker, and those of a
// living process, are not touched.
TEST(ReflexCommandTest, LeftoversOfAKilledRunAreRemovedAtTheNextStart) {
  const fs::path dir = Workspace("cli_leftovers", {{"quick.yaml", Quick("left")}});
  const fs::path out = dir / "out";
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string d = std::to_string(dead);
  fs::create_directories(out / "left" / (".default.partial-" + d));
  std::ofstream(out / "left" / (".default.partial-" + d) / kRunMarker) << "x";
  std::ofstream(out / "left" / (".default.partial-" + d) / "timeseries.csv") << "t\n0\n";
  fs::create_directories(out / "other" / (".run.partial-" + d));  // empty: killed after mkdir
  std::ofstream(out / ("summary.md.tmp." + d)) << "half";
  std::ofstream(out / "left" / ("sweep_path.png.tmp-" + d)) << "half";
  fs::create_directories(out / "left" / (".mine.partial-" + d));  // not Reflex's: no marker
  std::ofstream(out / "left" / (".mine.partial-" + d) / "notes.txt") << "keep me";
  const std::string alive = std::to_string(::getpid());
  fs::create_directories(out / "left" / (".busy.partial-" + alive));  // a living writer's
  std::ofstream(out / "left" / (".busy.partial-" + alive) / kRunMarker) << "x";
  std::string output;
  ASSERT_EQ(Reflex("run " + (dir / "quick.yaml").string() +
                       " --no-images --no-plots --quiet "
                       "--out " +
                       out.string(),
                   &output),
            0)
      << output;
  EXPECT_FALSE(fs::exists(out / "left" / (".default.partial-" + d)));
  EXPECT_FALSE(fs::exists(out / "other" / (".run.partial-" + d)));
  EXPECT_FALSE(fs::exists(out / ("summary.md.tmp." + d)));
  EXPECT_FALSE(fs::exists(out / "left" / ("sweep_path.png.tmp-" + d)));
  EXPECT_TRUE(fs::exists(out / "left" / (".mine.partial-" + d) / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "left" / (".busy.partial-" + alive)));
  EXPECT_TRUE(fs::exists(out / "left" / "default" / "summary.json"));
}

// The run folders of one scenario in `out` (those carrying the marker) and the runs summary.md
// lists for it.
std::set<std::string> RunFolders(const fs::path& scenario_dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(scenario_dir)) {
    if (e.is_directory() && fs::exists(e.path() / kRunMarker)) {
      names.insert(e.path().filename().string());
    }
  }
  return names;
}

std::set<std::string> ListedRuns(const fs::path& summary_md, const std::string& scenario) {
  std::set<std::string> names;
  std::istringstream in(Slurp(summary_md));
  const std::string prefix = "| " + scenario + " | ";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    names.insert(line.substr(prefix.size(), line.find(" |", prefix.size()) - prefix.size()));
  }
  return names;
}

// After a rerun with fewer runs the output folder holds exactly what summary.md lists; a folder
// the user put there (no marker) stays.
TEST(ReflexCommandTest, ARerunWithFewerRunsLeavesExactlyWhatTheSummaryLists) {
  std::string three = Quick("rerun", "controller: {alpha: [0, 1000, 5000]}\n");
  std::string two = Quick("rerun", "controller: {alpha: [0, 1000]}\n");
  const fs::path dir = Workspace("cli_rerun", {{"three.yaml", three}, {"two.yaml", two}});
  const fs::path out = dir / "out";
  std::string output;
  ASSERT_EQ(
      Reflex("run " + (dir / "three.yaml").string() + " --no-images --quiet --out " + out.string(),
             &output),
      0)
      << output;
  EXPECT_EQ(RunFolders(out / "rerun").size(), 3u);
  EXPECT_TRUE(fs::exists(out / "rerun" / "sweep_manipulability.png"));
  fs::create_directories(out / "rerun" / "my_notes");
  std::ofstream(out / "rerun" / "my_notes" / "n.txt") << "mine";
  ASSERT_EQ(Reflex("run " + (dir / "two.yaml").string() +
                       " --no-images --no-plots --quiet "
                       "--out " +
                       out.string(),
                   &output),
            0)
      << output;
  const std::set<std::string> expected = {"alpha_0", "alpha_1000"};
  EXPECT_EQ(RunFolders(out / "rerun"), expected);
  EXPECT_EQ(ListedRuns(out / "summary.md", "rerun"), expected);
  EXPECT_FALSE(fs::exists(out / "rerun" / "alpha_5000"));
  EXPECT_FALSE(fs::exists(out / "rerun" / "sweep_manipulability.png"));  // --no-plots: none new
  EXPECT_TRUE(fs::exists(out / "rerun" / "my_notes" / "n.txt"));
}

// A run that now fails leaves none of its earlier results: a set-up failure leaves no folder,
// a plant failure a folder with the new (failed) records only.
TEST(RunnerTest, AFailingRerunLeavesNoEarlierResults) {
  auto runs = scenarios::LoadScenarioFromString(Quick("fails_now"), "f.yaml", REFLEX_ASSET_DIR);
  RunOptions options;
  options.out = Fresh("fails_now");
  options.images = options.plots = false;
  options.quiet = true;
  ASSERT_TRUE(RunAll(runs, options)[0].ok);
  const fs::path folder = RunFolder(options.out, runs[0]);
  ASSERT_TRUE(fs::exists(folder / "timeseries.csv"));
  auto broken = runs;
  broken[0].urdf = "/nonexistent/baxter.urdf";
  EXPECT_FALSE(RunAll(broken, options)[0].ok);
  EXPECT_FALSE(fs::exists(folder));

  ASSERT_TRUE(RunAll(runs, options)[0].ok);
  const std::string old_csv = Slurp(folder / "timeseries.csv");
  auto failing = scenarios::LoadScenarioFromString(Quick("fails_now", kPlantFails), "f.yaml",
                                                   REFLEX_ASSET_DIR);
  const auto outcome = RunAll(failing, options);
  EXPECT_EQ(outcome[0].outcome, Outcome::kFailed);
  EXPECT_NE(Slurp(folder / "timeseries.csv"), old_csv);
  EXPECT_NE(Slurp(folder / "summary.json").find("\"outcome\": \"failed\""), std::string::npos);
}

// Scenario names that would collide with the suite's own files are refused with file:line:col and
// the fix, before anything is written.
TEST(ReflexCommandTest, NamesCollidingWithTheSuitesFilesAreRefused) {
  const fs::path dir = Workspace("cli_names", {{"a.yaml", Quick("summary")},
                                               {"b.yaml", Quick("report.html")},
                                               {"kinematics.yaml", Quick("x").substr(8)}});
  const fs::path out = dir / "out";
  std::string output;
  EXPECT_EQ(Reflex("run " + (dir / "a.yaml").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("a.yaml:1:7: error: the scenario name 'summary' collides"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("give `name:` another value"), std::string::npos) << output;
  EXPECT_EQ(Reflex("run " + (dir / "b.yaml").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("b.yaml:1:7: error: the scenario name 'report.html'"), std::string::npos)
      << output;
  // No `name:`: the name comes from the file, and the fix says so.
  EXPECT_EQ(Reflex("run " + (dir / "kinematics.yaml").string() + " --out " + out.string(), &output),
            2);
  EXPECT_NE(output.find("kinematics.yaml:1:1: error: the scenario name 'kinematics'"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("rename the file"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
}

// ---- Output errors -----------------------------------------------------------------------------

// The report cannot be written (its temporary file is /dev/full, which answers every write with
// ENOSPC): exit 3, a message naming summary.md, and the previous summary.md left in place.
TEST(ReflexCommandTest, ASummaryThatCannotBeWrittenExitsThreeAndKeepsThePreviousOne) {
  const fs::path dir = Workspace("cli_dev_full", {{"q.yaml", Quick("full")}});
  const fs::path out = dir / "out";
  const std::vector<std::string> args = {
      "run",       (dir / "q.yaml").string(), "--no-images", "--no-plots", "--quiet", "--out",
      out.string()};
  ASSERT_EQ(Main(args, "reflex", {}), 0);
  const std::string previous = Slurp(out / "summary.md");
  const fs::path temp = out.string() + "/summary.md.tmp." + std::to_string(::getpid());
  fs::create_symlink("/dev/full", temp);
  ::testing::internal::CaptureStderr();
  const int status = Main(args, "reflex", {});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 3) << err;
  EXPECT_NE(err.find((out / "summary.md").string()), std::string::npos) << err;
  EXPECT_NE(err.find("previous summary.md and report.html are left in place"), std::string::npos)
      << err;
  EXPECT_EQ(Slurp(out / "summary.md"), previous);
  std::error_code ec;
  fs::remove(temp, ec);
}

// A full disk (a 1 MiB tmpfs, filled up): exit 3, the path named, and the previous complete
// output left exactly as it was, with nothing half-written. Needs root to mount; skipped
// otherwise (the /dev/full test above covers the report without it).
TEST(ReflexCommandTest, AFullDiskExitsThreeAndLeavesThePreviousOutput) {
  const fs::path dir = Workspace("cli_full_disk", {{"q.yaml", Quick("disk")}});
  const fs::path mount = dir / "mnt";
  fs::create_directories(mount);
  if (::mount("tmpfs", mount.c_str(), "tmpfs", 0, "size=1m") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  }
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount(p.c_str()); }
  } unmount{mount};
  const fs::path out = mount / "out";
  std::string output;
  ASSERT_EQ(Reflex("run " + (dir / "q.yaml").string() + " --no-images --no-plots --quiet --out " +
                       out.string(),
                   &output),
            0)
      << output;
  const auto before = Snapshot(out);
  {  // Fill the disk but for 8 KiB: less than one run's timeseries.csv (~60 KiB here).
    std::ofstream filler(mount / "filler", std::ios::binary);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), block.size())) {
    }
  }
  std::error_code ec;
  fs::resize_file(mount / "filler", fs::file_size(mount / "filler") - 8192, ec);
  EXPECT_EQ(Reflex("run " + (dir / "q.yaml").string() + " --no-images --no-plots --quiet --out " +
                       out.string(),
                   &output),
            3)
      << output;
  EXPECT_NE(output.find(out.string()), std::string::npos) << output;
  EXPECT_NE(output.find("left in place"), std::string::npos) << output;
  EXPECT_TRUE(HiddenLeftovers(out).empty()) << HiddenLeftovers(out).front();
  EXPECT_TRUE(Snapshot(out) == before);
}

}  // namespace
}  // namespace reflex::scenarios
