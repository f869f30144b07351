// Unit tests of reflex::render: cameras, scene building, the renderer's output and its input
// checks (the caption among them; text.h has its own test), PNG round trips and errors.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "render/camera.h"
#include "render/image_diff.h"
#include "render/png_writer.h"
#include "render/render_command.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "render/text.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::render {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

Camera SmallCamera() {
  Camera camera;
  camera.eye_W = Eigen::Vector3d(3.0, 0.0, 0.0);
  camera.target_W = Eigen::Vector3d::Zero();
  camera.width = 64;
  camera.height = 48;
  return camera;
}

// Baxter's left-arm workspace and the robot (the snapshots' framing).
Framing BaxterFraming() {
  Framing framing;
  framing.center_W = Eigen::Vector3d(0.4, 0.35, 0.0);
  framing.radius = 1.4;
  return framing;
}

Scene SphereScene(const Rgba& rgba) {
  Scene scene;
  scene.floor.enabled = false;
  AddSphere(Eigen::Vector3d::Zero(), 0.3, rgba, &scene);
  return scene;
}

Renderer& SharedRenderer() {
  static Renderer renderer;
  return renderer;
}

TEST(CameraTest, PresetsAreValidAndNamed) {
  const std::vector<std::string> names = CameraPresetNames();
  ASSERT_EQ(names.size(), 4u);
  for (const std::string& name : names) {
    const Camera camera = CameraPreset(name, BaxterFraming(), 320, 240);
    EXPECT_EQ(camera.name, name);
    EXPECT_EQ(camera.width, 320);
    EXPECT_EQ(camera.height, 240);
    EXPECT_NO_THROW(ValidateCamera(camera));
  }
}

TEST(CameraTest, UnknownPresetListsValidNames) {
  try {
    CameraPreset("isometric", BaxterFraming());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("isometric"), std::string::npos) << message;
    for (const std::string& name : CameraPresetNames()) {
      EXPECT_NE(message.find(name), std::string::npos) << message;
    }
  }
}

TEST(CameraTest, PresetsSeeTheLeftArmWorkspace) {
  // The workspace centre and the neutral hand project inside the image, away from the border.
  for (const std::string& name : CameraPresetNames()) {
    const Camera camera = CameraPreset(name, BaxterFraming(), 640, 480);
    const Eigen::Matrix4d pv = ProjectionMatrix(camera) * ViewMatrix(camera);
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(0.6, 0.5, 0.2), Eigen::Vector3d(0.634, 0.829, 0.219),
          Eigen::Vector3d(0.797, 0.992, 0.321), Eigen::Vector3d(0.0, 0.0, -0.93)}) {
      const Eigen::Vector4d clip = pv * p.homogeneous();
      ASSERT_GT(clip(3), 0.0) << name;
      EXPECT_LT(std::abs(clip(0) / clip(3)), 0.85) << name << " " << p.transpose();
      EXPECT_LT(std::abs(clip(1) / clip(3)), 0.85) << name << " " << p.transpose();
    }
  }
}

TEST(CameraTest, PresetsFitTheFramingSphere) {
  // The sphere's silhouette fits inside the image, and fills it along the smaller side.
  Framing framing;
  framing.center_W = Eigen::Vector3d(0.2, -0.1, 0.4);
  framing.radius = 0.6;
  for (const auto& [width, height] : std::vector<std::pair<int, int>>{{640, 480}, {300, 600}}) {
    for (const std::string& name : CameraPresetNames()) {
      const Camera camera = CameraPreset(name, framing, width, height);
      EXPECT_TRUE(camera.target_W.isApprox(framing.center_W)) << name;
      const double distance = (camera.eye_W - camera.target_W).norm();
      const double tan_y = std::tan(22.5 * M_PI / 180.0);
      const double tan_half = std::min(tan_y, tan_y * width / height);
      EXPECT_NEAR(framing.radius / distance, std::sin(std::atan(tan_half)), 1e-12) << name;
    }
  }
  EXPECT_THROW(CameraPreset("front", Framing{Eigen::Vector3d::Zero(), 0.0}), InputError);
  EXPECT_THROW(CameraPreset("front", Framing{Eigen::Vector3d(kNan, 0, 0), 1.0}), InputError);
}

TEST(CameraTest, FramePointsBoundsThePointsBox) {
  const Framing f = FramePoints({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 2)}, 0.5);
  EXPECT_TRUE(f.center_W.isApprox(Eigen::Vector3d(0.5, 1.0, 1.0)));
  EXPECT_DOUBLE_EQ(f.radius, 1.5 + 0.5);
  EXPECT_THROW(FramePoints({}, 0.1), InputError);
  EXPECT_THROW(FramePoints({Eigen::Vector3d(kNan, 0, 0)}, 0.1), InputError);
  EXPECT_THROW(FramePoints({Eigen::Vector3d::Zero()}, -1.0), InputError);
}

