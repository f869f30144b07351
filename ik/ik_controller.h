#pragma once

/// @file
/// The manipulability-aware QP inverse-kinematics controller of Dufour and Suleiman, extended
/// with pose feedback, moving obstacles, smooth barrier activation, exact derivatives, convexity
/// safeguards and a chain of safe fallbacks.
///
/// Each tick solves, in the joint velocities q̇ (strict form) or in Z = [q̇; δ] (relaxed form):
///
///   min ½ q̇ᵀ (Q − α ε T² H_m) q̇ − α T ∇mᵀ q̇ (+ ½ f_e(t) δᵀδ)            (paper eq. 10)
///   s.t. J q̇ (+ δ) = V_ref + K e                       tip task, e = pose error     (eq. 2)
///        q̇⁻ ≤ q̇ ≤ q̇⁺                                 joint dampers                  (eq. 3)
///        −nᵀ J(q, p₁) q̇ ≤ ξ (d − d_s − μ)/(d_i − d_s) − nᵀ v_obs + ξ φ(d)   per d ≤ d_i  (5–6)
///        δ⁻ ≤ δ ≤ δ⁺                                 relaxed form only
///        ∇mᵀ q̇ ≥ −λ (m − m_min)/T                     optional manipulability floor
///        the rows of the other optional kinds            ik/constraints/registry.cc
///
/// Normal convention: n is the unit vector from the obstacle's closest point p₂ to the link's
/// closest point p₁, so d grows along n and ḋ = nᵀ(J q̇ − v_obs). The static damper of the paper
/// is the case v_obs = 0. φ(d) = ((d − d_b)/(d_i − d))² on (d_b, d_i), 0 below d_b, with
/// d_b = d_i − β(d_i − d_s): it makes the bound go to +∞ as d → d_i, so a pair that enters the
/// influence zone adds a constraint that is not yet binding, and the command changes
/// continuously (no chattering when barriers switch on). β = 0 gives the paper's hard switch.
///
/// Convexity: with ε = 1, Q − α ε T² H_m can be indefinite; its eigenvalues are clipped at
/// `min_hessian_eigenvalue` (TickDiagnostics::hessian_clipped says so).
///
/// Fallbacks, in order (TickDiagnostics::fallback):
///  1. the configured problem (strict, or relaxed with the stiffness profile);
///  2. if infeasible: the relaxed problem with an unbounded slack of weight Q_high, so only the
///     joint and collision constraints must hold;
///  3. if even those conflict (an obstacle faster than the arm can retreat): the same with one
///     extra slack s ≥ 0 shared by all collision rows, weighted by `violation_weight`, which
///     minimises the largest violation; the violation is reported;
///  4. if that fails too (numerical trouble): a safe stop, q̇ = the point of the joint bounds
///     closest to zero. A solve that reports QpStatus::kUnbounded (a broken problem: every
///     variable of a well-formed tick has finite bounds) goes straight to the safe stop, with that
///     status in TickDiagnostics::qp_status.
/// After the solve the command is checked against the bounds and rows it had to meet; a
/// violation beyond `check_tolerance` is reported (TickDiagnostics::check_failed), never hidden.
///
/// Layout: the QP is built from named blocks (ik/constraints/constraint_block.h): the variables
/// q̇, δ, s (QpVariableLayout) and one ConstraintBlock per constraint kind in the registry's order
/// (ik/constraints/registry.cc): task, collision pairs, floor, then the other optional kinds
/// (after the floor, so that the rows of the first kinds keep their places). Each kind builds,
/// fills, checks and names its own rows; QpLayout places them every tick. Diagnostics name the
/// rows that bind, are violated or were in an infeasibility verdict (TickDiagnostics::qp_binding
/// …).
///
/// QP size: each tick's QP has exactly the rows it needs: the 6 task rows, one row per collision
/// pair with d < d_i (at most max_collision_rows), the floor row when the floor is on and the
/// rows of each other kind that is on; no padding. The storage is allocated at construction for the
/// largest case and only the rows in use are filled and solved (QpProblemView), so the size changes
/// from tick to tick without allocation.
///
/// Warm start: each of the four problems is warm-started from the active set of its own last
/// optimal solve, carried over row by row within each block by the row's key
/// (ConstraintBlock::Key): task rows and bounds by position, the floor row if it was there, and
/// each collision row by its pair (CollisionRow::id when ≥ 0, else its index in the caller's
/// array), so a pair that enters or leaves the influence zone does not shift the
/// others' sides. A new pair starts inactive. (Any warm start gives the same optimum; a good one
/// saves iterations.)
///
/// Real time: Tick() does not allocate, throw or do I/O. The QP of the last tick is available
/// through last_problem() for dumping by the caller.

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "ik/collision_row.h"
#include "ik/constraints/constraint_block.h"
#include "ik/joint_limit_damper.h"
#include "ik/kinematic_chain.h"
#include "ik/manipulability.h"
#include "ik/qp/qp_solver.h"
#include "ik/stiffness_profile.h"

