#pragma once

/// @file
/// A dense, allocation-free, warm-startable solver for small strictly convex QPs (QpProblem).
///
/// Algorithm: the dual active-set method of D. Goldfarb and A. Idnani, "A numerically stable
/// dual method for solving strictly convex quadratic programs", Mathematical Programming 27
/// (1983) 1–33, with their factor updates. H = L Lᵀ is factored once per solve; the solver keeps
/// J = L⁻ᵀ Q and the upper-triangular R of L⁻¹ N = Q [R; 0] (N = the normals of the working
/// set), and updates both with Givens rotations when a constraint enters or leaves. The method
/// starts at the unconstrained minimum −H⁻¹g and adds violated constraints one at a time,
/// keeping the multipliers of the working set dual feasible; the primal objective grows
/// monotonically, and a violated constraint that no step can satisfy proves infeasibility.
///
/// Block installation (QpSolverOptions::install_in_block, the default): a warm start's working
/// set (the equalities, then the warm start's constraints) is known before the first iteration,
/// so it is not added by Givens updates of J one constraint at a time. The solver forms
/// B = L⁻¹N for all of it at once and R from the Cholesky factor of BᵀB = NᵀH⁻¹N (the R of
/// B's QR, up to round-off), and computes the working-set point by the range-space formulas
/// u = R⁻¹R⁻ᵀ(b − Nᵀx_unc), x = x_unc + L⁻ᵀ B u (then the refinement step below), with
/// triangular solves only: a warm start that is already optimal never forms L⁻ᵀ nor J. J and R
/// are built by the Givens updates only when a dual iteration, a drop or the unboundedness test
/// needs them. The block is used only when each constraint makes an angle of at least 1e-2 with
/// the span of the earlier ones (a pivot of BᵀB of at least 1e-4 of its diagonal entry), so that
/// the normal equations lose no more than about 1e4 ε; otherwise, and for cold starts, the
/// Givens updates install the working set as before, with the dependence tolerance below.
///
/// Whenever the point is recomputed from the factors (after the warm start and before declaring
/// optimality) one step of iterative refinement restores the digits that x = −H⁻¹g + … loses
/// to cancellation when H is ill-conditioned or regularised.
///
/// Two-sided rows and bounds: each row lbA ≤ aᵀx ≤ ubA (and each bound) is one constraint that
/// may enter the working set at its lower side (normal +a, aᵀx ≥ lbA) or its upper side (normal
/// −a, −aᵀx ≥ −ubA), never both. Rows with lbA == ubA (bounds with lb == ub) are equalities:
/// they are put in the working set first, with a multiplier of free sign, and never leave it;
/// an equality linearly dependent on earlier equalities is skipped if consistent (|residual| ≤
/// feasibility tolerance) and makes the problem infeasible otherwise. Rows are normalised to unit
/// Euclidean norm internally, so badly scaled rows (1e-6 … 1e6) behave like well scaled ones; an
/// all-zero row is ignored when its bounds contain 0 and makes the problem infeasible otherwise.
///
/// Warm start: the constraints of a given active set (e.g. the previous tick's) are installed as
/// equalities after the true equalities, skipping those that are linearly dependent on the
/// working set or whose side is an infinite bound. The working-set minimiser and multipliers are
/// then computed; while an inequality multiplier is negative, the most negative one is dropped
/// and the point recomputed. The result is dual feasible, which is all the dual method needs, so
/// a wrong or stale warm start (even from an infeasible problem) costs iterations, never
/// correctness.
///
/// Semidefinite H: if a Cholesky pivot of H falls below `regularization · s` (s = max(1,
/// max|H_ij|)), the solver checks that H + convexity_tolerance · s · I is positive definite
/// (Sylvester's law of inertia: otherwise H has an eigenvalue below −convexity_tolerance · s and
/// the status is kNotConvex) and then solves with H + regularization · s · I. QpResult::regularized
/// says so; the solution then carries a stationarity error of about regularization · s · |x|.
///
/// Unboundedness: only a semidefinite H can leave the objective unbounded below, and the
/// regularised problem always has a minimiser, however far (H = 0, g ≠ 0 and no bound gives
/// x = −g / (regularization · s)). So when a regularised solve is about to be declared optimal,
/// the solver measures how much of x the regularisation carries: with ε = regularization · s and
/// Z the null-space part of the factors (the directions the working set leaves free), the
/// elasticity e = ε |Zᵀx|² / |x|² (in [0, 1]: −(ε / |x|²) xᵀ ∂x/∂ε) is 1 when x only exists
/// because of the shift and ≈ 0 when the problem fixes x. If e ≥ ½, the direction d = Z Zᵀ x
/// (then up to 19 power steps d ← Z Zᵀ d, which filter out directions of curvature near ε) is
/// checked as a certificate: curvature dᵀHd ≤ ε |d|² (no more than the shift, the solver's own
/// zero of curvature), slope (Hx + g)ᵀd < 0, and d a recession direction of every constraint
/// (no finite side it approaches, to 1e-8 of |d| on the unit-norm rows). Then the objective
/// decreases along d at least to twice the distance the returned x lies at, and the status is
/// kUnbounded; otherwise kOptimal, with the regularisation error described below (a limitation:
/// when several directions of curvature far below ε exist and only some of them are recession
/// directions, d mixes them and the certificate can fail). The check costs O(n² + mn) per step
/// and runs only on regularised solves that are about to end optimal with e ≥ ½.
///
/// Infeasibility verdicts are taken on fresh factors: the dual method decides "infeasible"
/// when the violated constraint is linearly dependent on the working set and no multiplier can
/// be dropped — a test on J, R and x, which the Givens updates and the incremental steps of x
/// make drift on ill-conditioned problems (κ(H) ≈ 1e10, many dependent active constraints).
/// So before the verdict the solver rebuilds J from the Cholesky factor and R by adding the
/// working set again, recomputes the working-set point and multipliers (dropping negative
/// ones), and resumes the iterations; only a verdict reached with no working-set change since
/// that rebuild is returned. With exact factors the verdict is a Farkas certificate: the
/// violated normal is a combination N r of the working set with r ≤ 0 on its inequalities,
/// and the violation at the exact working-set point is bᵀλ > 0 for the dual ray λ = (1, −r).
/// The rebuild costs O(n³) and runs only when infeasibility is about to be declared.
///
/// Multiplier sign convention (as qpOASES): at a solution Hx + g = Aᵀ y_rows + y_bounds, with
/// y > 0 when the lower side is active, y < 0 when the upper side is active, and any sign on an
/// equality.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ik/qp/qp_problem.h"

