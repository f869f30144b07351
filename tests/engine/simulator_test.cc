#include "engine/simulator.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/limits.h"
#include "ik/errors.h"
#include "tests/engine/test_scenarios.h"

namespace reflex::engine {
namespace {

using testing::BaxterLiftScenario;

// Adds a static sphere of radius 0.05 m 0.15 m above the origin of left_upper_forearm at the end
// of the unobstructed lift: the rising forearm comes within 9 mm of it unless the distance
// constraint makes the elbow swing out (the arm's one degree of redundancy allows it).
Scenario WithSphereAboveForearm(Scenario s) {
  Simulator free_run(s);
  free_run.Run();
  const Eigen::Vector3d centre =
      free_run.world().FindLinkPose("left_upper_forearm")->translation() +
      Eigen::Vector3d(0, 0, 0.15);
  s.obstacles.emplace_back("ball", 0.05, world::collision::MakeStaticMotion(centre));
  return s;
}

bool AllFinite(const TickRecord& r) {
  return r.q.allFinite() && r.qdot.allFinite() && r.command.allFinite() && r.tau.allFinite() &&
         r.p_hand.allFinite() && std::isfinite(r.diagnostics.m);
}

TEST(SimulatorTest, KinematicLiftReachesTheGoal) {
  Simulator sim(BaxterLiftScenario());
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed) << r.failure;
  ASSERT_EQ(static_cast<int>(r.ticks.size()), 500);
  for (const TickRecord& t : r.ticks) {
    ASSERT_TRUE(AllFinite(t)) << t.t;
    EXPECT_EQ(t.diagnostics.fallback, ik::Fallback::kNone) << t.t;
    // Pose feedback K = 20/s on a first-order sampled loop: the error stays at the 1e-4 m level.
    EXPECT_LT(t.diagnostics.position_error, 1e-4) << t.t;
    EXPECT_GT(t.dense_min_joint_margin, 0.0);
  }
  EXPECT_NEAR((r.ticks.back().p_hand - sim.path().goal().translation()).norm(), 0.0, 1e-5);
  EXPECT_EQ(r.violation_samples, 0);
  EXPECT_TRUE(std::isinf(r.min_distance));  // no obstacle
}

TEST(SimulatorTest, RigidPlantTracksWithinServoLag) {
  Simulator sim(BaxterLiftScenario(plant::PlantKind::kRigid));
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed) << r.failure;
  double worst = 0.0;
  for (const TickRecord& t : r.ticks) {
    ASSERT_TRUE(AllFinite(t)) << t.t;
    worst = std::max(worst, t.diagnostics.position_error);
    EXPECT_GT(t.tau.cwiseAbs().maxCoeff(), 0.0);  // gravity is compensated by real torques
  }
  // The hand moves at most 0.075 m/s; a 5 ms servo lag and the 20/s pose feedback keep the error
  // to a few millimetres at most.
  EXPECT_LT(worst, 5e-3);
  EXPECT_LT(r.ticks.back().diagnostics.position_error, 1e-3);
}

TEST(SimulatorTest, SameScenarioGivesIdenticalRecords) {
  const Scenario s = WithSphereAboveForearm(BaxterLiftScenario(plant::PlantKind::kRigid));
  Simulator a(s), b(s);
  const SimulationResult& ra = a.Run();
  const SimulationResult& rb = b.Run();
  ASSERT_EQ(ra.ticks.size(), rb.ticks.size());
  for (std::size_t k = 0; k < ra.ticks.size(); ++k) {
    const TickRecord &x = ra.ticks[k], &y = rb.ticks[k];
    ASSERT_EQ(0, std::memcmp(x.q.data(), y.q.data(), sizeof(double) * 7)) << k;
    ASSERT_EQ(0, std::memcmp(x.command.data(), y.command.data(), sizeof(double) * 7)) << k;
    ASSERT_EQ(0, std::memcmp(x.tau.data(), y.tau.data(), sizeof(double) * 7)) << k;
    ASSERT_EQ(x.dense_min_distance, y.dense_min_distance) << k;
    ASSERT_EQ(x.diagnostics.iterations, y.diagnostics.iterations) << k;
  }
  // Running the same simulator again (Reset) gives the same records too.
  const std::vector<TickRecord> first = ra.ticks;
  a.Run();
  for (std::size_t k = 0; k < first.size(); ++k) {
    ASSERT_EQ(0, std::memcmp(first[k].command.data(), a.result().ticks[k].command.data(),
                             sizeof(double) * 7))
        << k;
  }
}