namespace reflex::ik {

using Vector6d = Eigen::Matrix<double, 6, 1>;
enum class DerivativeMethod { kExact, kFiniteDifference };

struct RelaxationOptions {
  bool enabled = false;  ///< Solve the relaxed form every tick (the paper's §II-B).
  StiffnessProfileOptions stiffness;
  /// Bounds on δ (linear m/s for the first three, angular rad/s for the last three).
  Vector6d delta_lower = (Vector6d() << -0.1, -0.1, -0.1, -0.2, -0.2, -0.2).finished();
  Vector6d delta_upper = (Vector6d() << 0.1, 0.1, 0.1, 0.2, 0.2, 0.2).finished();
};

/// The most collision rows the controller keeps (ControllerOptions::max_collision_rows).
inline constexpr int kMaxCollisionRows = 200;

struct ControllerOptions {
  double dt = 0.01;      ///< Control period T [s].
  double alpha = 0.0;    ///< α ≥ 0, weight of the manipulability term.
  double epsilon = 0.0;  ///< ε ∈ [0, 1]: 0 first order, 1 second order (eq. 9).
  DerivativeMethod derivatives = DerivativeMethod::kExact;
  ManipulabilityOptions manipulability;
  /// m_max used for the normalised index in diagnostics (the stored estimate); ≤ 0: report 0.
  double m_max = 0.0;
  double joint_weight = 1.0;  ///< Q = joint_weight · I (the paper uses the identity).
  /// K for the position error [1/s]. K·T = 0.2 removes a fifth of the error each tick, which
  /// keeps the drift of a sampled loop (first-order integration of the command) below 1e-4 m.
  double position_gain = 20.0;
  double orientation_gain = 20.0;  ///< K for the orientation error [1/s].
  /// Caps on the feedback terms |K e| [m/s] and [rad/s]. The feedback only corrects drift; a
  /// large error (a path blocked by an obstacle, a hand far from its goal after a fallback) must
  /// not turn into a fast arm, whose distance rows (first order in the motion) would be less
  /// accurate. ≤ 0 or infinity: no cap.
  double max_feedback_speed = 0.25;
  double max_feedback_rate = 0.5;
  JointDamperOptions joint_damper;
  double influence_distance = 0.15;  ///< d_i [m].
  double security_distance = 0.03;   ///< d_s [m], 0 ≤ d_s < d_i.
  double collision_gain = 0.5;       ///< ξ [m/s]; ξ·T ≤ d_i − d_s.
  /// μ [m]: the distance rows stop the approach at d_s + μ instead of d_s. A row is the
  /// linearisation of d(q) at the tick; the true distance after a tick differs from the
  /// predicted one by a second-order term (seen ≤ 1e-6 m on Baxter at its speeds), and a real
  /// arm lags its velocity command: retreating from an obstacle that approaches at v, a servo
  /// of time constant τ falls behind by about v·τ (0.12 m/s × 5 ms = 0.6 mm for the intruder
  /// scenario). μ = 1 mm covers both, so the arm never comes within d_s. 0: the paper's damper.
  double security_margin = 1e-3;
  double activation_blend = 0.2;  ///< β ∈ [0, 1) of the smooth activation.
  int max_collision_rows =
      40;  ///< Rows beyond this (nearest first) are dropped; ≤ kMaxCollisionRows.
  /// The optional constraint kinds' own parameters (the floor's m_min and λ, the hand speed
  /// cap's v_max, …), by the key each kind declares in its .cc file (ik/constraints/): the
  /// scenario key under `controller:`. Read at set-up only. A key not set has its default.
  constraints::ConstraintParameters parameters;
  RelaxationOptions relaxation;
  double min_hessian_eigenvalue = 1e-3;  ///< Eigenvalue floor of the q̇ block, × joint_weight.
  double violation_weight = 1e6;         ///< Weight of the shared collision slack (fallback 3).
  double check_tolerance = 1e-6;         ///< Post-solve check tolerance (absolute).
  qp::QpSolverOptions qp;

