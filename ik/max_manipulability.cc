#include "ik/max_manipulability.h"

#include <random>

#include "ik/errors.h"

namespace reflex::ik {

MaxManipulabilityResult EstimateMaxManipulability(ManipulabilityEvaluator* evaluator,
                                                  const MaxManipulabilityOptions& options) {
  if (options.starts <= 0 || options.max_iterations <= 0) {
    throw InputError("EstimateMaxManipulability: starts and max_iterations must be positive");
  }
  const KinematicChain& chain = evaluator->chain();
  const int n = chain.num_joints();
  const JointVector& lo = chain.lower_limits();
  const JointVector& hi = chain.upper_limits();
  std::mt19937_64 rng(options.seed);

  MaxManipulabilityResult result;
  result.q_best = 0.5 * (lo + hi);
  result.m_max = evaluator->Value(result.q_best);
  JointVector q(n), q_try(n), grad(n), grad_try(n);
  for (int start = 0; start < options.starts; ++start) {
    for (int i = 0; i < n; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * UnitInterval(rng());
    double m = evaluator->GradientExact(q, &grad);
    double step = 1.0;
    for (int it = 0; it < options.max_iterations; ++it) {
      ++result.total_iterations;
      bool accepted = false;
      double moved = 0.0;
      for (int backtrack = 0; backtrack < 40; ++backtrack) {
        q_try = (q + step * grad).cwiseMax(lo).cwiseMin(hi);
        const double m_try = evaluator->GradientExact(q_try, &grad_try);
        // Armijo condition along the projected step.
        if (m_try >= m + 1e-4 * grad.dot(q_try - q)) {
          moved = (q_try - q).norm();
          q = q_try;
          grad = grad_try;
          m = m_try;
          accepted = true;
          break;
        }
        step *= 0.5;
      }
      if (!accepted || moved < options.step_tolerance) break;
      step *= 2.0;
    }
    if (m > result.m_max) {
      result.m_max = m;
      result.q_best = q;
      result.best_start = start;
    }
  }
  return result;
}

}  // namespace reflex::ik
