#pragma once

/// @file
/// The counterparts of the paper's Figs. 3–13, drawn from the suite's runs so that a reader can
/// lay each beside the paper's: the same quantity against the same axis, the paper's reported
/// values overlaid as labelled markers or lines ("paper: 0.91 at α = 5000"), baselines drawn
/// (the best first order on Fig. 4, the strict runs on Figs. 9 and 11), legends in words
/// ("α = 5000, with the constraint"), the moments a joint enters its limit zone marked on the m
/// curves, paths as x, y and z against time with the orientation error, and Figs. 7 and 13 as
/// renders from a camera chosen to show the two configurations' difference (both configurations
/// side by side and overlaid, one as a ghost).
///
/// Every figure is drawn from the `paper` preset's runs (only the paper's equations; the
/// `reflex` preset's runs are in each scenario's own plots). Which figure backs which claim is
/// fixed here (scenarios/claims.h): C1 Figs. 3 (and the peak-against-α plot), C2 Fig. 4, C3
/// Figs. 5 and 7, C4 Fig. 6, C5 Fig. 8, C6 Figs. 9 and 10, C7 Figs. 11–13, C8 Figs. 3 and 8.

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/runner.h"

namespace reflex::suite {

/// One of the paper's figures, reproduced.
struct PaperFigure {
  int number = 0;                      ///< The paper's figure number (3 … 13).
  std::string anchor;                  ///< HTML id, "fig3".
  std::string title;                   ///< What is plotted, one line.
  std::string paper;                   ///< What the paper's figure shows, in words.
  std::string reading;                 ///< What Reflex's shows, with figures from the runs.
  std::vector<std::string> claims;     ///< The claims it backs ("C1").
  std::vector<std::string> scenarios;  ///< The scenario files whose runs it draws.
  std::vector<std::string> files;      ///< Images written, relative to the output folder.
};

/// The figure numbers that back claim `id` (e.g. {3} for "C1"); empty for claims without one.
std::vector<int> FiguresOfClaim(const std::string& id);

/// Writes the figures under `out`/paper (PNG and SVG plots when `plots`, PNG renders when
/// `images`; stale images there are removed first) and returns them in the paper's order. A
/// figure whose runs are missing (a scenario not run, or failed) is returned without files and
/// with `reading` saying which runs are missing.
/// @throws reflex::InputError (naming the path) if a file cannot be written.
std::vector<PaperFigure> WritePaperFigures(const std::vector<RunOutcome>& all,
                                           const std::filesystem::path& out, bool plots,
                                           bool images);

/// A run described in words by what sets it apart from the other runs of `group` (the runs of
/// its scenario file): "paper preset, α = 5000, with the constraint", "α = 0 (m not
/// maximised)", "Q_low = 1, T_ρ = 0.25 s, |δ| ≤ 0.01 m/s, 0.02 rad/s". Never the folder name,
/// unless the runs differ in nothing else.
std::string RunLabel(const RunOutcome& run, const std::vector<const RunOutcome*>& group);

}  // namespace reflex::suite
