#pragma once

/// @file
/// The data of one dense convex quadratic program, in qpOASES notation:
///
///   minimise    ½ xᵀ H x + gᵀ x
///   subject to  lbA ≤ A x ≤ ubA   (m general rows)
///               lb  ≤   x ≤ ub    (n simple bounds)
///
/// A row with lbA(i) == ubA(i) is an equality; a bound with lb(j) == ub(j) fixes x(j). Any bound
/// may be infinite (std::numeric_limits<double>::infinity(), with the sign of "no limit"). Plain
/// data with no invariants of its own: Validate() says whether it is usable.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

namespace reflex::ik::qp {

/// A dense QP with n variables and m general constraint rows. See the file comment.
struct QpProblem {
  Eigen::MatrixXd H;    ///< n × n, symmetric positive (semi)definite.
  Eigen::VectorXd g;    ///< n, linear term.
  Eigen::MatrixXd A;    ///< m × n, constraint rows.
  Eigen::VectorXd lbA;  ///< m, row lower bounds (-inf allowed).
  Eigen::VectorXd ubA;  ///< m, row upper bounds (+inf allowed).
  Eigen::VectorXd lb;   ///< n, variable lower bounds (-inf allowed).
  Eigen::VectorXd ub;   ///< n, variable upper bounds (+inf allowed).

  /// Number of variables (the size of g).
  int num_vars() const { return static_cast<int>(g.size()); }
  /// Number of general constraint rows (the size of lbA).
  int num_rows() const { return static_cast<int>(lbA.size()); }

  /// Resizes every member for @p n variables and @p m rows and fills it with a neutral value:
  /// H = 0, g = 0, A = 0, lbA = lb = -inf, ubA = ub = +inf (no constraint at all).
  /// @pre n ≥ 0 and m ≥ 0.
  void Resize(int n, int m) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    H.setZero(n, n);
    g.setZero(n);
    A.setZero(m, n);
    lbA.setConstant(m, -kInf);
    ubA.setConstant(m, kInf);
    lb.setConstant(n, -kInf);
    ub.setConstant(n, kInf);
  }

  /// Checks the problem is well formed: consistent sizes (H n × n, A m × n, the vectors of n or
  /// m entries), finite H, g and A, H symmetric (|H(i,j) − H(j,i)| ≤ 1e-9 · max(1, max |H|)), no
  /// NaN bound, no lower bound equal to +inf nor upper bound equal to −inf, lb ≤ ub and
  /// lbA ≤ ubA. Convexity is not checked here (the solver reports QpStatus::kNotConvex).
  /// Ceres `IsValid` style: no exception.
  /// @param error if not null and the problem is invalid, receives a one-line reason naming the
  ///   member and the index, e.g. "lb(3) = 2 > ub(3) = 1". Left untouched when valid.
  /// @return true if the problem is valid.
  bool Validate(std::string* error) const;
};

/// A read-only view of a QpProblem, or of its first rows, which is what QpSolver::Solve reads.
/// It copies no data: its members refer to the problem's storage (A's rows keep the problem's
/// leading dimension), so the problem must outlive the view and keep its sizes.
///
/// The first-rows form lets a caller keep one problem allocated at the largest number of rows it
/// will ever need and solve, tick by tick, only the rows in use (ik::IkController does so: no
/// padding rows, no allocation).
struct QpProblemView {
  using MatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
  using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

  /// The whole of @p problem, as it is (an inconsistent problem stays inconsistent, and the
  /// solver says so). Implicit, so that a QpProblem is accepted wherever a view is.
  QpProblemView(const QpProblem& problem)  // NOLINT(google-explicit-constructor)
      : H(problem.H),
        g(problem.g),
        A(problem.A),
        lbA(problem.lbA),
        ubA(problem.ubA),
        lb(problem.lb),
        ub(problem.ub) {}

  /// The first @p num_rows rows of @p problem (A, lbA and ubA), with all of H, g, lb and ub.
  /// @pre 0 ≤ num_rows ≤ the number of rows of A, lbA and ubA (checked: num_rows is clamped
  ///   into that range, so an out-of-range count can never read outside the storage; callers
  ///   compare num_rows() with what they asked for if they cannot rule it out).
  QpProblemView(const QpProblem& problem, int num_rows)
      : H(problem.H),
        g(problem.g),
        A(problem.A.topRows(ClampRows(problem, num_rows))),
        lbA(problem.lbA.head(ClampRows(problem, num_rows))),
        ubA(problem.ubA.head(ClampRows(problem, num_rows))),
        lb(problem.lb),
        ub(problem.ub) {}

  MatrixRef H;    ///< n × n.
  VectorRef g;    ///< n.
  MatrixRef A;    ///< m × n (outer stride: the viewed problem's row count).
  VectorRef lbA;  ///< m.
  VectorRef ubA;  ///< m.
  VectorRef lb;   ///< n.
  VectorRef ub;   ///< n.

  int num_vars() const { return static_cast<int>(g.size()); }
  int num_rows() const { return static_cast<int>(lbA.size()); }

