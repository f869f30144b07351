// Random-QP campaign for QpSolver: ≥ 100,000 seeded problems of the controller's sizes, with
// degenerate, infeasible and near-singular ones mixed in, every status checked against the
// ground truth built into the problem, every optimal answer checked by its KKT residuals, a
// deterministic subsample (every 10th problem) cross-checked against ALGLIB's dense IPM, or its
// BLEIC active-set solver where the IPM stalls (libalglib-dev, test-only), and every optimal
// problem re-solved after a small perturbation with the previous active set as warm start, and
// with a random one, and compared with a cold solve (infeasible ones from a random warm start).
//
// Sizes (ik/ik_controller.cc, FillProblem): the strict problem has the 7 joint velocities, the
// 6 task rows J q̇ = v as equalities, 0–40 collision / floor rows and finite bounds on every
// variable; the relaxed one has 13 variables, q̇ and 6 task slacks s (rows [J I], slack weight
// on the diagonal of H, finite slack bounds). Unused collision rows are all-zero with infinite
// bounds, exactly as the controller leaves them.
//
// Count. 100,000 problems by default. The environment variable REFLEX_CAMPAIGN_SCALE (a
// positive number, default 1.0) multiplies it; under AddressSanitizer (__SANITIZE_ADDRESS__ or
// __has_feature(address_sanitizer)) the default is 0.2, since ASan makes the campaign 3–10×
// slower. Only a scale ≥ 1 asserts the ≥ 100,000 count of the reliability issue. To replay one
// problem, set REFLEX_CAMPAIGN_ONLY to its index: every problem has its own generator, seeded
// by (kSeed, index), so the failure messages (which give the index) reproduce alone; with
// REFLEX_CAMPAIGN_DUMP=file.qp as well, that problem is also written in the replay format
// (engine/qp_file.h) for reflex_qp_replay or any other solver.
//
// Ground truth by construction:
//  - feasible problems are built around a point x0 that satisfies every row and bound, and H
//    is positive definite, so a unique optimum exists: the status must be kOptimal;
//  - the "weakly_active" problems are built backwards from x0 and chosen multipliers (half of
//    the active inequalities with multiplier 0), so x0 is the optimum: x must equal it;
//  - infeasible problems carry a contradiction of relative size ≥ 1e-6, 10⁴ times the
//    solver's feasibility tolerance (1e-10): the status must be kInfeasible;
//  - lb > ub or lbA > ubA must give kInvalidInput;
//  - one kind, near_dependent_ambiguous, is feasible only in exact arithmetic: see its comment.
//
// What the campaign found (December 2026): no solver bug. Every mismatch traced back either to
// the test's ground truth on nearly dependent rows (a feasible set that is one point known to
// cond · ε only, or a copy within the dependence tolerance, where "infeasible" is a correct
// floating-point answer: hence the zero-slack rule and the ambiguous kind below), or to ALGLIB
// (unscaled rows of 1e-6 … 1e6, hence the row normalisation in SolveWithAlglib; a stalled IPM
// or BLEIC on nearly dependent equalities, where our x equals the only feasible point x0 to
// 2e-10 and ALGLIB's objective is up to 8% off; type-7 stops on infeasible problems).

#include <optimization.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "engine/qp_file.h"
#include "ik/qp/qp_solver.h"
#include "tests/qp/alglib_qp.h"

#if defined(__SANITIZE_ADDRESS__)
#define REFLEX_CAMPAIGN_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REFLEX_CAMPAIGN_ASAN 1
#endif
#endif

namespace reflex::ik::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kSeed = 20261213;
constexpr int kBaseCount = 100000;
constexpr int kAlglibEvery = 10;  // ALGLIB cross-check on problems with index % 10 == 0
constexpr int kJoints = 7;
constexpr int kTaskRows = 6;
constexpr int kMaxIneq = 40;
constexpr int kMaxVars = kJoints + kTaskRows;
constexpr int kMaxRows = kTaskRows + kMaxIneq + 8;  // + the rows the degenerate kinds append
constexpr int kMaxReportedFailures = 25;

// --- Tolerances ------------------------------------------------------------------------------
//
// KKT (ComputeKktResiduals, relative to the problem's own scale S, D_i). The solver accepts a
// point when every normalised row violation is ≤ 1e-10 (1 + |normalised bound|); the KKT
// definition divides by the ∞-norm of the row instead of its 2-norm (a factor ≤ sqrt(13) < 4)
// and by max(|A_i|∞ max(1, |x|∞), |bound|), so primal feasibility is ≤ ~4e-10. Stationarity and
// complementarity are round-off of the factor updates, ~cond · ε with cond(H) ≤ 1e9 here (slack
// weight up to 1e6 over the 1e-3 eigenvalue floor) measured relative to S, which includes
// |Hx|∞ and every |y_i| |A_i|∞. 1e-8 leaves a factor ~25 over primal acceptance; measured values
// are printed in the summary.
constexpr double kKktTolerance = 1e-8;
// ALGLIB: minqpsetalgodenseipm(eps = 1e-12) stops when the relative primal/dual infeasibility
// and the complementarity gap are below eps (BLEIC, the fallback, with its automatic tight
// stop). ALGLIB's point x_a is compared with ours through duality, not through an ad-hoc
// distance: with our multipliers y, convexity gives
//   f(x_a) ≥ f(x) − Σ|y_i| viol_i(x_a) − (our KKT residual terms)     (ALGLIB cannot beat us),
//   f(x_a) ≤ f(x) + Σ|y_i| viol_i(x) + gap_a                           (ALGLIB is not worse),
//   (μ/2) |x_a − x|² ≤ f(x_a) − f(x) + Σ|y_i| viol_i(x_a) + (same terms) (H ⪰ μI),
// so a large multiplier makes a small violation of ALGLIB's count, as it should. The objective
// slack gap_a = 1e-7 · F, F = max(1, |½xᵀHx|, |gᵀx|) (the two terms cancel in f, so |f| itself
// is no scale), is 1e5 × ALGLIB's eps: measured |f − f_a| / F ≤ 7e-7 on the well-posed kinds,
// all of it explained by ALGLIB's violations of ~1e-10 times multipliers of ~1e3.
constexpr double kAlglibEps = 1e-12;
constexpr double kAlglibObjectiveTolerance = 1e-7;
// ALGLIB's point counts as feasible below this violation (relative, KKT definition). Measured:
// ≤ 2e-10 on the well-posed feasible kinds; on the infeasible kinds (contradictions ≥ 1e-6
// relative) ALGLIB's least-violating points are ≥ 5e-7 away. On nearly dependent rows,
// cond(A H⁻¹ Aᵀ) ~ 1/ε² ≤ 1e12 and ALGLIB stalls at violations up to ~1e-7 (measured 1.1e-7),
// so those (feasible by construction) kinds use the looser kAlglibFeasibleIll.
constexpr double kAlglibFeasible = 1e-7;
constexpr double kAlglibFeasibleIll = 1e-6;
// Known optimum x0 of the inverse-constructed problems: exact up to the solver's round-off on
// the working set, ~cond · ε relative.
constexpr double kKnownXTolerance = 1e-6;
// Warm versus cold: the same strictly convex QP, so the same unique optimum; both are exact up
// to round-off of their own working-set factors (and the optimality test's 1e-10 slack, which
// can leave one constraint active in one solve and just satisfied in the other).
constexpr double kWarmXTolerance = 1e-6;

