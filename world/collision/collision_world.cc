#include "world/collision/collision_world.h"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>
#include <utility>

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include "ik/errors.h"

namespace reflex::world::collision {
namespace {

static_assert(sizeof(btScalar) == sizeof(double),
              "Reflex needs Bullet's double-precision build (BT_USE_DOUBLE_PRECISION)");

// Broadphase filter groups: the arm meets (optionally) the bodies; nothing else pairs (the
// obstacles are not in Bullet's broadphase: the world culls them itself).
constexpr int kArmGroup = 1 << 6;
constexpr int kBodyGroup = 1 << 8;

// What a btCollisionObject's user index 2 says it is; user index 1 is its index in that list.
enum ObjectKind { kArmObject = 1, kObstacleObject = 2, kBodyObject = 3 };

// Threshold used for "no distance cut" (GJK squares it; 1e10 m is far beyond any scene).
constexpr double kNoCut = 1e10;

btVector3 ToBullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform ToBullet(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  return btTransform(
      btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
      ToBullet(X.translation()));
}

[[noreturn]] void FailInput(const std::string& message) { throw InputError(message); }

// A Bullet shape for a primitive, exact: spheres and capsules carry their radius as margin around
// a point or segment core; boxes and cylinders get margin 0 so they are neither rounded nor shrunk.
std::unique_ptr<btConvexShape> MakeShape(const Primitive& primitive, const std::string& link) {
  const Eigen::Vector3d& s = primitive.size;
  auto check = [&](double value, const char* field) {
    if (!std::isfinite(value) || value <= 0.0) {
      std::ostringstream message;
      message << "collision world: link '" << link << "' primitive '" << primitive.name
              << "': " << field << " must be finite and > 0 (got " << value << ")";
      FailInput(message.str());
    }
  };
  switch (primitive.type) {
    case Primitive::kSphere:
      check(s(0), "radius");
      return std::make_unique<btSphereShape>(s(0));
    case Primitive::kCapsule: {
      check(s(0), "radius");
      if (!std::isfinite(s(1)) || s(1) < 0.0) check(s(1), "length");
      return std::make_unique<btCapsuleShapeZ>(s(0), s(1));
    }
    case Primitive::kBox: {
      check(s(0), "size x");
      check(s(1), "size y");
      check(s(2), "size z");
      auto box = std::make_unique<btBoxShape>(ToBullet(0.5 * s));
      box->setMargin(0.0);
      return box;
    }
    case Primitive::kCylinder: {
      check(s(0), "radius");
      check(s(1), "length");
      auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(s(0), s(0), 0.5 * s(1)));
      cylinder->setMargin(0.0);
      return cylinder;
    }
  }
  FailInput("collision world: unknown primitive type");
}

// The signed distance between two convex objects by GJK (EPA when the cores overlap).
// A is the arm link, B the obstacle or body. Returns false when B is farther than max_distance.
struct NarrowphaseResult {
  double distance = 0.0;
  btVector3 p1{0, 0, 0}, p2{0, 0, 0}, n{0, 0, 1};  // on A, on B, unit from B to A
};

bool SignedDistance(const btCollisionObject& a, const btCollisionObject& b, double max_distance,
                    NarrowphaseResult* result) {
  const auto* shape_a = static_cast<const btConvexShape*>(a.getCollisionShape());
  const auto* shape_b = static_cast<const btConvexShape*>(b.getCollisionShape());
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(shape_a, shape_b, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = a.getWorldTransform();
  input.m_transformB = b.getWorldTransform();
  const double reach = max_distance + shape_a->getMargin() + shape_b->getMargin();
  input.m_maximumDistanceSquared = reach * reach;
  btPointCollector collector;
  gjk.getClosestPoints(input, collector, nullptr);
  if (!collector.m_hasResult || collector.m_distance > max_distance) return false;
  result->distance = collector.m_distance;
  result->n = collector.m_normalOnBInWorld;
  result->p2 = collector.m_pointInWorld;
  result->p1 = result->p2 + result->n * result->distance;
  return true;
}

// A sphere that contains the shape (local frame): exact for spheres and capsules, the AABB's
// circumscribed sphere otherwise.
// The capsule containing the shape (see Geometry::core_half).
void CoreCapsule(const btConvexShape& shape, btVector3* centre, double* half, double* radius) {
  centre->setZero();
  *half = 0.0;
  if (const auto* sphere = dynamic_cast<const btSphereShape*>(&shape)) {
    *radius = sphere->getRadius();
  } else if (const auto* capsule = dynamic_cast<const btCapsuleShapeZ*>(&shape)) {
    *half = capsule->getHalfHeight();
    *radius = capsule->getRadius();
  } else if (const auto* cylinder = dynamic_cast<const btCylinderShapeZ*>(&shape)) {
    const btVector3 h = cylinder->getHalfExtentsWithMargin();
    *half = h.z();
    *radius = std::max(h.x(), h.y());
  } else {
    shape.getBoundingSphere(*centre, *radius);
  }
}

void BoundingSphere(const btConvexShape& shape, btVector3* centre, double* radius) {
  if (const auto* sphere = dynamic_cast<const btSphereShape*>(&shape)) {
    centre->setZero();
    *radius = sphere->getRadius();
  } else if (const auto* capsule = dynamic_cast<const btCapsuleShape*>(&shape)) {
    centre->setZero();
    *radius = capsule->getRadius() + capsule->getHalfHeight();
  } else {
    shape.getBoundingSphere(*centre, *radius);
  }
}

}  // namespace

struct CollisionWorld::Impl {
  struct Geometry {
    int link = -1;   // Arm link (arm geometry) or body link (body geometry).
    int frame = -1;  // Chain frame (arm geometry only).
    Eigen::Isometry3d X_FG = Eigen::Isometry3d::Identity();
    btVector3 bound_centre{0, 0, 0};  // A sphere containing the shape, in its own frame.
    double bound_radius = 0.0;
    // Arm geometry, at the last Update(): the bounding sphere's centre in B and the AABB grown
    // by d_i (the broadphase's), for the obstacle culling and the pruned distances. Body
    // geometry: its fixed bounding centre.
    Eigen::Vector3d c_B = Eigen::Vector3d::Zero();
    btVector3 aabb_lo{0, 0, 0}, aabb_hi{0, 0, 0};
    // A capsule containing the shape, for the pruning lower bounds: a core segment (a point when
    // core_half = 0) of half length core_half along local z about core_centre, and a radius.
    // Exact for spheres and capsules; for a Z cylinder, the capsule of its axis and radius;
    // otherwise the bounding sphere. core_a_B, core_b_B: its ends in B at the current pose.
    btVector3 core_centre{0, 0, 0};
    double core_half = 0.0, core_radius = 0.0;
    Eigen::Vector3d core_a_B = Eigen::Vector3d::Zero(), core_b_B = Eigen::Vector3d::Zero();
    void Place() {
      const btTransform& X = object->getWorldTransform();
      c_B = ToEigen(X * bound_centre);
      core_a_B = ToEigen(X * (core_centre - btVector3(0, 0, core_half)));
      core_b_B = ToEigen(X * (core_centre + btVector3(0, 0, core_half)));
    }
    // A lower bound of the signed distance between this shape and a ball (p, rho).
    double LowerBound(const Eigen::Vector3d& p, double rho) const {
      const Eigen::Vector3d ab = core_b_B - core_a_B;
      const double len2 = ab.squaredNorm();
      const double s = len2 > 0.0 ? std::clamp((p - core_a_B).dot(ab) / len2, 0.0, 1.0) : 0.0;
      return (p - (core_a_B + s * ab)).norm() - core_radius - rho - 1e-12;
    }
    std::unique_ptr<btConvexShape> shape;
    std::unique_ptr<btCollisionObject> object;
  };
  struct Obstacle {
    explicit Obstacle(SphereObstacle o) : obstacle(std::move(o)) {}
    SphereObstacle obstacle;
    MotionState state;
    double speed_bound = 0.0;  // MotionLaw::BoundOver over all times (+inf: none).
    int index = -1;
    std::unique_ptr<btSphereShape> shape;
    std::unique_ptr<btCollisionObject> object;
  };
  struct MovingLink {  // Any link attached to a chain frame ≥ 0, for FindLinkPose().
    int pose = -1;
    int frame = -1;
    Eigen::Isometry3d X_FL;
  };

