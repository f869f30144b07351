// Motion laws: velocity against finite differences of position, waypoints passed at their
// times, the intruder heading for its link, and bad input naming the obstacle and the field.

#include "world/collision/obstacles.h"

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "tests/collision/test_robots.h"
#include "world/collision/collision_world.h"
#include "world/collision/motion_registry.h"
#include "world/urdf_loader.h"

namespace reflex::world::collision {
namespace {

// v(t) against the central difference of p at random times in [t0, t1].
void ExpectVelocityIsDerivative(const collision::MotionLaw& law, double t0, double t1,
                                unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(t0, t1);
  constexpr double h = 1e-6;
  for (int i = 0; i < 500; ++i) {
    const double t = u(rng);
    const Eigen::Vector3d fd = (law.Evaluate(t + h).p_BSo - law.Evaluate(t - h).p_BSo) / (2 * h);
    const Eigen::Vector3d v = law.Evaluate(t).v_BSo;
    EXPECT_LT((fd - v).norm(), 1e-6 * std::max(1.0, v.norm())) << "t = " << t;
  }
}

TEST(MotionLawTest, StaticAndConstantVelocity) {
  const auto still = collision::MakeStaticMotion(Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(still->Evaluate(7.0).p_BSo, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(still->Evaluate(7.0).v_BSo, Eigen::Vector3d::Zero());
  const auto moving = collision::MakeConstantVelocityMotion(Eigen::Vector3d(1, 0, 0),
                                                            Eigen::Vector3d(0, 2, -1), 0.5);
  EXPECT_TRUE(moving->Evaluate(1.5).p_BSo.isApprox(Eigen::Vector3d(1, 2, -1)));
  ExpectVelocityIsDerivative(*moving, -2, 2, 1);
}

TEST(MotionLawTest, Oscillations) {
  const auto line = collision::MakeLinearOscillation(Eigen::Vector3d(0.5, 0.2, 0.1),
                                                     Eigen::Vector3d(0, 0, 2), 0.15, 0.7, 0.3);
  ExpectVelocityIsDerivative(*line, 0, 5, 2);
  // Quarter period from phase 0: at the amplitude along the normalised axis.
  const auto line0 = collision::MakeLinearOscillation(Eigen::Vector3d::Zero(),
                                                      Eigen::Vector3d(0, 0, 2), 0.15, 0.5, 0.0);
  EXPECT_TRUE(line0->Evaluate(0.5).p_BSo.isApprox(Eigen::Vector3d(0, 0, 0.15), 1e-12));

  const Eigen::Vector3d centre(0.6, 0.3, 0.2), normal(1, 1, 0.5);
  const auto circle = collision::MakeCircularMotion(centre, normal, 0.2, 0.4, 1.0);
  ExpectVelocityIsDerivative(*circle, 0, 5, 3);
  for (double t : {0.0, 0.3, 1.7}) {
    const collision::MotionState s = circle->Evaluate(t);
    EXPECT_NEAR((s.p_BSo - centre).norm(), 0.2, 1e-12);
    EXPECT_NEAR((s.p_BSo - centre).dot(normal.normalized()), 0.0, 1e-12);
    EXPECT_NEAR(s.v_BSo.norm(), 0.2 * 2 * testing::kPi * 0.4, 1e-12);
    // Counter-clockwise about the normal.
    EXPECT_GT((s.p_BSo - centre).cross(s.v_BSo).dot(normal), 0.0);
  }
  // Period 1/f.
  EXPECT_TRUE(circle->Evaluate(0.3).p_BSo.isApprox(circle->Evaluate(0.3 + 2.5).p_BSo, 1e-12));
}

TEST(MotionLawTest, WaypointsPassedAtTheirTimes) {
  const std::vector<double> times = {0.0, 0.5, 1.5, 1.8, 3.0};
  const std::vector<Eigen::Vector3d> points = {
      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, 0.1, 0), Eigen::Vector3d(0.2, 0.5, 0.3),
      Eigen::Vector3d(-0.1, 0.4, 0.2), Eigen::Vector3d(0, 0, 0.5)};
  for (auto interpolation : {collision::WaypointInterpolation::kPiecewiseLinear,
                             collision::WaypointInterpolation::kCatmullRom}) {
    const auto law = collision::MakeWaypointMotion(times, points, interpolation);
    for (std::size_t i = 0; i < times.size(); ++i) {
      EXPECT_LT((law->Evaluate(times[i]).p_BSo - points[i]).norm(), 1e-12) << i;
    }
    // Held before the first and after the last waypoint.
    EXPECT_EQ(law->Evaluate(-1.0).p_BSo, points.front());
    EXPECT_EQ(law->Evaluate(-1.0).v_BSo, Eigen::Vector3d::Zero());
    EXPECT_EQ(law->Evaluate(4.0).p_BSo, points.back());
    // Velocity = d position / dt inside each segment.
    for (std::size_t k = 0; k + 1 < times.size(); ++k) {
      ExpectVelocityIsDerivative(*law, times[k] + 1e-5, times[k + 1] - 1e-5,
                                 static_cast<unsigned>(10 + k));
    }
  }
  // Piecewise linear: constant velocity per segment.
  const auto linear = collision::MakeWaypointMotion(
      times, points, collision::WaypointInterpolation::kPiecewiseLinear);
  EXPECT_TRUE(linear->Evaluate(0.25).v_BSo.isApprox((points[1] - points[0]) / 0.5, 1e-12));
  // Catmull–Rom: C¹ (velocity continuous at each waypoint, Catmull–Rom tangent there, zero at
  // the ends).
  const auto smooth =
      collision::MakeWaypointMotion(times, points, collision::WaypointInterpolation::kCatmullRom);
  for (std::size_t i = 1; i + 1 < times.size(); ++i) {
    const Eigen::Vector3d before = smooth->Evaluate(times[i] - 1e-9).v_BSo;
    const Eigen::Vector3d after = smooth->Evaluate(times[i] + 1e-9).v_BSo;
    EXPECT_LT((before - after).norm(), 1e-6) << i;
    const Eigen::Vector3d tangent = (points[i + 1] - points[i - 1]) / (times[i + 1] - times[i - 1]);
    EXPECT_LT((smooth->Evaluate(times[i]).v_BSo - tangent).norm(), 1e-6) << i;
  }
  EXPECT_LT(smooth->Evaluate(1e-9).v_BSo.norm(), 1e-6);
  EXPECT_LT(smooth->Evaluate(3.0 - 1e-9).v_BSo.norm(), 1e-6);
}

class FixedLinks final : public collision::LinkPoseSource {
 public:
  const Eigen::Isometry3d* FindLinkPose(const std::string& name) const override {
    const auto it = poses.find(name);
    return it == poses.end() ? nullptr : &it->second;
  }
  std::map<std::string, Eigen::Isometry3d> poses;
};

TEST(MotionLawTest, IntruderHeadsForItsLink) {
  FixedLinks links;
  links.poses["hand"] = Eigen::Isometry3d(Eigen::Translation3d(1.0, 0.0, 0.0));
  auto law = collision::MakeIntruderMotion(Eigen::Vector3d(0, 1, 0), "hand", 0.5, 0.0);
  // At rest before the first Advance().
  EXPECT_EQ(law->Evaluate(1.0).v_BSo, Eigen::Vector3d::Zero());
  law->Advance(0.0, links);
  const Eigen::Vector3d heading = Eigen::Vector3d(1, -1, 0).normalized();
  EXPECT_TRUE(law->Evaluate(0.0).v_BSo.isApprox(0.5 * heading, 1e-12));
  EXPECT_TRUE(law->Evaluate(0.4).p_BSo.isApprox(Eigen::Vector3d(0, 1, 0) + 0.2 * heading, 1e-12));
  ExpectVelocityIsDerivative(*law, 0.0, 2.0, 20);
  // The link moves: the next Advance() re-aims from where the intruder is.
  law->Advance(1.0, links);
  const Eigen::Vector3d p1 = law->Evaluate(1.0).p_BSo;
  links.poses["hand"] = Eigen::Isometry3d(Eigen::Translation3d(p1 + Eigen::Vector3d(0, 0, 0.4)));
  law->Advance(1.0, links);
  EXPECT_TRUE(law->Evaluate(1.0).p_BSo.isApprox(p1, 1e-12));
  EXPECT_TRUE(law->Evaluate(1.0).v_BSo.isApprox(Eigen::Vector3d(0, 0, 0.5), 1e-12));
  // Reaches the target after 0.8 s and stops there.
  EXPECT_TRUE(law->Evaluate(2.0).p_BSo.isApprox(p1 + Eigen::Vector3d(0, 0, 0.4), 1e-12));
  EXPECT_EQ(law->Evaluate(2.0).v_BSo, Eigen::Vector3d::Zero());
  // A clone keeps the state.
  const auto copy = law->Clone();
  EXPECT_EQ(copy->Evaluate(1.3).p_BSo, law->Evaluate(1.3).p_BSo);
  // Unknown link.
  FixedLinks empty;
  EXPECT_THROW(law->Advance(3.0, empty), InputError);
}

TEST(MotionLawTest, IntruderInTheWorldApproachesTheArm) {
  const RobotModel model = LoadRobotModel(testing::BaxterUrdfPath());
  const ik::KinematicChain chain(ExtractChain(model, "base", "left_hand"));
  collision::CollisionWorld world(model, chain);
  ik::KinematicsData data = chain.MakeData();
  Eigen::VectorXd q(7);
  q << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  chain.ForwardKinematics(q, &data);
  world.Update(data);
  const Eigen::Vector3d start = data.X_BT.translation() + Eigen::Vector3d(0.8, 0.3, 0.2);
  world.AddObstacle(collision::SphereObstacle(
      "intruder", 0.05, collision::MakeIntruderMotion(start, "left_hand", 0.4)));
  double previous = (start - data.X_BT.translation()).norm();
  for (int k = 1; k <= 20; ++k) {
    q(0) += 0.01;  // The arm moves a little; the intruder follows its hand.
    chain.ForwardKinematics(q, &data);
    world.Update(data);
    world.SetObstaclesTime(0.05 * k);
    const collision::MotionState& s = world.obstacle_state(0);
    const Eigen::Vector3d to_hand = data.X_BT.translation() - s.p_BSo;
    const double gap = to_hand.norm();
    EXPECT_LT(gap, previous) << k;
    EXPECT_NEAR(s.v_BSo.norm(), 0.4, 1e-12);
    EXPECT_GT(s.v_BSo.normalized().dot(to_hand.normalized()), 0.99) << k;
    previous = gap;
  }
  EXPECT_THROW(world.AddObstacle(collision::SphereObstacle(
                   "lost", 0.05, collision::MakeIntruderMotion(start, "no_such_link", 0.4))),
               InputError);
}

void ExpectInputError(const std::function<void()>& make, const std::string& obstacle,
                      const std::string& field) {
  try {
    make();
    ADD_FAILURE() << "no error for " << field;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'" + obstacle + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << what;
  }
}

TEST(SphereObstacleTest, BadInputNamesObstacleAndField) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const double nan = std::nan("");
  ExpectInputError([&] { collision::SphereObstacle("b", 0.0, collision::MakeStaticMotion(o)); },
                   "b", "radius");
  ExpectInputError([&] { collision::SphereObstacle("b", -1.0, collision::MakeStaticMotion(o)); },
                   "b", "radius");
  ExpectInputError([&] { collision::SphereObstacle("b", nan, collision::MakeStaticMotion(o)); },
                   "b", "radius");
  ExpectInputError(
      [&] { collision::SphereObstacle("b", INFINITY, collision::MakeStaticMotion(o)); }, "b",
      "radius");
  ExpectInputError(
      [&] {
        collision::SphereObstacle("b", 0.1, collision::MakeStaticMotion(o),
                                  Eigen::Vector4d(1, 2, 0, 1));
      },
      "b", "rgba");
  ExpectInputError([&] { collision::SphereObstacle("b", 0.1, nullptr); }, "b", "motion");
  ExpectInputError(
      [&] {
        collision::SphereObstacle("c", 0.1,
                                  collision::MakeStaticMotion(Eigen::Vector3d(nan, 0, 0)));
      },
      "c", "position");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "v", 0.1, collision::MakeConstantVelocityMotion(o, Eigen::Vector3d(0, INFINITY, 0)));
      },
      "v", "velocity");
  ExpectInputError(
      [&] {
        collision::SphereObstacle("osc", 0.1, collision::MakeLinearOscillation(o, o, 0.1, 1.0));
      },
      "osc", "oscillation axis");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "osc", 0.1, collision::MakeLinearOscillation(o, Eigen::Vector3d::UnitX(), 0.1, -1.0));
      },
      "osc", "oscillation frequency");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "osc", 0.1, collision::MakeLinearOscillation(o, Eigen::Vector3d::UnitX(), nan, 1.0));
      },
      "osc", "oscillation amplitude");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "ring", 0.1, collision::MakeCircularMotion(o, Eigen::Vector3d::UnitZ(), -0.2, 1));
      },
      "ring", "circle radius");
  ExpectInputError(
      [&] { collision::SphereObstacle("ring", 0.1, collision::MakeCircularMotion(o, o, 0.2, 1)); },
      "ring", "circle normal");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "wp", 0.1,
            collision::MakeWaypointMotion({0.0, 1.0, 1.0}, {o, o, o},
                                          collision::WaypointInterpolation::kCatmullRom));
      },
      "wp", "waypoint times[2]");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "wp", 0.1,
            collision::MakeWaypointMotion({0.0, 1.0}, {o},
                                          collision::WaypointInterpolation::kCatmullRom));
      },
      "wp", "waypoint times");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "wp", 0.1,
            collision::MakeWaypointMotion({}, {}, collision::WaypointInterpolation::kCatmullRom));
      },
      "wp", "waypoint positions");
  ExpectInputError(
      [&] {
        collision::SphereObstacle(
            "wp", 0.1,
            collision::MakeWaypointMotion({0.0, 1.0}, {o, Eigen::Vector3d(0, nan, 0)},
                                          collision::WaypointInterpolation::kPiecewiseLinear));
      },
      "wp", "waypoint positions[1]");
  ExpectInputError(
      [&] {
        collision::SphereObstacle("in", 0.1, collision::MakeIntruderMotion(o, "left_hand", -0.1));
      },
      "in", "intruder speed");
  ExpectInputError(
      [&] { collision::SphereObstacle("in", 0.1, collision::MakeIntruderMotion(o, "", 0.1)); },
      "in", "intruder target link");
  EXPECT_THROW(collision::SphereObstacle("", 0.1, collision::MakeStaticMotion(o)), InputError);
}

