// Sweeps past one machine and the QPs of any run: `reflex run --shard K/N` (the parts partition
// the expanded runs whatever the order of the files, share an output folder without removing
// each other's runs, bad values refused), `reflex report DIR...` (the merged runs equal the local
// ones exactly, field by field and in the claims; the merged summary.md equals the local one
// but for the wall times; bad input refused with nothing written) and `reflex run --dump-qp DIR`
// (one reflex-qp file per tick of a run with an obstacle, replayed by reflex_qp_replay to the
// tick's command).

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "scenarios/claims.h"
#include "scenarios/paper_figures.h"
#include "scenarios/run_record.h"
#include "scenarios/runner.h"
#include "scenarios/scenario_loader.h"
#include "tests/run_command.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

// Four short runs with an oscillating obstacle (α × plant), and a second file of two.
constexpr const char* kSweep = R"(
name: sweep_a
robot:
  urdf: baxter/baxter.urdf
  manipulability_reference: baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  waypoints:
    - {time: 0.4, offset: [0, 0, 0.03]}
duration: 0.5
obstacles:
  - name: ball
    radius: 0.05
    motion: {type: oscillation, centre: [0.45, 0.45, 0.62], axis: [0, 0, 1], amplitude: 0.05,
             frequency: 1.0}
controller:
  alpha: [0, 5000]
plant:
  type: [kinematic, rigid]
report:
  claims:
    - id: R1
      check: distance_kept_or_reported
      statement: "every run with the distance constraint keeps the arm outside d_s"
      paper: "never below d_s"
)";
constexpr const char* kOther = R"(
name: sweep_b
robot:
  urdf: baxter/baxter.urdf
  manipulability_reference: baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  waypoints:
    - {time: 0.4, offset: [0, 0.03, 0]}
duration: 0.5
controller:
  alpha: [0, 1000]
)";

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path Workspace(const std::string& name) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("reflex_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy(fs::path(REFLEX_ASSET_DIR) / "baxter", dir / "baxter", fs::copy_options::recursive);
  std::ofstream(dir / "a.yaml") << kSweep;
  std::ofstream(dir / "b.yaml") << kOther;
  return dir;
}

int Shell(const std::string& command, std::string* output) {
  return tests::RunCommand(command, output);
}
int Reflex(const std::string& args, std::string* output) {
  return Shell(std::string(REFLEX_COMMAND) + " " + args, output);
}

// The "scenario/run" folders with a record under `out`.
std::set<std::string> RunsIn(const fs::path& out) {
  std::set<std::string> runs;
  if (!fs::exists(out)) return runs;
  for (const auto& s : fs::directory_iterator(out)) {
    if (!s.is_directory() || s.path().filename().string()[0] == '.') continue;
    for (const auto& r : fs::directory_iterator(s.path())) {
      if (fs::exists(r.path() / kRunRecord)) {
        runs.insert(s.path().filename().string() + "/" + r.path().filename().string());
      }
    }
  }
  return runs;
}

constexpr const char* kQuick = " --no-images --no-plots --quiet --jobs 2";

TEST(ShardTest, ThePartsPartitionTheExpandedRunsWhateverTheOrderOfTheFiles) {
  const fs::path dir = Workspace("parts");
  const std::string a = (dir / "a.yaml").string(), b = (dir / "b.yaml").string();
  std::string output;
  std::set<std::string> all;
  std::vector<std::set<std::string>> parts;
  for (int k = 1; k <= 3; ++k) {
    const fs::path out = dir / ("ab" + std::to_string(k));
    ASSERT_EQ(Reflex("run " + a + " " + b + " --shard " + std::to_string(k) + "/3 --out " +
                         out.string() + kQuick,
                     &output),
              0)
        << output;
    parts.push_back(RunsIn(out));
    EXPECT_EQ(parts.back().size(), 2u) << k;  // 6 runs, round robin
    for (const std::string& r : parts.back()) EXPECT_TRUE(all.insert(r).second) << r;  // disjoint
    // The other order of the files gives the same part.
    const fs::path other = dir / ("ba" + std::to_string(k));
    ASSERT_EQ(Reflex("run " + b + " " + a + " --shard " + std::to_string(k) + "/3 --out " +
                         other.string() + kQuick,
                     &output),
              0)
        << output;
    EXPECT_EQ(RunsIn(other), parts.back()) << k;
  }
  EXPECT_EQ(all.size(), 6u);  // the union is the whole expansion
  ASSERT_EQ(Reflex("run " + a + " " + b + " --out " + (dir / "whole").string() + kQuick, &output),
            0);
  EXPECT_EQ(RunsIn(dir / "whole"), all);
  // Two parts into one folder: the second keeps the first's runs.
  const fs::path shared = dir / "shared";
  for (int k = 1; k <= 2; ++k) {
    ASSERT_EQ(Reflex("run " + a + " " + b + " --shard " + std::to_string(k) + "/2 --out " +
                         shared.string() + kQuick,
                     &output),
              0)
        << output;
  }
  EXPECT_EQ(RunsIn(shared), all);
}