  Impl() : dispatcher(&configuration), world(&dispatcher, &broadphase, &configuration) {}

  ~Impl() {
    // btCollisionWorld's destructor touches the objects still in it; remove them first.
    // (A constructor that threw may have left some of them unmade or not added.)
    auto remove = [&](btCollisionObject* object) {
      if (object != nullptr && object->getBroadphaseHandle() != nullptr) {
        world.removeCollisionObject(object);
      }
    };
    for (auto& g : arm) remove(g.object.get());
    for (auto& g : bodies) remove(g.object.get());
    for (auto& o : obstacles) remove(o->object.get());
  }

  void AddObject(btCollisionObject* object, ObjectKind kind, int index, int group, int mask) {
    object->setUserIndex(index);
    object->setUserIndex2(kind);
    world.addCollisionObject(object, group, mask);
    SetAabb(object, kind == kArmObject ? d_i : 0.0);
  }

  // Sets the broadphase AABB of `object` at its current transform, grown by `inflation`.
  void SetAabb(btCollisionObject* object, double inflation) {
    btVector3 lo, hi;
    object->getCollisionShape()->getAabb(object->getWorldTransform(), lo, hi);
    const btVector3 grow(inflation, inflation, inflation);
    broadphase.setAabb(object->getBroadphaseHandle(), lo - grow, hi + grow, &dispatcher);
  }

  // Puts obstacle `o` at its law's state at the obstacles time, and decides how long it stays
  // far: |c − o_0| − r − R_arm > d_i means no arm point is within d_i of it (every arm point is
  // within R_arm of o_0 in every configuration), and the centre moves at most speed_bound·Δt.
  void PlaceObstacle(Obstacle* o) const {
    const std::size_t i = static_cast<std::size_t>(o->index);
    o->state = o->obstacle.StateAt(time);
    btTransform X;
    X.setIdentity();
    X.setOrigin(ToBullet(o->state.p_BSo));
    o->object->setWorldTransform(X);
    placed[i] = serial;
    const double gap =
        (o->state.p_BSo - reach_centre).norm() - o->obstacle.radius() - reach_radius - d_i;
    if (gap > 0.0 && std::isfinite(o->speed_bound) && !stateful[i]) {
      far_from[i] = time;
      far_until[i] = o->speed_bound > 0.0 ? time + gap / o->speed_bound
                                          : std::numeric_limits<double>::infinity();
    } else {
      far_from[i] = std::numeric_limits<double>::infinity();
      far_until[i] = -std::numeric_limits<double>::infinity();
    }
  }
  bool Far(std::size_t i) const { return time >= far_from[i] && time < far_until[i]; }
  // Brings a lazily skipped obstacle to the obstacles time.
  const Obstacle& Fresh(int index) const {
    const std::size_t i = static_cast<std::size_t>(index);
    Obstacle& o = *obstacles[i];
    if (placed[i] != serial) {
      o.state = o.obstacle.StateAt(time);
      btTransform X;
      X.setIdentity();
      X.setOrigin(ToBullet(o.state.p_BSo));
      o.object->setWorldTransform(X);
      placed[i] = serial;
    }
    return o;
  }
  void FreshAll() const {
    for (std::size_t o = 0; o < obstacles.size(); ++o) Fresh(static_cast<int>(o));
  }

  // Narrowphase of arm geometry `g` against obstacle or body geometry; appends or merges a pair.
  void Evaluate(const Geometry& g, ProximityPair::Kind kind, int other, double max_distance,
                std::vector<ProximityPair>* pairs) const {
    const btCollisionObject& b =
        kind == ProximityPair::kObstacle ? *obstacles[other]->object : *bodies[other].object;
    NarrowphaseResult r;
    if (!SignedDistance(*g.object, b, max_distance, &r)) return;
    const int other_link = kind == ProximityPair::kObstacle ? other : bodies[other].link;
    ProximityPair* pair = nullptr;
    if (link_has_several_primitives[g.link] ||
        (kind == ProximityPair::kSelf && body_has_several_primitives[other_link])) {
      for (auto& p : *pairs) {
        if (p.kind == kind && p.other == other_link && p.link == g.link) {
          if (r.distance >= p.distance) return;
          pair = &p;
          break;
        }
      }
    }
    if (pair == nullptr) {
      pairs->emplace_back();
      pair = &pairs->back();
    }
    Write(g, kind, other, r, pair);
  }

  // Runs the narrowphase of one pair into *pair (whatever its distance).
  void Fill(const Geometry& g, ProximityPair::Kind kind, int other, double max_distance,
            ProximityPair* pair) const {
    const btCollisionObject& b =
        kind == ProximityPair::kObstacle ? *obstacles[other]->object : *bodies[other].object;
    NarrowphaseResult r;
    if (SignedDistance(*g.object, b, max_distance, &r)) Write(g, kind, other, r, pair);
  }

  void Write(const Geometry& g, ProximityPair::Kind kind, int other, const NarrowphaseResult& r,
             ProximityPair* pair) const {
    const int other_link = kind == ProximityPair::kObstacle ? other : bodies[other].link;
    pair->kind = kind;
    pair->distance = r.distance;
    pair->n_B = ToEigen(r.n);
    if (kind == ProximityPair::kObstacle) {
      // A sphere's witness point is its centre plus radius along the normal: rebuilding both
      // points from it keeps them as exact as d and n, where EPA (sphere centre inside a box)
      // leaves ~1e-8 m of tangential error in its witness points.
      const Obstacle& o = *obstacles[other];
      pair->p_BP2 = o.state.p_BSo + o.obstacle.radius() * pair->n_B;
      pair->p_BP1 = pair->p_BP2 + r.distance * pair->n_B;
    } else {
      pair->p_BP1 = ToEigen(r.p1);
      pair->p_BP2 = ToEigen(r.p2);
    }
    pair->link = g.link;
    pair->frame = g.frame;
    pair->other = other_link;
    pair->link_name = arm_link_names[g.link];
    if (kind == ProximityPair::kObstacle) {
      pair->v_BP2 = obstacles[other]->state.v_BSo;
      pair->other_name = obstacles[other]->obstacle.name();
      pair->id = other * ProximityPair::kIdStride + g.link;
    } else {
      pair->v_BP2.setZero();
      pair->other_name = body_link_names[other_link];
      pair->id = (ProximityPair::kSelfIdBase + other_link) * ProximityPair::kIdStride + g.link;
    }
  }

