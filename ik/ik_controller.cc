#include "ik/ik_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "ik/errors.h"

namespace reflex::ik {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
bool Finite(double v) { return std::isfinite(v); }

int NumVars(int n, int kind) {
  return constraints::QpVariableLayout::For(static_cast<constraints::QpForm>(kind), n).num_vars;
}
int K(constraints::QpForm form) { return static_cast<int>(form); }

}  // namespace

const char* ToString(Fallback fallback) {
  switch (fallback) {
    case Fallback::kNone:
      return "none";
    case Fallback::kRelaxed:
      return "relaxed";
    case Fallback::kSoftConstraints:
      return "soft_constraints";
    case Fallback::kSafeStop:
      return "safe_stop";
  }
  return "unknown";
}

bool ControllerOptions::IsValid(int num_joints, std::string* error, std::string* field) const {
  // "controller.FIELD: found VALUE; expected RANGE", and FIELD in *field.
  auto fail = [error, field](const std::string& key, const std::string& found,
                             const std::string& expected) {
    if (error != nullptr)
      *error = "controller." + key + ": found " + found + "; expected " + expected;
    if (field != nullptr) *field = key;
    return false;
  };
  auto text = [](double v) {
    if (std::isnan(v)) return std::string(".nan");
    if (std::isinf(v)) return std::string(v > 0 ? ".inf" : "-.inf");
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.6g", v);
    return std::string(buffer);
  };
  if (!Finite(dt) || !(dt > 0.0)) return fail("dt", text(dt), "a number > 0 (the period T, s)");
  if (!Finite(alpha) || alpha < 0.0) return fail("alpha", text(alpha), "a finite number >= 0");
  if (!Finite(epsilon) || epsilon < 0.0 || epsilon > 1.0) {
    return fail("epsilon", text(epsilon), "a number in [0, 1] (0: first order, 1: second order)");
  }
  if (!Finite(joint_weight) || !(joint_weight > 0.0)) {
    return fail("joint_weight", text(joint_weight), "a number > 0");
  }
  for (const auto& [key, gain] : {std::pair<const char*, double>{"position_gain", position_gain},
                                  {"orientation_gain", orientation_gain}}) {
    if (!Finite(gain) || gain < 0.0 || gain * dt > 1.0) {
      return fail(key, text(gain), "a number in [0, 1/dt] = [0, " + text(1.0 / dt) + "]");
    }
  }
  for (const auto& [key, limit] :
       {std::pair<const char*, double>{"max_feedback_speed", max_feedback_speed},
        {"max_feedback_rate", max_feedback_rate}}) {
    if (std::isnan(limit) || limit < 0.0) {
      return fail(key, text(limit), "a number >= 0 (0 or .inf: no limit)");
    }
  }
  std::string damper_error;
  if (!joint_damper.IsValid(dt, &damper_error)) {
    return fail("joint_damper", "options that do not satisfy it",
                damper_error + " (dt = " + text(dt) + " s)");
  }
  if (!Finite(security_distance) || security_distance < 0.0) {
    return fail("security_distance", text(security_distance), "a finite number >= 0");
  }
  if (!Finite(influence_distance) || !(influence_distance > security_distance)) {
    return fail("influence_distance", text(influence_distance),
                "d_i > d_s (security_distance = " + text(security_distance) + ")");
  }
  if (!Finite(security_margin) || security_margin < 0.0 ||
      !(security_distance + security_margin < influence_distance)) {
    return fail("security_margin", text(security_margin),
                "a number >= 0 with d_s + margin < d_i (d_i - d_s = " +
                    text(influence_distance - security_distance) + ")");
  }
  if (!Finite(collision_gain) || !(collision_gain > 0.0) ||
      collision_gain * dt > influence_distance - security_distance) {
    return fail("collision_gain", text(collision_gain),
                "a number > 0 with collision_gain * dt <= d_i - d_s (dt = " + text(dt) +
                    " s, d_i - d_s = " + text(influence_distance - security_distance) +
                    " m): lower the gain or the period, or widen the influence zone");
  }
  if (!Finite(activation_blend) || activation_blend < 0.0 || activation_blend >= 1.0) {
    return fail("activation_blend", text(activation_blend), "a number in [0, 1)");
  }
  if (max_collision_rows < 0 || max_collision_rows > kMaxCollisionRows) {
    return fail("max_collision_rows", std::to_string(max_collision_rows),
                "an integer in [0, " + std::to_string(kMaxCollisionRows) + "]");
  }
  // The constraint kinds' own parameters, by their declared ranges (ik/constraints/).
  for (const auto& entry : parameters.values()) {
    const std::string& key = entry.first;
    if (constraints::FindParameter(key) == nullptr) {
      std::string known;
      for (const constraints::ParameterSchema* p : constraints::RegisteredParameters()) {
        known += (known.empty() ? "" : ", ") + std::string(p->key);
      }
      return fail(key, "an unknown constraint parameter", "one of " + known);
    }
  }
  for (const constraints::ParameterSchema* p : constraints::RegisteredParameters()) {
    const double value = Parameter(p->key);
    if (!p->Accepts(value)) return fail(p->key, text(value), p->Expected());
  }
  if (relaxation.enabled) {
    std::string e;
    if (!relaxation.stiffness.IsValid(&e)) {
      return fail("relaxation", "a stiffness profile that does not satisfy it", e);
    }
  }
  // delta_upper first: the scenario loader sets delta_lower = -delta_upper when only delta_upper
  // is given, so a bad delta_upper is named as itself. NaN fails both comparisons.
  if (!(relaxation.delta_upper.array() >= 0.0).all()) {
    return fail("relaxation.delta_upper", "a negative or NaN bound", "6 numbers >= 0");
  }
  if (!(relaxation.delta_lower.array() <= 0.0).all()) {
    return fail("relaxation.delta_lower", "a positive or NaN bound", "6 numbers <= 0");
  }
  if (!Finite(min_hessian_eigenvalue) || !(min_hessian_eigenvalue > 0.0)) {
    return fail("min_hessian_eigenvalue", text(min_hessian_eigenvalue), "a number > 0");
  }
  if (!Finite(violation_weight) || !(violation_weight > 0.0)) {
    return fail("violation_weight", text(violation_weight), "a number > 0");
  }
  if (!Finite(check_tolerance) || !(check_tolerance > 0.0)) {
    return fail("check_tolerance", text(check_tolerance), "a number > 0");
  }
  if (num_joints < 1 || num_joints > kMaxJoints) {
    return fail("joints", std::to_string(num_joints),
                "a chain of 1 to " + std::to_string(kMaxJoints) + " joints");
  }
  std::string qp_error;
  if (!qp.IsValid(&qp_error)) return fail("qp", "options that do not satisfy it", qp_error);
  return true;
}

