// The controller's QP as named blocks (ik/constraints/): the layout, the names of the rows that
// bind, are violated or made a solve infeasible, the solver's infeasibility conflict, and the
// hand speed cap and the hand angular speed cap (kinds added to show that a new kind is one file
// and one registration), and the kinds' parameters (their schemas, IsValid, the typed API).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ik/ik_controller.h"
#include "ik/qp/qp_solver.h"
#include "tests/ik/baxter.h"
#include "tests/ik/test_chains.h"

namespace reflex::ik {
namespace {

std::vector<std::string> Names(const IkController& c, const constraints::QpRowList& list) {
  std::vector<std::string> names;
  for (int i = 0; i < list.listed(); ++i) names.push_back(c.RowName(list.rows[i]));
  return names;
}

bool Has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string Joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += n + "; ";
  return s;
}

class ConstraintRowsTest : public ::testing::Test {
 protected:
  ConstraintRowsTest() : chain_(testing::BaxterLeftArm()), data_(chain_.MakeData()) {
    q0_.resize(7);
    q0_ << 0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2;
    chain_.ForwardKinematics(q0_, &data_);
  }
  // Holds the pose of q0 and asks for the linear velocity v (no pose feedback: the pose is
  // the measured one at every tick of these tests).
  TipReference Reference(const Eigen::Vector3d& v) const {
    TipReference r;
    r.X_BT = data_.X_BT;
    r.V.head<3>() = v;
    return r;
  }
  KinematicChain chain_;
  KinematicsData data_;
  Eigen::VectorXd q0_;
};

TEST_F(ConstraintRowsTest, LayoutHasTheRegisteredBlocksInRowOrder) {
  ControllerOptions plain;
  IkController a(chain_, plain);
  ASSERT_EQ(a.layout().num_blocks(), 2);
  EXPECT_STREQ(a.layout().block(0).kind(), "task");
  EXPECT_STREQ(a.layout().block(1).kind(), "collision");
  EXPECT_EQ(a.layout().max_rows(), 6 + plain.max_collision_rows);

  ControllerOptions all = plain;
  all.SetParameter("manipulability_floor", 1e-6).SetParameter("hand_speed_cap", 0.5);
  IkController b(chain_, all);
  ASSERT_EQ(b.layout().num_blocks(), 4);
  EXPECT_STREQ(b.layout().block(2).kind(), "manipulability_floor");
  EXPECT_STREQ(b.layout().block(3).kind(), "hand_speed");
  EXPECT_EQ(b.layout().max_rows(), 6 + all.max_collision_rows + 1 + 3);
  // A tick with two pairs in d_i: task 0–5, collision 6–7, floor 8, cap 9–11.
  std::vector<CollisionRow> rows(2);
  for (int r = 0; r < 2; ++r) {
    Jacobian J;
    chain_.PointJacobian(data_, 3, data_.X_BJ[3].translation(), &J);
    rows[r].J_p1 = J.topRows<3>();
    rows[r].distance = 0.1;
    rows[r].normal = Eigen::Vector3d(0, 1, 0);
    rows[r].id = 5 + r;
  }
  b.Tick(0.0, q0_, Reference(Eigen::Vector3d::Zero()), rows.data(), 2);
  EXPECT_EQ(b.diagnostics().qp_rows, 12);
  EXPECT_EQ(b.layout().offset(1), 6);
  EXPECT_EQ(b.layout().offset(2), 8);
  EXPECT_EQ(b.layout().offset(3), 9);
  int r = -1;
  EXPECT_EQ(b.layout().Locate(7, &r), 1);
  EXPECT_EQ(r, 1);
  EXPECT_EQ(b.layout().Locate(8, &r), 2);
  EXPECT_EQ(r, 0);
  EXPECT_EQ(b.layout().Locate(11, &r), 3);
  EXPECT_EQ(r, 2);
  const qp::QpProblem p = b.last_problem();
  ASSERT_EQ(p.num_rows(), 12);
  EXPECT_TRUE(std::isinf(p.ubA[8]));  // the floor: lower side only
  for (int k = 9; k < 12; ++k) {
    EXPECT_EQ(p.lbA[k], -0.5);
    EXPECT_EQ(p.ubA[k], 0.5);
  }
}

TEST_F(ConstraintRowsTest, HandSpeedCapSlowsTheHandAndNamesTheConflict) {
  // The reference asks for 0.3 m/s along x. Without the cap the hand moves at that speed; with
  // a cap of 0.1 m/s the strict problem is infeasible (task vx against the cap's upper side),
  // the relaxed fallback meets the cap, and the cap's row binds.
  const TipReference ref = Reference(Eigen::Vector3d(0.3, 0.0, 0.0));
  Jacobian J;
  ControllerOptions options;
  options.joint_damper.max_acceleration = std::numeric_limits<double>::infinity();
  IkController free(chain_, options);
  const JointVector v_free = free.Tick(0.0, q0_, ref, nullptr, 0);
  chain_.TipJacobian(data_, &J);
  EXPECT_NEAR((J.topRows<3>() * v_free).x(), 0.3, 1e-9);
  EXPECT_EQ(free.diagnostics().fallback, Fallback::kNone);
  EXPECT_EQ(free.diagnostics().qp_conflict.count, 0);

  options.SetParameter("hand_speed_cap", 0.1);
  IkController capped(chain_, options);
  const JointVector v = capped.Tick(0.0, q0_, ref, nullptr, 0);
  const TickDiagnostics& d = capped.diagnostics();
  const Eigen::Vector3d hand = J.topRows<3>() * v;
  EXPECT_LE(hand.cwiseAbs().maxCoeff(), 0.1 + 1e-9);
  EXPECT_GT(hand.x(), 0.09);  // as fast as the cap allows, no slower
  EXPECT_EQ(d.first_status, qp::QpStatus::kInfeasible);
  EXPECT_EQ(d.fallback, Fallback::kRelaxed);
  EXPECT_FALSE(d.check_failed);
  const auto conflict = Names(capped, d.qp_conflict);
  EXPECT_TRUE(Has(conflict, "hand speed x upper")) << Joined(conflict);
  EXPECT_TRUE(Has(conflict, "task vx")) << Joined(conflict);
  const auto binding = Names(capped, d.qp_binding);
  EXPECT_TRUE(Has(binding, "hand speed x upper")) << Joined(binding);
  EXPECT_EQ(d.qp_violated.count, 0);
}

TEST_F(ConstraintRowsTest, HandAngularSpeedCapRowsViolationAndNames) {
  // Every kind on: the angular cap is the last block, its 3 rows −ω_max ≤ (J_ω q̇)_k ≤ ω_max.
  ControllerOptions all;
  all.SetParameter("manipulability_floor", 1e-6)
      .SetParameter("hand_speed_cap", 0.5)
      .SetParameter("hand_angular_speed_cap", 0.25);
  IkController c(chain_, all);
  ASSERT_EQ(c.layout().num_blocks(), 5);
  EXPECT_STREQ(c.layout().block(3).kind(), "hand_speed");
  EXPECT_STREQ(c.layout().block(4).kind(), "hand_angular_speed");
  EXPECT_EQ(c.layout().max_rows(), 6 + all.max_collision_rows + 1 + 3 + 3);
  c.Tick(0.0, q0_, Reference(Eigen::Vector3d::Zero()), nullptr, 0);
  // Task 0–5, no pair, floor 6, linear cap 7–9, angular cap 10–12.
  EXPECT_EQ(c.diagnostics().qp_rows, 13);
  EXPECT_EQ(c.layout().offset(4), 10);
  const qp::QpProblem p = c.last_problem();
  ASSERT_EQ(p.num_rows(), 13);
  Jacobian J;
  chain_.TipJacobian(data_, &J);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(p.lbA[10 + k], -0.25);
    EXPECT_EQ(p.ubA[10 + k], 0.25);
    EXPECT_EQ(p.A.row(10 + k).head(7), J.row(3 + k)) << k;  // J_ω, the angular rows
    EXPECT_EQ(p.A.row(7 + k).head(7), J.row(k)) << k;       // J_v, the linear cap's
  }
  // Violation and side of a command, row by row: |ω_k| − ω_max beyond the cap, 0 within.
  const constraints::ConstraintBlock& cap = c.layout().block(4);
  JointVector qdot(7);
  qdot << 0.4, -0.3, 0.2, 0.5, -0.6, 0.7, -0.8;
  const Eigen::Vector3d w = J.bottomRows<3>() * qdot;
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(cap.Violation(r, qdot), std::max(0.0, std::abs(w[r]) - 0.25), 1e-15) << r;
    EXPECT_EQ(cap.ViolatedSide(r, qdot), w[r] < 0.0 ? qp::QpSide::kLower : qp::QpSide::kUpper);
  }
  EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.25);  // the command above breaks at least one row
  EXPECT_EQ(cap.Violation(0, JointVector::Zero(7)), 0.0);
  EXPECT_EQ(c.RowName({4, qp::QpSide::kUpper, 0}), "hand angular speed x upper");
  EXPECT_EQ(c.RowName({4, qp::QpSide::kLower, 2}), "hand angular speed z lower");
  EXPECT_EQ(c.RowName({3, qp::QpSide::kUpper, 1}), "hand speed y upper");
}

