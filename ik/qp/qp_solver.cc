#include "ik/qp/qp_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace reflex::ik::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A multiplier step ratio u_i / r_i is only considered when r_i exceeds this fraction of max|r|,
// so that round-off in r does not drop constraints that do not block the step.
constexpr double kRatioTolerance = 1e-12;

// Unboundedness certificate (see qp_solver.h): the regularisation carries x when its elasticity
// is at least this; the direction may approach a finite side of a unit-norm row by at most this
// fraction of its length (round-off in d = Z Zᵀ x stays near 1e-11 even at κ = 1e10; a bounded
// problem whose blocking row makes an angle below 1e-8 with d has its minimiser beyond 1e8 times
// that row's distance, which a double-precision answer cannot locate anyway).
constexpr double kUnboundedElasticity = 0.5;
constexpr double kRecessionTolerance = 1e-8;
// Power steps of the unboundedness test: 20 shrink a mixed-in direction of curvature ε by 2⁻²⁰.
constexpr int kUnboundedPowerSteps = 20;

// Block installation of a warm start (qp_solver.h): a constraint is only installed by the
// range-space method when its pivot in the Cholesky factor of BᵀB, |part of L⁻¹n orthogonal to
// the earlier ones|², is at least this fraction of |L⁻¹n|² (an angle of 1e-2; also at least 1e4
// times the square of the dependence tolerance). The Cholesky factor of BᵀB is then as
// accurate as a QR of B to about ε / kBlockMinPivot per constraint, and the refinement step of
// the working-set point removes the rest from x.
constexpr double kBlockMinPivot = 1e-4;

}  // namespace

const char* ToString(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kNotConvex:
      return "not_convex";
    case QpStatus::kInvalidInput:
      return "invalid_input";
    case QpStatus::kUnbounded:
      return "unbounded";
  }
  return "unknown";
}

bool QpSolverOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!positive(feasibility_tolerance)) return fail("feasibility_tolerance must be > 0");
  if (!positive(linear_dependence_tolerance)) {
    return fail("linear_dependence_tolerance must be > 0");
  }
  if (!positive(convexity_tolerance)) return fail("convexity_tolerance must be > 0");
  if (!positive(regularization)) return fail("regularization must be > 0");
  if (!(regularization > convexity_tolerance)) {
    return fail("regularization must be > convexity_tolerance");
  }
  return true;
}

double KktResiduals::Max() const {
  return std::max(std::max(stationarity, primal_feasibility),
                  std::max(dual_feasibility, complementarity));
}

KktResiduals ComputeKktResiduals(const QpProblemView& problem,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                                 const Eigen::Ref<const Eigen::VectorXd>& y_bounds) {
  const Eigen::Index n = problem.g.size();
  const Eigen::Index m = problem.lbA.size();
  const Eigen::VectorXd hx = problem.H * x;
  const Eigen::VectorXd ax = problem.A * x;
  const Eigen::VectorXd grad = hx + problem.g - problem.A.transpose() * y_rows - y_bounds;
  const double x_inf = std::max(1.0, n > 0 ? x.lpNorm<Eigen::Infinity>() : 0.0);

  Eigen::VectorXd row_inf(m);
  double s = std::max(1.0, n > 0 ? hx.lpNorm<Eigen::Infinity>() : 0.0);
  if (n > 0) s = std::max(s, problem.g.lpNorm<Eigen::Infinity>());
  if (n > 0) s = std::max(s, y_bounds.lpNorm<Eigen::Infinity>());
  for (Eigen::Index i = 0; i < m; ++i) {
    row_inf(i) = n > 0 ? problem.A.row(i).lpNorm<Eigen::Infinity>() : 0.0;
    s = std::max(s, std::abs(y_rows(i)) * row_inf(i));
  }

  KktResiduals res;
  res.stationarity = n > 0 ? grad.lpNorm<Eigen::Infinity>() / s : 0.0;
  // One constraint lo <= v <= hi with normal infinity-norm a_inf and multiplier y.
  auto add = [&](double v, double lo, double hi, double a_inf, double y) {
    double denom = a_inf * x_inf;
    if (std::isfinite(lo)) denom = std::max(denom, std::abs(lo));
    if (std::isfinite(hi)) denom = std::max(denom, std::abs(hi));
    if (denom == 0.0) denom = 1.0;
    const double violation = std::max({lo - v, v - hi, 0.0});
    res.primal_feasibility = std::max(res.primal_feasibility, violation / denom);
    const double force = std::abs(y) * a_inf / s;
    if (y > 0.0) {
      if (std::isfinite(lo)) {
        res.complementarity = std::max(res.complementarity, force * std::abs(v - lo) / denom);
      } else {
        res.dual_feasibility = std::max(res.dual_feasibility, force);
      }
    } else if (y < 0.0) {
      if (std::isfinite(hi)) {
        res.complementarity = std::max(res.complementarity, force * std::abs(hi - v) / denom);
      } else {
        res.dual_feasibility = std::max(res.dual_feasibility, force);
      }
    }
  };
  for (Eigen::Index i = 0; i < m; ++i) {
    add(ax(i), problem.lbA(i), problem.ubA(i), row_inf(i), y_rows(i));
  }
  for (Eigen::Index j = 0; j < n; ++j) add(x(j), problem.lb(j), problem.ub(j), 1.0, y_bounds(j));
  return res;
}

QpSolver::QpSolver(int max_vars, int max_rows, const QpSolverOptions& options) {
  set_options(options);
  Reserve(max_vars, max_rows);
}

void QpSolver::set_options(const QpSolverOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("QpSolverOptions: " + error);
  options_ = options;
  factored_n_ = -1;  // the tolerances decide the factorisation
}

void QpSolver::Reserve(int max_vars, int max_rows) {
  if (max_vars < 1 || max_rows < 0) {
    throw std::invalid_argument("QpSolver::Reserve: max_vars must be >= 1 and max_rows >= 0, got " +
                                std::to_string(max_vars) + " and " + std::to_string(max_rows));
  }
  max_vars_ = std::max(max_vars_, max_vars);
  max_rows_ = std::max(max_rows_, max_rows);
  const int nv = max_vars_;
  const int nr = max_rows_;
  const int nc = nv + nr;
  L_.setZero(nv, nv);
  J_.setZero(nv, nv);
  R_.setZero(nv, nv);
  ext_.assign(nv, 0);
  beg_.assign(nv, 0);
  beg0_.assign(nv, 0);
  H_factored_.setZero(nv, nv);
  J0_.setZero(nv, nv);
  factored_n_ = -1;
  l_end_.assign(nv, 0);
  l_inv_diag_.setZero(nv);
  r_inv_diag_.setZero(nv);
  rot_c_.setZero(nv);
  rot_s_.setZero(nv);
  B_.setZero(nv, nv);
  G_.setZero(nv, nv);
  j_ready_ = true;
  j0_valid_ = false;
  row_inv_norm_.setZero(std::max(nr, 1));
  lo_.setZero(nc);
  hi_.setZero(nc);
  slot_.assign(nc, Slot::kFree);
  ws_index_.assign(nv, 0);
  ws_sign_.assign(nv, 0.0);
  ws_equality_.assign(nv, 0);
  u_.setZero(nv);
  x_.setZero(nv);
  x_unc_.setZero(nv);
  d_.setZero(nv);
  r_.setZero(nv);
  w_.setZero(nv);
  ax_.setZero(std::max(nr, 1));
  hx_.setZero(nv);
  z_.setZero(nv);
  t_unc_.setZero(nv);
  warm_rows_.reserve(nr);
  warm_bounds_.reserve(nv);
  y_rows_.setZero(std::max(nr, 1));
  y_bounds_.setZero(nv);
  active_set_.rows.reserve(nr);
  active_set_.bounds.reserve(nv);
  conflict_.rows.reserve(nr);
  conflict_.bounds.reserve(nv);
  n_ = 0;
  m_ = 0;
  q_ = 0;
}