namespace reflex::ik::qp {

/// Outcome of QpSolver::Solve.
enum class QpStatus {
  kOptimal,        ///< x is optimal within the tolerances.
  kInfeasible,     ///< The constraints have no common point (within the tolerances).
  kMaxIterations,  ///< QpSolverOptions::max_iterations reached first.
  kNotConvex,      ///< H has an eigenvalue below −convexity_tolerance · max(1, max|H_ij|).
  kInvalidInput,   ///< QpProblem::Validate fails, n < 1, or the sizes exceed the reserved ones.
  kUnbounded,      ///< The objective decreases without bound on the feasible set (see the file
                   ///< comment, "Unboundedness"). Appended last: the values above are recorded.
};

/// A short lower-case name for @p status, e.g. "optimal", "infeasible".
const char* ToString(QpStatus status);

/// Where a row or bound stands in an active set.
enum class QpSide : std::int8_t {
  kInactive = 0,  ///< Not in the working set.
  kLower = 1,     ///< Active at its lower side (aᵀx = lbA, multiplier ≥ 0).
  kUpper = 2,     ///< Active at its upper side (aᵀx = ubA, multiplier ≤ 0).
  kEquality = 3,  ///< lbA == ubA (lb == ub): always active, multiplier of any sign.
};

/// An active set: one entry per row of A and one per variable bound. The solver's final active
/// set has this type, and so has the warm start given to Solve.
struct QpWarmStart {
  std::vector<QpSide> rows;    ///< m entries.
  std::vector<QpSide> bounds;  ///< n entries.
};

/// Options of QpSolver. The tolerances are relative as documented per member.
struct QpSolverOptions {
  /// Cap on the dual iterations (each one adds or drops one constraint) of one Solve.
  int max_iterations = 1000;
  /// A row is violated when its normalised violation (rows scaled to unit norm) exceeds
  /// feasibility_tolerance · (1 + |normalised bound|). Also the consistency test of dependent
  /// equalities and of all-zero rows.
  double feasibility_tolerance = 1e-10;
  /// A constraint whose normal n has |part of L⁻¹n orthogonal to the working set| ≤
  /// linear_dependence_tolerance · |L⁻¹n| is treated as linearly dependent on the working set.
  double linear_dependence_tolerance = 1e-10;
  /// H is not convex if λ_min(H) < −convexity_tolerance · max(1, max|H_ij|).
  double convexity_tolerance = 1e-11;
  /// Shift (relative to max(1, max|H_ij|)) added to a (nearly) singular H. Must exceed
  /// convexity_tolerance so that the shifted H is positive definite.
  double regularization = 1e-10;
  /// Install a warm start's working set in one block and form J only when needed (see the file
  /// comment, "Block installation"). false: one Givens update of J = L⁻ᵀ per constraint, as a
  /// cold start adds them; the same statuses, iterations and active sets, solutions equal to
  /// round-off (benchmarked side by side in qp_solver_benchmark, BM_BlockInstallRatio).
  bool install_in_block = true;

