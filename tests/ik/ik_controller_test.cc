// The manipulability-aware IK controller on Baxter's left arm, closed on an ideal kinematic
// plant (q ← q + T q̇) so that every figure here is the controller's own.

#include "ik/ik_controller.h"

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "ik/qp/qp_solver.h"
#include "tests/ik/baxter.h"
#include "tests/ik/test_chains.h"

namespace reflex::ik {
namespace {

// A straight-line tip path with cubic time scaling and constant orientation.
struct LinePath {
  Eigen::Isometry3d start;
  Eigen::Vector3d displacement;
  double duration;
  double twist_angle = 0.0;  // Rotation about the tip's own z axis over the path [rad].

  TipReference At(double t) const {
    const double u = std::clamp(t / duration, 0.0, 1.0);
    const double s = 3 * u * u - 2 * u * u * u;
    const double ds = (t >= 0 && t <= duration) ? (6 * u - 6 * u * u) / duration : 0.0;
    TipReference ref;
    ref.X_BT = start;
    ref.X_BT.translation() += s * displacement;
    ref.X_BT.linear() =
        start.linear() * Eigen::AngleAxisd(s * twist_angle, Eigen::Vector3d::UnitZ());
    ref.V.head<3>() = ds * displacement;
    ref.V.tail<3>() = ds * twist_angle * (start.linear() * Eigen::Vector3d::UnitZ());
    return ref;
  }
};

// A static or moving sphere and the distance row it makes with a point fixed on a frame (the
// point is treated as a sphere of radius `link_radius`): closed-form distance and normal.
struct SphereObstacle {
  Eigen::Vector3d center;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double radius = 0.08;
};

CollisionRow PointRow(const KinematicChain& chain, const KinematicsData& data, int frame,
                      const Eigen::Vector3d& p_JP, double link_radius, const SphereObstacle& s) {
  CollisionRow row;
  const Eigen::Vector3d p = data.X_BJ[frame] * p_JP;
  const Eigen::Vector3d diff = p - s.center;
  row.distance = diff.norm() - s.radius - link_radius;
  row.normal = diff.normalized();
  Jacobian J;
  chain.PointJacobian(data, frame, p, &J);
  row.J_p1 = J.topRows<3>();
  row.obstacle_velocity = s.velocity;
  return row;
}

class IkControllerTest : public ::testing::Test {
 protected:
  IkControllerTest() : chain_(testing::BaxterLeftArm()), data_(chain_.MakeData()) {
    // Not the neutral pose: with every twist joint at 0 the arm is symmetric and m is stationary
    // along the self-motion, so the manipulability term would have nothing to act on.
    q0_.resize(7);
    q0_ << 0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2;
    chain_.ForwardKinematics(q0_, &data_);
    path_ = {data_.X_BT, Eigen::Vector3d(0, 0, 0.15), 2.0};
  }

  struct RunSummary {
    double max_position_error = 0;
    double max_orientation_error = 0;
    double m_integral = 0;
    double min_distance = 1e9;
    int fallbacks = 0;
    int check_failures = 0;
    bool finite = true;
    double max_command_jump = 0;
    Eigen::VectorXd q_final;
  };

  // Closes the loop on q ← q + T q̇ for `duration` seconds.
  RunSummary Run(IkController* controller, double duration,
                 const std::vector<SphereObstacle>& obstacles = {}, int obstacle_frame = 3) {
    RunSummary s;
    Eigen::VectorXd q = q0_;
    const double T = controller->options().dt;
    JointVector previous = JointVector::Zero(7);
    std::vector<CollisionRow> rows;
    for (int k = 0; k * T < duration - 1e-12; ++k) {
      const double t = k * T;
      chain_.ForwardKinematics(q, &data_);
      rows.clear();
      for (SphereObstacle o : obstacles) {
        o.center += t * o.velocity;
        rows.push_back(PointRow(chain_, data_, obstacle_frame, Eigen::Vector3d::Zero(), 0.1, o));
        s.min_distance = std::min(s.min_distance, rows.back().distance);
      }
      const JointVector& cmd =
          controller->Tick(t, q, path_.At(t), rows.data(), static_cast<int>(rows.size()));
      const TickDiagnostics& d = controller->diagnostics();
      s.finite = s.finite && cmd.allFinite();
      if (d.fallback != Fallback::kNone) ++s.fallbacks;
      if (d.check_failed) ++s.check_failures;
      s.m_integral += d.m * T;
      if (k > 0) s.max_command_jump = std::max(s.max_command_jump, (cmd - previous).norm());
      previous = cmd;
      q += T * cmd;
      chain_.ForwardKinematics(q, &data_);
      const TipReference ref = path_.At(t + T);
      s.max_position_error = std::max(s.max_position_error,
                                      (ref.X_BT.translation() - data_.X_BT.translation()).norm());
      s.max_orientation_error =
          std::max(s.max_orientation_error,
                   Eigen::AngleAxisd(ref.X_BT.linear() * data_.X_BT.linear().transpose()).angle());
    }
    s.q_final = q;
    return s;
  }

