#include "world/collision/obstacles.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "ik/errors.h"

namespace reflex::world::collision {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

[[noreturn]] void Fail(const std::string& obstacle, const std::string& field,
                       const std::string& what) {
  std::ostringstream message;
  message << "obstacle '" << obstacle << "': " << field << " " << what;
  throw InputError(message.str());
}

void CheckFinite(const std::string& obstacle, const std::string& field, double value) {
  if (!std::isfinite(value)) Fail(obstacle, field, "must be finite");
}

void CheckFinite(const std::string& obstacle, const std::string& field,
                 const Eigen::Vector3d& value) {
  if (!value.allFinite()) Fail(obstacle, field, "must be finite");
}

void CheckDirection(const std::string& obstacle, const std::string& field,
                    const Eigen::Vector3d& value) {
  CheckFinite(obstacle, field, value);
  if (value.norm() < 1e-12) Fail(obstacle, field, "must be non-zero");
}

MotionParam Vec(const char* key, const Eigen::Vector3d& v) {
  MotionParam p;
  p.key = key;
  p.numbers = {v.x(), v.y(), v.z()};
  return p;
}
MotionParam Num(const char* key, double v) {
  MotionParam p;
  p.key = key;
  p.numbers = {v};
  return p;
}
MotionParam Text(const char* key, std::string text) {
  MotionParam p;
  p.key = key;
  p.text = std::move(text);
  return p;
}

class StaticMotion final : public MotionLaw {
 public:
  explicit StaticMotion(const Eigen::Vector3d& p) : p_(p) {}
  MotionState Evaluate(double) const override { return {p_, Eigen::Vector3d::Zero()}; }
  MotionBound BoundOver(double, double) const override { return {0.0, 0.0, 0.0, true}; }
  bool IsStatic() const override { return true; }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<StaticMotion>(*this);
  }
  MotionSpec Describe() const override { return {"static", {Vec("position", p_)}}; }
  void Validate(const std::string& name) const override { CheckFinite(name, "position", p_); }

 private:
  Eigen::Vector3d p_;
};

class ConstantVelocityMotion final : public MotionLaw {
 public:
  ConstantVelocityMotion(const Eigen::Vector3d& p0, const Eigen::Vector3d& v, double t0)
      : p0_(p0), v_(v), t0_(t0) {}
  MotionState Evaluate(double t) const override { return {p0_ + v_ * (t - t0_), v_}; }
  MotionBound BoundOver(double, double) const override { return {v_.norm(), 0.0, 0.0, true}; }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<ConstantVelocityMotion>(*this);
  }
  MotionSpec Describe() const override {
    return {"constant_velocity", {Vec("position", p0_), Vec("velocity", v_), Num("t0", t0_)}};
  }
  void Validate(const std::string& name) const override {
    CheckFinite(name, "initial position", p0_);
    CheckFinite(name, "velocity", v_);
    CheckFinite(name, "start time", t0_);
  }

 private:
  Eigen::Vector3d p0_, v_;
  double t0_;
};

class LinearOscillation final : public MotionLaw {
 public:
  LinearOscillation(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double amplitude,
                    double frequency, double phase)
      : centre_(centre),
        axis_(axis),
        given_axis_(axis),
        amplitude_(amplitude),
        frequency_(frequency),
        phase_(phase) {
    if (axis_.norm() > 1e-12) axis_.normalize();
  }
  MotionState Evaluate(double t) const override {
    const double omega = kTwoPi * frequency_;
    const double theta = omega * t + phase_;
    return {centre_ + amplitude_ * std::sin(theta) * axis_,
            amplitude_ * omega * std::cos(theta) * axis_};
  }
  MotionBound BoundOver(double, double) const override {
    // |v| = |A| ω |cos|, |a| = |A| ω² |sin| (the axis is a unit vector).
    const double omega = kTwoPi * std::abs(frequency_);
    const double a = std::abs(amplitude_);
    return {a * omega, a * omega * omega, 0.0, true};
  }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<LinearOscillation>(*this);
  }
  MotionSpec Describe() const override {
    return {"oscillation",
            {Vec("centre", centre_), Vec("axis", given_axis_), Num("amplitude", amplitude_),
             Num("frequency", frequency_), Num("phase", phase_)}};
  }
  void Validate(const std::string& name) const override {
    CheckFinite(name, "oscillation centre", centre_);
    CheckDirection(name, "oscillation axis", axis_);
    CheckFinite(name, "oscillation amplitude", amplitude_);
    CheckFinite(name, "oscillation frequency", frequency_);
    if (frequency_ < 0.0) Fail(name, "oscillation frequency", "must be >= 0");
    CheckFinite(name, "oscillation phase", phase_);
  }

 private:
  Eigen::Vector3d centre_, axis_;
  Eigen::Vector3d given_axis_;  // As given (Describe()); axis_ is it normalised.
  double amplitude_, frequency_, phase_;
};

