// CollisionWorld: distances, witness points and normals against closed forms, penetration,
// the d_i cut, broadphase culling against an all-pairs run, the rows' Jacobians and the
// derivative of the distance by finite differences on Baxter's left arm.

#include "world/collision/collision_world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "tests/collision/test_robots.h"
#include "world/urdf_loader.h"

namespace reflex::world::collision {
namespace {

using testing::MakeWristRobot;
using testing::PointerMotion;

constexpr double kTol = 1e-9;

Eigen::Isometry3d RandomPose(std::mt19937* rng, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(*rng), u(*rng), u(*rng), u(*rng));
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = spread * Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  return X;
}

// The closed-form signed distance between the primitive at X_BG and a sphere (c, r), with the
// witness points and the normal in the ProximityPair convention. Returns false when the case is
// too close to a tie (normal ill-defined) to compare.
bool ClosedForm(const Primitive& p, const Eigen::Isometry3d& X_BG, const Eigen::Vector3d& c,
                double r, collision::ProximityPair* out) {
  Eigen::Vector3d core;  // Closest point of the core (centre, segment or box) to c.
  double rounding = 0.0;
  if (p.type == Primitive::kSphere || p.type == Primitive::kCapsule) {
    rounding = p.size(0);
    if (p.type == Primitive::kSphere) {
      core = X_BG.translation();
    } else {
      const Eigen::Vector3d a = X_BG * Eigen::Vector3d(0, 0, -0.5 * p.size(1));
      const Eigen::Vector3d b = X_BG * Eigen::Vector3d(0, 0, 0.5 * p.size(1));
      const double s = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      core = a + s * (b - a);
    }
    const double len = (core - c).norm();
    if (len < 1e-6) return false;
    out->n_B = (core - c) / len;
    out->distance = len - rounding - r;
    out->p_BP1 = core - rounding * out->n_B;
  } else {  // Box.
    const Eigen::Vector3d h = 0.5 * p.size;
    const Eigen::Vector3d c_G = X_BG.inverse() * c;
    const Eigen::Vector3d q_G = c_G.cwiseMax(-h).cwiseMin(h);
    const double len = (q_G - c_G).norm();
    if (len > 1e-9) {
      out->n_B = X_BG.linear() * (q_G - c_G) / len;
      out->distance = len - r;
      out->p_BP1 = X_BG * q_G;
    } else {
      if (len > 0.0 || (h - c_G.cwiseAbs()).minCoeff() < 1e-6) return false;
      // Inside: the nearest face; skip near ties.
      Eigen::Vector3d depth = h - c_G.cwiseAbs();
      int i;
      const double best = depth.minCoeff(&i);
      depth(i) = std::numeric_limits<double>::infinity();
      if (depth.minCoeff() - best < 1e-6) return false;
      const double sign = c_G(i) >= 0 ? 1.0 : -1.0;
      Eigen::Vector3d f_G = c_G;
      f_G(i) = sign * h(i);
      out->n_B = -sign * X_BG.linear().col(i);
      out->distance = -best - r;
      out->p_BP1 = X_BG * f_G;
    }
  }
  out->p_BP2 = c + r * out->n_B;
  return true;
}

struct ClosedFormStats {
  int compared = 0;
  int penetrating = 0;
  int deep = 0;
};

// Random wrist poses and sphere positions around the primitive; every pair is compared.
ClosedFormStats CompareWithClosedForm(const Primitive& primitive, int trials, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ClosedFormStats stats;
  for (int w = 0; w < 10; ++w) {
    Primitive p = primitive;
    p.X_LG = RandomPose(&rng, 0.1);
    const auto robot = MakeWristRobot(p);
    const ik::KinematicChain chain(robot.chain);
    collision::CollisionWorldOptions options;
    options.influence_distance = 10.0;
    collision::CollisionWorld world(robot.model, chain, options);
    Eigen::Vector3d p_BSo = Eigen::Vector3d::Zero();
    const double r = 0.02 + 0.1 * (u(rng) + 1.0);
    world.AddObstacle(
        collision::SphereObstacle("ball", r, std::make_unique<PointerMotion>(&p_BSo)));
    ik::KinematicsData data = chain.MakeData();
    std::vector<collision::ProximityPair> pairs;
    for (int k = 0; k < trials / 10; ++k) {
      const Eigen::Vector3d q(3.1 * u(rng), 3.1 * u(rng), 3.1 * u(rng));
      chain.ForwardKinematics(q, &data);
      world.Update(data);
      const Eigen::Isometry3d X_BG = data.X_BJ[2] * p.X_LG;
      // Around the primitive, within about its size plus the sphere: some pairs penetrate.
      const double extent = p.size.maxCoeff() + r;
      p_BSo = X_BG.translation() + 1.2 * extent * Eigen::Vector3d(u(rng), u(rng), u(rng));
      world.SetObstaclesTime(0.0);
      collision::ProximityPair expected;
      if (!ClosedForm(p, X_BG, p_BSo, r, &expected)) continue;
      world.ComputeProximity(&pairs);
      EXPECT_EQ(pairs.size(), 1u);
      if (pairs.size() != 1u) return stats;
      const collision::ProximityPair& got = pairs[0];
      ++stats.compared;
      if (expected.distance < 0) ++stats.penetrating;
      if (expected.distance < -r) ++stats.deep;
      SCOPED_TRACE("trial " + std::to_string(k) +
                   " expected d = " + std::to_string(expected.distance));
      EXPECT_NEAR(got.distance, expected.distance, kTol);
      EXPECT_LT((got.n_B - expected.n_B).norm(), kTol);
      EXPECT_LT((got.p_BP1 - expected.p_BP1).norm(), kTol);
      EXPECT_LT((got.p_BP2 - expected.p_BP2).norm(), kTol);
      EXPECT_NEAR(got.n_B.norm(), 1.0, 1e-12);
      EXPECT_LT((got.p_BP1 - (got.p_BP2 + got.distance * got.n_B)).norm(), kTol);
      EXPECT_EQ(got.link_name, "l2");
      EXPECT_EQ(got.other_name, "ball");
      EXPECT_EQ(got.frame, 2);
      if (::testing::Test::HasFailure()) return stats;
    }
  }
  return stats;
}

TEST(CollisionWorldTest, SphereSphereMatchesClosedForm) {
  Primitive p;
  p.type = Primitive::kSphere;
  p.size = Eigen::Vector3d(0.08, 0, 0);
  const ClosedFormStats stats = CompareWithClosedForm(p, 1200, 1);
  EXPECT_GE(stats.compared, 1000);
  EXPECT_GE(stats.penetrating, 50);
}

TEST(CollisionWorldTest, SphereCapsuleMatchesClosedForm) {
  Primitive p;
  p.type = Primitive::kCapsule;
  p.size = Eigen::Vector3d(0.06, 0.25, 0);
  const ClosedFormStats stats = CompareWithClosedForm(p, 1200, 2);
  EXPECT_GE(stats.compared, 1000);
  EXPECT_GE(stats.penetrating, 50);
}

TEST(CollisionWorldTest, SphereBoxMatchesClosedFormWithMarginZero) {
  Primitive p;
  p.type = Primitive::kBox;
  p.size = Eigen::Vector3d(0.3, 0.12, 0.2);
  const ClosedFormStats stats = CompareWithClosedForm(p, 1200, 3);
  EXPECT_GE(stats.compared, 1000);
  EXPECT_GE(stats.penetrating, 50);
  EXPECT_GE(stats.deep, 10);  // Sphere centre inside the box: Bullet's EPA path.
}

// A world of Baxter's left arm with the right arm and head at fixed positions.
struct BaxterFixture {
  BaxterFixture(double d_i = 0.4, bool self_collision = false)
      : model(LoadRobotModel(testing::BaxterUrdfPath())),
        chain(ExtractChain(model, "base", "left_hand")),
        data(chain.MakeData()),
        world(model, chain, Options(d_i, self_collision)) {}

