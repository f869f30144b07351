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
/// `reflex` preset's runs are in each scenario's own plots). What a figure is (its number, title,
/// the paper's figure in words, the claims it backs and the scenarios it draws, by role) is data,
/// in the scenario files' `report: figures:` lists (FigureSpec below, scenarios/README.md); the
/// drawing is C++, one function per `draw:` name, registered in paper_figures.cc.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "scenarios/runner.h"

namespace reflex::scenarios {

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

/// A figure as its scenario file states it, under the file's top-level `report: figures:` list:
///
///     report:
///       figures:
///         - figure: 3                          # the paper's number, once across the files
///           draw: m_against_time_per_alpha     # a drawing registered in paper_figures.cc
///           title: "Scenario 1, first order: m/m_max against time for each α"
///           paper: "The paper's Fig. 3: ..."
///           claims: [C1, C8]                   # the claims it backs
///           runs: {sweep: paper_s1_alpha}      # role -> scenario name, as the drawing needs
///           plot_title: "Fig. 3 — ..."           # drawings that plot (not Figs. 7 and 13)
///           paper_lines: [{value: 0.91, label: "paper: peak 0.91 at α = 5000"}]
///           paper_points: [{x: 0.87, y: 0.80, label: "...", size: 3}]  # x: singularity too
///
/// Every role the drawing needs must be given, and no other (errors name FILE:LINE:COL).
struct FigureSpec {
  int number = 0;
  std::string draw, title, paper;
  std::vector<std::string> claims;
  std::map<std::string, std::string> runs;  ///< role -> scenario name
  std::vector<std::string> scenarios;       ///< The names of `runs`, in file order, each once.
  std::string source;                       ///< "FILE:LINE:COL" of the entry.
  std::string plot_title;  ///< The plot's title (drawings that plot; not the renders).
  /// The paper's values drawn in its colour: a value without an x (a dashed line)…
  struct PaperLine {
    double value = 0.0;
    std::string label;
  };
  std::vector<PaperLine> paper_lines;
  /// …and one at a known x, or at the singularity's time (drawings of scenario 2), as a marker.
  struct PaperPoint {
    double x = 0.0, y = 0.0, size = 3.0;
    bool at_singularity = false;
    std::string label;
  };
  std::vector<PaperPoint> paper_points;
  const std::string& Scenario(const std::string& role) const;
};

/// The figures of the `report:` sections of `files` (each file once), by number.
/// @throws reflex::InputError for a malformed entry (FILE:LINE:COL, the key, the fix), an unknown
/// `draw`, a wrong or missing role, or a figure number given twice.
std::vector<FigureSpec> ReadFigureSpecs(const std::vector<std::string>& files);
/// The same for the runs' scenario files, and, beside each of them whose `report.part` is paper,
/// the other paper-part files of its folder (their figures are listed even though their files
/// were not run, and say so; one of those that cannot be read is left out).
std::vector<FigureSpec> ReadFigureSpecs(const std::vector<RunOutcome>& all);

/// Writes the figures of `specs` under `out`/paper (PNG and SVG plots when `plots`, PNG renders
/// when `images`; stale images there are removed first) and returns them in the paper's order. A
/// figure whose runs are missing (a scenario not run, or failed) is returned without files and
/// with `reading` saying which runs are missing.
/// @throws reflex::InputError (naming the path) if a file cannot be written.
std::vector<PaperFigure> WritePaperFigures(const std::vector<RunOutcome>& all,
                                           const std::vector<FigureSpec>& specs,
                                           const std::filesystem::path& out, bool plots,
                                           bool images);
/// The same with the figures of the runs' scenario files.
std::vector<PaperFigure> WritePaperFigures(const std::vector<RunOutcome>& all,
                                           const std::filesystem::path& out, bool plots,
                                           bool images);

/// The scenario whose α sweep the report tabulates: the `sweep` run of the figure drawn by
/// m_against_time_per_alpha (Fig. 3, which also carries the α plots); empty if none.
std::string AlphaSweepScenario(const std::vector<FigureSpec>& specs);

/// A run described in words by what sets it apart from the other runs of `group` (the runs of
/// its scenario file): "paper preset, α = 5000, with the constraint", "α = 0 (m not
/// maximised)", "Q_low = 1, T_ρ = 0.25 s, |δ| ≤ 0.01 m/s, 0.02 rad/s". Never the folder name,
/// unless the runs differ in nothing else.
std::string RunLabel(const RunOutcome& run, const std::vector<const RunOutcome*>& group);

}  // namespace reflex::scenarios
