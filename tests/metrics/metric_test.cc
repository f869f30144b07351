// Assertions on the scenario suite's summaries (out of the metric_suite_run fixture). Every
// threshold comes from the physics of the run or from what the method guarantees, never from
// the last run's figures; each says why.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace {

namespace fs = std::filesystem;

struct RunRecord {
  std::string scenario, run;
  YAML::Node s;
  double Get(const char* key) const {
    const YAML::Node v = s[key];
    if (!v || v.IsNull()) return std::nan("");
    return v.as<double>();
  }
  bool Flag(const char* key) const { return s[key].as<bool>(); }
};

const std::vector<RunRecord>& Runs() {
  static const std::vector<RunRecord> runs = [] {
    std::vector<RunRecord> out;
    for (const auto& scenario : fs::directory_iterator(REFLEX_METRIC_OUT)) {
      if (!scenario.is_directory()) continue;
      for (const auto& run : fs::directory_iterator(scenario.path())) {
        const fs::path file = run.path() / "summary.json";
        if (run.path().filename().string().front() == '.' || !fs::exists(file)) continue;
        out.push_back({scenario.path().filename().string(), run.path().filename().string(),
                       YAML::LoadFile(file.string())});
      }
    }
    return out;
  }();
  return runs;
}

std::vector<const RunRecord*> Of(const std::string& scenario) {
  std::vector<const RunRecord*> out;
  for (const RunRecord& r : Runs()) {
    if (r.scenario == scenario) out.push_back(&r);
  }
  return out;
}

// The preset of a run: paper files sweep controller.preset first, so their run names start with
// preset_<name>; every other file uses the default, reflex.
std::string Preset(const RunRecord& r) {
  return r.run.rfind("preset_paper", 0) == 0 ? "paper" : "reflex";
}

const RunRecord& Find(const std::string& scenario, const std::string& run) {
  for (const RunRecord& r : Runs()) {
    if (r.scenario == scenario && r.run == run) return r;
  }
  ADD_FAILURE() << "no run " << scenario << "/" << run << " in " << REFLEX_METRIC_OUT;
  static const RunRecord none{"", "", YAML::Load("{}")};
  return none;
}

TEST(SuiteMetrics, EveryScenarioFileRan) {
  for (const char* name :
       {"paper_s1_alpha", "paper_s1_order", "paper_s1_obstacle", "paper_s1_relaxed",
        "paper_s2_alpha", "paper_s2_relaxed", "moving_crossing", "moving_intruder",
        "moving_several", "moving_fast", "faults_injected", "self_collision", "relaxation_sweep_s1",
        "relaxation_sweep_s2", "panda_moving_crossing", "panda_moving_several"}) {
    EXPECT_FALSE(Of(name).empty()) << name;
  }
  // Every paper file runs under both presets, so each has at least two runs.
  for (const char* name : {"paper_s1_alpha", "paper_s1_order", "paper_s1_obstacle",
                           "paper_s1_relaxed", "paper_s2_alpha", "paper_s2_relaxed"}) {
    int paper = 0, reflex = 0;
    for (const RunRecord* r : Of(name)) (Preset(*r) == "paper" ? paper : reflex) += 1;
    EXPECT_GT(paper, 0) << name;
    EXPECT_EQ(paper, reflex) << name;
  }
}

// Every run: completed, finite, nothing unreported, the command within its own constraints.
TEST(SuiteMetrics, NoNanNoUnreportedFallbackNoBrokenConstraint) {
  for (const RunRecord& r : Runs()) {
    SCOPED_TRACE(r.scenario + "/" + r.run);
    EXPECT_TRUE(r.Flag("completed"));
    EXPECT_EQ(r.Get("non_finite_values"), 0);
    EXPECT_EQ(r.Get("unreported_fallbacks"), 0);
    EXPECT_EQ(r.Get("check_failures"), 0);
    // The velocity dampers bound every command by the URDF velocity limits.
    EXPECT_LE(r.Get("max_joint_speed_ratio"), 1.0 + 1e-9);
    // The joint dampers keep ρ_s = 0.02 rad from every limit on the command; the plants follow
    // the command closely, so the state never reaches a limit.
    EXPECT_GT(r.Get("min_joint_margin"), 0.0);
  }
}