  static collision::CollisionWorldOptions Options(double d_i, bool self_collision) {
    collision::CollisionWorldOptions options;
    options.influence_distance = d_i;
    options.self_collision = self_collision;
    options.fixed_joint_positions = {{"right_s1", -0.55}, {"right_e1", 0.75}, {"right_w1", 1.26}};
    return options;
  }

  Eigen::VectorXd RandomQ(std::mt19937* rng) const {
    Eigen::VectorXd q(chain.num_joints());
    for (int i = 0; i < q.size(); ++i) {
      std::uniform_real_distribution<double> u(chain.lower_limits()(i), chain.upper_limits()(i));
      q(i) = u(*rng);
    }
    return q;
  }

  void SetQ(const Eigen::VectorXd& q) {
    chain.ForwardKinematics(q, &data);
    world.Update(data);
  }

  RobotModel model;
  ik::KinematicChain chain;
  ik::KinematicsData data;
  collision::CollisionWorld world;
};

Eigen::VectorXd Neutral() {
  Eigen::VectorXd q(7);
  q << 0, -0.55, 0, 0.75, 0, 1.26, 0;
  return q;
}

TEST(CollisionWorldTest, BaxterArmLinksAndBodies) {
  BaxterFixture f;
  std::vector<std::string> arm;
  for (int i = 0; i < f.world.num_arm_links(); ++i) arm.push_back(f.world.arm_link_name(i));
  EXPECT_EQ(arm,
            (std::vector<std::string>{"left_upper_shoulder", "left_lower_shoulder",
                                      "left_upper_elbow", "left_lower_elbow", "left_upper_forearm",
                                      "left_lower_forearm", "left_wrist"}));
  for (int i = 0; i < f.world.num_arm_links(); ++i) EXPECT_EQ(f.world.arm_link_frame(i), i);
  std::vector<std::string> bodies;
  for (int i = 0; i < f.world.num_body_links(); ++i) bodies.push_back(f.world.body_link_name(i));
  for (const char* name : {"torso", "pedestal", "head", "right_upper_shoulder", "right_wrist"}) {
    EXPECT_NE(std::find(bodies.begin(), bodies.end(), name), bodies.end()) << name;
  }
  // Link poses: arm links follow Update(), static ones are fixed.
  f.SetQ(Neutral());
  const Eigen::Isometry3d* X_BW = f.world.FindLinkPose("left_wrist");
  ASSERT_NE(X_BW, nullptr);
  EXPECT_TRUE(X_BW->isApprox(f.data.X_BJ[6], 1e-12));
  const Eigen::Isometry3d* X_BH = f.world.FindLinkPose("left_hand");
  ASSERT_NE(X_BH, nullptr);
  EXPECT_TRUE(X_BH->isApprox(f.data.X_BT, 1e-12));
  EXPECT_EQ(f.world.FindLinkPose("no_such_link"), nullptr);
}

TEST(CollisionWorldTest, NothingWithinInfluenceDistanceGivesNoRow) {
  BaxterFixture f(0.2);
  f.SetQ(Neutral());
  const Eigen::Vector3d p_BWo = f.data.X_BJ[6].translation();
  // 1.5 m above the wrist: far from every link.
  Eigen::Vector3d p_BSo = p_BWo + Eigen::Vector3d(0, 0, 1.5);
  f.world.AddObstacle(
      collision::SphereObstacle("far", 0.05, std::make_unique<PointerMotion>(&p_BSo)));
  std::vector<collision::ProximityPair> pairs;
  std::vector<ik::CollisionRow> rows;
  f.world.ComputeProximity(&pairs);
  f.world.MakeCollisionRows(f.data, pairs, &rows);
  EXPECT_TRUE(pairs.empty());
  EXPECT_TRUE(rows.empty());
  EXPECT_GT(f.world.MinimumDistance(), 0.2);
  // Just inside d_i: one row at least (the closest link), all below d_i.
  collision::ProximityPair closest;
  const double d = f.world.MinimumDistance(&closest);
  p_BSo += (d - 0.19) * closest.n_B;  // n points from the obstacle towards the link.
  f.world.SetObstaclesTime(0.0);
  f.world.ComputeProximity(&pairs);
  ASSERT_FALSE(pairs.empty());
  for (const collision::ProximityPair& p : pairs) EXPECT_LT(p.distance, 0.2);
  EXPECT_NEAR(f.world.MinimumDistance(), 0.19, 1e-9);
}

TEST(CollisionWorldTest, BroadphaseCullingLeavesResultUnchanged) {
  BaxterFixture f(0.3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> positions(60);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    f.world.AddObstacle(collision::SphereObstacle("s" + std::to_string(i),
                                                  0.03 + 0.05 * (u(rng) + 1),
                                                  std::make_unique<PointerMotion>(&positions[i])));
  }
  std::vector<collision::ProximityPair> culled, all;
  int total_rows = 0, candidates = 0;
  for (int trial = 0; trial < 200; ++trial) {
    f.SetQ(f.RandomQ(&rng));
    for (auto& p : positions) p = Eigen::Vector3d(0.6 + 0.8 * u(rng), 0.5 + 0.9 * u(rng), u(rng));
    f.world.SetObstaclesTime(0.01 * trial);
    f.world.ComputeProximity(&culled);
    f.world.ComputeAllPairs(0.3, &all);
    candidates += f.world.last_candidate_pairs();
    ASSERT_EQ(culled.size(), all.size()) << "trial " << trial;
    for (std::size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(culled[i].id, all[i].id);
      EXPECT_EQ(culled[i].distance, all[i].distance);
      EXPECT_EQ(culled[i].p_BP1, all[i].p_BP1);
      EXPECT_EQ(culled[i].n_B, all[i].n_B);
    }
    total_rows += static_cast<int>(all.size());
  }
  EXPECT_GT(total_rows, 200);
  // The cull does cut: fewer narrowphase candidates than the 7 × 60 pairs per trial.
  EXPECT_LT(candidates, 200 * 7 * 60 / 2);
}

// ObstacleDistances and SelfDistance run the narrowphase only where the bounding spheres cannot
// rule a pair out: the distances, witness points and closest pairs must be the full loop's,
// bit for bit (the all-pairs run, with self-collision pairs, is that loop).
TEST(CollisionWorldTest, PrunedDistancesEqualTheFullLoop) {
  BaxterFixture f(0.3, /*self_collision=*/true);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> positions(40);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    f.world.AddObstacle(collision::SphereObstacle("s" + std::to_string(i),
                                                  0.03 + 0.05 * (u(rng) + 1),
                                                  std::make_unique<PointerMotion>(&positions[i])));
  }
  std::vector<collision::ProximityPair> all;
  std::vector<double> distances(positions.size());
  std::vector<Eigen::Vector3d> p_link(positions.size()), p_obstacle(positions.size());
  for (int trial = 0; trial < 200; ++trial) {
    f.SetQ(f.RandomQ(&rng));
    for (auto& p : positions) p = Eigen::Vector3d(0.6 + 1.2 * u(rng), 0.5 + 1.2 * u(rng), u(rng));
    f.world.SetObstaclesTime(0.01 * trial);
    f.world.ObstacleDistances(distances.data(), p_link.data(), p_obstacle.data());
    f.world.ComputeAllPairs(std::numeric_limits<double>::infinity(), &all);
    std::vector<const collision::ProximityPair*> nearest(positions.size(), nullptr);
    const collision::ProximityPair* self = nullptr;
    for (const collision::ProximityPair& p : all) {
      if (p.kind == collision::ProximityPair::kSelf) {
        if (self == nullptr || p.distance < self->distance) self = &p;
        continue;
      }
      const collision::ProximityPair*& n = nearest[static_cast<std::size_t>(p.other)];
      if (n == nullptr || p.distance < n->distance) n = &p;
    }
    for (std::size_t o = 0; o < positions.size(); ++o) {
      ASSERT_NE(nearest[o], nullptr);
      EXPECT_EQ(distances[o], nearest[o]->distance) << trial << " " << o;
      EXPECT_EQ(p_link[o], nearest[o]->p_BP1) << trial << " " << o;
      EXPECT_EQ(p_obstacle[o], nearest[o]->p_BP2) << trial << " " << o;
    }
    collision::ProximityPair closest;
    ASSERT_NE(self, nullptr);
    EXPECT_EQ(f.world.SelfDistance(&closest), self->distance) << trial;
    EXPECT_EQ(closest.link, self->link);
    EXPECT_EQ(closest.other, self->other);
    EXPECT_EQ(closest.p_BP1, self->p_BP1);
    collision::ProximityPair min_pair;
    const double min = f.world.MinimumDistance(&min_pair);
    double expected = std::numeric_limits<double>::infinity();
    for (const collision::ProximityPair& p : all) expected = std::min(expected, p.distance);
    EXPECT_EQ(min, expected);
  }
}