// Cholesky of the lower triangle of H + shift·I into L_ (lower). Returns false when a pivot is
// not positive (or NaN). Left-looking, column by column.
bool QpSolver::Cholesky(const QpProblemView::MatrixRef& H, double shift, double* min_pivot) {
  const int n = n_;
  *min_pivot = kInf;
  for (int j = 0; j < n; ++j) {
    double* lj = &L_(0, j);
    for (int i = j; i < n; ++i) lj[i] = H(i, j);
    lj[j] += shift;
    for (int k = 0; k < j; ++k) {
      const double* lk = &L_(0, k);
      if (l_end_[k] <= j) continue;  // column k is zero from row j on
      const double ljk = lk[j];
      if (ljk == 0.0) continue;
      const int end = l_end_[k];
      for (int i = j; i < end; ++i) lj[i] -= lk[i] * ljk;
    }
    const double pivot = lj[j];
    if (!(pivot > 0.0)) return false;
    *min_pivot = std::min(*min_pivot, pivot);
    const double root = std::sqrt(pivot);
    lj[j] = root;
    const double inv = 1.0 / root;
    l_inv_diag_[j] = inv;
    int end = j + 1;
    for (int i = j + 1; i < n; ++i) {
      lj[i] *= inv;
      if (lj[i] != 0.0) end = i + 1;
    }
    l_end_[j] = end;
  }
  return true;
}

bool QpSolver::Factorize(const QpProblemView& problem, QpResult* result) {
  const QpProblemView::MatrixRef& H = problem.H;
  const int n = n_;
  // The same H as the last factorisation (bitwise, e.g. a controller's constant cost from tick
  // to tick): its factors are reused, J from the copy of L⁻ᵀ kept then (the working-set updates
  // of that solve rotated J_ itself). The results are bitwise those of a new factorisation.
  if (factored_n_ == n) {
    bool same = true;
    for (int j = 0; j < n && same; ++j) {
      const double* hj = H.col(j).data();
      const double* cj = &H_factored_(0, j);
      for (int i = j; i < n; ++i) same = same && hj[i] == cj[i];
    }
    if (same) {
      // With block installation J is formed later, if at all (EnsureJ), from L_ or J0_.
      if (j_ready_) {
        for (int c = 0; c < n; ++c) {
          for (int i = 0; i <= c; ++i) J_(i, c) = J0_(i, c);
          for (int i = c + 1; i < n; ++i) J_(i, c) = 0.0;
          beg_[c] = beg0_[c];
          ext_[c] = c + 1;
        }
      }
      result->regularized = factored_regularized_;
      return true;
    }
  }
  factored_n_ = -1;
  j0_valid_ = false;
  const double scale = h_scale_;  // max(1, max |H_ij|), from InputIsValid
  double min_pivot = 0.0;
  if (!Cholesky(H, 0.0, &min_pivot) || min_pivot < options_.regularization * scale) {
    // Nearly singular or indefinite: decide convexity by the inertia of H + tau·I.
    if (!Cholesky(H, options_.convexity_tolerance * scale, &min_pivot)) return false;
    if (!Cholesky(H, options_.regularization * scale, &min_pivot)) return false;
    result->regularized = true;
  }
  // Keep what a solve with the same H needs: its lower triangle (InputIsValid has checked the
  // symmetry), L_ (which only a new factorisation overwrites), J = L⁻ᵀ and its sparsity when it
  // is formed now (without block installation; else EnsureJ keeps it once formed), and whether
  // H was regularised.
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) H_factored_(i, j) = H(i, j);
  }
  if (j_ready_) {
    ComputeJ();
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i <= j; ++i) J0_(i, j) = J_(i, j);
      beg0_[j] = beg_[j];
    }
    j0_valid_ = true;
  }
  factored_regularized_ = result->regularized;
  factored_n_ = n;
  return true;
}

void QpSolver::ComputeJ() {
  const int n = n_;
  // J = L⁻ᵀ (upper triangular). Row r of J is column r of L⁻¹, found by forward substitution
  // L z = e_r in axpy form (z is built in w_).
  // Zeros of L (its column k ends at row l_end_[k]) are skipped, so a block-diagonal H (a
  // diagonal slack block) costs only its blocks.
  double* z = w_.data();
  for (int c = 0; c < n; ++c) beg_[c] = c;
  for (int r = 0; r < n; ++r) {
    for (int i = r; i < n; ++i) z[i] = 0.0;
    z[r] = 1.0;
    for (int k = r; k < n; ++k) {
      if (z[k] == 0.0) continue;
      const double* lk = &L_(0, k);
      const double zk = z[k] * l_inv_diag_[k];
      z[k] = zk;
      const int end = l_end_[k];
      for (int i = k + 1; i < end; ++i) z[i] -= zk * lk[i];
    }
    for (int c = 0; c < r; ++c) J_(r, c) = 0.0;
    for (int c = r; c < n; ++c) {
      J_(r, c) = z[c];
      if (z[c] != 0.0 && beg_[c] == c) beg_[c] = std::min(beg_[c], r);
    }
  }
  // Column c of J has nonzeros in rows beg_[c] … c only; RotateD and ComputeD use this.
  for (int c = 0; c < n; ++c) ext_[c] = c + 1;
}