  // The smallest signed distance over the (arm geometry, object) pairs that `use(i, j)` admits,
  // for i over the arm geometries and j < num_objects (object(j), its bounding centre and
  // radius), exactly as the double loop over (i, j) in that order would find it (the first
  // pair with the smallest distance wins), but running the narrowphase only where the bounding
  // spheres' lower bound |c_i − c_j| − ρ_i − ρ_j (≤ the signed distance, penetration included:
  // separating the spheres separates the shapes) does not exceed an upper bound of the minimum
  // (the narrowphase of the pair with the smallest lower bound) by kPruneMargin. GJK converges to
  // the distance from above, so a pair skipped this way cannot be the first minimum.
  template <typename Object, typename Use>
  bool PrunedMinimum(int num_objects, Object object, Use use, double* best, int* best_i,
                     int* best_j, NarrowphaseResult* best_r) const {
    constexpr double kPruneMargin = 1e-6;
    const std::size_t needed = arm.size() * static_cast<std::size_t>(num_objects);
    if (prune_scratch.size() < needed) return false;  // Not reserved (not the case).
    double lb_min = std::numeric_limits<double>::infinity();
    int first = -1;
    for (std::size_t i = 0; i < arm.size(); ++i) {
      for (int j = 0; j < num_objects; ++j) {
        double& lb =
            prune_scratch[i * static_cast<std::size_t>(num_objects) + static_cast<std::size_t>(j)];
        if (!use(static_cast<int>(i), j)) {
          lb = std::numeric_limits<double>::quiet_NaN();
          continue;
        }
        const btCollisionObject* b;
        Eigen::Vector3d c;
        double rho;
        object(j, &b, &c, &rho);
        lb = arm[i].LowerBound(c, rho);
        if (lb < lb_min) {
          lb_min = lb;
          first = static_cast<int>(i * static_cast<std::size_t>(num_objects)) + j;
        }
      }
    }
    if (first < 0) return false;
    NarrowphaseResult r0;
    const btCollisionObject* b0;
    Eigen::Vector3d c0;
    double rho0;
    object(first % num_objects, &b0, &c0, &rho0);
    const bool ok0 = SignedDistance(*arm[static_cast<std::size_t>(first / num_objects)].object, *b0,
                                    kNoCut, &r0);
    const double ub = ok0 ? r0.distance : std::numeric_limits<double>::infinity();
    bool found = false;
    for (std::size_t i = 0; i < arm.size(); ++i) {
      for (int j = 0; j < num_objects; ++j) {
        const int k = static_cast<int>(i * static_cast<std::size_t>(num_objects)) + j;
        const double lb = prune_scratch[static_cast<std::size_t>(k)];
        if (std::isnan(lb)) continue;
        NarrowphaseResult r;
        bool ok;
        if (k == first) {
          r = r0;
          ok = ok0;
        } else {
          if (lb > ub + kPruneMargin) continue;
          const btCollisionObject* b;
          Eigen::Vector3d c;
          double rho;
          object(j, &b, &c, &rho);
          ok = SignedDistance(*arm[i].object, *b, kNoCut, &r);
        }
        if (ok && r.distance < *best) {
          *best = r.distance;
          *best_i = static_cast<int>(i);
          *best_j = j;
          *best_r = r;
          found = true;
        }
      }
    }
    return found;
  }

  // The exact distance from the arm to obstacle o (the minimum over the arm's geometries, as
  // the full loop gives it) and, if asked, its witness points.
  void ObstacleDistance(int o, double* distance, Eigen::Vector3d* p_link,
                        Eigen::Vector3d* p_obstacle) const {
    const Obstacle& obstacle = Fresh(o);
    double best = std::numeric_limits<double>::infinity();
    NarrowphaseResult r;
    int best_arm = -1, unused = -1;
    PrunedMinimum(
        1,
        [&](int, const btCollisionObject** b, Eigen::Vector3d* c, double* rho) {
          *b = obstacle.object.get();
          *c = obstacle.state.p_BSo;
          *rho = obstacle.obstacle.radius();
        },
        [](int, int) { return true; }, &best, &best_arm, &unused, &r);
    *distance = best;
    if (p_link != nullptr && p_obstacle != nullptr && best_arm >= 0) {
      ProximityPair pair;
      Write(arm[static_cast<std::size_t>(best_arm)], ProximityPair::kObstacle, o, r, &pair);
      *p_link = pair.p_BP1;
      *p_obstacle = pair.p_BP2;
    }
  }

  bool SelfPairChecked(const Geometry& a, const Geometry& b) const {
    return options.self_collision && !excluded[a.link][b.link];
  }

  static void Sort(std::vector<ProximityPair>* pairs) {
    std::sort(pairs->begin(), pairs->end(), [](const ProximityPair& x, const ProximityPair& y) {
      if (x.kind != y.kind) return x.kind < y.kind;
      if (x.other != y.other) return x.other < y.other;
      return x.link < y.link;
    });
  }

  void ReserveOutput() {
    const std::size_t n = arm_link_names.size() * (obstacles.size() + body_link_names.size());
    scratch_capacity = std::max<std::size_t>(n, 16);
    prune_scratch.resize(arm.size() * std::max<std::size_t>(bodies.size(), 1));
  }

  static double SpeedBound(const MotionLaw& law) {
    const double inf = std::numeric_limits<double>::infinity();
    const MotionBound b = law.BoundOver(-inf, inf);
    return b.continuous && std::isfinite(b.speed) ? b.speed : inf;
  }
  void UpdateMaxSpeed() const {
    max_speed = 0.0;
    for (const auto& o : obstacles) max_speed = std::max(max_speed, o->speed_bound);
    max_speed_dirty = false;
  }
  void RebuildNear() {
    near.clear();
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      if (!Far(i)) near.push_back(static_cast<int>(i));
    }
    near_dirty = false;
  }

  const ik::KinematicChain* chain = nullptr;
  mutable double max_speed = 0.0;
  mutable bool max_speed_dirty = false;
  bool near_dirty = false;
  // Every arm point is within reach_radius of reach_centre (the origin of the chain's first
  // joint, fixed in B) in every configuration (see the constructor).
  Eigen::Vector3d reach_centre = Eigen::Vector3d::Zero();
  double reach_radius = 0.0;
  std::vector<int> near;  // Obstacles not far at the last SetObstaclesTime(), in index order.
  // Per obstacle, contiguous for SetObstaclesTime's loop: the obstacle is far (farther than d_i
  // from the arm's reach sphere) for every time in [far_from, far_until); stale while its state
  // and transform are those of an earlier time, i.e. placed[i] != serial (SetObstaclesTime
  // counts serial up, so every obstacle it does not place is stale; Fresh() brings it to the
  // obstacles time); stateful: MotionLaw::IsStateful(), advanced at every SetObstaclesTime().
  mutable std::vector<double> far_from, far_until;
  mutable std::vector<unsigned long> placed;
  mutable std::vector<char> stateful;
  unsigned long serial = 0;
  // The far obstacles that may come near, by the time they may (far_until; a min-heap), so that
  // SetObstaclesTime touches only the near ones and those whose time has come: a static far
  // obstacle (far_until = +inf) is in neither list. Valid while `asleep_valid` (cleared by
  // AddObstacle and SetObstacleMotion; a time earlier than the last one rebuilds it too).
  std::vector<std::pair<double, int>> asleep;
  std::vector<int> woken, merged;  // Scratch of SetObstaclesTime.
  bool asleep_valid = false;
  static bool Later(const std::pair<double, int>& a, const std::pair<double, int>& b) {
    return a.first > b.first || (a.first == b.first && a.second > b.second);
  }
  void Sleep(std::size_t i) {
    if (!std::isfinite(far_until[i])) return;
    asleep.emplace_back(far_until[i], static_cast<int>(i));
    std::push_heap(asleep.begin(), asleep.end(), Later);
  }