// Far obstacles (beyond d_i of the arm's reach sphere) are left where they were by
// SetObstaclesTime until they may come near; the proximity pairs, rows and every distance query
// must be those of a world that moves every obstacle every time (the all-pairs run).
TEST(CollisionWorldTest, LazyFarObstaclesLeaveEveryQueryUnchanged) {
  BaxterFixture f(0.15);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Static ones far and near, fast ones that sweep in from far away, slow circles far out.
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    f.world.AddObstacle(
        collision::SphereObstacle("static" + std::to_string(i), 0.05,
                                  collision::MakeStaticMotion((0.5 + 2.5 * (u(rng) + 1)) * dir)));
  }
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d start = 4.0 * dir + Eigen::Vector3d(0.6, 0.3, 0.0);
    f.world.AddObstacle(
        collision::SphereObstacle("fast" + std::to_string(i), 0.05,
                                  collision::MakeConstantVelocityMotion(start, -2.0 * dir)));
  }
  for (int i = 0; i < 10; ++i) {
    f.world.AddObstacle(collision::SphereObstacle(
        "circle" + std::to_string(i), 0.05,
        collision::MakeCircularMotion(Eigen::Vector3d(0.6, 0.3, 0.0),
                                      Eigen::Vector3d(u(rng), u(rng), 1.0),
                                      0.4 + 1.5 * (u(rng) + 1), 0.3, u(rng))));
  }
  std::vector<collision::ProximityPair> culled, all;
  std::vector<double> distances(static_cast<std::size_t>(f.world.num_obstacles()));
  int pairs_seen = 0;
  const Eigen::VectorXd q0 = f.RandomQ(&rng);
  for (int k = 0; k < 400; ++k) {
    const double t = 0.01 * k;
    // A slow arm motion.
    f.SetQ(q0 + std::sin(t) * 0.3 * Eigen::VectorXd::Ones(7));
    f.world.SetObstaclesTime(t);
    f.world.ComputeProximity(&culled);
    f.world.ComputeAllPairs(0.15, &all);
    ASSERT_EQ(culled.size(), all.size()) << "tick " << k;
    for (std::size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(culled[i].id, all[i].id);
      EXPECT_EQ(culled[i].distance, all[i].distance);
      EXPECT_EQ(culled[i].v_BP2, all[i].v_BP2);
    }
    pairs_seen += static_cast<int>(all.size());
    f.world.ObstacleDistances(distances.data());
    std::vector<double> expected(distances.size(), std::numeric_limits<double>::infinity());
    f.world.ComputeAllPairs(std::numeric_limits<double>::infinity(), &all);
    for (const collision::ProximityPair& p : all) {
      double& e = expected[static_cast<std::size_t>(p.other)];
      e = std::min(e, p.distance);
    }
    for (int o = 0; o < f.world.num_obstacles(); ++o) {
      EXPECT_EQ(f.world.obstacle_state(o).p_BSo, f.world.obstacle(o).StateAt(t).p_BSo) << o;
      EXPECT_EQ(distances[static_cast<std::size_t>(o)], expected[static_cast<std::size_t>(o)]);
    }
  }
  EXPECT_GT(pairs_seen, 10);  // the fast ones do come near
}