TEST(ShardTest, BadValuesAreRefusedAndNothingIsWritten) {
  const fs::path dir = Workspace("bad_shard");
  const std::string a = (dir / "a.yaml").string();
  std::string output;
  for (const std::string v : {"0/3", "4/3", "1/0", "x", "2", "1/2/3", "1/", "/2", "-1/2"}) {
    EXPECT_EQ(Reflex("run " + a + " --shard " + v + " --out " + (dir / "out").string(), &output), 2)
        << v << ": " << output;
    EXPECT_NE(output.find("--shard " + v + ": expected K/N"), std::string::npos) << output;
  }
  // More parts than runs: the empty part is refused, with the largest N that works.
  EXPECT_EQ(Reflex("run " + a + " --shard 5/5 --out " + (dir / "out").string(), &output), 2);
  EXPECT_NE(output.find("expand into 4 runs only"), std::string::npos) << output;
  EXPECT_NE(output.find("N <= 4"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Everything of two outcomes the report uses, compared exactly.
void ExpectSame(const RunOutcome& a, const RunOutcome& b) {
  const std::string what = a.scenario.name + "/" + a.scenario.run;
  EXPECT_EQ(a.scenario.name, b.scenario.name);
  EXPECT_EQ(a.scenario.run, b.scenario.run);
  EXPECT_EQ(engine::SummaryJson(a.summary), engine::SummaryJson(b.summary)) << what;
  // SummaryJson prints 10 digits: the figures the claims compare are also equal bit for bit.
  EXPECT_EQ(a.summary.min_distance, b.summary.min_distance) << what;
  EXPECT_EQ(a.summary.max_m_normalised, b.summary.max_m_normalised) << what;
  EXPECT_EQ(a.summary.distance_margin, b.summary.distance_margin) << what;
  EXPECT_EQ(a.outcome, b.outcome) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
  EXPECT_EQ(a.wall_s, b.wall_s) << what;
  EXPECT_EQ(a.tick.median, b.tick.median) << what;
  EXPECT_EQ(a.solve.p99, b.solve.p99) << what;
  for (std::size_t p = 0; p < a.phases.size(); ++p) EXPECT_EQ(a.phases[p].max, b.phases[p].max);
  EXPECT_EQ(a.plots, b.plots) << what;
  EXPECT_EQ(a.notes, b.notes) << what;
  ASSERT_EQ(a.frames.size(), b.frames.size()) << what;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    EXPECT_EQ(a.frames[f].name, b.frames[f].name);
    EXPECT_EQ(a.frames[f].what, b.frames[f].what);
    EXPECT_EQ(a.frames[f].tick, b.frames[f].tick);
  }
  ASSERT_TRUE(a.series && b.series) << what;
  const RunSeries &s = *a.series, &t = *b.series;
  EXPECT_EQ(s.t, t.t) << what;
  EXPECT_EQ(s.m_normalised, t.m_normalised) << what;
  EXPECT_EQ(s.min_distance, t.min_distance) << what;
  EXPECT_EQ(s.position_error, t.position_error) << what;
  EXPECT_EQ(s.orientation_error, t.orientation_error) << what;
  EXPECT_EQ(s.slack_norm, t.slack_norm) << what;
  EXPECT_EQ(s.p_hand, t.p_hand) << what;
  EXPECT_EQ(s.p_ref, t.p_ref) << what;
  EXPECT_EQ(s.joints, t.joints) << what;
  ASSERT_EQ(s.nearest_limit.size(), t.nearest_limit.size());
  for (std::size_t k = 0; k < s.nearest_limit.size(); ++k) {
    EXPECT_EQ(s.nearest_limit[k].margin, t.nearest_limit[k].margin);
    EXPECT_EQ(s.nearest_limit[k].joint, t.nearest_limit[k].joint);
    EXPECT_EQ(s.nearest_limit[k].side, t.nearest_limit[k].side);
  }
}

TEST(ReportTest, TheRecordsGiveBackEveryRunExactlyInTheLocalOrder) {
  const fs::path dir = Workspace("records");
  std::vector<engine::Scenario> runs = scenarios::LoadScenarioFile((dir / "a.yaml").string());
  for (engine::Scenario& s : scenarios::LoadScenarioFile((dir / "b.yaml").string())) {
    runs.push_back(std::move(s));
  }
  RunOptions options;
  options.out = dir / "out";
  options.images = false;
  options.quiet = true;
  const std::vector<RunOutcome> local = RunAll(runs, options);
  const std::vector<RunOutcome> merged = ReadRunFolders({options.out});
  ASSERT_EQ(merged.size(), local.size());
  for (std::size_t i = 0; i < local.size(); ++i) ExpectSame(local[i], merged[i]);
  const std::vector<Claim> a = EvaluateClaims(local), b = EvaluateClaims(merged);
  EXPECT_EQ(ClaimsTableMarkdown(a), ClaimsTableMarkdown(b));
  // R1 (in a.yaml's report: section) is exercised: the oscillating ball's runs have the
  // distance constraint.
  EXPECT_NE(ClaimsTableMarkdown(b).find("| R1 | every run with the distance constraint"),
            std::string::npos)
      << ClaimsTableMarkdown(b);
  EXPECT_NE(ClaimsTableMarkdown(b).find("4 runs: "), std::string::npos) << ClaimsTableMarkdown(b);
}

// The claims are data: a scenario file's `report:` section names the computation, the scenarios
// it reads and its thresholds; `validate` and `run` refuse a bad section with its place.
TEST(ClaimSpecTest, TheReportSectionIsReadAndCheckedBeforeAnythingRuns) {
  const fs::path dir = Workspace("claim_specs");
  const std::vector<ClaimSpec> specs = ReadClaimSpecs({(dir / "a.yaml").string()});
  ASSERT_EQ(specs.size(), 1u);
  EXPECT_EQ(specs[0].id, "R1");
  EXPECT_EQ(specs[0].check, "distance_kept_or_reported");
  EXPECT_EQ(ReportPart((dir / "a.yaml").string()), "reflex");
  const std::string good = R"(
    - id: C4
      check: m_falls_back_near_obstacle
      statement: "m falls back"
      paper: "Fig. 6"
      runs: {obstacle: sweep_a}
      thresholds: {max_gap: 0.02}
)";
  std::ofstream(dir / "c.yaml") << kOther << "report:\n  part: paper\n  claims:" << good;
  const std::vector<ClaimSpec> c = ReadClaimSpecs({(dir / "c.yaml").string()});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].Scenario("obstacle"), "sweep_a");
  EXPECT_EQ(c[0].Threshold("max_gap"), 0.02);
  EXPECT_EQ(ReportPart((dir / "c.yaml").string()), "paper");
  // Evaluated on the runs it names (the claims of both files, by id: C4 before R1).
  std::string output;
  ASSERT_EQ(Reflex("run " + (dir / "a.yaml").string() + " " + (dir / "c.yaml").string() +
                       " --out " + (dir / "out").string() + kQuick,
                   &output),
            0)
      << output;
  const std::string summary = Slurp(dir / "out" / "summary.md");
  EXPECT_NE(summary.find("| C4 | m falls back | Fig. 6 |"), std::string::npos) << summary;
  EXPECT_LT(summary.find("| C4 |"), summary.find("| R1 |"));
  EXPECT_NE(summary.find("needs sweep_a with the constraint at α = 0 and α > 0"),
            std::string::npos);  // sweep_a's runs are not under the paper preset
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"max_gap: 0.02", "max_gapp: 0.02"},  // an unknown threshold
      {"{max_gap: 0.02}", "{}"},            // a missing one
      {"max_gap: 0.02", "max_gap: .nan"},   // not a finite number
      {"obstacle: sweep_a", "obstacel: sweep_a"},
      {"m_falls_back_near_obstacle", "m_falls_back"},  // no such computation
      {"paper: \"Fig. 6\"", "papr: \"Fig. 6\""},
  };
  const std::vector<std::string> expected = {
      "thresholds.max_gapp: not a threshold of m_falls_back_near_obstacle",
      "thresholds.max_gap: missing",
      "thresholds.max_gap: expected a finite number",
      "runs.obstacel: not a role of m_falls_back_near_obstacle",
      "check: 'm_falls_back' is not a claim computation (expected one of alpha_optimum",
      "report.claims[0].papr: unknown key",
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    std::string text = good;
    text.replace(text.find(bad[i].first), bad[i].first.size(), bad[i].second);
    const fs::path file = dir / ("bad" + std::to_string(i) + ".yaml");
    std::ofstream(file) << kOther << "report:\n  claims:" << text;
    EXPECT_EQ(Reflex("validate " + file.string(), &output), 2) << i << output;
    EXPECT_NE(output.find(file.string() + ":"), std::string::npos) << output;
    EXPECT_NE(output.find(expected[i]), std::string::npos) << i << ": " << output;
    EXPECT_EQ(Reflex("run " + file.string() + " --out " + (dir / "bad_out").string(), &output), 2);
    EXPECT_FALSE(fs::exists(dir / "bad_out"));
  }
  // The Pareto plot's section (report.pareto) is checked the same way.
  std::ofstream(dir / "pareto.yaml") << kOther << "report:\n  pareto: {merit: best}\n";
  EXPECT_EQ(Reflex("validate " + (dir / "pareto.yaml").string(), &output), 2) << output;
  EXPECT_NE(output.find("report.pareto.merit: expected peak_m or m_at_singularity"),
            std::string::npos)
      << output;
  std::ofstream(dir / "pareto2.yaml") << kOther
                                      << "report:\n  pareto:\n    merit: peak_m\n    strict: a/b\n"
                                         "    chosen: \"a/{alpha}\"\n    chosen_label: x\n";
  EXPECT_EQ(Reflex("validate " + (dir / "pareto2.yaml").string(), &output), 2) << output;
  EXPECT_NE(output.find("report.pareto.strict: expected SCENARIO/RUN with {alpha}"),
            std::string::npos)
      << output;
  const std::optional<ParetoSpec> pareto =
      ReadParetoSpec(fs::path(REFLEX_SCENARIO_DIR) / "relaxation_sweep_s2.yaml");
  ASSERT_TRUE(pareto.has_value());
  EXPECT_TRUE(pareto->singularity);
  EXPECT_EQ(pareto->singularity_of, "paper_s2_alpha/preset_reflex-alpha_0");
  EXPECT_EQ(pareto->paper_lines.size(), 2u);
  // The same id in two files.
  std::string twice = kOther;
  twice.replace(twice.find("name: sweep_b"), 13, "name: twice");
  std::ofstream(dir / "twice.yaml") << twice << "report:\n  claims:" << good;
  EXPECT_EQ(Reflex("run " + (dir / "c.yaml").string() + " " + (dir / "twice.yaml").string() +
                       " --out " + (dir / "bad_out").string(),
                   &output),
            2);
  EXPECT_NE(output.find("claim C4 is also defined at"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir / "bad_out"));
}