// With the distance constraint, the dense check never sees the arm within d_s, moving obstacles
// included — except in moving_fast, built to be faster than the arm can escape, where the dip
// must be reported by the soft-constraint fallback.
TEST(SuiteMetrics, DistanceNeverBelowSecurityDistanceWithTheConstraint) {
  int checked = 0;
  for (const RunRecord& r : Runs()) {
    if (r.Get("num_obstacles") == 0 || !r.Flag("obstacle_avoidance")) continue;
    SCOPED_TRACE(r.scenario + "/" + r.run);
    if (r.scenario == "moving_fast") {
      EXPECT_GT(r.Get("violation_samples"), 0);
      EXPECT_GT(r.Get("soft_fallbacks"), 0);
      continue;
    }
    ++checked;
    EXPECT_EQ(r.Get("violation_samples"), 0);
    EXPECT_GE(r.Get("min_distance"), r.Get("security_distance"));
  }
  EXPECT_GE(checked, 5);
}

// The second robot (assets/panda/panda.urdf): its moving obstacles come close enough that the
// collision rows bind (the closest approach within 5 mm of d_s; the rows aim at d_s + 1 mm),
// the arm never enters d_s, and the flange still reaches its goal.
TEST(SuiteMetrics, PandaMovingObstaclesBindTheCollisionRows) {
  for (const char* name : {"panda_moving_crossing", "panda_moving_several"}) {
    const RunRecord& r = Find(name, "default");
    SCOPED_TRACE(name);
    EXPECT_TRUE(r.Flag("completed"));
    EXPECT_GE(r.Get("num_obstacles"), 1);
    EXPECT_EQ(r.Get("violation_samples"), 0);
    EXPECT_GE(r.Get("min_distance"), r.Get("security_distance"));
    EXPECT_LT(r.Get("min_distance"), r.Get("security_distance") + 0.005);
    EXPECT_TRUE(r.Flag("goal_reached"));
  }
}

// The third robot (assets/ur5e/ur5e.urdf): six joints and a six-row task leave no self-motion,
// so the manipulability term can act only through the slack. Strict, the hand follows its path
// and m is what the path gives; relaxed, the peak of m must rise above the strict peak by more
// than the strict run's own tracking could move it (its error is < 1 mm), the hand must leave the
// path by no more than the slack bounds allow (|δ| ≤ 0.02 m/s per axis, so at most
// 0.02·√3 m/s over the 3.5 s before Q is back up: 0.121 m) and return to the goal, where the end
// pose, and so m, is the strict run's (no self-motion).
TEST(SuiteMetrics, Ur5eManipulabilityActsOnlyThroughTheSlack) {
  const RunRecord& strict = Find("ur5e_relaxed", "relaxation_off");
  const RunRecord& relaxed = Find("ur5e_relaxed", "relaxation_on");
  for (const RunRecord* r : {&strict, &relaxed}) {
    SCOPED_TRACE(r->run);
    EXPECT_TRUE(r->Flag("completed"));
    EXPECT_TRUE(r->Flag("goal_reached"));
    EXPECT_EQ(r->Get("fallback_ticks"), 0);
    EXPECT_EQ(r->Get("joint_limit_breaches"), 0);
  }
  EXPECT_LT(strict.Get("max_position_error"), 0.001);
  EXPECT_EQ(strict.Get("max_slack_norm"), 0);
  EXPECT_GT(relaxed.Get("max_m_normalised"), strict.Get("max_m_normalised") + 0.01);
  EXPECT_GT(relaxed.Get("max_path_deviation"), 0.001);
  EXPECT_LT(relaxed.Get("max_path_deviation"), 0.02 * std::sqrt(3.0) * 3.5);
  EXPECT_NEAR(relaxed.Get("final_m_normalised"), strict.Get("final_m_normalised"), 0.005);
}