// The checks of QpProblem::Validate except the finiteness of A, which PrepareConstraints
// checks while it computes the row norms; fused into few passes because Solve runs them on
// every tick. Also sets h_scale_.
bool QpSolver::InputIsValid(const QpProblemView& p) {
  const Eigen::Index n = n_;
  const Eigen::Index m = m_;
  if (p.H.rows() != n || p.H.cols() != n || p.A.rows() != m || p.A.cols() != n ||
      p.ubA.size() != m || p.lb.size() != n || p.ub.size() != n) {
    return false;
  }
  // One pass over the lower triangle and its mirror: finiteness (a NaN or an infinity makes
  // the sum non-finite), magnitude and symmetry.
  double sum = 0.0;
  double h_max = 0.0;
  double asymmetry = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) {
      const double lower = p.H(i, j);
      const double upper = p.H(j, i);
      sum += lower + upper;
      h_max = std::max(h_max, std::abs(lower));
      asymmetry = std::max(asymmetry, std::abs(lower - upper));
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) sum += p.g[j];
  if (!std::isfinite(sum) && !p.H.allFinite()) return false;
  if (!std::isfinite(sum) && !p.g.allFinite()) return false;
  h_scale_ = std::max(1.0, h_max);
  if (asymmetry > 1e-9 * h_scale_) return false;
  auto bounds_ok = [](const QpProblemView::VectorRef& lo, const QpProblemView::VectorRef& hi) {
    for (Eigen::Index i = 0; i < lo.size(); ++i) {
      // Rejects NaN on either side, lo > hi, lo = +inf and hi = −inf.
      if (!(lo[i] <= hi[i]) || lo[i] == kInf || hi[i] == -kInf) return false;
    }
    return true;
  };
  return bounds_ok(p.lbA, p.ubA) && bounds_ok(p.lb, p.ub);
}

bool QpSolver::PrepareConstraints(const QpProblemView& problem) {
  const int n = n_;
  const int m = m_;
  // The rows are used in place (a_, column-major with leading dimension lda_ ≥ m: a view of the
  // first rows of a larger problem keeps that problem's), scaled on the fly.
  a_ = problem.A.data();
  lda_ = m > 0 ? static_cast<std::ptrdiff_t>(problem.A.outerStride()) : 0;
  double* norm2 = row_inv_norm_.data();
  for (int i = 0; i < m; ++i) norm2[i] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double* aj = a_ + static_cast<std::ptrdiff_t>(j) * lda_;
    for (int i = 0; i < m; ++i) norm2[i] += aj[i] * aj[i];
  }
  for (int i = 0; i < m; ++i) {
    slot_[i] = Slot::kFree;
    if (!std::isfinite(norm2[i])) {
      // A NaN or an infinity in the row, or finite entries whose squares overflow.
      if (!problem.A.row(i).allFinite()) return false;
      const double big = problem.A.row(i).cwiseAbs().maxCoeff();
      norm2[i] = big * big * (problem.A.row(i) / big).squaredNorm();
    }
    if (norm2[i] == 0.0) {
      row_inv_norm_[i] = 0.0;
      lo_[i] = problem.lbA[i];
      hi_[i] = problem.ubA[i];
      slot_[i] = Slot::kIgnored;
      continue;
    }
    const double inv = 1.0 / std::sqrt(norm2[i]);
    row_inv_norm_[i] = inv;
    lo_[i] = problem.lbA[i] * inv;
    hi_[i] = problem.ubA[i] * inv;
  }
  for (int j = 0; j < n; ++j) {
    lo_[m + j] = problem.lb[j];
    hi_[m + j] = problem.ub[j];
    slot_[m + j] = Slot::kFree;
  }
  return true;
}

double QpSolver::NormalDot(int k, const double* v) const {
  if (k >= m_) return v[k - m_];
  const double* a = a_ + k;
  double sum = 0.0;
  for (int j = 0; j < n_; ++j) sum += a[static_cast<std::ptrdiff_t>(j) * lda_] * v[j];
  return sum * row_inv_norm_[k];
}

// out(i) = NormalDot(ws_index_[i], v) for the working set, the rows' sums interleaved (each
// in NormalDot's order, so bitwise its value) so that they do not wait for each other.
void QpSolver::WorkingSetDots(const double* v, double* out) const {
  const int q = q_;
  for (int i = 0; i < q; ++i) out[i] = 0.0;
  for (int j = 0; j < n_; ++j) {
    const double* aj = a_ + static_cast<std::ptrdiff_t>(j) * lda_;
    const double vj = v[j];
    for (int i = 0; i < q; ++i) {
      const int k = ws_index_[i];
      if (k < m_) out[i] += aj[k] * vj;
    }
  }
  for (int i = 0; i < q; ++i) {
    const int k = ws_index_[i];
    out[i] = k < m_ ? out[i] * row_inv_norm_[k] : v[k - m_];
  }
}

// d = sign · Jᵀ n_k.
void QpSolver::ComputeD(int k, double sign) {
  const int n = n_;
  double* d = d_.data();
  if (k >= m_) {
    const int row = k - m_;
    for (int c = 0; c < n; ++c) d[c] = row < ext_[c] ? sign * J_(row, c) : 0.0;
    return;
  }
  // Gather the scaled row into r_ (free here: r_ is recomputed after every ComputeD).
  double* a = r_.data();
  const double scale = sign * row_inv_norm_[k];
  for (int j = 0; j < n; ++j) a[j] = a_[k + static_cast<std::ptrdiff_t>(j) * lda_] * scale;
  for (int c = 0; c < n; ++c) {
    const double* jc = &J_(0, c);
    const int e = ext_[c];
    double sum = 0.0;
    for (int j = beg_[c]; j < e; ++j) sum += jc[j] * a[j];
    d[c] = sum;
  }
}

// Rotates d(q..n-1) onto d(q) with Givens rotations, applying them to the columns q..n-1 of J
// (an orthogonal change of basis of the null-space part J2, which leaves J2 J2ᵀ unchanged).
// Returns d(q), whose magnitude is |J2ᵀ n|, or 0 if the working set is full.
double QpSolver::RotateD() {
  const int n = n_;
  const int q = q_;
  if (q >= n) return 0.0;
  double* d = d_.data();
  // Rotate each d(k), k > q, into d(q). In this order a column k keeps nonzeros in its first
  // k + 1 rows while the working set grows, which halves the work of the first additions.
  // The rotation parameters first: h_k = |(d(q), ..., d(k))| from prefix sums of squares, so
  // that the square roots and divisions do not wait for each other (h_q = d(q) keeps its sign).
  double* cs = rot_c_.data();
  double* sn = rot_s_.data();
  {
    double h_prev = d[q];
    double sum2 = d[q] * d[q];
    for (int k = q + 1; k < n; ++k) {
      if (d[k] == 0.0) continue;
      sum2 += d[k] * d[k];
      const double h = std::sqrt(sum2);
      const double inv = 1.0 / h;
      cs[k] = h_prev * inv;
      sn[k] = d[k] * inv;
      h_prev = h;
    }
    d[q] = h_prev;
  }
  double* j0 = &J_(0, q);
  for (int k = q + 1; k < n; ++k) {
    if (d[k] == 0.0) continue;
    d[k] = 0.0;
    const double c = cs[k];
    const double s = sn[k];
    double* j1 = &J_(0, k);
    const int b = std::min(beg_[q], beg_[k]);
    const int e = std::max(ext_[q], ext_[k]);
    beg_[q] = b;
    beg_[k] = b;
    ext_[q] = e;
    ext_[k] = e;
    for (int i = b; i < e; ++i) {
      const double t0 = j0[i];
      const double t1 = j1[i];
      j0[i] = c * t0 + s * t1;
      j1[i] = c * t1 - s * t0;
    }
  }
  return d[q];
}