// Adds `count` obstacles o0, o1, … in random directions around the shoulder, cycling through
// `kinds` kinds: static 0.4–4.4 m away, coming in at 1 m/s from 3 m, and (kinds = 3) oscillating
// within about 1 m (some coming near).
void AddObstacleField(BaxterFixture* f, std::mt19937* rng, int count, int kinds) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)).normalized();
    const std::string name = "o" + std::to_string(i);
    if (i % kinds == 0) {
      f->world.AddObstacle(collision::SphereObstacle(
          name, 0.05, collision::MakeStaticMotion((0.4 + 2.0 * (u(*rng) + 1)) * dir)));
    } else if (i % kinds == 1) {
      f->world.AddObstacle(
          collision::SphereObstacle(name, 0.05,
                                    collision::MakeConstantVelocityMotion(
                                        3.0 * dir + Eigen::Vector3d(0.6, 0.3, 0), -1.0 * dir)));
    } else {
      f->world.AddObstacle(collision::SphereObstacle(
          name, 0.03,
          collision::MakeLinearOscillation((1.0 + u(*rng)) * dir,
                                           Eigen::Vector3d(u(*rng), u(*rng), u(*rng)), 0.3, 0.2)));
    }
  }
}

// NearestObstacles against the exact distance of every obstacle and the selection of the k
// nearest (ties by index): the same obstacles, distances and witness points bit for bit, and the
// same minimum, over a moving arm among 300 obstacles (static, slow and fast ones, some coming
// near); and it is lazy: far fewer epochs than calls.
TEST(CollisionWorldTest, NearestObstaclesAreTheExactNearest) {
  BaxterFixture f(0.15);
  std::mt19937 rng(9);
  AddObstacleField(&f, &rng, 300, 3);
  constexpr int k = 16;
  const int n = f.world.num_obstacles();
  std::vector<double> all(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> all_link(all.size()), all_obstacle(all.size());
  std::array<int, k> index{};
  std::array<double, k> distance{};
  std::array<Eigen::Vector3d, k> p_link, p_obstacle;
  const Eigen::VectorXd q0 = f.RandomQ(&rng);
  constexpr int kCalls = 600;
  for (int call = 0; call < kCalls; ++call) {
    const double t = 0.01 * call;
    f.SetQ(q0 + 0.4 * std::sin(0.7 * t) * Eigen::VectorXd::Ones(7));
    f.world.SetObstaclesTime(t);
    double min_distance = 0.0;
    ASSERT_EQ(f.world.NearestObstacles(k, index.data(), distance.data(), p_link.data(),
                                       p_obstacle.data(), &min_distance),
              k);
    f.world.ObstacleDistances(all.data(), all_link.data(), all_obstacle.data());
    std::vector<int> order(static_cast<std::size_t>(n), 0);
    ASSERT_EQ(order.size(), all.size());
    for (int o = 0; o < n; ++o) order[static_cast<std::size_t>(o)] = o;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double da = all[static_cast<std::size_t>(a)], db = all[static_cast<std::size_t>(b)];
      return da < db || (da == db && a < b);
    });
    EXPECT_EQ(min_distance, all[static_cast<std::size_t>(order.front())]) << call;
    std::vector<int> expected(order.begin(), order.begin() + k);
    std::sort(expected.begin(), expected.end());
    for (int j = 0; j < k; ++j) {
      const std::size_t o = static_cast<std::size_t>(expected[static_cast<std::size_t>(j)]);
      ASSERT_EQ(index[static_cast<std::size_t>(j)], expected[static_cast<std::size_t>(j)]) << call;
      EXPECT_EQ(distance[static_cast<std::size_t>(j)], all[o]);
      EXPECT_EQ(p_link[static_cast<std::size_t>(j)], all_link[o]);
      EXPECT_EQ(p_obstacle[static_cast<std::size_t>(j)], all_obstacle[o]);
    }
  }
  EXPECT_LT(f.world.selection_epochs(), kCalls / 4);
  std::printf("NearestObstacles: %d epochs in %d calls\n", f.world.selection_epochs(), kCalls);
}

