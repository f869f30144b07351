// The runs' videos (scenarios/video_encoder.h, output.video): a run with a moving obstacle gets
// video.mp4 by default, with one frame per 1 / video_fps seconds of the run at the (even) frame
// size, H.264 yuv420p with its index first (+faststart), the same bytes when encoded twice, and no
// frame files or temporary files left; a run with only static obstacles gets none unless
// `video: true`; `video: false` switches it off; without ffmpeg, or when ffmpeg fails, the run
// keeps its outcome and a note names the fix (with ffmpeg's own message); a folder whose name has
// a space and quotes works.
//
// The streams are checked with ffprobe, which comes with ffmpeg (a package of the main job, so
// of the tests too); the box order is read from the file itself.

#include <spawn.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "scenarios/runner.h"
#include "scenarios/scenario_loader.h"
#include "scenarios/video_encoder.h"

extern char** environ;

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

// A 1 s run at 10 frames/s and 96 x 71 pixels (the video rounds the height up to 72), with one
// obstacle whose motion law is `motion` and the output keys `output`.
std::string Scenario(const std::string& motion, const std::string& output = "") {
  return R"(
name: video_test
robot:
  urdf: baxter/baxter.urdf
  manipulability_reference: baxter/left_arm_manipulability.yaml
initial:
  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]
path:
  waypoints:
    - {time: 0.8, offset: [0, 0, 0.05]}
duration: 1.0
obstacles:
  - name: ball
    radius: 0.05
    motion: )" +
         motion +
         R"(
output:
  key_frames: false
  width: 96
  height: 71
  video_fps: 10
)" + output;
}

const std::string kMoving =
    "{type: oscillation, centre: [0.45, 0.45, 0.62], axis: [0, 0, 1], amplitude: 0.05, "
    "frequency: 1.0}";
const std::string kStatic = "{type: static, position: [0.45, 0.45, 0.62]}";

std::vector<engine::Scenario> Load(const std::string& text) {
  return scenarios::LoadScenarioFromString(text, "video_test.yaml", REFLEX_ASSET_DIR);
}

fs::path Fresh(const std::string& name) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("reflex_video_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

RunOutcome RunOne(const std::string& text, const fs::path& out) {
  RunOptions options;
  options.out = out;
  options.plots = false;
  options.quiet = true;
  options.jobs = 1;
  std::vector<RunOutcome> outcomes = RunAll(Load(text), options);
  EXPECT_EQ(outcomes.size(), 1u);
  return outcomes.at(0);
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Runs `argv` (no shell) and returns its standard output, or nullopt if it did not exit 0.
std::optional<std::string> Capture(const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe(fds) != 0) return std::nullopt;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<std::string> args = argv;
  std::vector<char*> c_args;
  for (std::string& a : args) c_args.push_back(a.data());
  c_args.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = ::posix_spawnp(&pid, c_args[0], &actions, nullptr, c_args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof(buffer))) > 0;) text.append(buffer, n);
  ::close(fds[0]);
  if (spawned != 0) return std::nullopt;
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  return text;
}

// ffprobe's key=value lines of the first video stream (frames counted by decoding them all).
std::map<std::string, std::string> Probe(const fs::path& mp4) {
  const auto text =
      Capture({"ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
               "stream=codec_name,pix_fmt,width,height,nb_read_frames,avg_frame_rate", "-of",
               "default=noprint_wrappers=1", "file:" + mp4.string()});
  EXPECT_TRUE(text.has_value()) << "ffprobe failed on " << mp4
                                << " (ffprobe comes with the Debian package ffmpeg)";
  std::map<std::string, std::string> fields;
  std::istringstream lines(text.value_or(""));
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return fields;
}

// The types of the top-level MP4 boxes, in file order.
std::vector<std::string> TopLevelBoxes(const std::string& file) {
  std::vector<std::string> boxes;
  std::size_t at = 0;
  while (at + 8 <= file.size()) {
    std::uint64_t size = 0;
    for (int i = 0; i < 4; ++i) size = size << 8 | static_cast<unsigned char>(file[at + i]);
    const std::string type = file.substr(at + 4, 4);
    if (size == 1 && at + 16 <= file.size()) {  // 64-bit size
      size = 0;
      for (int i = 8; i < 16; ++i) size = size << 8 | static_cast<unsigned char>(file[at + i]);
    }
    boxes.push_back(type);
    if (size < 8) break;
    at += size;
  }
  return boxes;
}

// Everything in `dir` whose name is not one of the run's ordinary files.
std::vector<std::string> Strays(const fs::path& dir) {
  std::vector<std::string> strays;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos || name.find("ffmpeg") != std::string::npos ||
        name == "frames" || e.is_directory()) {
      strays.push_back(name);
    }
  }
  return strays;
}

// Sets an environment variable for the scope (restoring the old value).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::string Joined(const std::vector<std::string>& notes) {
  std::string all;
  for (const std::string& n : notes) all += n + "\n";
  return all;
}

