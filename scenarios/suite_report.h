#pragma once

/// @file
/// What the suite leaves at the top of its output folder: out/summary.md (one table of all runs
/// and the paper's claims side by side with Reflex's figures), the sweep plots (the paper's
/// figures 3–6, 8, 9, 11 and the path figures 10 and 12), the paper's figures 7 and 13 as
/// pictures, and out/report.html, which links everything with relative paths.

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/runner.h"

namespace reflex::suite {

/// One of the paper's findings, checked on this suite's runs.
struct Claim {
  std::string statement;  ///< What is claimed.
  std::string paper;      ///< The paper's figure.
  std::string reflex;     ///< Reflex's figure.
  std::string verdict;    ///< "holds", "does not hold" or "not run".
};

/// Evaluates the paper's claims on the runs (by scenario name; missing ones are "not run").
std::vector<Claim> EvaluateClaims(const std::vector<RunOutcome>& outcomes);

/// Writes summary.md, the sweep plots and figures, and report.html under `out`.
/// @param elapsed_s wall time of the whole suite, for the summary line.
void WriteSuiteReport(const std::vector<RunOutcome>& outcomes, const std::filesystem::path& out,
                      double elapsed_s, bool images, bool plots);

}  // namespace reflex::suite
