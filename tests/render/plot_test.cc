// Unit tests of reflex::plot (render/plot.h): PNG and SVG output, their size and content, input
// errors and unwritable paths, determinism, silence and calls from two threads. The demo test
// writes plot_demo.png and plot_demo_grid.png (and SVGs) under <build>/tests/render/plot_test/
// for humans to look at.

#include "render/plot.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ik/errors.h"
#include "render/image.h"
#include "render/png_writer.h"

// LeakSanitizer (the sanitizer build): pango keeps its fontconfig font cache for the life of the
// process, and LSan reports it (about 180 KB after one figure, 920 KB after this whole file, the
// same after 1 or 3 repetitions of a test, so it does not grow per plot). Every reported stack
// ends inside the uninstrumented libfontconfig.so.1, which Reflex never calls directly.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

namespace reflex::render {
namespace {

namespace fs = std::filesystem;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

fs::path OutDir() {
  const fs::path dir = fs::path(REFLEX_TEST_OUT_DIR) / "plot_test";
  fs::create_directories(dir);
  return dir;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// A deterministic pseudo-random number in [-1, 1] (a hash of i).
double Noise(int i) {
  unsigned h = static_cast<unsigned>(i) + 0x9E3779B9u;
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return static_cast<double>(h & 0xFFFF) / 32767.5 - 1.0;
}

PlotSpec DemoSpec() {
  PlotSpec spec;
  spec.title = "Manipulability along the path (α = 0, 1000, 5000)";
  spec.x_label = "t / s";
  spec.y_label = "m / m_max";
  const double alphas[3] = {0.0, 1000.0, 5000.0};
  for (int c = 0; c < 3; ++c) {
    PlotSeries s;
    s.label = "α = " + std::to_string(static_cast<int>(alphas[c]));
    for (int i = 0; i <= 400; ++i) {
      const double t = 0.01 * i;
      s.x.push_back(t);
      s.y.push_back(0.45 + 0.12 * c + 0.15 * std::sin(1.3 * t + c) * std::exp(-0.2 * t) +
                    0.01 * Noise(i + 1000 * c));
    }
    spec.series.push_back(std::move(s));
  }
  spec.lines.push_back({0.3, "d_i", false, PlotStyle::kDashed, PlotColor(0.6, 0.1, 0.1), 1.2});
  spec.lines.push_back({0.2, "d_s", false, PlotStyle::kDashed, std::nullopt, 1.2});
  return spec;
}

// Seven panels: joint angles against their limits.
PlotGrid DemoGrid() {
  const double lower[7] = {-1.70, -2.147, -3.05, -0.05, -3.059, -1.571, -3.059};
  const double upper[7] = {1.70, 1.047, 3.05, 2.618, 3.059, 2.094, 3.059};
  const char* names[7] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  PlotGrid grid;
  grid.title = "Left arm joints against their limits (α = 5000)";
  grid.rows = 2;
  grid.cols = 4;
  for (int j = 0; j < 7; ++j) {
    PlotSpec p;
    p.title = std::string("q_") + std::to_string(j + 1) + " (" + names[j] + ")";
    p.x_label = "t / s";
    p.y_label = "q / rad";
    PlotSeries q;
    q.label = "q";
    PlotSeries qd;
    qd.label = "q_ref";
    qd.style = PlotStyle::kDashed;
    for (int i = 0; i <= 200; ++i) {
      const double t = 0.02 * i;
      const double mid = 0.5 * (lower[j] + upper[j]);
      const double amp = 0.45 * (upper[j] - lower[j]);
      q.x.push_back(t);
      q.y.push_back(mid + amp * std::sin(0.6 * t + j));
      qd.x.push_back(t);
      qd.y.push_back(mid + amp * std::sin(0.6 * t + j + 0.15));
    }
    p.series = {q, qd};
    p.lines.push_back({lower[j], "lower", false, PlotStyle::kDashed, std::nullopt, 1.2});
    p.lines.push_back({upper[j], "upper", false, PlotStyle::kDashed, std::nullopt, 1.2});
    grid.panels.push_back(std::move(p));
  }
  return grid;
}

int NonWhitePixels(const Image& image) {
  int count = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      if (p[0] < 240 || p[1] < 240 || p[2] < 240) ++count;
    }
  }
  return count;
}

int RedPixels(const Image& image, int x0, int x1, int y0, int y1) {
  int count = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      if (p[0] > 200 && p[1] < 60 && p[2] < 60) ++count;
    }
  }
  return count;
}

