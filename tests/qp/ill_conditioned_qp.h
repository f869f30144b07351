#pragma once

/// @file
/// Seeded generators of hard QPs for the solver's verdicts (tests/qp/qp_ill_conditioned_test.cc):
/// ill-conditioned Hessians (κ up to 1e10, or nearly singular ones that the solver regularises to
/// κ ≈ 1e10), 20 to 300 variables and many linearly dependent constraints active at once; feasible,
/// infeasible and unbounded by construction. Test-only code.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <Eigen/QR>

#include "ik/qp/qp_problem.h"

namespace reflex::ik::test {

/// What a generated problem is by construction.
enum class HardQpKind {
  kFeasible,    ///< A point x0 meets every row and bound: never infeasible.
  kInfeasible,  ///< A row contradicts a positive combination of others by ≥ 1e-6 relative.
  kUnbounded,   ///< H d = 0, gᵀd < 0 and x0 + t d is feasible for every t ≥ 0.
};

struct HardQpSpec {
  int n = 50;
  /// log10 of κ(H): the eigenvalues are log-spaced from 1 down to 10^-log10_condition.
  double log10_condition = 10.0;
  /// Eigenvalues set to 1e-14 (below the solver's regularisation 1e-10 · max|H_ij|, so it
  /// shifts H to κ ≈ 1e10). Must be ≥ 1 for kUnbounded (one of them becomes exactly 0).
  int num_tiny = 0;
  HardQpKind kind = HardQpKind::kFeasible;
};

/// A random orthogonal n × n matrix (Householder QR of a Gaussian matrix).
inline Eigen::MatrixXd RandomOrthogonal(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd M(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) M(i, j) = normal(rng);
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(M);
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
}

/// A hard QP of the given kind (see HardQpKind), with
///  - H = Q diag(λ) Qᵀ, λ log-spaced from 1 to 10^-log10_condition, num_tiny of them 1e-14 (0 for
///    the null direction d of an unbounded problem);
///  - n/2 independent "base" rows a_i through a feasible point x0, half of them tight at x0
///    (lbA = a_iᵀx0 or ubA = a_iᵀx0), the others with slack in [0.05, 1];
///  - n/2 dependent rows, each a positive combination of two or three tight base rows of the same
///    side, tight at x0 as well: at the optimum many of them are active together with their
///    base rows, and the working set meets dependent constraints again and again;
///  - g Gaussian (σ = 4) so that the unconstrained minimum lies outside the feasible set;
///  - bounds x0 ± [0.5, 2] on a quarter of the variables (on all of them when num_tiny > 0).
/// kInfeasible adds a row Σ c_i a_i ≥ Σ c_i u_i + 1e-6 · (1 + |Σ c_i u_i|) over upper-tight base
/// rows i (bounds u_i), which no x can meet. kUnbounded makes every row, bound and Hessian
/// direction orthogonal to, or opening towards, a direction d (H d = 0, gᵀd ≤ −1).
/// @param x0 if not null, receives the feasible point (also for kInfeasible, where it meets every
///   row but the contradicting one); @param d if not null, receives the unbounded direction.
inline qp::QpProblem MakeHardQp(std::mt19937_64& rng, const HardQpSpec& spec,
                                Eigen::VectorXd* x0_out = nullptr,
                                Eigen::VectorXd* d_out = nullptr) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> slack(0.05, 1.0);
  std::uniform_real_distribution<double> coefficient(0.2, 2.0);
  const int n = spec.n;
  const bool unbounded = spec.kind == HardQpKind::kUnbounded;