  // NearestObstacles' selection (see there): the candidates, chosen at the last epoch, and what
  // bounds every other obstacle's distance since then.
  struct Selection {
    bool valid = false;
    double time = 0.0;   // The epoch.
    double theta = 0.0;  // Smallest distance lower bound at the epoch among the non-candidates.
    double speed = 0.0;  // Largest speed bound among the non-candidates.
    std::vector<int> candidates;
    std::vector<Eigen::Vector3d> c_B;  // Per arm geometry at the epoch: bounding centre,
    std::vector<Eigen::Matrix3d> R_B;  // and rotation.
    std::vector<double> lb;            // Scratch, per candidate.
    std::vector<double> epoch_lb;      // Per obstacle: its lower bound at the epoch.
    std::vector<int> order;            // Scratch.
    std::vector<double> exact;         // Per candidate: exact distance (NaN: not computed).
    std::vector<double> kbuf;          // Scratch: the exact distances so far.
    std::vector<Eigen::Vector3d> p_link, p_obstacle;
    int epochs = 0;
  };
  mutable Selection selection;
  void InvalidateSelection() {
    selection.valid = false;
    const std::size_t n = obstacles.size();
    selection.lb.reserve(n);
    selection.epoch_lb.reserve(n);
    selection.order.reserve(n);
    selection.candidates.reserve(n);
    selection.exact.reserve(n);
    selection.kbuf.resize(n);
    selection.p_link.reserve(n);
    selection.p_obstacle.reserve(n);
    selection.c_B.resize(arm.size());
    selection.R_B.resize(arm.size());
  }
  // A lower bound of obstacle o's distance to the arm at the current transforms: the arm
  // geometries' bounding spheres.
  double LowerBound(int o) const {
    const Obstacle& obstacle = Fresh(o);
    double lb = std::numeric_limits<double>::infinity();
    for (const Geometry& g : arm) {
      lb = std::min(lb, g.LowerBound(obstacle.state.p_BSo, obstacle.obstacle.radius()));
    }
    return lb;
  }
  // Every arm point has moved at most this far since the epoch: per geometry, its bounding
  // centre's displacement plus its radius times ‖ΔR‖_F (≥ the spectral norm).
  double ArmDisplacement() const {
    double d = 0.0;
    for (std::size_t i = 0; i < arm.size(); ++i) {
      const btMatrix3x3& b = arm[i].object->getWorldTransform().getBasis();
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R(r, c) = b[r][c];
      }
      d = std::max(d, (arm[i].c_B - selection.c_B[i]).norm() +
                          arm[i].bound_radius * (R - selection.R_B[i]).norm());
    }
    return d * (1.0 + 1e-12) + 1e-12;
  }
  // A new epoch: lower bounds of every obstacle, the `count` smallest become the candidates.
  void Epoch(int count) const {
    Selection& e = selection;
    const int n = static_cast<int>(obstacles.size());
    e.epoch_lb.resize(static_cast<std::size_t>(n));
    e.order.resize(static_cast<std::size_t>(n));
    for (int o = 0; o < n; ++o) {
      e.epoch_lb[static_cast<std::size_t>(o)] = LowerBound(o);
      e.order[static_cast<std::size_t>(o)] = o;
    }
    count = std::min(count, n);
    auto by_bound = [&](int a, int b) {
      const double la = e.epoch_lb[static_cast<std::size_t>(a)];
      const double lb = e.epoch_lb[static_cast<std::size_t>(b)];
      return la < lb || (la == lb && a < b);
    };
    if (count < n)
      std::nth_element(e.order.begin(), e.order.begin() + count, e.order.end(), by_bound);
    e.candidates.assign(e.order.begin(), e.order.begin() + count);
    e.theta = std::numeric_limits<double>::infinity();
    e.speed = 0.0;
    for (int i = count; i < n; ++i) {
      const int o = e.order[static_cast<std::size_t>(i)];
      e.theta = std::min(e.theta, e.epoch_lb[static_cast<std::size_t>(o)]);
      e.speed = std::max(e.speed, obstacles[static_cast<std::size_t>(o)]->speed_bound);
    }
    for (std::size_t i = 0; i < arm.size(); ++i) {
      e.c_B[i] = arm[i].c_B;
      const btMatrix3x3& b = arm[i].object->getWorldTransform().getBasis();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) e.R_B[i](r, c) = b[r][c];
      }
    }
    e.time = time;
    e.valid = true;
    ++e.epochs;
  }
  mutable std::vector<double> prune_scratch;  // PrunedMinimum's lower bounds.
  CollisionWorldOptions options;
  double d_i = 0.0;
  double time = 0.0;
  int last_candidates = 0;
  std::size_t scratch_capacity = 16;

  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher;
  btDbvtBroadphase broadphase;
  btCollisionWorld world;

  std::vector<std::string> arm_link_names;
  std::vector<int> arm_link_frames;
  std::vector<char> link_has_several_primitives;
  std::vector<std::string> body_link_names;
  std::vector<char> body_has_several_primitives;
  std::vector<std::vector<char>> excluded;  // [arm link][body link]
  std::vector<Geometry> arm;
  std::vector<Geometry> bodies;
  std::vector<std::unique_ptr<Obstacle>> obstacles;

  std::map<std::string, int> pose_index;  // Link name → index into link_poses.
  std::vector<Eigen::Isometry3d> link_poses;
  std::vector<MovingLink> moving_links;
};

namespace {

// Number of moving (non-fixed) joints on the tree path between links a and b.
int MovingJointsBetween(const RobotModel& model, int a, int b) {
  auto depth = [&](int link) {
    int d = 0;
    for (; model.links[link].parent_link_index >= 0; link = model.links[link].parent_link_index) {
      ++d;
    }
    return d;
  };
  auto step_up = [&](int* link) {
    const LinkModel& l = model.links[*link];
    const int moving = model.joints[l.parent_joint_index].type != JointModel::kFixed ? 1 : 0;
    *link = l.parent_link_index;
    return moving;
  };
  int da = depth(a), db = depth(b), count = 0;
  for (; da > db; --da) count += step_up(&a);
  for (; db > da; --db) count += step_up(&b);
  while (a != b) {
    count += step_up(&a);
    count += step_up(&b);
  }
  return count;
}

}  // namespace

CollisionWorld::CollisionWorld(const RobotModel& model, const ik::KinematicChain& chain,
                               CollisionWorldOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.chain = &chain;
  m.d_i = options.influence_distance;
  if (!std::isfinite(m.d_i) || m.d_i <= 0.0) {
    FailInput("collision world: influence_distance must be finite and > 0 (got " +
              std::to_string(m.d_i) + ")");
  }
  for (const auto& [joint, value] : options.fixed_joint_positions) {
    if (model.FindJoint(joint) < 0) {
      FailInput("collision world: fixed_joint_positions names '" + joint +
                "', which is not a joint of " + model.name);
    }
    if (!std::isfinite(value)) {
      FailInput("collision world: fixed_joint_positions['" + joint + "'] must be finite");
    }
  }
  const ik::ChainDescription& description = chain.description();
  const int base = model.FindLink(description.base_link);
  if (base < 0) {
    FailInput("collision world: chain base link '" + description.base_link + "' is not a link of " +
              model.name);
  }
  // Static poses X_BL = X_RB⁻¹ X_RL with the fixed joint positions (chain joints at 0).
  const std::vector<Eigen::Isometry3d> X_RL =
      ComputeLinkPoses(model, options.fixed_joint_positions);
  const Eigen::Isometry3d X_BR = X_RL[base].inverse();

  // Which links move with a chain frame.
  std::vector<const ik::AttachedLink*> attached(model.links.size(), nullptr);
  for (const ik::AttachedLink& a : description.attached_links) {
    const int index = model.FindLink(a.name);
    if (index < 0) {
      FailInput("collision world: attached link '" + a.name + "' is not a link of " + model.name);
    }
    if (a.frame >= 0) attached[index] = &a;
  }

  m.link_poses.reserve(model.links.size());
  std::vector<int> arm_index(model.links.size(), -1), body_index(model.links.size(), -1);
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    const LinkModel& link = model.links[i];
    const int pose = static_cast<int>(m.link_poses.size());
    m.pose_index[link.name] = pose;
    if (attached[i] != nullptr) {
      m.link_poses.push_back(Eigen::Isometry3d::Identity());
      m.moving_links.push_back({pose, attached[i]->frame, attached[i]->X_FL});
      if (link.collision.empty()) continue;
      arm_index[i] = static_cast<int>(m.arm_link_names.size());
      m.arm_link_names.push_back(link.name);
      m.arm_link_frames.push_back(attached[i]->frame);
      m.link_has_several_primitives.push_back(link.collision.size() > 1);
      for (const Primitive& p : link.collision) {
        Impl::Geometry g;
        g.link = arm_index[i];
        g.frame = attached[i]->frame;
        g.X_FG = attached[i]->X_FL * p.X_LG;
        g.shape = MakeShape(p, link.name);
        BoundingSphere(*g.shape, &g.bound_centre, &g.bound_radius);
        CoreCapsule(*g.shape, &g.core_centre, &g.core_half, &g.core_radius);
        m.arm.push_back(std::move(g));
      }
    } else {
      m.link_poses.push_back(X_BR * X_RL[i]);
      if (link.collision.empty()) continue;
      body_index[i] = static_cast<int>(m.body_link_names.size());
      m.body_link_names.push_back(link.name);
      m.body_has_several_primitives.push_back(link.collision.size() > 1);
      for (const Primitive& p : link.collision) {
        Impl::Geometry g;
        g.link = body_index[i];
        g.shape = MakeShape(p, link.name);
        BoundingSphere(*g.shape, &g.bound_centre, &g.bound_radius);
        g.object = std::make_unique<btCollisionObject>();
        g.object->setCollisionShape(g.shape.get());
        g.object->setWorldTransform(ToBullet(m.link_poses[pose] * p.X_LG));
        m.bodies.push_back(std::move(g));
      }
    }
  }

  // Self pairs: bodies a few joints apart and the caller's exclusions are never checked.
  m.excluded.assign(m.arm_link_names.size(), std::vector<char>(m.body_link_names.size(), 0));
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    if (arm_index[i] < 0) continue;
    for (std::size_t j = 0; j < model.links.size(); ++j) {
      if (body_index[j] < 0) continue;
      if (MovingJointsBetween(model, static_cast<int>(i), static_cast<int>(j)) <=
          options.self_collision_skip_joints) {
        m.excluded[arm_index[i]][body_index[j]] = 1;
      }
    }
  }
  for (const auto& [first, second] : options.excluded_self_pairs) {
    const int a = model.FindLink(first), b = model.FindLink(second);
    if (a < 0 || b < 0) {
      FailInput("collision world: excluded_self_pairs names '" + (a < 0 ? first : second) +
                "', which is not a link of " + model.name);
    }
    if (arm_index[a] >= 0 && body_index[b] >= 0) m.excluded[arm_index[a]][body_index[b]] = 1;
    if (arm_index[b] >= 0 && body_index[a] >= 0) m.excluded[arm_index[b]][body_index[a]] = 1;
  }
  m.options = std::move(options);

  // Bullet objects. The arm starts at the chain's zero configuration until the first Update().
  ik::KinematicsData data = chain.MakeData();
  chain.ForwardKinematics(Eigen::VectorXd::Zero(chain.num_joints()), &data);
  // The reach sphere: |o_{k+1} − o_k| is fixed (both points are fixed in frame k), so a point of
  // a primitive on frame f is within Σ_{k<f} |o_{k+1} − o_k| + |X_FG c_G| + ρ_G of o_0.
  m.reach_centre = data.origin_B.col(0);
  for (const Impl::Geometry& g : m.arm) {
    double r = (g.X_FG * ToEigen(g.bound_centre)).norm() + g.bound_radius;
    for (int k = 0; k < g.frame; ++k) r += (data.origin_B.col(k + 1) - data.origin_B.col(k)).norm();
    m.reach_radius = std::max(m.reach_radius, r * (1.0 + 1e-12) + 1e-12);
  }
  for (Impl::Geometry& g : m.bodies) {
    g.Place();
  }
  const int arm_mask = m.options.self_collision ? kBodyGroup : 0;
  for (std::size_t i = 0; i < m.arm.size(); ++i) {
    Impl::Geometry& g = m.arm[i];
    g.object = std::make_unique<btCollisionObject>();
    g.object->setCollisionShape(g.shape.get());
    g.object->setCollisionFlags(btCollisionObject::CF_KINEMATIC_OBJECT);
    g.object->setWorldTransform(ToBullet(data.X_BJ[g.frame] * g.X_FG));
    m.AddObject(g.object.get(), kArmObject, static_cast<int>(i), kArmGroup, arm_mask);
  }
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    m.AddObject(m.bodies[i].object.get(), kBodyObject, static_cast<int>(i), kBodyGroup,
                m.options.self_collision ? kArmGroup : 0);
  }
  m.ReserveOutput();
  Update(data);
}

