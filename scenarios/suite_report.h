#pragma once

/// @file
/// What the suite leaves at the top of its output folder: out/summary.md (the paper's claims side
/// by side with Reflex's figures, the figures that back them, one table of all runs), each
/// scenario file's sweep plots (out/NAME/sweep_*.png), the counterparts of the paper's Figs.
/// 3–13 (out/paper/, scenarios/paper_figures.h), and out/report.html, which links everything
/// with relative paths: a table of contents, then the paper's reproduction (the claims table,
/// each claim linked to its figures, the figures with the paper's reading and Reflex's, the
/// paper's scenarios), then Reflex's own scenarios.

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/claims.h"
#include "scenarios/description.h"
#include "scenarios/runner.h"

namespace reflex::scenarios {

/// Writes summary.md, the sweep plots and figures, and report.html under `out`.
/// @param elapsed_s wall time of the whole suite, for the summary line.
/// Whether a scenario belongs to the paper's reproduction rather than to Reflex's own scenarios:
/// its file's `report: {part: paper}` (scenarios/claims.h).
bool IsPaperScenario(const engine::Scenario& scenario);

/// A scenario's description with its measured placeholders filled from the runs
/// (scenarios/description.h); those that cannot be filled are appended to *unresolved.
std::string ScenarioDescription(const std::vector<RunOutcome>& outcomes,
                                const engine::Scenario& scenario,
                                std::vector<std::string>* unresolved);

/// @param merged_from > 0: the runs were merged by `reflex report` from that many folders, and
///   elapsed_s is the merge's own time (the summary line says so).
void WriteSuiteReport(const std::vector<RunOutcome>& outcomes, const std::filesystem::path& out,
                      double elapsed_s, bool images, bool plots, int merged_from = 0);

}  // namespace reflex::scenarios