TEST(SimulatorTest, DistanceConstraintKeepsTheForearmOutsideTheSecurityDistance) {
  Scenario s = WithSphereAboveForearm(BaxterLiftScenario());
  const double d_s = s.controller.security_distance;
  {
    Simulator sim(s);
    const SimulationResult& r = sim.Run();
    ASSERT_TRUE(r.completed);
    EXPECT_EQ(r.violation_samples, 0);
    EXPECT_GE(r.min_distance, d_s);
    EXPECT_LT(r.min_distance, d_s + 0.02);  // the constraint was active: the sphere is in the way
    EXPECT_LT(r.ticks.back().diagnostics.position_error, 1e-3);  // and the hand still arrived
  }
  s.obstacle_avoidance = false;
  {
    Simulator sim(s);
    const SimulationResult& r = sim.Run();
    EXPECT_GT(r.violation_samples, 0);
    EXPECT_LT(r.min_distance, d_s);
    ASSERT_FALSE(r.violations.empty());
    EXPECT_EQ(r.violations.front().obstacle, 0);
  }
}

TEST(SimulatorTest, DenseCheckSeesBetweenTheTicks) {
  Scenario s = WithSphereAboveForearm(BaxterLiftScenario());
  s.obstacle_avoidance = false;
  Simulator sim(s);
  // The former sampled check: its samples are the same instants at every tick.
  sim.set_safety_check(Simulator::SafetyCheck::kSampled);
  const SimulationResult& r = sim.Run();
  // The dense check covers (t_k, t_k + T], so its minimum is at most the distance at the next
  // tick (same GJK query, on the interpolated end state: equal to rounding).
  int interior = 0;
  for (std::size_t k = 0; k + 1 < r.ticks.size(); ++k) {
    const double next = r.ticks[k + 1].obstacles[0].distance;
    // GJK is exact to rounding for separated shapes (EPA, for penetration, is not: skip those).
    if (next > 0.0 && next < 0.1) {
      EXPECT_LE(r.ticks[k].dense_min_distance, next + 1e-9) << k;
      interior += r.ticks[k].dense_min_distance < std::min(next, r.ticks[k].obstacles[0].distance);
    }
  }
  // And it is a real check: it is the only one to see the true minimum whenever the distance
  // turns round within a tick. Here it turns once (a minimum of d(t) at 9 mm).
  EXPECT_GE(interior, 1);

  // The certified check (the default) flags every tick the sampled one flags, and its minimum
  // over the run is at most the sampled one's (it evaluates where the distance is smallest).
  Simulator certified(s);
  const SimulationResult& c = certified.Run();
  ASSERT_EQ(c.ticks.size(), r.ticks.size());
  int flagged = 0;
  for (std::size_t k = 0; k < r.ticks.size(); ++k) {
    const bool sampled_flag = (r.ticks[k].events & kEventSecurityViolation) != 0;
    flagged += sampled_flag;
    if (sampled_flag) {
      EXPECT_TRUE(c.ticks[k].events & kEventSecurityViolation) << k;
    }
  }
  EXPECT_GT(flagged, 0);
  EXPECT_LE(c.min_distance, r.min_distance + 1e-9);
}

TEST(SimulatorTest, NonFiniteMeasurementIsHeldThenStopped) {
  Scenario s = BaxterLiftScenario();
  FaultSpec f;
  f.kind = FaultSpec::Kind::kNonFiniteMeasurement;
  f.time = 1.0;
  f.ticks = 6;
  s.faults.push_back(f);
  Simulator sim(s);
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed);
  for (int k = 100; k < 106; ++k) {
    const TickRecord& t = r.ticks[k];
    EXPECT_TRUE(t.events & kEventNonFiniteMeasurement) << k;
    EXPECT_TRUE(t.events & kEventHeldMeasurement) << k;
    EXPECT_EQ(static_cast<bool>(t.events & kEventSafeStop), k >= 100 + Simulator::kMaxHeldTicks);
    ASSERT_TRUE(AllFinite(t)) << k;
    if (t.events & kEventSafeStop) {
      EXPECT_EQ(t.command.norm(), 0.0);
    }
  }
  EXPECT_FALSE(r.ticks[106].events & kEventNonFiniteMeasurement);
  EXPECT_LT(r.ticks.back().diagnostics.position_error, 1e-4);  // it recovers and arrives
}