// Without the constraint the sphere near the elbow is hit: the scenario really tests something.
TEST(SuiteMetrics, WithoutTheConstraintTheElbowSphereIsHit) {
  for (const RunRecord* r : Of("paper_s1_obstacle")) {
    if (r->Flag("obstacle_avoidance")) continue;
    EXPECT_LT(r->Get("min_distance"), r->Get("security_distance")) << r->run;
  }
}

// self_collision.yaml: the same path with and without self-collision rows. Without them nothing
// holds the upper elbow off the torso, and the path takes it in: its distance must fall below
// d_s (it ends about 3 cm inside the torso's box, so the margin to the threshold is ~6 cm, far
// beyond anything the integration could move). With them the collision damper keeps every self
// pair at d_s at every tick (the tick's linearisation error is second order in q̇·T: at the
// elbow's < 0.2 m/s and T = 0.01 s, well under the damper's 1 mm security margin), so the
// minimum must be ≥ d_s, and the path must still be followed: the self motion has room, no
// fallback is needed and the goal is reached. Both runs must record the distance (a finite one:
// Baxter's model has self pairs), and the closest pair is the elbow against the torso.
TEST(SuiteMetrics, SelfCollisionRowsKeepTheElbowOffTheTorso) {
  const RunRecord& off = Find("self_collision", "self_collision_off");
  const RunRecord& on = Find("self_collision", "self_collision_on");
  EXPECT_FALSE(off.Flag("self_collision"));
  EXPECT_TRUE(on.Flag("self_collision"));
  const double d_s = on.Get("security_distance");
  ASSERT_TRUE(std::isfinite(off.Get("min_self_distance")));
  ASSERT_TRUE(std::isfinite(on.Get("min_self_distance")));
  EXPECT_LT(off.Get("min_self_distance"), d_s);
  EXPECT_GE(on.Get("min_self_distance"), d_s);  // ticks and the dense check between them
  EXPECT_EQ(on.Get("violation_samples"), 0);
  EXPECT_EQ(on.s["min_self_pair"].as<std::string>(), "left_upper_elbow–torso");
  EXPECT_EQ(off.s["min_self_pair"].as<std::string>(), "left_upper_elbow–torso");
  for (const RunRecord* r : {&off, &on}) {
    SCOPED_TRACE(r->run);
    EXPECT_EQ(r->Get("fallback_ticks"), 0);
    EXPECT_TRUE(r->Flag("goal_reached"));
    EXPECT_LT(r->Get("max_position_error"), 1e-3);
  }
}

// Strict tracking: pose feedback K = 20/s on a 0.05 m/s path keeps the error below 1 mm while no
// fallback is needed (a very large α can make the strict QP infeasible, as the paper notes; the
// relaxed fallback then gives up some tracking), and the goal is reached in every strict paper
// run. Whether the relaxed runs end on the goal is part of the paper's claims C6 and C7, whose
// verdicts (computed, and allowed to fail) are checked in claims_test.cc.
TEST(SuiteMetrics, PaperRunsReachTheGoal) {
  for (const RunRecord& r : Runs()) {
    if (r.scenario.rfind("paper_", 0) != 0 || r.Flag("relaxed")) continue;
    SCOPED_TRACE(r.scenario + "/" + r.run);
    EXPECT_TRUE(r.Flag("goal_reached"));
    if (!r.Flag("relaxed") && r.Get("fallback_ticks") == 0) {
      EXPECT_LT(r.Get("max_position_error"), 1e-3);
    }
  }
}

// α = 25000 climbs the self-motion manifold for 4 s at up to the joint speed limits (from
// scenario 1's start pose it is the paper's largest α and where the curve reaches its plateau):
// its peak must clearly exceed the α = 0 run's (which only follows the path), by more than 0.05.
TEST(SuiteMetrics, ManipulabilityTermRaisesThePeak) {
  for (const char* preset : {"paper", "reflex"}) {
    const std::string p = std::string("preset_") + preset + "-";
    const double m0 = Find("paper_s1_alpha", p + "alpha_0").Get("max_m_normalised");
    const double m25k = Find("paper_s1_alpha", p + "alpha_25000").Get("max_m_normalised");
    EXPECT_GT(m25k, m0 + 0.05) << preset;
  }
  // And m never exceeds its estimated maximum by more than the estimate's own accuracy.
  for (const RunRecord& r : Runs()) EXPECT_LE(r.Get("max_m_normalised"), 1.0 + 1e-3) << r.run;
}

