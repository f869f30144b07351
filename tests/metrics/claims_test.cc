// The paper's claims C1–C9 (scenarios/claims.h), recomputed here from the files the suite left
// (summary.json, timeseries.csv, timing.json of every run, out of the metric_suite_run fixture)
// with the claims' own statements, and held against the verdicts that the suite wrote into
// summary.md, for both presets. A verdict the report computed wrongly, a threshold changed on
// one side only, or a claim row lost fails here; a "does not hold" must carry a measured cause.
// The README's verdict table must be summary.md's, row for row.
//
// Thresholds (the same as claims.cc, argued there and restated here):
//  - 0.01 on m/m_max: a visible gap on the paper's 0–1 axes; 0.005 for "falls": five times the
//    1e-3 accuracy of the m_max estimate, so a plateau is no fall;
//  - 0.02: a line width on Fig. 6 and Fig. 8; 0.05: a tolerance on values read off a figure;
//  - 5 cm and 10° for "small deviations": a quarter of scenario 1's 0.2 m path, and an angle a
//    reader sees at once;
//  - 1e-3 for "improved" (C8): the accuracy of m_max; identical runs differ by exactly 0.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace {

namespace fs = std::filesystem;

struct RunFiles {
  std::string scenario, run, preset;
  YAML::Node s;
  double Get(const char* key) const {
    const YAML::Node v = s[key];
    if (!v || v.IsNull()) return std::nan("");
    return v.as<double>();
  }
  bool Flag(const char* key) const { return s[key].as<bool>(); }
  fs::path dir;
};

// Columns of a timeseries.csv by name (non-numeric cells read as NaN).
using Series = std::map<std::string, std::vector<double>>;

Series ReadCsv(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) names.push_back(c);
  }
  Series out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c;
    for (std::size_t i = 0; i < names.size() && std::getline(ss, c, ','); ++i) {
      char* end = nullptr;
      double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str()) v = std::nan("");
      out[names[i]].push_back(v);
    }
  }
  return out;
}

const std::vector<RunFiles>& AllRuns() {
  static const std::vector<RunFiles> runs = [] {
    std::vector<RunFiles> out;
    for (const auto& scenario : fs::directory_iterator(REFLEX_METRIC_OUT)) {
      if (!scenario.is_directory()) continue;
      for (const auto& run : fs::directory_iterator(scenario.path())) {
        const fs::path file = run.path() / "summary.json";
        if (run.path().filename().string().front() == '.' || !fs::exists(file)) continue;
        RunFiles r;
        r.scenario = scenario.path().filename().string();
        r.run = run.path().filename().string();
        r.preset = r.run.rfind("preset_paper", 0) == 0 ? "paper" : "reflex";
        r.s = YAML::LoadFile(file.string());
        r.dir = run.path();
        out.push_back(r);
      }
    }
    return out;
  }();
  return runs;
}

bool StrictFirst(const RunFiles& r) { return r.Get("epsilon") == 0.0 && !r.Flag("relaxed"); }

std::vector<const RunFiles*> Of(const std::string& scenario, const std::string& preset,
                                bool strict_first = false) {
  std::vector<const RunFiles*> out;
  for (const RunFiles& r : AllRuns()) {
    if (r.scenario == scenario && r.preset == preset && (!strict_first || StrictFirst(r))) {
      out.push_back(&r);
    }
  }
  std::sort(out.begin(), out.end(),
            [](const RunFiles* a, const RunFiles* b) { return a->Get("alpha") < b->Get("alpha"); });
  return out;
}

const RunFiles* WithAlpha(const std::vector<const RunFiles*>& runs, double alpha) {
  for (const RunFiles* r : runs) {
    if (r->Get("alpha") == alpha) return r;
  }
  return nullptr;
}

// m/m_max at time t (nearest tick) from a run's time series.
double MAt(const RunFiles& r, double t) {
  const Series s = ReadCsv(r.dir / "timeseries.csv");
  const auto& ts = s.at("t");
  const auto& m = s.at("m_normalised");
  std::size_t best = 0;
  for (std::size_t k = 0; k < ts.size(); ++k) {
    if (std::abs(ts[k] - t) < std::abs(ts[best] - t)) best = k;
  }
  return m[best];
}

// The verdicts summary.md gives: id -> {paper preset, reflex preset}; and each full row.
struct Report {
  std::map<std::string, std::pair<std::string, std::string>> verdicts;
  std::map<std::string, std::string> full_rows;
  std::string verdict_table;
};