// The floor comes from the robot model: the lowest point of its base (the root link and the
// links fixed to it), not the arm's.
TEST(SceneTest, FloorUnderTheRobotsBase) {
  const world::RobotModel baxter =
      world::LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
  const FloorGrid b = FloorUnder(baxter, world::ComputeLinkPoses(baxter, {{"left_s1", 1.0}}));
  EXPECT_NEAR(b.z, -0.785 - 0.14, 1e-12);  // The pedestal's foot box, 0.28 m tall at z -0.785.
  const world::RobotModel panda =
      world::LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/panda/panda.urdf");
  // At joint 2 = 1.5 and joint 4 = -3 the arm reaches below its base; the floor stays at z = 0.
  const FloorGrid p = FloorUnder(
      panda, world::ComputeLinkPoses(panda, {{"panda_joint2", 1.5}, {"panda_joint4", -3.0}}));
  EXPECT_NEAR(p.z, 0.0, 1e-12);
  EXPECT_TRUE(p.center.isApprox(Eigen::Vector2d::Zero()));
  world::Primitive capsule;
  capsule.type = world::Primitive::kCapsule;
  capsule.size = Eigen::Vector3d(0.1, 0.4, 0.0);
  capsule.X_LG =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()) * Eigen::Isometry3d::Identity();
  EXPECT_NEAR(LowestPoint(capsule, Eigen::Isometry3d::Identity()), -0.1, 1e-12);  // lying down
  EXPECT_THROW(FloorUnder(panda, {}), InputError);
}

TEST(CameraTest, BadCamerasThrow) {
  for (const auto& [width, height] :
       std::vector<std::pair<int, int>>{{0, 10}, {10, 0}, {-5, 10}, {100000, 10}}) {
    Camera camera = SmallCamera();
    camera.width = width;
    camera.height = height;
    EXPECT_THROW(ValidateCamera(camera), InputError) << width << "x" << height;
    EXPECT_THROW(SharedRenderer().Render(Scene(), camera), InputError);
  }
  EXPECT_THROW(CameraPreset("front", BaxterFraming(), 0, 240), InputError);
  Camera camera = SmallCamera();
  camera.eye_W(0) = kNan;
  EXPECT_THROW(ValidateCamera(camera), InputError);
  camera = SmallCamera();
  camera.up_W = Eigen::Vector3d::UnitX();  // Parallel to the view direction.
  EXPECT_THROW(ValidateCamera(camera), InputError);
  camera = SmallCamera();
  camera.fov_y_deg = 180.0;
  EXPECT_THROW(ValidateCamera(camera), InputError);
}

TEST(SceneTest, AddRobotPosesEveryVisual) {
  const world::RobotModel model =
      world::LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
  const std::vector<Eigen::Isometry3d> X_WL =
      world::ComputeLinkPoses(model, std::map<std::string, double>{});
  Scene scene;
  AddRobot(model, X_WL, &scene, 0.5);
  size_t visuals = 0;
  for (const world::LinkModel& link : model.links) visuals += link.visual.size();
  ASSERT_EQ(scene.shapes.size(), visuals);
  bool found_capsule = false;
  for (const Shape& shape : scene.shapes) {
    EXPECT_LE(shape.rgba(3), 0.5);
    found_capsule = found_capsule || shape.type == Shape::kCapsule;
  }
  EXPECT_TRUE(found_capsule);
  EXPECT_THROW(AddRobot(model, std::vector<Eigen::Isometry3d>(2), &scene), InputError);
  EXPECT_THROW(AddRobot(model, X_WL, nullptr), InputError);
}

TEST(RendererTest, ImageHasCameraSizeAndSphereInTheMiddle) {
  const Image image = SharedRenderer().Render(SphereScene(Rgba(0.9, 0.1, 0.1, 1.0)), SmallCamera());
  ASSERT_EQ(image.width, 64);
  ASSERT_EQ(image.height, 48);
  ASSERT_EQ(image.rgba.size(), 64u * 48u * 4u);
  const std::uint8_t* centre = image.pixel(32, 24);
  EXPECT_GT(centre[0], 120);
  EXPECT_LT(centre[1], 60);
  EXPECT_LT(centre[2], 60);
  const std::uint8_t* corner = image.pixel(1, 1);  // Background.
  EXPECT_NEAR(corner[0], 0.93 * 255, 2);
  EXPECT_NEAR(corner[2], 0.97 * 255, 2);
}

TEST(RendererTest, SceneIsLitFromTheUpperLeft) {
  const Image image = SharedRenderer().Render(SphereScene(Rgba(0.8, 0.8, 0.8, 1.0)), SmallCamera());
  // The sphere's image has a radius of about 6 pixels: its upper left is brighter than its lower
  // right.
  EXPECT_GT(int{image.pixel(29, 21)[0]}, int{image.pixel(35, 27)[0]} + 20);
}