CollisionWorld::~CollisionWorld() = default;

int CollisionWorld::AddObstacle(SphereObstacle obstacle) {
  Impl& m = *impl_;
  const int index = static_cast<int>(m.obstacles.size());
  for (const auto& o : m.obstacles) {
    if (o->obstacle.name() == obstacle.name()) {
      FailInput("collision world: obstacle name '" + obstacle.name() + "' is already used");
    }
  }
  auto entry = std::make_unique<Impl::Obstacle>(std::move(obstacle));
  entry->shape = std::make_unique<btSphereShape>(entry->obstacle.radius());
  entry->object = std::make_unique<btCollisionObject>();
  entry->object->setCollisionShape(entry->shape.get());
  entry->object->setCollisionFlags(btCollisionObject::CF_KINEMATIC_OBJECT);
  entry->obstacle.mutable_motion().Advance(m.time, *this);
  entry->object->setUserIndex(index);
  entry->object->setUserIndex2(kObstacleObject);
  entry->speed_bound = Impl::SpeedBound(entry->obstacle.motion());
  entry->index = index;
  m.max_speed = std::max(m.max_speed, entry->speed_bound);
  m.stateful.push_back(entry->obstacle.motion().IsStateful() ? 1 : 0);
  m.placed.push_back(m.serial);
  m.far_from.push_back(std::numeric_limits<double>::infinity());
  m.far_until.push_back(-std::numeric_limits<double>::infinity());
  m.PlaceObstacle(entry.get());
  m.obstacles.push_back(std::move(entry));
  // Obstacles are not in the Bullet broadphase: ComputeProximity culls them itself.
  m.near.reserve(m.obstacles.size());
  m.asleep.reserve(m.obstacles.size());
  m.woken.reserve(m.obstacles.size());
  m.merged.reserve(m.obstacles.size());
  m.asleep_valid = false;
  if (!m.Far(static_cast<std::size_t>(index))) m.near.push_back(index);
  m.InvalidateSelection();
  m.ReserveOutput();
  return index;
}

void CollisionWorld::SetObstacleMotion(int index, std::unique_ptr<MotionLaw> motion) {
  Impl& m = *impl_;
  if (index < 0 || index >= static_cast<int>(m.obstacles.size())) {
    FailInput("collision world: no obstacle " + std::to_string(index));
  }
  Impl::Obstacle& o = *m.obstacles[index];
  o.obstacle =
      SphereObstacle(o.obstacle.name(), o.obstacle.radius(), std::move(motion), o.obstacle.rgba());
  o.obstacle.mutable_motion().Advance(m.time, *this);
  o.speed_bound = Impl::SpeedBound(o.obstacle.motion());
  m.stateful[static_cast<std::size_t>(index)] = o.obstacle.motion().IsStateful() ? 1 : 0;
  m.max_speed_dirty = true;
  m.PlaceObstacle(&o);
  m.near_dirty = true;     // The near list is rebuilt when next needed,
  m.asleep_valid = false;  // and the far ones' queue at the next SetObstaclesTime().
  m.selection.valid = false;
}

int CollisionWorld::num_obstacles() const { return static_cast<int>(impl_->obstacles.size()); }

const SphereObstacle& CollisionWorld::obstacle(int index) const {
  return impl_->obstacles.at(index)->obstacle;
}

const MotionState& CollisionWorld::obstacle_state(int index) const {
  if (index < 0 || index >= static_cast<int>(impl_->obstacles.size())) {
    FailInput("collision world: no obstacle " + std::to_string(index));
  }
  return impl_->Fresh(index).state;
}

void CollisionWorld::Update(const ik::KinematicsData& data) {
  Impl& m = *impl_;
  for (Impl::Geometry& g : m.arm) {
    g.object->setWorldTransform(ToBullet(data.X_BJ[g.frame] * g.X_FG));
    g.object->getCollisionShape()->getAabb(g.object->getWorldTransform(), g.aabb_lo, g.aabb_hi);
    const btVector3 grow(m.d_i, m.d_i, m.d_i);
    g.aabb_lo -= grow;
    g.aabb_hi += grow;
    m.broadphase.setAabb(g.object->getBroadphaseHandle(), g.aabb_lo, g.aabb_hi, &m.dispatcher);
    g.Place();
  }
  for (const Impl::MovingLink& l : m.moving_links) {
    m.link_poses[l.pose] = data.X_BJ[l.frame] * l.X_FL;
  }
}

