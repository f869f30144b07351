#include "ik/ik_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "ik/errors.h"

namespace reflex::ik {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kTaskRows = 6;

bool Finite(double v) { return std::isfinite(v); }

// Rotation vector of R (log map), robust near 0 and π.
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

int NumVars(int n, int kind) { return kind == 0 ? n : (kind == 3 ? n + 7 : n + 6); }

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

bool ControllerOptions::IsValid(int num_joints, std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!Finite(dt) || !(dt > 0.0)) return fail("controller.dt must be a positive number of seconds");
  if (!Finite(alpha) || alpha < 0.0) return fail("controller.alpha must be finite and >= 0");
  if (!Finite(epsilon) || epsilon < 0.0 || epsilon > 1.0) {
    return fail("controller.epsilon must be in [0, 1] (0: first order, 1: second order)");
  }
  if (!Finite(joint_weight) || !(joint_weight > 0.0)) {
    return fail("controller.joint_weight must be positive");
  }
  if (!Finite(position_gain) || position_gain < 0.0 || !Finite(orientation_gain) ||
      orientation_gain < 0.0 || (position_gain * dt > 1.0) || (orientation_gain * dt > 1.0)) {
    return fail("controller.position_gain and orientation_gain must be in [0, 1/dt]");
  }
  if (std::isnan(max_feedback_speed) || std::isnan(max_feedback_rate)) {
    return fail("controller.max_feedback_speed and max_feedback_rate must not be NaN");
  }
  std::string damper_error;
  if (!joint_damper.IsValid(dt, &damper_error)) return fail("controller." + damper_error);
  if (!Finite(influence_distance) || !Finite(security_distance) || security_distance < 0.0 ||
      !(influence_distance > security_distance)) {
    return fail("controller: need 0 <= security_distance < influence_distance (d_s < d_i)");
  }
  if (!Finite(security_margin) || security_margin < 0.0 ||
      !(security_distance + security_margin < influence_distance)) {
    return fail("controller.security_margin must be >= 0 with d_s + margin < d_i");
  }
  if (!Finite(collision_gain) || !(collision_gain > 0.0) ||
      collision_gain * dt > influence_distance - security_distance) {
    return fail("controller.collision_gain must be > 0 with collision_gain * dt <= d_i - d_s");
  }
  if (!Finite(activation_blend) || activation_blend < 0.0 || activation_blend >= 1.0) {
    return fail("controller.activation_blend must be in [0, 1)");
  }
  if (max_collision_rows < 0 || max_collision_rows > 200) {
    return fail("controller.max_collision_rows must be in [0, 200]");
  }
  if (!Finite(manipulability_floor) || manipulability_floor < 0.0) {
    return fail("controller.manipulability_floor must be >= 0");
  }
  if (!Finite(floor_gain) || !(floor_gain > 0.0) || floor_gain > 1.0) {
    return fail("controller.floor_gain must be in (0, 1]");
  }
  if (relaxation.enabled) {
    std::string e;
    if (!relaxation.stiffness.IsValid(&e)) return fail("controller." + e);
  }
  if (!(relaxation.delta_lower.array() <= 0.0).all() ||
      !(relaxation.delta_upper.array() >= 0.0).all()) {
    return fail("controller.relaxation: need delta_lower <= 0 <= delta_upper");
  }
  if (!Finite(min_hessian_eigenvalue) || !(min_hessian_eigenvalue > 0.0)) {
    return fail("controller.min_hessian_eigenvalue must be positive");
  }
  if (!Finite(violation_weight) || !(violation_weight > 0.0)) {
    return fail("controller.violation_weight must be positive");
  }
  if (!Finite(check_tolerance) || !(check_tolerance > 0.0)) {
    return fail("controller.check_tolerance must be positive");
  }
  if (num_joints < 1 || num_joints > kMaxJoints) return fail("controller: bad number of joints");
  std::string qp_error;
  if (!qp.IsValid(&qp_error)) return fail("controller.qp: " + qp_error);
  return true;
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
      solvers_{
          {QpSolver(NumVars(n_, 0), kTaskRows + options_.max_collision_rows + 1, options_.qp),
           QpSolver(NumVars(n_, 1), kTaskRows + options_.max_collision_rows + 1, options_.qp),
           QpSolver(NumVars(n_, 2), kTaskRows + options_.max_collision_rows + 1, options_.qp),
           QpSolver(NumVars(n_, 3), kTaskRows + options_.max_collision_rows + 1, options_.qp)}} {
  const int rows = kTaskRows + options_.max_collision_rows + 1;
  for (int k = 0; k < 4; ++k) {
    problems_[k].Resize(NumVars(n_, k), rows);
    warm_[k].rows.reserve(rows);
    warm_[k].bounds.reserve(NumVars(n_, k));
    solved_keys_[k].assign(options_.max_collision_rows, -1);
  }
  collision_key_.assign(options_.max_collision_rows, -1);
  J_.setZero(6, n_);
  grad_.setZero(n_);
  hessian_.setZero(n_, n_);
  Hq_.setZero(n_, n_);
  gq_.setZero(n_);
  lo_.setZero(n_);
  hi_.setZero(n_);
  collision_A_.setZero(options_.max_collision_rows, n_);
  collision_b_.setZero(options_.max_collision_rows);
  collision_dist_.setZero(options_.max_collision_rows);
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

QpProblem IkController::last_problem() const {
  return QpProblemView(problems_[used_problem_], num_rows_[used_problem_]).ToProblem();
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

  // Joint bounds.
  const JointBoundsReport jb =
      ComputeJointVelocityBounds(chain_, o.joint_damper, o.dt, q_, previous_command_, &lo_, &hi_);
  diagnostics_.acceleration_limit_yielded = jb.acceleration_limit_yielded;
  diagnostics_.joint_beyond_security = jb.beyond_security;

  // Task: J q̇ = V_ref + K e.
  const Eigen::Vector3d e_p = reference.X_BT.translation() - data_.X_BT.translation();
  const Eigen::Vector3d e_o =
      RotationVector(reference.X_BT.linear() * data_.X_BT.linear().transpose());
  diagnostics_.position_error = e_p.norm();
  diagnostics_.orientation_error = e_o.norm();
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
  auto capped = [](Eigen::Vector3d v, double cap) {
    const double norm = v.norm();
    if (cap > 0.0 && norm > cap) v *= cap / norm;
    return v;
  };
  task_rhs_.head<3>() =
      reference.V.head<3>() + capped(feedback * o.position_gain * e_p, o.max_feedback_speed);
  task_rhs_.tail<3>() =
      reference.V.tail<3>() + capped(feedback * o.orientation_gain * e_o, o.max_feedback_rate);

  // Collision rows with d ≤ d_i, nearest first when there are more than the capacity.
  const double di = o.influence_distance, ds = o.security_distance;
  const double db = di - o.activation_blend * (di - ds);
  num_collision_ = 0;
  diagnostics_.min_distance = kInf;
  for (int r = 0; r < num_rows; ++r) {
    const CollisionRow& row = rows[r];
    diagnostics_.min_distance = std::min(diagnostics_.min_distance, row.distance);
    if (!(row.distance < di)) continue;
    int slot = num_collision_;
    if (num_collision_ == o.max_collision_rows) {
      // Replace the farthest row in use if this one is nearer.
      int far = -1;
      double far_d = row.distance;
      for (int k = 0; k < num_collision_; ++k) {
        if (collision_dist_[k] > far_d) {
          far_d = collision_dist_[k];
          far = k;
        }
      }
      if (far < 0) continue;
      slot = far;
    } else {
      ++num_collision_;
    }
    const double d = row.distance;
    double phi = 0.0;
    if (o.activation_blend > 0.0 && d > db) {
      const double ratio = (d - db) / (di - d);
      phi = ratio * ratio;
    }
    collision_A_.row(slot).noalias() = -(row.normal.transpose() * row.J_p1);
    collision_b_[slot] = o.collision_gain * ((d - ds - o.security_margin) / (di - ds) + phi) -
                         row.normal.dot(row.obstacle_velocity);
    collision_dist_[slot] = d;
    // Keys ≥ 0 are the caller's pair ids; rows without one are keyed by their index, below 0.
    collision_key_[slot] = row.id >= 0 ? row.id : -1 - r;
  }
  diagnostics_.collision_rows = num_collision_;

  // Manipulability floor.
  floor_active_ = o.manipulability_floor > 0.0;
  if (floor_active_) floor_lower_ = -o.floor_gain * (m - o.manipulability_floor) / o.dt;
  relax_weight_ = o.relaxation.enabled ? stiffness_.Value(t) : 0.0;
}

void IkController::FillProblem(ProblemKind kind, double slack_weight) {
  const ControllerOptions& o = options_;
  QpProblem& p = problems_[kind];
  const int n = n_;
  // H and g.
  p.H.setZero();
  p.H.topLeftCorner(n, n) = Hq_;
  p.g.setZero();
  p.g.head(n) = gq_;
  p.lb.head(n) = lo_;
  p.ub.head(n) = hi_;
  if (kind != kStrict) {
    p.H.block(n, n, 6, 6).diagonal().setConstant(slack_weight);
    if (kind == kRelaxed) {
      p.lb.segment(n, 6) = o.relaxation.delta_lower;
      p.ub.segment(n, 6) = o.relaxation.delta_upper;
    } else {
      p.lb.segment(n, 6).setConstant(-kInf);
      p.ub.segment(n, 6).setConstant(kInf);
    }
  }
  if (kind == kSoft) {
    p.H(n + 6, n + 6) = o.violation_weight;
    p.lb[n + 6] = 0.0;
    p.ub[n + 6] = kInf;
  }
  // Rows, only those in use: task, collision, floor (rows 0–5, 6 … 5 + c, 6 + c).
  const int m = kTaskRows + num_collision_ + (floor_active_ ? 1 : 0);
  num_rows_[kind] = m;
  p.A.topRows(m).setZero();
  p.A.block(0, 0, kTaskRows, n) = J_;
  if (kind != kStrict) p.A.block(0, n, 6, 6).setIdentity();
  p.lbA.head(kTaskRows) = task_rhs_;
  p.ubA.head(kTaskRows) = task_rhs_;
  for (int r = 0; r < num_collision_; ++r) {
    const int row = kTaskRows + r;
    p.A.row(row).head(n) = collision_A_.row(r);
    if (kind == kSoft) p.A(row, n + 6) = -1.0;
    p.lbA[row] = -kInf;
    p.ubA[row] = collision_b_[r];
  }
  if (floor_active_) {
    const int floor_row = kTaskRows + num_collision_;
    p.A.row(floor_row).head(n) = grad_.transpose();  // ∇mᵀ q̇ ≥ −λ (m − m_min)/T
    p.lbA[floor_row] = floor_lower_;
    p.ubA[floor_row] = kInf;
  }
}

const QpWarmStart& IkController::CarriedWarmStart(ProblemKind kind) {
  // The last optimal solve's active set, mapped onto this tick's rows (see the header comment).
  const QpWarmStart& last = solvers_[kind].active_set();
  const std::vector<int>& keys = solved_keys_[kind];
  const int last_collision =
      static_cast<int>(last.rows.size()) - kTaskRows - (solved_floor_[kind] ? 1 : 0);
  QpWarmStart& warm = warm_[kind];
  const int m = num_rows_[kind];
  warm.rows.resize(m);  // within the capacity reserved at construction
  warm.bounds.assign(last.bounds.begin(), last.bounds.end());
  for (int r = 0; r < kTaskRows; ++r) warm.rows[r] = last.rows[r];
  for (int r = 0; r < num_collision_; ++r) {
    const int key = collision_key_[r];
    QpSide side = QpSide::kInactive;
    if (r < last_collision && keys[r] == key) {
      side = last.rows[kTaskRows + r];  // the common case: the same pairs in the same order
    } else {
      for (int j = 0; j < last_collision; ++j) {
        if (keys[j] == key) {
          side = last.rows[kTaskRows + j];
          break;
        }
      }
    }
    warm.rows[kTaskRows + r] = side;
  }
  if (floor_active_) {
    warm.rows[m - 1] = solved_floor_[kind] ? last.rows.back() : QpSide::kInactive;
  }
  return warm;
}

void IkController::SetConfiguredProblemIterationLimit(int max_iterations) {
  QpSolverOptions qp = options_.qp;
  if (max_iterations >= 0) qp.max_iterations = max_iterations;
  solvers_[kStrict].set_options(qp);
  solvers_[kRelaxed].set_options(qp);
  if (max_iterations >= 0 && max_iterations < options_.qp.max_iterations) {
    has_warm_start_[kStrict] = has_warm_start_[kRelaxed] = false;  // make the limit bite
  }
  // 0: the configured solve is cut off before its first iteration, whatever the problem (one
  // that needs none would otherwise still be solved).
  cut_configured_ = max_iterations == 0;
}

bool IkController::SolveProblem(ProblemKind kind) {
  if (cut_configured_ && (kind == kStrict || kind == kRelaxed)) {
    diagnostics_.qp_status = QpStatus::kMaxIterations;
    has_warm_start_[kind] = false;
    return false;
  }
  QpSolver& solver = solvers_[kind];
  const QpWarmStart* warm = has_warm_start_[kind] ? &CarriedWarmStart(kind) : nullptr;
  const auto start = std::chrono::steady_clock::now();
  const QpResult result = solver.Solve(QpProblemView(problems_[kind], num_rows_[kind]), warm);
  diagnostics_.solve_time_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  diagnostics_.iterations += result.iterations;
  diagnostics_.qp_status = result.status;
  diagnostics_.active_constraints = result.num_active;
  diagnostics_.qp_rows = num_rows_[kind];
  has_warm_start_[kind] = result.status == QpStatus::kOptimal;
  if (has_warm_start_[kind]) {
    // What the active set's rows refer to, for the next tick's CarriedWarmStart.
    std::copy(collision_key_.begin(), collision_key_.begin() + num_collision_,
              solved_keys_[kind].begin());
    solved_floor_[kind] = floor_active_;
  }
  if (result.status != QpStatus::kOptimal) return false;
  const auto x = solver.x();
  if (!x.allFinite()) return false;
  // The solver meets the bounds to its feasibility tolerance, so x can lie an ulp or two beyond
  // an active one (1.5000000000000002 on a 1.5 rad/s limit). The joint bounds (velocity limits,
  // dampers) are hard: clamp onto them, a move of at most that tolerance.
  command_ = x.head(n_).cwiseMax(lo_).cwiseMin(hi_);
  used_problem_ = kind;
  diagnostics_.slack_norm = kind == kStrict ? 0.0 : x.segment(n_, 6).norm();
  diagnostics_.collision_violation = kind == kSoft ? x[n_ + 6] : 0.0;
  return true;
}

double IkController::CheckCommand(ProblemKind kind) const {
  // The joint bounds always; the collision rows unless they were softened (then their violation
  // is reported as collision_violation); the task rows only in the strict form.
  double worst = 0.0;
  for (int i = 0; i < n_; ++i) {
    worst = std::max(worst, lo_[i] - command_[i]);
    worst = std::max(worst, command_[i] - hi_[i]);
  }
  if (kind != kSoft) {
    for (int r = 0; r < num_collision_; ++r) {
      worst = std::max(worst, collision_A_.row(r).dot(command_) - collision_b_[r]);
    }
  }
  if (kind == kStrict) {
    for (int r = 0; r < kTaskRows; ++r) {
      worst = std::max(worst, std::abs(J_.row(r).dot(command_) - task_rhs_[r]));
    }
  }
  return worst;
}

void IkController::SafeStop() {
  // The point of the joint bounds nearest to zero velocity.
  for (int i = 0; i < n_; ++i) command_[i] = std::min(std::max(0.0, lo_[i]), hi_[i]);
  diagnostics_.fallback = Fallback::kSafeStop;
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
  const auto broken = [this] { return diagnostics_.qp_status == QpStatus::kUnbounded; };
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
