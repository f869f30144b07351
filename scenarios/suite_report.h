#pragma once

/// @file
/// What the suite leaves at the top of its output folder: out/summary.md (one table of all runs
/// and the paper's claims side by side with Reflex's figures), the sweep plots (the paper's
/// figures 3–6, 8, 9, 11 and the path figures 10 and 12), the paper's figures 7 and 13 as
/// pictures, and out/report.html, which links everything with relative paths.

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/claims.h"
#include "scenarios/runner.h"

namespace reflex::suite {

/// Writes summary.md, the sweep plots and figures, and report.html under `out`.
/// @param elapsed_s wall time of the whole suite, for the summary line.
void WriteSuiteReport(const std::vector<RunOutcome>& outcomes, const std::filesystem::path& out,
                      double elapsed_s, bool images, bool plots);

}  // namespace reflex::suite
