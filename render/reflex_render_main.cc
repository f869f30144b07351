// reflex_render: renders a URDF (Baxter by default) at given joint angles with a camera preset
// and writes a PNG, for humans to look at (render/render_command.h; `reflex_render --help`).
//
//   reflex_render --out baxter.png [--preset three_quarter] [--width 640] [--height 480]
//                 [--neutral] [--left q0,q1,...,q6] [--joint name=value]... [--supersample 2]
//                 [--urdf path] [--caption "text"]

#include <string>
#include <vector>

#include "render/render_command.h"

int main(int argc, char** argv) {
  return reflex::render::RenderMain(std::vector<std::string>(argv + 1, argv + argc),
                                    std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
}