class CircularMotion final : public MotionLaw {
 public:
  CircularMotion(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius,
                 double frequency, double phase)
      : centre_(centre),
        normal_(normal),
        given_normal_(normal),
        radius_(radius),
        frequency_(frequency),
        phase_(phase) {
    if (normal_.allFinite() && normal_.norm() > 1e-12) {
      normal_.normalize();
      u_ = normal_.unitOrthogonal();
      w_ = normal_.cross(u_);
    }
  }
  MotionState Evaluate(double t) const override {
    const double omega = kTwoPi * frequency_;
    const double theta = omega * t + phase_;
    const double c = std::cos(theta), s = std::sin(theta);
    return {centre_ + radius_ * (c * u_ + s * w_), radius_ * omega * (-s * u_ + c * w_)};
  }
  MotionBound BoundOver(double, double) const override {
    // u and w are orthonormal: |v| = r ω, |a| = r ω².
    const double omega = kTwoPi * std::abs(frequency_);
    const double r = std::abs(radius_);
    return {r * omega, r * omega * omega, 0.0, true};
  }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<CircularMotion>(*this);
  }
  MotionSpec Describe() const override {
    return {"circle",
            {Vec("centre", centre_), Vec("normal", given_normal_), Num("radius", radius_),
             Num("frequency", frequency_), Num("phase", phase_)}};
  }
  void Validate(const std::string& name) const override {
    CheckFinite(name, "circle centre", centre_);
    CheckDirection(name, "circle normal", normal_);
    CheckFinite(name, "circle radius", radius_);
    if (radius_ < 0.0) Fail(name, "circle radius", "must be >= 0");
    CheckFinite(name, "circle frequency", frequency_);
    if (frequency_ < 0.0) Fail(name, "circle frequency", "must be >= 0");
    CheckFinite(name, "circle phase", phase_);
  }

 private:
  Eigen::Vector3d centre_, normal_;
  Eigen::Vector3d given_normal_;  // As given (Describe()); normal_ is it normalised.
  Eigen::Vector3d u_ = Eigen::Vector3d::UnitX(), w_ = Eigen::Vector3d::UnitY();
  double radius_, frequency_, phase_;
};

class WaypointMotion final : public MotionLaw {
 public:
  WaypointMotion(std::vector<double> times, std::vector<Eigen::Vector3d> positions,
                 WaypointInterpolation interpolation)
      : times_(std::move(times)), positions_(std::move(positions)), interpolation_(interpolation) {
    // Catmull–Rom tangents (zero at both ends). Computed only for valid input; Validate() runs
    // before any Evaluate() through SphereObstacle.
    const int n = static_cast<int>(positions_.size());
    tangents_.assign(positions_.size(), Eigen::Vector3d::Zero());
    if (times_.size() != positions_.size()) return;
    for (int i = 1; i + 1 < n; ++i) {
      const double dt = times_[i + 1] - times_[i - 1];
      if (dt > 0.0) tangents_[i] = (positions_[i + 1] - positions_[i - 1]) / dt;
    }
  }

