// The paper's figures (scenarios/paper_figures.h): runs are named in words by what sets them
// apart, never by their folder names, and every claim with a figure in the paper links to one
// (the figures as the paper scenario files state them).

#include "scenarios/paper_figures.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenarios/run_selection.h"

namespace reflex::scenarios {
namespace {

RunOutcome MakeRun(const std::string& folder, const std::string& preset, double alpha, bool relaxed,
                   bool avoidance) {
  RunOutcome o;
  o.scenario.run = folder;
  o.scenario.preset = preset;
  o.summary.alpha = alpha;
  o.summary.relaxed = relaxed;
  o.summary.obstacle_avoidance = avoidance;
  o.summary.plant = "kinematic";
  return o;
}

TEST(PaperFiguresTest, RunLabelNamesOnlyWhatDiffers) {
  const RunOutcome a = MakeRun("preset_paper-obstacle_on-alpha_0", "paper", 0.0, false, true);
  const RunOutcome b =
      MakeRun("preset_paper-obstacle_off-alpha_5000", "paper", 5000.0, false, false);
  const std::vector<const RunOutcome*> group = {&a, &b};
  EXPECT_EQ(RunLabel(a, group), "α = 0 (m not maximised), with the distance constraint");
  EXPECT_EQ(RunLabel(b, group), "α = 5000, without the distance constraint");
  const RunOutcome c = MakeRun("preset_reflex-alpha_5000", "reflex", 5000.0, false, false);
  const std::vector<const RunOutcome*> presets = {&b, &c};
  EXPECT_EQ(RunLabel(b, presets), "paper preset");
  EXPECT_EQ(RunLabel(c, presets), "reflex preset");
}

TEST(PaperFiguresTest, RunLabelFallsBackToTheFolderOnlyWhenNothingDiffers) {
  const RunOutcome a = MakeRun("first", "paper", 0.0, false, true);
  const RunOutcome b = MakeRun("second", "paper", 0.0, false, true);
  EXPECT_EQ(RunLabel(a, {&a, &b}), "first");
  EXPECT_EQ(RunLabel(a, {&a}), "first");
}

TEST(PaperFiguresTest, RelaxedRunsAreNamedByTheirRelaxationSettings) {
  RunOutcome a = MakeRun("q_low_1-t_rho_0.5-delta_upper_2", "reflex", 25000.0, true, true);
  RunOutcome b = MakeRun("q_low_100-t_rho_0.5-delta_upper_2", "reflex", 25000.0, true, true);
  a.scenario.controller.relaxation.stiffness.q_low = 1.0;
  b.scenario.controller.relaxation.stiffness.q_low = 100.0;
  EXPECT_EQ(RunLabel(a, {&a, &b}), "Q_low = 1");
  EXPECT_EQ(RunLabel(b, {&a, &b}), "Q_low = 100");
}

// Claims and figures pick "the best α" with one rule: peaks within kSamePeak are one peak, and the
// smallest α reaching it is named (the report once named three different optima on a plateau).
TEST(PaperFiguresTest, HighestPeakTakesTheSmallestAlphaOnAPlateau) {
  RunOutcome a = MakeRun("a", "paper", 25000.0, false, false);
  RunOutcome b = MakeRun("b", "paper", 250000.0, false, false);
  RunOutcome c = MakeRun("c", "paper", 100000.0, false, false);
  RunOutcome d = MakeRun("d", "paper", 1000.0, false, false);
  a.summary.max_m_normalised = 0.888445;
  b.summary.max_m_normalised = 0.8884574001;
  c.summary.max_m_normalised = 0.8884573999;
  d.summary.max_m_normalised = 0.5;
  EXPECT_EQ(HighestPeak({&a, &b, &c, &d}), &c);
  EXPECT_EQ(HighestPeak({&d, &c, &b, &a}), &c);
  b.summary.max_m_normalised = 0.8884574001 + 2 * kSamePeak;
  EXPECT_EQ(HighestPeak({&a, &b, &c, &d}), &b);
  EXPECT_EQ(HighestPeak({}), nullptr);
  EXPECT_EQ(WithAlpha({&a, &b}, 250000.0), &b);
  EXPECT_EQ(WithAlpha({&a, &b}, 5000.0), nullptr);
}

TEST(PaperFiguresTest, EveryFigureClaimLinksToTheFigures) {
  // The figures as the paper scenario files state them (report: figures:), Figs. 3-13 once each.
  std::vector<std::string> files;
  for (const char* f : {"paper_s1_alpha", "paper_s1_order", "paper_s1_obstacle", "paper_s1_relaxed",
                        "paper_s2_alpha", "paper_s2_relaxed"}) {
    files.push_back(std::string(REFLEX_SCENARIO_DIR) + "/" + f + ".yaml");
  }
  const std::vector<FigureSpec> specs = ReadFigureSpecs(files);
  ASSERT_EQ(specs.size(), 11u);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(specs[i].number, static_cast<int>(i) + 3);
    EXPECT_FALSE(specs[i].scenarios.empty()) << specs[i].number;
  }
  auto figures_of = [&](const std::string& id) {
    std::vector<int> numbers;
    for (const FigureSpec& s : specs) {
      if (std::find(s.claims.begin(), s.claims.end(), id) != s.claims.end()) {
        numbers.push_back(s.number);
      }
    }
    return numbers;
  };
  for (const char* id : {"C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8"}) {
    EXPECT_FALSE(figures_of(id).empty()) << id;
  }
  EXPECT_EQ(figures_of("C8"), (std::vector<int>{3, 8}));
  EXPECT_EQ(figures_of("C7"), (std::vector<int>{11, 12, 13}));
  EXPECT_TRUE(figures_of("C9").empty());  // the tick time has no figure in the paper
  // The α-sweep table reads Fig. 3's sweep.
  EXPECT_EQ(AlphaSweepScenario(specs), "paper_s1_alpha");
}

}  // namespace
}  // namespace reflex::scenarios
