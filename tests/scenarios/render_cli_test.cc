// reflex_render's command line: bad input exits 2 with a message that names the flag and the
// fix (an empty --fov, an overflowing --width, no --urdf, --pose without --poses, an unknown
// pose, a pose of another robot, an unknown preset, flag or joint), an output that cannot be
// written exits 3 naming the path, and nothing is written in either case; a good command line
// writes the PNG at the size asked for, and a named pose and --joint change what it shows.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "render/png_writer.h"
#include "render/render_command.h"
#include "tests/run_command.h"

namespace reflex::render {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("reflex_render_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int Render(const std::string& args, std::string* output) {
  return tests::RunCommand(std::string(REFLEX_RENDER_COMMAND) + " " + args, output);
}

bool Empty(const fs::path& dir) { return fs::is_empty(dir); }

const std::string kAssets = REFLEX_ASSET_DIR;
const std::string kPanda = " --urdf " + kAssets + "/panda/panda.urdf";
const std::string kPandaPoses = " --poses " + kAssets + "/panda/poses.yaml";

TEST(RenderCliTest, BadValuesExitTwoNamingTheFlagAndTheFix) {
  const fs::path dir = Fresh("bad");
  const std::string out = kPanda + " --out " + (dir / "a.png").string();
  struct Case {
    std::string args, flag, fix;
  };
  const Case cases[] = {
      {"--fov ''", "--fov", "e.g. --fov 45"},
      {"--fov 200", "--fov", "(0, 180)"},
      {"--width 99999999999", "--width", "[1, 4096]"},
      {"--width 4097", "--width", "[1, 4096]"},
      {"--height -3", "--height", "[1, 4096]"},
      {"--supersample 9", "--supersample", "[1, 4]"},
      {"--pose ready", "--pose", "without --poses FILE"},
      {kPandaPoses, "--poses", "without --pose NAME"},
      {kPandaPoses + " --pose home", "--poses/--pose", "no pose 'home'; the file has: ready"},
      {"--poses " + kAssets + "/baxter/poses.yaml --pose neutral", "--poses/--pose",
       "'left_s0' is not a joint of panda"},
      {"--poses " + kAssets + "/panda/panda.urdf --pose ready",
       "--poses/--pose: ", "panda.urdf:3: error: not valid YAML"},
      {"--eye 1,nan,2", "--eye", "3 comma-separated numbers"},
      {"--preset fisheye", "--preset", "front | side | top | three_quarter"},
      {"--joint panda_joint1", "--joint", "NAME=VALUE"},
      {"--joint no_such_joint=1", "no_such_joint", "--joint"},
      {"--frobnicate", "--frobnicate", "--help"},
      {"--width", "--width", "expected a whole number"},  // takes --out as its value
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    std::string output;
    EXPECT_EQ(Render(c.args + out, &output), 2) << output;
    EXPECT_NE(output.find("reflex_render: error: "), std::string::npos) << output;
    EXPECT_NE(output.find(c.flag), std::string::npos) << output;
    EXPECT_NE(output.find(c.fix), std::string::npos) << output;
    EXPECT_EQ(output.find("vector::"), std::string::npos) << output;
    EXPECT_TRUE(Empty(dir));
  }
  std::string output;
  EXPECT_EQ(Render("--width 64" + kPanda, &output), 2) << output;  // no --out
  EXPECT_NE(output.find("--out"), std::string::npos) << output;
  // No --urdf: there is no default robot.
  EXPECT_EQ(Render("--width 64" + out.substr(kPanda.size()), &output), 2) << output;
  EXPECT_NE(output.find("--urdf FILE is required"), std::string::npos) << output;
  EXPECT_TRUE(Empty(dir));
}

TEST(RenderCliTest, AnUnwritableOutputExitsThreeNamingThePath) {
  const fs::path dir = Fresh("unwritable");
  std::string output;
  const fs::path target = dir / "missing" / "a.png";
  const std::string size = "--width 32 --height 24 --supersample 1" + kPanda;
  EXPECT_EQ(Render(size + " --out " + target.string(), &output), 3) << output;
  EXPECT_NE(output.find(target.string()), std::string::npos) << output;
  EXPECT_EQ(Render(size + " --out " + dir.string(), &output), 3) << output;  // a folder
  EXPECT_TRUE(Empty(dir));
}

TEST(RenderCliTest, AGoodCommandLineWritesThePng) {
  const fs::path dir = Fresh("good");
  std::string output;
  const fs::path png = dir / "a.png";
  const std::string size = "--width 48 --height 32 --supersample 1 --fov 40 --eye 2,-1,1";
  ASSERT_EQ(Render(size + kPanda + kPandaPoses + " --pose ready --out " + png.string(), &output), 0)
      << output;
  const Image image = ReadPng(png.string());
  EXPECT_EQ(image.width, 48);
  EXPECT_EQ(image.height, 32);
  EXPECT_EQ(Render("--help", &output), 0);
  EXPECT_NE(output.find("Exit status: 0 written, 2 bad input"), std::string::npos) << output;
  EXPECT_NE(output.find("--poses FILE --pose NAME"), std::string::npos) << output;
}

// The pose shows: the ready pose, the zero pose and the ready pose with --joint on top are three
// different pictures of the Panda (same camera, no caption), and Baxter renders its neutral pose.
TEST(RenderCliTest, ANamedPoseAndJointValuesChangeThePicture) {
  const fs::path dir = Fresh("poses");
  const std::string common = "--width 64 --height 48 --supersample 1 --eye 1.6,-1.2,1.0 " +
                             std::string("--target 0.2,0,0.5 --caption x") + kPanda;
  std::string output;
  const std::string zero = (dir / "zero.png").string();
  const std::string ready = (dir / "ready.png").string();
  const std::string turned = (dir / "turned.png").string();
  ASSERT_EQ(Render(common + " --out " + zero, &output), 0) << output;
  ASSERT_EQ(Render(common + kPandaPoses + " --pose ready --out " + ready, &output), 0) << output;
  ASSERT_EQ(Render(common + kPandaPoses + " --pose ready --joint panda_joint1=1.2 --out " + turned,
                   &output),
            0)
      << output;
  const Image a = ReadPng(zero), b = ReadPng(ready), c = ReadPng(turned);
  EXPECT_NE(a.rgba, b.rgba);
  EXPECT_NE(b.rgba, c.rgba);
  EXPECT_NE(a.rgba, c.rgba);
  ASSERT_EQ(Render("--width 48 --height 32 --supersample 1 --urdf " + kAssets +
                       "/baxter/baxter.urdf --poses " + kAssets +
                       "/baxter/poses.yaml --pose neutral --out " + (dir / "baxter.png").string(),
                   &output),
            0)
      << output;
  EXPECT_EQ(ReadPng((dir / "baxter.png").string()).width, 48);
}

// In-process: the parser refuses with reflex::InputError, the flag first.
TEST(RenderCliTest, ParserNamesTheFlag) {
  try {
    ParseRenderArgs({"--out", "a.png", "--fov", ""});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--fov: ", 0), 0u) << e.what();
  }
  const RenderRequest r =
      ParseRenderArgs({"--out", "a.png", "--urdf", "r.urdf", "--width", "100", "--fov", "30"});
  EXPECT_EQ(r.width, 100);
  EXPECT_EQ(r.fov, 30.0);
}

}  // namespace
}  // namespace reflex::render