  // Position of the elbow (frame 3, the e1 joint) at the start pose q0.
  Eigen::Vector3d ElbowAtStart() {
    chain_.ForwardKinematics(q0_, &data_);
    return data_.X_BJ[3].translation();
  }

  KinematicChain chain_;
  KinematicsData data_;
  Eigen::VectorXd q0_;
  LinePath path_;
};

TEST_F(IkControllerTest, TracksAFreePathWithoutManipulabilityTerm) {
  ControllerOptions options;
  IkController controller(chain_, options);
  const RunSummary s = Run(&controller, 2.5);
  EXPECT_TRUE(s.finite);
  EXPECT_EQ(s.fallbacks, 0);
  EXPECT_EQ(s.check_failures, 0);
  // The equality J q̇ = V + K e holds exactly; what remains is the first-order integration error
  // of one tick, corrected by the feedback: far below the requirement.
  EXPECT_LT(s.max_position_error, 1e-4);
  EXPECT_LT(s.max_orientation_error, 1e-3);
}

TEST_F(IkControllerTest, ManipulabilityTermRaisesTheIntegralOfM) {
  ControllerOptions base;
  IkController plain(chain_, base);
  const RunSummary s0 = Run(&plain, 2.5);
  ControllerOptions with_alpha = base;
  // From this pose the gradient's null-space part is small (|N∇m| ≈ 5e-3), so α T N∇m needs
  // α of a few 1e4 to move the self-motion by tenths of a radian within the run.
  with_alpha.alpha = 25000;
  IkController boosted(chain_, with_alpha);
  const RunSummary s1 = Run(&boosted, 2.5);
  EXPECT_EQ(s1.fallbacks, 0);
  EXPECT_GT(s1.m_integral, 1.03 * s0.m_integral);
  // Redundancy only: the tip still tracks. The bound is looser than for α = 0 because the
  // Euler step of this sampled loop errs by ~T²|q̇|²·|∂²p/∂q²|/2 per tick, and the null-space
  // motion makes |q̇| larger.
  EXPECT_LT(s1.max_position_error, 3e-4);
}

TEST_F(IkControllerTest, SecondOrderTermKeepsTheQpConvex) {
  ControllerOptions options;
  options.alpha = 1e6;
  options.epsilon = 1.0;
  IkController controller(chain_, options);
  std::mt19937_64 rng(3);
  int clipped = 0;
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) {
      q[i] = testing::Uniform(&rng, chain_.lower_limits()[i] + 0.3, chain_.upper_limits()[i] - 0.3);
    }
    chain_.ForwardKinematics(q, &data_);
    TipReference hold;
    hold.X_BT = data_.X_BT;
    const JointVector& cmd = controller.Tick(0.0, q, hold, nullptr, 0);
    ASSERT_TRUE(cmd.allFinite());
    // Convex means the QP solver never saw a non-convex H.
    EXPECT_NE(controller.diagnostics().first_status, qp::QpStatus::kNotConvex);
    EXPECT_NE(controller.diagnostics().qp_status, qp::QpStatus::kNotConvex);
    EXPECT_FALSE(controller.diagnostics().check_failed);
    if (controller.diagnostics().hessian_clipped) ++clipped;
  }
  // α ε T² = 100: any direction where m curves upward by more than 0.01 makes Q − 100·H_m
  // indefinite, which random poses meet often; each time the clipping must be reported.
  EXPECT_GT(clipped, 5);
}