std::vector<std::string> Cells(const std::string& row) {
  std::vector<std::string> cells;
  std::size_t at = 1;
  while (at < row.size()) {
    const std::size_t next = row.find(" | ", at);
    std::string c = row.substr(at, next == std::string::npos ? std::string::npos : next - at);
    while (!c.empty() && (c.front() == ' ')) c.erase(c.begin());
    while (!c.empty() && (c.back() == ' ' || c.back() == '|')) c.pop_back();
    cells.push_back(c);
    if (next == std::string::npos) break;
    at = next + 2;
  }
  return cells;
}

const Report& Summary() {
  static const Report report = [] {
    Report r;
    std::ifstream in(fs::path(REFLEX_METRIC_OUT) / "summary.md");
    std::string line;
    bool in_verdicts = false;
    while (std::getline(in, line)) {
      if (line.rfind("### Verdicts", 0) == 0) {
        in_verdicts = true;
        continue;
      }
      if (in_verdicts && line.rfind("#", 0) == 0) in_verdicts = false;
      if (in_verdicts && line.rfind("|", 0) == 0) r.verdict_table += line + "\n";
      if (line.rfind("| C", 0) != 0 && line.rfind("| R", 0) != 0) continue;
      const auto cells = Cells(line);
      if (in_verdicts && cells.size() == 4) {
        r.verdicts[cells[0]] = {cells[2], cells[3]};
      } else if (!in_verdicts && cells.size() == 7 && !r.full_rows.count(cells[0])) {
        r.full_rows[cells[0]] = line;
      }
    }
    return r;
  }();
  return report;
}

std::string Verdict(bool holds) { return holds ? "holds" : "does not hold"; }

// The suite's verdict of `id` under `preset` must be `holds`'s, and a failure must say why.
void ExpectVerdict(const std::string& id, const std::string& preset, bool holds) {
  const Report& r = Summary();
  ASSERT_TRUE(r.verdicts.count(id)) << id << " missing from summary.md's verdict table";
  const auto& [paper, reflex] = r.verdicts.at(id);
  EXPECT_EQ(preset == "paper" ? paper : reflex, Verdict(holds)) << id << ", " << preset;
  if (!holds) {
    ASSERT_TRUE(r.full_rows.count(id));
    EXPECT_NE(r.full_rows.at(id).find("**Cause:**"), std::string::npos) << r.full_rows.at(id);
  }
}

const char* const kPresets[] = {"paper", "reflex"};

TEST(PaperClaims, C1OptimalAlphaInsideTheSweepAndInfeasibilityBeyond) {
  for (const char* preset : kPresets) {
    const auto runs = Of("paper_s1_alpha", preset, true);
    ASSERT_GE(runs.size(), 3u);
    ASSERT_EQ(runs.front()->Get("alpha"), 0.0);
    std::size_t best = 0;
    for (std::size_t i = 1; i < runs.size(); ++i) {
      if (runs[i]->Get("max_m_normalised") > runs[best]->Get("max_m_normalised") + 1e-9) best = i;
    }
    const double peak = runs[best]->Get("max_m_normalised");
    bool infeasible = false;
    for (const RunFiles* r : runs) infeasible = infeasible || r->Get("infeasible_ticks") > 0;
    ExpectVerdict("C1", preset,
                  best != 0 && best + 1 != runs.size() &&
                      peak > runs.front()->Get("max_m_normalised") + 0.01 &&
                      runs.back()->Get("max_m_normalised") < peak - 0.005 && infeasible);
  }
  // The start pose was chosen (assets/baxter/scenario1_start_pose.yaml) so that, under the paper
  // preset, the paper's α range 0 … 25000 never brings a joint within the dampers' influence
  // distance ρ_i = 0.15 rad of a limit: the high-α curves are not pinned by a joint.
  for (const RunFiles* r : Of("paper_s1_alpha", "paper", true)) {
    if (r->Get("alpha") > 25000) continue;
    EXPECT_GT(r->Get("min_joint_margin"), 0.15) << r->run;
  }
}

