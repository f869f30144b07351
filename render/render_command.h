#pragma once

/// @file
/// reflex_render's command line, callable in-process (the program and the fuzz target
/// reflex_render_cli share it).
///
/// Exit codes: 0 the PNG was written (or --help), 2 bad input (a flag, a value, the URDF, a
/// joint name, the poses file or pose: the message names the flag and the fix; nothing
/// written), 3 the PNG could not be written or the renderer failed (the message names the path;
/// the PNG is written atomically, so nothing half-written is left).

#include <map>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace reflex::render {

/// What the command line asks for.
struct RenderRequest {
  bool help = false;  ///< --help or -h: print the usage, nothing else.
  std::string out;
  std::string preset = "three_quarter";
  std::string urdf;   ///< The robot model (required).
  std::string poses;  ///< A poses file (world/named_poses.h); given together with `pose`.
  std::string pose;   ///< The named pose of `poses` to start from; --joint values override it.
  int width = 640;
  int height = 480;
  RenderOptions options;
  std::map<std::string, double> joints;
  std::vector<std::string> caption;
  std::vector<double> eye;     ///< Empty: the preset's camera.
  std::vector<double> target;  ///< Empty: the centre of the robot's framing.
  double fov = 45.0;
};

/// The usage text.
const char* RenderUsage();

/// Parses the arguments after the program name.
/// @throws reflex::InputError naming the flag, what was found and what is expected.
RenderRequest ParseRenderArgs(const std::vector<std::string>& args);

/// Parses, loads the URDF (and the pose), renders and writes the PNG; prints errors to stderr.
/// Never throws. @return the exit code (see the file comment).
int RenderMain(const std::vector<std::string>& args);

}  // namespace reflex::render