TEST(SphereObstacleTest, CopiesAreIndependent) {
  collision::SphereObstacle a(
      "a", 0.1,
      collision::MakeConstantVelocityMotion(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()));
  collision::SphereObstacle b = a;
  EXPECT_EQ(b.name(), "a");
  EXPECT_EQ(b.radius(), 0.1);
  EXPECT_TRUE(b.StateAt(2.0).p_BSo.isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_NE(&a.motion(), &b.motion());
}

// Every law describes itself as the registered spec it was built from: building that spec again
// gives a law with the same description that moves the same way, and every registered law is
// covered (a new law must add its case here).
TEST(MotionRegistryTest, EveryLawDescribesItselfAsItsSpec) {
  const Eigen::Vector3d p(0.4, -0.2, 0.9);
  std::vector<std::unique_ptr<MotionLaw>> laws;
  laws.push_back(MakeStaticMotion(p));
  laws.push_back(MakeConstantVelocityMotion(p, Eigen::Vector3d(0.1, 0.2, -0.3), 0.25));
  laws.push_back(MakeLinearOscillation(p, Eigen::Vector3d(0, 3, 4), 0.2, 0.5, 0.1));
  laws.push_back(MakeCircularMotion(p, Eigen::Vector3d(0, 0, 2), 0.3, 0.4, -0.2));
  laws.push_back(MakeWaypointMotion({0.5, 1.0, 2.0}, {p, p + Eigen::Vector3d::UnitX(), p},
                                    WaypointInterpolation::kCatmullRom));
  laws.push_back(MakeIntruderMotion(p, "left_hand", 0.3, 0.5));
  std::set<std::string> covered;
  for (const auto& law : laws) {
    const MotionSpec spec = law->Describe();
    covered.insert(spec.type);
    const MotionLawEntry* entry = FindMotionLaw(spec.type);
    ASSERT_NE(entry, nullptr) << spec.type;
    ASSERT_EQ(spec.params.size(), entry->params.size()) << spec.type;
    for (std::size_t i = 0; i < spec.params.size(); ++i) {
      EXPECT_EQ(spec.params[i].key, entry->params[i].key) << spec.type;
    }
    const std::unique_ptr<MotionLaw> again = BuildMotionLaw(spec, "x");
    EXPECT_TRUE(again->Describe() == spec) << spec.type;
    for (const double t : {0.0, 0.3, 0.75, 1.4, 3.0}) {
      EXPECT_EQ(again->Evaluate(t).p_BSo, law->Evaluate(t).p_BSo) << spec.type << " t=" << t;
      EXPECT_EQ(again->Evaluate(t).v_BSo, law->Evaluate(t).v_BSo) << spec.type << " t=" << t;
    }
  }
  for (const MotionLawEntry& e : MotionLaws()) EXPECT_EQ(covered.count(e.name), 1u) << e.name;
  // A stateful law describes itself as built, not as advanced.
  std::unique_ptr<MotionLaw> intruder = MakeIntruderMotion(p, "left_hand", 0.3, 0.0);
  const MotionSpec before = intruder->Describe();
  struct Links final : LinkPoseSource {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const Eigen::Isometry3d* FindLinkPose(const std::string&) const override { return &X; }
  } links;
  intruder->Advance(0.0, links);
  intruder->Advance(1.0, links);
  EXPECT_NE(intruder->Evaluate(1.0).p_BSo, p);
  EXPECT_TRUE(intruder->Describe() == before);
}

// A spec that is not a registered law with its parameters fails naming the obstacle and the fix.
TEST(MotionRegistryTest, BadSpecsFailNamingTheObstacleAndTheParameter) {
  auto expect = [](const MotionSpec& spec, const std::string& part) {
    try {
      BuildMotionLaw(spec, "ball");
      ADD_FAILURE() << "accepted: " << part;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("obstacle 'ball'"), std::string::npos) << message;
      EXPECT_NE(message.find(part), std::string::npos) << message;
      EXPECT_NE(message.find("expected"), std::string::npos) << message;
    }
  };
  expect({"spiral", {}}, "motion type 'spiral' is not registered");
  expect({"static", {}}, "has 0 parameters");
  MotionSpec spec = MakeStaticMotion(Eigen::Vector3d::Zero())->Describe();
  spec.params[0].numbers.pop_back();
  expect(spec, "motion.position is not 3 numbers");
  spec =
      MakeCircularMotion(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.1, 1.0)->Describe();
  spec.params[2].numbers = {-0.1};
  expect(spec, "motion.radius is negative");
  spec = MakeWaypointMotion({0.0, 1.0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()},
                            WaypointInterpolation::kPiecewiseLinear)
             ->Describe();
  spec.params[0].text = "spline";
  expect(spec, "one of linear | catmull_rom");
  spec.params[0].text = "linear";
  spec.params[2].points.pop_back();
  expect(spec, "motion.positions: found 1 positions for 2 times");
  // The law's own Validate() runs too (its message names the obstacle and the field).
  spec.params[2].points.push_back(Eigen::Vector3d::UnitX());
  spec.params[1].numbers[0] = std::nan("");
  ExpectInputError([&] { BuildMotionLaw(spec, "ball"); }, "ball", "waypoint times[0]");
}

}  // namespace
}  // namespace reflex::world::collision
