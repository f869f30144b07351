#pragma once

/// @file
/// The paper's claims C1–C9, each stated as a test on the suite's runs and evaluated once per
/// controller preset (`paper` and `reflex`, ik::ControllerOptions::Paper / Reflex). A verdict
/// is computed, never written by hand; a claim that does not hold says why, from what was
/// measured in the records (a joint inside its limit zone from a given time, δ at its bounds,
/// runs identical to α = 0, ...). What a claim asserts about which scenarios (its wording, the
/// scenarios it reads and its thresholds, argued beside them) is data, in the scenario files'
/// `report:` sections (ClaimSpec below); the computations are C++ functions in claims.cc,
/// registered by name.
///
/// Claims (the paper's section IV):
///  C1 scenario 1, first order: peak m/m_max against α has its optimum inside the sweep and
///     falls beyond it; too high an α makes the strict QP infeasible (Fig. 3);
///  C2 the second order adds nothing over the best first order (Fig. 4);
///  C3 with the distance constraint the arm never comes within d_s and reaches the goal;
///     without it, it does come within d_s (Fig. 5);
///  C4 while the obstacle is within d_i, m falls back to its non-optimised value (Fig. 6);
///  C5 scenario 2: α raises m along the path but hardly near the singularity (Fig. 8), on the
///     runs without fallbacks;
///  C6 scenario 1 relaxed: peak +0.05, 0.8 reached in about half the time, small deviations,
///     goal reached (Fig. 9, 10);
///  C7 scenario 2 relaxed: near the singularity m ≈ 0.93 (α = 90000) and ≈ 0.82 (α = 15000),
///     and the deviation grows with α (Fig. 11, 12);
///  C8 m is improved for every α in [0, 250/T] (the conclusion);
///  C9 the first order is real-time at T = 0.01 s: tick median and p99 against T (conclusion).
/// R1 (Reflex's own): every run with the distance constraint keeps the arm outside d_s or
/// reports the fallback that let it in.

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scenarios/runner.h"

namespace reflex::scenarios {

/// A claim evaluated on the runs of one preset.
struct ClaimCheck {
  std::string reflex;   ///< Reflex's figures.
  std::string verdict;  ///< "holds", "does not hold" or "not run".
  std::string cause;    ///< If it does not hold: what was measured that breaks it.
};

/// One of the paper's claims, under both presets.
struct Claim {
  std::string id;         ///< "C1" … "C9", "R1".
  std::string statement;  ///< What is claimed, as tested.
  std::string paper;      ///< The paper's figure.
  ClaimCheck paper_preset, reflex_preset;
};

/// A claim as its scenario file states it, under the file's top-level `report: claims:` list
/// (read by the report code; the scenario loader ignores `report`):
///
///     report:
///       part: paper            # the report's part: paper (the reproduction) or reflex (default)
///       claims:
///         - id: C3
///           check: distance_constraint       # a computation registered in claims.cc
///           statement: "Scenario 1 with a sphere near the elbow: ..."
///           paper: "never crosses d_s, goal reached (Fig. 5, 7)"
///           runs: {obstacle: paper_s1_obstacle}   # role -> scenario name (or a list)
///           thresholds: {}                         # name -> number, as the check needs
///
/// Which scenarios a claim reads, its thresholds (argued beside them in the file) and its wording
/// are data; the computation is C++ (one function per check). Every role and threshold the check
/// needs must be given, and no other (errors name FILE:LINE:COL and the key).
struct ClaimSpec {
  std::string id, check, statement, paper;
  std::map<std::string, std::vector<std::string>> runs;
  std::map<std::string, double> thresholds;
  std::string source;                                          ///< "FILE:LINE:COL" of the entry.
  const std::string& Scenario(const std::string& role) const;  ///< The first name of a role.
  const std::vector<std::string>& Scenarios(const std::string& role) const;
  double Threshold(const std::string& name) const;
};

/// The claims of the `report:` sections of `files` (each file once), ordered by id (C1 … C9,
/// then R1 …). @throws reflex::InputError for a malformed section (FILE:LINE:COL, the key, the
/// fix) or an id given twice.
std::vector<ClaimSpec> ReadClaimSpecs(const std::vector<std::string>& files);

/// A scenario file's `report.part` ("paper" or "reflex"; "reflex" when not given).
std::string ReportPart(const std::string& file);

/// A relaxation sweep's Pareto plot, from its file's `report.pareto` (scenarios/README.md):
/// the figure of merit against the largest deviations, with the named strict and chosen runs
/// ("SCENARIO/RUN" with {alpha} for each α of the sweep) and the paper's values as lines.
struct ParetoSpec {
  bool singularity = false;    ///< merit: m_at_singularity (else peak_m).
  std::string singularity_of;  ///< "SCENARIO/RUN" whose minimum of m sets the time.
  std::string strict, chosen, chosen_label;
  std::vector<std::pair<double, std::string>> paper_lines;
};
/// The file's `report.pareto`, or nothing. @throws reflex::InputError as ReadClaimSpecs.
std::optional<ParetoSpec> ReadParetoSpec(const std::string& file);

/// The presets, in table order.
inline const char* const kPresets[] = {"paper", "reflex"};

/// Evaluates the claims on the runs, under both presets (a claim whose runs are missing: "not
/// run").
std::vector<Claim> EvaluateClaims(const std::vector<RunOutcome>& outcomes,
                                  const std::vector<ClaimSpec>& specs);
/// The same with the claims of the runs' scenario files (ReadClaimSpecs of their sources).
std::vector<Claim> EvaluateClaims(const std::vector<RunOutcome>& outcomes);

/// The claims as Markdown: the full table (figures and causes) and the verdicts-only table
/// that README.md carries verbatim (checked by reflex_readme_claims_test).
std::string ClaimsTableMarkdown(const std::vector<Claim>& claims);
std::string VerdictTableMarkdown(const std::vector<Claim>& claims);

/// Scenario 1's α sweep (the strict first-order runs of scenario `sweep`, named by Fig. 3's
/// `report: figures:` entry, paper_figures.h) per preset (peak of m, infeasible strict ticks,
/// first joint in its limit zone) as a Markdown table, and its two plots (peak m and infeasible
/// ticks against log10 α) under `dir`; returns the plot stems written.
std::string AlphaSweepMarkdown(const std::vector<RunOutcome>& outcomes, const std::string& sweep);
std::vector<std::string> WriteAlphaSweepPlots(const std::vector<RunOutcome>& outcomes,
                                              const std::string& sweep, const std::string& dir);

}  // namespace reflex::scenarios