// NearestObstacles with a range (the Simulator's records beyond 16 obstacles) against the exact
// distance of every obstacle: every obstacle among the k nearest and within the range is returned
// with its exact distance and witness points bit for bit, so is the nearest of all (the same
// minimum), and every other returned one carries a lower bound of its distance that is ≥ the
// range and above the minimum; the +inf range is the call without one, bit for bit.
TEST(CollisionWorldTest, NearestObstaclesWithinARangeAreExactAndTheOthersBounded) {
  BaxterFixture f(0.15);
  std::mt19937 rng(11);
  AddObstacleField(&f, &rng, 300, 2);
  constexpr int k = 16;
  constexpr double kRange = 0.2;
  const int n = f.world.num_obstacles();
  std::vector<double> all(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> all_link(all.size()), all_obstacle(all.size());
  std::array<int, k> index{}, index_inf{}, index_old{};
  std::array<double, k> distance{}, distance_inf{}, distance_old{};
  std::array<Eigen::Vector3d, k> p_link, p_obstacle, p_link_inf, p_obstacle_inf, p_link_old,
      p_obstacle_old;
  std::array<char, k> exact{}, exact_inf{};
  const Eigen::VectorXd q0 = f.RandomQ(&rng);
  int calls_with_bounds = 0, calls_with_exact_in_range = 0;
  for (int call = 0; call < 400; ++call) {
    const double t = 0.01 * call;
    f.SetQ(q0 + 0.4 * std::sin(0.7 * t) * Eigen::VectorXd::Ones(7));
    f.world.SetObstaclesTime(t);
    double min_distance = 0.0, min_inf = 0.0, min_old = 0.0;
    ASSERT_EQ(f.world.NearestObstacles(k, kRange, index.data(), distance.data(), p_link.data(),
                                       p_obstacle.data(), exact.data(), &min_distance),
              k);
    ASSERT_EQ(f.world.NearestObstacles(k, std::numeric_limits<double>::infinity(), index_inf.data(),
                                       distance_inf.data(), p_link_inf.data(),
                                       p_obstacle_inf.data(), exact_inf.data(), &min_inf),
              k);
    ASSERT_EQ(f.world.NearestObstacles(k, index_old.data(), distance_old.data(), p_link_old.data(),
                                       p_obstacle_old.data(), &min_old),
              k);
    f.world.ObstacleDistances(all.data(), all_link.data(), all_obstacle.data());
    std::vector<int> order(static_cast<std::size_t>(n), 0);
    ASSERT_EQ(order.size(), all.size());
    for (int o = 0; o < n; ++o) order[static_cast<std::size_t>(o)] = o;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double da = all[static_cast<std::size_t>(a)], db = all[static_cast<std::size_t>(b)];
      return da < db || (da == db && a < b);
    });
    const double truth = all[static_cast<std::size_t>(order.front())];
    EXPECT_EQ(min_distance, truth) << call;
    EXPECT_EQ(min_inf, truth) << call;
    EXPECT_EQ(min_old, truth) << call;
    for (int j = 0; j < k; ++j) {
      const std::size_t u_j = static_cast<std::size_t>(j);
      EXPECT_EQ(index_inf[u_j], index_old[u_j]);
      EXPECT_EQ(distance_inf[u_j], distance_old[u_j]);
      EXPECT_EQ(p_link_inf[u_j], p_link_old[u_j]);
      EXPECT_EQ(p_obstacle_inf[u_j], p_obstacle_old[u_j]);
      EXPECT_EQ(exact_inf[u_j], 1);
      if (j > 0) {
        EXPECT_LT(index[u_j - 1], index[u_j]) << "index order, call " << call;
      }
      const std::size_t o = static_cast<std::size_t>(index[u_j]);
      if (exact[u_j]) {
        EXPECT_EQ(distance[u_j], all[o]) << call;
        EXPECT_EQ(p_link[u_j], all_link[o]);
        EXPECT_EQ(p_obstacle[u_j], all_obstacle[o]);
      } else {
        EXPECT_GE(distance[u_j], kRange) << call;
        EXPECT_LE(distance[u_j], all[o]) << call;
        EXPECT_GT(distance[u_j], min_distance) << call;
      }
    }
    // Each of the k nearest within the range is there, exact.
    bool exact_in_range = false;
    for (int r = 0; r < k; ++r) {
      const int o = order[static_cast<std::size_t>(r)];
      if (!(all[static_cast<std::size_t>(o)] < kRange)) break;
      exact_in_range = true;
      const auto it = std::find(index.begin(), index.end(), o);
      ASSERT_NE(it, index.end()) << "obstacle " << o << " call " << call;
      EXPECT_EQ(exact[static_cast<std::size_t>(it - index.begin())], 1) << call;
    }
    calls_with_exact_in_range += exact_in_range;
    calls_with_bounds += std::count(exact.begin(), exact.end(), 0) > 0;
  }
  // Both kinds of slot occur.
  EXPECT_GT(calls_with_bounds, 100);
  EXPECT_GT(calls_with_exact_in_range, 50);
  std::printf("ranged NearestObstacles: %d calls with bounds, %d with exact ones within range\n",
              calls_with_bounds, calls_with_exact_in_range);
}