  /// Ceres-style check: max_iterations ≥ 0, tolerances finite and positive, regularization >
  /// convexity_tolerance.
  /// @param error if not null and the options are invalid, receives the reason.
  bool IsValid(std::string* error) const;
};

/// Summary of one Solve. The solution itself is read through the QpSolver accessors.
struct [[nodiscard]] QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  /// Dual iterations (constraint additions and drops). Equalities and warm-start constraints
  /// installed before the first iteration are counted in initial_active, not here.
  int iterations = 0;
  /// ½ xᵀHx + gᵀx at the returned x (the original H, even when regularized). 0 if x = 0 was
  /// returned for invalid input.
  double objective = 0.0;
  int initial_active = 0;    ///< Constraints in the working set before the first iteration.
  int num_active = 0;        ///< Constraints in the final working set.
  bool regularized = false;  ///< True if H was shifted (see the file comment).

  bool ok() const { return status == QpStatus::kOptimal; }
};

/// The four KKT residuals of a candidate (x, y), each relative and ≥ 0; see
/// ComputeKktResiduals for the exact definitions.
struct KktResiduals {
  double stationarity = 0.0;
  double primal_feasibility = 0.0;
  double dual_feasibility = 0.0;
  double complementarity = 0.0;

  /// The largest of the four.
  double Max() const;
};

/// KKT residuals of (x, y_rows, y_bounds) for @p problem, with the sign convention of the file
/// comment (Hx + g = Aᵀ y_rows + y_bounds, y ≥ 0 on active lower sides, ≤ 0 on upper sides).
/// Let S = max(1, |Hx|∞, |g|∞, max_i |y_i| |A_i|∞, |y_bounds|∞) and, for a row i,
/// D_i = max(|A_i|∞ · max(1, |x|∞), |finite bounds of i|) (1 if that is 0); bounds are rows e_jᵀ.
///  - stationarity = |Hx + g − Aᵀy_rows − y_bounds|∞ / S;
///  - primal_feasibility = max_i max(lbA_i − a_iᵀx, a_iᵀx − ubA_i, 0) / D_i;
///  - dual_feasibility = max_i |y_i| |A_i|∞ / S over multipliers whose sign points at an
///    infinite side (y_i > 0 with lbA_i = −inf, y_i < 0 with ubA_i = +inf);
///  - complementarity = max_i (|y_i| |A_i|∞ / S) · (|slack of the side y_i points at| / D_i).
/// Allocates temporaries; meant for tests and diagnostics, not for the control tick.
/// @pre problem.Validate(nullptr), x has n entries, y_rows m, y_bounds n.
KktResiduals ComputeKktResiduals(const QpProblemView& problem,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                                 const Eigen::Ref<const Eigen::VectorXd>& y_bounds);