TEST_F(ConstraintRowsTest, HandAngularSpeedCapSlowsTheTurnAndNamesTheConflict) {
  // The reference turns the hand at 0.6 rad/s about z; a cap of 0.2 rad/s makes the strict
  // problem infeasible (task wz against the cap's upper side); the relaxed fallback meets it.
  TipReference ref = Reference(Eigen::Vector3d::Zero());
  ref.V.tail<3>() = Eigen::Vector3d(0.0, 0.0, 0.6);
  Jacobian J;
  chain_.TipJacobian(data_, &J);
  ControllerOptions options;
  options.joint_damper.max_acceleration = std::numeric_limits<double>::infinity();
  IkController free(chain_, options);
  const JointVector v_free = free.Tick(0.0, q0_, ref, nullptr, 0);
  EXPECT_NEAR((J.bottomRows<3>() * v_free).z(), 0.6, 1e-9);
  EXPECT_EQ(free.diagnostics().fallback, Fallback::kNone);

  options.SetParameter("hand_angular_speed_cap", 0.2);
  IkController capped(chain_, options);
  const JointVector v = capped.Tick(0.0, q0_, ref, nullptr, 0);
  const TickDiagnostics& d = capped.diagnostics();
  const Eigen::Vector3d turn = J.bottomRows<3>() * v;
  EXPECT_LE(turn.cwiseAbs().maxCoeff(), 0.2 + 1e-9);
  EXPECT_GT(turn.z(), 0.18);  // as fast as the cap allows
  EXPECT_EQ(d.first_status, qp::QpStatus::kInfeasible);
  EXPECT_EQ(d.fallback, Fallback::kRelaxed);
  EXPECT_FALSE(d.check_failed);
  const auto conflict = Names(capped, d.qp_conflict);
  EXPECT_TRUE(Has(conflict, "hand angular speed z upper")) << Joined(conflict);
  EXPECT_TRUE(Has(conflict, "task wz")) << Joined(conflict);
  const auto binding = Names(capped, d.qp_binding);
  EXPECT_TRUE(Has(binding, "hand angular speed z upper")) << Joined(binding);
  EXPECT_EQ(d.qp_violated.count, 0);
}