// A law that counts its evaluations (wrapping another one).
class CountingMotion final : public collision::MotionLaw {
 public:
  CountingMotion(std::unique_ptr<collision::MotionLaw> inner, int* count)
      : inner_(std::move(inner)), count_(count) {}
  collision::MotionState Evaluate(double t) const override {
    ++*count_;
    return inner_->Evaluate(t);
  }
  collision::MotionBound BoundOver(double t0, double t1) const override {
    return inner_->BoundOver(t0, t1);
  }
  bool IsStatic() const override { return inner_->IsStatic(); }
  std::unique_ptr<collision::MotionLaw> Clone() const override {
    return std::make_unique<CountingMotion>(inner_->Clone(), count_);
  }
  collision::MotionSpec Describe() const override { return inner_->Describe(); }
  void Validate(const std::string& name) const override { inner_->Validate(name); }

 private:
  std::unique_ptr<collision::MotionLaw> inner_;
  int* count_;
};

// SetObstaclesTime leaves far obstacles untouched: a static far one is never evaluated again, a
// moving far one only once the time it may come near has come; the proximity pairs are those
// of every obstacle (ComputeAllPairs), and going back in time (a run started again) or a new law
// give the same pairs as the first pass.
TEST(CollisionWorldTest, FarObstaclesAreUntouchedUntilTheyMayComeNear) {
  BaxterFixture f(0.15);
  std::array<int, 3> counts{};  // static far, moving far (comes near), near static
  f.world.AddObstacle(collision::SphereObstacle(
      "static far", 0.05,
      std::make_unique<CountingMotion>(collision::MakeStaticMotion(Eigen::Vector3d(4.0, 0.0, 0.0)),
                                       &counts[0])));
  const Eigen::Vector3d start(0.6 + 4.0, 0.3, 0.0);
  f.world.AddObstacle(collision::SphereObstacle(
      "incoming", 0.05,
      std::make_unique<CountingMotion>(
          collision::MakeConstantVelocityMotion(start, Eigen::Vector3d(-2.0, 0.0, 0.0)),
          &counts[1])));
  f.world.AddObstacle(collision::SphereObstacle(
      "near", 0.05,
      std::make_unique<CountingMotion>(collision::MakeStaticMotion(Eigen::Vector3d(0.6, 0.3, 0.2)),
                                       &counts[2])));
  const Eigen::VectorXd q0 = Neutral();
  std::vector<collision::ProximityPair> culled, all;
  std::vector<std::vector<int>> first_pass;
  auto pass = [&](bool record) {
    for (int k = 0; k < 300; ++k) {
      const double t = 0.01 * k;
      f.SetQ(q0 + std::sin(t) * 0.2 * Eigen::VectorXd::Ones(7));
      f.world.SetObstaclesTime(t);
      f.world.ComputeProximity(&culled);
      std::vector<int> ids;
      for (const collision::ProximityPair& p : culled) ids.push_back(p.id);
      if (record) {
        const std::array<int, 3> before = counts;
        f.world.ComputeAllPairs(0.15, &all);  // Brings every obstacle to t.
        ASSERT_EQ(culled.size(), all.size()) << "tick " << k;
        for (std::size_t i = 0; i < all.size(); ++i) {
          EXPECT_EQ(culled[i].id, all[i].id);
          EXPECT_EQ(culled[i].distance, all[i].distance);
        }
        counts = before;  // The check's own evaluations do not count.
        first_pass.push_back(ids);
      } else {
        EXPECT_EQ(ids, first_pass[static_cast<std::size_t>(k)]) << "tick " << k;
      }
    }
  };
  const std::array<int, 3> at_start = counts;
  pass(true);
  // The static far one: never evaluated by SetObstaclesTime; the moving one: only after it may
  // be within d_i (its gap to the reach sphere over its speed, about 1.5 s of the 3 s), the near
  // one at every tick.
  EXPECT_EQ(counts[0], at_start[0]);
  EXPECT_GT(counts[1], at_start[1]);
  EXPECT_LT(counts[1] - at_start[1], 200);
  EXPECT_GE(counts[2] - at_start[2], 300);
  bool incoming_near = false;
  for (const std::vector<int>& ids : first_pass) {
    for (int id : ids) incoming_near |= id / collision::ProximityPair::kIdStride == 1;
  }
  EXPECT_TRUE(incoming_near);  // It does come near.
  pass(false);                 // Back to t = 0: the same pairs.
  f.world.SetObstacleMotion(
      1, std::make_unique<CountingMotion>(
             collision::MakeConstantVelocityMotion(start, Eigen::Vector3d(-2.0, 0.0, 0.0)),
             &counts[1]));
  pass(false);  // A fresh law: the same pairs again.
}