// out = R⁻¹ rhs for the leading q × q block of R (upper triangular).
void QpSolver::BackSolveR(int q, const double* rhs, double* out) const {
  for (int i = q - 1; i >= 0; --i) {
    double sum = rhs[i];
    for (int k = i + 1; k < q; ++k) sum -= R_(i, k) * out[k];
    out[i] = sum * r_inv_diag_[i];
  }
}

// Adds constraint k (normal sign · n_k) to the factorisation if it is linearly independent of
// the working set. Only the factors and the working-set lists change, not x or u (the callers
// update those). Returns false, changing nothing that matters, if it is dependent.
bool QpSolver::AddToWorkingSet(int k, double sign, bool equality, double multiplier) {
  if (q_ >= n_) return false;
  ComputeD(k, sign);
  const double norm_d = d_.head(n_).norm();
  const double dq = RotateD();
  if (!(std::abs(dq) > options_.linear_dependence_tolerance * norm_d)) return false;
  InstallColumn(k, sign, equality, multiplier);
  return true;
}

// Appends constraint k to the working set, with d_ = sign · Jᵀ n_k already rotated by RotateD.
void QpSolver::InstallColumn(int k, double sign, bool equality, double multiplier) {
  for (int i = 0; i <= q_; ++i) R_(i, q_) = d_[i];
  r_inv_diag_[q_] = 1.0 / d_[q_];
  ws_index_[q_] = k;
  ws_sign_[q_] = sign;
  ws_equality_[q_] = equality ? 1 : 0;
  u_[q_] = multiplier;
  slot_[k] = Slot::kActive;
  ++q_;
}

// v ← L⁻¹ v (forward substitution in axpy form), for v zero above row `first`.
void QpSolver::ForwardSolveL(double* v, int first) const {
  const int n = n_;
  for (int c = first; c < n; ++c) {
    if (v[c] == 0.0) continue;
    const double vc = v[c] * l_inv_diag_[c];
    v[c] = vc;
    const double* lc = &L_(0, c);
    const int end = l_end_[c];
    for (int i = c + 1; i < end; ++i) v[i] -= vc * lc[i];
  }
}

// v ← L⁻ᵀ v (back substitution; row c of Lᵀ is column c of L, contiguous).
void QpSolver::BackSolveLt(double* v) const {
  for (int c = n_ - 1; c >= 0; --c) {
    const double* lc = &L_(0, c);
    const int end = l_end_[c];
    double sum = v[c];
    for (int i = c + 1; i < end; ++i) sum -= lc[i] * v[i];
    v[c] = sum * l_inv_diag_[c];
  }
}

// Phases 1 and 2 of Solve for a warm start by the range-space method (qp_solver.h, "Block
// installation"): the equalities, then the warm start's inequalities at their finite sides, in
// the order of the Givens phases, as the columns of B = L⁻¹N (B_, stored by rows, so that the
// loops over its columns are independent), and R from the Cholesky factor of BᵀB. Returns false,
// having changed only scratch, when the block cannot stand in for the Givens phases: more
// candidates than variables, or a pivot of BᵀB below kBlockMinPivot of its diagonal entry (a
// constraint within an angle of 1e-2 of the span of the earlier ones, which the Givens phases
// decide on: they alone apply the dependence tolerance).
bool QpSolver::InstallWarmInBlock() {
  const int n = n_;
  const int m = m_;
  const int nc = m + n;
  int count = 0;
  for (int stage = 0; stage < 2; ++stage) {
    for (int k = 0; k < nc; ++k) {
      if (slot_[k] != Slot::kFree) continue;
      double sign = 1.0;
      if (stage == 0) {
        if (lo_[k] != hi_[k]) continue;
      } else {
        if (lo_[k] == hi_[k]) continue;  // an equality, taken in stage 0
        const QpSide side = k < m ? warm_rows_[k] : warm_bounds_[k - m];
        if (side == QpSide::kLower && std::isfinite(lo_[k])) {
          sign = 1.0;
        } else if (side == QpSide::kUpper && std::isfinite(hi_[k])) {
          sign = -1.0;
        } else {
          continue;
        }
      }
      if (count == n) return false;
      ws_index_[count] = k;
      ws_sign_[count] = sign;
      ws_equality_[count] = stage == 0 ? 1 : 0;
      ++count;
    }
  }
  const std::ptrdiff_t ld = max_vars_;
  double* B = B_.data();
  // The columns sign · n_k, then L⁻¹ applied to all of them.
  for (int j = 0; j < count; ++j) {
    const int k = ws_index_[j];
    const double sign = ws_sign_[j];
    if (k >= m) {
      for (int r = 0; r < n; ++r) B[r * ld + j] = 0.0;
      B[(k - m) * ld + j] = sign;
    } else {
      const double scale = sign * row_inv_norm_[k];
      for (int r = 0; r < n; ++r)
        B[r * ld + j] = a_[k + static_cast<std::ptrdiff_t>(r) * lda_] * scale;
    }
  }
  for (int c = 0; c < n; ++c) {
    double* bc = B + c * ld;
    const double inv = l_inv_diag_[c];
    for (int j = 0; j < count; ++j) bc[j] *= inv;
    const double* lc = &L_(0, c);
    const int end = l_end_[c];
    for (int i = c + 1; i < end; ++i) {
      const double lic = lc[i];
      if (lic == 0.0) continue;
      double* bi = B + i * ld;
      for (int j = 0; j < count; ++j) bi[j] -= lic * bc[j];
    }
  }
  // G = BᵀB (upper triangle, by rows in G_), by rank-one updates over the rows of B.
  double* G = G_.data();
  for (int i = 0; i < count; ++i) {
    for (int j = i; j < count; ++j) G[i * ld + j] = 0.0;
  }
  for (int r = 0; r < n; ++r) {
    const double* br = B + r * ld;
    for (int i = 0; i < count; ++i) {
      const double bri = br[i];
      if (bri == 0.0) continue;
      double* gi = G + i * ld;
      for (int j = i; j < count; ++j) gi[j] += bri * br[j];
    }
  }
  double* diag = rot_s_.data();  // |L⁻¹ n_k|², for the pivot test (rot_s_ is free here)
  for (int i = 0; i < count; ++i) diag[i] = G[i * ld + i];
  const double tol = options_.linear_dependence_tolerance;
  const double min_pivot = std::max(kBlockMinPivot, 1e4 * tol * tol);
  // G = RᵀR, right-looking, rows of R in place.
  for (int i = 0; i < count; ++i) {
    double* gi = G + i * ld;
    const double pivot = gi[i];
    if (!(pivot > min_pivot * diag[i])) return false;
    const double root = std::sqrt(pivot);
    const double inv = 1.0 / root;
    gi[i] = root;
    for (int j = i + 1; j < count; ++j) gi[j] *= inv;
    for (int k = i + 1; k < count; ++k) {
      const double rik = gi[k];
      double* gk = G + k * ld;
      for (int j = k; j < count; ++j) gk[j] -= rik * gi[j];
    }
  }
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i <= j; ++i) R_(i, j) = G[i * ld + j];
    r_inv_diag_[j] = 1.0 / R_(j, j);
    u_[j] = 0.0;
    slot_[ws_index_[j]] = Slot::kActive;
  }
  q_ = count;
  return true;
}

