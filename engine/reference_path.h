#pragma once

/// @file
/// The hand reference of a scenario: a pose trajectory through waypoints, each segment timed by
/// a cubic, quintic or linear scaling s(u). Position is interpolated on the straight line and
/// orientation on the geodesic (a rotation vector scaled by s), so the reference twist is
/// exactly the time derivative of the reference pose: V = [Δp ṡ; R_a-axis · Δθ ṡ].

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/scenario.h"
#include "ik/ik_controller.h"

namespace reflex::engine {

class ReferencePath {
 public:
  /// The path from X_BT_start at t = 0 through `spec`'s waypoints.
  /// @throws std::exception (reflex::InputError) if a waypoint time is not finite, not > 0 or
  /// not increasing, or a value is non-finite.
  ReferencePath(const Eigen::Isometry3d& X_BT_start, const PathSpec& spec);

  /// Pose and twist at time t; the start pose before 0 and the last pose (at rest) after the end.
  ik::TipReference Evaluate(double t) const;

  /// Time of the last waypoint (0 if there is none).
  double end_time() const;
  const Eigen::Isometry3d& start() const { return X_start_; }
  /// The pose at the last waypoint.
  const Eigen::Isometry3d& goal() const;

 private:
  struct Knot {
    double time = 0.0;
    Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  };
  TimeScaling scaling_;
  Eigen::Isometry3d X_start_;
  std::vector<Knot> knots_;  // knots_[0] is the start at t = 0.
};

}  // namespace reflex::engine
