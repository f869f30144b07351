// Image snapshot tests: every case of snapshot_cases.h is rendered and compared with its golden
// in tests/snapshots under kSnapshotTolerance; a failure writes the actual and a diff image to the
// build folder and prints where. Also checks that the tolerance is tight enough to catch a link
// moved by 1 cm and a changed colour, and that rendering is deterministic.

#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "render/image_diff.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "tests/render/snapshot_cases.h"

namespace reflex::render::testing {
namespace {

const world::RobotModel& Baxter() {
  static const world::RobotModel model = LoadBaxter();
  return model;
}

const std::vector<SnapshotCase>& Cases() {
  static const std::vector<SnapshotCase> cases = MakeSnapshotCases(Baxter());
  return cases;
}

const SnapshotCase& FindCase(const std::string& name) {
  for (const SnapshotCase& snapshot : Cases()) {
    if (snapshot.name == name) return snapshot;
  }
  throw std::runtime_error("no snapshot case " + name);
}

Renderer& SharedRenderer() {
  static Renderer renderer;
  return renderer;
}

Image Golden(const std::string& name) { return ReadPng(GoldenDir() + "/" + name + ".png"); }

std::string Describe(const ImageComparison& result) {
  return std::to_string(result.differing_pixels) + " pixels (" +
         std::to_string(100.0 * result.differing_fraction) + "%) differ by more than " +
         std::to_string(kSnapshotTolerance.max_channel_difference) + " (allowed " +
         std::to_string(100.0 * kSnapshotTolerance.max_differing_fraction) +
         "%), max channel difference " + std::to_string(result.max_difference);
}

class SnapshotTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SnapshotTest, MatchesGolden) {
  const SnapshotCase& snapshot = FindCase(GetParam());
  const Image actual = SharedRenderer().Render(snapshot.scene, snapshot.camera);
  const std::string golden_path = GoldenDir() + "/" + snapshot.name + ".png";
  const Image golden = ReadPng(golden_path);
  const ImageComparison result = CompareImages(actual, golden, kSnapshotTolerance);
  if (!result.matches) {
    ::mkdir(FailureOutputDir().c_str(), 0755);
    const std::string actual_path = FailureOutputDir() + "/" + snapshot.name + "_actual.png";
    const std::string diff_path = FailureOutputDir() + "/" + snapshot.name + "_diff.png";
    WritePng(actual_path, actual);
    WritePng(diff_path, MakeDiffImage(actual, golden, kSnapshotTolerance.max_channel_difference));
    std::cout << "Snapshot '" << snapshot.name << "' differs from " << golden_path << ".\n"
              << "  actual: " << actual_path << "\n  diff:   " << diff_path << "\n"
              << "If the change is intended, regenerate the goldens (render/README.md).\n";
  }
  EXPECT_TRUE(result.same_size) << "golden " << golden_path << " is " << golden.width << "x"
                                << golden.height << ", actual " << actual.width << "x"
                                << actual.height;
  EXPECT_TRUE(result.matches) << snapshot.name << ": " << Describe(result);
}

std::vector<std::string> CaseNames() {
  std::vector<std::string> names;
  for (const SnapshotCase& snapshot : Cases()) names.push_back(snapshot.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Goldens, SnapshotTest, ::testing::ValuesIn(CaseNames()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });

TEST(SnapshotGoldens, AreSmall) {
  for (const SnapshotCase& snapshot : Cases()) {
    struct stat info {};
    const std::string path = GoldenDir() + "/" + snapshot.name + ".png";
    ASSERT_EQ(::stat(path.c_str(), &info), 0) << path;
    EXPECT_LT(info.st_size, 200 * 1024) << path;
  }
}

// A 1 cm displacement of a single arm link, in the image plane, must fail the comparison.
// The camera's right and up axes are the rows of the view matrix.
TEST(SnapshotSensitivity, OneCentimetreLinkDisplacementFails) {
  for (const std::string case_name : {"neutral_front", "neutral_three_quarter", "zero_top"}) {
    const SnapshotCase& snapshot = FindCase(case_name);
    const Image golden = Golden(case_name);
    const Eigen::Matrix4d view = ViewMatrix(snapshot.camera);
    for (const std::string link : {"left_upper_elbow", "left_lower_forearm", "left_wrist"}) {
      for (int axis = 0; axis < 2; ++axis) {
        const Eigen::Vector3d offset = 0.01 * view.block<1, 3>(axis, 0).transpose();
        const Image moved =
            SharedRenderer().Render(DisplaceLink(snapshot.scene, link, offset), snapshot.camera);
        const ImageComparison result = CompareImages(moved, golden, kSnapshotTolerance);
        EXPECT_FALSE(result.matches)
            << case_name << ": " << link << " moved 1 cm along camera "
            << (axis == 0 ? "right" : "up") << " still matches: " << Describe(result);
      }
    }
  }
}

// Changing a link's colour must fail too, even a modest change of one channel by 0.15.
TEST(SnapshotSensitivity, ColourChangeFails) {
  const SnapshotCase& snapshot = FindCase("neutral_three_quarter");
  const Image golden = Golden(snapshot.name);
  const std::vector<std::pair<std::string, Rgba>> changes = {
      {"left_upper_forearm", Rgba(0.72, 0.23, 0.08, 1.0)},  // Red link, more green.
      {"left_lower_elbow", Rgba(0.25, 0.1, 0.1, 1.0)},      // Black link, redder.
      {"left_wrist", Rgba(0.1, 0.1, 0.25, 1.0)}};           // Small black link, bluer.
  for (const auto& [link, rgba] : changes) {
    const Image recoloured =
        SharedRenderer().Render(RecolourLink(snapshot.scene, link, rgba), snapshot.camera);
    const ImageComparison result = CompareImages(recoloured, golden, kSnapshotTolerance);
    EXPECT_FALSE(result.matches) << link << " recoloured still matches: " << Describe(result);
  }
}

TEST(SnapshotDeterminism, SameSceneGivesIdenticalBytes) {
  const SnapshotCase& snapshot = FindCase("obstacles_three_quarter");
  const Image first = SharedRenderer().Render(snapshot.scene, snapshot.camera);
  const Image second = SharedRenderer().Render(snapshot.scene, snapshot.camera);
  Renderer fresh;
  const Image third = fresh.Render(snapshot.scene, snapshot.camera);
  EXPECT_EQ(first.rgba, second.rgba);
  EXPECT_EQ(first.rgba, third.rgba);
  // And the PNG encoding is deterministic as well.
  ::mkdir(FailureOutputDir().c_str(), 0755);
  const std::string a = FailureOutputDir() + "/determinism_a.png";
  const std::string b = FailureOutputDir() + "/determinism_b.png";
  WritePng(a, first);
  WritePng(b, second);
  auto slurp = [](const std::string& path) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    std::vector<char> bytes;
    if (file == nullptr) return bytes;
    char buffer[4096];
    size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0) {
      bytes.insert(bytes.end(), buffer, buffer + n);
    }
    std::fclose(file);
    return bytes;
  };
  const std::vector<char> bytes_a = slurp(a);
  EXPECT_FALSE(bytes_a.empty());
  EXPECT_EQ(bytes_a, slurp(b));
  std::remove(a.c_str());
  std::remove(b.c_str());
}

}  // namespace
}  // namespace reflex::render::testing