// x += H⁻¹ N c = L⁻ᵀ (B c) for the working set installed in block (c: q_ entries; z_ scratch).
void QpSolver::AddHinvN(const double* c) {
  const int n = n_;
  const int q = q_;
  const std::ptrdiff_t ld = max_vars_;
  const double* B = B_.data();
  double* z = z_.data();
  for (int r = 0; r < n; ++r) {
    const double* br = B + r * ld;
    double sum = 0.0;
    for (int j = 0; j < q; ++j) sum += br[j] * c[j];
    z[r] = sum;
  }
  BackSolveLt(z);
  double* x = x_.data();
  for (int r = 0; r < n; ++r) x[r] += z[r];
}

// J = L⁻ᵀ with no working set (from J0_ when it holds L⁻ᵀ of the current L_).
void QpSolver::ResetJ() {
  const int n = n_;
  if (j0_valid_) {
    for (int c = 0; c < n; ++c) {
      for (int i = 0; i <= c; ++i) J_(i, c) = J0_(i, c);
      for (int i = c + 1; i < n; ++i) J_(i, c) = 0.0;
      beg_[c] = beg0_[c];
      ext_[c] = c + 1;
    }
  } else {
    ComputeJ();
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i <= j; ++i) J0_(i, j) = J_(i, j);
      beg0_[j] = beg_[j];
    }
    j0_valid_ = true;
  }
  j_ready_ = true;
}

// Forms J and R for the working set installed in block, by the Givens updates of the
// constraints in their order (what the Givens phases would have built); x and u stay.
void QpSolver::EnsureJ() {
  if (j_ready_) return;
  ResetJ();
  const int old_q = q_;
  q_ = 0;
  bool lost = false;
  for (int i = 0; i < old_q; ++i) {
    // Entry i is read before AddToWorkingSet writes position q_ ≤ i.
    const int k = ws_index_[i];
    const double sign = ws_sign_[i];
    const bool equality = ws_equality_[i] != 0;
    const double multiplier = u_[i];
    slot_[k] = Slot::kFree;
    if (!AddToWorkingSet(k, sign, equality, multiplier)) {
      // Not expected (InstallWarmInBlock keeps only clearly independent sets); as in
      // Refactorize, the constraint leaves and the point is recomputed.
      if (equality) slot_[k] = Slot::kRedundant;
      lost = true;
    }
  }
  if (lost) ComputeWorkingSetPoint();
}

// Removes the constraint at working-set position `position` and restores R to triangular form
// with Givens rotations (applied to the matching columns of J).
void QpSolver::DropFromWorkingSet(int position) {
  slot_[ws_index_[position]] = Slot::kFree;
  for (int c = position; c + 1 < q_; ++c) {
    for (int i = 0; i <= c + 1; ++i) R_(i, c) = R_(i, c + 1);
    ws_index_[c] = ws_index_[c + 1];
    ws_sign_[c] = ws_sign_[c + 1];
    ws_equality_[c] = ws_equality_[c + 1];
    u_[c] = u_[c + 1];
  }
  --q_;
  for (int c = position; c < q_; ++c) {
    const double a = R_(c, c);
    const double b = R_(c + 1, c);
    if (b == 0.0) {
      r_inv_diag_[c] = 1.0 / a;
      continue;
    }
    const double h = std::sqrt(a * a + b * b);
    const double cs = a / h;
    const double sn = b / h;
    R_(c, c) = h;
    r_inv_diag_[c] = 1.0 / h;
    R_(c + 1, c) = 0.0;
    for (int j = c + 1; j < q_; ++j) {
      const double t0 = R_(c, j);
      const double t1 = R_(c + 1, j);
      R_(c, j) = cs * t0 + sn * t1;
      R_(c + 1, j) = cs * t1 - sn * t0;
    }
    double* j0 = &J_(0, c);
    double* j1 = &J_(0, c + 1);
    const int first = std::min(beg_[c], beg_[c + 1]);
    const int e = std::max(ext_[c], ext_[c + 1]);
    beg_[c] = first;
    beg_[c + 1] = first;
    ext_[c] = e;
    ext_[c + 1] = e;
    for (int i = first; i < e; ++i) {
      const double t0 = j0[i];
      const double t1 = j1[i];
      j0[i] = cs * t0 + sn * t1;
      j1[i] = cs * t1 - sn * t0;
    }
  }
}

// x and u for the working set held as equalities: with w = b − Nᵀ x_unc, Rᵀ y = w,
// x = x_unc + J1 y and u = R⁻¹ y (since H⁻¹N = J1 R and NᵀH⁻¹N = RᵀR).
void QpSolver::ComputeWorkingSetPoint() {
  const int n = n_;
  const int q = q_;
  double* w = w_.data();
  double* dots = z_.data();  // n_kᵀ x_unc, then n_kᵀ x (free until AddHinvN)
  if (j_ready_) WorkingSetDots(x_unc_.data(), dots);
  if (!j_ready_) {
    // Block installation: sign · n_kᵀ x_unc = −(column of B)ᵀ L⁻¹g, by rows of B.
    const std::ptrdiff_t ld = max_vars_;
    const double* B = B_.data();
    const double* t = t_unc_.data();
    for (int i = 0; i < q; ++i) w[i] = 0.0;
    for (int r = 0; r < n; ++r) {
      const double* br = B + r * ld;
      const double tr = t[r];
      for (int i = 0; i < q; ++i) w[i] += br[i] * tr;
    }
  }
  for (int i = 0; i < q; ++i) {
    const int k = ws_index_[i];
    const double sign = ws_sign_[i];
    const double b = sign > 0.0 ? lo_[k] : -hi_[k];
    double sum = j_ready_ ? b - sign * dots[i] : b + w[i];
    for (int j = 0; j < i; ++j) sum -= R_(j, i) * w[j];
    w[i] = sum * r_inv_diag_[i];  // forward substitution in place: w becomes y
  }
  double* x = x_.data();
  for (int j = 0; j < n; ++j) x[j] = x_unc_[j];
  if (j_ready_) {
    for (int i = 0; i < q; ++i) {
      const double* ji = &J_(0, i);
      const double yi = w[i];
      const int e = ext_[i];
      for (int j = beg_[i]; j < e; ++j) x[j] += ji[j] * yi;
    }
    BackSolveR(q, w, u_.data());
  } else {
    // Block installation: u = R⁻¹ y first, then x = x_unc + H⁻¹N u (J1 y = L⁻ᵀ B R⁻¹ y).
    BackSolveR(q, w, u_.data());
    AddHinvN(u_.data());
  }
  // One step of iterative refinement: when |x_unc| ≫ |x| (an ill-conditioned or regularised H)
  // x = x_unc + J1 y loses digits to cancellation. The correction for the residuals
  // w = b − Nᵀx of the working set is computed the same way from small numbers.
  if (q == 0) return;
  WorkingSetDots(x, dots);
  double* y = r_.data();
  for (int i = 0; i < q; ++i) {
    const int k = ws_index_[i];
    const double sign = ws_sign_[i];
    const double b = sign > 0.0 ? lo_[k] : -hi_[k];
    double sum = b - sign * dots[i];
    for (int j = 0; j < i; ++j) sum -= R_(j, i) * y[j];
    y[i] = sum * r_inv_diag_[i];
  }
  if (j_ready_) {
    for (int i = 0; i < q; ++i) {
      const double* ji = &J_(0, i);
      const double yi = y[i];
      const int e = ext_[i];
      for (int j = beg_[i]; j < e; ++j) x[j] += ji[j] * yi;
    }
    BackSolveR(q, y, w);
  } else {
    BackSolveR(q, y, w);
    AddHinvN(w);
  }
  for (int i = 0; i < q; ++i) u_[i] += w[i];
}

