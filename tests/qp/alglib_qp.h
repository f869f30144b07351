#pragma once

/// @file
/// ALGLIB's dense QP solvers (package libalglib-dev) as an independent reference for QpSolver,
/// shared by the QP tests. Test-only code.

#include <optimization.h>

#include <Eigen/Core>

#include "ik/qp/qp_problem.h"

namespace reflex::ik::test {

struct AlglibSolution {
  int termination_type = 0;  ///< ALGLIB's report.terminationtype (> 0: converged).
  Eigen::VectorXd x;
};

enum class AlglibMethod {
  kDenseIpm,  ///< minqpsetalgodenseipm(eps).
  kBleic,     ///< minqpsetalgobleic with ALGLIB's automatic (tight) stopping rule.
};

/// Solves `p` with ALGLIB, every nonzero row scaled to unit Euclidean norm (bounds with it): a
/// mathematically equivalent problem. ALGLIB's IPM measures its primal infeasibility in the
/// units of the rows it is given, so without this a row scaled by 1e-6 could be violated by 1e-6
/// of its own size and ALGLIB would still stop; QpSolver normalises internally as well.
inline AlglibSolution SolveWithAlglib(const qp::QpProblem& p,
                                      AlglibMethod method = AlglibMethod::kDenseIpm,
                                      double eps = 1e-12) {
  const int n = p.num_vars();
  const int m = p.num_rows();
  alglib::minqpstate state;
  alglib::minqpcreate(n, state);
  alglib::real_2d_array h;
  h.setlength(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) h[i][j] = p.H(i, j);
  }
  alglib::minqpsetquadraticterm(state, h, /*isupper=*/false);
  alglib::real_1d_array g, bl, bu, scale;
  g.setlength(n);
  bl.setlength(n);
  bu.setlength(n);
  scale.setlength(n);
  for (int j = 0; j < n; ++j) {
    g[j] = p.g(j);
    bl[j] = p.lb(j);  // ALGLIB takes ±infinity for absent bounds
    bu[j] = p.ub(j);
    scale[j] = 1.0;
  }
  alglib::minqpsetlinearterm(state, g);
  alglib::minqpsetbc(state, bl, bu);
  if (m > 0) {
    alglib::real_2d_array a;
    alglib::real_1d_array al, au;
    a.setlength(m, n);
    al.setlength(m);
    au.setlength(m);
    for (int i = 0; i < m; ++i) {
      const double norm = p.A.row(i).norm();
      const double inv = norm > 0.0 ? 1.0 / norm : 1.0;
      for (int j = 0; j < n; ++j) a[i][j] = p.A(i, j) * inv;
      al[i] = p.lbA(i) * inv;
      au[i] = p.ubA(i) * inv;
    }
    alglib::minqpsetlc2dense(state, a, al, au, m);
  }
  alglib::minqpsetscale(state, scale);
  if (method == AlglibMethod::kBleic) {
    alglib::minqpsetalgobleic(state, 0.0, 0.0, 0.0, 0);
  } else {
    alglib::minqpsetalgodenseipm(state, eps);
  }
  alglib::minqpoptimize(state);
  alglib::real_1d_array x;
  alglib::minqpreport report;
  alglib::minqpresults(state, x, report);
  AlglibSolution out;
  out.termination_type = static_cast<int>(report.terminationtype);
  out.x.resize(n);
  for (int j = 0; j < n; ++j) out.x(j) = x[j];
  return out;
}

}  // namespace reflex::ik::test
