#include "render/render_command.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "ik/errors.h"
#include "render/camera.h"
#include "render/png_writer.h"
#include "render/scene.h"
#include "render/text.h"
#include "world/named_poses.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::render {
namespace {

constexpr const char* kUsage =
    "Usage: reflex_render --urdf FILE --out FILE.png [options]\n"
    "  --urdf FILE          robot model (required), e.g. assets/panda/panda.urdf\n"
    "  --poses FILE --pose NAME\n"
    "                       start from a named pose of a poses file (world/named_poses.h),\n"
    "                       e.g. --poses assets/panda/poses.yaml --pose ready\n"
    "  --joint NAME=VALUE   any joint by name (repeatable; applied after --pose; other joints 0)\n"
    "  --preset NAME        front | side | top | three_quarter (default three_quarter)\n"
    "  --width W --height H image size in pixels, each in [1, 4096] (default 640 x 480)\n"
    "  --supersample K      anti-aliasing factor in [1, 4] (default 2)\n"
    "  --eye x,y,z          free camera instead of a preset: eye position in base\n"
    "  --target x,y,z       free camera target (default: the centre of the robot's framing)\n"
    "  --fov DEG            free camera vertical field of view in (0, 180) (default 45)\n"
    "  --caption TEXT       caption line, UTF-8 (repeatable; default: preset and joint values)\n"
    "\n"
    "Exit status: 0 written, 2 bad input (the message names the flag; nothing written),\n"
    "3 the PNG could not be written or rendering failed (the message names the path).\n";

// `count` comma-separated finite numbers (count 0: any number of them, at least one).
std::vector<double> ParseList(const std::string& text, const std::string& flag, std::size_t count,
                              const std::string& example) {
  const std::string expected = (count == 1   ? std::string("one number")
                                : count == 0 ? std::string("comma-separated numbers")
                                             : std::to_string(count) + " comma-separated numbers") +
                               ", e.g. " + flag + " " + example;
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(value) ||
        errno == ERANGE) {
      throw InputError(flag + ": found '" + item + "' in '" + text + "', not a finite number; " +
                       "expected " + expected);
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (count != 0 && values.size() != count) {
    throw InputError(flag + ": found " + std::to_string(values.size()) + " number" +
                     (values.size() == 1 ? "" : "s") + " in '" + text + "'; expected " + expected);
  }
  return values;
}

int ParseInt(const std::string& text, const std::string& flag, long lo, long hi,
             const std::string& example) {
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < lo ||
      value > hi) {
    throw InputError(flag + ": found '" + text + "'; expected a whole number in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "], e.g. " + flag + " " +
                     example);
  }
  return static_cast<int>(value);
}

}  // namespace

const char* RenderUsage() { return kUsage; }

RenderRequest ParseRenderArgs(const std::vector<std::string>& args) {
  RenderRequest r;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw InputError(arg + ": missing value (see --help)");
      return args[++i];
    };
    if (arg == "--help" || arg == "-h") {
      r.help = true;
      return r;
    } else if (arg == "--out") {
      r.out = value();
      if (r.out.empty())
        throw InputError("--out: found ''; expected a file name, e.g. --out a.png");
    } else if (arg == "--preset") {
      r.preset = value();
      bool known = false;
      std::string names;
      for (const std::string& name : CameraPresetNames()) {
        known = known || name == r.preset;
        names += (names.empty() ? "" : " | ") + name;
      }
      if (!known) throw InputError("--preset: found '" + r.preset + "'; expected one of " + names);
    } else if (arg == "--width") {
      r.width = ParseInt(value(), arg, 1, kMaxImageSize, "640");
    } else if (arg == "--height") {
      r.height = ParseInt(value(), arg, 1, kMaxImageSize, "480");
    } else if (arg == "--supersample") {
      r.options.supersample = ParseInt(value(), arg, 1, 4, "2");
    } else if (arg == "--poses") {
      r.poses = value();
      if (r.poses.empty()) {
        throw InputError("--poses: found ''; expected the path of a poses file, e.g. --poses " +
                         std::string("assets/panda/poses.yaml"));
      }
    } else if (arg == "--pose") {
      r.pose = value();
      if (r.pose.empty())
        throw InputError("--pose: found ''; expected a pose name, e.g. --pose ready");
    } else if (arg == "--joint") {
      const std::string spec = value();
      const std::size_t eq = spec.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw InputError("--joint: found '" + spec + "'; expected NAME=VALUE, e.g. --joint " +
                         "joint_2=0.75");
      }
      r.joints[spec.substr(0, eq)] = ParseList(spec.substr(eq + 1), arg, 1, "joint_2=0.75")[0];
    } else if (arg == "--eye") {
      r.eye = ParseList(value(), arg, 3, "1.5,-1,0.8");
    } else if (arg == "--target") {
      r.target = ParseList(value(), arg, 3, "0.4,0.35,0");
    } else if (arg == "--fov") {
      r.fov = ParseList(value(), arg, 1, "45")[0];
      if (!(r.fov > 0.0 && r.fov < 180.0)) {
        throw InputError("--fov: found '" + args[i] + "'; expected degrees in (0, 180), e.g. " +
                         "--fov 45");
      }
    } else if (arg == "--urdf") {
      r.urdf = value();
      if (r.urdf.empty()) throw InputError("--urdf: found ''; expected the path of a URDF file");
    } else if (arg == "--caption") {
      r.caption.push_back(value());
      DecodeUtf8(r.caption.back(), "--caption");  // Refused here, before anything is loaded.
    } else {
      throw InputError("'" + arg + "': unknown argument; expected one of the flags of --help");
    }
  }
  if (r.out.empty()) throw InputError("--out FILE.png is required (see --help)");
  if (r.urdf.empty()) {
    throw InputError("--urdf FILE is required: the robot to render, e.g. --urdf " +
                     std::string("assets/panda/panda.urdf"));
  }
  if (r.poses.empty() != r.pose.empty()) {
    throw InputError(r.pose.empty() ? "--poses: given without --pose NAME; add --pose, e.g. --pose "
                                      "ready"
                                    : "--pose: given without --poses FILE; add the poses file, "
                                      "e.g. --poses assets/panda/poses.yaml");
  }
  return r;
}