  /// Checks every field: the one home of the controller's ranges (the scenario loader reports
  /// these at the key's FILE:LINE:COL through engine::Simulator::Check()). On failure *error is
  /// "controller.FIELD: found VALUE; expected RANGE" and *field is FIELD, the member's name or
  /// a constraint parameter's key (dotted inside relaxation; "joint_damper", "relaxation" and "qp"
  /// for their own checks, "joints" for num_joints). The registered kinds' parameters are checked
  /// against their declared ranges, and a key set in `parameters` that no kind declares is refused
  /// ("controller.KEY: found an unknown constraint parameter; expected one of …").
  bool IsValid(int num_joints, std::string* error, std::string* field = nullptr) const;

  /// Sets a constraint kind's parameter by its key (declared in the kind's .cc file).
  /// Set-up only (allocates).
  ControllerOptions& SetParameter(const std::string& key, double value) {
    parameters.Set(key, value);
    return *this;
  }
  /// The value of a constraint kind's parameter: the one set, else its declared default; NaN for
  /// a key that is neither set nor registered.
  double Parameter(const std::string& key) const;

  /// The `paper` preset: only what Dufour and Suleiman's equations (2)–(10) contain.
  ///  - Collision rows (5–6) as printed: μ = security_margin = 0 (the approach stops at d_s
  ///    itself), β = activation_blend = 0 (the row switches on at d = d_i, hard).
  ///  - Joint rows (3): the velocity damper with the URDF velocity limits and no joint
  ///    acceleration limit (joint_damper.max_acceleration = ∞).
  ///  - Task (2): J q̇ = ṙ with no cap on the drift feedback (max_feedback_speed/rate = 0).
  /// Where the paper is silent, the values are Reflex's, stated here so that nothing is hidden:
  ///  - pose feedback K = 20/s: (2) as printed integrates open loop and drifts by the
  ///    first-order error of the sampled loop; the paper's runs "precisely track" the path, so
  ///    some correction of ṙ is implied; K·T = 0.2 removes a fifth of the error per tick;
  ///  - the damper's ρ_i = 0.15 rad, ρ_s = 0.02 rad, ξ = 1 rad/s (not given; [10]'s form);
  ///  - d_i = 0.15 m, d_s = 0.03 m, ξ = 0.5 m/s for the obstacle rows (not given);
  ///  - Q = I (given), T = 0.01 s (given), exact ∇m and H_m (the paper's central differences
  ///    are selectable with derivatives: finite_difference);
  ///  - ε = 1 makes Q − αT²H_m indefinite for large α; its eigenvalues are clipped at 1e-3 so
  ///    the QP stays convex (the paper's qpOASES would stop on a non-convex QP);
  ///  - no manipulability floor (not in the paper), the relaxation's stiffness profile and δ
  ///    bounds as in RelaxationOptions (the paper gives neither Q_low, T_ρ nor δ±).
  static ControllerOptions Paper();
  /// The `reflex` preset: the defaults above (1 mm margin μ, smooth activation β = 0.2,
  /// 10 rad/s² acceleration limit, feedback capped at 0.25 m/s and 0.5 rad/s).
  static ControllerOptions Reflex();
};

enum class Fallback {
  kNone,             ///< The configured problem was solved.
  kRelaxed,          ///< Fallback 2: relaxed with an unbounded slack.
  kSoftConstraints,  ///< Fallback 3: collision rows softened, violation minimised.
  kSafeStop,         ///< Fallback 4: no QP could be solved; safe stop.
};
const char* ToString(Fallback fallback);

/// What the controller reports every tick.
struct TickDiagnostics {
  Fallback fallback = Fallback::kNone;
  qp::QpStatus qp_status = qp::QpStatus::kOptimal;     ///< Status of the solve whose x was used.
  qp::QpStatus first_status = qp::QpStatus::kOptimal;  ///< Status of the configured problem.
  int iterations = 0;          ///< QP iterations over every solve of the tick.
  int active_constraints = 0;  ///< Working-set size of the last solve (rows and bounds).
  int qp_rows = 0;             ///< General rows of the last QP solved (no padding), 0 if none.
  int collision_rows = 0;      ///< Rows with d ≤ d_i given to the QP.
  double min_distance = std::numeric_limits<double>::infinity();  ///< Over the rows given.
  double slack_norm = 0.0;                                        ///< |δ| (relaxed forms), else 0.
  double collision_violation = 0.0;  ///< The shared slack s of fallback 3 [m/s].
  double m = 0.0;                    ///< Manipulability at the measured q.
  double m_normalised = 0.0;         ///< m / m_max, if m_max was given.
  double position_error = 0.0;       ///< |p_ref − p| [m].
  double orientation_error = 0.0;    ///< Angle of R_ref Rᵀ [rad].
  bool hessian_clipped = false;
  bool acceleration_limit_yielded = false;
  bool joint_beyond_security = false;
  bool check_failed = false;     ///< The command broke a constraint it had to meet.
  double check_violation = 0.0;  ///< Largest such violation.
  bool invalid_input = false;    ///< Non-finite q, reference or row: safe stop.
  /// Named rows (ik/constraints/constraint_block.h; names by IkController::RowName):
  ///  - qp_binding: the inequality rows and bounds in the final working set of the solve whose
  ///    x was used (the task's equality rows are always in it and not listed);
  ///  - qp_violated: the rows and bounds the command breaks by more than check_tolerance (the
  ///    checked ones make check_failed; the collision rows softened by fallback 3 are listed
  ///    too: the rows the violation slack s let through);
  ///  - qp_conflict: when a solve of the tick was infeasible (the last such solve: the
  ///    configured problem, or fallback 2 when it failed too), the rows and bounds the solver's
  ///    verdict rests on (QpSolver::conflict(): the constraint it could not add and the
  ///    working-set constraints of the dual ray, which together have no common point; its
  ///    inequalities are listed first, the task's equality rows after them).
  constraints::QpRowList qp_binding, qp_violated, qp_conflict;
  /// Wall time of the tick's QP solves (every Solve call, fallbacks included; not the QP
  /// assembly nor the derivatives) [s]. Not deterministic.
  double solve_time_s = 0.0;
};

/// The tip reference at time t: pose X_BT_ref and twist V_ref = [v; ω] in B.
struct TipReference {
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  Vector6d V = Vector6d::Zero();
};

class IkController {
 public:
  /// @param chain must outlive the controller.
  /// @throws std::exception (reflex::InputError) if !options.IsValid().
  IkController(const KinematicChain& chain, const ControllerOptions& options);

