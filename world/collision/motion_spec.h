#pragma once

/// @file
/// A motion law as plain data: its registered name and its parameters (MotionSpec). The scenario
/// files are read into it (scenarios/loader/registry.h), `reflex run --dump-config` writes it
/// back, world::collision::BuildMotionLaw() (world/collision/motion_registry.h) turns it into a
/// live world::collision::MotionLaw, and every law describes itself as one (MotionLaw::Describe()).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace reflex::world::collision {

/// One parameter of a motion law: numbers (one for a scalar, three for a vector, any count for a
/// list of times), a text (a link name, an interpolation) or a list of points.
struct MotionParam {
  std::string key;
  std::vector<double> numbers;
  std::string text;
  std::vector<Eigen::Vector3d> points;
  bool operator==(const MotionParam& o) const {
    return key == o.key && numbers == o.numbers && text == o.text && points == o.points;
  }
};

/// A motion law by name and parameters: every parameter of the law, defaults filled, in the order
/// of its registry entry (world/collision/motion_registry.h).
struct MotionSpec {
  std::string type;
  std::vector<MotionParam> params;
  const MotionParam* Find(const std::string& key) const {
    for (const MotionParam& p : params) {
      if (p.key == key) return &p;
    }
    return nullptr;
  }
  bool operator==(const MotionSpec& o) const { return type == o.type && params == o.params; }
  bool operator!=(const MotionSpec& o) const { return !(*this == o); }
};

}  // namespace reflex::world::collision