TEST_F(IkControllerTest, FiniteDifferenceDerivativesGiveTheSameCommand) {
  ControllerOptions exact;
  exact.alpha = 5000;
  ControllerOptions fd = exact;
  fd.derivatives = DerivativeMethod::kFiniteDifference;
  IkController a(chain_, exact), b(chain_, fd);
  const JointVector ca = a.Tick(0.3, q0_, path_.At(0.3), nullptr, 0);
  const JointVector cb = b.Tick(0.3, q0_, path_.At(0.3), nullptr, 0);
  // The gradients agree to ~1e-9, scaled by α T = 50 in the cost.
  EXPECT_LT((ca - cb).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(IkControllerTest, NeverCrossesAJointLimit) {
  // Twist the hand by 4 rad about its own axis: more than w2's remaining range (w2 starts at
  // 0.2 of ±3.059), so w2 and its neighbours are driven into their dampers.
  ControllerOptions options;
  options.alpha = 1000;
  IkController controller(chain_, options);
  path_ = {data_.X_BT, Eigen::Vector3d::Zero(), 2.0, 4.0};
  Eigen::VectorXd q = q0_;
  bool some_joint_in_zone = false;
  for (int k = 0; k < 300; ++k) {
    const JointVector& cmd = controller.Tick(k * 0.01, q, path_.At(k * 0.01), nullptr, 0);
    ASSERT_TRUE(cmd.allFinite());
    EXPECT_TRUE((cmd.cwiseAbs().array() <= chain_.velocity_limits().array() + 1e-9).all());
    q += 0.01 * cmd;
    const double margin = options.joint_damper.security - 1e-9;
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(q[i], chain_.lower_limits()[i] + margin) << "joint " << i << " tick " << k;
      ASSERT_LE(q[i], chain_.upper_limits()[i] - margin) << "joint " << i << " tick " << k;
      some_joint_in_zone = some_joint_in_zone ||
                           q[i] - chain_.lower_limits()[i] < options.joint_damper.influence ||
                           chain_.upper_limits()[i] - q[i] < options.joint_damper.influence;
    }
  }
  // The test drove the arm into a damper zone (else it proves nothing).
  EXPECT_TRUE(some_joint_in_zone);
}

TEST_F(IkControllerTest, TooLargeAlphaSaturatesTheJointsButNeverGivesNaNOrAWrongReport) {
  ControllerOptions options;
  options.alpha = 1e9;
  IkController controller(chain_, options);
  Eigen::VectorXd q = q0_;
  int saturated_ticks = 0, verified = 0, fallbacks = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * 0.01;
    const JointVector& cmd = controller.Tick(t, q, path_.At(t), nullptr, 0);
    const TickDiagnostics& d = controller.diagnostics();
    ASSERT_TRUE(cmd.allFinite());
    EXPECT_FALSE(d.check_failed);
    EXPECT_TRUE((cmd.cwiseAbs().array() <= chain_.velocity_limits().array() + 1e-9).all());
    if (d.fallback != Fallback::kNone) ++fallbacks;
    // The report checked against an independent verification (a safe stop uses no QP): the QP
    // the controller says it used (last_problem(): the configured 7-variable strict problem
    // without a fallback, the 13-variable relaxed one or the 14-variable soft one with one)
    // solved again from cold by a fresh solver must be optimal, as reported, and its solution
    // must be the command. 1e-7 rad/s: the solver's optimality tolerance on a problem scaled
    // by α T |∇m| ≈ 1e6 leaves x exact to ~1e-10; the command is x clamped onto the joint bounds
    // by at most the feasibility tolerance (ulps).
    if (d.fallback != Fallback::kSafeStop) {
      const qp::QpProblem& p = controller.last_problem();
      const int expected_vars = d.fallback == Fallback::kNone      ? 7
                                : d.fallback == Fallback::kRelaxed ? 13
                                                                   : 14;
      EXPECT_EQ(p.num_vars(), expected_vars) << "tick " << k;
      EXPECT_EQ(d.qp_status, qp::QpStatus::kOptimal) << "tick " << k;
      qp::QpSolver fresh(p.num_vars(), p.num_rows());
      const qp::QpResult res = fresh.Solve(p);
      ASSERT_EQ(res.status, qp::QpStatus::kOptimal) << "tick " << k;
      EXPECT_LE((fresh.x().head(7) - cmd).cwiseAbs().maxCoeff(), 1e-7) << "tick " << k;
      ++verified;
    }
    // With α T |∇m| ≈ 1e6 the linear term dwarfs Q = I: the optimum sits on the joint bounds.
    if (d.active_constraints > 6) ++saturated_ticks;
    q += 0.01 * cmd;
  }
  EXPECT_GT(verified, 250);
  EXPECT_GT(saturated_ticks, 250);
  // Every fallback still kept the command within the joint bounds (checked above).
  RecordProperty("fallbacks", fallbacks);
}

