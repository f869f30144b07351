#pragma once

/// @file
/// Spherical obstacles and the motion laws that move them.
///
/// Every position and velocity is expressed in the chain base frame B (the world of ik/). A
/// motion law gives the position p_BSo of the sphere centre So and its velocity v_BSo at any
/// time t. Most laws are pure functions of t. The intruder pursues a robot link, so it depends on
/// where the arm is: CollisionWorld::SetObstaclesTime() calls Advance() with the link poses of
/// the last CollisionWorld::Update(), and between two Advance() calls the intruder moves in a
/// straight line at its speed. Its motion is therefore evaluated from the arm state at the last
/// update.

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "world/collision/motion_spec.h"

namespace reflex::world::collision {

/// Position and velocity of an obstacle centre So in B.
struct MotionState {
  Eigen::Vector3d p_BSo = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_BSo = Eigen::Vector3d::Zero();
};

/// Bounds on an obstacle centre's motion over a closed time interval [t0, t1], for the
/// certified between-tick safety check (engine/interval_check.h):
///  - |v(t)| ≤ speed for every t in [t0, t1];
///  - v is absolutely continuous on [t0, t1] apart from finitely many jumps, with |dv/dt| ≤
///    acceleration where it is differentiable, and the jumps' magnitudes |v(t⁺) − v(t⁻)| sum to at
///    most velocity_jumps (a jump at t0 or t1 counts, and so does the difference between
///    Evaluate(t0).v_BSo and the velocity just after t0);
///  - continuous: the position is continuous on [t0, t1] (false: a teleport, which no speed
///    bound covers).
/// A law that cannot bound itself gives infinities (the default): the check then samples it.
struct MotionBound {
  double speed = std::numeric_limits<double>::infinity();
  double acceleration = std::numeric_limits<double>::infinity();
  double velocity_jumps = std::numeric_limits<double>::infinity();
  bool continuous = false;
  bool finite() const {
    return continuous && std::isfinite(speed) && std::isfinite(acceleration) &&
           std::isfinite(velocity_jumps);
  }
};

/// Where the robot's links are, for laws that react to the robot.
class LinkPoseSource {
 public:
  virtual ~LinkPoseSource() = default;
  /// The pose X_BL of the link called `link_name`, or nullptr if there is no such link.
  virtual const Eigen::Isometry3d* FindLinkPose(const std::string& link_name) const = 0;
};

/// A law of motion of an obstacle centre.
class MotionLaw {
 public:
  virtual ~MotionLaw() = default;

  /// Position and velocity at time t [s]. For pure laws this is exact at any t; the intruder
  /// extrapolates its last Advance() state.
  virtual MotionState Evaluate(double t) const = 0;

  /// Brings a stateful law to time t using the robot's link poses; pure laws ignore it.
  /// @throws std::exception if the law needs a link that `links` does not know.
  virtual void Advance(double t, const LinkPoseSource& links) {
    (void)t;
    (void)links;
  }

  /// Bounds of the motion that Evaluate() describes over [t0, t1] (t0 ≤ t1), from the law's
  /// current state (a stateful law: until its next Advance()). Must not allocate.
  virtual MotionBound BoundOver(double t0, double t1) const {
    (void)t0;
    (void)t1;
    return {};
  }

  /// Whether Advance() changes the law's state (the intruder): then CollisionWorld advances it
  /// at every SetObstaclesTime(), near or far.
  virtual bool IsStateful() const { return false; }

  /// Whether this is the static law (MakeStaticMotion), which never moves the obstacle.
  virtual bool IsStatic() const { return false; }

  /// An independent copy (with the current state of a stateful law).
  virtual std::unique_ptr<MotionLaw> Clone() const = 0;

  /// The law as plain data: its registered type and every parameter it was built from, in the
  /// order of its registry entry (world/collision/motion_registry.h). A stateful law gives the
  /// parameters it was built with, not its current state: BuildMotionLaw(Describe()) is the law
  /// as it was built.
  virtual MotionSpec Describe() const = 0;

