// The paper's figures (scenarios/paper_figures.h): runs are named in words by what sets them
// apart, never by their folder names, and every claim with a figure in the paper links to one.

#include "scenarios/paper_figures.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace reflex::suite {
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

TEST(PaperFiguresTest, EveryFigureClaimLinksToTheFigures) {
  for (const char* id : {"C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8"}) {
    const std::vector<int> figures = FiguresOfClaim(id);
    ASSERT_FALSE(figures.empty()) << id;
    for (int n : figures) {
      EXPECT_GE(n, 3) << id;
      EXPECT_LE(n, 13) << id;
    }
  }
  EXPECT_TRUE(FiguresOfClaim("C9").empty());  // the tick time has no figure in the paper
}

}  // namespace
}  // namespace reflex::suite