TEST(PaperClaims, C2SecondOrderAddsNothing) {
  for (const char* preset : kPresets) {
    double first = 0.0, second = 0.0;
    for (const RunFiles* r : Of("paper_s1_alpha", preset, true)) {
      first = std::max(first, r->Get("max_m_normalised"));
    }
    for (const RunFiles* r : Of("paper_s1_order", preset)) {
      double& best = r->Get("epsilon") == 0.0 ? first : second;
      best = std::max(best, r->Get("max_m_normalised"));
    }
    ASSERT_GT(second, 0.0);
    ExpectVerdict("C2", preset, second <= first + 0.01);
  }
}

TEST(PaperClaims, C3ObstacleNeverWithinSecurityDistanceWithTheConstraint) {
  for (const char* preset : kPresets) {
    double with = 1e9, without = 1e9, d_s = 0.0;
    bool goals = true;
    for (const RunFiles* r : Of("paper_s1_obstacle", preset)) {
      d_s = r->Get("security_distance");
      if (r->Flag("obstacle_avoidance")) {
        with = std::min(with, r->Get("min_distance"));
        goals = goals && r->Flag("goal_reached");
      } else {
        without = std::min(without, r->Get("min_distance"));
      }
    }
    // The safety half is the method's guarantee, not an observation: it must hold.
    EXPECT_GE(with, d_s) << preset;
    ExpectVerdict("C3", preset, with >= d_s && goals && without < d_s);
  }
}

TEST(PaperClaims, C4ManipulabilityFallsBackNearTheObstacle) {
  for (const char* preset : kPresets) {
    const RunFiles* zero = nullptr;
    const RunFiles* opt = nullptr;
    for (const RunFiles* r : Of("paper_s1_obstacle", preset)) {
      if (!r->Flag("obstacle_avoidance")) continue;
      if (r->Get("alpha") == 0.0) zero = r;
      if (r->Get("alpha") > 0.0 && (opt == nullptr || r->Get("alpha") > opt->Get("alpha"))) {
        opt = r;
      }
    }
    ASSERT_NE(zero, nullptr);
    ASSERT_NE(opt, nullptr);
    const Series a = ReadCsv(opt->dir / "timeseries.csv");
    const Series b = ReadCsv(zero->dir / "timeseries.csv");
    const double d_i = 0.15;  // the influence distance of both presets
    double in_max = 0.0;
    int in = 0;
    for (std::size_t k = 0; k < std::min(a.at("t").size(), b.at("t").size()); ++k) {
      if (a.at("min_distance")[k] > d_i) continue;  // "inf" (no obstacle near) reads as inf
      ++in;
      in_max = std::max(in_max, std::abs(a.at("m_normalised")[k] - b.at("m_normalised")[k]));
    }
    ExpectVerdict("C4", preset, in > 0 && in_max <= 0.02);
  }
}

TEST(PaperClaims, C5ScenarioTwoRaisedAlongThePathHardlyNearTheSingularity) {
  for (const char* preset : kPresets) {
    const auto runs = Of("paper_s2_alpha", preset, true);
    const RunFiles* zero = WithAlpha(runs, 0.0);
    ASSERT_NE(zero, nullptr);
    const double t_sing = zero->Get("time_of_min_m");
    const double m0 = MAt(*zero, t_sing);
    const RunFiles* best = nullptr;
    double best_gain = -1e9;
    for (const RunFiles* r : runs) {
      if (r == zero || r->Get("fallback_ticks") > 0) continue;  // fallback runs excluded
      const double gain = r->Get("mean_m_normalised") - zero->Get("mean_m_normalised");
      if (gain > best_gain) {
        best_gain = gain;
        best = r;
      }
    }
    const bool holds = best != nullptr && best_gain >= 0.02 && MAt(*best, t_sing) - m0 <= 0.05;
    ExpectVerdict("C5", preset, holds);
  }
}

// The last time the hand came onto the goal to stay (position error ≤ 1 mm from then on);
// +infinity if it never did.
double OnGoalFrom(const RunFiles& r) {
  const Series s = ReadCsv(r.dir / "timeseries.csv");
  double on = std::numeric_limits<double>::infinity();
  for (std::size_t k = s.at("t").size(); k-- > 0;) {
    if (s.at("position_error")[k] > 1e-3) break;
    on = s.at("t")[k];
  }
  return on;
}

