#pragma once

/// @file
/// Pinhole cameras for the renderer: a free camera (eye, target, up, vertical field of view and
/// image size) and named presets that frame a region given by the caller (a sphere: e.g. the
/// robot and the hand's path, computed from the robot model and the run, see FramePoints).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace reflex::render {

/// A perspective camera looking from `eye` at `target`, in the world frame W (z up).
struct Camera {
  Eigen::Vector3d eye_W = Eigen::Vector3d(3.0, 0.0, 0.5);
  Eigen::Vector3d target_W = Eigen::Vector3d(0.0, 0.0, 0.0);
  /// Approximate up direction; it must not be parallel to target - eye.
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
  double fov_y_deg = 45.0;  ///< Vertical field of view, degrees, in (0, 180).
  int width = 640;          ///< Output image width in pixels, in [1, kMaxImageSize].
  int height = 480;         ///< Output image height in pixels, in [1, kMaxImageSize].
  double near_m = 0.05;     ///< Near clip distance, > 0.
  double far_m = 30.0;      ///< Far clip distance, > near_m.
  std::string name = "free";
};

/// Largest accepted output width or height, in pixels.
inline constexpr int kMaxImageSize = 4096;

/// What a preset camera must show: a sphere in W.
struct Framing {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  double radius = 1.0;  ///< [m], finite and > 0.
};

/// The sphere around the bounding box of `points_W` (its centre, half its diagonal) grown by
/// `margin` [m] (>= 0); a radius of at least 0.05 m.
/// @throws reflex::InputError if `points_W` is empty or holds a non-finite point, or margin < 0.
Framing FramePoints(const std::vector<Eigen::Vector3d>& points_W, double margin);

/// The names accepted by CameraPreset: "front", "side", "top", "three_quarter".
std::vector<std::string> CameraPresetNames();

/// A preset camera (45 degree vertical field of view) looking at the framing's centre from the
/// distance at which the sphere fits in the image's smaller field of view. Directions in W, whose
/// x is the robot's front and z up (the URDF convention; for Baxter's base the left arm is +y):
/// - "front": from +x (in front of the robot), looking back at it;
/// - "side": from +y (the robot's left), looking along -y;
/// - "top": from above, looking down, with the robot's +x pointing up in the image;
/// - "three_quarter": from the front right and above.
/// @throws reflex::InputError if `name` is not a preset (the message lists the valid names), the
/// framing is not finite with radius > 0, or the size is invalid (see ValidateCamera).
Camera CameraPreset(const std::string& name, const Framing& framing, int width = 640,
                    int height = 480);

/// Checks a camera: finite vectors, eye != target, up not parallel to the view direction,
/// 0 < fov_y_deg < 180, 0 < near_m < far_m, and 1 <= width, height <= kMaxImageSize.
/// @throws reflex::InputError naming the bad field.
void ValidateCamera(const Camera& camera);

/// The 4x4 view matrix (world to camera, OpenGL convention: camera looks along -z, y up).
Eigen::Matrix4d ViewMatrix(const Camera& camera);

/// The 4x4 OpenGL perspective projection matrix for the camera's fov, aspect and clip planes.
Eigen::Matrix4d ProjectionMatrix(const Camera& camera);

}  // namespace reflex::render
