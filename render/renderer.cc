#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <GL/gl.h>
#include <GL/osmesa.h>

#include "ik/errors.h"
#include "render/text.h"

namespace reflex::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Fixed tessellation (never adapted to the view, so output is reproducible).
constexpr int kRoundSlices = 48;   // Around the axis of spheres, cylinders and capsules.
constexpr int kSphereStacks = 24;  // Pole to pole (a hemisphere gets half).

// An indexed triangle mesh with per-vertex normals, drawn through client vertex arrays.
struct Mesh {
  std::vector<GLfloat> positions;  // x, y, z per vertex.
  std::vector<GLfloat> normals;    // x, y, z per vertex.
  std::vector<GLuint> indices;     // Counter-clockwise triangles seen from outside.

  GLuint AddVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const GLuint index = static_cast<GLuint>(positions.size() / 3);
    for (int i = 0; i < 3; ++i) {
      positions.push_back(static_cast<GLfloat>(p(i)));
      normals.push_back(static_cast<GLfloat>(n(i)));
    }
    return index;
  }
  void AddTriangle(GLuint a, GLuint b, GLuint c) {
    indices.push_back(a);
    indices.push_back(b);
    indices.push_back(c);
  }
  void Draw() const {
    glVertexPointer(3, GL_FLOAT, 0, positions.data());
    glNormalPointer(GL_FLOAT, 0, normals.data());
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(indices.size()), GL_UNSIGNED_INT,
                   indices.data());
  }
};

// The part of the unit sphere with polar angle in [theta0, theta1] (0 = +z pole), shifted by
// z_offset along z (used for capsule caps, whose centres sit at the segment ends).
Mesh MakeSphereZone(double theta0, double theta1, int stacks) {
  Mesh mesh;
  for (int i = 0; i <= stacks; ++i) {
    const double theta = theta0 + (theta1 - theta0) * i / stacks;
    for (int j = 0; j <= kRoundSlices; ++j) {
      const double phi = 2.0 * kPi * j / kRoundSlices;
      const Eigen::Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
      mesh.AddVertex(n, n);
    }
  }
  const GLuint row = kRoundSlices + 1;
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < kRoundSlices; ++j) {
      const GLuint a = i * row + j;
      const GLuint b = a + row;
      mesh.AddTriangle(a, b, b + 1);
      mesh.AddTriangle(a, b + 1, a + 1);
    }
  }
  return mesh;
}

// Unit-radius side of a cylinder from z = -0.5 to z = +0.5, without caps.
Mesh MakeCylinderSide() {
  Mesh mesh;
  for (int j = 0; j <= kRoundSlices; ++j) {
    const double phi = 2.0 * kPi * j / kRoundSlices;
    const Eigen::Vector3d n(std::cos(phi), std::sin(phi), 0.0);
    mesh.AddVertex(n + Eigen::Vector3d(0, 0, 0.5), n);
    mesh.AddVertex(n - Eigen::Vector3d(0, 0, 0.5), n);
  }
  for (int j = 0; j < kRoundSlices; ++j) {
    const GLuint top = 2 * j;
    const GLuint bottom = top + 1;
    mesh.AddTriangle(bottom, bottom + 2, top + 2);
    mesh.AddTriangle(bottom, top + 2, top);
  }
  return mesh;
}

// The two unit discs closing the cylinder side at z = +-0.5.
Mesh MakeCylinderCaps() {
  Mesh mesh;
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d n(0.0, 0.0, s);
    const GLuint center = mesh.AddVertex(Eigen::Vector3d(0.0, 0.0, 0.5 * s), n);
    for (int j = 0; j <= kRoundSlices; ++j) {
      const double phi = 2.0 * kPi * j / kRoundSlices;
      mesh.AddVertex(Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.5 * s), n);
    }
    for (int j = 0; j < kRoundSlices; ++j) {
      const GLuint a = center + 1 + j;
      if (s > 0) {
        mesh.AddTriangle(center, a, a + 1);
      } else {
        mesh.AddTriangle(center, a + 1, a);
      }
    }
  }
  return mesh;
}

