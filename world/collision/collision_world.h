#pragma once

/// @file
/// The Bullet collision world of the robot and its spherical obstacles, and the distance queries
/// turned into collision-avoidance rows for ik::IkController.
///
/// Frames: everything is expressed in the chain base B (the world of ik/; "base" for Baxter).
/// Bullet types never appear here; they live in collision_world.cc.
///
/// Typical control tick:
/// @code
///   chain.ForwardKinematics(q, &data);
///   world.Update(data);             // arm collision objects follow the chain frames
///   world.SetObstaclesTime(t);      // obstacles follow their motion laws
///   world.ComputeProximity(&pairs); // every link–obstacle pair closer than d_i
///   world.MakeCollisionRows(data, pairs, &rows);
/// @endcode

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ik/collision_row.h"
#include "ik/kinematic_chain.h"
#include "world/collision/obstacles.h"
#include "world/robot_model.h"

namespace reflex::world::collision {

/// Set-up options of a CollisionWorld.
struct CollisionWorldOptions {
  /// d_i [m]: ComputeProximity() reports the pairs closer than this. Must be finite and > 0.
  double influence_distance = 0.4;
  /// Positions of the joints that are not on the controlled chain (the other arm, head_pan), by
  /// joint name; joints not named are at 0. The links they move are held there, static.
  std::map<std::string, double> fixed_joint_positions;
  /// Also report the controlled arm against the robot's other bodies (torso, pedestal, head, the
  /// other arm), as ProximityPair::kSelf pairs.
  bool self_collision = false;
  /// Self pairs whose links are joined by at most this many moving joints along the URDF tree
  /// are never checked. 1 skips adjacent bodies only (left_upper_shoulder–torso); the default 2
  /// also skips left_lower_shoulder–torso, whose capsule overlaps the torso's chest box at every
  /// s0 in Baxter's coarse collision model (by 4.5 cm at the neutral pose).
  int self_collision_skip_joints = 2;
  /// Extra (arm link, other link) name pairs never checked for self-collision, in either order.
  std::vector<std::pair<std::string, std::string>> excluded_self_pairs;
};

/// One link–obstacle (or link–body) pair: the signed distance and its witness points.
///
/// P1 is on the controlled-arm link, P2 on the obstacle (or the other body). The unit normal
/// n points from the obstacle towards the link: p_BP1 = p_BP2 + distance · n_B, so moving P1
/// along n increases the distance. When the two penetrate, distance < 0, |distance| is the
/// penetration depth and n is still the direction that separates them.
struct ProximityPair {
  enum Kind { kObstacle, kSelf };

  Kind kind = kObstacle;
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d p_BP1 = Eigen::Vector3d::Zero();  ///< Witness point on the link.
  Eigen::Vector3d p_BP2 = Eigen::Vector3d::Zero();  ///< Witness point on the obstacle or body.
  Eigen::Vector3d n_B = Eigen::Vector3d::UnitZ();   ///< Unit normal, from P2 towards P1.
  /// Velocity of P2 in B: the obstacle centre's velocity (a sphere translates); 0 for bodies.
  Eigen::Vector3d v_BP2 = Eigen::Vector3d::Zero();
  int link = -1;   ///< Index of the link in CollisionWorld::arm_link_name().
  int frame = -1;  ///< The chain frame the link moves with (0 … n−1).
  int other = -1;  ///< Obstacle index (kObstacle) or body link index (kSelf, body_link_name()).
  /// Names of the link and of the obstacle or body; they view strings owned by the world.
  std::string_view link_name;
  std::string_view other_name;
  /// A stable identifier: other · kIdStride + link for obstacles, and
  /// (kSelfIdBase + other) · kIdStride + link for self pairs. Echoed in ik::CollisionRow::id.
  int id = -1;