double ControllerOptions::Parameter(const std::string& key) const {
  if (const double* value = parameters.Find(key)) return *value;
  if (const constraints::ParameterSchema* p = constraints::FindParameter(key)) return p->fallback;
  return std::numeric_limits<double>::quiet_NaN();
}

ControllerOptions ControllerOptions::Reflex() { return ControllerOptions(); }

ControllerOptions ControllerOptions::Paper() {
  ControllerOptions o;
  o.security_margin = 0.0;
  o.activation_blend = 0.0;
  o.joint_damper.max_acceleration = kInf;
  o.max_feedback_speed = 0.0;
  o.max_feedback_rate = 0.0;
  return o;
}

namespace {
const ControllerOptions& Validated(const ControllerOptions& options, int n) {
  std::string error;
  if (!options.IsValid(n, &error)) throw InputError(error);
  return options;
}
StiffnessProfileOptions ProfileOptions(const ControllerOptions& o) {
  // The profile is only evaluated when relaxation is enabled; otherwise a valid placeholder.
  return o.relaxation.enabled ? o.relaxation.stiffness : StiffnessProfileOptions{};
}
}  // namespace

IkController::IkController(const KinematicChain& chain, const ControllerOptions& options)
    : chain_(chain),
      options_(Validated(options, chain.num_joints())),
      n_(chain.num_joints()),
      stiffness_(ProfileOptions(options_)),
      manipulability_(chain, options_.manipulability),
      data_(chain.MakeData()),
      eigen_solver_(chain.num_joints()),
      blocks_(constraints::MakeConstraintBlocks(options_, chain)),
      layout_(&blocks_),
      solvers_{{qp::QpSolver(NumVars(n_, 0), layout_.max_rows(), options_.qp),
                qp::QpSolver(NumVars(n_, 1), layout_.max_rows(), options_.qp),
                qp::QpSolver(NumVars(n_, 2), layout_.max_rows(), options_.qp),
                qp::QpSolver(NumVars(n_, 3), layout_.max_rows(), options_.qp)}} {
  const int rows = layout_.max_rows();
  for (int k = 0; k < 4; ++k) {
    problems_[k].Resize(NumVars(n_, k), rows);
    warm_[k].rows.reserve(rows);
    warm_[k].bounds.reserve(NumVars(n_, k));
    solved_keys_[k].assign(rows, 0);
    solved_offset_[k].assign(blocks_.size(), 0);
    solved_size_[k].assign(blocks_.size(), 0);
  }
  for (const JointDescription& joint : chain.description().joints)
    names_.joints.push_back(joint.name);
  J_.setZero(6, n_);
  grad_.setZero(n_);
  hessian_.setZero(n_, n_);
  Hq_.setZero(n_, n_);
  gq_.setZero(n_);
  lo_.setZero(n_);
  hi_.setZero(n_);
  q_.setZero(n_);
  command_.setZero(n_);
  previous_command_.setZero(n_);
  Reset();
}