  /// A QpProblem holding a copy of the viewed data (allocates; for dumps and tests).
  QpProblem ToProblem() const {
    QpProblem p;
    p.H = H;
    p.g = g;
    p.A = A;
    p.lbA = lbA;
    p.ubA = ubA;
    p.lb = lb;
    p.ub = ub;
    return p;
  }

 private:
  static Eigen::Index ClampRows(const QpProblem& problem, int num_rows) {
    const Eigen::Index most = std::min({problem.A.rows(), problem.lbA.size(), problem.ubA.size()});
    return std::clamp<Eigen::Index>(num_rows, 0, most);
  }
};

// ---------------------------------------------------------------------------------------------
// Implementation (inline: the check is small and used by the solver and by file readers).

namespace internal {

/// The body of QpProblem::Validate. QpSolver::Solve does not call it: it runs its own fused
/// checks of these conditions on a QpProblemView (QpSolver::InputIsValid and
/// PrepareConstraints in qp_solver.cc), which touch no string.
inline bool ValidateQpProblem(const QpProblem& p, std::string* error) {
  auto fail = [error](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  // The message strings are only built when `error` is not null (the lambdas below are called
  // lazily), so the solver's allocation-free path never constructs one.
  const Eigen::Index n = p.g.size();
  const Eigen::Index m = p.lbA.size();
  auto size_error = [&](const char* name, Eigen::Index rows, Eigen::Index cols,
                        Eigen::Index want_rows, Eigen::Index want_cols) {
    if (error == nullptr) return false;
    return fail(std::string(name) + " is " + std::to_string(rows) + " x " + std::to_string(cols) +
                " (expected " + std::to_string(want_rows) + " x " + std::to_string(want_cols) +
                ")");
  };
  if (p.H.rows() != n || p.H.cols() != n) return size_error("H", p.H.rows(), p.H.cols(), n, n);
  if (p.A.rows() != m || p.A.cols() != n) return size_error("A", p.A.rows(), p.A.cols(), m, n);
  if (p.ubA.size() != m) return size_error("ubA", p.ubA.size(), 1, m, 1);
  if (p.lb.size() != n) return size_error("lb", p.lb.size(), 1, n, 1);
  if (p.ub.size() != n) return size_error("ub", p.ub.size(), 1, n, 1);

  auto entry_error = [&](const char* name, Eigen::Index i, Eigen::Index j, const char* what) {
    if (error == nullptr) return false;
    std::string where = std::string(name) + "(" + std::to_string(i);
    if (j >= 0) where += "," + std::to_string(j);
    return fail(where + ") " + what);
  };
  // Fast path: if the sum of all entries is finite, every entry is (a NaN or an infinity would
  // propagate); only a non-finite sum (which finite entries can also produce, by overflow)
  // needs the entry-by-entry search.
  const bool all_finite = std::isfinite(p.H.sum() + p.g.sum() + p.A.sum());
  if (!all_finite) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!std::isfinite(p.H(i, j))) return entry_error("H", i, j, "is not finite");
      }
    }
  }
  const double h_max = n > 0 ? p.H.cwiseAbs().maxCoeff() : 0.0;
  const double sym_tol = 1e-9 * std::max(1.0, h_max);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::abs(p.H(i, j) - p.H(j, i)) > sym_tol) {
        return entry_error("H", i, j, "differs from its transpose entry (H must be symmetric)");
      }
    }
  }
  if (!all_finite) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!std::isfinite(p.g(i))) return entry_error("g", i, -1, "is not finite");
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < m; ++i) {
        if (!std::isfinite(p.A(i, j))) return entry_error("A", i, j, "is not finite");
      }
    }
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto check_pair = [&](const char* lo_name, const char* hi_name, const Eigen::VectorXd& lo,
                        const Eigen::VectorXd& hi) {
    for (Eigen::Index i = 0; i < lo.size(); ++i) {
      if (lo(i) <= hi(i) && lo(i) != kInf && hi(i) != -kInf) continue;  // the common case
      if (std::isnan(lo(i))) return entry_error(lo_name, i, -1, "is NaN");
      if (std::isnan(hi(i))) return entry_error(hi_name, i, -1, "is NaN");
      if (lo(i) == kInf) return entry_error(lo_name, i, -1, "is +inf (no x satisfies it)");
      if (hi(i) == -kInf) return entry_error(hi_name, i, -1, "is -inf (no x satisfies it)");
      if (lo(i) > hi(i)) {
        if (error == nullptr) return false;
        return fail(std::string(lo_name) + "(" + std::to_string(i) +
                    ") = " + std::to_string(lo(i)) + " > " + hi_name + "(" + std::to_string(i) +
                    ") = " + std::to_string(hi(i)));
      }
    }
    return true;
  };
  if (!check_pair("lbA", "ubA", p.lbA, p.ubA)) return false;
  if (!check_pair("lb", "ub", p.lb, p.ub)) return false;
  return true;
}

}  // namespace internal

inline bool QpProblem::Validate(std::string* error) const {
  return internal::ValidateQpProblem(*this, error);
}

}  // namespace reflex::ik::qp
