// reflex_render_snapshots: writes or checks the golden images of the render snapshot tests.
//
//   reflex_render_snapshots --write-goldens DIR   render every case to DIR/<name>.png
//   reflex_render_snapshots --compare DIR         compare every case with DIR/<name>.png and
//                                                 print the differences (exit 1 on a mismatch)
//   reflex_render_snapshots --preview DIR WxH     render every case at another size, for humans

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "render/image_diff.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "tests/render/snapshot_cases.h"

namespace {

namespace rr = reflex::render;

int Run(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  const bool preview = mode == "--preview" && argc == 4;
  if (!preview && (argc != 3 || (mode != "--write-goldens" && mode != "--compare"))) {
    std::cerr << "Usage: reflex_render_snapshots --write-goldens DIR | --compare DIR | "
                 "--preview DIR WxH\n";
    return 2;
  }
  const bool write = mode == "--write-goldens" || preview;
  int width = 0;
  int height = 0;
  if (preview && std::sscanf(argv[3], "%dx%d", &width, &height) != 2) {
    std::cerr << "reflex_render_snapshots: --preview: size must be WxH, e.g. 640x480\n";
    return 2;
  }
  const std::string dir = argv[2];
  const reflex::world::RobotModel model = rr::testing::LoadBaxter();
  rr::Renderer renderer;
  bool all_match = true;
  for (rr::testing::SnapshotCase& snapshot : rr::testing::MakeSnapshotCases(model)) {
    if (preview) {
      snapshot.camera.width = width;
      snapshot.camera.height = height;
    }
    const rr::Image image = renderer.Render(snapshot.scene, snapshot.camera);
    const std::string path = dir + "/" + snapshot.name + ".png";
    if (write) {
      rr::WritePng(path, image);
      std::cout << "wrote " << path << "\n";
      continue;
    }
    const rr::ImageComparison result =
        rr::CompareImages(image, rr::ReadPng(path), rr::testing::kSnapshotTolerance);
    all_match = all_match && result.matches;
    std::cout << snapshot.name << ": " << (result.matches ? "match" : "MISMATCH") << ", "
              << result.differing_pixels << " pixels (" << 100.0 * result.differing_fraction
              << "%) beyond " << rr::testing::kSnapshotTolerance.max_channel_difference
              << ", max channel difference " << result.max_difference << "\n";
  }
  return all_match ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "reflex_render_snapshots: error: " << e.what() << "\n";
    return 1;
  }
}