  static constexpr int kIdStride = 64;
  static constexpr int kSelfIdBase = 1 << 20;
};

/// The distance between one primitive of a pair's arm link and its obstacle (or one primitive of
/// its body link), for the certified between-tick check (CollisionWorld::PrimitiveDistances).
struct PrimitiveDistance {
  /// Signed distance [m]; NaN if the narrowphase gave no result.
  double distance = 0.0;
  /// Unit normal from the obstacle (body primitive) towards the arm primitive.
  Eigen::Vector3d n_B = Eigen::Vector3d::UnitZ();
  /// The arm primitive's bounding sphere: centre in B, radius [m].
  Eigen::Vector3d p_BC = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// The Bullet collision world: the robot's collision primitives and spherical obstacles.
///
/// Shapes: spheres are btSphereShape and capsules btCapsuleShapeZ, both exact (Bullet's margin
/// is their radius and their core a point or a segment); boxes are btBoxShape and cylinders
/// btCylinderShapeZ with margin 0, so no shape is rounded or shrunk (Bullet's default 0.04 m
/// margin would shrink a box's core and round its edges).
///
/// Narrowphase: Bullet's btGjkPairDetector with btVoronoiSimplexSolver, and
/// btGjkEpaPenetrationDepthSolver when the cores overlap (a sphere centre inside a box) — the
/// algorithm Bullet's own convex–convex dispatch runs, called directly so that no contact
/// manifold or contact-breaking threshold cuts the distances. GJK on a point or segment core
/// against a point, segment or box is exact to rounding (the tests check 1e-9 m against closed
/// forms). For obstacle pairs the witness points are rebuilt from the sphere centre,
/// p_BP2 = centre + radius · n and p_BP1 = p_BP2 + d · n, because EPA leaves ~1e-8 m of
/// tangential error in its points (its d and n are exact to 1e-9).
///
/// Culling: a btCollisionWorld over a btDbvtBroadphase holds the arm's and the bodies' objects
/// (arm–body pairs); the AABBs of the controlled arm's objects are inflated by d_i, so only pairs
/// whose AABBs come within d_i reach the narrowphase. Obstacles are not in the broadphase: every
/// arm point lies within the reach sphere (centre o_0, the first joint's origin, radius R_arm,
/// the chain's lengths plus the primitives' extents) in every configuration, so an obstacle whose
/// centre is farther than R_arm + r + d_i from o_0 is far: SetObstaclesTime() leaves it where it
/// was until it may come near (its distance margin over its law's speed bound,
/// MotionLaw::BoundOver): the far ones wait in a queue ordered by that time, so a forward
/// SetObstaclesTime() touches only the near obstacles and those whose time has come (a static
/// far one never; an earlier time or a new law rebuilds the queue over every obstacle; tests:
/// FarObstaclesAreUntouchedUntilTheyMayComeNear), and ComputeProximity() tests the arm's inflated
/// AABBs against the exact AABBs of the other obstacles only. Queries bring a skipped obstacle to
/// the obstacles time on demand, so every result is the one of a world that moves every obstacle
/// every time (tests: LazyFarObstaclesLeaveEveryQueryUnchanged). Stateful laws (the intruder) are
/// advanced every time.
///
/// Exact distances (ObstacleDistances, SelfDistance, NearestObstacles) run the narrowphase only
/// on the pairs whose bounding capsules' lower bound does not rule them out against an upper
/// bound of the minimum; the result is the full loop's bit for bit (the first pair in loop order
/// with the smallest GJK distance; tests: PrunedDistancesEqualTheFullLoop).
///
/// Allocation: after construction and AddObstacle(), Update(), SetObstaclesTime(),
/// ComputeProximity(), MakeCollisionRows() and MinimumDistance() do not allocate once the output
/// vectors have reached their size (they are reserved for every link–obstacle pair). Bullet's
/// pair cache grows its arrays only the first times new pairs appear; in the tests, 2,000 ticks
/// of a new trajectory after a warm-up made no Bullet allocation (counted through
/// btAlignedAllocSetCustom).
///
/// Not thread-safe; one world per thread.
class CollisionWorld final : public LinkPoseSource {
 public:
  /// Builds the world from the whole robot and the controlled chain.
  ///
  /// Every link with collision geometry gets Bullet objects. Links in
  /// chain.description().attached_links with a frame ≥ 0 move with the arm; every other link is
  /// static at the pose given by options.fixed_joint_positions (the chain's own joints are at 0
  /// there, but they move no static link).
  /// @param model The robot (LoadRobotModel()); it may be destroyed afterwards.
  /// @param chain The controlled chain; it must outlive the world (MakeCollisionRows uses it).
  /// @throws std::exception (reflex::InputError) if d_i is not finite and > 0, a fixed joint
  /// name is unknown or its value not finite, an excluded pair names an unknown link, the chain's
  /// base link or an attached link is not in the model, or the model has a primitive with a
  /// non-positive or non-finite size.
  CollisionWorld(const RobotModel& model, const ik::KinematicChain& chain,
                 CollisionWorldOptions options = {});
  ~CollisionWorld() override;
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// Adds an obstacle, placed at the current obstacles time; returns its index.
  int AddObstacle(SphereObstacle obstacle);
  /// Gives obstacle `index` a new motion law (e.g. a fresh copy of its initial one, to start a
  /// run again) and places it at the current obstacles time.
  /// @throws std::exception (reflex::InputError) if the index is out of range or the law is null
  /// or invalid.
  void SetObstacleMotion(int index, std::unique_ptr<MotionLaw> motion);
  int num_obstacles() const;
  const SphereObstacle& obstacle(int index) const;
  /// Position and velocity of obstacle `index` at obstacles_time().
  const MotionState& obstacle_state(int index) const;