TEST_F(IkControllerTest, KeepsTheElbowOutsideTheSecurityDistanceOfAStaticSphere) {
  // Where does the elbow (frame 3, the e1 joint) go on this path without any obstacle? Put a
  // sphere just beyond the end of that motion, so that the unconstrained arm would touch it.
  ControllerOptions options;
  IkController free_run(chain_, options);
  chain_.ForwardKinematics(q0_, &data_);
  const Eigen::Vector3d elbow_start = data_.X_BJ[3].translation();
  const RunSummary s_free = Run(&free_run, 2.5);
  chain_.ForwardKinematics(s_free.q_final, &data_);
  const Eigen::Vector3d elbow_end = data_.X_BJ[3].translation();
  const Eigen::Vector3d direction = (elbow_end - elbow_start).normalized();
  ASSERT_GT((elbow_end - elbow_start).norm(), 0.02);
  const double link_radius = 0.1, sphere_radius = 0.08;
  SphereObstacle sphere{elbow_end + (link_radius + sphere_radius) * direction,
                        Eigen::Vector3d::Zero(), sphere_radius};
  IkController controller(chain_, options);
  const RunSummary s = Run(&controller, 2.5, {sphere});
  EXPECT_TRUE(s.finite);
  EXPECT_GE(s.min_distance, options.security_distance - 1e-6);
  // The path is still tracked (redundancy, or a reported relaxation).
  EXPECT_LT(s.max_position_error, 1e-3);
  // The unconstrained run comes within d_s of the same sphere (so the test has teeth).
  ControllerOptions off = options;
  off.influence_distance = 1e-3;
  off.security_distance = 0.0;
  off.security_margin = 0.0;  // d_s + μ must stay below d_i = 1 mm
  off.collision_gain = 0.05;
  IkController blind(chain_, off);
  EXPECT_LT(Run(&blind, 2.5, {sphere}).min_distance, options.security_distance);
}

