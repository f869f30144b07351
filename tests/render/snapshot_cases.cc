#include "tests/render/snapshot_cases.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "world/urdf_loader.h"

namespace reflex::render::testing {
namespace {

const char* const kLeftArmJoints[7] = {"left_s0", "left_s1", "left_e0", "left_e1",
                                       "left_w0", "left_w1", "left_w2"};

SnapshotCase MakeCase(const std::string& name, Scene scene, const std::string& preset) {
  SnapshotCase snapshot;
  snapshot.name = name + "_" + preset;
  snapshot.scene = std::move(scene);
  snapshot.camera = CameraPreset(preset, BaxterSnapshotFraming(), kSnapshotWidth, kSnapshotHeight);
  return snapshot;
}

// Green when far (>= d_i), through yellow, to red at d_s and below.
Rgba DistanceColour(double distance, double d_s, double d_i) {
  const double t = std::clamp((distance - d_s) / (d_i - d_s), 0.0, 1.0);
  return Rgba(t < 0.5 ? 1.0 : 2.0 * (1.0 - t), t < 0.5 ? 2.0 * t : 1.0, 0.0, 1.0);
}

}  // namespace

Framing BaxterSnapshotFraming() {
  // The goldens were drawn with this framing: Baxter's left-arm workspace and the robot, seen
  // from 3.6 m with the 45 degree field of view (at 4:3 the sphere's radius is 3.6 sin 22.5°).
  Framing framing;
  framing.center_W = Eigen::Vector3d(0.4, 0.35, 0.0);
  framing.radius = 3.6 * std::sin(22.5 * 3.14159265358979323846 / 180.0);
  return framing;
}

world::RobotModel LoadBaxter() {
  return world::LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
}

std::vector<double> NeutralLeftArm() { return {0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0}; }

Scene BaxterScene(const world::RobotModel& model, const std::vector<double>& q_left) {
  std::map<std::string, double> joints;
  for (size_t i = 0; i < 7 && i < q_left.size(); ++i) joints[kLeftArmJoints[i]] = q_left[i];
  Scene scene;
  AddRobot(model, world::ComputeLinkPoses(model, joints), &scene);
  scene.floor.z =
      -0.93;  // As the goldens were drawn (FloorUnder gives -0.925, the pedestal's foot).
  scene.floor.center = Eigen::Vector2d(0.3, 0.3);
  return scene;
}

std::vector<SnapshotCase> MakeSnapshotCases(const world::RobotModel& model) {
  std::vector<SnapshotCase> cases;
  const std::vector<std::string> presets = CameraPresetNames();
  for (const std::string& preset : presets) {
    Scene scene = BaxterScene(model, std::vector<double>(7, 0.0));
    scene.caption = {"Baxter, zero pose", "camera: " + preset};
    cases.push_back(MakeCase("zero", std::move(scene), preset));
  }
  for (const std::string& preset : presets) {
    Scene scene = BaxterScene(model, NeutralLeftArm());
    scene.caption = {"Baxter, neutral pose", "camera: " + preset};
    cases.push_back(MakeCase("neutral", std::move(scene), preset));
  }

  // Obstacles near the neutral hand (0.634, 0.829, 0.219), with shells at d_s and d_i, a circular
  // reference path of the hand, an "actual" path that lags it, and closest-point segments.
  Scene scene = BaxterScene(model, NeutralLeftArm());
  const double d_s = 0.05;
  const double d_i = 0.15;
  const Eigen::Vector3d hand(0.633928, 0.828931, 0.219351);
  const std::vector<std::pair<Eigen::Vector3d, double>> obstacles = {
      {Eigen::Vector3d(0.76, 0.64, 0.08), 0.07}, {Eigen::Vector3d(0.55, 1.2, 0.45), 0.05}};
  for (const auto& [center, radius] : obstacles) AddObstacle(center, radius, &scene, d_i, d_s);
  Polyline reference;
  reference.rgba = Rgba(0.1, 0.35, 0.95, 1.0);
  reference.width_px = 2.0;
  Polyline actual;
  actual.rgba = Rgba(0.05, 0.65, 0.2, 1.0);
  actual.width_px = 2.0;
  constexpr int kSamples = 64;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = 2.0 * 3.14159265358979323846 * i / kSamples;
    reference.points_W.push_back(hand + 0.18 * Eigen::Vector3d(std::cos(s), 0.0, std::sin(s)));
    const double lag = s - 0.25;
    const double r = 0.18 * (1.0 - 0.25 * std::exp(-s));
    actual.points_W.push_back(hand + r * Eigen::Vector3d(std::cos(lag), 0.02, std::sin(lag)));
  }
  scene.polylines = {reference, actual};
  for (const auto& [center, radius] : obstacles) {
    const Eigen::Vector3d direction = (hand - center).normalized();
    LineSegment segment;
    segment.p0_W = center + radius * direction;
    segment.p1_W = hand;
    const double distance = (hand - center).norm() - radius;
    segment.rgba = DistanceColour(distance, d_s, d_i);
    segment.width_px = 2.0;
    scene.segments.push_back(segment);
  }
  scene.caption = {"Neutral pose, 2 obstacles", "shells: d_s = 0.05 m, d_i = 0.15 m",
                   "blue: reference path, green: actual"};
  cases.push_back(MakeCase("obstacles", std::move(scene), "three_quarter"));
  return cases;
}

Scene DisplaceLink(const Scene& scene, const std::string& link, const Eigen::Vector3d& p_W) {
  Scene moved = scene;
  for (Shape& shape : moved.shapes) {
    if (shape.name.rfind(link + "/", 0) == 0) shape.X_WG.pretranslate(p_W);
  }
  return moved;
}

Scene RecolourLink(const Scene& scene, const std::string& link, const Rgba& rgba) {
  Scene recoloured = scene;
  for (Shape& shape : recoloured.shapes) {
    if (shape.name.rfind(link + "/", 0) == 0) shape.rgba = rgba;
  }
  return recoloured;
}

std::string GoldenDir() { return REFLEX_SNAPSHOT_DIR; }
std::string FailureOutputDir() { return REFLEX_SNAPSHOT_OUT_DIR; }

}  // namespace reflex::render::testing