// Makes the working set dual feasible: while an inequality multiplier is negative, drops the
// most negative one and recomputes the point.
void QpSolver::MakeDualFeasible() {
  for (;;) {
    int worst = -1;
    double worst_u = 0.0;
    for (int i = 0; i < q_; ++i) {
      if (!ws_equality_[i] && u_[i] < worst_u) {
        worst_u = u_[i];
        worst = i;
      }
    }
    if (worst < 0) return;
    EnsureJ();
    DropFromWorkingSet(worst);
    ComputeWorkingSetPoint();
  }
}

// Whether every equality found dependent on the working set holds at x.
bool QpSolver::RedundantEqualitiesHold() const {
  const double tol = options_.feasibility_tolerance;
  for (int k = 0; k < m_ + n_; ++k) {
    if (slot_[k] != Slot::kRedundant) continue;
    const double v = NormalDot(k, x_.data());
    if (std::abs(v - lo_[k]) > tol * (1.0 + std::abs(lo_[k]))) return false;
  }
  return true;
}

// Rebuilds the factors of the working set from scratch, undoing the round-off of every update
// since the solve began: J from the Cholesky factor, R by adding the working set again in its
// order (a constraint now found dependent leaves it: an inequality becomes free, an equality
// redundant), then the exact working-set point and multipliers, made dual feasible.
void QpSolver::Refactorize() {
  ComputeJ();
  j_ready_ = true;
  const int old_q = q_;
  q_ = 0;
  for (int i = 0; i < old_q; ++i) {
    // Entry i is read before AddToWorkingSet writes position q_ ≤ i.
    const int k = ws_index_[i];
    const double sign = ws_sign_[i];
    const bool equality = ws_equality_[i] != 0;
    slot_[k] = Slot::kFree;
    if (!AddToWorkingSet(k, sign, equality, 0.0) && equality) slot_[k] = Slot::kRedundant;
  }
  ComputeWorkingSetPoint();
  MakeDualFeasible();
}

// The unboundedness test of qp_solver.h on the current (regularised, optimal) working set.
bool QpSolver::IsUnbounded(const QpProblemView& problem) {
  EnsureJ();
  const int n = n_;
  const int q = q_;
  const double eps = options_.regularization * h_scale_;
  const double* x = x_.data();
  double x2 = 0.0;
  for (int j = 0; j < n; ++j) x2 += x[j] * x[j];
  if (!(x2 > 0.0)) return false;
  // z = Zᵀx with Z = J's columns q..n-1 (column c is nonzero in its first ext_[c] rows).
  double* z = w_.data();
  double z2 = 0.0;
  for (int c = q; c < n; ++c) {
    const double* jc = &J_(0, c);
    double sum = 0.0;
    for (int i = beg_[c]; i < ext_[c]; ++i) sum += jc[i] * x[i];
    z[c] = sum;
    z2 += sum * sum;
  }
  if (!(eps * z2 >= kUnboundedElasticity * x2)) return false;
  // Candidate directions, from x: d = Z Zᵀx, then power steps d ← Z Zᵀ d, which keep the null
  // directions of the reduced Hessian and shrink one of curvature λ by ε / (λ + ε) per step (a
  // direction of curvature near ε, bounded but far, may be mixed in and meet a constraint).
  // If none certifies, the same over all of J (J Jᵀ = (H + εI)⁻¹, so the steps converge to
  // H's own null space, whatever the working set): the regularised x may lie along a direction
  // of the working set's null space that is bounded further out while H has an unbounded one.
  double* d = d_.data();
  for (int family = 0; family < 2; ++family) {
    const int first = family == 0 ? q : 0;
    if (family == 1 && q == 0) break;  // the same family again
    for (int j = 0; j < n; ++j) d[j] = x[j];
    for (int step = 0; step < kUnboundedPowerSteps; ++step) {
      z2 = 0.0;
      for (int c = first; c < n; ++c) {
        const double* jc = &J_(0, c);
        double sum = 0.0;
        for (int i = beg_[c]; i < ext_[c]; ++i) sum += jc[i] * d[i];
        z[c] = sum;
        z2 += sum * sum;
      }
      if (!(z2 > 0.0) || !std::isfinite(z2)) break;
      const double z_scale = 1.0 / std::sqrt(z2);
      for (int j = 0; j < n; ++j) d[j] = 0.0;
      for (int c = first; c < n; ++c) {
        const double* jc = &J_(0, c);
        const double zc = z[c] * z_scale;
        for (int i = beg_[c]; i < ext_[c]; ++i) d[i] += jc[i] * zc;
      }
      if (IsRecessionOfDecrease(problem, eps)) return true;
    }
  }
  return false;
}