void ExpectInputError(const PlotSpec& spec, const fs::path& png, const std::string& needle,
                      int width = 960, int height = 600) {
  try {
    WritePlot(spec, png, {}, width, height);
    ADD_FAILURE() << "no exception; expected one mentioning " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(png)) << png;
}

TEST(PlotTest, WritesPngOfRequestedSizeThatIsNotBlank) {
  const fs::path png = OutDir() / "size.png";
  fs::remove(png);
  WritePlot(DemoSpec(), png, {}, 640, 400);
  const Image image = ReadPng(png.string());
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 400);
  const int ink = NonWhitePixels(image);
  EXPECT_GT(ink, 640 * 400 / 50) << "fewer than 2 % of the pixels are not white";
  EXPECT_LT(ink, 640 * 400 / 2) << "the background is not white";
  EXPECT_EQ(image.pixel(0, 0)[0], 255);  // white corner
}

TEST(PlotTest, PureRedSeriesLeavesRedPixelsInThePlotArea) {
  PlotSpec spec;
  spec.x_label = "x";
  spec.y_label = "y";
  PlotSeries s;
  s.rgb = PlotColor(1.0, 0.0, 0.0);
  s.width = 3.0;
  s.x = {0.0, 1.0};
  s.y = {0.0, 1.0};
  spec.series.push_back(s);
  const fs::path png = OutDir() / "red.png";
  WritePlot(spec, png, {}, 400, 300);
  const Image image = ReadPng(png.string());
  // The diagonal crosses the middle of the image.
  EXPECT_GT(RedPixels(image, 150, 250, 100, 200), 100);

  spec.series[0].rgb = PlotColor(0.0, 0.0, 1.0);
  WritePlot(spec, png, {}, 400, 300);
  EXPECT_EQ(RedPixels(ReadPng(png.string()), 0, 400, 0, 300), 0);
}

TEST(PlotTest, WritesSvg) {
  const fs::path png = OutDir() / "svg.png";
  const fs::path svg = OutDir() / "svg.svg";
  fs::remove(svg);
  WritePlot(DemoSpec(), png, svg);
  const std::string text = ReadBytes(svg);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("width=\"960"), std::string::npos) << text.substr(0, 300);
}