void CollisionWorld::SetObstaclesTime(double t) {
  Impl& m = *impl_;
  if (!std::isfinite(t)) FailInput("collision world: obstacles time must be finite");
  const bool forward = m.asleep_valid && !m.near_dirty && t >= m.time;
  m.time = t;
  ++m.serial;  // Every obstacle not placed below is stale.
  // A far obstacle (see PlaceObstacle) is left where it was until it may come near: it cannot
  // be within d_i of the arm, so no pair, row or cull needs it; Fresh() brings it to t when a
  // query does. Stateful laws are advanced every time (their path depends on it); they are
  // never far.
  const std::size_t n = m.obstacles.size();
  if (!forward) {
    // Every obstacle, as at the first time: the near ones placed, the far ones queued.
    m.near.clear();
    m.asleep.clear();
    m.near_dirty = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (m.stateful[i]) m.obstacles[i]->obstacle.mutable_motion().Advance(t, *this);
      if (m.Far(i)) {
        m.Sleep(i);
        continue;
      }
      m.PlaceObstacle(m.obstacles[i].get());
      if (m.Far(i)) {
        m.Sleep(i);
      } else {
        m.near.push_back(static_cast<int>(i));
      }
    }
    m.asleep_valid = true;
    return;
  }
  // Forward in time: an obstacle far at the last time stays far until its far_until (its
  // far_from is not later than the last time), so only the near ones and those whose time has
  // come are placed, in index order, as the loop above would.
  m.woken.clear();
  while (!m.asleep.empty() && !(t < m.asleep.front().first)) {
    std::pop_heap(m.asleep.begin(), m.asleep.end(), Impl::Later);
    m.woken.push_back(m.asleep.back().second);
    m.asleep.pop_back();
  }
  std::sort(m.woken.begin(), m.woken.end());
  m.merged.clear();
  std::merge(m.near.begin(), m.near.end(), m.woken.begin(), m.woken.end(),
             std::back_inserter(m.merged));
  m.near.clear();
  for (const int o : m.merged) {
    const std::size_t i = static_cast<std::size_t>(o);
    if (m.stateful[i]) m.obstacles[i]->obstacle.mutable_motion().Advance(t, *this);
    m.PlaceObstacle(m.obstacles[i].get());
    if (m.Far(i)) {
      m.Sleep(i);
    } else {
      m.near.push_back(o);
    }
  }
}

double CollisionWorld::obstacles_time() const { return impl_->time; }

void CollisionWorld::ComputeProximity(std::vector<ProximityPair>* pairs) {
  Impl& m = *impl_;
  pairs->clear();
  if (pairs->capacity() < m.scratch_capacity) pairs->reserve(m.scratch_capacity);
  m.broadphase.calculateOverlappingPairs(&m.dispatcher);
  const btBroadphasePairArray& candidates =
      m.broadphase.getOverlappingPairCache()->getOverlappingPairArray();
  m.last_candidates = 0;
  for (int i = 0; i < candidates.size(); ++i) {
    const btBroadphaseProxy* p0 = candidates[i].m_pProxy0;
    const btBroadphaseProxy* p1 = candidates[i].m_pProxy1;
    // The Dbvt removes pairs that stopped overlapping only a few per call; skip them here.
    if (!TestAabbAgainstAabb2(p0->m_aabbMin, p0->m_aabbMax, p1->m_aabbMin, p1->m_aabbMax)) {
      continue;
    }
    const auto* a = static_cast<const btCollisionObject*>(p0->m_clientObject);
    const auto* b = static_cast<const btCollisionObject*>(p1->m_clientObject);
    if (a->getUserIndex2() != kArmObject) std::swap(a, b);
    if (a->getUserIndex2() != kArmObject) continue;
    const Impl::Geometry& g = m.arm[a->getUserIndex()];
    ++m.last_candidates;
    if (b->getUserIndex2() == kBodyObject) {
      const Impl::Geometry& body = m.bodies[b->getUserIndex()];
      if (m.SelfPairChecked(g, body)) {
        m.Evaluate(g, ProximityPair::kSelf, b->getUserIndex(), m.d_i, pairs);
      }
    }
  }
  // Obstacles: the same AABB cull as the broadphase's (the arm's AABBs grown by d_i against the
  // sphere's exact AABB), over the obstacles that are not far (the far ones are farther than d_i
  // from any arm point, see SetObstaclesTime).
  if (m.near_dirty) m.RebuildNear();
  for (const int o : m.near) {
    const Impl::Obstacle& obstacle = *m.obstacles[static_cast<std::size_t>(o)];
    const btVector3 c = ToBullet(obstacle.state.p_BSo);
    const double r = obstacle.obstacle.radius();
    const btVector3 lo = c - btVector3(r, r, r), hi = c + btVector3(r, r, r);
    for (const Impl::Geometry& g : m.arm) {
      if (!TestAabbAgainstAabb2(g.aabb_lo, g.aabb_hi, lo, hi)) continue;
      ++m.last_candidates;
      m.Evaluate(g, ProximityPair::kObstacle, o, m.d_i, pairs);
    }
  }
  // Keep only pairs strictly inside d_i (the narrowphase cut is inclusive).
  pairs->erase(std::remove_if(pairs->begin(), pairs->end(),
                              [&](const ProximityPair& p) { return !(p.distance < m.d_i); }),
               pairs->end());
  Impl::Sort(pairs);
}

void CollisionWorld::ComputeAllPairs(double max_distance, std::vector<ProximityPair>* pairs) const {
  const Impl& m = *impl_;
  pairs->clear();
  if (pairs->capacity() < m.scratch_capacity) pairs->reserve(m.scratch_capacity);
  const double cut = std::isfinite(max_distance) ? max_distance : kNoCut;
  m.FreshAll();
  for (const Impl::Geometry& g : m.arm) {
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      m.Evaluate(g, ProximityPair::kObstacle, static_cast<int>(o), cut, pairs);
    }
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      if (m.SelfPairChecked(g, m.bodies[b])) {
        m.Evaluate(g, ProximityPair::kSelf, static_cast<int>(b), cut, pairs);
      }
    }
  }
  pairs->erase(std::remove_if(pairs->begin(), pairs->end(),
                              [&](const ProximityPair& p) { return !(p.distance < cut); }),
               pairs->end());
  Impl::Sort(pairs);
}

double CollisionWorld::MinimumDistance(ProximityPair* closest) const {
  const Impl& m = *impl_;
  double best = std::numeric_limits<double>::infinity();
  NarrowphaseResult r;
  const Impl::Geometry* best_arm = nullptr;
  int best_other = -1;
  ProximityPair::Kind best_kind = ProximityPair::kObstacle;
  m.FreshAll();
  for (const Impl::Geometry& g : m.arm) {
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      if (SignedDistance(*g.object, *m.obstacles[o]->object, kNoCut, &r) && r.distance < best) {
        best = r.distance;
        best_arm = &g;
        best_other = static_cast<int>(o);
        best_kind = ProximityPair::kObstacle;
      }
    }
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      if (!m.SelfPairChecked(g, m.bodies[b])) continue;
      if (SignedDistance(*g.object, *m.bodies[b].object, kNoCut, &r) && r.distance < best) {
        best = r.distance;
        best_arm = &g;
        best_other = static_cast<int>(b);
        best_kind = ProximityPair::kSelf;
      }
    }
  }
  if (closest != nullptr && best_arm != nullptr) {
    // Re-run the winning pair into the caller's pair (a one-element view of it, no allocation).
    m.Fill(*best_arm, best_kind, best_other, kNoCut, closest);
  }
  return best;
}

int CollisionWorld::NearestObstacles(int k, int* index, double* distance, Eigen::Vector3d* p_link,
                                     Eigen::Vector3d* p_obstacle, double* min_distance) const {
  return NearestObstacles(k, std::numeric_limits<double>::infinity(), index, distance, p_link,
                          p_obstacle, nullptr, min_distance);
}