TEST_F(ConstraintRowsTest, BindingCollisionRowIsNamedAfterItsPair) {
  // A pair whose normal opposes the elbow's free motion, 2 mm beyond d_s + μ: its bound is a
  // few mm/s, so its row binds. Its name comes from the names given at set-up.
  ControllerOptions options;
  options.relaxation.enabled = true;
  const TipReference ref = Reference(Eigen::Vector3d(0.0, 0.0, 0.1));
  IkController free(chain_, options);
  for (int k = 0; k < 10; ++k) free.Tick(0.0, q0_, ref, nullptr, 0);
  Jacobian J;
  chain_.PointJacobian(data_, 3, data_.X_BJ[3].translation(), &J);
  const Eigen::Vector3d v = J.topRows<3>() * free.command();
  ASSERT_GT(v.norm(), 0.02);
  CollisionRow row;
  row.distance = options.security_distance + options.security_margin + 2e-3;
  row.normal = -v.normalized();
  row.J_p1 = J.topRows<3>();
  row.id = 7 * 64 + 3;
  IkController c(chain_, options);
  c.SetCollisionPairNames({{row.id, "left_lower_elbow ↔ intruder"}, {1, "other ↔ pair"}});
  for (int k = 0; k < 10; ++k) c.Tick(0.0, q0_, ref, &row, 1);
  const auto binding = Names(c, c.diagnostics().qp_binding);
  EXPECT_TRUE(Has(binding, "collision left_lower_elbow ↔ intruder")) << Joined(binding);
  // A pair without a given name, and a row without an id.
  row.id = 12345;
  c.Tick(0.0, q0_, ref, &row, 1);
  EXPECT_TRUE(Has(Names(c, c.diagnostics().qp_binding), "collision pair 12345"));
  row.id = -1;
  c.Tick(0.0, q0_, ref, &row, 1);
  EXPECT_TRUE(Has(Names(c, c.diagnostics().qp_binding), "collision row 0"));
}