TEST(RendererTest, TranslucentShapeBlendsWithWhatIsBehind) {
  Scene scene = SphereScene(Rgba(0.1, 0.1, 0.9, 1.0));
  AddSphere(Eigen::Vector3d(0.5, 0.0, 0.0), 0.25, Rgba(1.0, 1.0, 0.0, 0.5), &scene);
  const Image image = SharedRenderer().Render(scene, SmallCamera());
  const std::uint8_t* centre = image.pixel(32, 24);
  // Blue behind yellow at 50%: every channel clearly between the two.
  EXPECT_GT(centre[0], 60);
  EXPECT_GT(centre[2], 60);
  EXPECT_GT(centre[1], 60);
}

TEST(RendererTest, FloorPolylinesAndSegmentsAreDrawn) {
  Scene scene;
  scene.floor.z = -0.93;
  Camera camera = SmallCamera();
  camera.eye_W = Eigen::Vector3d(2.0, 0.0, 1.5);
  camera.target_W = Eigen::Vector3d(0.12, 0.12, -0.93);  // Between grid lines.
  const Image floor_only = SharedRenderer().Render(scene, camera);
  EXPECT_NEAR(floor_only.pixel(32, 24)[0], 0.86 * 255, 30);  // Floor, not background.
  Polyline line;
  line.points_W = {Eigen::Vector3d(0.0, -2.0, -0.93), Eigen::Vector3d(0.0, 2.0, -0.93)};
  line.rgba = Rgba(0.0, 0.0, 1.0, 1.0);
  line.width_px = 3.0;
  scene.polylines.push_back(line);
  LineSegment segment;
  segment.p0_W = Eigen::Vector3d(-2.0, 0.0, -0.93);
  segment.p1_W = Eigen::Vector3d(2.0, 0.0, -0.93);
  segment.rgba = Rgba(1.0, 0.0, 0.0, 1.0);
  segment.width_px = 3.0;
  scene.segments.push_back(segment);
  const Image with_lines = SharedRenderer().Render(scene, camera);
  const ImageComparison diff = CompareImages(with_lines, floor_only, ImageTolerance{40, 0.0});
  EXPECT_GT(diff.differing_pixels, 100);
}

TEST(RendererTest, CaptionIsDrawnTopLeftAtTheDefaultSize) {
  Scene scene = SphereScene(Rgba(0.5, 0.5, 0.5, 1.0));
  const Image plain = SharedRenderer().Render(scene, SmallCamera());
  scene.caption = {"H\xCE\xB1"};  // "Hα"
  const Image captioned = SharedRenderer().Render(scene, SmallCamera());
  // The caption is the text block of text.h at CaptionSizePx(48) = 13 px, its box's corner at
  // (13 / 3, 13 / 3): the same pixels as drawing that block on the plain image.
  Image expected = plain;
  Font font;
  TextBlockStyle style;
  style.size_px = CaptionSizePx(48);
  ASSERT_EQ(style.size_px, 13);
  const TextBlock block = DrawTextBlock(font, scene.caption, 4, 4, style, &expected);
  EXPECT_EQ(captioned.rgba, expected.rgba);
  // And it is there: the box darkens its corner, the glyphs are near white, the rest is as before.
  EXPECT_LT(captioned.pixel(5, 5)[0], plain.pixel(5, 5)[0] - 60);
  int white = 0;
  for (int y = block.y; y < block.y + block.height; ++y) {
    for (int x = block.x; x < block.x + block.width; ++x) white += captioned.pixel(x, y)[0] > 230;
  }
  EXPECT_GT(white, 5);
  EXPECT_EQ(captioned.pixel(60, 40)[0], plain.pixel(60, 40)[0]);
  RenderOptions options;
  options.draw_caption = false;
  EXPECT_EQ(SharedRenderer().Render(scene, SmallCamera(), options).rgba, plain.rgba);
  // A larger caption_px is a larger block.
  options.draw_caption = true;
  options.caption_px = 20;
  const Image large = SharedRenderer().Render(scene, SmallCamera(), options);
  const ImageComparison diff = CompareImages(large, plain, ImageTolerance{0, 0.0});
  EXPECT_GT(diff.differing_pixels, block.width * block.height);
  options.caption_px = kMaxCaptionPx + 1;
  EXPECT_THROW(SharedRenderer().Render(scene, SmallCamera(), options), InputError);
}

