#include "engine/reference_path.h"

#include <cmath>
#include <string>

#include "ik/errors.h"

namespace reflex::engine {
namespace {

// s(u) and ds/du for u ∈ [0, 1].
void Scale(TimeScaling scaling, double u, double* s, double* ds) {
  switch (scaling) {
    case TimeScaling::kLinear:
      *s = u;
      *ds = 1.0;
      return;
    case TimeScaling::kCubic:
      *s = u * u * (3.0 - 2.0 * u);
      *ds = 6.0 * u * (1.0 - u);
      return;
    case TimeScaling::kQuintic:
      *s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
      *ds = 30.0 * u * u * (1.0 - u) * (1.0 - u);
      return;
  }
  *s = u;
  *ds = 1.0;
}

}  // namespace

const char* ToString(TimeScaling scaling) {
  switch (scaling) {
    case TimeScaling::kLinear:
      return "linear";
    case TimeScaling::kCubic:
      return "cubic";
    case TimeScaling::kQuintic:
      return "quintic";
  }
  return "?";
}

ReferencePath::ReferencePath(const Eigen::Isometry3d& X_BT_start, const PathSpec& spec)
    : scaling_(spec.scaling), X_start_(X_BT_start) {
  knots_.push_back({0.0, X_BT_start});
  for (std::size_t i = 0; i < spec.waypoints.size(); ++i) {
    const PathWaypoint& w = spec.waypoints[i];
    const std::string where = "path waypoint " + std::to_string(i + 1);
    if (!std::isfinite(w.time) || !(w.time > knots_.back().time)) {
      throw InputError(where + ": time must be finite and greater than the previous one (" +
                       std::to_string(knots_.back().time) + " s)");
    }
    if (!w.position.allFinite() || !w.rotation.allFinite()) {
      throw InputError(where + ": position and rotation must be finite");
    }
    Knot k;
    k.time = w.time;
    k.X_BT.linear() =
        (w.rotation.norm() > 0.0
             ? Eigen::AngleAxisd(w.rotation.norm(), w.rotation.normalized()).toRotationMatrix()
             : Eigen::Matrix3d::Identity()) *
        X_BT_start.linear();
    k.X_BT.translation() =
        w.relative ? Eigen::Vector3d(X_BT_start.translation() + w.position) : w.position;
    knots_.push_back(k);
  }
}

double ReferencePath::end_time() const { return knots_.back().time; }

const Eigen::Isometry3d& ReferencePath::goal() const { return knots_.back().X_BT; }

ik::TipReference ReferencePath::Evaluate(double t) const {
  ik::TipReference r;
  if (knots_.size() == 1 || !(t > 0.0)) {  // Also a NaN t: the start, at rest.
    r.X_BT = knots_.front().X_BT;
    return r;
  }
  if (t >= knots_.back().time) {
    r.X_BT = knots_.back().X_BT;
    return r;
  }
  std::size_t i = 1;
  while (knots_[i].time <= t) ++i;  // knots_[i-1].time <= t < knots_[i].time
  const Knot& a = knots_[i - 1];
  const Knot& b = knots_[i];
  const double span = b.time - a.time;
  const double u = (t - a.time) / span;
  double s = 0.0, ds = 0.0;
  Scale(scaling_, u, &s, &ds);
  const double sdot = ds / span;
  const Eigen::Vector3d dp = b.X_BT.translation() - a.X_BT.translation();
  const Eigen::AngleAxisd rotation(b.X_BT.linear() * a.X_BT.linear().transpose());
  const Eigen::Vector3d dtheta = rotation.angle() * rotation.axis();
  r.X_BT.translation() = a.X_BT.translation() + s * dp;
  r.X_BT.linear() =
      (dtheta.norm() > 0.0
           ? Eigen::AngleAxisd(s * rotation.angle(), rotation.axis()).toRotationMatrix()
           : Eigen::Matrix3d::Identity()) *
      a.X_BT.linear();
  r.V.head<3>() = sdot * dp;
  r.V.tail<3>() = sdot * dtheta;
  return r;
}

}  // namespace reflex::engine