// A unit cube centred on the origin (edge length 1), flat normals per face.
Mesh MakeBox() {
  Mesh mesh;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1.0 : -1.0;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n(axis) = s;
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u((axis + 1) % 3) = 1.0;
      const Eigen::Vector3d v = n.cross(u);
      const Eigen::Vector3d c = 0.5 * n;
      const GLuint a = mesh.AddVertex(c - 0.5 * u - 0.5 * v, n);
      const GLuint b = mesh.AddVertex(c + 0.5 * u - 0.5 * v, n);
      const GLuint d = mesh.AddVertex(c + 0.5 * u + 0.5 * v, n);
      const GLuint e = mesh.AddVertex(c - 0.5 * u + 0.5 * v, n);
      mesh.AddTriangle(a, b, d);
      mesh.AddTriangle(a, d, e);
    }
  }
  return mesh;
}

void SetColor(const Rgba& rgba) { glColor4d(rgba(0), rgba(1), rgba(2), rgba(3)); }

std::string ItemName(const char* kind, size_t index, const std::string& name) {
  std::string result = std::string(kind) + " " + std::to_string(index);
  if (!name.empty()) result += " ('" + name + "')";
  return result;
}

void CheckColor(const Rgba& rgba, const std::string& item) {
  if (!rgba.allFinite() || (rgba.array() < 0.0).any() || (rgba.array() > 1.0).any()) {
    throw InputError("Render: " + item + " has an rgba outside [0, 1] or not finite");
  }
}

void CheckWidth(double width_px, const std::string& item) {
  if (!(std::isfinite(width_px) && width_px > 0.0 && width_px <= 64.0)) {
    throw InputError("Render: " + item + " has width_px " + std::to_string(width_px) +
                     "; it must be in (0, 64]");
  }
}

// Wide lines are drawn as screen-aligned quads of triangles rather than GL lines: triangle
// rasterisation follows the same rules in every Mesa driver, while wide-line rasterisation
// differs between llvmpipe and softpipe, which would make the snapshots driver-dependent.
class WideLineBatch {
 public:
  WideLineBatch(const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection, double near_m,
                int fb_width, int fb_height)
      : view_(view),
        projection_(projection),
        near_(near_m),
        half_w_(0.5 * fb_width),
        half_h_(0.5 * fb_height) {}

  // Appends the segment p0-p1 (world frame) of `width` framebuffer pixels, with square caps of
  // half the width so that consecutive segments of a polyline join without gaps.
  void Add(const Eigen::Vector3d& p0_W, const Eigen::Vector3d& p1_W, double width) {
    Eigen::Vector4d a = view_ * p0_W.homogeneous();
    Eigen::Vector4d b = view_ * p1_W.homogeneous();
    // Clip against the near plane (camera looks along -z).
    const double z_clip = -near_;
    if (a(2) > z_clip && b(2) > z_clip) return;
    if (a(2) > z_clip || b(2) > z_clip) {
      const double t = (z_clip - a(2)) / (b(2) - a(2));
      const Eigen::Vector4d c = a + t * (b - a);
      if (a(2) > z_clip) {
        a = c;
      } else {
        b = c;
      }
    }
    const Eigen::Vector4d ca = projection_ * a;
    const Eigen::Vector4d cb = projection_ * b;
    const Eigen::Vector3d na = ca.head<3>() / ca(3);
    const Eigen::Vector3d nb = cb.head<3>() / cb(3);
    // Direction in framebuffer pixels.
    Eigen::Vector2d d((nb(0) - na(0)) * half_w_, (nb(1) - na(1)) * half_h_);
    const double length = d.norm();
    d = length > 1e-9 ? Eigen::Vector2d(d / length) : Eigen::Vector2d(1.0, 0.0);
    const Eigen::Vector2d n(-d(1), d(0));
    const double h = 0.5 * width;
    // Offsets converted back to NDC.
    auto ndc = [this](const Eigen::Vector2d& pixels) {
      return Eigen::Vector2d(pixels(0) / half_w_, pixels(1) / half_h_);
    };
    const Eigen::Vector2d along = ndc(h * d);
    const Eigen::Vector2d across = ndc(h * n);
    const Eigen::Vector2d a2 = na.head<2>() - along;
    const Eigen::Vector2d b2 = nb.head<2>() + along;
    Push(a2 - across, na(2));
    Push(b2 - across, nb(2));
    Push(b2 + across, nb(2));
    Push(a2 + across, na(2));
  }

