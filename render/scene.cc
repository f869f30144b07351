#include "render/scene.h"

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

void AddObstacle(const Eigen::Vector3d& p_W, double radius, Scene* scene, double d_i, double d_s,
                 const Rgba& rgba) {
  AddSphere(p_W, radius, rgba, scene, "obstacle");
  if (d_s > 0.0) AddSphere(p_W, radius + d_s, Rgba(0.9, 0.15, 0.1, 0.28), scene, "d_s shell");
  if (d_i > 0.0) AddSphere(p_W, radius + d_i, Rgba(0.2, 0.5, 0.95, 0.16), scene, "d_i shell");
}

}  // namespace reflex::render