TEST(PlotTest, UnwritableFolderThrowsWithThePathAndLeavesNoFile) {
  ExpectInputError(DemoSpec(), "/proc/nonexistent/plot.png", "/proc/nonexistent/plot.png");

  const fs::path file = OutDir() / "regular_file";
  std::ofstream(file) << "not a folder";
  ExpectInputError(DemoSpec(), file / "plot.png", (file / "plot.png").string());

  // A good PNG path with a bad SVG path writes neither.
  const fs::path png = OutDir() / "bad_svg.png";
  fs::remove(png);
  EXPECT_THROW(WritePlot(DemoSpec(), png, "/proc/nonexistent/plot.svg"), InputError);
  EXPECT_FALSE(fs::exists(png));

  for (const auto& entry : fs::directory_iterator(OutDir())) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST(PlotTest, FolderAsFileNameThrows) {
  try {
    WritePlot(DemoSpec(), OutDir());
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
}

TEST(PlotTest, MismatchedXAndYThrows) {
  PlotSpec spec;
  PlotSeries s;
  s.label = "q1";
  s.x = {0.0, 1.0, 2.0};
  s.y = {0.0, 1.0};
  spec.series.push_back(s);
  ExpectInputError(spec, OutDir() / "mismatch.png", "x has 3 values but y has 2");
  ExpectInputError(spec, OutDir() / "mismatch.png", "series 0 (\"q1\")");
}

TEST(PlotTest, NothingToPlotThrows) {
  ExpectInputError(PlotSpec{}, OutDir() / "empty.png", "nothing to plot");

  PlotSpec all_nan;
  PlotSeries s;
  s.x = {kNan, 1.0};
  s.y = {0.0, kNan};
  all_nan.series.push_back(s);
  ExpectInputError(all_nan, OutDir() / "all_nan.png", "nothing to plot");

  PlotGrid grid;
  EXPECT_THROW(WritePlotGrid(grid, OutDir() / "empty_grid.png"), InputError);
  grid = DemoGrid();
  grid.rows = 1;
  grid.cols = 3;
  EXPECT_THROW(WritePlotGrid(grid, OutDir() / "small_grid.png"), InputError);
  EXPECT_FALSE(fs::exists(OutDir() / "small_grid.png"));
}

TEST(PlotTest, OtherBadInputsThrow) {
  const fs::path png = OutDir() / "bad.png";
  fs::remove(png);
  EXPECT_THROW(WritePlot(DemoSpec(), png, {}, 0, 600), InputError);
  EXPECT_THROW(WritePlot(DemoSpec(), png, {}, 960, -1), InputError);
  EXPECT_THROW(WritePlot(DemoSpec(), ""), InputError);
  EXPECT_THROW(WritePlot(DemoSpec(), png, png), InputError);
  ExpectInputError(DemoSpec(), png, "too small", 40, 30);  // no room for the labels

  PlotSpec spec = DemoSpec();
  spec.lines[0].value = kNan;
  ExpectInputError(spec, png, "line 0 (\"d_i\")");

  spec = DemoSpec();
  spec.y_range = std::make_pair(1.0, 1.0);
  ExpectInputError(spec, png, "y_range");

  spec = DemoSpec();
  spec.series[1].width = 0.0;
  ExpectInputError(spec, png, "width");

  spec = DemoSpec();
  spec.title = "bad \xff byte";
  ExpectInputError(spec, png, "UTF-8");

  spec = DemoSpec();
  spec.x_label = "two\nlines";
  ExpectInputError(spec, png, "control character");
}

TEST(PlotTest, NonFinitePointsAreSkipped) {
  PlotSpec spec;
  PlotSeries s;
  s.label = "gappy";
  s.x = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
  s.y = {0.0, 1.0, kNan, 3.0, std::numeric_limits<double>::infinity(), 5.0};
  spec.series.push_back(s);
  const fs::path png = OutDir() / "gappy.png";
  WritePlot(spec, png, {}, 320, 240);
  EXPECT_GT(NonWhitePixels(ReadPng(png.string())), 1000);
}

TEST(PlotTest, HugeValuesOutsideTheRangeAreClipped) {
  PlotSpec spec = DemoSpec();
  spec.series[0].y[200] = 1e300;
  spec.series[0].y[201] = -1e300;
  spec.y_range = std::make_pair(0.0, 1.0);
  spec.series.push_back(
      {"markers", {0.5, 1.0, 2.0}, {0.5, 1e200, 0.6}, std::nullopt, PlotStyle::kMarkers, 1.5});
  const fs::path png = OutDir() / "huge.png";
  WritePlot(spec, png, {}, 480, 300);
  EXPECT_EQ(ReadPng(png.string()).width, 480);
}

TEST(PlotTest, SameSpecGivesIdenticalBytes) {
  const fs::path a = OutDir() / "determinism_a.png";
  const fs::path b = OutDir() / "determinism_b.png";
  WritePlot(DemoSpec(), a, OutDir() / "determinism_a.svg");
  WritePlot(DemoSpec(), b, OutDir() / "determinism_b.svg");
  const std::string bytes = ReadBytes(a);
  EXPECT_FALSE(bytes.empty());
  EXPECT_EQ(bytes, ReadBytes(b));
  EXPECT_EQ(ReadBytes(OutDir() / "determinism_a.svg"), ReadBytes(OutDir() / "determinism_b.svg"));
}

TEST(PlotTest, PrintsNothing) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  WritePlot(DemoSpec(), OutDir() / "quiet.png", OutDir() / "quiet.svg");
  WritePlotGrid(DemoGrid(), OutDir() / "quiet_grid.png");
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

TEST(PlotTest, TwoThreadsAtOnce) {
  const PlotSpec spec = DemoSpec();
  const PlotGrid grid = DemoGrid();
  WritePlot(spec, OutDir() / "thread_ref.png");
  WritePlotGrid(grid, OutDir() / "thread_ref_grid.png");
  const std::string expected_plot = ReadBytes(OutDir() / "thread_ref.png");
  const std::string expected_grid = ReadBytes(OutDir() / "thread_ref_grid.png");

  std::string error_a;
  std::string error_b;
  std::thread a([&] {
    try {
      for (int i = 0; i < 3; ++i) WritePlot(spec, OutDir() / "thread_a.png");
    } catch (const std::exception& e) {
      error_a = e.what();
    }
  });
  std::thread b([&] {
    try {
      for (int i = 0; i < 3; ++i) WritePlotGrid(grid, OutDir() / "thread_b.png");
    } catch (const std::exception& e) {
      error_b = e.what();
    }
  });
  a.join();
  b.join();
  EXPECT_EQ(error_a, "");
  EXPECT_EQ(error_b, "");
  EXPECT_EQ(ReadBytes(OutDir() / "thread_a.png"), expected_plot);
  EXPECT_EQ(ReadBytes(OutDir() / "thread_b.png"), expected_grid);
}

TEST(PlotTest, GridOfSevenPanels) {
  const fs::path png = OutDir() / "grid.png";
  WritePlotGrid(DemoGrid(), png, {}, 1200, 700);
  const Image image = ReadPng(png.string());
  EXPECT_EQ(image.width, 1200);
  EXPECT_EQ(image.height, 700);
  EXPECT_GT(NonWhitePixels(image), 1200 * 700 / 50);
}

TEST(PlotTest, PathPlotWithEqualAspectAndMarkers) {
  PlotSpec spec;
  spec.title = "Hand path in the y–z plane";
  spec.x_label = "y / m";
  spec.y_label = "z / m";
  spec.equal_aspect = true;
  PlotSeries ref;
  ref.label = "reference";
  ref.style = PlotStyle::kDashed;
  PlotSeries actual;
  actual.label = "actual";
  PlotSeries obstacle;
  obstacle.label = "obstacle #1";
  obstacle.style = PlotStyle::kMarkers;
  obstacle.width = 2.5;
  for (int i = 0; i <= 100; ++i) {
    const double s = 0.01 * i;
    ref.x.push_back(0.3);
    ref.y.push_back(0.1 + 0.2 * s);
    actual.x.push_back(0.3 + 0.01 * std::sin(6.0 * s));
    actual.y.push_back(0.1 + 0.2 * s + 0.002 * Noise(i));
  }
  obstacle.x = {0.32, 0.28};
  obstacle.y = {0.2, 0.25};
  spec.series = {ref, actual, obstacle};
  spec.lines.push_back({0.3, "y_0", true, PlotStyle::kDotted, std::nullopt, 1.0});
  const fs::path png = OutDir() / "path.png";
  WritePlot(spec, png, OutDir() / "path.svg", 600, 600);
  EXPECT_EQ(ReadPng(png.string()).height, 600);
}

TEST(PlotTest, WritesDemoFigures) {
  WritePlot(DemoSpec(), OutDir() / "plot_demo.png", OutDir() / "plot_demo.svg");
  WritePlotGrid(DemoGrid(), OutDir() / "plot_demo_grid.png", OutDir() / "plot_demo_grid.svg");
  EXPECT_TRUE(fs::exists(OutDir() / "plot_demo.png"));
  EXPECT_TRUE(fs::exists(OutDir() / "plot_demo_grid.svg"));
}

}  // namespace
}  // namespace reflex::render