int RenderMain(const std::vector<std::string>& args) {
  RenderRequest r;
  auto error = [](const std::string& what, int code) {
    std::cerr << "reflex_render: error: " << what << "\n";
    return code;
  };
  // Bad input (exit 2): the arguments, the URDF, the joint names, the camera.
  world::RobotModel model;
  std::vector<Eigen::Isometry3d> X_WL;
  Camera camera;
  Scene scene;
  try {
    r = ParseRenderArgs(args);
    if (r.help) {
      std::cout << kUsage;
      return 0;
    }
    model = world::LoadRobotModel(r.urdf);
    if (!r.poses.empty()) {
      try {
        const world::NamedPoses poses = world::ReadNamedPoses(r.poses);
        std::map<std::string, double> q = world::PoseJoints(poses, poses.Find(r.pose), model);
        for (const auto& [name, value] : r.joints) q[name] = value;  // --joint after --pose
        r.joints = q;
      } catch (const std::exception& e) {
        throw InputError(std::string("--poses/--pose: ") + e.what());
      }
    }
    try {
      X_WL = world::ComputeLinkPoses(model, r.joints);
    } catch (const std::exception& e) {
      throw InputError(std::string("--joint: ") + e.what());
    }
    // The floor under the robot's base and a framing of the posed robot, from the model.
    AddRobot(model, X_WL, &scene);
    scene.floor = FloorUnder(model, X_WL);
    const Framing framing = FrameScene(scene, 0.1);
    try {
      if (r.eye.empty()) {
        camera = CameraPreset(r.preset, framing, r.width, r.height);
      } else {
        camera.name = "free";
        camera.eye_W = Eigen::Vector3d(r.eye[0], r.eye[1], r.eye[2]);
        camera.target_W = r.target.empty() ? framing.center_W
                                           : Eigen::Vector3d(r.target[0], r.target[1], r.target[2]);
        camera.fov_y_deg = r.fov;
        camera.width = r.width;
        camera.height = r.height;
        ValidateCamera(camera);
      }
    } catch (const std::exception& e) {
      throw InputError(std::string("--eye/--target/--fov/--width/--height: ") + e.what());
    }
    if (static_cast<long>(r.width) * r.options.supersample > kMaxFramebufferSize ||
        static_cast<long>(r.height) * r.options.supersample > kMaxFramebufferSize) {
      throw InputError("--width/--height × --supersample: " + std::to_string(r.width) + "x" +
                       std::to_string(r.height) + " × " + std::to_string(r.options.supersample) +
                       " exceeds the renderer's " + std::to_string(kMaxFramebufferSize) +
                       " pixels; lower --supersample or the size");
    }
  } catch (const InputError& e) {
    return error(e.what(), 2);
  } catch (const ModelError& e) {
    return error(e.what(), 2);
  } catch (const std::exception& e) {
    return error(e.what(), 3);
  }
  // Output (exit 3): the folder first, so that nothing is rendered in vain.
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path folder = fs::path(r.out).parent_path();
  if (folder.empty()) folder = ".";
  if (fs::is_directory(r.out, ec) || !fs::is_directory(folder, ec) ||
      ::access(folder.c_str(), W_OK | X_OK) != 0) {
    return error(r.out + ": cannot write the PNG there (a folder, or its folder " +
                     folder.string() + " does not exist or is not writable); choose another --out",
                 3);
  }
  try {
    if (r.caption.empty()) {
      r.caption.push_back(model.name + " - " +
                          (r.eye.empty() ? r.preset : std::string("free camera")) +
                          (r.pose.empty() ? std::string() : " - pose " + r.pose));
      std::ostringstream line;
      line.precision(3);
      for (const auto& [name, q] : r.joints) line << name << "=" << q << " ";
      if (!r.joints.empty()) r.caption.push_back(line.str());
    }
    scene.caption = r.caption;
    Renderer renderer;
    WritePng(r.out, renderer.Render(scene, camera, r.options));
  } catch (const InputError& e) {
    return error(e.what(), 2);
  } catch (const std::exception& e) {
    return error(r.out + ": " + e.what(), 3);
  }
  std::cout << "wrote " << r.out << " (" << r.width << "x" << r.height << ", "
            << (r.eye.empty() ? r.preset : std::string("free camera")) << ")\n";
  return 0;
}

}  // namespace reflex::render