// "%.1e", or "-" for an empty minimum (+inf) such as ALGLIB's least violation on a kind with no
// infeasible answer.
std::string Fmt(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1e", v);
  return buf;
}

// --- Problems --------------------------------------------------------------------------------

enum class Category { kFeasible, kDegenerate, kNearSingular, kInfeasible };
constexpr int kNumCategories = 4;

const char* CategoryName(Category c) {
  switch (c) {
    case Category::kFeasible:
      return "feasible";
    case Category::kDegenerate:
      return "degenerate";
    case Category::kNearSingular:
      return "near_singular";
    case Category::kInfeasible:
      return "infeasible";
  }
  return "?";
}

enum class HKind { kWell, kClipped };

struct Case {
  qp::QpProblem p;
  Category category = Category::kFeasible;
  std::string kind;
  std::string detail;  // for failure messages
  qp::QpStatus expect = qp::QpStatus::kOptimal;
  bool relaxed = false;
  Eigen::VectorXd x0;      // a feasible point (feasible cases)
  Eigen::VectorXd x_star;  // the known optimum, or empty
  // H ⪰ mu · I: the strong convexity modulus, known by construction.
  double mu = 0.0;
  // Either kOptimal or kInfeasible is a correct answer (see "near_dependent_ambiguous").
  bool ambiguous = false;
  // Nearly dependent rows (cond ~ 1/ε up to 1e6, multipliers up to ~1e7): ALGLIB is only
  // asked not to beat our objective (see CheckAlglib).
  bool ill_conditioned = false;
};