// The paper's figures are data too: a scenario file's `report: figures:` entry names the drawing
// (registered in paper_figures.cc) and the scenarios it draws by role; a figure is drawn from
// the runs its file names, whatever the scenario is called; `validate` and `run` refuse a bad
// entry with its place before anything runs.
TEST(FigureSpecTest, AFigureIsDrawnFromTheRunsItsFileNames) {
  const fs::path dir = Workspace("figure_specs");
  std::string renamed = kOther;  // a renamed sweep under the paper preset
  renamed.replace(renamed.find("name: sweep_b"), 13, "name: my_alpha_sweep");
  renamed.replace(renamed.find("  alpha: [0, 1000]"), 18, "  preset: paper\n  alpha: [0, 1000]");
  const std::string good = R"(
    - figure: 3
      draw: m_against_time_per_alpha
      title: "My sweep: m against time"
      paper: "The paper's Fig. 3, in words"
      claims: [C1]
      runs: {sweep: my_alpha_sweep}
      plot_title: "Fig. 3 of my sweep"
      paper_lines: [{value: 0.5, label: "paper: half"}]
)";
  std::ofstream(dir / "fig.yaml") << renamed << "report:\n  figures:" << good;
  std::string output;
  ASSERT_EQ(Reflex("validate " + (dir / "fig.yaml").string(), &output), 0) << output;
  ASSERT_EQ(Reflex("run " + (dir / "fig.yaml").string() + " --out " + (dir / "out").string() +
                       " --no-images --quiet --jobs 2",
                   &output),
            0)
      << output;
  std::string summary = Slurp(dir / "out" / "summary.md");
  EXPECT_NE(summary.find("- **Fig. 3** My sweep: m against time: Highest peak "), std::string::npos)
      << summary;
  ASSERT_TRUE(fs::exists(dir / "out" / "paper" / "fig3_m.svg"));
  const std::vector<FigureSpec> specs = ReadFigureSpecs({(dir / "fig.yaml").string()});
  ASSERT_EQ(specs.size(), 1u);
  EXPECT_EQ(specs[0].plot_title, "Fig. 3 of my sweep");
  ASSERT_EQ(specs[0].paper_lines.size(), 1u);
  EXPECT_EQ(specs[0].paper_lines[0].value, 0.5);
  // The paper's value drawn is the entry's: another value, another plot.
  std::string moved = good;
  moved.replace(moved.find("value: 0.5"), 10, "value: 0.6");
  std::ofstream(dir / "fig_moved.yaml") << renamed << "report:\n  figures:" << moved;
  ASSERT_EQ(Reflex("run " + (dir / "fig_moved.yaml").string() + " --out " +
                       (dir / "out3").string() + " --no-images --quiet --jobs 2",
                   &output),
            0)
      << output;
  EXPECT_NE(Slurp(dir / "out" / "paper" / "fig3_m.svg"),
            Slurp(dir / "out3" / "paper" / "fig3_m.svg"));
  EXPECT_TRUE(fs::exists(dir / "out" / "paper" / "alpha_peak_m.svg"));  // the α plots too
  // The α-sweep table reads the same scenario.
  EXPECT_NE(summary.find("| paper | 1000 | "), std::string::npos) << summary;
  // Only the paper's figures of the files run are listed (no Fig. 4 here).
  EXPECT_EQ(summary.find("**Fig. 4**"), std::string::npos) << summary;

  // The same entry naming a scenario that did not run: listed, not drawn, and says so.
  std::string other = good;
  other.replace(other.find("{sweep: my_alpha_sweep}"), 23, "{sweep: not_run_here}");
  std::ofstream(dir / "fig_missing.yaml") << renamed << "report:\n  figures:" << other;
  ASSERT_EQ(Reflex("run " + (dir / "fig_missing.yaml").string() + " --out " +
                       (dir / "out2").string() + " --no-images --quiet --jobs 2",
                   &output),
            0)
      << output;
  summary = Slurp(dir / "out2" / "summary.md");
  EXPECT_NE(summary.find("- **Fig. 3** My sweep: m against time: not drawn: not_run_here did not "
                         "run (or failed) under the paper preset"),
            std::string::npos)
      << summary;
  EXPECT_FALSE(fs::exists(dir / "out2" / "paper" / "fig3_m.svg"));

  const std::vector<std::pair<std::string, std::string>> bad = {
      {"m_against_time_per_alpha", "m_against_time"},           // no such drawing
      {"{sweep: my_alpha_sweep}", "{sweeep: my_alpha_sweep}"},  // not a role of the drawing
      {"{sweep: my_alpha_sweep}", "{}"},                        // a role missing
      {"figure: 3", "figure: three"},                           // not a number
      {"claims: [C1]", "claims: C1"},                           // not a list
      {"title: ", "titel: "},                                   // an unknown key
      {"\"Fig. 3 of my sweep\"", "\"\""},                       // an empty plot title
      {"paper_lines: [{value: 0.5,", "paper_points: [{x: singularity, y: 0.5,"},  // no such x
      {"value: 0.5", "value: .nan"},  // not a finite number
  };
  const std::vector<std::string> expected = {
      "report.figures[0].draw: 'm_against_time' is not a figure drawing (expected one of "
      "m_against_time_per_alpha",
      "report.figures[0].runs.sweeep: not a role of m_against_time_per_alpha (its roles: sweep)",
      "report.figures[0].runs.sweep: missing (m_against_time_per_alpha draws the runs",
      "report.figures[0].figure: expected the paper's figure number",
      "report.figures[0].claims: expected a list of claim ids",
      "report.figures[0].titel: unknown key",
      "report.figures[0].plot_title: expected a text",
      "report.figures[0].paper_points[0].x: m_against_time_per_alpha has no singularity",
      "report.figures[0].paper_lines[0].value: expected a finite number",
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    std::string text = good;
    text.replace(text.find(bad[i].first), bad[i].first.size(), bad[i].second);
    const fs::path file = dir / ("bad" + std::to_string(i) + ".yaml");
    std::ofstream(file) << renamed << "report:\n  figures:" << text;
    EXPECT_EQ(Reflex("validate " + file.string(), &output), 2) << i << output;
    EXPECT_NE(output.find(file.string() + ":"), std::string::npos) << output;
    EXPECT_NE(output.find(expected[i]), std::string::npos) << i << ": " << output;
    EXPECT_EQ(Reflex("run " + file.string() + " --out " + (dir / "bad_out").string(), &output), 2);
    EXPECT_FALSE(fs::exists(dir / "bad_out"));
  }
  // The same figure number in two files: refused by validate and run, naming both places.
  std::string twice = kOther;
  twice.replace(twice.find("name: sweep_b"), 13, "name: twice");
  std::ofstream(dir / "twice.yaml") << twice << "report:\n  figures:" << good;
  for (const char* command : {"validate ", "run "}) {
    EXPECT_EQ(Reflex(command + (dir / "fig.yaml").string() + " " + (dir / "twice.yaml").string() +
                         (command[0] == 'r' ? " --out " + (dir / "bad_out").string() : ""),
                     &output),
              2)
        << command << output;
    EXPECT_NE(output.find((dir / "twice.yaml").string() + ":"), std::string::npos) << output;
    EXPECT_NE(output.find("figure 3 is also defined at " + (dir / "fig.yaml").string() + ":"),
              std::string::npos)
        << command << output;
    EXPECT_FALSE(fs::exists(dir / "bad_out"));
  }
}