  const Eigen::MatrixXd Q = RandomOrthogonal(rng, n);
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) {
    lambda(i) = std::pow(10.0, -spec.log10_condition * i / std::max(1, n - 1));
  }
  // The smallest num_tiny eigenvalues become 1e-14; the last one is d's (0 if unbounded).
  for (int i = 0; i < spec.num_tiny && i < n; ++i) lambda(n - 1 - i) = 1e-14;
  if (unbounded) lambda(n - 1) = 0.0;
  const Eigen::VectorXd d = Q.col(n - 1);  // H d = λ_{n-1} d
  // d's own projector, to make rows orthogonal to d or opening towards it.
  auto towards_d = [&](Eigen::VectorXd a, double side) {
    // side > 0: a lower-bounded row (aᵀd ≥ 0 keeps x0 + t d feasible); < 0: upper-bounded;
    // 0: two-sided or an equality (aᵀd = 0).
    if (!unbounded) return a;
    const double ad = a.dot(d);
    if (side == 0.0) return Eigen::VectorXd(a - ad * d);
    if (side * ad < 0.0) a -= 2.0 * ad * d;  // reflect: now side · aᵀd ≥ 0
    return a;
  };

  qp::QpProblem p;
  Eigen::VectorXd x0(n);
  for (int j = 0; j < n; ++j) x0(j) = unit(rng);
  Eigen::VectorXd g(n);
  for (int j = 0; j < n; ++j) g(j) = 4.0 * normal(rng);
  if (unbounded) {
    // gᵀd ≤ −1, and the cross term x0ᵀ H d = 0 since H d = 0.
    const double gd = g.dot(d);
    g += (-1.0 - std::abs(gd) - gd) * d;
  }

  const int num_base = n / 2;
  const int num_dependent = n / 2;
  const int m = num_base + num_dependent + (spec.kind == HardQpKind::kInfeasible ? 1 : 0);
  p.Resize(n, m);
  p.H = Q * lambda.asDiagonal() * Q.transpose();
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  p.g = g;
  // Base rows. Side: +1 lower-tight, -1 upper-tight, 0 with slack on both sides.
  std::vector<int> lower_tight, upper_tight;
  for (int i = 0; i < num_base; ++i) {
    const int kind = i % 4;  // 0: lower-tight, 1: upper-tight, 2: two-sided slack, 3: lower slack
    Eigen::VectorXd a(n);
    for (int j = 0; j < n; ++j) a(j) = normal(rng);
    a = towards_d(a, kind == 0 || kind == 3 ? 1.0 : kind == 1 ? -1.0 : 0.0);
    p.A.row(i) = a.transpose();
    const double v = a.dot(x0);
    switch (kind) {
      case 0:
        p.lbA(i) = v;
        lower_tight.push_back(i);
        break;
      case 1:
        p.ubA(i) = v;
        upper_tight.push_back(i);
        break;
      case 2:
        p.lbA(i) = v - slack(rng);
        p.ubA(i) = v + slack(rng);
        break;
      default:
        p.lbA(i) = v - slack(rng);
        break;
    }
  }
  // Dependent rows: positive combinations of tight base rows of one side, tight at x0.
  for (int r = 0; r < num_dependent; ++r) {
    const int i = num_base + r;
    const bool lower = r % 2 == 0 || upper_tight.empty();
    const std::vector<int>& pool = lower ? lower_tight : upper_tight;
    const int terms = 2 + r % 2;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
    for (int t = 0; t < terms; ++t) {
      const int k = pool[std::uniform_int_distribution<int>(0, pool.size() - 1)(rng)];
      a += coefficient(rng) * p.A.row(k).transpose();
    }
    p.A.row(i) = a.transpose();
    const double v = p.A.row(i).dot(x0);
    if (lower) {
      p.lbA(i) = v;
    } else {
      p.ubA(i) = v;
    }
  }
  if (spec.kind == HardQpKind::kInfeasible) {
    // Σ c_i a_iᵀx ≤ Σ c_i u_i on the upper-tight rows, but the new row asks for more.
    const int i = m - 1;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
    double bound = 0.0;
    for (int t = 0; t < 3; ++t) {
      const int k = upper_tight[std::uniform_int_distribution<int>(0, upper_tight.size() - 1)(rng)];
      const double c = coefficient(rng);
      a += c * p.A.row(k).transpose();
      bound += c * p.ubA(k);
    }
    p.A.row(i) = a.transpose();
    p.lbA(i) = bound + 1e-6 * (1.0 + std::abs(bound));
    p.ubA(i) = kInf;
  }
  // Bounds on a quarter of the variables (for unbounded problems only one-sided ones that open
  // towards d). With curvatures of 1e-14 (num_tiny > 0) every variable is boxed: otherwise the
  // feasible set may leave such a direction open, whose minimiser then lies ~1e14 away, which
  // is unbounded to double precision (the solver rightly says kUnbounded; see qp_solver.h).
  std::uniform_real_distribution<double> bound_slack(0.5, 2.0);
  const int bound_step = !unbounded && spec.num_tiny > 0 ? 1 : 4;
  for (int j = 0; j < n; j += bound_step) {
    if (unbounded) {
      if (d(j) > 0.0) p.lb(j) = x0(j) - bound_slack(rng);
      if (d(j) < 0.0) p.ub(j) = x0(j) + bound_slack(rng);
      continue;
    }
    p.lb(j) = x0(j) - bound_slack(rng);
    p.ub(j) = x0(j) + bound_slack(rng);
  }
  if (x0_out != nullptr) *x0_out = x0;
  if (d_out != nullptr) *d_out = d;
  return p;
}

}  // namespace reflex::ik::test
