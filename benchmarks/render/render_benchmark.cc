// Rendering a 640x480 frame of the Baxter scene (neutral pose, three-quarter camera) with the
// default 2x supersampling, and variants without anti-aliasing and with obstacles and paths.

#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "render/camera.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace {

namespace rr = reflex::render;

rr::Scene BaxterScene() {
  const reflex::world::RobotModel model =
      reflex::world::LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
  const std::map<std::string, double> neutral = {
      {"left_s1", -0.55}, {"left_e1", 0.75}, {"left_w1", 1.26}};
  rr::Scene scene;
  rr::AddRobot(model, reflex::world::ComputeLinkPoses(model, neutral), &scene);
  scene.caption = {"Baxter, neutral pose"};
  return scene;
}

void RenderFrame(benchmark::State& state, int supersample, bool extras) {
  rr::Scene scene = BaxterScene();
  if (extras) {
    rr::AddObstacle(Eigen::Vector3d(0.85, 0.55, 0.05), 0.07, &scene, 0.15, 0.05);
    rr::AddObstacle(Eigen::Vector3d(0.55, 1.2, 0.45), 0.05, &scene, 0.15, 0.05);
    rr::Polyline path;
    for (int i = 0; i <= 200; ++i) {
      path.points_W.push_back(Eigen::Vector3d(0.6, 0.5 + 0.004 * i, 0.2));
    }
    scene.polylines.push_back(path);
  }
  const rr::Camera camera = rr::CameraPreset("three_quarter", rr::FrameScene(scene, 0.1), 640, 480);
  rr::RenderOptions options;
  options.supersample = supersample;
  rr::Renderer renderer;
  for (auto _ : state) {
    rr::Image image = renderer.Render(scene, camera, options);
    benchmark::DoNotOptimize(image.rgba.data());
  }
}

void BM_RenderBaxter640x480(benchmark::State& state) { RenderFrame(state, 2, false); }
void BM_RenderBaxter640x480NoAa(benchmark::State& state) { RenderFrame(state, 1, false); }
void BM_RenderBaxter640x480Obstacles(benchmark::State& state) { RenderFrame(state, 2, true); }

BENCHMARK(BM_RenderBaxter640x480)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderBaxter640x480NoAa)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderBaxter640x480Obstacles)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