// summary.md from the claims to the table of all runs (no wall time in them for these runs).
std::string Claims(const std::string& summary) {
  const std::size_t from = summary.find("## The paper's claims");
  const std::size_t to = summary.find("## All runs");
  return from == std::string::npos || to == std::string::npos ? ""
                                                              : summary.substr(from, to - from);
}

TEST(ReportTest, TheShardsMergeIntoTheLocalRunsReport) {
  const fs::path dir = Workspace("merge");
  const std::string files = (dir / "a.yaml").string() + " " + (dir / "b.yaml").string();
  std::string output;
  ASSERT_EQ(Reflex("run " + files + " --out " + (dir / "local").string() + kQuick, &output), 0);
  for (int k = 1; k <= 2; ++k) {
    ASSERT_EQ(Reflex("run " + files + " --shard " + std::to_string(k) + "/2 --out " +
                         (dir / ("s" + std::to_string(k))).string() + kQuick,
                     &output),
              0)
        << output;
  }
  const fs::path merged = dir / "merged";
  ASSERT_EQ(Reflex("report " + (dir / "s1").string() + " " + (dir / "s2").string() + " --out " +
                       merged.string() + " --no-images --no-plots",
                   &output),
            0)
      << output;
  EXPECT_NE(output.find("merged 6 runs from 2 folders"), std::string::npos) << output;
  EXPECT_EQ(RunsIn(merged), RunsIn(dir / "local"));
  const std::string local_md = Slurp(dir / "local" / "summary.md");
  const std::string merged_md = Slurp(merged / "summary.md");
  EXPECT_FALSE(Claims(local_md).empty());
  EXPECT_EQ(Claims(local_md), Claims(merged_md));
  EXPECT_NE(merged_md.find("merged by `reflex report` from 2 folders"), std::string::npos);
  EXPECT_TRUE(fs::exists(merged / "report.html"));
  // The runs' own records came along byte for byte.
  for (const std::string& run : RunsIn(merged)) {
    for (const char* file : {"timeseries.csv", "summary.json", "obstacles.csv"}) {
      EXPECT_EQ(Slurp(merged / run / file), Slurp(dir / "local" / run / file)) << run << file;
    }
  }
  // Merging in place (one of the folders is the output) works too.
  ASSERT_EQ(Reflex("report " + (dir / "s1").string() + " " + (dir / "s2").string() + " --out " +
                       (dir / "s1").string() + " --quiet --no-images --no-plots",
                   &output),
            0)
      << output;
  EXPECT_EQ(Claims(Slurp(dir / "s1" / "summary.md")), Claims(local_md));
}