class Gen {
 public:
  explicit Gen(std::uint64_t index) {
    std::seed_seq seq{static_cast<std::uint32_t>(kSeed), static_cast<std::uint32_t>(index),
                      static_cast<std::uint32_t>(index >> 32)};
    rng_.seed(seq);
  }
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double N() { return std::normal_distribution<double>(0.0, 1.0)(rng_); }
  int I(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool P(double prob) { return U(0.0, 1.0) < prob; }
  double LogU(double lo_exp, double hi_exp) { return std::pow(10.0, U(lo_exp, hi_exp)); }

 private:
  std::mt19937_64 rng_;
};

// The q̇ block of H. kWell: I + MᵀM / 7 (eigenvalues ≥ 1). kClipped: what the controller builds
// with the manipulability Hessian, Q − c·Hm with its eigenvalues clipped at 1e-3 (here several
// are clipped, and the rest spread over [1e-3, ~3]).
Eigen::MatrixXd JointHessian(Gen& gen, HKind kind, double* mu) {
  Eigen::MatrixXd M(kJoints, kJoints);
  for (int j = 0; j < kJoints; ++j) {
    for (int i = 0; i < kJoints; ++i) M(i, j) = gen.N();
  }
  if (kind == HKind::kWell) {
    *mu = 1.0;
    Eigen::MatrixXd H = Eigen::MatrixXd::Identity(kJoints, kJoints) + M.transpose() * M / 7.0;
    return 0.5 * (H + H.transpose());
  }
  const Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  const Eigen::MatrixXd Hq =
      Eigen::MatrixXd::Identity(kJoints, kJoints) - gen.U(0.3, 1.5) * S / std::sqrt(7.0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hq);
  const Eigen::VectorXd lambda = es.eigenvalues().cwiseMax(1e-3);
  Eigen::MatrixXd H = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  *mu = 1e-3 * 0.999;  // round-off of the reconstruction
  return 0.5 * (H + H.transpose());
}

// A feasible controller-like problem around x0: bounds on every variable with slack from x0
// (sometimes zero: x0 on the bound), the 6 task equalities, num_ineq inequality rows.
Case MakeBase(Gen& gen, bool relaxed, HKind hkind, int num_ineq, bool zero_slacks = true) {
  Case c;
  c.relaxed = relaxed;
  const int n = relaxed ? kMaxVars : kJoints;
  const int m = kTaskRows + num_ineq;
  qp::QpProblem& p = c.p;
  p.Resize(n, m);
  Eigen::VectorXd x0(n);
  for (int j = 0; j < kJoints; ++j) x0(j) = gen.U(-1.0, 1.0);
  for (int j = kJoints; j < n; ++j) x0(j) = gen.U(-0.2, 0.2);
  for (int j = 0; j < n; ++j) {
    const double w = j < kJoints ? 1.5 : 0.5;
    p.lb(j) = x0(j) - (zero_slacks && gen.P(0.05) ? 0.0 : gen.U(0.05, w));
    p.ub(j) = x0(j) + (zero_slacks && gen.P(0.05) ? 0.0 : gen.U(0.05, w));
  }
  double mu = 0.0;
  p.H.topLeftCorner(kJoints, kJoints) = JointHessian(gen, hkind, &mu);
  if (relaxed) {
    // Slack weight: the controller's relaxation stiffness, 10 … 1e4 (1e6 when near-singular).
    const double w = hkind == HKind::kWell ? gen.LogU(1.0, 4.0) : gen.LogU(2.0, 6.0);
    p.H.block(kJoints, kJoints, kTaskRows, kTaskRows).diagonal().setConstant(w);
  }
  c.mu = relaxed ? std::min(mu, p.H(kJoints, kJoints)) : mu;
  // g = −α T ∇m, large enough that several constraints are active.
  for (int j = 0; j < kJoints; ++j) p.g(j) = 4.0 * gen.N();
  for (int i = 0; i < kTaskRows; ++i) {
    for (int j = 0; j < kJoints; ++j) p.A(i, j) = gen.N() * 0.5;
    if (relaxed) p.A(i, kJoints + i) = 1.0;
  }
  for (int i = kTaskRows; i < m; ++i) {
    const double r = gen.U(0.0, 1.0);
    if (r < 0.1) continue;  // an unused collision row: zero, infinite bounds
    for (int j = 0; j < kJoints; ++j) p.A(i, j) = gen.N();
    const double v = p.A.row(i).dot(x0);
    auto slack = [&]() { return zero_slacks && gen.P(0.05) ? 0.0 : gen.U(0.05, 1.0); };
    if (r < 0.6) {
      p.ubA(i) = v + slack();  // collision row: n·J q̇ ≤ b
    } else if (r < 0.8) {
      p.lbA(i) = v - slack();  // manipulability floor: ∇mᵀ q̇ ≥ −λ(m − m_min)/T
    } else {
      p.lbA(i) = v - slack();
      p.ubA(i) = v + slack();
    }
  }
  for (int i = 0; i < kTaskRows; ++i) {
    const double v = p.A.row(i).dot(x0);
    p.lbA(i) = v;
    p.ubA(i) = v;
  }
  c.x0 = x0;
  return c;
}

// Appends rows to c.p (keeping the data).
void AppendRows(qp::QpProblem* p, const Eigen::MatrixXd& rows, const Eigen::VectorXd& lo,
                const Eigen::VectorXd& hi) {
  const int m = p->num_rows();
  const int k = static_cast<int>(rows.rows());
  Eigen::MatrixXd A(m + k, p->num_vars());
  A << p->A, rows;
  Eigen::VectorXd lbA(m + k), ubA(m + k);
  lbA << p->lbA, lo;
  ubA << p->ubA, hi;
  p->A = A;
  p->lbA = lbA;
  p->ubA = ubA;
}

// A nonzero row of p (any if none), preferring equalities when want_eq.
int PickRow(Gen& gen, const qp::QpProblem& p, bool want_eq) {
  std::vector<int> candidates;
  for (int i = 0; i < p.num_rows(); ++i) {
    if (p.A.row(i).squaredNorm() == 0.0) continue;
    if (want_eq != (p.lbA(i) == p.ubA(i))) continue;
    candidates.push_back(i);
  }
  if (candidates.empty()) return 0;
  return candidates[gen.I(0, static_cast<int>(candidates.size()) - 1)];
}

// Rebuilds the equality right-hand sides from x0 (after the rows changed).
void ResetEqualities(Case* c, int first, int count) {
  for (int i = first; i < first + count; ++i) {
    const double v = c->p.A.row(i).dot(c->x0);
    c->p.lbA(i) = v;
    c->p.ubA(i) = v;
  }
}

// Makes x0 the optimum: a random subset of inequality rows and bounds becomes active at x0,
// half of those with multiplier 0 (weakly active), the others with a multiplier of the right
// sign; equalities get any multiplier; then g = −H x0 + Aᵀy + y_b. Many more constraints than
// variables may be active: the optimum is unique (H ≻ 0), the multipliers are not.
void MakeWeaklyActive(Gen& gen, Case* c) {
  qp::QpProblem& p = c->p;
  const Eigen::VectorXd& x0 = c->x0;
  const int n = p.num_vars();
  const int m = p.num_rows();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd yb = Eigen::VectorXd::Zero(n);
  auto multiplier = [&gen]() { return gen.P(0.5) ? 0.0 : gen.U(0.1, 2.0); };
  for (int i = 0; i < m; ++i) {
    if (p.lbA(i) == p.ubA(i)) {
      y(i) = gen.N();
      continue;
    }
    if (p.A.row(i).squaredNorm() == 0.0 || !gen.P(0.5)) continue;
    const double v = p.A.row(i).dot(x0);
    if (std::isfinite(p.lbA(i)) && (!std::isfinite(p.ubA(i)) || gen.P(0.5))) {
      p.lbA(i) = v;
      y(i) = multiplier();
    } else if (std::isfinite(p.ubA(i))) {
      p.ubA(i) = v;
      y(i) = -multiplier();
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!gen.P(0.3)) continue;
    if (gen.P(0.5)) {
      p.lb(j) = x0(j);
      yb(j) = multiplier();
    } else {
      p.ub(j) = x0(j);
      yb(j) = -multiplier();
    }
  }
  p.g = -p.H * x0 + p.A.transpose() * y + yb;
  c->x_star = x0;
}

// The largest and smallest values of a·x over the box [lb, ub] (all finite).
void RowRangeOverBox(const qp::QpProblem& p, const Eigen::RowVectorXd& a, double* lo, double* hi) {
  *lo = 0.0;
  *hi = 0.0;
  for (int j = 0; j < p.num_vars(); ++j) {
    *hi += a(j) > 0.0 ? a(j) * p.ub(j) : a(j) * p.lb(j);
    *lo += a(j) > 0.0 ? a(j) * p.lb(j) : a(j) * p.ub(j);
  }
}

Case MakeFeasible(Gen& gen) {
  const bool relaxed = gen.P(0.4);
  Case c = MakeBase(gen, relaxed, HKind::kWell, gen.I(0, kMaxIneq));
  c.category = Category::kFeasible;
  c.kind = relaxed ? "relaxed13" : "strict7";
  return c;
}

Case MakeNearSingular(Gen& gen) {
  const bool relaxed = gen.P(0.5);
  Case c = MakeBase(gen, relaxed, HKind::kClipped, gen.I(0, kMaxIneq));
  c.category = Category::kNearSingular;
  if (gen.P(0.4)) {
    MakeWeaklyActive(gen, &c);
    c.kind = relaxed ? "clipped13_known" : "clipped7_known";
  } else {
    c.kind = relaxed ? "clipped13" : "clipped7";
  }
  return c;
}

Case MakeDegenerate(Gen& gen) {
  const bool relaxed = gen.P(0.3);
  const HKind hkind = gen.P(0.2) ? HKind::kClipped : HKind::kWell;
  const int sub = gen.I(0, 9);
  // Nearly parallel equalities make the 7-variable problem's feasible set a single point known
  // to cond · ε ≈ 1e-4 … 1e-10 only; a constraint with zero slack at x0 would then be violated
  // by that much, far beyond the 1e-10 tolerance, and "infeasible" would be the right answer
  // in floating point. So that kind keeps every constraint ≥ 0.05 away from x0.
  Case c = MakeBase(gen, relaxed, hkind, gen.I(0, kMaxIneq), /*zero_slacks=*/sub != 7 && sub != 9);
  c.category = Category::kDegenerate;
  qp::QpProblem& p = c.p;
  const int n = p.num_vars();
  switch (sub) {
    case 0: {  // exact duplicates of rows, equalities or inequalities
      c.kind = "duplicate_rows";
      const int k = gen.I(1, 4);
      for (int t = 0; t < k; ++t) {
        const int i = PickRow(gen, p, gen.P(0.5));
        AppendRows(&p, p.A.row(i), p.lbA.segment(i, 1), p.ubA.segment(i, 1));
      }
      break;
    }
    case 1: {  // parallel rows: c·a with c of any sign and magnitude 1e-3 … 1e3
      c.kind = "parallel_rows";
      const int k = gen.I(1, 4);
      for (int t = 0; t < k; ++t) {
        const int i = PickRow(gen, p, gen.P(0.5));
        const double s = (gen.P(0.5) ? -1.0 : 1.0) * gen.LogU(-3.0, 3.0);
        Eigen::VectorXd lo(1), hi(1);
        lo(0) = s > 0.0 ? s * p.lbA(i) : s * p.ubA(i);
        hi(0) = s > 0.0 ? s * p.ubA(i) : s * p.lbA(i);
        if (p.lbA(i) == p.ubA(i)) hi(0) = lo(0) = (s * p.A.row(i)).dot(c.x0);
        AppendRows(&p, s * p.A.row(i), lo, hi);
      }
      break;
    }
    case 2: {  // singular pose: two equal task rows (rank 5 in q̇), or rank 4
      const int r1 = gen.I(0, kTaskRows - 1);
      int r2 = gen.I(0, kTaskRows - 2);
      if (r2 >= r1) ++r2;
      if (gen.P(0.5)) {
        c.kind = "singular_jacobian_equal_rows";
        p.A.row(r2).head(kJoints) = p.A.row(r1).head(kJoints);
      } else {
        c.kind = "singular_jacobian_rank4";
        Eigen::MatrixXd B(kTaskRows, 4), C(4, kJoints);
        for (int j = 0; j < 4; ++j) {
          for (int i = 0; i < kTaskRows; ++i) B(i, j) = gen.N();
        }
        for (int j = 0; j < kJoints; ++j) {
          for (int i = 0; i < 4; ++i) C(i, j) = gen.N() * 0.5;
        }
        p.A.topLeftCorner(kTaskRows, kJoints) = B * C;
      }
      ResetEqualities(&c, 0, kTaskRows);
      break;
    }
    case 3: {  // zero rows: a zero task row (rhs 0) and zero inequalities whose bounds hold 0
      c.kind = "zero_rows";
      if (!relaxed) {
        const int r = gen.I(0, kTaskRows - 1);
        p.A.row(r).setZero();
        p.lbA(r) = p.ubA(r) = 0.0;
      }
      const int k = gen.I(1, 3);
      Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(k, n);
      Eigen::VectorXd lo(k), hi(k);
      for (int t = 0; t < k; ++t) {
        lo(t) = gen.P(0.3) ? -kInf : -gen.U(0.0, 1.0);
        hi(t) = gen.P(0.3) ? kInf : gen.U(0.0, 1.0);
      }
      AppendRows(&p, Z, lo, hi);
      break;
    }
    case 4: {  // fixed variables lb == ub (with 6 task rows: often dependent equalities)
      c.kind = "fixed_variables";
      const int k = gen.I(1, 3);
      for (int t = 0; t < k; ++t) {
        const int j = gen.I(0, n - 1);
        p.lb(j) = p.ub(j) = c.x0(j);
      }
      break;
    }
    case 5: {  // optimum built backwards, half of its active constraints weakly active
      c.kind = "weakly_active";
      MakeWeaklyActive(gen, &c);
      break;
    }
    case 6: {  // rows scaled by 1e-6 … 1e6 and the objective by 1e-3 … 1e3
      c.kind = "scaled_1e-6_1e6";
      for (int i = 0; i < p.num_rows(); ++i) {
        const double s = gen.LogU(-6.0, 6.0);
        p.A.row(i) *= s;
        p.lbA(i) *= s;  // ±inf stays ±inf
        p.ubA(i) *= s;
      }
      ResetEqualities(&c, 0, kTaskRows);
      const double f = gen.LogU(-3.0, 3.0);
      p.H *= f;
      p.g *= f;
      c.mu *= f;
      break;
    }
    case 7:    // nearly parallel rows: a + 1e-6 … 1e-2 · noise, consistent at x0
    case 9: {  // the same at 1e-12 … 1e-8: within ~100 × the dependence tolerance
      // At ε ≤ 1e-8 the problem is within a relative data perturbation of ε of an infeasible
      // one (make the copy exactly parallel: its rhs then differs by ~ε), and within the
      // solver's linear-dependence tolerance (1e-10, relative to |L⁻¹n|) of a dependent row
      // that is checked for consistency at one point only. "Optimal" and "infeasible" are both
      // correct floating-point answers there, and the optimum moves by ~tolerance / ε: only
      // the status set, the KKT residuals of an optimal answer and ALGLIB's dual bound (below)
      // are checked. At ε ≥ 1e-6 the answer is well defined and fully checked.
      c.ambiguous = sub == 9;
      c.ill_conditioned = true;
      c.kind = c.ambiguous ? "near_dependent_ambiguous" : "nearly_parallel_rows";
      const int k = gen.I(1, 3);
      for (int t = 0; t < k; ++t) {
        const int i = PickRow(gen, p, gen.P(0.5));
        // 7 variables, 6 task rows and one more independent equality: x0 is the only feasible
        // point, hence the optimum.
        if (!c.ambiguous && !relaxed && p.lbA(i) == p.ubA(i)) c.x_star = c.x0;
        Eigen::RowVectorXd a = p.A.row(i);
        const double eps = c.ambiguous ? gen.LogU(-12.0, -8.0) : gen.LogU(-6.0, -2.0);
        c.detail += (p.lbA(i) == p.ubA(i) ? " eq" : " ineq") + std::string(" eps ") + Fmt(eps);
        for (int j = 0; j < n; ++j) a(j) += eps * gen.N() * (a(j) != 0.0 ? 1.0 : 0.0);
        const double v = a.dot(c.x0);
        Eigen::VectorXd lo(1), hi(1);
        if (p.lbA(i) == p.ubA(i)) {
          lo(0) = hi(0) = v;
        } else {
          lo(0) = std::isfinite(p.lbA(i)) ? std::min(v, p.lbA(i)) : -kInf;
          hi(0) = std::isfinite(p.ubA(i)) ? std::max(v, p.ubA(i)) : kInf;
        }
        AppendRows(&p, a, lo, hi);
      }
      break;
    }
    default: {  // a mixture: fixed variables, duplicate equalities and weak activity at once
      c.kind = "mixed";
      const int j = gen.I(0, kJoints - 1);
      p.lb(j) = p.ub(j) = c.x0(j);
      const int i = PickRow(gen, p, true);
      AppendRows(&p, p.A.row(i), p.lbA.segment(i, 1), p.ubA.segment(i, 1));
      p.A.row(PickRow(gen, p, false)).setZero();
      MakeWeaklyActive(gen, &c);
      break;
    }
  }
  // Zeroing a row in "mixed" may leave bounds that exclude 0: make them contain it.
  for (int i = 0; i < p.num_rows(); ++i) {
    if (p.A.row(i).squaredNorm() != 0.0) continue;
    if (p.lbA(i) == p.ubA(i)) {
      p.lbA(i) = p.ubA(i) = 0.0;
    } else {
      p.lbA(i) = std::min(p.lbA(i), 0.0);
      p.ubA(i) = std::max(p.ubA(i), 0.0);
    }
  }
  return c;
}

Case MakeInfeasible(Gen& gen) {
  const bool relaxed = gen.P(0.3);
  Case c = MakeBase(gen, relaxed, gen.P(0.3) ? HKind::kClipped : HKind::kWell, gen.I(0, kMaxIneq));
  c.category = Category::kInfeasible;
  c.expect = qp::QpStatus::kInfeasible;
  qp::QpProblem& p = c.p;
  const int n = p.num_vars();
  // Relative size of the contradiction: 1e-6 … 1 (see the file comment).
  auto margin = [&gen](double ref) { return (1.0 + std::abs(ref)) * gen.LogU(-6.0, 0.0); };
  switch (gen.I(0, 5)) {
    case 0: {  // contradictory equalities: a task row repeated (maybe scaled) with another rhs
      c.kind = "contradictory_equalities";
      const int i = gen.I(0, kTaskRows - 1);
      const double s = gen.P(0.5) ? 1.0 : (gen.P(0.5) ? -1.0 : 1.0) * gen.LogU(-2.0, 2.0);
      Eigen::VectorXd v(1);
      v(0) = s * (p.lbA(i) + margin(p.lbA(i)));
      AppendRows(&p, s * p.A.row(i), v, v);
      break;
    }
    case 1: {  // singular Jacobian (rank 5): row r2 = row r1 on q̇ with a different rhs
      c.kind = "contradictory_singular_jacobian";
      if (relaxed) {  // the slacks make [J I] full rank: fix them at 0 (strict task)
        for (int j = kJoints; j < n; ++j) p.lb(j) = p.ub(j) = 0.0;
      }
      const int r1 = gen.I(0, kTaskRows - 1);
      const int r2 = (r1 + gen.I(1, kTaskRows - 1)) % kTaskRows;
      p.A.row(r2) = p.A.row(r1);
      p.lbA(r2) = p.ubA(r2) = p.lbA(r1) + margin(p.lbA(r1));
      break;
    }
    case 2: {  // a row that cannot meet the bounds (the task out of reach of the velocity box)
      c.kind = "row_beyond_bounds";
      const int i = gen.P(0.5) ? gen.I(0, kTaskRows - 1) : PickRow(gen, p, false);
      double lo = 0.0, hi = 0.0;
      RowRangeOverBox(p, p.A.row(i), &lo, &hi);
      if (p.lbA(i) == p.ubA(i)) {
        p.lbA(i) = p.ubA(i) = gen.P(0.5) ? hi + margin(hi) : lo - margin(lo);
      } else if (gen.P(0.5)) {
        p.lbA(i) = hi + margin(hi);
        p.ubA(i) = gen.P(0.5) ? kInf : p.lbA(i) + 1.0;
      } else {
        p.ubA(i) = lo - margin(lo);
        p.lbA(i) = gen.P(0.5) ? -kInf : p.ubA(i) - 1.0;
      }
      break;
    }
    case 3: {  // an empty slab: a·x ≤ b and (s·a)·x ≥ s·(b + δ), each satisfiable alone
      c.kind = "empty_slab";
      Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(n);
      for (int j = 0; j < kJoints; ++j) a(j) = gen.N();
      const double b = a.dot(c.x0) + gen.U(-0.5, 0.5);
      const double s = gen.LogU(-3.0, 3.0);
      Eigen::MatrixXd rows(2, n);
      rows << a, s * a;
      Eigen::VectorXd lo(2), hi(2);
      lo << -kInf, s * (b + margin(b));
      hi << b, kInf;
      AppendRows(&p, rows, lo, hi);
      break;
    }
    case 4: {  // a zero row whose bounds exclude 0
      c.kind = "zero_row_excluding_0";
      const double d = gen.LogU(-6.0, 0.0);
      Eigen::VectorXd lo(1), hi(1);
      if (gen.P(0.5)) {
        lo(0) = d;
        hi(0) = gen.P(0.5) ? kInf : d + 1.0;
      } else {
        hi(0) = -d;
        lo(0) = gen.P(0.5) ? -kInf : -d - 1.0;
      }
      AppendRows(&p, Eigen::MatrixXd::Zero(1, n), lo, hi);
      break;
    }
    default: {  // strict task + two fixed joints: the task line meets x_j1 = x0_j1 only at x0
      c.kind = "fixed_joints_vs_task";
      if (relaxed) {
        for (int j = kJoints; j < n; ++j) p.lb(j) = p.ub(j) = c.x0(j);
      }
      const int j1 = gen.I(0, kJoints - 1);
      const int j2 = (j1 + gen.I(1, kJoints - 1)) % kJoints;
      p.lb(j1) = p.ub(j1) = c.x0(j1);
      p.lb(j2) = p.ub(j2) = c.x0(j2) + (gen.P(0.5) ? 1.0 : -1.0) * 1e-4 * gen.LogU(0.0, 4.0);
      break;
    }
  }
  return c;
}

// lb > ub or lbA > ubA: not a QP at all.
Case MakeInvalid(Gen& gen) {
  Case c = MakeBase(gen, gen.P(0.3), HKind::kWell, gen.I(1, kMaxIneq));
  c.category = Category::kInfeasible;
  c.expect = qp::QpStatus::kInvalidInput;
  if (gen.P(0.5)) {
    c.kind = "empty_box_lb_gt_ub";
    const int j = gen.I(0, c.p.num_vars() - 1);
    c.p.lb(j) = c.p.ub(j) + gen.LogU(-6.0, 0.0);
  } else {
    c.kind = "empty_row_lbA_gt_ubA";
    const int i = gen.I(0, c.p.num_rows() - 1);
    c.p.lbA(i) = 1.0;
    c.p.ubA(i) = 1.0 - gen.LogU(-6.0, 0.0);
  }
  return c;
}

Case MakeCase(std::uint64_t index) {
  Gen gen(index);
  const double r = gen.U(0.0, 1.0);
  Case c;
  if (r < 0.30) {
    c = MakeFeasible(gen);
  } else if (r < 0.60) {
    c = MakeDegenerate(gen);
  } else if (r < 0.80) {
    c = MakeNearSingular(gen);
  } else if (r < 0.99) {
    c = MakeInfeasible(gen);
  } else {
    c = MakeInvalid(gen);
  }
  return c;
}

// A small change of the same problem, feasible at x0 still: g moved by 1e-3 relative,
// inequality bounds widened by up to 1e-3 (1 + |b|), H and equalities untouched.
qp::QpProblem Perturb(const Case& c, std::uint64_t index) {
  Gen gen(index ^ 0x9e3779b97f4a7c15ULL);
  qp::QpProblem p = c.p;
  const double gs = 1e-3 * std::max(1.0, p.g.lpNorm<Eigen::Infinity>());
  for (int j = 0; j < p.num_vars(); ++j) p.g(j) += gs * gen.N();
  for (int i = 0; i < p.num_rows(); ++i) {
    if (p.lbA(i) == p.ubA(i)) continue;
    if (std::isfinite(p.lbA(i))) p.lbA(i) -= 1e-3 * gen.U(0.0, 1.0) * (1.0 + std::abs(p.lbA(i)));
    if (std::isfinite(p.ubA(i))) p.ubA(i) += 1e-3 * gen.U(0.0, 1.0) * (1.0 + std::abs(p.ubA(i)));
  }
  return p;
}

// A random active set of p's sizes: each row and bound inactive, lower or upper with chance
// 1/2, 1/4, 1/4 (equalities marked kEquality), whatever the problem.
qp::QpWarmStart RandomActiveSet(const qp::QpProblem& p, std::uint64_t index) {
  Gen gen(index ^ 0x5bd1e995ULL);
  auto side = [&gen](double lo, double hi) {
    if (lo == hi) return qp::QpSide::kEquality;
    const double r = gen.U(0.0, 1.0);
    return r < 0.5 ? qp::QpSide::kInactive : r < 0.75 ? qp::QpSide::kLower : qp::QpSide::kUpper;
  };
  qp::QpWarmStart w;
  for (int i = 0; i < p.num_rows(); ++i) w.rows.push_back(side(p.lbA(i), p.ubA(i)));
  for (int j = 0; j < p.num_vars(); ++j) w.bounds.push_back(side(p.lb(j), p.ub(j)));
  return w;
}

// --- ALGLIB ----------------------------------------------------------------------------------

using test::AlglibMethod;
using test::AlglibSolution;

// ALGLIB on the same problem with every row normalised (tests/qp/alglib_qp.h says why).
AlglibSolution SolveWithAlglib(const qp::QpProblem& p, bool bleic) {
  return test::SolveWithAlglib(p, bleic ? AlglibMethod::kBleic : AlglibMethod::kDenseIpm,
                               kAlglibEps);
}

// The primal infeasibility of x in the relative measure of ComputeKktResiduals.
double PrimalViolation(const qp::QpProblem& p, const Eigen::VectorXd& x) {
  return qp::ComputeKktResiduals(p, x, Eigen::VectorXd::Zero(p.num_rows()),
                                 Eigen::VectorXd::Zero(p.num_vars()))
      .primal_feasibility;
}

// Σ |y_i| · (violation of row or bound i at x), absolute.
double DualWeightedViolation(const qp::QpProblem& p, const Eigen::VectorXd& x,
                             const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                             const Eigen::Ref<const Eigen::VectorXd>& y_bounds) {
  const Eigen::VectorXd ax = p.A * x;
  double sum = 0.0;
  for (int i = 0; i < p.num_rows(); ++i) {
    sum += std::abs(y_rows(i)) * std::max({p.lbA(i) - ax(i), ax(i) - p.ubA(i), 0.0});
  }
  for (int j = 0; j < p.num_vars(); ++j) {
    sum += std::abs(y_bounds(j)) * std::max({p.lb(j) - x(j), x(j) - p.ub(j), 0.0});
  }
  return sum;
}

// Σ |y_i| · |distance of row or bound i from the side its multiplier points at|, at x.
double DualWeightedSlack(const qp::QpProblem& p, const Eigen::VectorXd& x,
                         const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                         const Eigen::Ref<const Eigen::VectorXd>& y_bounds) {
  const Eigen::VectorXd ax = p.A * x;
  auto term = [](double y, double v, double lo, double hi) {
    if (y > 0.0 && std::isfinite(lo)) return y * std::abs(v - lo);
    if (y < 0.0 && std::isfinite(hi)) return -y * std::abs(hi - v);
    return 0.0;
  };
  double sum = 0.0;
  for (int i = 0; i < p.num_rows(); ++i) sum += term(y_rows(i), ax(i), p.lbA(i), p.ubA(i));
  for (int j = 0; j < p.num_vars(); ++j) sum += term(y_bounds(j), x(j), p.lb(j), p.ub(j));
  return sum;
}

// A bound on the round-off of the two sums above: each row value a_iᵀx − b_i carries an error
// of a few ε (|a_i|₁ |x|∞ + |b_i|), and the multipliers of nearly dependent rows reach 1e7.
double DualRoundoff(const qp::QpProblem& p, double x_inf,
                    const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                    const Eigen::Ref<const Eigen::VectorXd>& y_bounds) {
  auto finite = [](double v) { return std::isfinite(v) ? std::abs(v) : 0.0; };
  double sum = 0.0;
  for (int i = 0; i < p.num_rows(); ++i) {
    sum += std::abs(y_rows(i)) *
           (p.A.row(i).lpNorm<1>() * x_inf + finite(p.lbA(i)) + finite(p.ubA(i)));
  }
  for (int j = 0; j < p.num_vars(); ++j) {
    sum += std::abs(y_bounds(j)) * (x_inf + finite(p.lb(j)) + finite(p.ub(j)));
  }
  return 1e-14 * sum;
}

// --- Bookkeeping -----------------------------------------------------------------------------

struct Stats {
  int count = 0;
  std::map<std::string, int> statuses;
  int mismatches = 0;
  double max_kkt = 0.0;
  double max_stationarity = 0.0;
  double max_primal = 0.0;
  double max_complementarity = 0.0;
  double max_dual = 0.0;
  double max_known_dx = 0.0;
  int alglib_compared = 0;
  int alglib_status_agree = 0;
  int alglib_bleic = 0;
  int alglib_worse = 0;
  double max_alglib_df = 0.0;
  double max_alglib_dx = 0.0;
  double max_alglib_viol_when_optimal = 0.0;
  double min_alglib_viol_when_infeasible = kInf;
  int warm_checked = 0;
  int junk_checked = 0;
  double max_warm_dx = 0.0;
  long long cold_iterations = 0;
  long long warm_iterations = 0;