/// Solves QpProblem instances of up to the reserved sizes; see the file comment for the method.
///
/// Memory: the constructor (or Reserve) allocates every workspace; Solve performs no heap
/// allocation, throws nothing and does no I/O, for any problem within the reserved sizes.
///
/// Results: after Solve, x(), y_rows(), y_bounds() and active_set() describe the returned point.
/// They are always finite. On kOptimal, x is the optimum. On kInfeasible or kMaxIterations, x is
/// the last iterate (the minimiser over the working set at that moment), the multipliers and
/// active set are those of that working set. On kUnbounded, x is the regularised minimiser, a
/// feasible point far along a direction of unbounded decrease, with its multipliers. On
/// kInvalidInput or kNotConvex, x = 0, the multipliers are 0 and the active set is empty (all
/// kInactive, sized as the problem when the sizes fit).
///
/// Not thread-safe: one solver per thread.
class QpSolver {
 public:
  /// Reserves workspaces for up to @p max_vars variables and @p max_rows rows.
  /// @throws std::exception if max_vars < 1, max_rows < 0 or the options are invalid.
  QpSolver(int max_vars, int max_rows, const QpSolverOptions& options = {});

  /// Grows (never shrinks) the reserved sizes. Allocates.
  /// @throws std::exception if max_vars < 1 or max_rows < 0.
  void Reserve(int max_vars, int max_rows);

  /// Solves @p problem.
  /// @param problem the QP; its sizes must fit the reserved ones (else kInvalidInput).
  /// @param warm_start an active set to start from, typically `&solver.active_set()` or a copy
  ///   of it from the previous tick; nullptr for a cold start. It is ignored if its sizes differ
  ///   from the problem's, and it may be any active set at all: it only speeds things up when it
  ///   is close to the optimal one. It may alias this solver's own active_set().
  QpResult Solve(const QpProblemView& problem, const QpWarmStart* warm_start = nullptr);

  /// The returned point (n entries).
  Eigen::Ref<const Eigen::VectorXd> x() const { return x_.head(n_); }
  /// Multipliers of the rows (m entries), sign convention of the file comment.
  Eigen::Ref<const Eigen::VectorXd> y_rows() const { return y_rows_.head(m_); }
  /// Multipliers of the bounds (n entries), sign convention of the file comment.
  Eigen::Ref<const Eigen::VectorXd> y_bounds() const { return y_bounds_.head(n_); }
  /// The final active set (which rows and bounds, at which side).
  const QpWarmStart& active_set() const { return active_set_; }
  /// After a kInfeasible solve: the constraints the verdict rests on, at the side they were
  /// taken (others kInactive). For the dual method's verdict, the violated constraint it could
  /// not add and the working-set constraints of the dual ray (the nonzero entries of r in
  /// n_p = N r): together they have no common point, up to the tolerances; it is not claimed
  /// to be a smallest such set. For a failed dependent equality: every equality; for an
  /// all-zero row that excludes 0: that row. After any other outcome: empty (sizes 0).
  const QpWarmStart& conflict() const { return conflict_; }

  const QpSolverOptions& options() const { return options_; }
  /// @throws std::exception if !options.IsValid().
  void set_options(const QpSolverOptions& options);

  int max_vars() const { return max_vars_; }
  int max_rows() const { return max_rows_; }

 private:
  // State of one constraint (rows 0..m-1, then bounds m..m+n-1) during a solve.
  enum class Slot : std::int8_t { kFree, kActive, kRedundant, kIgnored };

  bool Factorize(const QpProblemView& problem, QpResult* result);
  bool Cholesky(const QpProblemView::MatrixRef& H, double shift, double* min_pivot);
  bool InputIsValid(const QpProblemView& problem);
  bool PrepareConstraints(const QpProblemView& problem);
  double NormalDot(int k, const double* v) const;
  void WorkingSetDots(const double* v, double* out) const;
  void ComputeD(int k, double sign);
  double RotateD();
  void BackSolveR(int q, const double* rhs, double* out) const;
  bool AddToWorkingSet(int k, double sign, bool equality, double multiplier);
  bool InstallWarmInBlock();
  void ForwardSolveL(double* v, int first) const;
  void BackSolveLt(double* v) const;
  void AddHinvN(const double* c);
  void ResetJ();
  void EnsureJ();
  void InstallColumn(int k, double sign, bool equality, double multiplier);
  void DropFromWorkingSet(int position);
  void ComputeWorkingSetPoint();
  void ComputeJ();
  void MakeDualFeasible();
  bool RedundantEqualitiesHold() const;
  void Refactorize();
  bool IsUnbounded(const QpProblemView& problem);
  bool IsRecessionOfDecrease(const QpProblemView& problem, double eps) const;
  int FindMostViolated(double* sign);
  void FinishOutputs(const QpProblemView& problem, QpResult* result, bool keep_point);
  void ClearOutputs();
  // The conflict_ of an infeasible verdict: constraint p (≥ 0) at `sign`'s side, and the
  // working set's entries with |r| > r_tol (none if r_tol < 0), or its equalities.
  void MarkConflict(int p, double sign, double r_tol, bool equalities);

