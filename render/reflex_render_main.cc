// reflex_render: renders a URDF at given joint angles with a camera preset and writes a PNG, for
// humans to look at (render/render_command.h; `reflex_render --help`).
//
//   reflex_render --urdf assets/panda/panda.urdf --out panda.png [--preset three_quarter]
//                 [--poses assets/panda/poses.yaml --pose ready] [--joint name=value]...
//                 [--width 640] [--height 480] [--supersample 2] [--caption "text"]

#include <string>
#include <vector>

#include "render/render_command.h"

int main(int argc, char** argv) {
  return reflex::render::RenderMain(std::vector<std::string>(argv + 1, argv + argc));
}