  void Merge(const Stats& o) {
    count += o.count;
    for (const auto& [k, v] : o.statuses) statuses[k] += v;
    mismatches += o.mismatches;
    max_kkt = std::max(max_kkt, o.max_kkt);
    max_stationarity = std::max(max_stationarity, o.max_stationarity);
    max_primal = std::max(max_primal, o.max_primal);
    max_complementarity = std::max(max_complementarity, o.max_complementarity);
    max_dual = std::max(max_dual, o.max_dual);
    max_known_dx = std::max(max_known_dx, o.max_known_dx);
    alglib_compared += o.alglib_compared;
    alglib_status_agree += o.alglib_status_agree;
    alglib_bleic += o.alglib_bleic;
    alglib_worse += o.alglib_worse;
    max_alglib_df = std::max(max_alglib_df, o.max_alglib_df);
    max_alglib_dx = std::max(max_alglib_dx, o.max_alglib_dx);
    max_alglib_viol_when_optimal =
        std::max(max_alglib_viol_when_optimal, o.max_alglib_viol_when_optimal);
    min_alglib_viol_when_infeasible =
        std::min(min_alglib_viol_when_infeasible, o.min_alglib_viol_when_infeasible);
    warm_checked += o.warm_checked;
    junk_checked += o.junk_checked;
    max_warm_dx = std::max(max_warm_dx, o.max_warm_dx);
    cold_iterations += o.cold_iterations;
    warm_iterations += o.warm_iterations;
  }
};

double RelDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

double Objective(const qp::QpProblem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(p.H * x) + p.g.dot(x);
}

double ObjectiveScale(const qp::QpProblem& p, const Eigen::VectorXd& x) {
  return std::max({1.0, std::abs(0.5 * x.dot(p.H * x)), std::abs(p.g.dot(x))});
}

double CampaignScale() {
#ifdef REFLEX_CAMPAIGN_ASAN
  double scale = 0.2;
#else
  double scale = 1.0;
#endif
  if (const char* env = std::getenv("REFLEX_CAMPAIGN_SCALE")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && std::isfinite(v) && v > 0.0) scale = v;
  }
  return scale;
}

