#pragma once

/// @file
/// Seeded generators of random feasible QPs of inverse-kinematics sizes, shared by the QP tests.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Core>

#include "ik/qp/qp_problem.h"

namespace reflex::ik::test {

/// Sizes and mix of one random problem.
struct RandomQpSpec {
  int n = 7;               ///< Variables.
  int m = 10;              ///< Rows of A.
  int num_equalities = 0;  ///< Rows of A (the first ones) that are equalities.
  int num_fixed = 0;       ///< Variables (the last ones) with lb == ub.
};

/// A random strictly convex QP that is feasible by construction: a point x0 satisfies every row
/// and bound, equalities included. H = I + MᵀM / 2 with M Gaussian; g is large enough (Gaussian,
/// σ = 4) to push the unconstrained minimum well outside the feasible set, so that several
/// constraints are active at the optimum. Inequality rows are two-sided, lower-only,
/// upper-only or free (both infinite) with equal chance; each has a slack in [0.05, 1] from x0.
/// Bounds are two-sided, one-sided or absent, with slacks in [0.05, 1.5].
/// @param x0 if not null, receives the feasible point.
inline qp::QpProblem MakeRandomFeasibleQp(std::mt19937_64& rng, const RandomQpSpec& spec,
                                          Eigen::VectorXd* x0 = nullptr) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> slack(0.05, 1.0);
  std::uniform_real_distribution<double> bound_slack(0.05, 1.5);
  std::uniform_int_distribution<int> kind(0, 3);
  const int n = spec.n;
  const int m = spec.m;
  qp::QpProblem p;
  p.Resize(n, m);
  Eigen::MatrixXd M(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) M(i, j) = normal(rng);
  }
  p.H = Eigen::MatrixXd::Identity(n, n) + 0.5 * M.transpose() * M;
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  Eigen::VectorXd x(n);
  for (int j = 0; j < n; ++j) x(j) = unit(rng);
  for (int j = 0; j < n; ++j) p.g(j) = 4.0 * normal(rng);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) p.A(i, j) = normal(rng);
    const double v = p.A.row(i).dot(x);
    if (i < spec.num_equalities) {
      p.lbA(i) = v;
      p.ubA(i) = v;
      continue;
    }
    switch (kind(rng)) {
      case 0:
        p.lbA(i) = v - slack(rng);
        p.ubA(i) = v + slack(rng);
        break;
      case 1:
        p.lbA(i) = v - slack(rng);
        p.ubA(i) = kInf;
        break;
      case 2:
        p.lbA(i) = -kInf;
        p.ubA(i) = v + slack(rng);
        break;
      default:
        p.lbA(i) = -kInf;
        p.ubA(i) = kInf;
        break;
    }
  }
  for (int j = 0; j < n; ++j) {
    if (j >= n - spec.num_fixed) {
      p.lb(j) = x(j);
      p.ub(j) = x(j);
      continue;
    }
    switch (kind(rng)) {
      case 0:
        p.lb(j) = x(j) - bound_slack(rng);
        p.ub(j) = x(j) + bound_slack(rng);
        break;
      case 1:
        p.lb(j) = x(j) - bound_slack(rng);
        break;
      case 2:
        p.ub(j) = x(j) + bound_slack(rng);
        break;
      default:
        break;
    }
  }
  if (x0 != nullptr) *x0 = x;
  return p;
}

/// A random spec of IK sizes: 7–20 variables, 6–60 rows, 0–6 equality rows and 0–1 fixed
/// variables (at most n − 2 equalities in all, so that the problem keeps free directions).
inline RandomQpSpec RandomIkSpec(std::mt19937_64& rng) {
  RandomQpSpec spec;
  spec.n = std::uniform_int_distribution<int>(7, 20)(rng);
  spec.m = std::uniform_int_distribution<int>(6, 60)(rng);
  spec.num_equalities = std::uniform_int_distribution<int>(0, 6)(rng);
  spec.num_fixed = std::uniform_int_distribution<int>(0, 1)(rng);
  spec.num_equalities = std::min(spec.num_equalities, spec.n - 2 - spec.num_fixed);
  return spec;
}

}  // namespace reflex::ik::test