// Whether d_ (n entries) certifies unboundedness (see qp_solver.h): curvature dᵀHd ≤ ε |d|²,
// slope (Hx + g)ᵀd = xᵀ(Hd) + gᵀd < 0, and no finite side of any constraint approached by more
// than kRecessionTolerance · |d|.
bool QpSolver::IsRecessionOfDecrease(const QpProblemView& problem, double eps) const {
  const int n = n_;
  const double* d = d_.data();
  const double* x = x_.data();
  double d2 = 0.0;
  for (int j = 0; j < n; ++j) d2 += d[j] * d[j];
  if (!(d2 > 0.0) || !std::isfinite(d2)) return false;
  double curvature = 0.0;
  double slope = 0.0;
  for (int j = 0; j < n; ++j) {
    const double* hj = problem.H.col(j).data();
    double hd = 0.0;
    for (int i = 0; i < n; ++i) hd += hj[i] * d[i];
    curvature += d[j] * hd;
    slope += x[j] * hd + problem.g[j] * d[j];
  }
  if (!(curvature <= eps * d2) || !(slope < 0.0)) return false;
  const double reach = kRecessionTolerance * std::sqrt(d2);
  for (int k = 0; k < m_ + n; ++k) {
    if (slot_[k] == Slot::kIgnored) continue;
    const double v = NormalDot(k, d);
    if ((std::isfinite(lo_[k]) && v < -reach) || (std::isfinite(hi_[k]) && v > reach)) {
      return false;
    }
  }
  return true;
}

// The free constraint with the largest relative violation, or -1 if none exceeds the
// tolerance. *sign is +1 for a violated lower side, -1 for an upper side.
int QpSolver::FindMostViolated(double* sign) {
  const double tol = options_.feasibility_tolerance;
  const int n = n_;
  const int m = m_;
  const int nc = m + n;
  // ax_ = A x, by columns of A (contiguous), then scaled row by row.
  double* ax = ax_.data();
  for (int i = 0; i < m; ++i) ax[i] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double* aj = a_ + static_cast<std::ptrdiff_t>(j) * lda_;
    const double xj = x_[j];
    for (int i = 0; i < m; ++i) ax[i] += aj[i] * xj;
  }
  int best = -1;
  double best_violation = 0.0;
  for (int k = 0; k < nc; ++k) {
    if (slot_[k] != Slot::kFree) continue;
    const double v = k < m ? ax[k] * row_inv_norm_[k] : x_[k - m];
    const double lo = lo_[k];
    const double hi = hi_[k];
    if (v < lo) {
      const double rel = (lo - v) / (1.0 + std::abs(lo));
      if (rel > tol && rel > best_violation) {
        best_violation = rel;
        best = k;
        *sign = 1.0;
      }
    } else if (v > hi) {
      const double rel = (v - hi) / (1.0 + std::abs(hi));
      if (rel > tol && rel > best_violation) {
        best_violation = rel;
        best = k;
        *sign = -1.0;
      }
    }
  }
  return best;
}

void QpSolver::ClearOutputs() {
  x_.head(n_).setZero();
  y_rows_.head(m_).setZero();
  y_bounds_.head(n_).setZero();
  active_set_.rows.assign(m_, QpSide::kInactive);
  active_set_.bounds.assign(n_, QpSide::kInactive);
  q_ = 0;
}

void QpSolver::FinishOutputs(const QpProblemView& problem, QpResult* result, bool keep_point) {
  const int n = n_;
  const int m = m_;
  if (keep_point && !x_.head(n).allFinite()) keep_point = false;
  if (!keep_point) {
    ClearOutputs();
    result->objective = 0.0;
    result->num_active = 0;
    return;
  }
  y_rows_.head(m).setZero();
  y_bounds_.head(n).setZero();
  active_set_.rows.assign(m, QpSide::kInactive);
  active_set_.bounds.assign(n, QpSide::kInactive);
  for (int i = 0; i < m; ++i) {
    if (problem.lbA[i] == problem.ubA[i]) active_set_.rows[i] = QpSide::kEquality;
  }
  for (int j = 0; j < n; ++j) {
    if (problem.lb[j] == problem.ub[j]) active_set_.bounds[j] = QpSide::kEquality;
  }
  for (int i = 0; i < q_; ++i) {
    const int k = ws_index_[i];
    const double y = ws_sign_[i] * u_[i];
    const QpSide side = ws_equality_[i]     ? QpSide::kEquality
                        : ws_sign_[i] > 0.0 ? QpSide::kLower
                                            : QpSide::kUpper;
    if (k < m) {
      y_rows_[k] = y * row_inv_norm_[k];
      active_set_.rows[k] = side;
    } else {
      y_bounds_[k - m] = y;
      active_set_.bounds[k - m] = side;
    }
  }
  hx_.head(n).noalias() = problem.H * x_.head(n);
  result->objective = 0.5 * x_.head(n).dot(hx_.head(n)) + problem.g.dot(x_.head(n));
  result->num_active = q_;
  if (!std::isfinite(result->objective) || !y_rows_.head(m).allFinite() ||
      !y_bounds_.head(n).allFinite()) {
    ClearOutputs();
    result->objective = 0.0;
    result->num_active = 0;
  }
}

void QpSolver::MarkConflict(int p, double sign, double r_tol, bool equalities) {
  conflict_.rows.assign(m_, QpSide::kInactive);
  conflict_.bounds.assign(n_, QpSide::kInactive);
  auto mark = [this](int k, QpSide side) {
    if (k < m_) {
      conflict_.rows[k] = side;
    } else {
      conflict_.bounds[k - m_] = side;
    }
  };
  if (p >= 0) mark(p, sign > 0.0 ? QpSide::kLower : QpSide::kUpper);
  for (int i = 0; i < q_ && (equalities || r_tol >= 0.0); ++i) {
    const bool in_ray = equalities ? ws_equality_[i] != 0 : std::abs(r_[i]) > r_tol;
    if (!in_ray) continue;
    mark(ws_index_[i], ws_equality_[i]     ? QpSide::kEquality
                       : ws_sign_[i] > 0.0 ? QpSide::kLower
                                           : QpSide::kUpper);
  }
  if (equalities) {
    for (int k = 0; k < m_ + n_; ++k) {
      if (slot_[k] == Slot::kRedundant) mark(k, QpSide::kEquality);
    }
  }
}