TEST(SimulatorTest, FrozenSensorIsDetectedAndStopped) {
  Scenario s = BaxterLiftScenario();
  FaultSpec f;
  f.kind = FaultSpec::Kind::kFrozenSensor;
  f.time = 1.0;
  f.ticks = 20;
  s.faults.push_back(f);
  Simulator sim(s);
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed);
  int frozen = 0;
  for (const TickRecord& t : r.ticks) {
    if (t.events & kEventFrozenSensor) {
      ++frozen;
      EXPECT_EQ(t.command.norm(), 0.0);
    }
  }
  EXPECT_GE(frozen, Simulator::kFrozenStopTicks);
  EXPECT_LT(r.ticks.back().diagnostics.position_error, 1e-3);
}

TEST(SimulatorTest, IterationLimitFaultFallsBackAndIsReported) {
  Scenario s = WithSphereAboveForearm(BaxterLiftScenario());
  FaultSpec f;
  f.kind = FaultSpec::Kind::kQpIterationLimit;
  f.time = 1.0;
  f.ticks = 100;
  s.faults.push_back(f);
  Simulator sim(s);
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed);
  int fallbacks = 0;
  for (int k = 100; k < 200; ++k) {
    const auto& d = r.ticks[k].diagnostics;
    if (d.first_status == ik::qp::QpStatus::kMaxIterations) {
      ++fallbacks;
      EXPECT_NE(d.fallback, ik::Fallback::kNone) << k;
    }
  }
  EXPECT_GT(fallbacks, 0);
  EXPECT_EQ(r.violation_samples, 0);
  EXPECT_EQ(r.ticks[220].diagnostics.first_status, ik::qp::QpStatus::kOptimal);
}

TEST(SimulatorTest, ObstacleJumpingIntoTheSecurityZoneIsReportedNotHidden) {
  Scenario s = WithSphereAboveForearm(BaxterLiftScenario());
  FaultSpec f;
  f.kind = FaultSpec::Kind::kObstacleJump;
  f.time = 2.0;
  f.obstacle = 0;
  f.offset = Eigen::Vector3d(0, 0, -0.1);
  s.faults.push_back(f);
  Simulator sim(s);
  const SimulationResult& r = sim.Run();
  ASSERT_TRUE(r.completed);
  int fallbacks = 0;
  for (const TickRecord& t : r.ticks) {
    ASSERT_TRUE(AllFinite(t));
    fallbacks += t.diagnostics.fallback != ik::Fallback::kNone;
  }
  EXPECT_GT(fallbacks, 0);
  EXPECT_GT(r.violation_samples, 0);  // the jump put it inside d_s; the check says so
}

TEST(SimulatorTest, RejectsAnObstacleThatStartsInsideTheSecurityDistance) {
  Scenario s = BaxterLiftScenario();
  Simulator probe(s);
  const Eigen::Vector3d elbow = probe.world().FindLinkPose("left_lower_elbow")->translation();
  s.obstacles.emplace_back("inside", 0.05, world::collision::MakeStaticMotion(elbow));
  try {
    Simulator sim(s);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'inside'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("security distance"), std::string::npos) << e.what();
  }
}

TEST(SimulatorTest, RejectsBadSetUp) {
  Scenario s = BaxterLiftScenario();
  s.q0[3] = 10.0;
  EXPECT_THROW(Simulator{s}, InputError);
  s = BaxterLiftScenario();
  s.safety_substeps = 5;
  EXPECT_THROW(Simulator{s}, InputError);
  s = BaxterLiftScenario();
  s.controller.security_distance = s.controller.influence_distance;
  EXPECT_THROW(Simulator{s}, InputError);
  s = BaxterLiftScenario();
  s.duration = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Simulator{s}, InputError);
  s = BaxterLiftScenario();
  s.q0.resize(6);
  EXPECT_THROW(Simulator{s}, InputError);
}

// A URDF whose links have no mass (a singular mass matrix) used to pass set-up and fail a
// rigid run at its first tick (CVODE). The Simulator (and the loader, through Simulator::Check)
// now refuses it for the dynamic plants, at robot.urdf; the kinematic plant needs no masses.
TEST(SimulatorLimitsTest, MasslessLinksAreRefusedAtSetUpNotAtTheFirstTick) {
  std::ifstream in(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf =
      std::regex_replace(text.str(), std::regex("<mass value=\"[^\"]*\""), "<mass value=\"0\"");
  urdf = std::regex_replace(urdf, std::regex("(i[xyz][xyz])=\"[^\"]*\""), "$1=\"0\"");
  ASSERT_NE(urdf, text.str());
  const std::string path =
      ::testing::TempDir() + "/reflex_massless_baxter_" + std::to_string(::getpid()) + ".urdf";
  std::ofstream(path) << urdf;
  Scenario s = BaxterLiftScenario(plant::PlantKind::kRigid);
  EXPECT_NO_THROW(Simulator::Check(s));
  s.urdf = path;
  try {
    Simulator::Check(s);
    ADD_FAILURE() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "robot.urdf");
    EXPECT_NE(e.message().find("not positive definite"), std::string::npos) << e.what();
  }
  s.plant = plant::PlantKind::kKinematic;
  EXPECT_NO_THROW(Simulator::Check(s));
}

