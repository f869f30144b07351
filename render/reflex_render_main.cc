// reflex_render: renders a URDF (Baxter by default) at given joint angles with a camera preset
// and writes a PNG, for humans to look at.
//
//   reflex_render --out baxter.png [--preset three_quarter] [--width 640] [--height 480]
//                 [--neutral] [--left q0,q1,...,q6] [--joint name=value]... [--supersample 2]
//                 [--urdf path] [--caption "text"]

#include <cstdlib>
#include <exception>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace {

constexpr const char* kUsage =
    "Usage: reflex_render --out FILE.png [options]\n"
    "  --preset NAME        front | side | top | three_quarter (default three_quarter)\n"
    "  --width W --height H image size in pixels (default 640 x 480)\n"
    "  --supersample K      anti-aliasing factor in [1, 4] (default 2)\n"
    "  --neutral            left arm at the neutral pose (0, -0.55, 0, 0.75, 0, 1.26, 0)\n"
    "  --left a,b,c,d,e,f,g left_s0 left_s1 left_e0 left_e1 left_w0 left_w1 left_w2 (rad)\n"
    "  --right a,b,...,g    the same for the right arm\n"
    "  --joint NAME=VALUE   any joint by name (repeatable; other joints are 0)\n"
    "  --eye x,y,z          free camera instead of a preset: eye position in base\n"
    "  --target x,y,z       free camera target (default (0.4, 0.35, 0.0))\n"
    "  --fov DEG            free camera vertical field of view (default 45)\n"
    "  --urdf PATH          robot model (default: the repository's Baxter URDF)\n"
    "  --caption TEXT       caption line (repeatable; default: preset and joint values)\n";

std::vector<double> ParseList(const std::string& text, const std::string& flag) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (item.empty() || end == nullptr || *end != '\0') {
      throw std::invalid_argument(flag + ": '" + item + "' is not a number");
    }
    values.push_back(value);
  }
  return values;
}

int ParseInt(const std::string& text, const std::string& flag) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0') throw std::invalid_argument(flag + ": expected an integer");
  return static_cast<int>(value);
}

void SetArm(const std::string& side, const std::vector<double>& q,
            std::map<std::string, double>* joints) {
  static const char* kNames[7] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  if (q.size() != 7)
    throw std::invalid_argument("--" + side + ": expected 7 comma-separated angles");
  for (int i = 0; i < 7; ++i) (*joints)[side + "_" + kNames[i]] = q[i];
}

int Run(int argc, char** argv) {
  std::string out;
  std::string preset = "three_quarter";
  std::string urdf = std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf";
  int width = 640;
  int height = 480;
  reflex::render::RenderOptions options;
  std::map<std::string, double> joints;
  std::vector<std::string> caption;
  std::vector<double> eye;
  std::vector<double> target = {0.4, 0.35, 0.0};
  double fov = 45.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (arg == "--out") {
      out = value();
    } else if (arg == "--preset") {
      preset = value();
    } else if (arg == "--width") {
      width = ParseInt(value(), arg);
    } else if (arg == "--height") {
      height = ParseInt(value(), arg);
    } else if (arg == "--supersample") {
      options.supersample = ParseInt(value(), arg);
    } else if (arg == "--neutral") {
      SetArm("left", {0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0}, &joints);
    } else if (arg == "--left") {
      SetArm("left", ParseList(value(), arg), &joints);
    } else if (arg == "--right") {
      SetArm("right", ParseList(value(), arg), &joints);
    } else if (arg == "--joint") {
      const std::string spec = value();
      const size_t eq = spec.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--joint: expected NAME=VALUE");
      const std::vector<double> v = ParseList(spec.substr(eq + 1), arg);
      if (v.size() != 1) throw std::invalid_argument("--joint: expected one value");
      joints[spec.substr(0, eq)] = v[0];
    } else if (arg == "--eye") {
      eye = ParseList(value(), arg);
      if (eye.size() != 3) throw std::invalid_argument("--eye: expected x,y,z");
    } else if (arg == "--target") {
      target = ParseList(value(), arg);
      if (target.size() != 3) throw std::invalid_argument("--target: expected x,y,z");
    } else if (arg == "--fov") {
      fov = ParseList(value(), arg).at(0);
    } else if (arg == "--urdf") {
      urdf = value();
    } else if (arg == "--caption") {
      caption.push_back(value());
    } else {
      throw std::invalid_argument("unknown argument '" + arg + "'\n" + kUsage);
    }
  }
  if (out.empty()) throw std::invalid_argument(std::string("--out is required\n") + kUsage);

  const reflex::world::RobotModel model = reflex::world::LoadRobotModel(urdf);
  const std::vector<Eigen::Isometry3d> X_WL = reflex::world::ComputeLinkPoses(model, joints);
  reflex::render::Scene scene;
  reflex::render::AddRobot(model, X_WL, &scene);
  if (caption.empty()) {
    caption.push_back(model.name + " - " + (eye.empty() ? preset : std::string("free camera")));
    std::ostringstream line;
    line.precision(3);
    for (const auto& [name, q] : joints) line << name << "=" << q << " ";
    if (!joints.empty()) caption.push_back(line.str());
  }
  scene.caption = caption;
  reflex::render::Camera camera;
  if (eye.empty()) {
    camera = reflex::render::CameraPreset(preset, width, height);
  } else {
    camera.name = "free";
    camera.eye_W = Eigen::Vector3d(eye[0], eye[1], eye[2]);
    camera.target_W = Eigen::Vector3d(target[0], target[1], target[2]);
    camera.fov_y_deg = fov;
    camera.width = width;
    camera.height = height;
  }
  reflex::render::Renderer renderer;
  reflex::render::WritePng(out, renderer.Render(scene, camera, options));
  std::cout << "wrote " << out << " (" << width << "x" << height << ", " << preset << ")\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "reflex_render: error: " << e.what() << "\n";
    return 1;
  }
}