  /// Forgets the previous command and warm starts (call before a new run).
  void Reset();

  /// One control tick: returns the joint-velocity command for the measured q at time t (t is
  /// the time since the start of the task, used by the stiffness profile).
  /// Never throws, never allocates; the command is always finite.
  const JointVector& Tick(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const TipReference& reference, const CollisionRow* rows, int num_rows);

  /// Fault injection and tests: limits the QP of the configured problem (strict or relaxed) to
  /// `max_iterations` ≥ 0 iterations and drops its warm start (0: the solve stops before its
  /// first iteration and reports kMaxIterations, whatever the problem); < 0 restores
  /// options().qp.max_iterations. The fallbacks keep the configured limit. Does not allocate or
  /// throw.
  void SetConfiguredProblemIterationLimit(int max_iterations);

  const JointVector& command() const { return command_; }
  const TickDiagnostics& diagnostics() const { return diagnostics_; }
  /// A copy of the QP whose solution was used on the last tick, with exactly the rows solved
  /// (for --dump-qp and tests). Allocates: not for the real-time loop.
  qp::QpProblem last_problem() const;
  const ControllerOptions& options() const { return options_; }
  const KinematicChain& chain() const { return chain_; }

  /// Set-up: the collision pairs' names by CollisionRow::id (e.g. "left_w1 ↔ ball"), for
  /// RowName. Allocates. Pairs without a name are called "pair <id>".
  void SetCollisionPairNames(std::vector<std::pair<int, std::string>> names);
  /// The name of a row of TickDiagnostics::qp_binding etc.: "task vx", "joint left_w1 lower",
  /// "collision left_lower_forearm ↔ intruder", "manipulability floor", "task slack vx upper",
  /// "collision slack", "hand speed x upper". Allocates: not for the control tick.
  std::string RowName(const constraints::QpRowRef& row) const;
  /// The constraint blocks in QP row order (set-up; their sizes are the last tick's).
  const constraints::QpLayout& layout() const { return layout_; }
  /// The tip pose at the q of the last tick.
  const Eigen::Isometry3d& tip_pose() const { return data_.X_BT; }