  MotionState Evaluate(double t) const override {
    const int n = static_cast<int>(positions_.size());
    if (n == 0) return {};
    if (n == 1 || !(t > times_.front())) return {positions_.front(), Eigen::Vector3d::Zero()};
    if (t >= times_.back()) return {positions_.back(), Eigen::Vector3d::Zero()};
    // Segment k with times_[k] <= t < times_[k + 1].
    const int k =
        static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
    const double h = times_[k + 1] - times_[k];
    const double s = (t - times_[k]) / h;
    const Eigen::Vector3d& p0 = positions_[k];
    const Eigen::Vector3d& p1 = positions_[k + 1];
    if (interpolation_ == WaypointInterpolation::kPiecewiseLinear) {
      return {p0 + s * (p1 - p0), (p1 - p0) / h};
    }
    // Cubic Hermite basis on s ∈ [0, 1] with tangents scaled by h.
    const Eigen::Vector3d m0 = tangents_[k] * h;
    const Eigen::Vector3d m1 = tangents_[k + 1] * h;
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
    const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    const double dh00 = 6 * s2 - 6 * s, dh10 = 3 * s2 - 4 * s + 1;
    const double dh01 = -6 * s2 + 6 * s, dh11 = 3 * s2 - 2 * s;
    return {h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1,
            (dh00 * p0 + dh10 * m0 + dh01 * p1 + dh11 * m1) / h};
  }

  MotionBound BoundOver(double t0, double t1) const override {
    const int n = static_cast<int>(positions_.size());
    MotionBound b{0.0, 0.0, 0.0, true};
    if (n < 2 || times_.size() != positions_.size()) return b;  // At rest.
    // Waypoints in [t0, t1] and the segments k (times_[k], times_[k + 1]) that meet it.
    const int lo =
        static_cast<int>(std::lower_bound(times_.begin(), times_.end(), t0) - times_.begin());
    const int hi =
        static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t1) - times_.begin()) - 1;
    const int k_begin = std::max(lo - 1, 0), k_end = std::min(hi, n - 2);
    if (interpolation_ == WaypointInterpolation::kPiecewiseLinear) {
      // Piecewise-constant velocity, 0 before the first and after the last waypoint; a jump at
      // every waypoint in [t0, t1] (the one at t0 too: Evaluate() takes the right-hand side, or
      // 0 at the first waypoint).
      auto velocity = [&](int k) -> Eigen::Vector3d {  // Of segment k; 0 outside.
        if (k < 0 || k > n - 2) return Eigen::Vector3d::Zero();
        return (positions_[k + 1] - positions_[k]) / (times_[k + 1] - times_[k]);
      };
      for (int k = k_begin; k <= k_end; ++k) {
        if (times_[k] <= t1 && times_[k + 1] >= t0) b.speed = std::max(b.speed, velocity(k).norm());
      }
      for (int i = std::max(lo, 0); i <= hi && i < n; ++i) {
        b.velocity_jumps += (velocity(i) - velocity(i - 1)).norm();
      }
      return b;
    }
    // Catmull–Rom: C¹ (zero tangents at the ends), so no jump; per segment the velocity is a
    // quadratic and the acceleration a linear function of s ∈ [0, 1], bounded per component by
    // their extremes.
    for (int k = k_begin; k <= k_end; ++k) {
      if (!(times_[k] <= t1 && times_[k + 1] >= t0)) continue;
      const double h = times_[k + 1] - times_[k];
      const Eigen::Vector3d m0 = tangents_[k] * h, m1 = tangents_[k + 1] * h;
      const Eigen::Vector3d dp = positions_[k + 1] - positions_[k];
      // dp/ds = m0 + B s + C s², d²p/ds² = B + 2 C s.
      const Eigen::Vector3d B = 6.0 * dp - 4.0 * m0 - 2.0 * m1;
      const Eigen::Vector3d C = -6.0 * dp + 3.0 * m0 + 3.0 * m1;
      double speed2 = 0.0, acceleration2 = 0.0;
      for (int c = 0; c < 3; ++c) {
        double v = std::max(std::abs(m0[c]), std::abs(m0[c] + B[c] + C[c]));
        if (C[c] != 0.0) {
          const double s = -B[c] / (2.0 * C[c]);
          if (s > 0.0 && s < 1.0) v = std::max(v, std::abs(m0[c] + s * (B[c] + C[c] * s)));
        }
        const double a = std::max(std::abs(B[c]), std::abs(B[c] + 2.0 * C[c]));
        speed2 += v * v;
        acceleration2 += a * a;
      }
      // 1 + 1e-12 covers the rounding of the extremes.
      b.speed = std::max(b.speed, std::sqrt(speed2) / h * (1.0 + 1e-12));
      b.acceleration = std::max(b.acceleration, std::sqrt(acceleration2) / (h * h) * (1.0 + 1e-12));
    }
    return b;
  }

  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<WaypointMotion>(*this);
  }

  MotionSpec Describe() const override {
    MotionParam times;
    times.key = "times";
    times.numbers = times_;
    MotionParam positions;
    positions.key = "positions";
    positions.points = positions_;
    return {"waypoints",
            {Text("interpolation",
                  interpolation_ == WaypointInterpolation::kCatmullRom ? "catmull_rom" : "linear"),
             std::move(times), std::move(positions)}};
  }

  void Validate(const std::string& name) const override {
    if (positions_.empty()) Fail(name, "waypoint positions", "must not be empty");
    if (times_.size() != positions_.size()) {
      Fail(name, "waypoint times",
           "must have one entry per position (" + std::to_string(times_.size()) + " times, " +
               std::to_string(positions_.size()) + " positions)");
    }
    for (std::size_t i = 0; i < times_.size(); ++i) {
      CheckFinite(name, "waypoint times[" + std::to_string(i) + "]", times_[i]);
      CheckFinite(name, "waypoint positions[" + std::to_string(i) + "]", positions_[i]);
      if (i > 0 && !(times_[i] > times_[i - 1])) {
        Fail(name, "waypoint times[" + std::to_string(i) + "]", "must be strictly increasing");
      }
    }
  }

 private:
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<Eigen::Vector3d> tangents_;
  WaypointInterpolation interpolation_;
};