void IkController::Reset() {
  has_warm_start_.fill(false);
  command_.setZero(n_);
  previous_command_.setZero(n_);
  diagnostics_ = TickDiagnostics{};
  used_problem_ = kStrict;
}

void IkController::SetCollisionPairNames(std::vector<std::pair<int, std::string>> names) {
  // By id, then name (std::sort: no temporary buffer, whose nothrow new the malloc-counting
  // tests do not replace).
  std::sort(names.begin(), names.end());
  names_.pairs = std::move(names);
}

std::string IkController::RowName(const constraints::QpRowRef& row) const {
  const char* side = row.side == qp::QpSide::kLower   ? " lower"
                     : row.side == qp::QpSide::kUpper ? " upper"
                                                      : "";
  if (row.block == constraints::QpRowRef::kJointBounds) {
    const bool known = row.key >= 0 && row.key < static_cast<int>(names_.joints.size());
    return "joint " +
           (known ? names_.joints[static_cast<std::size_t>(row.key)] : std::to_string(row.key)) +
           side;
  }
  if (row.block == constraints::QpRowRef::kTaskSlackBounds) {
    const char* const component[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
    return std::string("task slack ") + (row.key >= 0 && row.key < 6 ? component[row.key] : "?") +
           side;
  }
  if (row.block == constraints::QpRowRef::kViolationBound) return "collision slack";
  if (row.block < 0 || row.block >= static_cast<int>(blocks_.size())) return "row ?";
  return blocks_[static_cast<std::size_t>(row.block)]->RowName(row.key, row.side, names_);
}

qp::QpProblem IkController::last_problem() const {
  return qp::QpProblemView(problems_[K(used_problem_)], num_rows_[K(used_problem_)]).ToProblem();
}

void IkController::BuildCommon(const TipReference& reference, const CollisionRow* rows,
                               int num_rows, double t) {
  const ControllerOptions& o = options_;
  chain_.TipJacobian(data_, &J_);

  // Manipulability and its derivatives.
  const bool need_hessian = o.epsilon > 0.0 && o.alpha > 0.0;
  double m = 0.0;
  if (o.derivatives == DerivativeMethod::kExact) {
    m = manipulability_.DerivativesFromJacobian(data_, J_, &grad_,
                                                need_hessian ? &hessian_ : nullptr);
  } else {
    // The paper's finite differences around the measured q. The evaluator runs its own forward
    // kinematics in its own workspace, so data_ keeps the measured configuration.
    m = manipulability_.GradientFiniteDifference(q_, &grad_);
    if (need_hessian) manipulability_.HessianFiniteDifference(q_, &hessian_);
  }
  diagnostics_.m = m;
  diagnostics_.m_normalised = o.m_max > 0.0 ? m / o.m_max : 0.0;

  // Cost of the q̇ block: Q − α ε T² H_m, clipped to stay convex; g = −α T ∇m.
  Hq_.setIdentity(n_, n_);
  Hq_ *= o.joint_weight;
  if (need_hessian) {
    Hq_.noalias() -= (o.alpha * o.epsilon * o.dt * o.dt) * hessian_;
    eigen_solver_.compute(Hq_);
    const double floor = o.min_hessian_eigenvalue * o.joint_weight;
    if (eigen_solver_.eigenvalues().minCoeff() < floor) {
      diagnostics_.hessian_clipped = true;
      const JointVector lambda = eigen_solver_.eigenvalues().cwiseMax(floor);
      const JointMatrix& V = eigen_solver_.eigenvectors();
      Hq_.noalias() = V * lambda.asDiagonal() * V.transpose();
    }
  }
  gq_.noalias() = (-o.alpha * o.dt) * grad_;

  // Joint bounds (the dampers: the bounds of the q̇ variables).
  const JointBoundsReport jb =
      ComputeJointVelocityBounds(chain_, o.joint_damper, o.dt, q_, previous_command_, &lo_, &hi_);
  diagnostics_.acceleration_limit_yielded = jb.acceleration_limit_yielded;
  diagnostics_.joint_beyond_security = jb.beyond_security;

  // Relaxed form: the pose feedback is scaled by the stiffness blend, 1 where f_e = Q_high (the
  // ends of the task) and 0 where f_e = Q_low, so that it does not pull the hand back onto the
  // path while the path is meant to give way (a gain K would cap the deviation at |δ⁺| / K) and
  // brings it back to the goal as the stiffness rises.
  double feedback = 1.0;
  if (o.relaxation.enabled) {
    const double q_high = o.relaxation.stiffness.q_high, q_low = o.relaxation.stiffness.q_low;
    feedback = q_high > q_low
                   ? std::clamp((stiffness_.Value(t) - q_low) / (q_high - q_low), 0.0, 1.0)
                   : 1.0;
  }

  // The constraint blocks' rows of this tick, and where they go in the QP.
  constraints::ConstraintInputs in;
  in.options = &o;
  in.chain = &chain_;
  in.data = &data_;
  in.J = &J_;
  in.gradient = &grad_;
  in.m = m;
  in.task_feedback = feedback;
  in.reference = &reference;
  in.rows = rows;
  in.num_rows = num_rows;
  for (const auto& block : blocks_) block->Build(in, &diagnostics_);
  layout_.Place();
  relax_weight_ = o.relaxation.enabled ? stiffness_.Value(t) : 0.0;
}

void IkController::FillProblem(ProblemKind kind, double slack_weight) {
  const ControllerOptions& o = options_;
  qp::QpProblem& p = problems_[K(kind)];
  const constraints::QpVariableLayout v = constraints::QpVariableLayout::For(kind, n_);
  const int n = n_;
  // H and g.
  p.H.setZero();
  p.H.topLeftCorner(n, n) = Hq_;
  p.g.setZero();
  p.g.head(n) = gq_;
  p.lb.head(n) = lo_;
  p.ub.head(n) = hi_;
  if (v.slack >= 0) {
    p.H.block(v.slack, v.slack, 6, 6).diagonal().setConstant(slack_weight);
    if (kind == kRelaxed) {
      p.lb.segment(v.slack, 6) = o.relaxation.delta_lower;
      p.ub.segment(v.slack, 6) = o.relaxation.delta_upper;
    } else {
      p.lb.segment(v.slack, 6).setConstant(-kInf);
      p.ub.segment(v.slack, 6).setConstant(kInf);
    }
  }
  if (v.violation >= 0) {
    p.H(v.violation, v.violation) = o.violation_weight;
    p.lb[v.violation] = 0.0;
    p.ub[v.violation] = kInf;
  }
  // Rows, only those in use, block after block (the layout).
  const int m = layout_.num_rows();
  num_rows_[K(kind)] = m;
  p.A.topRows(m).setZero();
  for (int b = 0; b < layout_.num_blocks(); ++b) {
    if (layout_.size(b) > 0)
      blocks_[static_cast<std::size_t>(b)]->Fill(v, kind, layout_.offset(b), &p);
  }
}

const qp::QpWarmStart& IkController::CarriedWarmStart(ProblemKind kind) {
  // The last optimal solve's active set, mapped onto this tick's rows (see the header comment):
  // each row takes the side of the row with its key in the same block of that solve (the same
  // position first: the common case of the same pairs in the same order); a new row starts
  // inactive.
  const int k = K(kind);
  const qp::QpWarmStart& last = solvers_[k].active_set();
  const std::vector<int>& keys = solved_keys_[k];
  qp::QpWarmStart& warm = warm_[k];
  const int m = num_rows_[k];
  warm.rows.resize(m);  // within the capacity reserved at construction
  warm.bounds.assign(last.bounds.begin(), last.bounds.end());
  for (int b = 0; b < layout_.num_blocks(); ++b) {
    const constraints::ConstraintBlock& block = *blocks_[static_cast<std::size_t>(b)];
    const int first = layout_.offset(b), size = layout_.size(b);
    const int last_first = solved_offset_[k][static_cast<std::size_t>(b)];
    const int last_size = solved_size_[k][static_cast<std::size_t>(b)];
    for (int r = 0; r < size; ++r) {
      const int key = block.Key(r);
      qp::QpSide side = qp::QpSide::kInactive;
      if (r < last_size && keys[static_cast<std::size_t>(last_first + r)] == key) {
        side = last.rows[static_cast<std::size_t>(last_first + r)];
      } else {
        for (int j = 0; j < last_size; ++j) {
          if (keys[static_cast<std::size_t>(last_first + j)] == key) {
            side = last.rows[static_cast<std::size_t>(last_first + j)];
            break;
          }
        }
      }
      warm.rows[static_cast<std::size_t>(first + r)] = side;
    }
  }
  return warm;
}

void IkController::SetConfiguredProblemIterationLimit(int max_iterations) {
  qp::QpSolverOptions qp = options_.qp;
  if (max_iterations >= 0) qp.max_iterations = max_iterations;
  solvers_[K(kStrict)].set_options(qp);
  solvers_[K(kRelaxed)].set_options(qp);
  if (max_iterations >= 0 && max_iterations < options_.qp.max_iterations) {
    has_warm_start_[K(kStrict)] = has_warm_start_[K(kRelaxed)] = false;  // make the limit bite
  }
  // 0: the configured solve is cut off before its first iteration, whatever the problem (one
  // that needs none would otherwise still be solved).
  cut_configured_ = max_iterations == 0;
}

void IkController::ListRows(const qp::QpWarmStart& sides, ProblemKind kind, bool equalities,
                            constraints::QpRowList* list) const {
  // The inequality sides in QP order (rows, then the bounds: q̇ (joints), δ, s); then, if asked
  // for, the equalities (the task rows), so that the listed ones are the informative ones.
  const constraints::QpVariableLayout v = constraints::QpVariableLayout::For(kind, n_);
  const int m = std::min(static_cast<int>(sides.rows.size()), layout_.num_rows());
  const int nv = std::min(static_cast<int>(sides.bounds.size()), v.num_vars);
  for (int pass = 0; pass < (equalities ? 2 : 1); ++pass) {
    const auto wanted = [pass](qp::QpSide side) {
      return side != qp::QpSide::kInactive && (side == qp::QpSide::kEquality) == (pass == 1);
    };
    for (int i = 0; i < m; ++i) {
      const qp::QpSide side = sides.rows[static_cast<std::size_t>(i)];
      if (!wanted(side)) continue;
      int r = 0;
      const int b = layout_.Locate(i, &r);
      list->Add({static_cast<std::int16_t>(b), side, blocks_[static_cast<std::size_t>(b)]->Key(r)});
    }
    for (int j = 0; j < nv; ++j) {
      const qp::QpSide side = sides.bounds[static_cast<std::size_t>(j)];
      if (!wanted(side)) continue;
      if (j < n_) {
        list->Add({constraints::QpRowRef::kJointBounds, side, j});
      } else if (j == v.violation) {
        list->Add({constraints::QpRowRef::kViolationBound, side, 0});
      } else {
        list->Add({constraints::QpRowRef::kTaskSlackBounds, side, j - v.slack});
      }
    }
  }
}

bool IkController::SolveProblem(ProblemKind kind) {
  const int k = K(kind);
  if (cut_configured_ && (kind == kStrict || kind == kRelaxed)) {
    diagnostics_.qp_status = qp::QpStatus::kMaxIterations;
    has_warm_start_[k] = false;
    return false;
  }
  qp::QpSolver& solver = solvers_[k];
  const qp::QpWarmStart* warm = has_warm_start_[k] ? &CarriedWarmStart(kind) : nullptr;
  const auto start = std::chrono::steady_clock::now();
  const qp::QpResult result = solver.Solve(qp::QpProblemView(problems_[k], num_rows_[k]), warm);
  diagnostics_.solve_time_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  diagnostics_.iterations += result.iterations;
  diagnostics_.qp_status = result.status;
  diagnostics_.active_constraints = result.num_active;
  diagnostics_.qp_rows = num_rows_[k];
  has_warm_start_[k] = result.status == qp::QpStatus::kOptimal;
  if (has_warm_start_[k]) {
    // What the active set's rows refer to, for the next tick's CarriedWarmStart.
    for (int b = 0; b < layout_.num_blocks(); ++b) {
      const constraints::ConstraintBlock& block = *blocks_[static_cast<std::size_t>(b)];
      solved_offset_[k][static_cast<std::size_t>(b)] = layout_.offset(b);
      solved_size_[k][static_cast<std::size_t>(b)] = layout_.size(b);
      for (int r = 0; r < layout_.size(b); ++r) {
        solved_keys_[k][static_cast<std::size_t>(layout_.offset(b) + r)] = block.Key(r);
      }
    }
  }
  if (result.status == qp::QpStatus::kInfeasible) {
    diagnostics_.qp_conflict = constraints::QpRowList{};
    ListRows(solver.conflict(), kind, true, &diagnostics_.qp_conflict);
  }
  if (result.status != qp::QpStatus::kOptimal) return false;
  const auto x = solver.x();
  if (!x.allFinite()) return false;
  // The solver meets the bounds to its feasibility tolerance, so x can lie an ulp or two beyond
  // an active one (1.5000000000000002 on a 1.5 rad/s limit). The joint bounds (velocity limits,
  // dampers) are hard: clamp onto them, a move of at most that tolerance.
  command_ = x.head(n_).cwiseMax(lo_).cwiseMin(hi_);
  used_problem_ = kind;
  const constraints::QpVariableLayout v = constraints::QpVariableLayout::For(kind, n_);
  diagnostics_.slack_norm = v.slack >= 0 ? x.segment(v.slack, 6).norm() : 0.0;
  diagnostics_.collision_violation = v.violation >= 0 ? x[v.violation] : 0.0;
  diagnostics_.qp_binding = constraints::QpRowList{};
  ListRows(solver.active_set(), kind, false, &diagnostics_.qp_binding);
  return true;
}

double IkController::CheckCommand(ProblemKind kind) {
  // The joint bounds always; each block as its Check(kind) says (the collision rows unless they
  // were softened: then their violation is reported as collision_violation; the task rows only
  // in the strict form). Every row beyond check_tolerance is listed in qp_violated.
  const double tol = options_.check_tolerance;
  constraints::QpRowList& violated = diagnostics_.qp_violated;
  double worst = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double below = lo_[i] - command_[i], above = command_[i] - hi_[i];
    worst = std::max(worst, below);
    worst = std::max(worst, above);
    if (below > tol) violated.Add({constraints::QpRowRef::kJointBounds, qp::QpSide::kLower, i});
    if (above > tol) violated.Add({constraints::QpRowRef::kJointBounds, qp::QpSide::kUpper, i});
  }
  for (int b = 0; b < layout_.num_blocks(); ++b) {
    const constraints::ConstraintBlock& block = *blocks_[static_cast<std::size_t>(b)];
    const constraints::RowCheck check = block.Check(kind);
    if (check == constraints::RowCheck::kIgnored) continue;
    for (int r = 0; r < layout_.size(b); ++r) {
      const double violation = block.Violation(r, command_);
      if (check == constraints::RowCheck::kChecked) worst = std::max(worst, violation);
      if (violation > tol) {
        violated.Add({static_cast<std::int16_t>(b), block.ViolatedSide(r, command_), block.Key(r)});
      }
    }
  }
  return worst;
}

