#pragma once

// Robots for the collision tests: Baxter from the asset, and a small three-joint "wrist" that
// carries one primitive, so every primitive type can be put in any orientation.

#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "ik/chain_description.h"
#include "ik/kinematic_chain.h"
#include "world/collision/obstacles.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::world::testing {

inline constexpr double kPi = 3.14159265358979323846;

inline std::string BaxterUrdfPath() {
  return std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";
}

/// A robot base → j0 (z) → l0 → j1 (y) → l1 → j2 (x) → l2, with `primitive` on l2.
struct WristRobot {
  RobotModel model;
  ik::ChainDescription chain;
};

inline WristRobot MakeWristRobot(const Primitive& primitive) {
  WristRobot robot;
  const char* link_names[] = {"base", "l0", "l1", "l2"};
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitX()};
  const Eigen::Vector3d offsets[] = {Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0.05, 0, 0.2),
                                     Eigen::Vector3d(0.1, 0.02, 0.05)};
  robot.model.name = "wrist";
  robot.model.source = "test_robots.h";
  for (int i = 0; i < 4; ++i) {
    LinkModel link;
    link.name = link_names[i];
    if (i > 0) {
      link.parent_joint = "j" + std::to_string(i - 1);
      link.parent_joint_index = i - 1;
      link.parent_link_index = i - 1;
    }
    robot.model.links.push_back(link);
  }
  robot.model.links[3].collision.push_back(primitive);
  robot.chain.source = "test_robots.h";
  robot.chain.base_link = "base";
  robot.chain.tip_link = "l2";
  robot.chain.attached_links.push_back({"base", -1, Eigen::Isometry3d::Identity()});
  for (int i = 0; i < 3; ++i) {
    JointModel joint;
    joint.name = "j" + std::to_string(i);
    joint.type = JointModel::kRevolute;
    joint.parent_link = link_names[i];
    joint.child_link = link_names[i + 1];
    joint.parent_link_index = i;
    joint.child_link_index = i + 1;
    joint.X_PC.translation() = offsets[i];
    joint.axis_C = axes[i];
    joint.has_limits = true;
    joint.lower = -kPi;
    joint.upper = kPi;
    joint.velocity = 1.0;
    joint.effort = 1.0;
    robot.model.joints.push_back(joint);

    ik::JointDescription description;
    description.name = joint.name;
    description.child_link = joint.child_link;
    description.X_PJ = joint.X_PC;
    description.axis_J = axes[i];
    description.limits = {-kPi, kPi, 1.0, 1.0};
    robot.chain.joints.push_back(description);
    robot.chain.attached_links.push_back({joint.child_link, i, Eigen::Isometry3d::Identity()});
  }
  return robot;
}

/// A motion law the test moves by hand: it reads the position from a variable it points to.
class PointerMotion final : public collision::MotionLaw {
 public:
  explicit PointerMotion(const Eigen::Vector3d* p) : p_(p) {}
  collision::MotionState Evaluate(double) const override { return {*p_, Eigen::Vector3d::Zero()}; }
  std::unique_ptr<collision::MotionLaw> Clone() const override {
    return std::make_unique<PointerMotion>(*this);
  }
  /// A snapshot: the static law at the position it points to now.
  collision::MotionSpec Describe() const override {
    collision::MotionParam position;
    position.key = "position";
    position.numbers = {p_->x(), p_->y(), p_->z()};
    return {"static", {position}};
  }
  void Validate(const std::string&) const override {}

 private:
  const Eigen::Vector3d* p_;
};

}  // namespace reflex::world::testing