TEST_F(ConstraintRowsTest, SaturatedJointsAreNamedBoundsAndSoftenedRowsAreListedAsViolated) {
  // A huge α drives the joints onto their velocity bounds: "joint <name> lower/upper".
  ControllerOptions options;
  options.alpha = 1e7;
  options.relaxation.enabled = true;
  IkController c(chain_, options);
  const TipReference ref = Reference(Eigen::Vector3d::Zero());
  for (int k = 0; k < 30; ++k) c.Tick(0.0, q0_, ref, nullptr, 0);
  const auto binding = Names(c, c.diagnostics().qp_binding);
  bool joint = false;
  for (const std::string& n : binding) {
    for (const auto& j : chain_.description().joints) {
      joint = joint || n == "joint " + j.name + " lower" || n == "joint " + j.name + " upper";
    }
  }
  EXPECT_TRUE(joint) << Joined(binding);

  // An obstacle inside d_s closing at 3 m/s: fallback 3 lets the row be violated, and lists it.
  ControllerOptions soft_options;
  IkController s(chain_, soft_options);
  Jacobian J;
  chain_.PointJacobian(data_, 3, data_.X_BJ[3].translation(), &J);
  CollisionRow row;
  row.distance = 0.01;
  row.normal = Eigen::Vector3d(0, 1, 0);
  row.obstacle_velocity = Eigen::Vector3d(0, 3.0, 0);  // towards the link (n points to it)
  row.J_p1 = J.topRows<3>();
  row.id = 3;
  s.SetCollisionPairNames({{3, "left_lower_elbow ↔ ball"}});
  s.Tick(0.0, q0_, ref, &row, 1);
  const TickDiagnostics& d = s.diagnostics();
  ASSERT_EQ(d.fallback, Fallback::kSoftConstraints);
  EXPECT_GT(d.collision_violation, 0.0);
  EXPECT_FALSE(d.check_failed);
  const auto violated = Names(s, d.qp_violated);
  EXPECT_TRUE(Has(violated, "collision left_lower_elbow ↔ ball")) << Joined(violated);
  // The relaxed fallback was infeasible too: its conflict holds the pair and joint bounds.
  const auto conflict = Names(s, d.qp_conflict);
  EXPECT_TRUE(Has(conflict, "collision left_lower_elbow ↔ ball")) << Joined(conflict);
}

TEST(QpConflictTest, NamesTheConstraintsThatHaveNoCommonPointAndNotTheOthers) {
  // x0 + x1 ≥ 2 (row 0), x0 ≤ 0.5 and x1 ≤ 0.5 (bounds), and an unrelated row x2 ≤ 5 (row 1)
  // that is active at the unconstrained minimum (pulled to x2 = 10 by g).
  qp::QpProblem p;
  p.Resize(3, 2);
  p.H.setIdentity();
  p.g << 0.0, 0.0, -10.0;
  p.A << 1.0, 1.0, 0.0, 0.0, 0.0, 1.0;
  p.lbA << 2.0, -std::numeric_limits<double>::infinity();
  p.ubA << std::numeric_limits<double>::infinity(), 5.0;
  p.ub << 0.5, 0.5, 100.0;
  qp::QpSolver solver(3, 2);
  ASSERT_EQ(solver.Solve(p).status, qp::QpStatus::kInfeasible);
  const qp::QpWarmStart& c = solver.conflict();
  ASSERT_EQ(c.rows.size(), 2u);
  ASSERT_EQ(c.bounds.size(), 3u);
  EXPECT_EQ(c.rows[0], qp::QpSide::kLower);
  EXPECT_EQ(c.rows[1], qp::QpSide::kInactive);
  EXPECT_EQ(c.bounds[0], qp::QpSide::kUpper);
  EXPECT_EQ(c.bounds[1], qp::QpSide::kUpper);
  EXPECT_EQ(c.bounds[2], qp::QpSide::kInactive);
  // A feasible solve leaves it empty.
  p.ub << 1.5, 1.5, 100.0;
  ASSERT_EQ(solver.Solve(p).status, qp::QpStatus::kOptimal);
  EXPECT_TRUE(solver.conflict().rows.empty());
}