TEST(VideoTest, AMovingObstacleRunGetsAnMp4WithOneFramePerPeriodAtAnEvenSize) {
  const RunOutcome o = RunOne(Scenario(kMoving), Fresh("moving"));
  ASSERT_TRUE(o.ok) << o.error;
  ASSERT_EQ(o.video, "video.mp4") << Joined(o.notes);
  EXPECT_TRUE(o.notes.empty()) << Joined(o.notes);
  const fs::path mp4 = o.dir / o.video;
  ASSERT_TRUE(fs::is_regular_file(mp4));
  // Frames at t = 0, 0.1, ..., up to the last tick (t = 0.99 s: 100 ticks of 0.01 s): 10 for
  // this run, a video of 10 / (10 frames/s) = 1 s, the run's duration.
  ASSERT_NE(o.series, nullptr);
  EXPECT_NEAR(o.series->t.back(), 0.99, 1e-9);
  const int expected_frames = static_cast<int>(std::floor(o.series->t.back() * 10 + 1e-9)) + 1;
  EXPECT_EQ(expected_frames, 10);
  const auto probe = Probe(mp4);
  EXPECT_EQ(probe.at("codec_name"), "h264");
  EXPECT_EQ(probe.at("pix_fmt"), "yuv420p");
  EXPECT_EQ(probe.at("width"), "96");
  EXPECT_EQ(probe.at("height"), "72");  // 71 rounded up: yuv420p needs even sizes
  EXPECT_EQ(probe.at("avg_frame_rate"), "10/1");
  EXPECT_EQ(probe.at("nb_read_frames"), std::to_string(expected_frames));
  // +faststart: the index (moov) before the media data (mdat), so that browsers start at once.
  const std::string file = Slurp(mp4);
  const std::vector<std::string> boxes = TopLevelBoxes(file);
  const auto moov = std::find(boxes.begin(), boxes.end(), "moov");
  const auto mdat = std::find(boxes.begin(), boxes.end(), "mdat");
  ASSERT_NE(moov, boxes.end());
  ASSERT_NE(mdat, boxes.end());
  EXPECT_LT(moov - boxes.begin(), mdat - boxes.begin());
  // No frame files, no temporary file, no ffmpeg log; summary.json names the video.
  EXPECT_TRUE(Strays(o.dir).empty()) << Strays(o.dir).front();
  EXPECT_NE(Slurp(o.dir / "summary.json").find("\"video\": \"video.mp4\""), std::string::npos);
  EXPECT_NE(Slurp(o.dir / "summary.json").find("\"notes\": []"), std::string::npos);

  // Deterministic: the same run encodes to the same bytes (one encoder thread, bit-exact).
  const RunOutcome again = RunOne(Scenario(kMoving), Fresh("moving_again"));
  ASSERT_EQ(again.video, "video.mp4");
  EXPECT_EQ(Slurp(again.dir / again.video), file);
}

TEST(VideoTest, StaticObstaclesGetNoVideoUnlessAskedAndVideoFalseSwitchesItOff) {
  const RunOutcome still = RunOne(Scenario(kStatic), Fresh("static"));
  ASSERT_TRUE(still.ok) << still.error;
  EXPECT_EQ(still.video, "");
  EXPECT_FALSE(fs::exists(still.dir / "video.mp4"));
  EXPECT_TRUE(still.notes.empty()) << Joined(still.notes);
  EXPECT_NE(Slurp(still.dir / "summary.json").find("\"video\": \"\""), std::string::npos);

  const RunOutcome asked = RunOne(Scenario(kStatic, "  video: true\n"), Fresh("static_on"));
  ASSERT_EQ(asked.video, "video.mp4") << Joined(asked.notes);
  EXPECT_EQ(Probe(asked.dir / "video.mp4").at("nb_read_frames"), "10");

  const RunOutcome off = RunOne(Scenario(kMoving, "  video: false\n"), Fresh("moving_off"));
  EXPECT_EQ(off.video, "");
  EXPECT_FALSE(fs::exists(off.dir / "video.mp4"));

  // HasMovingObstacle / WantsVideo on the loaded scenarios (a static obstacle beside a moving
  // one still moves the scene).
  EXPECT_FALSE(HasMovingObstacle(Load(Scenario(kStatic))[0]));
  EXPECT_TRUE(HasMovingObstacle(Load(Scenario(kMoving))[0]));
  EXPECT_TRUE(WantsVideo(Load(Scenario(kMoving))[0]));
  EXPECT_FALSE(WantsVideo(Load(Scenario(kMoving, "  video: false\n"))[0]));
  EXPECT_TRUE(WantsVideo(Load(Scenario(kStatic, "  video: true\n"))[0]));
}