// Every relaxed run of the paper's relaxed files and of the sensitivity sweeps has its stiffness
// ramp end half a second before the last waypoint (t_final = 3.5 s and 4.5 s). From then on the
// pose feedback (K = 20/s) runs at full gain, but capped at max_feedback_speed = 0.25 m/s, so in
// that half second it can take back 0.125 m: a run that deviated by at most 0.1 m must be on the
// goal, to 1 mm, by the last waypoint (4.0 s and 5.0 s), not after it — the paper runs (the
// defaults) and the sweep's runs up to 0.1 m. Those that deviated more (the sweep's largest δ
// bounds, 0.15–0.32 m) may come back after it: the measured ones did by at most 0.24 s. And where
// no fallback replaced the QP, the commanded joint acceleration stays within the joint damper's
// 10 rad/s² cap of the reflex preset (a QP row, so only the rounding of the solve is allowed).
TEST(PaperClaims, RelaxedRunsAreBackOnTheGoalByTheTasksEnd) {
  int checked = 0;
  for (const RunFiles& r : AllRuns()) {
    const bool s1 = r.scenario == "paper_s1_relaxed" || r.scenario == "relaxation_sweep_s1";
    const bool s2 = r.scenario == "paper_s2_relaxed" || r.scenario == "relaxation_sweep_s2";
    if (!(s1 || s2) || !r.Flag("relaxed")) continue;
    SCOPED_TRACE(r.scenario + "/" + r.run);
    ++checked;
    const bool paper = r.scenario.rfind("paper_", 0) == 0;
    if (paper || r.Get("max_path_deviation") <= 0.1) {
      EXPECT_LE(OnGoalFrom(r), (s1 ? 4.0 : 5.0) + 1e-9);
    } else {
      EXPECT_TRUE(r.Flag("goal_reached"));
    }
    if (r.preset == "reflex" && r.Get("fallback_ticks") == 0) {
      EXPECT_LE(r.Get("max_joint_acceleration"), 10.0 + 1e-6);
    }
  }
  EXPECT_GE(checked, 4 + 2 + 24 + 48);
}

TEST(PaperClaims, C6RelaxedScenarioOne) {
  for (const char* preset : kPresets) {
    // Strict and relaxed at the α whose strict run peaks highest.
    const RunFiles* strict = nullptr;
    for (const RunFiles* r : Of("paper_s1_relaxed", preset)) {
      if (!r->Flag("relaxed") &&
          (strict == nullptr || r->Get("max_m_normalised") > strict->Get("max_m_normalised"))) {
        strict = r;
      }
    }
    ASSERT_NE(strict, nullptr);
    const RunFiles* relaxed = nullptr;
    for (const RunFiles* r : Of("paper_s1_relaxed", preset)) {
      if (r->Flag("relaxed") && r->Get("alpha") == strict->Get("alpha")) relaxed = r;
    }
    ASSERT_NE(relaxed, nullptr);
    const double gain = relaxed->Get("max_m_normalised") - strict->Get("max_m_normalised");
    const double tr = relaxed->Get("time_to_0_8"), ts = strict->Get("time_to_0_8");
    const bool faster = !std::isnan(tr) && (std::isnan(ts) || tr <= 0.75 * ts);
    // On the goal (error ≤ 1 mm from then on) by the task's end, t_final = the last waypoint.
    const Series s = ReadCsv(relaxed->dir / "timeseries.csv");
    std::optional<double> on;
    for (std::size_t k = s.at("t").size(); k-- > 0;) {
      if (s.at("position_error")[k] > 1e-3) break;
      on = s.at("t")[k];
    }
    bool all_on_goal = true;
    for (const RunFiles* r : Of("paper_s1_relaxed", preset)) {
      if (r->Flag("relaxed")) all_on_goal = all_on_goal && r->Flag("goal_reached");
    }
    const double t_task = 4.0;
    const bool holds = gain >= 0.025 && faster && relaxed->Get("max_path_deviation") <= 0.05 &&
                       relaxed->Get("max_orientation_error") <= 10.0 * M_PI / 180.0 && on &&
                       *on <= t_task + 1e-9 && all_on_goal;
    ExpectVerdict("C6", preset, holds);
  }
}