  /// Moves the controlled arm's collision objects to the chain frames of `data`.
  /// @pre chain.ForwardKinematics() filled `data` for the chain given at construction.
  void Update(const ik::KinematicsData& data);

  /// Moves every obstacle to time t: stateful laws (the intruder) are advanced with the link
  /// poses of the last Update(), then every law is evaluated at t.
  /// @throws std::exception if t is not finite or an intruder's target link is unknown.
  void SetObstaclesTime(double t);
  double obstacles_time() const;

  /// Every arm-link–obstacle pair (and, with self_collision, arm-link–body pair) whose signed
  /// distance is below d_i, at the current transforms, one per (link, obstacle) with the closest
  /// primitives of the link, sorted by (kind, other, link). Uses the broadphase cull.
  void ComputeProximity(std::vector<ProximityPair>* pairs);

  /// The same without the broadphase: the narrowphase runs on every pair and keeps those below
  /// `max_distance` (infinity: all pairs). For checks and the safety monitor.
  void ComputeAllPairs(double max_distance, std::vector<ProximityPair>* pairs) const;

  /// The smallest signed distance between the arm and any obstacle (and any body with
  /// self_collision), exact and without the d_i cull; +infinity if there is nothing to collide
  /// with. Writes the closest pair to `closest` if it is not null.
  double MinimumDistance(ProximityPair* closest = nullptr) const;

  /// The smallest signed distance between the controlled arm and the robot's other bodies over
  /// the self pairs that are not excluded (CollisionWorldOptions::self_collision_skip_joints,
  /// excluded_self_pairs), exact and without the d_i cull, whether or not `self_collision` is
  /// on: runs without self-collision rows record it too. +infinity if no pair is checked.
  /// Writes the closest pair (kind kSelf) to `closest` if it is not null.
  double SelfDistance(ProximityPair* closest = nullptr) const;

  /// The exact signed distance from the controlled arm to each obstacle (the minimum over the
  /// arm's links), without the d_i cull: distances[o] for o < num_obstacles(). For records.
  /// If `p_link` and `p_obstacle` are not null they receive the witness points of each.
  /// Only the first `count` obstacles are evaluated (all if count < 0).
  void ObstacleDistances(double* distances, Eigen::Vector3d* p_link = nullptr,
                         Eigen::Vector3d* p_obstacle = nullptr, int count = -1) const;

  /// The k obstacles nearest to the arm at the current transforms (ties by index) in increasing
  /// index order: index[j], their exact distances (ObstacleDistances' values, bit for bit) and
  /// witness points; *min_distance the smallest distance of all obstacles (+inf without any).
  /// Returns min(k, num_obstacles()). The result is the one the exact distance of every obstacle
  /// followed by the selection gives, at a cost independent of the obstacles far from the k-th:
  /// at an epoch every obstacle gets a lower bound (the arm geometries' bounding spheres) and the
  /// 2k smallest become candidates; then, per call, only the candidates are bounded and refined
  /// (exact distances in increasing bound order until k are exact and the next bound exceeds the
  /// k-th), and every other obstacle's distance is at least θ − δ − v·(t − t_epoch) (θ the
  /// smallest bound among them at the epoch, δ how far any arm point has moved since, v their
  /// largest speed bound): while that exceeds the k-th distance none of them can be among the k
  /// nearest nor the nearest; otherwise a new epoch (and if even that fails, every obstacle is
  /// refined). Does not allocate after AddObstacle().
  int NearestObstacles(int k, int* index, double* distances, Eigen::Vector3d* p_link,
                       Eigen::Vector3d* p_obstacle, double* min_distance) const;
  /// The same, measuring only what lies within `range` [m] (+inf: the call above, bit for bit):
  /// every obstacle that is among the k nearest and closer than `range` is among the returned
  /// ones with its exact distance (exact[j] = 1), and so is the nearest of all, whose distance
  /// *min_distance is (exact as above); the other returned ones (exact[j] = 0) are the
  /// remaining candidates with the smallest lower bounds (the epoch's bound less the motion
  /// since, as above), distances[j] that bound (≥ range, and > *min_distance), p_link[j] and
  /// p_obstacle[j] the obstacle's centre. The cost then depends on the obstacles within `range`
  /// (and the candidates' bounds), not on the obstacles beyond it. `exact` may be null.
  int NearestObstacles(int k, double range, int* index, double* distances, Eigen::Vector3d* p_link,
                       Eigen::Vector3d* p_obstacle, char* exact, double* min_distance) const;
  /// Epochs of NearestObstacles so far (for tests and benchmarks).
  int selection_epochs() const;