class Campaign {
 public:
  Campaign() : solver_(kMaxVars, kMaxRows), warm_solver_(kMaxVars, kMaxRows) {}

  void Run(std::uint64_t index) {
    const Case c = MakeCase(index);
    Stats& s = stats_[c.category][c.kind];
    ++s.count;
    const qp::QpResult r = solver_.Solve(c.p);
    s.statuses[ToString(r.status)]++;
    s.cold_iterations += r.iterations;
    std::ostringstream where;
    where << "problem " << index << " (" << CategoryName(c.category) << "/" << c.kind << c.detail
          << ", n = " << c.p.num_vars() << ", m = " << c.p.num_rows() << ")";
    if (!solver_.x().allFinite()) Fail(s, where.str() + ": x not finite");
    const bool status_ok =
        c.ambiguous ? (r.status == qp::QpStatus::kOptimal || r.status == qp::QpStatus::kInfeasible)
                    : r.status == c.expect;
    if (!status_ok) {
      Fail(s, where.str() + ": status " + ToString(r.status) + ", expected " + ToString(c.expect));
    }
    if (r.status == qp::QpStatus::kOptimal) CheckOptimal(c, index, where.str(), s);
    if (c.expect == qp::QpStatus::kInfeasible && !c.ambiguous) {
      CheckInfeasibleWarm(c, index, where.str(), s);
    }
    if (index % kAlglibEvery == 0 && c.expect != qp::QpStatus::kInvalidInput) {
      CheckAlglib(c, r, where.str(), s);
    }
  }