class IntruderMotion final : public MotionLaw {
 public:
  IntruderMotion(const Eigen::Vector3d& p0, std::string target_link, double speed, double t0)
      : target_link_(std::move(target_link)),
        speed_(speed),
        p0_(p0),
        t0_(t0),
        t_k_(t0),
        p_k_(p0),
        aim_(p0) {}

  MotionState Evaluate(double t) const override {
    const double remaining = (aim_ - p_k_).norm();
    const double travel = speed_ * std::max(0.0, t - t_k_);
    if (remaining <= 0.0 || travel >= remaining) {
      return {travel >= remaining ? aim_ : p_k_, Eigen::Vector3d::Zero()};
    }
    const Eigen::Vector3d heading = (aim_ - p_k_) / remaining;
    return {p_k_ + travel * heading, speed_ * heading};
  }

  MotionBound BoundOver(double, double t1) const override {
    // A straight line at `speed`, then at rest from the aimed-at point on: the stop is the only
    // velocity jump, of size `speed`, if it can happen by t1.
    const double remaining = (aim_ - p_k_).norm();
    const bool stops = speed_ * std::max(0.0, t1 - t_k_) >= remaining;
    return {speed_, 0.0, stops ? speed_ : 0.0, true};
  }

  bool IsStateful() const override { return true; }