  /// Checks the parameters.
  /// @throws std::exception (reflex::InputError) naming `obstacle_name` and the bad field.
  virtual void Validate(const std::string& obstacle_name) const = 0;
};

/// Stays at p_BSo.
std::unique_ptr<MotionLaw> MakeStaticMotion(const Eigen::Vector3d& p_BSo);

/// p(t) = p_BSo0 + v_BSo · (t − t0).
std::unique_ptr<MotionLaw> MakeConstantVelocityMotion(const Eigen::Vector3d& p_BSo0,
                                                      const Eigen::Vector3d& v_BSo,
                                                      double t0 = 0.0);

/// p(t) = centre + amplitude · sin(2π f t + phase) · axis, with `axis` normalised.
/// Fields checked by Validate(): centre, axis (finite and non-zero), amplitude, frequency
/// (finite and ≥ 0), phase.
std::unique_ptr<MotionLaw> MakeLinearOscillation(const Eigen::Vector3d& p_BCentre,
                                                 const Eigen::Vector3d& axis_B, double amplitude,
                                                 double frequency, double phase = 0.0);

/// A circle of radius `radius` about `centre` in the plane normal to `normal_B`:
/// p(t) = centre + radius · (cos θ · u + sin θ · w), θ = 2π f t + phase, where u is
/// normal.unitOrthogonal() and w = n × u (n the normalised normal), so a positive f turns
/// counter-clockwise about n.
std::unique_ptr<MotionLaw> MakeCircularMotion(const Eigen::Vector3d& p_BCentre,
                                              const Eigen::Vector3d& normal_B, double radius,
                                              double frequency, double phase = 0.0);

/// How WaypointMotion interpolates between its waypoints.
enum class WaypointInterpolation {
  /// Straight segments at constant speed: C⁰ position, piecewise-constant velocity.
  kPiecewiseLinear,
  /// Cubic Hermite segments with Catmull–Rom tangents for uneven times,
  /// v_i = (p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1}), and zero velocity at the first and last
  /// waypoints: C¹ position, continuous velocity.
  kCatmullRom,
};

/// Passes through positions[i] at times[i]; holds the first position before times.front() and
/// the last one after times.back(). Validate() requires at least one waypoint, as many times as
/// positions, finite values and strictly increasing times.
std::unique_ptr<MotionLaw> MakeWaypointMotion(std::vector<double> times,
                                              std::vector<Eigen::Vector3d> positions,
                                              WaypointInterpolation interpolation);

/// Starts at p_BSo0 at time t0 and heads for the origin of link `target_link` at `speed` [m/s].
///
/// Each Advance(t, links) moves the obstacle along its current heading up to time t, then aims
/// at the link's position in `links` (the arm state of the last CollisionWorld::Update()).
/// Between Advance() calls Evaluate() moves at constant velocity, so Evaluate(t) is exact for that
/// piecewise-straight path. It stops (velocity 0) when it reaches the aimed-at point. Before the
/// first Advance() it is at rest at p_BSo0. Validate() requires finite values and speed ≥ 0.
std::unique_ptr<MotionLaw> MakeIntruderMotion(const Eigen::Vector3d& p_BSo0,
                                              std::string target_link, double speed,
                                              double t0 = 0.0);

/// A sphere that moves by a MotionLaw. It translates without rotating, so every point of it moves
/// with the velocity of its centre.
class SphereObstacle {
 public:
  /// @throws std::exception (reflex::InputError) if the name is empty, the radius is not finite
  /// and > 0, a colour component is not in [0, 1], `motion` is null or its Validate() fails. The
  /// message names the obstacle and the field.
  SphereObstacle(std::string name, double radius, std::unique_ptr<MotionLaw> motion,
                 const Eigen::Vector4d& rgba = Eigen::Vector4d(0.9, 0.2, 0.2, 1.0));

  SphereObstacle(const SphereObstacle& other);
  SphereObstacle& operator=(const SphereObstacle& other);
  SphereObstacle(SphereObstacle&&) noexcept = default;
  SphereObstacle& operator=(SphereObstacle&&) noexcept = default;
  ~SphereObstacle() = default;

  const std::string& name() const { return name_; }
  double radius() const { return radius_; }
  const Eigen::Vector4d& rgba() const { return rgba_; }
  const MotionLaw& motion() const { return *motion_; }
  MotionLaw& mutable_motion() { return *motion_; }

  /// The centre's position and velocity at time t (MotionLaw::Evaluate()).
  MotionState StateAt(double t) const { return motion_->Evaluate(t); }

 private:
  std::string name_;
  double radius_ = 0.0;
  Eigen::Vector4d rgba_;
  std::unique_ptr<MotionLaw> motion_;
};

}  // namespace reflex::world::collision