  void Report(std::ostream& os, double seconds) const {
    char line[512];
    std::snprintf(
        line, sizeof(line),
        "%-14s %-31s %7s %7s %7s %5s %4s %8s %8s %8s %8s %8s %6s %6s %5s %5s %8s %8s %8s %8s %6s\n",
        "category", "kind", "count", "optimal", "infeas", "other", "bad", "maxKKT", "stat",
        "primal", "compl", "known_dx", "alglib", "agree", "bleic", "worse", "max_df", "max_dx",
        "a_viol+", "a_viol-", "warm");
    os << line;
    Stats total;
    for (int ci = 0; ci < kNumCategories; ++ci) {
      const auto it = stats_.find(static_cast<Category>(ci));
      if (it == stats_.end()) continue;
      Stats cat;
      for (const auto& [kind, s] : it->second) {
        PrintRow(os, CategoryName(it->first), kind, s);
        cat.Merge(s);
      }
      PrintRow(os, CategoryName(it->first), "(all)", cat);
      total.Merge(cat);
    }
    PrintRow(os, "TOTAL", "", total);
    std::snprintf(line, sizeof(line),
                  "warm starts: %d re-solves from the previous active set and %d from a random "
                  "one, max |x_warm - x_cold| = %s, iterations cold %.2f vs warm %.2f per "
                  "re-solve; dual residual max %s; %.1f s (ALGLIB %.1f s)\n",
                  total.warm_checked, total.junk_checked, Fmt(total.max_warm_dx).c_str(),
                  static_cast<double>(warm_cold_iterations_) / std::max(1, total.warm_checked),
                  static_cast<double>(total.warm_iterations) / std::max(1, total.warm_checked),
                  Fmt(total.max_dual).c_str(), seconds, alglib_seconds_);
    os << line;
  }