TEST(CollisionWorldTest, RowsCarryPointJacobianAndObstacleVelocity) {
  BaxterFixture f(0.5);
  f.SetQ(Neutral());
  const Eigen::Vector3d p_BEo = f.data.X_BJ[3].translation();
  f.world.AddObstacle(collision::SphereObstacle(
      "mover", 0.05,
      collision::MakeConstantVelocityMotion(p_BEo + Eigen::Vector3d(0.0, 0.0, 0.3),
                                            Eigen::Vector3d(0.1, -0.2, 0.05))));
  f.world.SetObstaclesTime(0.5);
  std::vector<collision::ProximityPair> pairs;
  std::vector<ik::CollisionRow> rows;
  f.world.ComputeProximity(&pairs);
  f.world.MakeCollisionRows(f.data, pairs, &rows);
  ASSERT_FALSE(pairs.empty());
  ASSERT_EQ(rows.size(), pairs.size());
  ik::Jacobian J;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    f.chain.PointJacobian(f.data, pairs[i].frame, pairs[i].p_BP1, &J);
    EXPECT_EQ(rows[i].J_p1, J.topRows<3>());
    EXPECT_EQ(rows[i].distance, pairs[i].distance);
    EXPECT_EQ(rows[i].normal, pairs[i].n_B);
    EXPECT_EQ(rows[i].id, pairs[i].id);
    EXPECT_TRUE(rows[i].obstacle_velocity.isApprox(Eigen::Vector3d(0.1, -0.2, 0.05), 1e-15));
    EXPECT_EQ(pairs[i].other_name, "mover");
    EXPECT_EQ(pairs[i].link_name, f.world.arm_link_name(pairs[i].link));
    EXPECT_EQ(pairs[i].frame, f.world.arm_link_frame(pairs[i].link));
  }
}

// d(q + Δq) − d(q − Δq) ≈ 2 nᵀ J(q, p1) Δq for a static sphere near a random link.
TEST(CollisionWorldTest, DistanceDerivativeMatchesRowByFiniteDifferences) {
  BaxterFixture f(10.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d p_BSo = Eigen::Vector3d::Zero();
  f.world.AddObstacle(
      collision::SphereObstacle("ball", 0.05, std::make_unique<PointerMotion>(&p_BSo)));
  std::vector<collision::ProximityPair> pairs;
  std::vector<ik::CollisionRow> rows;
  auto distance_of = [&](int link) {
    f.world.ComputeAllPairs(std::numeric_limits<double>::infinity(), &pairs);
    for (const auto& p : pairs) {
      if (p.link == link) return p.distance;
    }
    return std::numeric_limits<double>::quiet_NaN();
  };
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 250; ++trial) {
    const Eigen::VectorXd q = f.RandomQ(&rng);
    const int link = static_cast<int>((u(rng) + 1.0) * 3.5) % 7;
    f.SetQ(q);
    const Eigen::Vector3d p_BLo = f.data.X_BJ[link].translation();
    p_BSo = p_BLo + (0.25 + 0.1 * u(rng)) * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    f.world.SetObstaclesTime(0.0);
    f.world.ComputeAllPairs(std::numeric_limits<double>::infinity(), &pairs);
    f.world.MakeCollisionRows(f.data, pairs, &rows);
    const ik::CollisionRow* row = nullptr;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      if (pairs[i].link == link) row = &rows[i];
    }
    ASSERT_NE(row, nullptr);
    Eigen::VectorXd dq(7);
    for (int i = 0; i < 7; ++i) dq(i) = 1e-6 * u(rng);
    const double predicted = row->normal.dot(row->J_p1 * dq);
    f.SetQ(q + dq);
    const double d_plus = distance_of(link);
    f.SetQ(q - dq);
    const double d_minus = distance_of(link);
    const double measured = 0.5 * (d_plus - d_minus);
    if (std::abs(predicted) < 1e-9) continue;  // Δq nearly orthogonal to the gradient.
    const double relative = std::abs(measured - predicted) / std::abs(predicted);
    worst = std::max(worst, relative);
    EXPECT_LT(relative, 1e-5) << "trial " << trial << " link " << link;
    ++checked;
  }
  EXPECT_GE(checked, 200);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(CollisionWorldTest, PenetrationKeepsNormalFromObstacleToLink) {
  BaxterFixture f(0.3);
  f.SetQ(Neutral());
  // Sphere centre 0.03 m from the upper-elbow capsule axis (radius 0.12) at its middle.
  const Eigen::Isometry3d X_BG =
      f.data.X_BJ[2] * Eigen::Translation3d(0.02, 0, 0.1675);  // Capsule frame of the link.
  const Eigen::Vector3d side = X_BG.linear().col(0);
  Eigen::Vector3d p_BSo = X_BG.translation() + 0.03 * side;
  f.world.AddObstacle(
      collision::SphereObstacle("inside", 0.05, std::make_unique<PointerMotion>(&p_BSo)));
  std::vector<collision::ProximityPair> pairs;
  f.world.ComputeProximity(&pairs);
  const collision::ProximityPair* hit = nullptr;
  for (const auto& p : pairs) {
    if (p.link_name == "left_upper_elbow") hit = &p;
  }
  ASSERT_NE(hit, nullptr);
  EXPECT_NEAR(hit->distance, 0.03 - 0.12 - 0.05, 1e-12);  // |d| = penetration depth 0.14.
  EXPECT_LT((hit->n_B + side).norm(), 1e-12);             // From the obstacle towards the axis.
  // P1 is the link's surface point deepest inside the obstacle, P2 the obstacle's deepest one.
  EXPECT_LT((hit->p_BP1 - (X_BG.translation() + 0.12 * side)).norm(), 1e-12);
  EXPECT_LT((hit->p_BP2 - (p_BSo - 0.05 * side)).norm(), 1e-12);
  EXPECT_LT(f.world.MinimumDistance(), -0.13);
}

