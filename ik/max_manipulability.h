#pragma once

/// @file
/// An offline estimate of the largest manipulability index a chain reaches within its joint
/// limits, by a multi-start projected gradient ascent on the exact gradient. The paper normalises
/// every manipulability it reports by such an estimate.

#include <cstdint>

#include "ik/manipulability.h"

namespace reflex::ik {

struct MaxManipulabilityOptions {
  int starts = 64;                ///< Random starting configurations, uniform within the limits.
  int max_iterations = 400;       ///< Ascent iterations per start.
  std::uint64_t seed = 1;         ///< Seed of the deterministic generator (std::mt19937_64).
  double step_tolerance = 1e-10;  ///< Stop a start when a step moves q by less than this (rad).
};

struct MaxManipulabilityResult {
  double m_max = 0.0;  ///< The best m found.
  JointVector q_best;  ///< Where it was found.
  int best_start = -1;
  int total_iterations = 0;
};

/// Runs the ascent from `options.starts` seeded random configurations; deterministic for a
/// given seed. Each iteration takes the projected gradient step q ← clamp(q + s·∇m) with a
/// backtracking (Armijo) step size s, which grows again after each accepted step.
/// @throws std::exception (reflex::InputError) if starts or max_iterations is not positive.
MaxManipulabilityResult EstimateMaxManipulability(ManipulabilityEvaluator* evaluator,
                                                  const MaxManipulabilityOptions& options = {});

/// A uniform double in [0, 1) from a 64-bit word, identical on every platform (unlike
/// std::uniform_real_distribution, whose algorithm the standard leaves open).
inline double UnitInterval(std::uint64_t word) {
  return static_cast<double>(word >> 11) * 0x1.0p-53;
}

}  // namespace reflex::ik
