#include "render/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ik/errors.h"

namespace reflex::render {
namespace {

Shape::Type ToShapeType(world::Primitive::Type type) {
  switch (type) {
    case world::Primitive::kSphere:
      return Shape::kSphere;
    case world::Primitive::kBox:
      return Shape::kBox;
    case world::Primitive::kCylinder:
      return Shape::kCylinder;
    case world::Primitive::kCapsule:
      return Shape::kCapsule;
  }
  return Shape::kSphere;
}

}  // namespace

void AddSphere(const Eigen::Vector3d& p_W, double radius, const Rgba& rgba, Scene* scene,
               const std::string& name) {
  if (scene == nullptr) throw InputError("AddSphere: scene must not be null");
  Shape shape;
  shape.type = Shape::kSphere;
  shape.X_WG = Eigen::Isometry3d::Identity();
  shape.X_WG.translation() = p_W;
  shape.size = Eigen::Vector3d(radius, 0.0, 0.0);
  shape.rgba = rgba;
  shape.name = name;
  scene->shapes.push_back(shape);
}

void AddRobot(const world::RobotModel& model, const std::vector<Eigen::Isometry3d>& X_WL,
              Scene* scene, double alpha_scale) {
  if (scene == nullptr) throw InputError("AddRobot: scene must not be null");
  if (X_WL.size() != model.links.size()) {
    throw InputError("AddRobot: X_WL has " + std::to_string(X_WL.size()) +
                     " poses but the model '" + model.name + "' has " +
                     std::to_string(model.links.size()) + " links");
  }
  for (size_t i = 0; i < model.links.size(); ++i) {
    for (const world::Primitive& visual : model.links[i].visual) {
      Shape shape;
      shape.type = ToShapeType(visual.type);
      shape.X_WG = X_WL[i] * visual.X_LG;
      shape.size = visual.size;
      shape.rgba = visual.rgba;
      shape.rgba(3) *= alpha_scale;
      shape.name = model.links[i].name + (visual.name.empty() ? "" : "/" + visual.name);
      scene->shapes.push_back(shape);
    }
  }
}

double LowestPoint(const world::Primitive& primitive, const Eigen::Isometry3d& X_WL) {
  const Eigen::Isometry3d X_WG = X_WL * primitive.X_LG;
  const Eigen::Matrix3d& R = X_WG.linear();
  const double z = X_WG.translation().z();
  const Eigen::Vector3d& s = primitive.size;
  const double axis_z = std::min(1.0, std::abs(R(2, 2)));  // |z component of G's z axis|
  switch (primitive.type) {
    case world::Primitive::kSphere:
      return z - s(0);
    case world::Primitive::kBox:
      return z -
             0.5 * (std::abs(R(2, 0)) * s(0) + std::abs(R(2, 1)) * s(1) + std::abs(R(2, 2)) * s(2));
    case world::Primitive::kCylinder:
      return z - 0.5 * axis_z * s(1) - s(0) * std::sqrt(1.0 - axis_z * axis_z);
    case world::Primitive::kCapsule:
      return z - 0.5 * axis_z * s(1) - s(0);
  }
  return z;
}

FloorGrid FloorUnder(const world::RobotModel& model, const std::vector<Eigen::Isometry3d>& X_WL) {
  if (X_WL.size() != model.links.size() || model.links.empty()) {
    throw InputError("FloorUnder: X_WL has " + std::to_string(X_WL.size()) +
                     " poses but the model '" + model.name + "' has " +
                     std::to_string(model.links.size()) + " links");
  }
  FloorGrid floor;
  floor.center = X_WL[0].translation().head<2>();
  double lowest = std::numeric_limits<double>::infinity();
  // The base: the root and the links fixed to it (links are sorted parents first).
  std::vector<char> base;
  base.reserve(model.links.size());
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    const world::LinkModel& link = model.links[i];
    const int parent = link.parent_link_index;
    base.push_back(i == 0 ||
                   (parent >= 0 && base[parent] != 0 &&
                    model.joints[link.parent_joint_index].type == world::JointModel::kFixed));
    if (!base[i]) continue;
    for (const auto* list : {&link.visual, &link.collision}) {
      for (const world::Primitive& p : *list) lowest = std::min(lowest, LowestPoint(p, X_WL[i]));
    }
  }
  floor.z = std::isfinite(lowest) ? lowest : X_WL[0].translation().z();
  return floor;
}

Framing FrameScene(const Scene& scene, double margin) {
  std::vector<Eigen::Vector3d> points;
  for (const Shape& shape : scene.shapes) {
    const double r = shape.type == Shape::kBox      ? 0.5 * shape.size.norm()
                     : shape.type == Shape::kSphere ? shape.size(0)
                                                    : shape.size(0) + 0.5 * shape.size(1);
    for (int axis = 0; axis < 3; ++axis) {
      points.push_back(shape.X_WG.translation() + r * Eigen::Vector3d::Unit(axis));
      points.push_back(shape.X_WG.translation() - r * Eigen::Vector3d::Unit(axis));
    }
  }
  if (scene.floor.enabled) {
    points.push_back(
        Eigen::Vector3d(scene.floor.center.x(), scene.floor.center.y(), scene.floor.z));
  }
  if (points.empty()) points.push_back(Eigen::Vector3d::Zero());
  return FramePoints(points, margin);
}

void AddObstacle(const Eigen::Vector3d& p_W, double radius, Scene* scene, double d_i, double d_s,
                 const Rgba& rgba) {
  AddSphere(p_W, radius, rgba, scene, "obstacle");
  if (d_s > 0.0) AddSphere(p_W, radius + d_s, Rgba(0.9, 0.15, 0.1, 0.28), scene, "d_s shell");
  if (d_i > 0.0) AddSphere(p_W, radius + d_i, Rgba(0.2, 0.5, 0.95, 0.16), scene, "d_i shell");
}

}  // namespace reflex::render