// The second-order model changes the QP's Hessian, not what the arm can reach: it cannot beat
// the best first-order peak by more than a trace.
TEST(SuiteMetrics, SecondOrderAddsNothingOverTheBestFirstOrder) {
  double best_first = 0.0, best_second = 0.0;
  for (const RunRecord* r : Of("paper_s1_alpha")) {
    best_first = std::max(best_first, r->Get("max_m_normalised"));
  }
  for (const RunRecord* r : Of("paper_s1_order")) {
    best_second = std::max(best_second, r->Get("max_m_normalised"));
  }
  EXPECT_LE(best_second, best_first + 0.01);
}

// Relaxation only adds freedom (δ, at a positive cost): the peak cannot fall and m reaches 0.8
// no later than on the strict path.
TEST(SuiteMetrics, RelaxationRaisesThePeakAndShortensTheTimeTo08) {
  for (const char* preset : {"paper", "reflex"}) {
    SCOPED_TRACE(preset);
    const std::string p = std::string("preset_") + preset + "-";
    // α = 25000: this start pose's strict run reaches 0.8 there (at α = 5000 it does not).
    const RunRecord& strict = Find("paper_s1_relaxed", p + "alpha_25000-relaxation_off");
    const RunRecord& relaxed = Find("paper_s1_relaxed", p + "alpha_25000-relaxation_on");
    EXPECT_GT(relaxed.Get("max_m_normalised"), strict.Get("max_m_normalised"));
    ASSERT_FALSE(std::isnan(relaxed.Get("time_to_0_8")));
    ASSERT_FALSE(std::isnan(strict.Get("time_to_0_8")));
    EXPECT_LT(relaxed.Get("time_to_0_8"), strict.Get("time_to_0_8"));
    // The deviation is bounded by |δ| ≤ 0.02·√3 m/s over the relaxed window (< 3.5 s): 0.13 m;
    // and the goal is still reached.
    EXPECT_LT(relaxed.Get("max_path_deviation"), 0.02 * std::sqrt(3.0) * 3.5);
    EXPECT_TRUE(relaxed.Flag("goal_reached"));
  }
}

// Scenario 2 goes near a singularity: the α = 0 run's m falls well below its start (the
// scenario does what it is for), and a large α ends the path in a better configuration.
TEST(SuiteMetrics, ScenarioTwoApproachesASingularity) {
  for (const char* preset : {"paper", "reflex"}) {
    const std::string p = std::string("preset_") + preset + "-";
    const RunRecord& zero = Find("paper_s2_alpha", p + "alpha_0");
    EXPECT_LT(zero.Get("min_m_normalised"), 0.5 * zero.Get("max_m_normalised")) << preset;
    EXPECT_GT(Find("paper_s2_alpha", p + "alpha_90000").Get("final_m_normalised"),
              zero.Get("final_m_normalised"))
        << preset;
  }
}

// Injected faults: each has its defined reaction, recorded; nothing else breaks.
TEST(SuiteMetrics, InjectedFaultsAreHandledAndRecorded) {
  const RunRecord& r = Find("faults_injected", "default");
  EXPECT_TRUE(r.Flag("completed"));
  // 5 NaN ticks + 8 frozen ticks + 20 iteration-limit ticks were injected.
  EXPECT_EQ(r.Get("fault_ticks"), 33);
  EXPECT_EQ(r.Get("held_ticks"), 5);  // every NaN tick used the last valid measurement
  // 2 NaN ticks beyond the 3 held ones, and the 10-tick stop of the frozen sensor.
  EXPECT_EQ(r.Get("loop_safe_stops"), 12);
  EXPECT_GE(r.Get("relaxed_fallbacks"), 20);  // at least the 20 cut-off QPs
  EXPECT_EQ(r.Get("unreported_fallbacks"), 0);
  EXPECT_EQ(r.Get("non_finite_values"), 0);
}

