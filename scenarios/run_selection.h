#pragma once

/// @file
/// Picking runs out of a suite's outcomes, shared by the claim checks (claims.cc) and the paper's
/// figures (paper_figures.cc), so that a claim and the figure that backs it name the same run.

#include <vector>

#include "scenarios/runner.h"

namespace reflex::scenarios {

using Runs = std::vector<const RunOutcome*>;

/// The run with exactly this α, or nullptr.
inline const RunOutcome* WithAlpha(const Runs& runs, double alpha) {
  for (const RunOutcome* o : runs) {
    if (o->summary.alpha == alpha) return o;
  }
  return nullptr;
}

/// Two peaks of m/m_max this close are the same peak: far below the 1e-3 accuracy of the m_max
/// estimate and the three decimals the report prints (on a plateau of scenario 1's α sweep the
/// peaks differ by 2e-10).
constexpr double kSamePeak = 1e-9;

/// The run whose m/m_max peaks highest; among runs within kSamePeak of that peak, the one with
/// the smallest α (the first to reach it), then the first given. nullptr for no runs.
inline const RunOutcome* HighestPeak(const Runs& runs) {
  const RunOutcome* top = nullptr;
  for (const RunOutcome* o : runs) {
    if (top == nullptr || o->summary.max_m_normalised > top->summary.max_m_normalised) top = o;
  }
  const RunOutcome* best = nullptr;
  for (const RunOutcome* o : runs) {
    if (o->summary.max_m_normalised < top->summary.max_m_normalised - kSamePeak) continue;
    if (best == nullptr || o->summary.alpha < best->summary.alpha) best = o;
  }
  return best;
}

}  // namespace reflex::scenarios