TEST_F(IkControllerTest, QpHasExactlyTheRowsInUseAndTheSolutionOfThePaddedQp) {
  // Pairs at several distances, some beyond d_i = 0.15 m, changing from tick to tick, and the
  // floor on: each QP has 6 task rows, one row per pair with d < d_i in the caller's order, and
  // the floor row, nothing else. Its solution is that of the QP padded with all-zero rows of
  // infinite bounds to the old fixed size (6 + max_collision_rows + 1), solved by a fresh solver
  // from cold: 1e-9 rad/s, the solver's tolerances on a problem of unit scale.
  ControllerOptions options;
  options.alpha = 5000;
  options.SetParameter("manipulability_floor",
                       1e-6);  // below m everywhere here: a row, never binding
  IkController controller(chain_, options);
  const Eigen::Vector3d elbow = ElbowAtStart();
  Eigen::VectorXd q = q0_;
  int ticks_with_rows = 0, row_counts_seen = 0, last_count = -1;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.02 * k;
    chain_.ForwardKinematics(q, &data_);
    std::vector<CollisionRow> rows;
    for (int o = 0; o < 5; ++o) {
      // Spheres whose gaps to the elbow sweep through d_i at different times.
      const double gap = 0.05 + 0.04 * o + 0.1 * std::sin(0.15 * k + o);
      SphereObstacle sphere{elbow + Eigen::Vector3d(0, 0.18 + gap, 0.02 * o), {}, 0.08};
      rows.push_back(PointRow(chain_, data_, 3, Eigen::Vector3d::Zero(), 0.1, sphere));
      rows.back().id = 100 + o;
    }
    const JointVector cmd =
        controller.Tick(t, q, path_.At(t), rows.data(), static_cast<int>(rows.size()));
    const TickDiagnostics& d = controller.diagnostics();
    // Some ticks fall back to the relaxed problem (the pairs block the path): the same rows.
    ASSERT_NE(d.fallback, Fallback::kSafeStop) << "tick " << k;
    std::vector<const CollisionRow*> in_use;
    for (const CollisionRow& r : rows) {
      if (r.distance < options.influence_distance) in_use.push_back(&r);
    }
    const int c = static_cast<int>(in_use.size());
    ASSERT_EQ(d.collision_rows, c) << "tick " << k;
    ASSERT_EQ(d.qp_rows, 6 + c + 1) << "tick " << k;
    const qp::QpProblem p = controller.last_problem();
    ASSERT_EQ(p.num_rows(), d.qp_rows) << "tick " << k;
    for (int r = 0; r < c; ++r) {
      const Eigen::RowVectorXd a = -(in_use[r]->normal.transpose() * in_use[r]->J_p1);
      // The joint-velocity columns (a relaxed fallback adds slack columns after them).
      EXPECT_LE((p.A.row(6 + r).head(a.size()) - a).cwiseAbs().maxCoeff(), 1e-15) << "tick " << k;
    }
    // The floor row is last: ∇mᵀ q̇ ≥ a finite bound, no upper side.
    EXPECT_TRUE(std::isfinite(p.lbA[6 + c])) << "tick " << k;
    EXPECT_TRUE(std::isinf(p.ubA[6 + c])) << "tick " << k;
    EXPECT_GT(p.A.row(6 + c).norm(), 0.0) << "tick " << k;
    qp::QpProblem padded;
    const int padded_rows = 6 + options.max_collision_rows + 1;
    padded.Resize(p.num_vars(), padded_rows);
    padded.H = p.H;
    padded.g = p.g;
    padded.lb = p.lb;
    padded.ub = p.ub;
    padded.A.topRows(p.num_rows()) = p.A;
    padded.lbA.head(p.num_rows()) = p.lbA;
    padded.ubA.head(p.num_rows()) = p.ubA;
    qp::QpSolver fresh(p.num_vars(), padded_rows);
    ASSERT_EQ(fresh.Solve(padded).status, qp::QpStatus::kOptimal) << "tick " << k;
    EXPECT_LE((fresh.x().head(7) - cmd).cwiseAbs().maxCoeff(), 1e-9) << "tick " << k;
    ticks_with_rows += c > 0;
    row_counts_seen += c != last_count;
    last_count = c;
    q += 0.01 * cmd;
  }
  // The test has teeth: rows were in use, and their number changed several times.
  EXPECT_GT(ticks_with_rows, 20);
  EXPECT_GT(row_counts_seen, 5);
}