// No tip link: refused at robot.tip, naming the URDF's leaf links (taken from the model, not from
// a list of known robots) as the candidates.
TEST(SimulatorLimitsTest, AnEmptyTipIsRefusedNamingTheLeafLinks) {
  Scenario s = BaxterLiftScenario();
  s.tip_link.clear();
  try {
    Simulator::Check(s);
    ADD_FAILURE() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "robot.tip");
    EXPECT_NE(e.message().find("its leaf links: "), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("left_gripper"), std::string::npos) << e.what();
    EXPECT_EQ(e.message().find("left_hand,"), std::string::npos) << e.what();  // not a leaf
  }
}

// Every limit of engine/limits.h, as the Simulator reports it: a ScenarioError with the key.
TEST(SimulatorLimitsTest, EveryLimitNamesItsKey) {
  auto key_of = [](const Scenario& s) -> std::string {
    try {
      Simulator::Check(s);
    } catch (const ScenarioError& e) {
      return e.key();
    }
    return "";
  };
  EXPECT_EQ(key_of(BaxterLiftScenario()), "");
  Scenario s = BaxterLiftScenario();
  s.duration = 0.004;  // less than half of T = 0.01 s: no tick
  EXPECT_EQ(key_of(s), "duration");
  s.duration = 0.005;  // rounds to one tick
  EXPECT_EQ(key_of(s), "");
  s.duration = (kMaxTicks + 1) * s.controller.dt;
  EXPECT_EQ(key_of(s), "duration");
  s.duration = 1e300;  // does not fit a long
  EXPECT_EQ(key_of(s), "duration");
  s = BaxterLiftScenario();
  s.safety_substeps = kMaxSafetySubsteps + 1;
  EXPECT_EQ(key_of(s), "safety_substeps");
  s = BaxterLiftScenario();
  s.path.waypoints[0].rotation = Eigen::Vector3d(1e154, 0, 0);
  EXPECT_EQ(key_of(s), "path.waypoints[0].rotation");
  s.path.waypoints[0].rotation = Eigen::Vector3d(0, 0, kMaxPathRotation);
  EXPECT_EQ(key_of(s), "");
  s.path.waypoints[0].relative = false;
  s.path.waypoints[0].position = Eigen::Vector3d(2e3, 0, 0);
  EXPECT_EQ(key_of(s), "path.waypoints[0].position");
  s = BaxterLiftScenario();
  for (int i = 0; i <= kMaxObstacles; ++i) {
    s.obstacles.emplace_back("o" + std::to_string(i), 0.01,
                             world::collision::MakeStaticMotion(Eigen::Vector3d(5, 0.01 * i, 0)));
  }
  EXPECT_EQ(key_of(s), "obstacles");
  s = BaxterLiftScenario();
  s.q0[3] = 9.0;
  EXPECT_EQ(key_of(s), "initial.q[3]");
  s = BaxterLiftScenario();
  s.faults.push_back({FaultSpec::Kind::kObstacleJump, 1.0, 1, 0, Eigen::Vector3d::Zero()});
  EXPECT_EQ(key_of(s), "faults[0].obstacle");
  s = BaxterLiftScenario();
  s.plant = plant::PlantKind::kRigid;
  s.plant_options.servo_time_constant = -1.0;
  EXPECT_EQ(key_of(s), "plant");
  s = BaxterLiftScenario();
  s.preset = "fast";
  EXPECT_EQ(key_of(s), "controller.preset");
  s.preset = "paper";
  EXPECT_EQ(key_of(s), "");
  s = BaxterLiftScenario();
  s.controller.relaxation.delta_upper[2] = -0.01;
  EXPECT_EQ(key_of(s), "controller.relaxation.delta_upper");
  s.controller.relaxation.delta_upper[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(key_of(s), "controller.relaxation.delta_upper");
  s = BaxterLiftScenario();
  s.controller.relaxation.delta_lower[0] = 0.01;
  EXPECT_EQ(key_of(s), "controller.relaxation.delta_lower");
}

}  // namespace
}  // namespace reflex::engine