  // Draws the batch in normalised device coordinates (identity matrices) in the current colour.
  void Draw() const {
    if (vertices_.empty()) return;
    glMatrixMode(GL_PROJECTION);
    glPushMatrix();
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glPushMatrix();
    glLoadIdentity();
    glBegin(GL_QUADS);
    for (size_t i = 0; i < vertices_.size(); i += 3) {
      glVertex3d(vertices_[i], vertices_[i + 1], vertices_[i + 2]);
    }
    glEnd();
    glPopMatrix();
    glMatrixMode(GL_PROJECTION);
    glPopMatrix();
    glMatrixMode(GL_MODELVIEW);
  }

 private:
  void Push(const Eigen::Vector2d& xy, double z) {
    vertices_.push_back(xy(0));
    vertices_.push_back(xy(1));
    vertices_.push_back(z);
  }

  Eigen::Matrix4d view_;
  Eigen::Matrix4d projection_;
  double near_;
  double half_w_;
  double half_h_;
  std::vector<double> vertices_;
};

}  // namespace

void ValidateScene(const Scene& scene) {
  for (size_t i = 0; i < scene.shapes.size(); ++i) {
    const Shape& shape = scene.shapes[i];
    const std::string item = ItemName("shape", i, shape.name);
    if (!shape.X_WG.matrix().allFinite()) {
      throw InputError("Render: " + item + " has a non-finite pose X_WG");
    }
    if (!shape.size.allFinite() || (shape.size.array() < 0.0).any()) {
      throw InputError("Render: " + item + " has a non-finite or negative size");
    }
    CheckColor(shape.rgba, item);
  }
  for (size_t i = 0; i < scene.polylines.size(); ++i) {
    const Polyline& line = scene.polylines[i];
    const std::string item = ItemName("polyline", i, "");
    for (const Eigen::Vector3d& p : line.points_W) {
      if (!p.allFinite()) throw InputError("Render: " + item + " has a non-finite point");
    }
    CheckColor(line.rgba, item);
    CheckWidth(line.width_px, item);
  }
  for (size_t i = 0; i < scene.segments.size(); ++i) {
    const LineSegment& segment = scene.segments[i];
    const std::string item = ItemName("segment", i, "");
    if (!segment.p0_W.allFinite() || !segment.p1_W.allFinite()) {
      throw InputError("Render: " + item + " has a non-finite end point");
    }
    CheckColor(segment.rgba, item);
    CheckWidth(segment.width_px, item);
  }
  const FloorGrid& floor = scene.floor;
  if (floor.enabled) {
    if (!std::isfinite(floor.z) || !floor.center.allFinite() ||
        !(std::isfinite(floor.half_extent) && floor.half_extent > 0.0) ||
        !(std::isfinite(floor.spacing) && floor.spacing > 0.0) ||
        floor.half_extent / floor.spacing > 10000.0 || floor.major_every < 1) {
      throw InputError(
          "Render: floor grid needs finite z and center, half_extent > 0, spacing > 0 with at "
          "most 10000 lines per half, and major_every >= 1");
    }
    CheckColor(floor.plane_rgba, "floor plane");
    CheckColor(floor.line_rgba, "floor lines");
    CheckColor(floor.major_line_rgba, "floor major lines");
  }
  for (size_t i = 0; i < scene.caption.size(); ++i) {
    DecodeUtf8(scene.caption[i], "Render: caption line " + std::to_string(i + 1));
  }
}