// A scenario's description states measured figures only through placeholders that the report
// fills from the runs (scenarios/description.h; tests/scenarios/description_test.cc checks that
// no file writes a measured figure as text). Here: the report filled every placeholder, and
// the filled-in figures are the records' — read back from report.html and held against the
// runs' summaries to the precision they are printed with (half a unit of their last digit).
std::string Html() {
  std::ifstream in(fs::path(REFLEX_METRIC_OUT) / "report.html");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Description(const std::string& scenario) {
  const std::string html = Html();
  const std::string head = "<h3 id=\"" + scenario + "\">";
  const std::size_t at = html.find(head);
  if (at == std::string::npos) {
    ADD_FAILURE() << "report.html has no section " << scenario;
    return "";
  }
  const std::size_t p = html.find("</p><p>", at);  // the title's paragraph, then the description
  const std::size_t end = html.find("</p>", p + 7);
  return html.substr(p + 7, end - p - 7);
}

double Number(const std::string& text, const std::string& pattern) {
  std::smatch m;
  const std::regex re(pattern);
  if (!std::regex_search(text, m, re)) {
    ADD_FAILURE() << "the description lacks \"" << pattern << "\":\n" << text;
    return std::nan("");
  }
  return std::stod(m[1].str());
}

double HalfUnit(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return 0.0;
  const std::string v = m[1].str();
  const auto dot = v.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(v.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

void ExpectStated(const std::string& text, const std::string& pattern, double measured,
                  double scale = 1.0) {
  EXPECT_NEAR(Number(text, pattern) * scale, measured, HalfUnit(text, pattern) * scale + 1e-12)
      << pattern;
}

TEST(SuiteMetrics, ReportFilledEveryDescriptionPlaceholder) {
  const std::string html = Html();
  EXPECT_EQ(html.find("not measured"), std::string::npos);
  EXPECT_EQ(html.find("{{"), std::string::npos);
}

TEST(SuiteMetrics, ScenarioDescriptionsStateTheirData) {
  {
    const std::string d = Description("paper_s2_alpha");
    const RunRecord& zero = Find("paper_s2_alpha", "preset_paper-alpha_0");
    std::ifstream in(fs::path(REFLEX_METRIC_OUT) / "paper_s2_alpha" / "preset_paper-alpha_0" /
                     "timeseries.csv");
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
    auto col = [&](const std::string& n) {
      return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
    };
    double reach = 0.0, t_reach = 0.0, m_start = std::nan("");
    std::vector<double> start;
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) v.push_back(std::strtod(c.c_str(), nullptr));
      const Eigen::Vector3d p(v[col("ref_x")], v[col("ref_y")], v[col("ref_z")]);
      if (start.empty()) {
        start = {p.x(), p.y(), p.z()};
        m_start = v[col("m_normalised")];
      }
      const double r = (p - Eigen::Vector3d(start[0], start[1], start[2])).norm();
      if (r > reach) {
        reach = r;
        t_reach = v[col("t")];
      }
    }
    ExpectStated(d, R"(moves ([0-9.]+) cm horizontally)", reach, 0.01);
    ExpectStated(d, R"(horizontally \(the path's offset\) in ([0-9.]+) s)", t_reach);
    ExpectStated(d, R"(falls from ([0-9.]+) to)", m_start);
    ExpectStated(d, R"(falls from [0-9.]+ to ([0-9.]+))", zero.Get("min_m_normalised"));
    ExpectStated(d, R"(at t = ([0-9.]+) s)", zero.Get("time_of_min_m"));
  }
  {
    const std::string d = Description("faults_injected");
    const RunRecord& r = Find("faults_injected", "default");
    ExpectStated(d, R"(by up to ([0-9.]+) cm)", r.Get("max_position_error"), 0.01);
    ExpectStated(d, R"(ends ([0-9.]+) mm from its goal)", r.Get("final_position_error"), 1e-3);
    ExpectStated(d, R"(comes to the sphere is ([0-9.]+) cm)", r.Get("min_distance"), 0.01);
    EXPECT_FALSE(r.Flag("goal_reached"));  // "ends ... from its goal" (the test asks for 1 mm)
  }
  {
    // paper_s1_relaxed states its defaults' point on relaxation_sweep_s1's front (reflex preset,
    // α = 25000).
    const std::string d = Description("paper_s1_relaxed");
    const RunRecord& strict = Find("paper_s1_relaxed", "preset_reflex-alpha_25000-relaxation_off");
    const RunRecord& chosen = Find("relaxation_sweep_s1", "q_low_100-t_rho_0.5-delta_upper_2");
    ExpectStated(d, R"(a peak of ([0-9.]+) against the strict)", chosen.Get("max_m_normalised"));
    ExpectStated(d, R"(against the strict ([0-9.]+))", strict.Get("max_m_normalised"));
    ExpectStated(d, R"(for ([0-9.]+) cm and [0-9.]+° of deviation)",
                 std::max(chosen.Get("max_path_deviation"), chosen.Get("max_position_error")),
                 0.01);
    ExpectStated(d, R"(cm and ([0-9.]+)° of deviation)",
                 chosen.Get("max_orientation_error") * 180.0 / M_PI);
    // The chosen defaults are that sweep point: paper_s1_relaxed's own relaxed run agrees.
    EXPECT_NEAR(
        Find("paper_s1_relaxed", "preset_reflex-alpha_25000-relaxation_on").Get("max_m_normalised"),
        chosen.Get("max_m_normalised"), 1e-9);
  }
  {
    const std::string d = Description("self_collision");
    ExpectStated(d, R"(reaches ([0-9.]+) cm inside)",
                 -Find("self_collision", "self_collision_off").Get("min_self_distance"), 0.01);
    ExpectStated(d, R"(keeps the arm ([0-9.]+) cm from)",
                 Find("self_collision", "self_collision_on").Get("min_self_distance"), 0.01);
  }
}

// The report reads like the paper's reproduction (issue 12, items 5 and 6): a table of
// contents, the paper's part first, each of the paper's figures 3–13 present and drawn from its
// runs, and each claim C1–C8 linking to a figure that exists. (The legends in words are
// tested on RunLabel in tests/scenarios/paper_figures_test.cc: the SVGs hold glyphs, not text.)
TEST(SuiteMetrics, ReportIsThePapersReproductionFirst) {
  const std::string html = Html();
  const std::size_t contents = html.find("<h2>Contents</h2>");
  const std::size_t paper = html.find("<h2 id=\"paper\">");
  const std::size_t own = html.find("<h2 id=\"reflex\">");
  ASSERT_NE(contents, std::string::npos);
  ASSERT_NE(paper, std::string::npos);
  ASSERT_NE(own, std::string::npos);
  EXPECT_LT(contents, paper);
  EXPECT_LT(paper, own);
  EXPECT_LT(html.find("<h3 id=\"paper_s1_alpha\">"), own);
  EXPECT_GT(html.find("<h3 id=\"moving_crossing\">"), own);
  EXPECT_GT(html.find("<h3 id=\"panda_moving_crossing\">"), own);
  EXPECT_GT(html.find("<h3 id=\"panda_moving_several\">"), own);
  for (int n = 3; n <= 13; ++n) {
    const std::string id = "fig" + std::to_string(n);
    const std::size_t at = html.find("<figure id=\"" + id + "\">");
    ASSERT_NE(at, std::string::npos) << id;
    EXPECT_NE(html.find("href=\"#" + id + "\"", 0), std::string::npos) << id << " not linked";
    // Every figure's runs ran: its reading has figures, not "not drawn" (the fixture runs
    // without images and plots; tests/scenarios/runner_test.cc checks the image files).
    const std::size_t end = html.find("</figure>", at);
    EXPECT_EQ(html.substr(at, end - at).find("not drawn"), std::string::npos) << id;
  }
  for (int c = 1; c <= 8; ++c) {
    const std::string id = "C" + std::to_string(c);
    const std::size_t row = html.find("<tr id=\"" + id + "\">");
    ASSERT_NE(row, std::string::npos) << id;
    const std::string cells = html.substr(row, html.find("</tr>", row) - row);
    EXPECT_NE(cells.find("href=\"#fig"), std::string::npos) << id << " links no figure";
  }
}

}  // namespace