TEST(CollisionWorldTest, SelfCollisionPairsExcludeAdjacentBodies) {
  BaxterFixture f(0.3, /*self_collision=*/true);
  std::mt19937 rng(5);
  std::vector<collision::ProximityPair> culled, all;
  int self_rows = 0;
  for (int trial = 0; trial < 200; ++trial) {
    f.SetQ(f.RandomQ(&rng));
    f.world.ComputeProximity(&culled);
    f.world.ComputeAllPairs(0.3, &all);
    ASSERT_EQ(culled.size(), all.size());
    for (std::size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(culled[i].distance, all[i].distance);
      EXPECT_EQ(culled[i].kind, collision::ProximityPair::kSelf);
      EXPECT_EQ(culled[i].v_BP2, Eigen::Vector3d::Zero());
      // The first two arm links are at most two joints from the torso: never checked.
      EXPECT_FALSE((all[i].link_name == "left_upper_shoulder" ||
                    all[i].link_name == "left_lower_shoulder") &&
                   (all[i].other_name == "torso" || all[i].other_name == "pedestal"));
    }
    self_rows += static_cast<int>(all.size());
  }
  EXPECT_GT(self_rows, 0);
  // Neutral: the arm is clear of its own body.
  f.SetQ(Neutral());
  collision::ProximityPair closest;
  EXPECT_GT(f.world.MinimumDistance(&closest), 0.0)
      << closest.link_name << " vs " << closest.other_name;
}

// SelfDistance() measures the self pairs whether or not they give rows: a world without
// self-collision agrees with the minimum over a self-collision world's pairs (no obstacles).
// SelfDistance() skips the narrowphase of pairs whose bounding boxes are farther apart than the
// best distance so far: its minimum and its pair must still be the exact ones, on 1,000 random
// configurations (some in self-contact: negative distances).
TEST(CollisionWorldTest, SelfDistanceIsMeasuredWithoutSelfCollisionRows) {
  BaxterFixture with(0.3, /*self_collision=*/true), without(0.3, /*self_collision=*/false);
  std::mt19937 rng(11);
  std::vector<collision::ProximityPair> all;
  int in_contact = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = with.RandomQ(&rng);
    with.SetQ(q);
    without.SetQ(q);
    with.world.ComputeAllPairs(std::numeric_limits<double>::infinity(), &all);
    double best = std::numeric_limits<double>::infinity();
    for (const collision::ProximityPair& p : all) best = std::min(best, p.distance);
    collision::ProximityPair closest;
    EXPECT_EQ(without.world.SelfDistance(&closest), best);
    EXPECT_EQ(with.world.SelfDistance(), best);
    EXPECT_EQ(closest.kind, collision::ProximityPair::kSelf);
    EXPECT_EQ(closest.distance, best);
    const bool pair_found =
        std::any_of(all.begin(), all.end(), [&](const collision::ProximityPair& p) {
          return p.distance == best && p.link_name == closest.link_name &&
                 p.other_name == closest.other_name;
        });
    EXPECT_TRUE(pair_found) << closest.link_name << " vs " << closest.other_name;
    EXPECT_EQ(without.world.MinimumDistance(), std::numeric_limits<double>::infinity());
    in_contact += best < 0.0;
  }
  EXPECT_GT(in_contact, 0);  // the campaign reaches self-contact, where no box gap can prune
}

TEST(CollisionWorldTest, BadOptionsNameTheField) {
  const RobotModel model = LoadRobotModel(testing::BaxterUrdfPath());
  const ik::KinematicChain chain(ExtractChain(model, "base", "left_hand"));
  auto expect_error = [&](const collision::CollisionWorldOptions& options,
                          const std::string& field) {
    try {
      collision::CollisionWorld world(model, chain, options);
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  collision::CollisionWorldOptions options;
  options.influence_distance = 0.0;
  expect_error(options, "influence_distance");
  options.influence_distance = std::nan("");
  expect_error(options, "influence_distance");
  options = {};
  options.fixed_joint_positions["right_q9"] = 0.0;
  expect_error(options, "right_q9");
  options = {};
  options.fixed_joint_positions["right_s0"] = INFINITY;
  expect_error(options, "right_s0");
  options = {};
  options.excluded_self_pairs.emplace_back("left_wrist", "nowhere");
  expect_error(options, "nowhere");

  collision::CollisionWorld world(model, chain);
  world.AddObstacle(
      collision::SphereObstacle("a", 0.1, collision::MakeStaticMotion(Eigen::Vector3d(1, 0, 0))));
  EXPECT_THROW(world.AddObstacle(collision::SphereObstacle(
                   "a", 0.1, collision::MakeStaticMotion(Eigen::Vector3d(1, 0, 0)))),
               InputError);
  EXPECT_THROW(world.SetObstaclesTime(std::nan("")), InputError);
}

}  // namespace
}  // namespace reflex::world::collision