int CollisionWorld::NearestObstacles(int k, double range, int* index, double* distance,
                                     Eigen::Vector3d* p_link, Eigen::Vector3d* p_obstacle,
                                     char* exact, double* min_distance) const {
  const Impl& m = *impl_;
  // With a finite range, an obstacle whose lower bound reaches the range is not measured unless
  // it may be the nearest of all (x ≥ range is never true for a finite x when range is +inf).
  const bool ranged = std::isfinite(range);
  auto beyond = [&](double x) { return ranged && x >= range; };
  const int n = static_cast<int>(m.obstacles.size());
  *min_distance = std::numeric_limits<double>::infinity();
  if (n == 0 || k <= 0) return 0;
  if (n <= k) {
    for (int o = 0; o < n; ++o) {
      index[o] = o;
      m.ObstacleDistance(o, &distance[o], &p_link[o], &p_obstacle[o]);
      if (exact != nullptr) exact[o] = 1;
      *min_distance = std::min(*min_distance, distance[o]);
    }
    return n;
  }
  Impl::Selection& e = m.selection;
  const int count = 2 * k;  // Candidates per epoch.
  for (int attempt = 0;; ++attempt) {
    if (!e.valid || m.time < e.time) m.Epoch(count);
    const std::size_t c = e.candidates.size();
    // The candidates' current lower bounds, then exact distances in increasing bound order
    // until k are exact and the next bound exceeds the k-th exact distance.
    e.lb.resize(c);
    e.order.resize(c);
    e.exact.assign(c, std::numeric_limits<double>::quiet_NaN());
    e.p_link.resize(c);
    e.p_obstacle.resize(c);
    // Bounds from the epoch: lb_epoch − δ − v_o (t − t_epoch) (no narrowphase, no geometry).
    const double delta = m.ArmDisplacement();
    for (std::size_t i = 0; i < c; ++i) {
      const std::size_t o = static_cast<std::size_t>(e.candidates[i]);
      e.lb[i] = e.epoch_lb[o] - delta - m.obstacles[o]->speed_bound * (m.time - e.time);
      e.order[i] = static_cast<int>(i);
    }
    std::sort(e.order.begin(), e.order.end(), [&](int a, int b) {
      return e.lb[static_cast<std::size_t>(a)] < e.lb[static_cast<std::size_t>(b)];
    });
    // The k-th smallest exact distance so far (+inf until there are k).
    // With a range, a candidate is measured only if it may be the nearest of all (its bound
    // not above the smallest exact distance so far) or one of the k nearest within the range.
    int num_exact = 0;
    double kth = std::numeric_limits<double>::infinity();
    double best = std::numeric_limits<double>::infinity();
    auto needless = [&](double bound) {
      return bound > best && (beyond(bound) || (num_exact >= k && bound > kth));
    };
    for (std::size_t next = 0; next < c; ++next) {
      const std::size_t i = static_cast<std::size_t>(e.order[next]);
      if (needless(e.lb[i])) break;
      if (ranged) {
        // The epoch's bound less the motion since may be loose: the bound at the current
        // transforms (a valid and tighter one, kept as the candidate's bound) may rule it out.
        e.lb[i] = std::max(e.lb[i], m.LowerBound(e.candidates[i]));
        if (needless(e.lb[i])) continue;
      }
      m.ObstacleDistance(e.candidates[i], &e.exact[i], &e.p_link[i], &e.p_obstacle[i]);
      best = std::min(best, e.exact[i]);
      e.kbuf[static_cast<std::size_t>(num_exact++)] = e.exact[i];
      if (num_exact >= k) {
        std::nth_element(e.kbuf.begin(), e.kbuf.begin() + (k - 1), e.kbuf.begin() + num_exact);
        kth = e.kbuf[static_cast<std::size_t>(k - 1)];
      }
    }
    // Every other obstacle: at least θ at the epoch, minus the arm's and its own motion since.
    const double others = e.theta - delta - e.speed * (m.time - e.time);
    if (ranged ? needless(others) : (num_exact >= k && others > kth)) {
      if (attempt > 1) e.valid = false;  // The full set: a new epoch next time.
      break;
    }
    if (attempt > 0) {
      // A fresh epoch did not suffice (more than 2k obstacles within reach of the k-th): the
      // exact distance of every obstacle.
      e.candidates.resize(static_cast<std::size_t>(n));
      for (int o = 0; o < n; ++o) e.candidates[static_cast<std::size_t>(o)] = o;
      e.theta = std::numeric_limits<double>::infinity();
      e.speed = 0.0;
      continue;
    }
    e.valid = false;
  }
  // The k nearest of the exact ones (ties by index), in index order; with a range, the
  // candidates not measured take part with their bound (each is ≥ the range then, and above the
  // k-th exact distance or the nearest: see the header).
  const std::size_t c = e.candidates.size();
  e.order.clear();
  for (std::size_t i = 0; i < c; ++i) {
    if (ranged || !std::isnan(e.exact[i])) e.order.push_back(static_cast<int>(i));
  }
  auto key = [&](int a) {
    const std::size_t u = static_cast<std::size_t>(a);
    return std::isnan(e.exact[u]) ? e.lb[u] : e.exact[u];
  };
  auto nearer = [&](int a, int b) {
    const double da = key(a), db = key(b);
    const int ia = e.candidates[static_cast<std::size_t>(a)],
              ib = e.candidates[static_cast<std::size_t>(b)];
    return da < db || (da == db && ia < ib);
  };
  std::nth_element(e.order.begin(), e.order.begin() + (k - 1), e.order.end(), nearer);
  std::sort(e.order.begin(), e.order.begin() + k, [&](int a, int b) {
    return e.candidates[static_cast<std::size_t>(a)] < e.candidates[static_cast<std::size_t>(b)];
  });
  for (int j = 0; j < k; ++j) {
    const std::size_t i = static_cast<std::size_t>(e.order[static_cast<std::size_t>(j)]);
    const int o = e.candidates[i];
    index[j] = o;
    if (std::isnan(e.exact[i])) {  // Not measured (ranged only): its bound, its centre.
      distance[j] = e.lb[i];
      p_link[j] = p_obstacle[j] = m.Fresh(o).state.p_BSo;
      if (exact != nullptr) exact[j] = 0;
      continue;
    }
    distance[j] = e.exact[i];
    p_link[j] = e.p_link[i];
    p_obstacle[j] = e.p_obstacle[i];
    if (exact != nullptr) exact[j] = 1;
    *min_distance = std::min(*min_distance, e.exact[i]);
  }
  return k;
}

int CollisionWorld::selection_epochs() const { return impl_->selection.epochs; }

double CollisionWorld::SelfDistance(ProximityPair* closest) const {
  const Impl& m = *impl_;
  double best = std::numeric_limits<double>::infinity();
  NarrowphaseResult r;
  int best_arm = -1, best_body = -1;
  m.PrunedMinimum(
      static_cast<int>(m.bodies.size()),
      [&](int j, const btCollisionObject** b, Eigen::Vector3d* c, double* rho) {
        const Impl::Geometry& body = m.bodies[static_cast<std::size_t>(j)];
        *b = body.object.get();
        *c = body.c_B;
        *rho = body.bound_radius;
      },
      [&](int i, int j) {
        return !m.excluded[m.arm[static_cast<std::size_t>(i)].link]
                          [m.bodies[static_cast<std::size_t>(j)].link];
      },
      &best, &best_arm, &best_body, &r);
  if (closest != nullptr && best_arm >= 0) {
    m.Write(m.arm[static_cast<std::size_t>(best_arm)], ProximityPair::kSelf, best_body, r, closest);
  }
  return best;
}

void CollisionWorld::ObstacleDistances(double* distances, Eigen::Vector3d* p_link,
                                       Eigen::Vector3d* p_obstacle, int count) const {
  const Impl& m = *impl_;
  NarrowphaseResult r;
  const std::size_t n = count < 0 ? m.obstacles.size()
                                  : std::min(m.obstacles.size(), static_cast<std::size_t>(count));
  for (std::size_t o = 0; o < n; ++o) {
    m.ObstacleDistance(static_cast<int>(o), &distances[o], p_link != nullptr ? &p_link[o] : nullptr,
                       p_obstacle != nullptr ? &p_obstacle[o] : nullptr);
  }
}

