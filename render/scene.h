#pragma once

/// @file
/// A controller-agnostic description of what to draw: posed primitives, polylines, line segments,
/// a floor grid and a caption. It holds Eigen types only and knows nothing about the IK
/// controller or the engine; whoever owns a world state fills a Scene and hands it to a
/// Renderer (renderer.h), in the spirit of MuJoCo's mjv/mjr split and Drake's RenderEngine, which
/// also receives poses only.
///
/// Frames: W is the world (render) frame, z up: the robot's root link frame in Reflex's scenes.
/// The floor's height comes from the robot model (FloorUnder: the lowest point of the robot's
/// base, e.g. z = -0.925 under Baxter's pedestal, whose `base` is about 0.93 m up, and z = 0 for
/// the Panda's panda_link0).

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "render/camera.h"
#include "world/robot_model.h"

namespace reflex::render {

/// An RGBA colour with components in [0, 1]; alpha < 1 draws the item translucent.
using Rgba = Eigen::Vector4d;

/// One solid primitive, posed in the world.
///
/// The shape is centred on the origin of its frame G (pose X_WG). Cylinders and capsules run
/// along G's z axis; the size convention is that of world::Primitive.
struct Shape {
  enum Type { kSphere, kBox, kCylinder, kCapsule };

  Type type = kSphere;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  /// Sphere: (radius, -, -). Box: full edge lengths (x, y, z). Cylinder and capsule:
  /// (radius, length, -), the capsule's length being that of its segment without the caps.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Rgba rgba = Rgba(0.7, 0.7, 0.7, 1.0);
  std::string name;  ///< Free-form label (for debugging); not drawn.
};

/// A connected sequence of points drawn as a line strip (e.g. a reference or an actual hand
/// path), unlit, on top of the depth-tested scene.
struct Polyline {
  std::vector<Eigen::Vector3d> points_W;
  Rgba rgba = Rgba(0.1, 0.4, 0.9, 1.0);
  double width_px = 2.0;  ///< Line width in output-image pixels.
};

/// One straight segment from p0 to p1 (e.g. a closest-point pair), unlit and depth tested.
struct LineSegment {
  Eigen::Vector3d p0_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p1_W = Eigen::Vector3d::Zero();
  Rgba rgba = Rgba(0.0, 0.0, 0.0, 1.0);
  double width_px = 2.0;  ///< Line width in output-image pixels.
};

/// The floor: a light plane at height `z` with a square grid of lines on it.
struct FloorGrid {
  bool enabled = true;
  double z = 0.0;            ///< Height of the floor in W (see FloorUnder).
  double half_extent = 4.0;  ///< The grid covers [-half_extent, half_extent]^2 around (cx, cy).
  double spacing = 0.25;     ///< Distance between grid lines, m.
  int major_every = 4;       ///< Every n-th line is drawn darker.
  Eigen::Vector2d center = Eigen::Vector2d(0.0, 0.0);
  Rgba plane_rgba = Rgba(0.86, 0.86, 0.84, 1.0);
  Rgba line_rgba = Rgba(0.70, 0.70, 0.68, 1.0);
  Rgba major_line_rgba = Rgba(0.55, 0.55, 0.53, 1.0);
};

/// Everything a Renderer draws for one frame.
struct Scene {
  std::vector<Shape> shapes;
  std::vector<Polyline> polylines;
  std::vector<LineSegment> segments;
  FloorGrid floor;
  /// Lines of UTF-8 text drawn in the top-left corner of the image (RenderOptions::caption_px;
  /// any character DejaVu Sans has, e.g. "α ≥ 5000", "45°", "µs"; one it lacks is drawn as a
  /// box). A line wider than the image is wrapped.
  std::vector<std::string> caption;
};

/// The floor under a robot: at the lowest point of the geometry (visual and collision) of its base,
/// the root link and every link fixed to it through fixed joints only, centred under the root;
/// at the root's origin if that base has no geometry. The other fields keep their defaults.
/// @throws reflex::InputError if X_WL.size() != model.links.size().
FloorGrid FloorUnder(const world::RobotModel& model, const std::vector<Eigen::Isometry3d>& X_WL);

/// The lowest z in W of a primitive of a link posed at X_WL (a sphere, box, cylinder or capsule).
double LowestPoint(const world::Primitive& primitive, const Eigen::Isometry3d& X_WL);

/// The framing of every shape of `scene` (a ball around each: its bounding radius) and of the
/// floor's point under the grid's centre when the floor is enabled, grown by `margin` [m]; see
/// FramePoints (camera.h). An empty scene frames the origin.
Framing FrameScene(const Scene& scene, double margin);

/// Appends a sphere of `radius` centred at p_W.
void AddSphere(const Eigen::Vector3d& p_W, double radius, const Rgba& rgba, Scene* scene,
               const std::string& name = "");

/// Appends the visual geometry of `model` at the link poses `X_WL` (indexed like model.links,
/// e.g. from world::ComputeLinkPoses, whose root frame is then W). Every visual primitive
/// becomes one Shape with pose X_WL * X_LG and the primitive's colour; `alpha_scale`
/// multiplies every alpha (use < 1 for a ghost robot).
/// @throws reflex::InputError if X_WL.size() != model.links.size() or `scene` is null.
void AddRobot(const world::RobotModel& model, const std::vector<Eigen::Isometry3d>& X_WL,
              Scene* scene, double alpha_scale = 1.0);

/// Appends an obstacle sphere and, optionally, translucent shells at the influence distance d_i
/// and the safety distance d_s around it (radius + d). A distance <= 0 draws no shell.
void AddObstacle(const Eigen::Vector3d& p_W, double radius, Scene* scene, double d_i = 0.0,
                 double d_s = 0.0, const Rgba& rgba = Rgba(0.95, 0.65, 0.1, 1.0));

}  // namespace reflex::render