TEST(ReportTest, BadFoldersAreRefusedWithTheFixAndNothingIsWritten) {
  const fs::path dir = Workspace("bad_report");
  const std::string a = (dir / "a.yaml").string();
  std::string output;
  ASSERT_EQ(Reflex("run " + a + " --out " + (dir / "s").string() + kQuick, &output), 0);
  const fs::path out = dir / "merged";
  fs::create_directories(dir / "empty");
  EXPECT_EQ(Reflex("report " + (dir / "empty").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("no run folder with a record.yaml"), std::string::npos) << output;
  EXPECT_EQ(Reflex("report " + (dir / "none").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("not a folder"), std::string::npos) << output;
  EXPECT_EQ(Reflex("report --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("give at least one output folder"), std::string::npos) << output;
  EXPECT_EQ(Reflex("report " + (dir / "s").string() + " --jobs 2", &output), 2);
  EXPECT_NE(output.find("unknown flag for report"), std::string::npos) << output;
  // The same runs twice.
  fs::copy(dir / "s", dir / "copy", fs::copy_options::recursive);
  EXPECT_EQ(Reflex("report " + (dir / "s").string() + " " + (dir / "copy").string() + " --out " +
                       out.string(),
                   &output),
            2);
  EXPECT_NE(output.find("is also in"), std::string::npos) << output;
  // A malformed record.
  const fs::path record = *RunsIn(dir / "copy").begin() + "/" + kRunRecord;
  const std::string text = Slurp(dir / "copy" / record);
  std::ofstream(dir / "copy" / record) << text.substr(0, text.size() / 2) << "\n  - ]]\n";
  EXPECT_EQ(Reflex("report " + (dir / "copy").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("malformed run record"), std::string::npos) << output;
  EXPECT_NE(output.find(record.filename().string()), std::string::npos) << output;
  // The scenario file changed since the runs.
  std::ofstream(a, std::ios::app) << "# changed\n";
  EXPECT_EQ(Reflex("report " + (dir / "s").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("has changed since the run was made"), std::string::npos) << output;
  fs::remove(a);
  EXPECT_EQ(Reflex("report " + (dir / "s").string() + " --out " + out.string(), &output), 2);
  EXPECT_NE(output.find("does not exist here"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
}

// The columns of a CSV file by name (numbers; other text as NaN).
std::map<std::string, std::vector<double>> Columns(const fs::path& file,
                                                   std::vector<std::string>* text_column,
                                                   const std::string& text_name) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::size_t i = 0;
    for (std::string cell; std::getline(row, cell, ','); ++i) {
      if (i >= names.size()) break;
      if (names[i] == text_name) text_column->push_back(cell);
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      columns[names[i]].push_back(end != cell.c_str() ? v : std::nan(""));
    }
  }
  return columns;
}

TEST(DumpQpTest, EveryTickOfARunWithAnObstacleIsDumpedAndReplaysToItsCommand) {
  const fs::path dir = Workspace("dump");
  // Scenario 1 with the sphere near the elbow (its file, one run): the distance rows bind.
  std::string text = Slurp(fs::path(REFLEX_SCENARIO_DIR) / "paper_s1_obstacle.yaml");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"../assets/baxter/", "baxter/"},
           {"preset: [paper, reflex]", "preset: paper"},
           {"obstacle_avoidance: [true, false]", "obstacle_avoidance: true"},
           {"alpha: [0, 5000]", "alpha: 5000"}}) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    while (text.find(from) != std::string::npos) text.replace(text.find(from), from.size(), to);
  }
  std::ofstream(dir / "obstacle.yaml") << text;
  std::string output;
  ASSERT_EQ(Reflex("run " + (dir / "obstacle.yaml").string() + " --out " + (dir / "out").string() +
                       " --dump-qp " + (dir / "qp").string() + kQuick,
                   &output),
            0)
      << output;
  const std::set<std::string> runs = RunsIn(dir / "out");
  ASSERT_EQ(runs.size(), 1u);
  const std::string run = *runs.begin();
  std::vector<std::string> fallback;
  auto columns = Columns(dir / "out" / run / "timeseries.csv", &fallback, "fallback");
  const std::size_t ticks = columns["t"].size();
  ASSERT_GT(ticks, 100u);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir / "qp" / run))
    files += e.path().extension() == ".qp";
  EXPECT_EQ(files, ticks);  // one per tick, tick_00000.qp … tick_<ticks-1>.qp
  EXPECT_TRUE(fs::exists(dir / "qp" / run / "tick_00000.qp"));
  // Replay some ticks, among them ticks with distance rows; the solution is the tick's command.
  const std::vector<std::string> joints = {"left_s0", "left_s1", "left_e0", "left_e1",
                                           "left_w0", "left_w1", "left_w2"};
  std::vector<std::size_t> chosen = {0, ticks / 3, ticks - 1};
  for (std::size_t k = 0, with_rows = 0; k < ticks && with_rows < 3; k += 7) {
    if (columns["collision_rows"][k] > 0) {
      chosen.push_back(k);
      ++with_rows;
    }
  }
  int replayed = 0, with_rows = 0;
  for (std::size_t k : chosen) {
    ASSERT_LT(k, fallback.size());
    if (fallback[k] != "none") continue;  // a fallback's command is not the dumped QP's
    char name[32];
    std::snprintf(name, sizeof(name), "tick_%05zu.qp", k);
    ASSERT_EQ(
        Shell(std::string(REFLEX_QP_REPLAY) + " " + (dir / "qp" / run / name).string(), &output), 0)
        << output;
    ASSERT_NE(output.find("status optimal"), std::string::npos) << output;
    std::stringstream x(output.substr(output.find("x = ") + 4));
    for (const std::string& j : joints) {
      double v = 0.0;
      ASSERT_TRUE(x >> v) << output;
      const double cmd = columns["cmd_" + j][k];  // 10 significant digits
      EXPECT_NEAR(v, cmd, 1e-9 * std::abs(cmd) + 1e-12) << name << " " << j;
    }
    ++replayed;
    with_rows += columns["collision_rows"][k] > 0;
  }
  EXPECT_GE(replayed, 4);
  EXPECT_GE(with_rows, 2);  // ticks where the obstacle's distance rows are in the QP
  // An unwritable dump folder: exit 3, the message names it.
  std::ofstream(dir / "file") << "x";
  EXPECT_EQ(Reflex("run " + (dir / "obstacle.yaml").string() + " --out " + (dir / "out2").string() +
                       " --dump-qp " + (dir / "file" / "qp").string() + kQuick,
                   &output),
            3)
      << output;
  EXPECT_NE(output.find((dir / "file" / "qp").string()), std::string::npos) << output;
}

}  // namespace
}  // namespace reflex::scenarios