TEST(IkControllerOptionsTest, RejectsANegativeOrNaNHandSpeedCap) {
  const KinematicChain chain(testing::BaxterLeftArm());
  ControllerOptions o;
  std::string error;
  o.SetParameter("hand_speed_cap", -0.1);
  EXPECT_FALSE(o.IsValid(7, &error));
  EXPECT_NE(error.find("hand_speed_cap"), std::string::npos);
  o.SetParameter("hand_speed_cap", std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(o.IsValid(7, &error));
  o.SetParameter("hand_speed_cap", 0.2);
  EXPECT_TRUE(o.IsValid(7, &error));
}

TEST(IkControllerOptionsTest, EveryKindParameterIsCheckedByItsSchema) {
  // Each registered parameter: its default passes, a value out of its range is refused with
  // "controller.KEY: found VALUE; expected RANGE" (the schema's text) and *field = KEY.
  ASSERT_FALSE(constraints::RegisteredParameters().empty());
  for (const constraints::ParameterSchema* p : constraints::RegisteredParameters()) {
    SCOPED_TRACE(p->key);
    ControllerOptions o;
    std::string error, field;
    EXPECT_TRUE(o.IsValid(7, &error)) << error;
    EXPECT_EQ(o.Parameter(p->key), p->fallback);
    EXPECT_TRUE(p->Accepts(p->fallback));
    EXPECT_EQ(constraints::FindParameter(p->key), p);
    EXPECT_NE(std::string(p->doc), "");
    for (const double bad :
         {std::isfinite(p->min) ? p->min - 1.0 : -1e300, std::numeric_limits<double>::quiet_NaN(),
          std::numeric_limits<double>::infinity()}) {
      if (p->Accepts(bad)) continue;
      o.SetParameter(p->key, bad);
      EXPECT_FALSE(o.IsValid(7, &error, &field)) << bad;
      EXPECT_EQ(field, p->key);
      EXPECT_EQ(error.rfind(std::string("controller.") + p->key + ": found ", 0), 0u) << error;
      EXPECT_NE(error.find("; expected " + p->Expected()), std::string::npos) << error;
    }
  }
  // The texts of the ranges as the messages give them.
  EXPECT_EQ(constraints::FindParameter("hand_speed_cap")->Expected(),
            "a number >= 0 m/s (0: no cap)");
  EXPECT_EQ(constraints::FindParameter("hand_angular_speed_cap")->Expected(),
            "a number >= 0 rad/s (0: no cap)");
  EXPECT_EQ(constraints::FindParameter("floor_gain")->Expected(), "a number in (0, 1]");
  EXPECT_EQ(constraints::FindParameter("manipulability_floor")->Expected(),
            "a number >= 0 (0: no floor)");
  ControllerOptions o;
  std::string error;
  o.SetParameter("floor_gain", 0.0);  // the open end
  EXPECT_FALSE(o.IsValid(7, &error));
  EXPECT_NE(error.find("controller.floor_gain: found 0; expected a number in (0, 1]"),
            std::string::npos)
      << error;
  o.SetParameter("floor_gain", 1.0);  // the closed end
  EXPECT_TRUE(o.IsValid(7, &error)) << error;
}

TEST(IkControllerOptionsTest, AnUnknownParameterIsRefusedNamingTheKnownOnes) {
  ControllerOptions o;
  o.SetParameter("hand_sped_cap", 0.1);
  std::string error, field;
  EXPECT_FALSE(o.IsValid(7, &error, &field));
  EXPECT_EQ(field, "hand_sped_cap");
  EXPECT_EQ(error.rfind("controller.hand_sped_cap: found an unknown constraint parameter; "
                        "expected one of ",
                        0),
            0u)
      << error;
  for (const constraints::ParameterSchema* p : constraints::RegisteredParameters()) {
    EXPECT_NE(error.find(p->key), std::string::npos) << p->key << ": " << error;
  }
  EXPECT_TRUE(std::isnan(o.Parameter("no_such_key")));
  const KinematicChain chain(testing::BaxterLeftArm());
  EXPECT_THROW({ IkController c(chain, o); }, std::exception);
  // Set twice: the last value; the store stays sorted and holds one entry per key.
  ControllerOptions p;
  p.SetParameter("hand_speed_cap", 0.1).SetParameter("floor_gain", 0.2);
  p.SetParameter("hand_speed_cap", 0.3);
  EXPECT_EQ(p.Parameter("hand_speed_cap"), 0.3);
  ASSERT_EQ(p.parameters.values().size(), 2u);
  EXPECT_EQ(p.parameters.values()[0].first, "floor_gain");
  EXPECT_TRUE(p.IsValid(7, &error)) << error;
}

}  // namespace
}  // namespace reflex::ik