void CollisionWorld::SetQueryPose(const ik::KinematicsData& data, double t,
                                  const std::vector<ProximityPair>* pairs) {
  Impl& m = *impl_;
  for (Impl::Geometry& g : m.arm) {
    g.object->setWorldTransform(ToBullet(data.X_BJ[g.frame] * g.X_FG));
    g.Place();
  }
  auto move = [&](Impl::Obstacle& o) {
    o.state = o.obstacle.StateAt(t);
    m.placed[static_cast<std::size_t>(o.index)] = m.serial;  // At the query time until
                                                             // SetObstaclesTime().
    btTransform X;
    X.setIdentity();
    X.setOrigin(ToBullet(o.state.p_BSo));
    o.object->setWorldTransform(X);
  };
  if (pairs == nullptr) {
    for (auto& o : m.obstacles) move(*o);
    return;
  }
  // The others stay (or are brought on demand) at the obstacles time.
  int last = -1;  // pairs are sorted by (kind, other): each obstacle once
  for (const ProximityPair& p : *pairs) {
    if (p.kind != ProximityPair::kObstacle || p.other == last) continue;
    last = p.other;
    move(*m.obstacles[p.other]);
  }
}

void CollisionWorld::SetLinkQueryPose(int link, const ik::KinematicsData& data) {
  Impl& m = *impl_;
  for (Impl::Geometry& g : m.arm) {
    if (g.link != link) continue;
    g.object->setWorldTransform(ToBullet(data.X_BJ[g.frame] * g.X_FG));
    g.Place();
  }
}

void CollisionWorld::SetObstacleQueryTime(int index, double t) {
  Impl::Obstacle& o = *impl_->obstacles[static_cast<std::size_t>(index)];
  o.state = o.obstacle.StateAt(t);
  impl_->placed[static_cast<std::size_t>(index)] = impl_->serial;
  btTransform X;
  X.setIdentity();
  X.setOrigin(ToBullet(o.state.p_BSo));
  o.object->setWorldTransform(X);
}

int CollisionWorld::PrimitiveDistances(const ProximityPair& pair, PrimitiveDistance* out,
                                       int capacity) const {
  const Impl& m = *impl_;
  int count = 0;
  if (pair.kind == ProximityPair::kObstacle) m.Fresh(pair.other);
  auto emit = [&](const Impl::Geometry& g, const btCollisionObject& other) {
    if (count < capacity) {
      PrimitiveDistance& e = out[count];
      NarrowphaseResult r;
      if (SignedDistance(*g.object, other, kNoCut, &r)) {
        e.distance = r.distance;
        e.n_B = ToEigen(r.n);
      } else {
        e.distance = std::numeric_limits<double>::quiet_NaN();
      }
      e.p_BC = ToEigen(g.object->getWorldTransform() * g.bound_centre);
      e.radius = g.bound_radius;
    }
    ++count;
  };
  for (const Impl::Geometry& g : m.arm) {
    if (g.link != pair.link) continue;
    if (pair.kind == ProximityPair::kObstacle) {
      emit(g, *m.obstacles[static_cast<std::size_t>(pair.other)]->object);
    } else {
      for (const Impl::Geometry& b : m.bodies) {
        if (b.link == pair.other) emit(g, *b.object);
      }
    }
  }
  return count;
}

int CollisionWorld::max_primitive_pairs() const {
  const Impl& m = *impl_;
  int worst_arm = 0, worst_body = 1;
  for (std::size_t link = 0; link < m.arm_link_names.size(); ++link) {
    int c = 0;
    for (const Impl::Geometry& g : m.arm) c += g.link == static_cast<int>(link);
    worst_arm = std::max(worst_arm, c);
  }
  for (std::size_t link = 0; link < m.body_link_names.size(); ++link) {
    int c = 0;
    for (const Impl::Geometry& g : m.bodies) c += g.link == static_cast<int>(link);
    worst_body = std::max(worst_body, c);
  }
  return worst_arm * worst_body;
}

bool CollisionWorld::self_pair_checked(int arm_link, int body_link) const {
  const Impl& m = *impl_;
  return m.options.self_collision &&
         !m.excluded[static_cast<std::size_t>(arm_link)][static_cast<std::size_t>(body_link)];
}

double CollisionWorld::obstacle_speed_bound(int index) const {
  return impl_->obstacles[static_cast<std::size_t>(index)]->speed_bound;
}

double CollisionWorld::max_obstacle_speed() const {
  if (impl_->max_speed_dirty) impl_->UpdateMaxSpeed();
  return impl_->max_speed;
}

double CollisionWorld::reach_gap(int index) const {
  const Impl& m = *impl_;
  const Impl::Obstacle& o = m.Fresh(index);
  return (o.state.p_BSo - m.reach_centre).norm() - o.obstacle.radius() - m.reach_radius;
}

double CollisionWorld::arm_link_extent(int link) const {
  const Impl& m = *impl_;
  double extent = 0.0;
  for (const Impl::Geometry& g : m.arm) {
    if (g.link != link) continue;
    extent = std::max(extent, (g.X_FG * ToEigen(g.bound_centre)).norm() + g.bound_radius);
  }
  return extent;
}

void CollisionWorld::PairDistance(const ProximityPair& pair, ProximityPair* result) const {
  const Impl& m = *impl_;
  result->distance = std::numeric_limits<double>::infinity();
  const int other = pair.kind == ProximityPair::kObstacle ? pair.other : -1;
  if (other >= 0) m.Fresh(other);
  for (const Impl::Geometry& g : m.arm) {
    if (g.link != pair.link) continue;
    if (pair.kind == ProximityPair::kObstacle) {
      ProximityPair candidate;
      m.Fill(g, ProximityPair::kObstacle, other, kNoCut, &candidate);
      if (candidate.distance < result->distance) *result = candidate;
    } else {
      for (std::size_t b = 0; b < m.bodies.size(); ++b) {
        if (m.bodies[b].link != pair.other) continue;
        ProximityPair candidate;
        m.Fill(g, ProximityPair::kSelf, static_cast<int>(b), kNoCut, &candidate);
        if (candidate.distance < result->distance) *result = candidate;
      }
    }
  }
}

void CollisionWorld::MakeCollisionRows(const ik::KinematicsData& data,
                                       const std::vector<ProximityPair>& pairs,
                                       std::vector<ik::CollisionRow>* rows) const {
  const Impl& m = *impl_;
  rows->resize(pairs.size());
  ik::Jacobian J(6, m.chain->num_joints());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const ProximityPair& p = pairs[i];
    ik::CollisionRow& row = (*rows)[i];
    m.chain->PointJacobian(data, p.frame, p.p_BP1, &J);
    row.distance = p.distance;
    row.normal = p.n_B;
    row.J_p1 = J.topRows<3>();
    row.obstacle_velocity = p.v_BP2;
    row.id = p.id;
  }
}

const Eigen::Isometry3d* CollisionWorld::FindLinkPose(const std::string& link_name) const {
  const auto it = impl_->pose_index.find(link_name);
  return it == impl_->pose_index.end() ? nullptr : &impl_->link_poses[it->second];
}

int CollisionWorld::num_arm_links() const { return static_cast<int>(impl_->arm_link_names.size()); }
const std::string& CollisionWorld::arm_link_name(int link) const {
  return impl_->arm_link_names.at(link);
}
int CollisionWorld::arm_link_frame(int link) const { return impl_->arm_link_frames.at(link); }
int CollisionWorld::num_body_links() const {
  return static_cast<int>(impl_->body_link_names.size());
}
const std::string& CollisionWorld::body_link_name(int link) const {
  return impl_->body_link_names.at(link);
}
std::vector<std::pair<int, std::string>> CollisionWorld::PairNames() const {
  const Impl& m = *impl_;
  std::vector<std::pair<int, std::string>> names;
  for (std::size_t link = 0; link < m.arm_link_names.size(); ++link) {
    const int l = static_cast<int>(link);
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      names.emplace_back(static_cast<int>(o) * ProximityPair::kIdStride + l,
                         m.arm_link_names[link] + " ↔ " + m.obstacles[o]->obstacle.name());
    }
    for (std::size_t b = 0; b < m.body_link_names.size(); ++b) {
      names.emplace_back(
          (ProximityPair::kSelfIdBase + static_cast<int>(b)) * ProximityPair::kIdStride + l,
          m.arm_link_names[link] + " ↔ " + m.body_link_names[b]);
    }
  }
  return names;
}
double CollisionWorld::influence_distance() const { return impl_->d_i; }
int CollisionWorld::last_candidate_pairs() const { return impl_->last_candidates; }

}  // namespace reflex::world::collision