  int failures() const { return failures_; }
  const Stats Total() const {
    Stats total;
    for (const auto& [cat, kinds] : stats_) {
      for (const auto& [kind, s] : kinds) total.Merge(s);
    }
    return total;
  }

 private:
  static void PrintRow(std::ostream& os, const std::string& cat, const std::string& kind,
                       const Stats& s) {
    auto get = [&s](const char* k) {
      const auto it = s.statuses.find(k);
      return it == s.statuses.end() ? 0 : it->second;
    };
    const int opt = get("optimal");
    const int inf = get("infeasible");
    char line[512];
    std::snprintf(
        line, sizeof(line),
        "%-14s %-31s %7d %7d %7d %5d %4d %8s %8s %8s %8s %8s %6d %6d %5d %5d %8s %8s %8s %8s %6d\n",
        cat.c_str(), kind.c_str(), s.count, opt, inf, s.count - opt - inf, s.mismatches,
        Fmt(s.max_kkt).c_str(), Fmt(s.max_stationarity).c_str(), Fmt(s.max_primal).c_str(),
        Fmt(s.max_complementarity).c_str(), Fmt(s.max_known_dx).c_str(), s.alglib_compared,
        s.alglib_status_agree, s.alglib_bleic, s.alglib_worse, Fmt(s.max_alglib_df).c_str(),
        Fmt(s.max_alglib_dx).c_str(), Fmt(s.max_alglib_viol_when_optimal).c_str(),
        Fmt(s.min_alglib_viol_when_infeasible).c_str(), s.warm_checked);
    os << line;
  }

  void Fail(Stats& s, const std::string& what) {
    ++s.mismatches;
    if (++failures_ <= kMaxReportedFailures) ADD_FAILURE() << what;
  }

  void CheckOptimal(const Case& c, std::uint64_t index, const std::string& where, Stats& s) {
    const qp::KktResiduals k =
        qp::ComputeKktResiduals(c.p, solver_.x(), solver_.y_rows(), solver_.y_bounds());
    s.max_kkt = std::max(s.max_kkt, k.Max());
    s.max_stationarity = std::max(s.max_stationarity, k.stationarity);
    s.max_primal = std::max(s.max_primal, k.primal_feasibility);
    s.max_complementarity = std::max(s.max_complementarity, k.complementarity);
    s.max_dual = std::max(s.max_dual, k.dual_feasibility);
    if (k.Max() > kKktTolerance) {
      std::ostringstream os;
      os << where << ": KKT residuals stationarity " << k.stationarity << ", primal "
         << k.primal_feasibility << ", dual " << k.dual_feasibility << ", complementarity "
         << k.complementarity;
      Fail(s, os.str());
    }
    const Eigen::VectorXd x = solver_.x();
    if (c.x_star.size() > 0) {
      const double dx = RelDiff(x, c.x_star);
      s.max_known_dx = std::max(s.max_known_dx, dx);
      if (dx > kKnownXTolerance) {
        std::ostringstream os;
        os << where << ": |x - x*| = " << dx << " from the known optimum";
        Fail(s, os.str());
      }
    }
    // Warm start: the perturbed problem from this active set, versus a cold solve of it.
    const qp::QpProblem q = Perturb(c, index);
    const qp::QpWarmStart warm = solver_.active_set();
    const qp::QpResult rc = warm_solver_.Solve(q);
    const Eigen::VectorXd x_cold = warm_solver_.x();
    const qp::QpResult rw = warm_solver_.Solve(q, &warm);
    ++s.warm_checked;
    warm_cold_iterations_ += rc.iterations;
    s.warm_iterations += rw.iterations;
    if (rw.status == qp::QpStatus::kOptimal) {
      const qp::KktResiduals kw = qp::ComputeKktResiduals(
          q, warm_solver_.x(), warm_solver_.y_rows(), warm_solver_.y_bounds());
      s.max_kkt = std::max(s.max_kkt, kw.Max());
      if (kw.Max() > kKktTolerance) {
        std::ostringstream os;
        os << where << ": warm re-solve: KKT residual " << kw.Max();
        Fail(s, os.str());
      }
    }
    if (c.ambiguous) return;  // the optimum of the perturbed problem is not well defined
    if (rc.status != qp::QpStatus::kOptimal || rw.status != qp::QpStatus::kOptimal) {
      Fail(s, where + ": perturbed problem: cold " + ToString(rc.status) + ", warm " +
                  ToString(rw.status));
      return;
    }
    const double dw = RelDiff(warm_solver_.x(), x_cold);
    s.max_warm_dx = std::max(s.max_warm_dx, dw);
    if (dw > kWarmXTolerance) {
      std::ostringstream os;
      os << where << ": warm and cold solves differ by " << dw;
      Fail(s, os.str());
    }
    // A wrong warm start (random sides) must cost iterations only.
    const qp::QpWarmStart junk = RandomActiveSet(q, index);
    const qp::QpResult rj = warm_solver_.Solve(q, &junk);
    ++s.junk_checked;
    const double dj =
        rj.status == qp::QpStatus::kOptimal ? RelDiff(warm_solver_.x(), x_cold) : kInf;
    s.max_warm_dx = std::max(s.max_warm_dx, dj);
    if (dj > kWarmXTolerance) {
      std::ostringstream os;
      os << where << ": random warm start: " << ToString(rj.status) << ", |x - x_cold| = " << dj;
      Fail(s, os.str());
    }
  }

  // Infeasible problems stay infeasible from any warm start.
  void CheckInfeasibleWarm(const Case& c, std::uint64_t index, const std::string& where, Stats& s) {
    const qp::QpWarmStart junk = RandomActiveSet(c.p, index);
    const qp::QpResult rj = warm_solver_.Solve(c.p, &junk);
    ++s.junk_checked;
    if (rj.status != qp::QpStatus::kInfeasible) {
      Fail(s, where + ": random warm start gives " + ToString(rj.status));
    }
  }