TEST(RendererTest, SupersamplingSmoothsEdges) {
  const Scene scene = SphereScene(Rgba(0.0, 0.0, 0.0, 1.0));
  RenderOptions aliased;
  aliased.supersample = 1;
  auto count_grey = [](const Image& image) {
    int grey = 0;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const int r = image.pixel(x, y)[0];
        grey += (r > 40 && r < 200) ? 1 : 0;
      }
    }
    return grey;
  };
  EXPECT_GT(count_grey(SharedRenderer().Render(scene, SmallCamera())),
            count_grey(SharedRenderer().Render(scene, SmallCamera(), aliased)) + 10);
}

TEST(RendererTest, BadSceneItemsThrow) {
  auto expect_bad = [](const Scene& scene, const std::string& what) {
    try {
      SharedRenderer().Render(scene, SmallCamera());
      ADD_FAILURE() << "expected InputError for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Scene scene = SphereScene(Rgba(1, 0, 0, 1));
  scene.shapes[0].X_WG.translation()(1) = kNan;
  scene.shapes[0].name = "ball";
  expect_bad(scene, "ball");
  scene = SphereScene(Rgba(1, 0, 0, 1));
  scene.shapes[0].X_WG.linear()(0, 0) = std::numeric_limits<double>::infinity();
  expect_bad(scene, "pose");
  scene = SphereScene(Rgba(1, 0, 0, 1));
  scene.shapes[0].size(0) = -1.0;
  expect_bad(scene, "size");
  scene = SphereScene(Rgba(1.5, 0, 0, 1));
  expect_bad(scene, "rgba");
  scene = Scene();
  scene.polylines.push_back(Polyline{{Eigen::Vector3d(kNan, 0, 0), Eigen::Vector3d::Zero()}});
  expect_bad(scene, "polyline 0");
  scene = Scene();
  LineSegment segment;
  segment.width_px = 0.0;
  scene.segments.push_back(segment);
  expect_bad(scene, "width_px");
  scene = Scene();
  scene.caption = {"fine", "t = 1 s \xB0"};  // Latin-1 degree sign, not UTF-8.
  expect_bad(scene, "caption line 2: not valid UTF-8 at byte 8");
  RenderOptions options;
  options.supersample = 5;
  EXPECT_THROW(SharedRenderer().Render(Scene(), SmallCamera(), options), InputError);
  Camera big = SmallCamera();
  big.width = kMaxImageSize;
  big.height = kMaxImageSize;
  options.supersample = 3;  // 12288 > kMaxFramebufferSize.
  EXPECT_THROW(SharedRenderer().Render(Scene(), big, options), InputError);
}

TEST(RenderCommandTest, CaptionMustBeUtf8) {
  EXPECT_EQ(ParseRenderArgs(
                {"--out", "x.png", "--urdf", "r.urdf", "--caption", "\xCE\xB1 \xE2\x89\xA5 5000"})
                .caption,
            std::vector<std::string>{"\xCE\xB1 \xE2\x89\xA5 5000"});
  try {
    ParseRenderArgs({"--out", "x.png", "--caption", "ok", "--caption", "45\xB0"});
    FAIL() << "a Latin-1 caption was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--caption: not valid UTF-8 at byte 2", 0), 0u)
        << e.what();
  }
}

TEST(RendererTest, FreeFunctionMatchesRenderer) {
  const Scene scene = SphereScene(Rgba(0.2, 0.6, 0.3, 1.0));
  EXPECT_EQ(Render(scene, SmallCamera()).rgba, SharedRenderer().Render(scene, SmallCamera()).rgba);
}

TEST(PngTest, RoundTrip) {
  Image image(7, 5);
  for (size_t i = 0; i < image.rgba.size(); ++i) image.rgba[i] = static_cast<std::uint8_t>(i * 37);
  const std::string path = std::string(REFLEX_TEST_OUT_DIR) + "/png_round_trip.png";
  WritePng(path, image);
  const Image read = ReadPng(path);
  EXPECT_EQ(read.width, 7);
  EXPECT_EQ(read.height, 5);
  EXPECT_EQ(read.rgba, image.rgba);
  std::remove(path.c_str());
}

TEST(PngTest, UnwritableFolderNamesThePath) {
  const std::string path = "/proc/reflex_no_such_folder/out.png";
  try {
    WritePng(path, Image(2, 2));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(WritePng(std::string(REFLEX_TEST_OUT_DIR) + "/empty.png", Image()), InputError);
}

TEST(PngTest, ReadErrorsNameThePath) {
  const std::string missing = std::string(REFLEX_TEST_OUT_DIR) + "/missing.png";
  try {
    ReadPng(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
  const std::string not_png = std::string(REFLEX_TEST_OUT_DIR) + "/not_a_png.png";
  std::FILE* file = std::fopen(not_png.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  std::fputs("definitely not a png file", file);
  std::fclose(file);
  EXPECT_THROW(ReadPng(not_png), std::runtime_error);
  std::remove(not_png.c_str());
}

}  // namespace
}  // namespace reflex::render