  QpSolverOptions options_;
  int max_vars_ = 0;
  int max_rows_ = 0;

  // Sizes of the current problem.
  int n_ = 0;
  int m_ = 0;
  int q_ = 0;             // working-set size
  double h_scale_ = 1.0;  // max(1, max |H_ij|)

  // Factors (capacity max_vars_ × max_vars_, used top-left n_ × n_).
  Eigen::MatrixXd L_;
  Eigen::MatrixXd J_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd l_inv_diag_;  // 1 / L(i, i)
  Eigen::VectorXd r_inv_diag_;  // 1 / R(i, i), i < q_
  Eigen::VectorXd rot_c_;       // Givens parameters of RotateD
  Eigen::VectorXd rot_s_;
  // Block installation (install_in_block): while j_ready_ is false, J_ does not hold the
  // factors; the working set is B = L⁻¹N (B_, stored by rows with leading dimension
  // max_vars_) and R, the Cholesky factor of BᵀB (G_ is its scratch). EnsureJ forms J_ and R
  // by Givens updates (from J0_ when j0_valid_: J0_ then holds L⁻ᵀ of the current L_).
  Eigen::MatrixXd B_;
  Eigen::MatrixXd G_;
  bool j_ready_ = true;
  bool j0_valid_ = false;
  // Column c of J_ may be nonzero in rows beg_[c] … ext_[c] − 1 only (J_ starts upper
  // triangular, and block diagonal when H is); column k of L_ in rows k … l_end_[k] − 1.
  std::vector<int> beg_;
  std::vector<int> ext_;
  std::vector<int> l_end_;
  // The last factorisation, reused by a solve whose H is bitwise the same (Factorize):
  // the lower triangle of that H, J = L⁻ᵀ before any working-set update (when j0_valid_) and
  // its beg_, and whether H was regularised. factored_n_ < 0: none.
  Eigen::MatrixXd H_factored_;
  Eigen::MatrixXd J0_;
  std::vector<int> beg0_;
  bool factored_regularized_ = false;
  int factored_n_ = -1;
  // The rows of A, used in place during a solve (column-major, leading dimension m_), and
  // their inverse Euclidean norms (0 for an all-zero row).
  const double* a_ = nullptr;
  std::ptrdiff_t lda_ = 0;
  Eigen::VectorXd row_inv_norm_;
  // Normalised bounds of every constraint (max_rows_ + max_vars_).
  Eigen::VectorXd lo_;
  Eigen::VectorXd hi_;
  std::vector<Slot> slot_;

  // Working set, in order of entry (max_vars_ entries).
  std::vector<int> ws_index_;
  std::vector<double> ws_sign_;
  std::vector<char> ws_equality_;
  Eigen::VectorXd u_;

  // Vectors of max_vars_ (or max_rows_) entries.
  Eigen::VectorXd x_;
  Eigen::VectorXd x_unc_;
  Eigen::VectorXd d_;
  Eigen::VectorXd r_;
  Eigen::VectorXd w_;
  Eigen::VectorXd ax_;
  Eigen::VectorXd hx_;
  Eigen::VectorXd z_;
  Eigen::VectorXd t_unc_;  // L⁻¹g, while J is not formed

  // Warm-start copy (so that the caller may pass active_set()) and outputs.
  std::vector<QpSide> warm_rows_;
  std::vector<QpSide> warm_bounds_;
  Eigen::VectorXd y_rows_;
  Eigen::VectorXd y_bounds_;
  QpWarmStart active_set_;
  QpWarmStart conflict_;
};

}  // namespace reflex::ik::qp
