#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "ik/errors.h"

namespace reflex::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Camera MakePreset(const std::string& name, const Eigen::Vector3d& direction,
                  const Eigen::Vector3d& up, const Framing& framing, int width, int height) {
  Camera camera;
  camera.name = name;
  camera.target_W = framing.center_W;
  // The sphere fits in the smaller of the vertical and horizontal half fields of view.
  const double tan_y = std::tan(0.5 * 45.0 * kPi / 180.0);
  const double tan_half = std::min(tan_y, tan_y * std::max(width, 1) / std::max(height, 1));
  const double distance = framing.radius / std::sin(std::atan(tan_half));
  camera.eye_W = framing.center_W + distance * direction.normalized();
  camera.up_W = up;
  camera.fov_y_deg = 45.0;
  camera.width = width;
  camera.height = height;
  return camera;
}

}  // namespace

std::vector<std::string> CameraPresetNames() { return {"front", "side", "top", "three_quarter"}; }

Framing FramePoints(const std::vector<Eigen::Vector3d>& points_W, double margin) {
  if (points_W.empty()) throw InputError("FramePoints: no points to frame");
  if (!(margin >= 0.0) || !std::isfinite(margin)) {
    throw InputError("FramePoints: the margin must be finite and >= 0, got " +
                     std::to_string(margin));
  }
  Eigen::Vector3d lo = points_W.front(), hi = points_W.front();
  for (const Eigen::Vector3d& p : points_W) {
    if (!p.allFinite()) throw InputError("FramePoints: a point is not finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Framing framing;
  framing.center_W = 0.5 * (lo + hi);
  framing.radius = std::max(0.05, 0.5 * (hi - lo).norm() + margin);
  return framing;
}

Camera CameraPreset(const std::string& name, const Framing& framing, int width, int height) {
  if (!framing.center_W.allFinite() || !(framing.radius > 0.0) || !std::isfinite(framing.radius)) {
    throw InputError("CameraPreset: the framing must have a finite centre and a finite radius > 0");
  }
  const Framing& target = framing;
  Camera camera;
  if (name == "front") {
    camera = MakePreset(name, Eigen::Vector3d(1.0, 0.0, 0.15), Eigen::Vector3d::UnitZ(), target,
                        width, height);
  } else if (name == "side") {
    camera = MakePreset(name, Eigen::Vector3d(0.0, 1.0, 0.15), Eigen::Vector3d::UnitZ(), target,
                        width, height);
  } else if (name == "top") {
    camera =
        MakePreset(name, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), target, width, height);
  } else if (name == "three_quarter") {
    camera = MakePreset(name, Eigen::Vector3d(1.0, -0.85, 0.7), Eigen::Vector3d::UnitZ(), target,
                        width, height);
  } else {
    std::ostringstream message;
    message << "CameraPreset: unknown camera preset '" << name << "'. Valid presets:";
    for (const std::string& valid : CameraPresetNames()) message << " " << valid;
    throw InputError(message.str());
  }
  ValidateCamera(camera);
  return camera;
}

void ValidateCamera(const Camera& camera) {
  const std::string where = "Camera '" + camera.name + "': ";
  if (!camera.eye_W.allFinite() || !camera.target_W.allFinite() || !camera.up_W.allFinite()) {
    throw InputError(where + "eye_W, target_W and up_W must be finite");
  }
  const Eigen::Vector3d view = camera.target_W - camera.eye_W;
  if (view.norm() < 1e-9) throw InputError(where + "eye_W and target_W must differ");
  if (camera.up_W.norm() < 1e-9 ||
      view.normalized().cross(camera.up_W.normalized()).norm() < 1e-6) {
    throw InputError(where + "up_W must be non-zero and not parallel to target_W - eye_W");
  }
  if (!(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0)) {
    throw InputError(where + "fov_y_deg must be in (0, 180), got " +
                     std::to_string(camera.fov_y_deg));
  }
  if (!(camera.near_m > 0.0 && camera.far_m > camera.near_m && std::isfinite(camera.far_m))) {
    throw InputError(where + "clip distances must satisfy 0 < near_m < far_m < inf");
  }
  if (camera.width < 1 || camera.width > kMaxImageSize || camera.height < 1 ||
      camera.height > kMaxImageSize) {
    throw InputError(
        where + "image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
        " is invalid; width and height must be in [1, " + std::to_string(kMaxImageSize) + "]");
  }
}

Eigen::Matrix4d ViewMatrix(const Camera& camera) {
  const Eigen::Vector3d f = (camera.target_W - camera.eye_W).normalized();
  const Eigen::Vector3d s = f.cross(camera.up_W).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = s.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(camera.eye_W);
  view(1, 3) = -u.dot(camera.eye_W);
  view(2, 3) = f.dot(camera.eye_W);
  return view;
}

Eigen::Matrix4d ProjectionMatrix(const Camera& camera) {
  const double aspect = static_cast<double>(camera.width) / camera.height;
  const double t = 1.0 / std::tan(0.5 * camera.fov_y_deg * kPi / 180.0);
  const double n = camera.near_m;
  const double f = camera.far_m;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = t / aspect;
  projection(1, 1) = t;
  projection(2, 2) = (f + n) / (n - f);
  projection(2, 3) = 2.0 * f * n / (n - f);
  projection(3, 2) = -1.0;
  return projection;
}

}  // namespace reflex::render