void IkController::SafeStop() {
  // The point of the joint bounds nearest to zero velocity.
  for (int i = 0; i < n_; ++i) command_[i] = std::min(std::max(0.0, lo_[i]), hi_[i]);
  diagnostics_.fallback = Fallback::kSafeStop;
  diagnostics_.qp_binding = constraints::QpRowList{};
}

const JointVector& IkController::Tick(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const TipReference& reference, const CollisionRow* rows,
                                      int num_rows) {
  diagnostics_ = TickDiagnostics{};
  bool finite = q.size() == n_ && q.allFinite() && std::isfinite(t) &&
                reference.X_BT.matrix().allFinite() && reference.V.allFinite() && num_rows >= 0 &&
                (num_rows == 0 || rows != nullptr);
  for (int r = 0; finite && r < num_rows; ++r) {
    finite = std::isfinite(rows[r].distance) && rows[r].normal.allFinite() &&
             rows[r].J_p1.allFinite() && rows[r].obstacle_velocity.allFinite() &&
             rows[r].J_p1.cols() == n_;
  }
  if (!finite) {
    // Nothing can be trusted: hold still. Bounds from the last good state are not available
    // either, so the stop is a zero command.
    diagnostics_.invalid_input = true;
    diagnostics_.fallback = Fallback::kSafeStop;
    command_.setZero(n_);
    previous_command_ = command_;
    return command_;
  }
  q_ = q;
  chain_.ForwardKinematics(q, &data_);
  BuildCommon(reference, rows, num_rows, t);

  const ProblemKind first = options_.relaxation.enabled ? kRelaxed : kStrict;
  FillProblem(first, relax_weight_);
  bool ok = SolveProblem(first);
  diagnostics_.first_status = diagnostics_.qp_status;
  ProblemKind used = first;
  // Unbounded: the problem itself is broken (not a conflict a relaxation resolves): safe stop.
  const auto broken = [this] { return diagnostics_.qp_status == qp::QpStatus::kUnbounded; };
  if (!ok && !broken()) {
    FillProblem(kRelaxedFallback, options_.relaxation.stiffness.q_high);
    ok = SolveProblem(kRelaxedFallback);
    used = kRelaxedFallback;
    diagnostics_.fallback = Fallback::kRelaxed;
  }
  if (!ok && !broken()) {
    FillProblem(kSoft, options_.relaxation.stiffness.q_high);
    ok = SolveProblem(kSoft);
    used = kSoft;
    diagnostics_.fallback = Fallback::kSoftConstraints;
  }
  if (!ok) {
    SafeStop();
  } else {
    diagnostics_.check_violation = CheckCommand(used);
    diagnostics_.check_failed = diagnostics_.check_violation > options_.check_tolerance;
  }
  if (!command_.allFinite()) SafeStop();
  previous_command_ = command_;
  return command_;
}

}  // namespace reflex::ik