  void CheckAlglib(const Case& c, const qp::QpResult& r, const std::string& where, Stats& s) {
    ++s.alglib_compared;
    const auto start = std::chrono::steady_clock::now();
    // ALGLIB's dense IPM does not always say "infeasible" (negative termination type): on most
    // infeasible problems here it stops with type 7 ("no further progress") at a point that
    // violates the constraints. Its verdict is therefore read from its point: feasible if it
    // terminated normally at a point within kAlglibFeasible (relative, KKT definition). On
    // nearly dependent equalities (cond(A H⁻¹ Aᵀ) ~ 1/ε²) the IPM also stalls (type 7) at
    // violations of 1e-8 … 1e-7; then ALGLIB's active-set BLEIC solver gives the second opinion.
    const double feasible = c.ill_conditioned ? kAlglibFeasibleIll : kAlglibFeasible;
    AlglibSolution a = SolveWithAlglib(c.p, /*bleic=*/false);
    double viol = a.x.allFinite() ? PrimalViolation(c.p, a.x) : kInf;
    if (!(a.termination_type > 0 && viol <= feasible)) {
      ++s.alglib_bleic;
      a = SolveWithAlglib(c.p, /*bleic=*/true);
      viol = a.x.allFinite() ? PrimalViolation(c.p, a.x) : kInf;
    }
    alglib_seconds_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool alglib_ok = a.termination_type > 0 && viol <= feasible;
    const bool ours_ok = r.status == qp::QpStatus::kOptimal;
    if (ours_ok) {
      s.max_alglib_viol_when_optimal = std::max(s.max_alglib_viol_when_optimal, viol);
    } else {
      s.min_alglib_viol_when_infeasible = std::min(s.min_alglib_viol_when_infeasible, viol);
    }
    if (alglib_ok == ours_ok) {
      ++s.alglib_status_agree;
    } else if (!c.ambiguous) {
      std::ostringstream os;
      os << where << ": ALGLIB termination type " << a.termination_type << ", violation " << viol
         << "; ours " << ToString(r.status);
      Fail(s, os.str());
    }
    if (!alglib_ok || !ours_ok) return;
    const Eigen::VectorXd x = solver_.x();
    const double fa = Objective(c.p, a.x);
    const double scale = ObjectiveScale(c.p, x);
    const double df = std::abs(fa - r.objective) / scale;
    const double dx = RelDiff(a.x, x);
    s.max_alglib_df = std::max(s.max_alglib_df, df);
    s.max_alglib_dx = std::max(s.max_alglib_dx, dx);
    // Duality bounds (see the tolerances): with our multipliers y,
    //   f(x_a) ≥ f* − Σ|y_i| viol_i(x_a),  f* ≥ f(x_ours) − Σ|y_i| viol_i(x_ours),
    //   (μ/2) |x_a − x*|² ≤ f(x_a) − f* + Σ|y_i| viol_i(x_a),
    // each first bound weakened by |ρ|₂ |x_a − x|₂ for our stationarity residual ρ and by
    // Σ|y_i| |slack_i(x)| for our complementarity residual (exact multipliers and active
    // constraints do not exist in floating point). ALGLIB below the first bound would prove our
    // optimum wrong. ALGLIB above the second is ALGLIB stopping short: on nearly dependent rows
    // both its IPM and BLEIC do so (by up to 4e-2 relative; there x0 is often the only feasible
    // point, and our x matches it to 2e-10), so it is counted (column "worse") but fails the
    // test only on the well-conditioned kinds.
    const Eigen::VectorXd rho = c.p.H * x + c.p.g - c.p.A.transpose() * solver_.y_rows() -
                                Eigen::VectorXd(solver_.y_bounds());
    const double dual_a =
        DualWeightedViolation(c.p, a.x, solver_.y_rows(), solver_.y_bounds()) +
        rho.norm() * (a.x - x).norm() +
        DualWeightedSlack(c.p, x, solver_.y_rows(), solver_.y_bounds()) +
        DualRoundoff(c.p,
                     std::max({1.0, x.lpNorm<Eigen::Infinity>(), a.x.lpNorm<Eigen::Infinity>()}),
                     solver_.y_rows(), solver_.y_bounds());
    const double dual_ours = DualWeightedViolation(c.p, x, solver_.y_rows(), solver_.y_bounds());
    const double slack = kAlglibObjectiveTolerance * scale;
    const bool alglib_worse = fa > r.objective + dual_ours + slack;
    if (alglib_worse) ++s.alglib_worse;
    if (fa < r.objective - dual_a - slack || (alglib_worse && !c.ill_conditioned)) {
      std::ostringstream os;
      os << where << ": |f - f_alglib| = " << df << " relative (ours " << r.objective << ", ALGLIB "
         << fa << ", dual bounds " << dual_a << ", " << dual_ours << "; ALGLIB's violation " << viol
         << ")";
      Fail(s, os.str());
    }
    const double x_bound =
        std::sqrt(2.0 * std::max(0.0, fa - r.objective + dual_a + 1e-12 * scale) / c.mu);
    if (c.mu > 0.0 && (a.x - x).norm() > x_bound * (1.0 + 1e-6) + 1e-9 * std::max(1.0, x.norm())) {
      std::ostringstream os;
      os << where << ": |x - x_alglib| = " << (a.x - x).norm() << " > the strong-convexity bound "
         << x_bound << " (f_alglib - f = " << fa - r.objective << ", dual bound " << dual_a
         << ", mu " << c.mu << ")";
      Fail(s, os.str());
    }
  }

 private:
  qp::QpSolver solver_;
  qp::QpSolver warm_solver_;
  std::map<Category, std::map<std::string, Stats>> stats_;
  int failures_ = 0;
  long long warm_cold_iterations_ = 0;
  double alglib_seconds_ = 0.0;
};

TEST(QpCampaignTest, HundredThousandRandomProblemsOfIkSizes) {
  const double scale = CampaignScale();
  const int count = std::max(1000, static_cast<int>(std::lround(kBaseCount * scale)));
  if (scale >= 1.0) {
    EXPECT_GE(count, 100000);
  }
  Campaign campaign;
  const auto start = std::chrono::steady_clock::now();
  if (const char* only = std::getenv("REFLEX_CAMPAIGN_ONLY")) {
    const std::uint64_t index = std::strtoull(only, nullptr, 10);
    if (const char* dump = std::getenv("REFLEX_CAMPAIGN_DUMP")) {
      const Case c = MakeCase(index);
      engine::WriteQpFile(dump, c.p);
      std::printf("wrote %s (%s/%s), x0 =", dump, CategoryName(c.category), c.kind.c_str());
      for (int j = 0; j < c.x0.size(); ++j) std::printf(" %.17g", c.x0(j));
      std::printf("\n");
    }
    campaign.Run(index);
  } else {
    for (int i = 0; i < count; ++i) campaign.Run(static_cast<std::uint64_t>(i));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream os;
  campaign.Report(os, seconds);
  std::printf("QP campaign, %d problems (REFLEX_CAMPAIGN_SCALE = %g):\n%s", campaign.Total().count,
              scale, os.str().c_str());
  EXPECT_EQ(campaign.failures(), 0);
  const Stats total = campaign.Total();
  RecordProperty("problems", std::to_string(total.count));
  RecordProperty("max_kkt_residual", Fmt(total.max_kkt));
  RecordProperty("max_alglib_objective_difference", Fmt(total.max_alglib_df));
}

}  // namespace
}  // namespace reflex::ik::qp