struct Renderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<GLubyte> framebuffer;  // RGBA8, bottom row first (OSMesa's default).
  Mesh sphere = MakeSphereZone(0.0, kPi, kSphereStacks);
  Mesh upper_hemisphere = MakeSphereZone(0.0, 0.5 * kPi, kSphereStacks / 2);
  Mesh lower_hemisphere = MakeSphereZone(0.5 * kPi, kPi, kSphereStacks / 2);
  Mesh cylinder_side = MakeCylinderSide();
  Mesh cylinder_caps = MakeCylinderCaps();
  Mesh box = MakeBox();
  std::unique_ptr<Font> caption_font;  // Loaded with the first caption, then kept.

  Impl() {
    // RGBA colour buffer, 24-bit depth, no stencil or accumulation buffer.
    context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (context == nullptr) {
      throw std::runtime_error(
          "Renderer: OSMesaCreateContextExt(OSMESA_RGBA, depth 24) failed. Fix: install Mesa's "
          "off-screen renderer (Debian package libosmesa6) and check that GALLIUM_DRIVER, if "
          "set, names a software driver (llvmpipe or softpipe)");
    }
  }
  ~Impl() {
    if (context != nullptr) OSMesaDestroyContext(context);
  }

  void DrawShape(const Shape& shape) const {
    glPushMatrix();
    glMultMatrixd(shape.X_WG.matrix().data());
    switch (shape.type) {
      case Shape::kSphere:
        glScaled(shape.size(0), shape.size(0), shape.size(0));
        sphere.Draw();
        break;
      case Shape::kBox:
        glScaled(shape.size(0), shape.size(1), shape.size(2));
        box.Draw();
        break;
      case Shape::kCylinder:
        glScaled(shape.size(0), shape.size(0), shape.size(1));
        cylinder_side.Draw();
        cylinder_caps.Draw();
        break;
      case Shape::kCapsule: {
        const double r = shape.size(0);
        const double half = 0.5 * shape.size(1);
        glPushMatrix();
        glScaled(r, r, shape.size(1));
        cylinder_side.Draw();
        glPopMatrix();
        glPushMatrix();
        glTranslated(0.0, 0.0, half);
        glScaled(r, r, r);
        upper_hemisphere.Draw();
        glPopMatrix();
        glTranslated(0.0, 0.0, -half);
        glScaled(r, r, r);
        lower_hemisphere.Draw();
        break;
      }
    }
    glPopMatrix();
  }

  void DrawFloor(const FloorGrid& floor, int supersample, const Eigen::Matrix4d& view,
                 const Eigen::Matrix4d& projection, double near_m, int fb_width,
                 int fb_height) const {
    const double x0 = floor.center(0) - floor.half_extent;
    const double x1 = floor.center(0) + floor.half_extent;
    const double y0 = floor.center(1) - floor.half_extent;
    const double y1 = floor.center(1) + floor.half_extent;
    // The plane is pushed back in depth so the grid lines on it always win the depth test.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 2.0f);
    SetColor(floor.plane_rgba);
    glBegin(GL_QUADS);
    glVertex3d(x0, y0, floor.z);
    glVertex3d(x1, y0, floor.z);
    glVertex3d(x1, y1, floor.z);
    glVertex3d(x0, y1, floor.z);
    glEnd();
    glDisable(GL_POLYGON_OFFSET_FILL);

    // Grid lines at multiples of `spacing` (in world coordinates, so the grid does not move
    // with `center`), darker every major_every lines.
    const int i0 = static_cast<int>(std::ceil(x0 / floor.spacing - 1e-9));
    const int i1 = static_cast<int>(std::floor(x1 / floor.spacing + 1e-9));
    const int j0 = static_cast<int>(std::ceil(y0 / floor.spacing - 1e-9));
    const int j1 = static_cast<int>(std::floor(y1 / floor.spacing + 1e-9));
    for (int pass = 0; pass < 2; ++pass) {
      const bool major = pass == 1;
      WideLineBatch batch(view, projection, near_m, fb_width, fb_height);
      const double width = supersample * (major ? 1.5 : 1.0);
      for (int i = i0; i <= i1; ++i) {
        if ((i % floor.major_every == 0) != major) continue;
        batch.Add(Eigen::Vector3d(i * floor.spacing, y0, floor.z),
                  Eigen::Vector3d(i * floor.spacing, y1, floor.z), width);
      }
      for (int j = j0; j <= j1; ++j) {
        if ((j % floor.major_every == 0) != major) continue;
        batch.Add(Eigen::Vector3d(x0, j * floor.spacing, floor.z),
                  Eigen::Vector3d(x1, j * floor.spacing, floor.z), width);
      }
      SetColor(major ? floor.major_line_rgba : floor.line_rgba);
      batch.Draw();
    }
  }

  Image Render(const Scene& scene, const Camera& camera, const RenderOptions& options) {
    ValidateCamera(camera);
    if (options.supersample < 1 || options.supersample > 4) {
      throw InputError("Render: RenderOptions::supersample must be in [1, 4], got " +
                       std::to_string(options.supersample));
    }
    CheckColor(options.background, "background");
    if (options.caption_px < 0 || options.caption_px > kMaxCaptionPx) {
      throw InputError("Render: RenderOptions::caption_px must be in [0, " +
                       std::to_string(kMaxCaptionPx) + "] (0: CaptionSizePx(height)), got " +
                       std::to_string(options.caption_px));
    }
    const int k = options.supersample;
    const int fb_width = camera.width * k;
    const int fb_height = camera.height * k;
    if (fb_width > kMaxFramebufferSize || fb_height > kMaxFramebufferSize) {
      throw InputError("Render: the supersampled framebuffer " + std::to_string(fb_width) + "x" +
                       std::to_string(fb_height) + " exceeds " +
                       std::to_string(kMaxFramebufferSize) +
                       " pixels; lower the image size or "
                       "RenderOptions::supersample");
    }
    ValidateScene(scene);
    const bool caption = options.draw_caption && !scene.caption.empty();
    if (caption && caption_font == nullptr) caption_font = std::make_unique<Font>("DejaVu Sans");

    framebuffer.assign(static_cast<size_t>(fb_width) * fb_height * 4, 0);
    if (!OSMesaMakeCurrent(context, framebuffer.data(), GL_UNSIGNED_BYTE, fb_width, fb_height)) {
      throw std::runtime_error("Renderer: OSMesaMakeCurrent failed for a " +
                               std::to_string(fb_width) + "x" + std::to_string(fb_height) +
                               " RGBA8 framebuffer");
    }
    GLint max_viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
    if (fb_width > max_viewport[0] || fb_height > max_viewport[1]) {
      throw InputError("Render: the supersampled framebuffer " + std::to_string(fb_width) + "x" +
                       std::to_string(fb_height) + " exceeds this OpenGL's maximum viewport " +
                       std::to_string(max_viewport[0]) + "x" + std::to_string(max_viewport[1]));
    }

    glViewport(0, 0, fb_width, fb_height);
    glClearColor(
        static_cast<GLfloat>(options.background(0)), static_cast<GLfloat>(options.background(1)),
        static_cast<GLfloat>(options.background(2)), static_cast<GLfloat>(options.background(3)));
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glShadeModel(GL_SMOOTH);
    glHint(GL_PERSPECTIVE_CORRECTION_HINT, GL_NICEST);

    const Eigen::Matrix4d projection = ProjectionMatrix(camera);
    const Eigen::Matrix4d view = ViewMatrix(camera);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(projection.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();

    // Lights are fixed to the camera (set with an identity modelview): a key light from the
    // upper left behind the viewer and a weaker fill from the right, plus ambient.
    const GLfloat key_dir[4] = {-0.45f, 0.65f, 0.75f, 0.0f};
    const GLfloat key_diffuse[4] = {0.72f, 0.72f, 0.70f, 1.0f};
    const GLfloat key_specular[4] = {0.35f, 0.35f, 0.35f, 1.0f};
    const GLfloat fill_dir[4] = {0.7f, -0.15f, 0.45f, 0.0f};
    const GLfloat fill_diffuse[4] = {0.30f, 0.31f, 0.34f, 1.0f};
    const GLfloat no_light[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const GLfloat ambient[4] = {0.30f, 0.30f, 0.32f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, key_dir);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, key_specular);
    glLightfv(GL_LIGHT0, GL_AMBIENT, no_light);
    glLightfv(GL_LIGHT1, GL_POSITION, fill_dir);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, no_light);
    glLightfv(GL_LIGHT1, GL_AMBIENT, no_light);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHT1);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_FALSE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
    const GLfloat specular[4] = {0.6f, 0.6f, 0.6f, 1.0f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 32.0f);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glEnable(GL_NORMALIZE);  // Shapes are drawn as scaled unit meshes.

    glLoadMatrixd(view.data());

    // 1. Floor (unlit, opaque).
    glDisable(GL_LIGHTING);
    glDisable(GL_BLEND);
    if (scene.floor.enabled) {
      DrawFloor(scene.floor, k, view, projection, camera.near_m, fb_width, fb_height);
    }

    // 2. Opaque shapes, lit.
    glEnable(GL_LIGHTING);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    std::vector<std::pair<double, size_t>> translucent;
    for (size_t i = 0; i < scene.shapes.size(); ++i) {
      const Shape& shape = scene.shapes[i];
      if (shape.rgba(3) <= 0.0) continue;
      if (shape.rgba(3) < 1.0) {
        // Camera-space depth of the shape's centre (larger = farther).
        const double depth = -(view * shape.X_WG.translation().homogeneous())(2);
        translucent.emplace_back(depth, i);
        continue;
      }
      SetColor(shape.rgba);
      DrawShape(shape);
    }

    // 3. Lines, unlit and depth tested; blended when translucent.
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    for (const LineSegment& segment : scene.segments) {
      WideLineBatch batch(view, projection, camera.near_m, fb_width, fb_height);
      batch.Add(segment.p0_W, segment.p1_W, segment.width_px * k);
      SetColor(segment.rgba);
      batch.Draw();
    }
    for (const Polyline& line : scene.polylines) {
      WideLineBatch batch(view, projection, camera.near_m, fb_width, fb_height);
      for (size_t i = 1; i < line.points_W.size(); ++i) {
        batch.Add(line.points_W[i - 1], line.points_W[i], line.width_px * k);
      }
      SetColor(line.rgba);
      batch.Draw();
    }

    // 4. Translucent shapes, back to front (ties broken by scene order), front faces only and
    // without depth writes, so everything behind them shows through.
    std::stable_sort(translucent.begin(), translucent.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    glEnable(GL_LIGHTING);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glDepthMask(GL_FALSE);
    for (const auto& [depth, index] : translucent) {
      SetColor(scene.shapes[index].rgba);
      DrawShape(scene.shapes[index]);
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glFinish();

    // Box-filter k x k blocks down to the output size, flipping OSMesa's bottom-up rows.
    Image image(camera.width, camera.height);
    const int samples = k * k;
    for (int y = 0; y < camera.height; ++y) {
      const int fb_y0 = (camera.height - 1 - y) * k;
      for (int x = 0; x < camera.width; ++x) {
        int sum[4] = {0, 0, 0, 0};
        for (int sy = 0; sy < k; ++sy) {
          const GLubyte* row =
              &framebuffer[(static_cast<size_t>(fb_y0 + sy) * fb_width + x * k) * 4];
          for (int sx = 0; sx < k; ++sx) {
            for (int c = 0; c < 4; ++c) sum[c] += row[sx * 4 + c];
          }
        }
        std::uint8_t* out = image.pixel(x, y);
        for (int c = 0; c < 4; ++c) {
          out[c] = static_cast<std::uint8_t>((sum[c] + samples / 2) / samples);
        }
      }
    }

    if (caption) {
      TextBlockStyle style;
      style.size_px = options.caption_px > 0 ? options.caption_px : CaptionSizePx(camera.height);
      const int margin = std::max(2, style.size_px / 3);
      DrawTextBlock(*caption_font, scene.caption, margin, margin, style, &image);
    }
    return image;
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

Image Renderer::Render(const Scene& scene, const Camera& camera, const RenderOptions& options) {
  if (impl_ == nullptr) throw std::logic_error("Renderer::Render: the Renderer was moved from");
  return impl_->Render(scene, camera, options);
}

Image Render(const Scene& scene, const Camera& camera, const RenderOptions& options) {
  Renderer renderer;
  return renderer.Render(scene, camera, options);
}

}  // namespace reflex::render
