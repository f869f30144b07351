#pragma once

/// @file
/// The fixed scenes of the image snapshot tests, shared by the test (snapshot_test.cc) and the
/// golden regeneration tool (render_snapshots_main.cc), and the comparison tolerance.

#include <string>
#include <vector>

#include "render/camera.h"
#include "render/image_diff.h"
#include "render/scene.h"
#include "world/robot_model.h"

namespace reflex::render::testing {

/// Golden image size: small enough to keep the PNGs in the repository tiny.
inline constexpr int kSnapshotWidth = 320;
inline constexpr int kSnapshotHeight = 240;

/// The snapshot tolerance (see render/README.md, "Image snapshots"): a pixel differs when a
/// channel is off by more than 24 levels, and at most 0.01% of the pixels (7 of 76800) may
/// differ. Measured at 320x240: llvmpipe against softpipe (GALLIUM_DRIVER=softpipe, a different
/// rasteriser and shader back end) differs in at most 3 pixels per golden, whereas moving one
/// arm link by 1 cm in the image plane changes at least 19 pixels (the small wrist) and 50-105
/// for the bigger links, and recolouring one link by 0.15 in one channel at least 36.
inline constexpr ImageTolerance kSnapshotTolerance{24, 1e-4};

/// One snapshot: a scene, the camera, and the golden's file name (`<name>.png`).
struct SnapshotCase {
  std::string name;
  Scene scene;
  Camera camera;
};

/// Baxter's URDF from the repository's assets.
world::RobotModel LoadBaxter();

/// The framing the snapshot goldens of Baxter were drawn with.
Framing BaxterSnapshotFraming();

/// The left arm joint positions (left_s0, left_s1, left_e0, left_e1, left_w0, left_w1, left_w2)
/// of the "neutral" pose.
std::vector<double> NeutralLeftArm();

/// The scene of Baxter with the left arm at `q_left` (7 values; every other joint at 0).
Scene BaxterScene(const world::RobotModel& model, const std::vector<double>& q_left);

/// Every snapshot case: zero and neutral pose from the four presets, and the neutral pose with
/// two obstacles, their d_i/d_s shells, reference and actual hand paths and closest-point
/// segments.
std::vector<SnapshotCase> MakeSnapshotCases(const world::RobotModel& model);

/// A copy of `scene` with every shape of link `link` (shape names "<link>/...") moved by p_W.
Scene DisplaceLink(const Scene& scene, const std::string& link, const Eigen::Vector3d& p_W);

/// A copy of `scene` with every shape of link `link` recoloured to `rgba`.
Scene RecolourLink(const Scene& scene, const std::string& link, const Rgba& rgba);

/// Where the goldens live (the repository's tests/snapshots) and where failing tests write the
/// actual and diff images (in the build folder).
std::string GoldenDir();
std::string FailureOutputDir();

}  // namespace reflex::render::testing