  void Advance(double t, const LinkPoseSource& links) override {
    const Eigen::Isometry3d* X_BL = links.FindLinkPose(target_link_);
    if (X_BL == nullptr) {
      throw InputError("intruder: target link '" + target_link_ + "' is not a robot link");
    }
    if (t > t_k_) {
      p_k_ = Evaluate(t).p_BSo;
      t_k_ = t;
    }
    aim_ = X_BL->translation();
  }

  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<IntruderMotion>(*this);
  }

  MotionSpec Describe() const override {
    return {
        "intruder",
        {Vec("position", p0_), Text("target", target_link_), Num("speed", speed_), Num("t0", t0_)}};
  }

  void Validate(const std::string& name) const override {
    CheckFinite(name, "intruder start position", p_k_);
    if (target_link_.empty()) Fail(name, "intruder target link", "must not be empty");
    CheckFinite(name, "intruder speed", speed_);
    if (speed_ < 0.0) Fail(name, "intruder speed", "must be >= 0");
    CheckFinite(name, "intruder start time", t_k_);
  }

 private:
  std::string target_link_;
  double speed_;
  Eigen::Vector3d p0_;  // The start position and time, as built (Describe()).
  double t0_;
  double t_k_;           // Time of the last Advance() (or the start time).
  Eigen::Vector3d p_k_;  // Position at t_k_.
  Eigen::Vector3d aim_;  // The target link's position seen at the last Advance().
};

}  // namespace

std::unique_ptr<MotionLaw> MakeStaticMotion(const Eigen::Vector3d& p_BSo) {
  return std::make_unique<StaticMotion>(p_BSo);
}

std::unique_ptr<MotionLaw> MakeConstantVelocityMotion(const Eigen::Vector3d& p_BSo0,
                                                      const Eigen::Vector3d& v_BSo, double t0) {
  return std::make_unique<ConstantVelocityMotion>(p_BSo0, v_BSo, t0);
}

std::unique_ptr<MotionLaw> MakeLinearOscillation(const Eigen::Vector3d& p_BCentre,
                                                 const Eigen::Vector3d& axis_B, double amplitude,
                                                 double frequency, double phase) {
  return std::make_unique<LinearOscillation>(p_BCentre, axis_B, amplitude, frequency, phase);
}

std::unique_ptr<MotionLaw> MakeCircularMotion(const Eigen::Vector3d& p_BCentre,
                                              const Eigen::Vector3d& normal_B, double radius,
                                              double frequency, double phase) {
  return std::make_unique<CircularMotion>(p_BCentre, normal_B, radius, frequency, phase);
}

std::unique_ptr<MotionLaw> MakeWaypointMotion(std::vector<double> times,
                                              std::vector<Eigen::Vector3d> positions,
                                              WaypointInterpolation interpolation) {
  return std::make_unique<WaypointMotion>(std::move(times), std::move(positions), interpolation);
}

std::unique_ptr<MotionLaw> MakeIntruderMotion(const Eigen::Vector3d& p_BSo0,
                                              std::string target_link, double speed, double t0) {
  return std::make_unique<IntruderMotion>(p_BSo0, std::move(target_link), speed, t0);
}

SphereObstacle::SphereObstacle(std::string name, double radius, std::unique_ptr<MotionLaw> motion,
                               const Eigen::Vector4d& rgba)
    : name_(std::move(name)), radius_(radius), rgba_(rgba), motion_(std::move(motion)) {
  if (name_.empty()) throw InputError("obstacle: name must not be empty");
  if (!std::isfinite(radius_) || radius_ <= 0.0) {
    Fail(name_, "radius", "must be finite and > 0 (got " + std::to_string(radius_) + ")");
  }
  if (!rgba_.allFinite() || rgba_.minCoeff() < 0.0 || rgba_.maxCoeff() > 1.0) {
    Fail(name_, "rgba", "components must be in [0, 1]");
  }
  if (motion_ == nullptr) Fail(name_, "motion", "must not be null");
  motion_->Validate(name_);
}

SphereObstacle::SphereObstacle(const SphereObstacle& other)
    : name_(other.name_),
      radius_(other.radius_),
      rgba_(other.rgba_),
      motion_(other.motion_->Clone()) {}

SphereObstacle& SphereObstacle::operator=(const SphereObstacle& other) {
  if (this != &other) {
    name_ = other.name_;
    radius_ = other.radius_;
    rgba_ = other.rgba_;
    motion_ = other.motion_->Clone();
  }
  return *this;
}

}  // namespace reflex::world::collision