TEST_F(IkControllerTest, WarmStartFollowsEachPairWhenTheRowSetChanges) {
  // One pair binds (its row is active); then a new, non-binding pair comes first in the
  // caller's list. The warm start follows the rows by pair id, so the active row keeps its side
  // and the solve needs no iteration; keyed by position instead (rows without ids), the new row
  // inherits the active side and the binding one must be found again. The optimum, hence the
  // command, is the same either way. Relaxed, so that the binding pair cannot make the
  // configured problem infeasible (no fallback: one problem, one warm start).
  ControllerOptions options;
  options.relaxation.enabled = true;
  IkController by_id(chain_, options);
  IkController by_index(chain_, options);
  chain_.ForwardKinematics(q0_, &data_);
  const double t = 1.0;  // mid-path: the hand moves at its fastest
  // The elbow's velocity without obstacles; a pair whose normal opposes it at d = d_s + 2 mm
  // (bound ξ · 2/120 mm/s ≈ 8 mm/s) binds if the elbow moves faster than that.
  IkController free_run(chain_, options);
  for (int k = 0; k < 10; ++k) free_run.Tick(t, q0_, path_.At(t), nullptr, 0);
  Jacobian J;
  const Eigen::Vector3d elbow = data_.X_BJ[3].translation();
  chain_.PointJacobian(data_, 3, elbow, &J);
  const Eigen::Vector3d v = J.topRows<3>() * free_run.command();
  ASSERT_GT(v.norm(), 0.02) << "the elbow must move for a row to bind";
  CollisionRow binding;
  binding.distance = options.security_distance + options.security_margin + 2e-3;
  binding.normal = -v.normalized();
  binding.J_p1 = J.topRows<3>();
  binding.id = 7;
  CollisionRow newcomer = binding;
  newcomer.distance = 0.14;  // inside d_i, in the smooth-activation band: a loose bound
  newcomer.normal = v.normalized();
  newcomer.id = 9;
  auto without_ids = [](std::vector<CollisionRow> rows) {
    for (CollisionRow& r : rows) r.id = -1;
    return rows;
  };
  const std::vector<CollisionRow> before = {binding};
  const std::vector<CollisionRow> after = {newcomer, binding};
  for (int k = 0; k < 10; ++k) {
    by_id.Tick(t, q0_, path_.At(t), before.data(), 1);
    by_index.Tick(t, q0_, path_.At(t), without_ids(before).data(), 1);
  }
  ASSERT_EQ(by_id.diagnostics().fallback, Fallback::kNone);
  ASSERT_EQ(by_id.diagnostics().iterations, 0) << "settled";
  {
    // The pair's row is active at the optimum (the test has teeth).
    const qp::QpProblem p = by_id.last_problem();
    qp::QpSolver fresh(p.num_vars(), p.num_rows());
    ASSERT_EQ(fresh.Solve(p).status, qp::QpStatus::kOptimal);
    ASSERT_EQ(fresh.active_set().rows[6], qp::QpSide::kUpper);
  }
  const JointVector a = by_id.Tick(t, q0_, path_.At(t), after.data(), 2);
  const TickDiagnostics da = by_id.diagnostics();
  const JointVector b = by_index.Tick(t, q0_, path_.At(t), without_ids(after).data(), 2);
  const TickDiagnostics db = by_index.diagnostics();
  EXPECT_EQ(da.qp_rows, 8);
  EXPECT_EQ(db.qp_rows, 8);
  EXPECT_EQ(da.iterations, 0);
  EXPECT_GE(db.iterations, 1);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(IkControllerTest, MovingSphereIsAvoidedUsingItsVelocity) {
  ControllerOptions options;
  IkController controller(chain_, options);
  const Eigen::Vector3d elbow = ElbowAtStart();
  // Approaches the elbow at 0.1 m/s from 0.35 m away.
  SphereObstacle sphere{elbow + Eigen::Vector3d(0, 0.35, 0.05), Eigen::Vector3d(0, -0.1, 0), 0.08};
  const RunSummary s = Run(&controller, 2.5, {sphere});
  EXPECT_TRUE(s.finite);
  EXPECT_GE(s.min_distance, options.security_distance - 1e-6);
}

TEST_F(IkControllerTest, SmoothActivationLimitsTheCommandJump) {
  // A sphere closes on the elbow at 0.08 m/s with a weak damper (ξ = 0.02 m/s): at d = d_i the
  // paper's hard switch suddenly demands a retreat of 0.08 − 0.02 = 0.06 m/s; the blended
  // barrier reaches that demand over the blend band instead.
  const Eigen::Vector3d elbow = ElbowAtStart();
  SphereObstacle sphere{elbow + Eigen::Vector3d(0, 0.45, 0.0), Eigen::Vector3d(0, -0.08, 0), 0.08};
  ControllerOptions smooth;
  smooth.collision_gain = 0.02;
  // The jump of the command is what is compared, so no acceleration limit may cap it.
  smooth.joint_damper.max_acceleration = std::numeric_limits<double>::infinity();
  ControllerOptions hard = smooth;
  hard.activation_blend = 0.0;
  path_ = {data_.X_BT, Eigen::Vector3d::Zero(), 2.0};  // Hold the tip: only the obstacle moves.
  IkController a(chain_, smooth), b(chain_, hard);
  const RunSummary s_smooth = Run(&a, 3.0, {sphere});
  const RunSummary s_hard = Run(&b, 3.0, {sphere});
  EXPECT_GE(s_smooth.min_distance, smooth.security_distance - 1e-6);
  EXPECT_GE(s_hard.min_distance, hard.security_distance - 1e-6);
  EXPECT_GT(s_hard.max_command_jump, 0.05);
  EXPECT_LT(s_smooth.max_command_jump, 0.3 * s_hard.max_command_jump);
}

TEST_F(IkControllerTest, ObstacleFasterThanTheArmGivesSoftFallbackAndFiniteCommand) {
  ControllerOptions options;
  IkController controller(chain_, options);
  const Eigen::Vector3d elbow = ElbowAtStart();
  // 3 m/s straight at the elbow: faster than Baxter's joints can move it away.
  SphereObstacle sphere{elbow + Eigen::Vector3d(0, 0.6, 0.0), Eigen::Vector3d(0, -3.0, 0), 0.08};
  int soft = 0;
  Eigen::VectorXd q = q0_;
  for (int k = 0; k < 30; ++k) {
    const double t = k * 0.01;
    chain_.ForwardKinematics(q, &data_);
    SphereObstacle now = sphere;
    now.center += t * sphere.velocity;
    const CollisionRow row = PointRow(chain_, data_, 3, Eigen::Vector3d::Zero(), 0.1, now);
    const JointVector& cmd = controller.Tick(t, q, path_.At(t), &row, 1);
    ASSERT_TRUE(cmd.allFinite());
    const TickDiagnostics& d = controller.diagnostics();
    if (d.fallback == Fallback::kSoftConstraints) {
      ++soft;
      EXPECT_GT(d.collision_violation, 0.0);
    }
    EXPECT_FALSE(d.check_failed);
    q += 0.01 * cmd;
  }
  EXPECT_GT(soft, 0);
}

TEST_F(IkControllerTest, NonFiniteInputGivesASafeStop) {
  IkController controller(chain_, ControllerOptions{});
  Eigen::VectorXd q = q0_;
  q[2] = std::numeric_limits<double>::quiet_NaN();
  const JointVector& cmd = controller.Tick(0.0, q, path_.At(0.0), nullptr, 0);
  EXPECT_TRUE(cmd.allFinite());
  EXPECT_EQ(cmd.norm(), 0.0);
  EXPECT_TRUE(controller.diagnostics().invalid_input);
  EXPECT_EQ(controller.diagnostics().fallback, Fallback::kSafeStop);
}

TEST_F(IkControllerTest, StrictInfeasibleFallsBackToRelaxed) {
  // A sphere placed so that the hand's own path runs into it (rows on the last frame): the
  // strict path is impossible, the relaxed fallback bends it.
  ControllerOptions options;
  IkController controller(chain_, options);
  chain_.ForwardKinematics(q0_, &data_);
  const Eigen::Vector3d hand = data_.X_BT.translation();
  SphereObstacle sphere{hand + Eigen::Vector3d(0, 0, 0.27), Eigen::Vector3d::Zero(), 0.08};
  int relaxed = 0;
  Eigen::VectorXd q = q0_;
  double min_d = 1e9;
  for (int k = 0; k < 250; ++k) {
    const double t = k * 0.01;
    chain_.ForwardKinematics(q, &data_);
    const Eigen::Vector3d p_JP = data_.X_BJ[6].inverse() * data_.X_BT.translation();
    const CollisionRow row = PointRow(chain_, data_, 6, p_JP, 0.05, sphere);
    min_d = std::min(min_d, row.distance);
    const JointVector& cmd = controller.Tick(t, q, path_.At(t), &row, 1);
    ASSERT_TRUE(cmd.allFinite());
    if (controller.diagnostics().fallback == Fallback::kRelaxed) ++relaxed;
    q += 0.01 * cmd;
  }
  EXPECT_GT(relaxed, 0);
  EXPECT_GE(min_d, options.security_distance - 1e-6);
}

TEST(IkControllerOptionsTest, RejectsImpossibleParameters) {
  const KinematicChain chain(testing::BaxterLeftArm());
  auto expect_error = [&](ControllerOptions o, const std::string& needle) {
    try {
      IkController c(chain, o);
      ADD_FAILURE() << "expected InputError mentioning " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  ControllerOptions o;
  o.dt = 0.0;
  expect_error(o, "dt");
  o = {};
  o.alpha = -1;
  expect_error(o, "alpha");
  o = {};
  o.security_distance = 0.2;
  expect_error(o, "controller.influence_distance: found 0.15; expected d_i > d_s");
  o = {};
  o.collision_gain = 100;
  expect_error(o, "collision_gain");
  o = {};
  o.relaxation.enabled = true;
  o.relaxation.stiffness.t_rho = 3.0;
  expect_error(o, "t_rho");
  o = {};
  o.joint_damper.gain = 50;
  expect_error(o, "gain * dt");
}

TEST(StiffnessProfileTest, ContinuousInValueSlopeAndCurvatureAtTheJoins) {
  StiffnessProfileOptions o;
  o.q_high = 1e4;
  o.q_low = 2.0;
  o.t_rho = 0.8;
  o.t_final = 3.0;
  const StiffnessProfile f(o);
  EXPECT_DOUBLE_EQ(f.Value(0.0), o.q_high);
  EXPECT_DOUBLE_EQ(f.Value(o.t_final), o.q_high);
  EXPECT_DOUBLE_EQ(f.Value(1.5), o.q_low);
  for (double join : {0.0, o.t_rho, o.t_final - o.t_rho, o.t_final}) {
    const double h = 1e-7;
    EXPECT_NEAR(f.Value(join - h), f.Value(join + h), 1e-6 * o.q_high) << join;
    EXPECT_NEAR(f.Derivative(join - h), f.Derivative(join + h), 1e-5 * o.q_high) << join;
    EXPECT_NEAR(f.SecondDerivative(join - h), f.SecondDerivative(join + h), 1e-3 * o.q_high)
        << join;
    EXPECT_NEAR(f.Derivative(join), 0.0, 1e-9 * o.q_high);
  }
  // The derivatives are those of the value (central differences inside a transition).
  for (double t : {0.2, 0.5, 2.4, 2.7}) {
    const double h = 1e-5;
    EXPECT_NEAR((f.Value(t + h) - f.Value(t - h)) / (2 * h), f.Derivative(t), 1e-4 * o.q_high);
    EXPECT_NEAR((f.Derivative(t + h) - f.Derivative(t - h)) / (2 * h), f.SecondDerivative(t),
                1e-3 * o.q_high);
  }
  // Monotone down, then up.
  for (double t = 0.0; t < o.t_rho; t += 0.01) EXPECT_GE(f.Value(t), f.Value(t + 0.01));
}

TEST(JointDamperTest, IntervalNeverEmptyEvenBeyondALimit) {
  const KinematicChain chain(testing::BaxterLeftArm());
  JointDamperOptions o;
  o.max_acceleration = std::numeric_limits<double>::infinity();  // the position dampers alone
  JointVector q = chain.lower_limits();
  q[0] -= 0.1;   // past the limit
  q[1] += 0.01;  // inside the security zone
  q[2] = 0.5 * (chain.lower_limits()[2] + chain.upper_limits()[2]);
  JointVector lo, hi;
  const JointVector zero = JointVector::Zero(7);
  const JointBoundsReport r = ComputeJointVelocityBounds(chain, o, 0.01, q, zero, &lo, &hi);
  EXPECT_TRUE(r.beyond_security);
  for (int i = 0; i < 7; ++i) EXPECT_LE(lo[i], hi[i]) << i;
  EXPECT_GT(lo[0], 0.0);  // pushes the joint back inside
  EXPECT_GT(lo[1], 0.0);
  EXPECT_LE(lo[0], chain.velocity_limits()[0]);
  EXPECT_DOUBLE_EQ(lo[2], -chain.velocity_limits()[2]);  // far from both limits
  EXPECT_DOUBLE_EQ(hi[2], chain.velocity_limits()[2]);
}

}  // namespace
}  // namespace reflex::ik