TEST(PaperClaims, C7RelaxedScenarioTwoValuesAndDeviationGrowingWithAlpha) {
  for (const char* preset : kPresets) {
    const RunFiles* zero = WithAlpha(Of("paper_s2_alpha", preset, true), 0.0);
    const auto relaxed = Of("paper_s2_relaxed", preset);
    const RunFiles* r15 = WithAlpha(relaxed, 15000);
    const RunFiles* r90 = WithAlpha(relaxed, 90000);
    ASSERT_TRUE(zero && r15 && r90);
    const double t = zero->Get("time_of_min_m");
    // On the goal by the task's end: scenario 2's last waypoint is at 5.0 s.
    const bool holds = MAt(*r15, t) >= 0.82 - 0.05 && MAt(*r90, t) >= 0.93 - 0.05 &&
                       r90->Get("max_path_deviation") > r15->Get("max_path_deviation") &&
                       r15->Flag("goal_reached") && r90->Flag("goal_reached") &&
                       OnGoalFrom(*r15) <= 5.0 + 1e-9 && OnGoalFrom(*r90) <= 5.0 + 1e-9;
    ExpectVerdict("C7", preset, holds);
  }
}

TEST(PaperClaims, C8ImprovedForEveryAlphaUpTo250OverT) {
  for (const char* preset : kPresets) {
    bool all = true;
    int checked = 0;
    for (const char* name : {"paper_s1_alpha", "paper_s2_alpha"}) {
      const auto runs = Of(name, preset, true);
      const RunFiles* zero = WithAlpha(runs, 0.0);
      ASSERT_NE(zero, nullptr);
      for (const RunFiles* r : runs) {
        if (r->Get("alpha") <= 0.0 || r->Get("alpha") > 250.0 / 0.01) continue;
        ++checked;
        all = all && r->Get("mean_m_normalised") > zero->Get("mean_m_normalised") + 1e-3;
      }
    }
    EXPECT_GT(checked, 3);
    ExpectVerdict("C8", preset, all);
  }
}

TEST(PaperClaims, C9FirstOrderTickTimeAgainstThePeriod) {
  for (const char* preset : kPresets) {
    double median = 0.0, solve_p99 = 0.0;
    int runs = 0;
    for (const RunFiles& r : AllRuns()) {
      if (r.preset != preset || r.scenario.rfind("paper_", 0) != 0 || !StrictFirst(r)) continue;
      const YAML::Node timing = YAML::LoadFile((r.dir / "timing.json").string());
      median = std::max(median, timing["tick_median_us"].as<double>());
      solve_p99 = std::max(solve_p99, timing["solve_p99_us"].as<double>());
      ++runs;
    }
    ASSERT_GT(runs, 0);
    // The tick's median and the QP solve's p99 against T = 10 ms (why not the tick's p99:
    // claims.cc, C9).
    ExpectVerdict("C9", preset, median < 10000.0 && solve_p99 < 10000.0);
  }
}

TEST(PaperClaims, EveryClaimHasARowForBothPresets) {
  for (const char* id : {"C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9", "R1"}) {
    ASSERT_TRUE(Summary().verdicts.count(id)) << id;
    for (const std::string& v :
         {Summary().verdicts.at(id).first, Summary().verdicts.at(id).second}) {
      EXPECT_TRUE(v == "holds" || v == "does not hold") << id << ": " << v;
    }
  }
}

// README.md carries the verdict table between two markers; it must be summary.md's.
TEST(PaperClaims, ReadmeClaimsTableIsTheSuites) {
  std::ifstream in(REFLEX_README);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string begin = "<!-- claims: begin (generated by the suite: out/summary.md) -->\n";
  const std::string end = "<!-- claims: end -->";
  const auto a = text.find(begin);
  const auto b = text.find(end);
  ASSERT_NE(a, std::string::npos) << "README.md lacks the claims markers";
  ASSERT_NE(b, std::string::npos);
  std::string table = text.substr(a + begin.size(), b - a - begin.size());
  std::string suite = Summary().verdict_table;
#if defined(__SANITIZE_ADDRESS__)
  // C9 is a wall-time claim (tick median and QP p99 against T = 10 ms). Under AddressSanitizer
  // the code runs several times slower, on a machine that also runs other tests: the suite's C9
  // verdict there says how the instrumented build performs, not Reflex (the normal build checks
  // it). Every other row must match.
  auto drop_c9 = [](std::string* s) {
    const auto at = s->find("| C9 |");
    if (at != std::string::npos) s->erase(at, s->find('\n', at) + 1 - at);
  };
  drop_c9(&table);
  drop_c9(&suite);
#endif
  EXPECT_EQ(table, suite)
      << "README.md's claims table differs from summary.md's; copy the table under "
         "\"### Verdicts\" of out/summary.md into README.md";
}

}  // namespace