QpResult QpSolver::Solve(const QpProblemView& problem, const QpWarmStart* warm_start) {
  QpResult result;
  const int n = problem.num_vars();
  const int m = problem.num_rows();
  conflict_.rows.clear();
  conflict_.bounds.clear();
  if (n < 1 || n > max_vars_ || m > max_rows_) {
    n_ = 0;
    m_ = 0;
    ClearOutputs();
    result.status = QpStatus::kInvalidInput;
    return result;
  }
  n_ = n;
  m_ = m;
  q_ = 0;

  // Copy the warm start first: it may alias active_set_, which ClearOutputs overwrites.
  const bool use_warm = warm_start != nullptr &&
                        warm_start->rows.size() == static_cast<std::size_t>(m) &&
                        warm_start->bounds.size() == static_cast<std::size_t>(n);
  if (use_warm) {
    warm_rows_.assign(warm_start->rows.begin(), warm_start->rows.end());
    warm_bounds_.assign(warm_start->bounds.begin(), warm_start->bounds.end());
  }

  if (!InputIsValid(problem) || !PrepareConstraints(problem)) {
    ClearOutputs();
    result.status = QpStatus::kInvalidInput;
    return result;
  }
  j_ready_ = !(options_.install_in_block && use_warm);
  if (!Factorize(problem, &result)) {
    ClearOutputs();
    result.status = QpStatus::kNotConvex;
    return result;
  }

  // Unconstrained minimum x_unc = −H⁻¹ g = −J Jᵀ g, or −L⁻ᵀ L⁻¹ g while J is not formed.
  auto unconstrained_minimum = [&]() {
    if (!j_ready_) {
      double* t = t_unc_.data();
      for (int j = 0; j < n; ++j) t[j] = problem.g[j];
      ForwardSolveL(t, 0);  // L⁻¹g, kept for ComputeWorkingSetPoint
      double* xu = x_unc_.data();
      for (int j = 0; j < n; ++j) xu[j] = -t[j];
      BackSolveLt(xu);
    } else {
      double* t = w_.data();
      for (int c = 0; c < n; ++c) {
        const double* jc = &J_(0, c);
        double sum = 0.0;
        for (int i = beg_[c]; i <= c; ++i) sum += jc[i] * problem.g[i];
        t[c] = sum;
      }
      x_unc_.head(n).setZero();
      for (int c = 0; c < n; ++c) {
        const double* jc = &J_(0, c);
        for (int i = beg_[c]; i <= c; ++i) x_unc_[i] -= jc[i] * t[c];
      }
    }
    x_.head(n) = x_unc_.head(n);
  };
  unconstrained_minimum();

  const double tol = options_.feasibility_tolerance;
  auto finish = [&](QpStatus status) {
    result.status = status;
    FinishOutputs(problem, &result, true);
    return result;
  };

  // All-zero rows: 0 must lie within their bounds.
  for (int i = 0; i < m; ++i) {
    if (slot_[i] != Slot::kIgnored) continue;
    if (lo_[i] > tol * (1.0 + std::abs(lo_[i])) || hi_[i] < -tol * (1.0 + std::abs(hi_[i]))) {
      MarkConflict(i, lo_[i] > 0.0 ? 1.0 : -1.0, -1.0, false);
      return finish(QpStatus::kInfeasible);
    }
  }

  // Phase 1: equalities (rows, then fixed variables). Dependent ones are checked later.
  // Phase 2: the warm start's inequalities, as if they were equalities.
  const int nc = m + n;
  bool has_redundant = false;
  if (!j_ready_ && !InstallWarmInBlock()) {
    // The Givens phases below instead, exactly as without block installation.
    ResetJ();
    unconstrained_minimum();
  }
  for (int k = 0; k < nc && j_ready_; ++k) {
    if (slot_[k] != Slot::kFree || lo_[k] != hi_[k]) continue;
    if (!AddToWorkingSet(k, 1.0, true, 0.0)) {
      slot_[k] = Slot::kRedundant;
      has_redundant = true;
    }
  }
  if (use_warm && j_ready_) {
    for (int k = 0; k < nc && q_ < n; ++k) {
      if (slot_[k] != Slot::kFree) continue;
      const QpSide side = k < m ? warm_rows_[k] : warm_bounds_[k - m];
      if (side == QpSide::kLower && std::isfinite(lo_[k])) {
        AddToWorkingSet(k, 1.0, false, 0.0);
      } else if (side == QpSide::kUpper && std::isfinite(hi_[k])) {
        AddToWorkingSet(k, -1.0, false, 0.0);
      }
    }
  }
  if (q_ > 0) ComputeWorkingSetPoint();
  // Make the start dual feasible: drop the most negative inequality multiplier until none is.
  MakeDualFeasible();
  result.initial_active = q_;
  // Dependent equalities must hold at the minimiser over the independent ones.
  if (has_redundant && !RedundantEqualitiesHold()) {
    MarkConflict(-1, 1.0, 0.0, true);
    return finish(QpStatus::kInfeasible);
  }

  // Phase 3: the dual iterations.
  bool point_is_exact = true;  // x, u recomputed from the factors since the last step
  bool factors_fresh = true;   // no working-set change since the factors were built
  for (;;) {
    double sign = 1.0;
    const int p = FindMostViolated(&sign);
    if (p < 0) {
      if (point_is_exact) {
        if (result.regularized && IsUnbounded(problem)) return finish(QpStatus::kUnbounded);
        return finish(QpStatus::kOptimal);
      }
      // Remove the drift of the incremental updates, then check once more.
      ComputeWorkingSetPoint();
      point_is_exact = true;
      continue;
    }
    point_is_exact = false;
    const double b = sign > 0.0 ? lo_[p] : -hi_[p];
    double u_p = 0.0;
    for (;;) {
      if (result.iterations >= options_.max_iterations) {
        return finish(QpStatus::kMaxIterations);
      }
      ++result.iterations;
      EnsureJ();
      ComputeD(p, sign);
      const double norm_d = d_.head(n).norm();
      const double dq = RotateD();
      BackSolveR(q_, d_.data(), r_.data());
      double r_max = 0.0;
      for (int i = 0; i < q_; ++i) r_max = std::max(r_max, std::abs(r_[i]));
      const double r_tol = kRatioTolerance * r_max;
      // Partial (dual) step: the first inequality multiplier to reach zero.
      double t1 = kInf;
      int blocking = -1;
      for (int i = 0; i < q_; ++i) {
        if (ws_equality_[i] || !(r_[i] > r_tol)) continue;
        const double ratio = u_[i] / r_[i];
        if (ratio < t1) {
          t1 = ratio;
          blocking = i;
        }
      }
      // Full (primal) step: the step that satisfies constraint p.
      const bool dependent =
          q_ >= n || !(std::abs(dq) > options_.linear_dependence_tolerance * norm_d);
      const double violation = sign * NormalDot(p, x_.data()) - b;
      const double t2 = dependent ? kInf : std::max(0.0, -violation / (dq * dq));
      if (dependent && blocking < 0) {
        if (factors_fresh) {
          MarkConflict(p, sign, r_tol, false);
          return finish(QpStatus::kInfeasible);
        }
        // Confirm on fresh factors and the exact point (see qp_solver.h) before the verdict.
        Refactorize();
        if (!RedundantEqualitiesHold()) {
          MarkConflict(-1, 1.0, 0.0, true);
          return finish(QpStatus::kInfeasible);
        }
        factors_fresh = true;
        point_is_exact = true;
        break;
      }
      const double t = std::min(t1, t2);
      if (!dependent) {
        const double step = t * dq;
        const double* jq = &J_(0, q_);
        const int e = ext_[q_];
        for (int j = beg_[q_]; j < e; ++j) x_[j] += step * jq[j];
      }
      for (int i = 0; i < q_; ++i) u_[i] -= t * r_[i];
      u_p += t;
      factors_fresh = false;
      if (!dependent && t2 <= t1) {
        InstallColumn(p, sign, false, u_p);
        break;
      }
      u_[blocking] = 0.0;
      DropFromWorkingSet(blocking);
    }
  }
}

}  // namespace reflex::ik::qp
