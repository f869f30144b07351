#include "scenarios/frames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "render/camera.h"
#include "world/robot_model.h"

namespace reflex::scenarios {
namespace {

// Green far away, amber near d_i, red at d_s.
render::Rgba DistanceColour(double d, double d_s, double d_i) {
  const double u = std::clamp((d - d_s) / (d_i - d_s), 0.0, 1.0);
  return render::Rgba(1.0 - 0.8 * u, 0.25 + 0.6 * u, 0.15, 1.0);
}

// Whether shape i of `a` and `b` is the same shape posed more than 5 mm apart (a robot link
// that moved); obstacles and their shells never count.
bool Moved(const render::Scene& a, const render::Scene& b, std::size_t i) {
  if (i >= b.shapes.size() || a.shapes[i].name != b.shapes[i].name) return false;
  const std::string& name = a.shapes[i].name;
  if (name == "obstacle" || name.find("shell") != std::string::npos) return false;
  return (a.shapes[i].X_WG.translation() - b.shapes[i].X_WG.translation()).norm() > 5e-3;
}

bool IsObstacle(const render::Shape& s) {
  return s.name == "obstacle" || s.name.find("shell") != std::string::npos;
}

}  // namespace

render::Camera ComparisonCamera(const render::Scene& a, const render::Scene& b, int width,
                                int height) {
  std::vector<Eigen::Vector3d> points, moves;
  for (std::size_t i = 0; i < a.shapes.size(); ++i) {
    if (!Moved(a, b, i)) continue;
    const Eigen::Vector3d pa = a.shapes[i].X_WG.translation(), pb = b.shapes[i].X_WG.translation();
    points.push_back(pa);
    points.push_back(pb);
    moves.push_back(pb - pa);
  }
  if (points.empty()) {
    for (const render::Shape& s : a.shapes) {
      if (!IsObstacle(s)) points.push_back(s.X_WG.translation());
    }
  }
  render::Camera camera = render::CameraPreset("three_quarter", render::Framing(), width, height);
  if (points.empty()) return camera;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm() + 0.45;
  // From the eye towards the scene: the robot faces +x, its left arm is on +y.
  const Eigen::Vector3d directions[] = {
      Eigen::Vector3d(1.0, 0.0, 0.25), Eigen::Vector3d(0.0, 1.0, 0.25),
      Eigen::Vector3d(1.0, 1.0, 0.5),  Eigen::Vector3d(1.0, 0.0, 1.0),
      Eigen::Vector3d(0.0, 1.0, 1.0),  Eigen::Vector3d(1.0, -0.6, 0.5),
  };
  Eigen::Vector3d view = directions[2].normalized();
  double best = -1.0;
  for (const Eigen::Vector3d& d : directions) {  // ties: the first (front) wins
    const Eigen::Vector3d u = d.normalized();
    double across = 0.0;  // the squared displacements across the image, summed over the shapes
    for (const Eigen::Vector3d& m : moves) across += (m - m.dot(u) * u).squaredNorm();
    if (across > best * (1.0 + 1e-6) + 1e-12) {
      best = across;
      view = u;
    }
  }
  const double half_fov = 0.5 * camera.fov_y_deg * M_PI / 180.0;
  camera.target_W = centre;
  camera.eye_W = centre + view * (radius / std::tan(half_fov));
  camera.name = "comparison";
  return camera;
}

render::Scene GhostOverlay(const render::Scene& solid, const render::Scene& ghost) {
  render::Scene out = solid;
  for (std::size_t i = 0; i < ghost.shapes.size(); ++i) {
    if (i >= solid.shapes.size() || !Moved(solid, ghost, i)) continue;
    render::Shape s = ghost.shapes[i];
    s.rgba = render::Rgba(0.25, 0.45, 0.95, 0.38);
    s.name += " (ghost)";
    out.shapes.push_back(s);
  }
  return out;
}

std::string RunInWords(const engine::Scenario& sc) {
  char alpha[48];
  std::snprintf(alpha, sizeof(alpha), "α = %g", sc.controller.alpha);
  std::string words = sc.name + ": " + alpha;
  if (sc.controller.epsilon != 0.0) words += ", second order";
  if (sc.controller.relaxation.enabled) words += ", relaxed";
  if (!sc.obstacles.empty()) {
    words += sc.obstacle_avoidance ? ", with the distance constraint"
                                   : ", without the distance constraint";
  }
  if (sc.self_collision) words += ", self-collision rows";
  return words + ", " + sc.preset + " preset";
}

std::string Caption(const engine::Simulator& sim, int k) {
  const engine::TickRecord& t = sim.result().ticks[k];
  double d = std::numeric_limits<double>::infinity();
  if (t.num_obstacles > 0) d = t.min_distance;  // Of all obstacles, recorded or not.
  char line[256];
  if (std::isfinite(d)) {
    std::snprintf(line, sizeof(line), "t = %.2f s   m/mₘₐₓ = %.3f   min distance = %.3f m", t.t,
                  t.diagnostics.m_normalised, d);
  } else {
    std::snprintf(line, sizeof(line), "t = %.2f s   m/mₘₐₓ = %.3f", t.t,
                  t.diagnostics.m_normalised);
  }
  return line;
}

render::Scene BuildScene(const engine::Simulator& sim, int k, const std::string& caption) {
  const engine::Scenario& sc = sim.scenario();
  const world::RobotModel& model = sim.model();
  const engine::SimulationResult& r = sim.result();
  const engine::TickRecord& t = r.ticks[k];
  render::Scene scene;
  std::map<std::string, double> joints = sc.fixed_joints;
  const ik::ChainDescription& chain = sim.chain().description();
  for (int i = 0; i < sim.chain().num_joints(); ++i) joints[chain.joints[i].name] = t.q[i];
  const std::vector<Eigen::Isometry3d> X_WL = world::ComputeLinkPoses(model, joints);
  render::AddRobot(model, X_WL, &scene);
  scene.floor = render::FloorUnder(model, X_WL);
  const double d_i = sim.controller().options().influence_distance;
  const double d_s = sim.controller().options().security_distance;
  for (int o = 0; o < t.num_obstacles; ++o) {
    const int index = t.obstacles[o].index;  // Slot o holds obstacle `index` (the nearest ones).
    const world::collision::SphereObstacle& obstacle = sim.world().obstacle(index);
    const Eigen::Vector4d& c = obstacle.rgba();
    render::AddObstacle(t.obstacles[o].p_BSo, obstacle.radius(), &scene,
                        sc.output.show_shells ? d_i : 0.0, sc.output.show_shells ? d_s : 0.0,
                        render::Rgba(c[0], c[1], c[2], c[3]));
    // The obstacle's own path so far.
    render::Polyline trail;
    for (int j = 0; j <= k; j += 2) {
      const engine::TickRecord& tj = r.ticks[j];
      for (int p = 0; p < tj.num_obstacles; ++p) {
        if (tj.obstacles[p].index == index) trail.points_W.push_back(tj.obstacles[p].p_BSo);
      }
    }
    trail.rgba = render::Rgba(c[0], c[1], c[2], 0.8);
    trail.width_px = 1.5;
    if (trail.points_W.size() >= 2) scene.polylines.push_back(trail);
  }
  // Reference (whole) and actual (so far) hand paths.
  render::Polyline ref, actual;
  ref.rgba = render::Rgba(0.1, 0.35, 0.95, 1.0);
  actual.rgba = render::Rgba(0.95, 0.2, 0.6, 1.0);
  for (std::size_t j = 0; j < r.ticks.size(); j += 2) ref.points_W.push_back(r.ticks[j].p_ref);
  for (int j = 0; j <= k; j += 2) actual.points_W.push_back(r.ticks[j].p_hand);
  if (ref.points_W.size() >= 2) scene.polylines.push_back(ref);
  if (actual.points_W.size() >= 2) scene.polylines.push_back(actual);
  // The closest-point segment of each obstacle within 2 d_i, coloured by its distance.
  for (int o = 0; o < t.num_obstacles; ++o) {
    const engine::ObstacleSample& s = t.obstacles[o];
    if (!(s.distance < 2.0 * d_i) || s.distance <= 0.0) continue;
    render::LineSegment segment;
    segment.p0_W = s.p_obstacle;
    segment.p1_W = s.p_link;
    segment.rgba = DistanceColour(s.distance, d_s, d_i);
    segment.width_px = 3.0;
    scene.segments.push_back(segment);
  }
  scene.caption.push_back(RunInWords(sc));
  scene.caption.push_back(caption);
  return scene;
}

std::vector<Frame> KeyFrames(const engine::Simulator& sim) {
  const engine::SimulationResult& r = sim.result();
  const int last = static_cast<int>(r.ticks.size()) - 1;
  std::vector<Frame> frames;
  if (last < 0) return frames;
  const engine::OutputSpec& out = sim.scenario().output;
  auto time_of = [&](int k) { return r.ticks[k].t; };
  char what[128];
  if (out.key_frames) {
    frames.push_back({"frame_start", "start (t = 0 s)", 0});
    std::snprintf(what, sizeof(what), "end (t = %.2f s)", time_of(last));
    frames.push_back({"frame_end", what, last});
    if (r.ticks[0].num_obstacles > 0) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= last; ++k) {
        for (int o = 0; o < r.ticks[k].num_obstacles; ++o) {
          if (r.ticks[k].obstacles[o].distance < best_d) {
            best_d = r.ticks[k].obstacles[o].distance;
            best = k;
          }
        }
      }
      std::snprintf(what, sizeof(what), "minimum distance %.3f m (t = %.2f s)", best_d,
                    time_of(best));
      frames.push_back({"frame_min_distance", what, best});
    }
    if (sim.scenario().self_collision ||
        r.min_self_distance < sim.controller().options().security_distance) {
      int closest = 0;
      for (int k = 0; k <= last; ++k) {
        if (r.ticks[k].self_distance < r.ticks[closest].self_distance) closest = k;
      }
      std::snprintf(what, sizeof(what), "closest to its own body %.3f m (t = %.2f s)",
                    r.ticks[closest].self_distance, time_of(closest));
      frames.push_back({"frame_min_self_distance", what, closest});
    }
    int best = 0;
    for (int k = 0; k <= last; ++k) {
      if (r.ticks[k].diagnostics.m_normalised < r.ticks[best].diagnostics.m_normalised) best = k;
    }
    std::snprintf(what, sizeof(what), "minimum m/m_max %.3f (t = %.2f s)",
                  r.ticks[best].diagnostics.m_normalised, time_of(best));
    frames.push_back({"frame_min_m", what, best});
  }
  const double dt = sim.controller().options().dt;
  for (double t : out.frame_times) {
    const int k = std::clamp(static_cast<int>(std::llround(t / dt)), 0, last);
    char name[64];
    std::snprintf(name, sizeof(name), "frame_t%.2f", t);
    std::snprintf(what, sizeof(what), "t = %.2f s", time_of(k));
    frames.push_back({name, what, k});
  }
  return frames;
}