 private:
  using ProblemKind = constraints::QpForm;
  static constexpr ProblemKind kStrict = constraints::QpForm::kStrict,
                               kRelaxed = constraints::QpForm::kRelaxed,
                               kRelaxedFallback = constraints::QpForm::kRelaxedFallback,
                               kSoft = constraints::QpForm::kSoft;

  void BuildCommon(const TipReference& reference, const CollisionRow* rows, int num_rows, double t);
  void FillProblem(ProblemKind kind, double slack_weight);
  bool SolveProblem(ProblemKind kind);
  const qp::QpWarmStart& CarriedWarmStart(ProblemKind kind);
  double CheckCommand(ProblemKind kind);
  void ListRows(const qp::QpWarmStart& sides, ProblemKind kind, bool equalities,
                constraints::QpRowList* list) const;
  void SafeStop();

  const KinematicChain& chain_;
  ControllerOptions options_;
  int n_ = 0;
  StiffnessProfile stiffness_;
  ManipulabilityEvaluator manipulability_;
  KinematicsData data_;
  Eigen::SelfAdjointEigenSolver<JointMatrix> eigen_solver_;
  JointVector q_;  // The measured q of the current tick.
  Jacobian J_;
  JointVector grad_;
  JointMatrix hessian_;
  JointMatrix Hq_;  // The q̇ block of the Hessian after clipping.
  JointVector gq_;
  JointVector lo_, hi_;
  double relax_weight_ = 0.0;

  // The constraint blocks (ik/constraints/registry.cc) and where their rows are this tick.
  std::vector<std::unique_ptr<constraints::ConstraintBlock>> blocks_;
  constraints::QpLayout layout_;
  constraints::QpRowNames names_;

  // Per problem kind: storage for the most rows, the rows in use this tick, and what the last
  // optimal solve's active set refers to (per block its first row and size, and each row's key).
  std::array<qp::QpProblem, 4> problems_;
  std::array<int, 4> num_rows_{};
  std::array<qp::QpSolver, 4> solvers_;
  std::array<bool, 4> has_warm_start_{};
  std::array<qp::QpWarmStart, 4> warm_;
  std::array<std::vector<int>, 4> solved_keys_;
  std::array<std::vector<int>, 4> solved_offset_;
  std::array<std::vector<int>, 4> solved_size_;
  bool cut_configured_ = false;  // SetConfiguredProblemIterationLimit(0)
  ProblemKind used_problem_ = kStrict;

  JointVector command_;
  JointVector previous_command_;
  TickDiagnostics diagnostics_;
};

}  // namespace reflex::ik
