#include "world/collision/obstacles.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "ik/errors.h"

namespace reflex::world {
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

class StaticMotion final : public MotionLaw {
 public:
  explicit StaticMotion(const Eigen::Vector3d& p) : p_(p) {}
  MotionState Evaluate(double) const override { return {p_, Eigen::Vector3d::Zero()}; }
  bool IsStatic() const override { return true; }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<StaticMotion>(*this);
  }
  void Validate(const std::string& name) const override { CheckFinite(name, "position", p_); }

 private:
  Eigen::Vector3d p_;
};

class ConstantVelocityMotion final : public MotionLaw {
 public:
  ConstantVelocityMotion(const Eigen::Vector3d& p0, const Eigen::Vector3d& v, double t0)
      : p0_(p0), v_(v), t0_(t0) {}
  MotionState Evaluate(double t) const override { return {p0_ + v_ * (t - t0_), v_}; }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<ConstantVelocityMotion>(*this);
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
      : centre_(centre), axis_(axis), amplitude_(amplitude), frequency_(frequency), phase_(phase) {
    if (axis_.norm() > 1e-12) axis_.normalize();
  }
  MotionState Evaluate(double t) const override {
    const double omega = kTwoPi * frequency_;
    const double theta = omega * t + phase_;
    return {centre_ + amplitude_ * std::sin(theta) * axis_,
            amplitude_ * omega * std::cos(theta) * axis_};
  }
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<LinearOscillation>(*this);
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
  double amplitude_, frequency_, phase_;
};

class CircularMotion final : public MotionLaw {
 public:
  CircularMotion(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius,
                 double frequency, double phase)
      : centre_(centre), normal_(normal), radius_(radius), frequency_(frequency), phase_(phase) {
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
  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<CircularMotion>(*this);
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

  std::unique_ptr<MotionLaw> Clone() const override {
    return std::make_unique<WaypointMotion>(*this);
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
      : target_link_(std::move(target_link)), speed_(speed), t_k_(t0), p_k_(p0), aim_(p0) {}

  MotionState Evaluate(double t) const override {
    const double remaining = (aim_ - p_k_).norm();
    const double travel = speed_ * std::max(0.0, t - t_k_);
    if (remaining <= 0.0 || travel >= remaining) {
      return {travel >= remaining ? aim_ : p_k_, Eigen::Vector3d::Zero()};
    }
    const Eigen::Vector3d heading = (aim_ - p_k_) / remaining;
    return {p_k_ + travel * heading, speed_ * heading};
  }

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

}  // namespace reflex::world