render::Framing RunFraming(const engine::Simulator& sim) {
  const engine::Scenario& sc = sim.scenario();
  const world::RobotModel& model = sim.model();
  const engine::SimulationResult& r = sim.result();
  const ik::ChainDescription& chain = sim.chain().description();
  std::vector<Eigen::Vector3d> points;
  const auto add_ball = [&points](const Eigen::Vector3d& c, double radius) {
    for (int axis = 0; axis < 3; ++axis) {
      points.push_back(c + radius * Eigen::Vector3d::Unit(axis));
      points.push_back(c - radius * Eigen::Vector3d::Unit(axis));
    }
  };
  const int last = static_cast<int>(r.ticks.size()) - 1;
  for (int k : {0, std::max(0, last)}) {
    std::map<std::string, double> joints = sc.fixed_joints;
    for (int i = 0; i < sim.chain().num_joints(); ++i) {
      joints[chain.joints[i].name] = last >= 0 ? r.ticks[k].q[i] : sc.q0[i];
    }
    const std::vector<Eigen::Isometry3d> X_WL = world::ComputeLinkPoses(model, joints);
    for (const ik::AttachedLink& attached : chain.attached_links) {
      const int l = model.FindLink(attached.name);
      if (l < 0) continue;
      for (const world::Primitive& p : model.links[l].visual) {
        // A ball around the primitive: its half-diagonal bounds every shape type.
        const double half = p.type == world::Primitive::kBox      ? 0.5 * p.size.norm()
                            : p.type == world::Primitive::kSphere ? p.size(0)
                                                                  : p.size(0) + 0.5 * p.size(1);
        add_ball(X_WL[l] * p.X_LG.translation(), half);
      }
      points.push_back(X_WL[l].translation());
    }
  }
  for (const engine::TickRecord& t : r.ticks) {
    points.push_back(t.p_ref);
    for (int o = 0; o < t.num_obstacles; ++o) {
      const engine::ObstacleSample& s = t.obstacles[o];
      if (s.distance < sim.controller().options().influence_distance) {
        add_ball(s.p_BSo, sim.world().obstacle(s.index).radius());
      }
    }
  }
  return render::FramePoints(points, 0.1);
}

render::Image RenderTick(render::Renderer* renderer, const engine::Simulator& sim, int k, int width,
                         int height, const std::string& caption) {
  const render::Camera camera =
      render::CameraPreset(sim.scenario().output.camera, RunFraming(sim), width, height);
  return renderer->Render(BuildScene(sim, k, caption), camera);
}

render::Image SideBySide(const std::vector<render::Image>& images, int gap) {
  int width = 0, height = 0;
  for (const render::Image& i : images) {
    width += i.width;
    height = std::max(height, i.height);
  }
  width += gap * std::max(0, static_cast<int>(images.size()) - 1);
  render::Image out(width, height);
  std::fill(out.rgba.begin(), out.rgba.end(), 255);
  int x0 = 0;
  for (const render::Image& i : images) {
    for (int y = 0; y < i.height; ++y) {
      std::copy(i.pixel(0, y), i.pixel(0, y) + 4 * i.width, out.pixel(x0, y));
    }
    x0 += i.width + gap;
  }
  return out;
}

}  // namespace reflex::scenarios