  /// Moves the arm's objects to `data` and the obstacles to time t for direct distance queries
  /// (PairDistance) only: no broadphase update, and stateful laws are evaluated on their current
  /// straight segment, not advanced. The dense safety check uses it between control ticks; call
  /// Update() and SetObstaclesTime() again before the next ComputeProximity().
  /// With `pairs`, only the obstacles of those pairs are moved (the others keep their pose).
  void SetQueryPose(const ik::KinematicsData& data, double t,
                    const std::vector<ProximityPair>* pairs = nullptr);

  /// The signed distance between arm link `pair.link` (all its primitives) and the obstacle or
  /// body of `pair` at the current transforms, written to *result with its witness points.
  /// @pre `pair` came from this world.
  void PairDistance(const ProximityPair& pair, ProximityPair* result) const;

  /// Moves only the collision objects of arm link `link` to `data` (for PrimitiveDistances()),
  /// like SetQueryPose() for that link.
  void SetLinkQueryPose(int link, const ik::KinematicsData& data);
  /// Moves only obstacle `index` to time t for queries, like SetQueryPose() for that obstacle.
  void SetObstacleQueryTime(int index, double t);

  /// Every primitive-to-primitive distance of `pair` at the current transforms: for each
  /// primitive of arm link pair.link, against the obstacle (kObstacle) or against each primitive
  /// of body link pair.other (kSelf). Writes at most `capacity` entries; returns how many there
  /// are (at most max_primitive_pairs()). Does not allocate.
  int PrimitiveDistances(const ProximityPair& pair, PrimitiveDistance* out, int capacity) const;
  /// The largest count PrimitiveDistances() can return.
  int max_primitive_pairs() const;
  /// Whether ComputeProximity() reports arm link `arm_link` against body link `body_link`
  /// (self_collision on and the pair not excluded).
  bool self_pair_checked(int arm_link, int body_link) const;
  /// A bound of obstacle `index`'s speed at all times (MotionLaw::BoundOver over the whole
  /// line; +inf if its law gives none or can jump), and the largest over the obstacles (0 without
  /// any).
  double obstacle_speed_bound(int index) const;
  double max_obstacle_speed() const;
  /// A lower bound of obstacle `index`'s distance to the arm at the obstacles time, valid in
  /// every arm configuration: its distance to the arm's reach sphere (see "Culling").
  double reach_gap(int index) const;
  /// An upper bound of the distance from the origin of arm link `link`'s chain frame to any point
  /// of the link's collision primitives [m] (configuration independent).
  double arm_link_extent(int link) const;

  /// Turns pairs into controller rows: distance, normal, obstacle velocity v_BP2, id, and
  /// J_p1 = the linear rows of chain.PointJacobian(data, frame, p_BP1).
  /// @pre `data` is the one given to the last Update() and `pairs` came from this world.
  void MakeCollisionRows(const ik::KinematicsData& data, const std::vector<ProximityPair>& pairs,
                         std::vector<ik::CollisionRow>* rows) const;

  /// Pose X_BL of a link at the last Update() (arm links) or its fixed pose; nullptr if unknown.
  const Eigen::Isometry3d* FindLinkPose(const std::string& link_name) const override;

  /// The controlled-arm links that have collision geometry.
  int num_arm_links() const;
  const std::string& arm_link_name(int link) const;
  int arm_link_frame(int link) const;
  /// The static links with collision geometry (the candidates of self pairs).
  int num_body_links() const;
  const std::string& body_link_name(int link) const;
  /// Every pair's ProximityPair::id and name, "arm link ↔ obstacle" and "arm link ↔ body link"
  /// (self pairs), for ik::IkController::SetCollisionPairNames. Allocates (set-up).
  std::vector<std::pair<int, std::string>> PairNames() const;

  double influence_distance() const;
  /// Number of candidate pairs the broadphase gave at the last ComputeProximity().
  int last_candidate_pairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reflex::world::collision