TEST(VideoTest, WithoutFfmpegTheRunKeepsItsOutcomeAndANoteNamesThePackageAndTheFix) {
  {
    // No ffmpeg on PATH (an empty folder) and no override.
    const fs::path empty = Fresh("empty_path");
    fs::create_directories(empty);
    ScopedEnv no_override("REFLEX_FFMPEG", "");  // empty: not set
    ScopedEnv path("PATH", empty.string());
    const RunOutcome o = RunOne(Scenario(kMoving), Fresh("no_ffmpeg"));
    ASSERT_TRUE(o.ok) << o.error;
    EXPECT_EQ(o.video, "");
    ASSERT_EQ(o.notes.size(), 1u) << Joined(o.notes);
    EXPECT_NE(o.notes[0].find("ffmpeg is not installed"), std::string::npos) << o.notes[0];
    EXPECT_NE(o.notes[0].find("Debian package ffmpeg"), std::string::npos) << o.notes[0];
    EXPECT_NE(o.notes[0].find("apt-get install ffmpeg"), std::string::npos) << o.notes[0];
    EXPECT_FALSE(fs::exists(o.dir / "video.mp4"));
    EXPECT_TRUE(Strays(o.dir).empty());
    EXPECT_NE(Slurp(o.dir / "summary.json").find("apt-get install ffmpeg"), std::string::npos);
  }
  {
    // REFLEX_FFMPEG naming a file that does not exist.
    ScopedEnv ffmpeg("REFLEX_FFMPEG", "/nonexistent/ffmpeg");
    const RunOutcome o = RunOne(Scenario(kMoving), Fresh("bad_override"));
    ASSERT_TRUE(o.ok) << o.error;
    EXPECT_EQ(o.video, "");
    ASSERT_EQ(o.notes.size(), 1u) << Joined(o.notes);
    EXPECT_NE(o.notes[0].find("REFLEX_FFMPEG=/nonexistent/ffmpeg is not an executable file"),
              std::string::npos)
        << o.notes[0];
    EXPECT_NE(o.notes[0].find("Fix: unset REFLEX_FFMPEG"), std::string::npos) << o.notes[0];
  }
}

// A stand-in ffmpeg that fails: it prints a message on standard error and exits 3, after reading
// all its input (`reads`: the failure comes at the end) or at once (the frames hit a closed pipe).
fs::path FailingFfmpeg(const std::string& name, bool reads) {
  const fs::path dir = Fresh(name);
  fs::create_directories(dir);
  const fs::path script = dir / "ffmpeg";
  std::ofstream(script) << "#!/bin/sh\n"
                        << (reads ? "cat >/dev/null\n" : "exec 0<&-\n")
                        << "echo 'stand-in: Encoder not found' >&2\nexit 3\n";
  fs::permissions(script, fs::perms::owner_all);
  return script;
}

TEST(VideoTest, AFailingFfmpegLeavesNoFileAndItsMessageIsInTheNote) {
  for (const bool reads : {true, false}) {
    SCOPED_TRACE(reads ? "fails after reading the frames" : "fails without reading");
    ScopedEnv ffmpeg("REFLEX_FFMPEG",
                     FailingFfmpeg(reads ? "failing_reads" : "failing_closes", reads).string());
    const RunOutcome o = RunOne(Scenario(kMoving), Fresh("failing"));
    ASSERT_TRUE(o.ok) << o.error;  // the run itself is whole
    EXPECT_EQ(o.video, "");
    ASSERT_EQ(o.notes.size(), 1u) << Joined(o.notes);
    EXPECT_NE(o.notes[0].find("no video: video.mp4: "), std::string::npos) << o.notes[0];
    EXPECT_NE(o.notes[0].find("exited with status 3"), std::string::npos) << o.notes[0];
    EXPECT_NE(o.notes[0].find("ffmpeg said: stand-in: Encoder not found"), std::string::npos)
        << o.notes[0];
    EXPECT_FALSE(fs::exists(o.dir / "video.mp4"));
    EXPECT_TRUE(Strays(o.dir).empty()) << Strays(o.dir).front();
  }
}

TEST(VideoTest, AFolderNameWithASpaceAndQuotesWorks) {
  const fs::path out = Fresh("space and 'quotes' \"too\" $(echo no)");
  const RunOutcome o = RunOne(Scenario(kMoving), out);
  ASSERT_EQ(o.video, "video.mp4") << Joined(o.notes);
  EXPECT_EQ(o.dir.parent_path().parent_path(), out);
  EXPECT_EQ(Probe(o.dir / "video.mp4").at("nb_read_frames"), "10");
}

TEST(VideoTest, TheWriterRefusesOddSizesAndFramesOfAnotherSize) {
  const fs::path dir = Fresh("writer");
  fs::create_directories(dir);
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", 95, 72, 10.0), std::invalid_argument);
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", 96, 72, 0.0), std::invalid_argument);
  Mp4Writer writer(dir / "b.mp4", 16, 16, 5.0);
  EXPECT_THROW(writer.Add(render::Image(16, 18)), std::invalid_argument);
  for (int i = 0; i < 3; ++i) writer.Add(render::Image(16, 16));
  writer.Finish();
  EXPECT_EQ(Probe(dir / "b.mp4").at("nb_read_frames"), "3");
  // Abandoned before Finish(): nothing is left.
  {
    Mp4Writer abandoned(dir / "c.mp4", 16, 16, 5.0);
    abandoned.Add(render::Image(16, 16));
  }
  EXPECT_FALSE(fs::exists(dir / "c.mp4"));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"b.mp4"});
}

}  // namespace
}  // namespace reflex::scenarios
