#include "render/plot.h"

#include <plplot.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "ik/errors.h"

namespace reflex::render {
namespace {

constexpr int kMinPixels = 16;
constexpr int kMaxPixels = 16384;

// Fixed cmap0 entries; series and line colours follow from kFirstFreeColor.
constexpr int kBackground = 0;
constexpr int kInk = 1;          // text, frame, ticks
constexpr int kGridColor = 2;    // grid lines
constexpr int kLegendFrame = 3;  // legend box outline
constexpr int kFirstFreeColor = 4;

// PLplot's predefined line styles (pllsty), used by both the curves and the legend samples.
constexpr int kLineSolid = 1;
constexpr int kLineDotted = 2;  // 1 mm on, 1 mm off
constexpr int kLineDashed = 4;  // 2 mm on, 1 mm off

const char* const kMarker = "\u25CF";  // BLACK CIRCLE

using Range = std::pair<double, double>;

// ----------------------------------------------------------------------------------------------
// Validation.

std::string Quoted(const std::string& text) { return "\"" + text + "\""; }

// Empty when `text` is printable single-line UTF-8, else why not.
std::string TextProblem(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7F) return "holds a control character (labels are one line)";
      ++i;
      continue;
    }
    int extra = 0;
    unsigned min_code = 0;
    unsigned code = 0;
    if ((c & 0xE0) == 0xC0) {
      extra = 1, min_code = 0x80, code = c & 0x1Fu;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, min_code = 0x800, code = c & 0x0Fu;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, min_code = 0x10000, code = c & 0x07u;
    } else {
      return "is not valid UTF-8";
    }
    if (i + static_cast<size_t>(extra) >= n) return "is not valid UTF-8 (truncated character)";
    for (int k = 1; k <= extra; ++k) {
      if ((s[i + k] & 0xC0) != 0x80) return "is not valid UTF-8";
      code = (code << 6) | (s[i + k] & 0x3Fu);
    }
    if (code < min_code || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
      return "is not valid UTF-8";
    }
    i += static_cast<size_t>(extra) + 1;
  }
  return {};
}

// Number of characters (code points) of valid UTF-8.
int CharCount(const std::string& text) {
  int count = 0;
  for (const char c : text) count += (static_cast<unsigned char>(c) & 0xC0) != 0x80 ? 1 : 0;
  return count;
}

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    throw InputError(file_ + ": error: " + (where.empty() ? "" : where + ": ") + what);
  }

  void Text(const std::string& where, const char* field, const std::string& text) const {
    const std::string problem = TextProblem(text);
    if (!problem.empty()) {
      Fail(where, std::string(field) + " " + Quoted(text) + " " + problem +
                      "; pass UTF-8 text without line breaks");
    }
  }

  void OptionalRange(const std::string& where, const char* name,
                     const std::optional<Range>& range) const {
    if (!range) return;
    if (!std::isfinite(range->first) || !std::isfinite(range->second) ||
        !(range->first < range->second)) {
      Fail(where, std::string(name) + " is (" + std::to_string(range->first) + ", " +
                      std::to_string(range->second) +
                      "); give finite limits with min < max, or leave it unset for automatic");
    }
  }

  void Spec(const PlotSpec& spec, const std::string& where) const {
    Text(where, "title", spec.title);
    Text(where, "x_label", spec.x_label);
    Text(where, "y_label", spec.y_label);
    OptionalRange(where, "x_range", spec.x_range);
    OptionalRange(where, "y_range", spec.y_range);
    bool something = !spec.lines.empty();
    for (size_t i = 0; i < spec.series.size(); ++i) {
      const PlotSeries& s = spec.series[i];
      const std::string at = (where.empty() ? "" : where + ", ") + "series " + std::to_string(i) +
                             " (" + Quoted(s.label) + ")";
      Text(at, "label", s.label);
      if (s.x.size() != s.y.size()) {
        Fail(at, "x has " + std::to_string(s.x.size()) + " values but y has " +
                     std::to_string(s.y.size()) + "; give x and y the same length");
      }
      if (!std::isfinite(s.width) || s.width <= 0.0) {
        Fail(at, "width is " + std::to_string(s.width) + "; give a line width > 0 in pixels");
      }
      if (s.rgb && !s.rgb->allFinite()) Fail(at, "rgb is not finite; give components in [0, 1]");
      for (size_t k = 0; k < s.x.size() && !something; ++k) {
        something = std::isfinite(s.x[k]) && std::isfinite(s.y[k]);
      }
    }
    for (size_t i = 0; i < spec.lines.size(); ++i) {
      const PlotLine& l = spec.lines[i];
      const std::string at = (where.empty() ? "" : where + ", ") + "line " + std::to_string(i) +
                             " (" + Quoted(l.label) + ")";
      Text(at, "label", l.label);
      if (!std::isfinite(l.value)) {
        Fail(at, "value is " + std::to_string(l.value) + "; give a finite position");
      }
      if (!std::isfinite(l.width) || l.width <= 0.0) {
        Fail(at, "width is " + std::to_string(l.width) + "; give a line width > 0 in pixels");
      }
      if (l.style == PlotStyle::kMarkers) {
        Fail(at, "style kMarkers is for series; use kSolid, kDashed or kDotted");
      }
      if (l.rgb && !l.rgb->allFinite()) Fail(at, "rgb is not finite; give components in [0, 1]");
    }
    if (!something) {
      Fail(where,
           "nothing to plot: no series has a point with finite x and y, and there is no "
           "reference line; pass data or skip this plot");
    }
  }

  void Size(int width, int height) const {
    if (width < kMinPixels || width > kMaxPixels || height < kMinPixels || height > kMaxPixels) {
      Fail("", "the image size " + std::to_string(width) + "x" + std::to_string(height) +
                   " is out of range; give a width and a height in [" + std::to_string(kMinPixels) +
                   ", " + std::to_string(kMaxPixels) + "] pixels");
    }
  }

 private:
  std::string file_;
};

// Checks that `path` can be created: a file name in an existing, writable folder.
void CheckOutputPath(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError(name + ": error: is a folder; give a file name such as " +
                     (path / "plot.png").string());
  }
  fs::path folder = path.parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::is_directory(folder, ec)) {
    throw InputError(name + ": error: the folder " + folder.string() +
                     " does not exist or is not a folder; create it first or choose another "
                     "output folder");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw InputError(name + ": error: the folder " + folder.string() +
                     " is not writable; choose another output folder");
  }
}

// Writes `bytes` to `<path>.tmp.<pid>.<n>` and renames it over `path`.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& bytes) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path temp = path.string() + ".tmp." +
                                     std::to_string(static_cast<long>(::getpid())) + "." +
                                     std::to_string(counter.fetch_add(1));
  std::error_code ignored;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(temp, ignored);
      throw InputError(path.string() +
                       ": error: cannot write the file (is the folder writable and not full? "
                       "choose another output folder)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ignored);
    throw InputError(path.string() + ": error: cannot replace the file: " + ec.message());
  }
}

// ----------------------------------------------------------------------------------------------
// PLplot plumbing: one mutex, error handlers, drivers.

std::mutex& PlplotMutex() {
  static std::mutex mutex;
  return mutex;
}

// Set by the abort handler (PLplot's recoverable errors); read under the mutex.
std::string& AbortMessage() {
  static std::string message;
  return message;
}

struct PlplotExit : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// plexit() calls this before printing and exit(); throwing unwinds back into Render() (the
// C library is built with unwind tables, as everything on Debian amd64 is).
int OnPlplotExit(const char* message) {
  throw PlplotExit(message == nullptr ? "unknown error" : message);
}

void OnPlplotAbort(const char* message) {
  if (AbortMessage().empty()) AbortMessage() = message == nullptr ? "unknown error" : message;
}

bool HasDevice(const char* name) {
  int count = 256;
  std::vector<const char*> menus(static_cast<size_t>(count), nullptr);
  std::vector<const char*> names(static_cast<size_t>(count), nullptr);
  const char** menus_data = menus.data();
  const char** names_data = names.data();
  plgDevs(&menus_data, &names_data, &count);
  for (int i = 0; i < count && i < 256; ++i) {
    if (names[static_cast<size_t>(i)] != nullptr &&
        std::string(names[static_cast<size_t>(i)]) == name) {
      return true;
    }
  }
  return false;
}

// PLplot treats '#' as its escape character; "##" prints one '#'.
std::string Escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

// ----------------------------------------------------------------------------------------------
// Ticks and ranges.

struct Axis {
  double min = 0.0;
  double max = 1.0;
  double step = 0.2;
  std::vector<double> ticks;
  std::vector<std::string> labels;
};

double NiceStep(double span, double target_count) {
  const double raw = span / std::max(1.0, target_count);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * magnitude >= raw * (1.0 - 1e-9)) return m * magnitude;
  }
  return 10.0 * magnitude;
}

std::string FormatTick(double value, int decimals, bool scientific) {
  char buffer[64];
  if (scientific) {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  }
  std::string text = buffer;
  if (!text.empty() && text[0] == '-') text = "\u2212" + text.substr(1);  // MINUS SIGN
  return text;
}

Axis MakeAxis(double min, double max, double target_count) {
  Axis axis;
  axis.min = min;
  axis.max = max;
  axis.step = NiceStep(max - min, target_count);
  int decimals = 0;
  while (decimals < 12) {
    const double scaled = axis.step * std::pow(10.0, decimals);
    if (std::fabs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
    ++decimals;
  }
  const double largest = std::max(std::fabs(min), std::fabs(max));
  const bool scientific = largest >= 1e6 || decimals > 6;
  const double first = std::ceil(min / axis.step - 1e-9);
  const double last = std::floor(max / axis.step + 1e-9);
  for (double k = first; k <= last && axis.ticks.size() < 100; k += 1.0) {
    double value = k * axis.step;
    if (std::fabs(value) < 1e-9 * axis.step) value = 0.0;
    axis.ticks.push_back(value);
    axis.labels.push_back(FormatTick(value, decimals, scientific));
  }
  return axis;
}

// Widens a degenerate range (min == max) to something drawable.
Range Widened(Range r) {
  const double span = r.second - r.first;
  const double scale = std::max(std::fabs(r.first), std::fabs(r.second));
  if (span > 1e-12 * scale && span > 0.0) return r;
  const double half = scale > 0.0 ? 0.1 * scale : 1.0;
  const double mid = 0.5 * (r.first + r.second);
  return {mid - half, mid + half};
}

Range WithMargin(Range r, double fraction) {
  const double pad = fraction * (r.second - r.first);
  return {r.first - pad, r.second + pad};
}

// The default window: finite data and reference lines.
void AutoRanges(const PlotSpec& spec, Range* x, Range* y) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Range xr{kInf, -kInf};
  Range yr{kInf, -kInf};
  bool markers = false;
  for (const PlotSeries& s : spec.series) {
    markers = markers || s.style == PlotStyle::kMarkers;
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      xr = {std::min(xr.first, s.x[k]), std::max(xr.second, s.x[k])};
      yr = {std::min(yr.first, s.y[k]), std::max(yr.second, s.y[k])};
    }
  }
  for (const PlotLine& l : spec.lines) {
    Range& r = l.vertical ? xr : yr;
    r = {std::min(r.first, l.value), std::max(r.second, l.value)};
  }
  if (xr.first > xr.second) xr = {0.0, 1.0};
  if (yr.first > yr.second) yr = {0.0, 1.0};
  xr = Widened(xr);
  yr = Widened(yr);
  *x = spec.x_range ? *spec.x_range : WithMargin(xr, markers || spec.equal_aspect ? 0.05 : 0.0);
  *y = spec.y_range ? *spec.y_range : WithMargin(yr, 0.05);
}

// Clips the segment a-b to the box (Liang-Barsky); false if nothing is left.
bool ClipSegment(double box_x0, double box_x1, double box_y0, double box_y1, double* ax, double* ay,
                 double* bx, double* by) {
  const double dx = *bx - *ax;
  const double dy = *by - *ay;
  double t0 = 0.0;
  double t1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {*ax - box_x0, box_x1 - *ax, *ay - box_y0, box_y1 - *ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
  }
  const double x0 = *ax;
  const double y0 = *ay;
  *ax = x0 + t0 * dx;
  *ay = y0 + t0 * dy;
  *bx = x0 + t1 * dx;
  *by = y0 + t1 * dy;
  return true;
}

// ----------------------------------------------------------------------------------------------
// Drawing.

struct Box {  // pixels, PLplot orientation (y up from the bottom edge)
  double x0, x1, y0, y1;
  double Width() const { return x1 - x0; }
  double Height() const { return y1 - y0; }
};

struct Fonts {
  double tick;  // tick labels; the unit of every other size
  double label;
  double title;
  double legend;
  double note;  // reference-line labels
};

Fonts FontsFor(double cell_width, double cell_height) {
  const double scale = std::sqrt(cell_width * cell_height) / std::sqrt(960.0 * 600.0);
  const double tick = std::clamp(15.0 * std::pow(scale, 0.25), 11.0, 30.0);
  return {tick, 1.1 * tick, 1.25 * tick, 0.95 * tick, 0.9 * tick};
}

int PlplotStyle(PlotStyle style) {
  switch (style) {
    case PlotStyle::kDashed:
      return kLineDashed;
    case PlotStyle::kDotted:
      return kLineDotted;
    case PlotStyle::kSolid:
    case PlotStyle::kMarkers:
      break;
  }
  return kLineSolid;
}

int Channel(double value) {
  return static_cast<int>(std::lround(255.0 * std::clamp(value, 0.0, 1.0)));
}

class Painter {
 public:
  Painter(int width, int height, double mm_per_px)
      : width_(width), height_(height), mm_per_px_(mm_per_px) {}

  int Color(const PlotColor& rgb) {
    const int index = next_color_++;
    plscol0(index, Channel(rgb.x()), Channel(rgb.y()), Channel(rgb.z()));
    return index;
  }

  // The cairo driver hands PLplot's character height to pango as points, which pango renders
  // at 96 dpi on a 72 dpi page: 0.75 makes the font size `px` pixels.
  void FontPx(double px) { plschr(0.75 * px * mm_per_px_, 1.0); }

  // Pixel coordinates over the whole page, for text.
  void PageCoordinates() {
    plvpor(0.0, 1.0, 0.0, 1.0);
    plwind(0.0, width_, 0.0, height_);
  }

  // Text at pixel (x, y): `just` 0 left, 0.5 centred, 1 right; y is half a capital's height.
  void Text(double x, double y, double px, double just, const std::string& text,
            bool vertical = false, int color = kInk) {
    if (text.empty()) return;
    FontPx(px);
    plcol0(color);
    plptex(x, y, vertical ? 0.0 : 1.0, vertical ? 1.0 : 0.0, just, Escaped(text).c_str());
  }

  void Panel(const PlotSpec& spec, const Box& cell, const Fonts& fonts) {
    const double f = fonts.tick;
    const double tick_len = 0.35 * f;
    const double pad = 0.35 * f;

    Range xr;
    Range yr;
    AutoRanges(spec, &xr, &yr);

    // Margins: bottom and top first (they set the height, hence the y ticks), then left.
    const double top = spec.title.empty() ? 0.9 * f : 2.1 * fonts.title;
    const double bottom = tick_len + pad + 0.9 * f +
                          (spec.x_label.empty() ? 0.0 : 0.7 * f + 1.2 * fonts.label) + 0.5 * f;
    Box vp{cell.x0, cell.x1 - 1.3 * f, cell.y0 + bottom, cell.y1 - top};
    Axis y_axis = MakeAxis(yr.first, yr.second, std::clamp(vp.Height() / (3.2 * f), 3.0, 8.0));
    const auto left_for = [&](const Axis& axis) {
      int chars = 1;
      for (const std::string& l : axis.labels) chars = std::max(chars, CharCount(l));
      const double labels_width = 0.64 * f * chars;
      return tick_len + pad + labels_width +
             (spec.y_label.empty() ? 0.0 : 0.8 * f + 1.2 * fonts.label) + 0.4 * f;
    };
    vp.x0 = cell.x0 + left_for(y_axis);
    if (vp.Width() < 8.0 || vp.Height() < 8.0) {
      throw InputError("the panel " + Quoted(spec.title) + " is too small (" +
                       std::to_string(static_cast<int>(cell.Width())) + "x" +
                       std::to_string(static_cast<int>(cell.Height())) +
                       " pixels) for its labels; give a larger image or fewer panels");
    }
    if (spec.equal_aspect) {
      const double per_px =
          std::max((xr.second - xr.first) / vp.Width(), (yr.second - yr.first) / vp.Height());
      const double xm = 0.5 * (xr.first + xr.second);
      const double ym = 0.5 * (yr.first + yr.second);
      xr = {xm - 0.5 * per_px * vp.Width(), xm + 0.5 * per_px * vp.Width()};
      yr = {ym - 0.5 * per_px * vp.Height(), ym + 0.5 * per_px * vp.Height()};
      y_axis = MakeAxis(yr.first, yr.second, std::clamp(vp.Height() / (3.2 * f), 3.0, 8.0));
    }
    const Axis x_axis =
        MakeAxis(xr.first, xr.second, std::clamp(vp.Width() / (5.0 * f), 3.0, 10.0));

    // Axes in data coordinates.
    plvpor(vp.x0 / width_, vp.x1 / width_, vp.y0 / height_, vp.y1 / height_);
    plwind(xr.first, xr.second, yr.first, yr.second);
    const double data_per_px_x = (xr.second - xr.first) / vp.Width();
    const double data_per_px_y = (yr.second - yr.first) / vp.Height();

    pllsty(kLineSolid);
    plwidth(0.8);
    plcol0(kGridColor);
    plbox("g", x_axis.step, 0, "g", y_axis.step, 0);

    // Reference lines under the data.
    for (const PlotLine& line : spec.lines) {
      const int color = Color(line.rgb.value_or(PlotColor(0.25, 0.25, 0.25)));
      plcol0(color);
      pllsty(PlplotStyle(line.style));
      plwidth(line.width);
      PLFLT lx[2];
      PLFLT ly[2];
      if (line.vertical) {
        if (line.value < xr.first || line.value > xr.second) continue;
        lx[0] = lx[1] = line.value;
        ly[0] = yr.first;
        ly[1] = yr.second;
      } else {
        if (line.value < yr.first || line.value > yr.second) continue;
        lx[0] = xr.first;
        lx[1] = xr.second;
        ly[0] = ly[1] = line.value;
      }
      plline(2, lx, ly);
      if (line.label.empty()) continue;
      FontPx(fonts.note);
      if (line.vertical) {
        const bool near_right = (xr.second - line.value) / data_per_px_x < 6.0 * f;
        const double x = line.value + (near_right ? -0.4 : 0.4) * f * data_per_px_x;
        plptex(x, yr.second - 0.9 * f * data_per_px_y, 1.0, 0.0, near_right ? 1.0 : 0.0,
               Escaped(line.label).c_str());
      } else {
        const bool near_top = (yr.second - line.value) / data_per_px_y < 1.4 * f;
        const double y = line.value + (near_top ? -0.75 : 0.75) * fonts.note * data_per_px_y;
        plptex(xr.second - 0.7 * f * data_per_px_x, y, 1.0, 0.0, 1.0, Escaped(line.label).c_str());
      }
    }

    // Series, clipped to the window (slightly enlarged) before PLplot converts them to its
    // integer device coordinates.
    const double cx0 = xr.first - 0.02 * (xr.second - xr.first);
    const double cx1 = xr.second + 0.02 * (xr.second - xr.first);
    const double cy0 = yr.first - 0.02 * (yr.second - yr.first);
    const double cy1 = yr.second + 0.02 * (yr.second - yr.first);
    std::vector<int> series_colors;
    std::vector<PLFLT> px;
    std::vector<PLFLT> py;
    for (size_t i = 0; i < spec.series.size(); ++i) {
      const PlotSeries& s = spec.series[i];
      const int color = Color(s.rgb.value_or(DefaultPlotColor(static_cast<int>(i))));
      series_colors.push_back(color);
      plcol0(color);
      if (s.style == PlotStyle::kMarkers) {
        px.clear();
        py.clear();
        for (size_t k = 0; k < s.x.size(); ++k) {
          if (s.x[k] >= xr.first && s.x[k] <= xr.second && s.y[k] >= yr.first &&
              s.y[k] <= yr.second) {
            px.push_back(s.x[k]);
            py.push_back(s.y[k]);
          }
        }
        FontPx(MarkerFontPx(s.width));
        if (!px.empty()) plstring(static_cast<PLINT>(px.size()), px.data(), py.data(), kMarker);
        continue;
      }
      pllsty(PlplotStyle(s.style));
      plwidth(s.width);
      const auto flush = [&]() {
        if (px.size() >= 2) plline(static_cast<PLINT>(px.size()), px.data(), py.data());
        px.clear();
        py.clear();
      };
      px.clear();
      py.clear();
      for (size_t k = 1; k < s.x.size(); ++k) {
        double ax = s.x[k - 1];
        double ay = s.y[k - 1];
        double bx = s.x[k];
        double by = s.y[k];
        if (!std::isfinite(ax) || !std::isfinite(ay) || !std::isfinite(bx) || !std::isfinite(by) ||
            !ClipSegment(cx0, cx1, cy0, cy1, &ax, &ay, &bx, &by)) {
          flush();
          continue;
        }
        if (!px.empty() && (px.back() != ax || py.back() != ay)) flush();
        if (px.empty()) {
          px.push_back(ax);
          py.push_back(ay);
        }
        px.push_back(bx);
        py.push_back(by);
      }
      flush();
    }

    // Frame and outward ticks on the left and bottom.
    pllsty(kLineSolid);
    plcol0(kInk);
    plwidth(1.0);
    plsmaj(tick_len * mm_per_px_, 1.0);
    plbox("bc", 0, 0, "bc", 0, 0);
    plbox("bit", x_axis.step, 0, "bit", y_axis.step, 0);

    Legend(spec, series_colors, vp, fonts, xr, yr);

    // Text in page pixels.
    PageCoordinates();
    const double to_px_x = vp.Width() / (xr.second - xr.first);
    const double to_px_y = vp.Height() / (yr.second - yr.first);
    const double x_tick_y = vp.y0 - tick_len - pad - 0.37 * f;
    for (size_t k = 0; k < x_axis.ticks.size(); ++k) {
      Text(vp.x0 + (x_axis.ticks[k] - xr.first) * to_px_x, x_tick_y, f, 0.5, x_axis.labels[k]);
    }
    int y_chars = 1;
    for (size_t k = 0; k < y_axis.ticks.size(); ++k) {
      Text(vp.x0 - tick_len - pad, vp.y0 + (y_axis.ticks[k] - yr.first) * to_px_y, f, 1.0,
           y_axis.labels[k]);
      y_chars = std::max(y_chars, CharCount(y_axis.labels[k]));
    }
    Text(0.5 * (vp.x0 + vp.x1), x_tick_y - 0.37 * f - 0.7 * f - 0.37 * fonts.label, fonts.label,
         0.5, spec.x_label);
    Text(vp.x0 - tick_len - pad - 0.64 * f * y_chars - 0.8 * f - 0.37 * fonts.label,
         0.5 * (vp.y0 + vp.y1), fonts.label, 0.5, spec.y_label, /*vertical=*/true);
    Text(0.5 * (vp.x0 + vp.x1), vp.y1 + 0.95 * fonts.title, fonts.title, 0.5, spec.title);
  }

 private:
  static double MarkerFontPx(double width) { return 4.0 * width / 0.62; }

  void Legend(const PlotSpec& spec, const std::vector<int>& series_colors, const Box& vp,
              const Fonts& fonts, const Range& xr, const Range& yr) {
    std::vector<size_t> entries;
    for (size_t i = 0; i < spec.series.size(); ++i) {
      if (!spec.series[i].label.empty()) entries.push_back(i);
    }
    if (entries.empty() || spec.legend == LegendPosition::kNone) return;

    const double f = fonts.legend;
    const double sample = 2.0 * fonts.tick;
    LegendPosition where = spec.legend;
    if (where == LegendPosition::kBest) {
      int chars = 0;
      for (const size_t i : entries) chars = std::max(chars, CharCount(spec.series[i].label));
      const double w = sample + 1.6 * f + 0.6 * f * chars;
      const double h = (1.7 * static_cast<double>(entries.size()) + 0.8) * f;
      where = BestCorner(spec, vp, xr, yr, w + 0.5 * f, h + 0.5 * f);
    }
    PLINT position = PL_POSITION_VIEWPORT | PL_POSITION_INSIDE;
    switch (where) {
      case LegendPosition::kTopLeft:
        position |= PL_POSITION_TOP | PL_POSITION_LEFT;
        break;
      case LegendPosition::kBottomRight:
        position |= PL_POSITION_BOTTOM | PL_POSITION_RIGHT;
        break;
      case LegendPosition::kBottomLeft:
        position |= PL_POSITION_BOTTOM | PL_POSITION_LEFT;
        break;
      default:
        position |= PL_POSITION_TOP | PL_POSITION_RIGHT;
        break;
    }
    const size_t n = entries.size();
    std::vector<PLINT> options(n);
    std::vector<PLINT> text_colors(n, kInk);
    std::vector<std::string> texts(n);
    std::vector<const char*> text_ptrs(n);
    std::vector<PLINT> colors(n);
    std::vector<PLINT> styles(n);
    std::vector<PLFLT> widths(n);
    std::vector<PLFLT> symbol_scales(n);
    std::vector<PLINT> symbol_numbers(n, 1);
    std::vector<const char*> symbols(n, kMarker);
    std::vector<PLINT> box_colors(n, kInk);
    std::vector<PLINT> box_patterns(n, 0);
    std::vector<PLFLT> box_scales(n, 1.0);
    std::vector<PLFLT> box_widths(n, 1.0);
    for (size_t e = 0; e < n; ++e) {
      const PlotSeries& s = spec.series[entries[e]];
      options[e] = s.style == PlotStyle::kMarkers ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
      texts[e] = Escaped(s.label);
      text_ptrs[e] = texts[e].c_str();
      colors[e] = series_colors[entries[e]];
      styles[e] = PlplotStyle(s.style);
      widths[e] = s.width;
      symbol_scales[e] = MarkerFontPx(s.width) / f;
    }
    FontPx(f);
    PLFLT legend_width = 0.0;
    PLFLT legend_height = 0.0;
    pllegend(&legend_width, &legend_height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position,
             0.6 * fonts.tick / vp.Width(), 0.6 * fonts.tick / vp.Height(), sample / vp.Width(),
             kBackground, kLegendFrame, kLineSolid, 0, 0, static_cast<PLINT>(n), options.data(),
             0.8, 1.0, 1.8, 0.0, text_colors.data(), text_ptrs.data(), box_colors.data(),
             box_patterns.data(), box_scales.data(), box_widths.data(), colors.data(),
             styles.data(), widths.data(), colors.data(), symbol_scales.data(),
             symbol_numbers.data(), symbols.data());
    pllsty(kLineSolid);
  }

  // The corner whose legend-sized box (w x h pixels) covers the fewest points.
  static LegendPosition BestCorner(const PlotSpec& spec, const Box& vp, const Range& xr,
                                   const Range& yr, double w, double h) {
    const double fx = std::min(1.0, w / vp.Width());
    const double fy = std::min(1.0, h / vp.Height());
    const LegendPosition order[4] = {LegendPosition::kTopRight, LegendPosition::kTopLeft,
                                     LegendPosition::kBottomRight, LegendPosition::kBottomLeft};
    LegendPosition best = order[0];
    double best_cost = std::numeric_limits<double>::infinity();
    for (const LegendPosition corner : order) {
      const bool right =
          corner == LegendPosition::kTopRight || corner == LegendPosition::kBottomRight;
      const bool is_top = corner == LegendPosition::kTopRight || corner == LegendPosition::kTopLeft;
      const double u0 = right ? 1.0 - fx : 0.0;
      const double v0 = is_top ? 1.0 - fy : 0.0;
      double cost = 0.0;
      for (const PlotSeries& s : spec.series) {
        double inside = 0.0;
        double total = 0.0;
        for (size_t k = 0; k < s.x.size(); ++k) {
          const double u = (s.x[k] - xr.first) / (xr.second - xr.first);
          const double v = (s.y[k] - yr.first) / (yr.second - yr.first);
          if (!(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0)) continue;
          total += 1.0;
          if (u >= u0 && u <= u0 + fx && v >= v0 && v <= v0 + fy) inside += 1.0;
        }
        if (total > 0.0) cost += inside / total;  // each series weighs the same
      }
      for (const PlotLine& l : spec.lines) {
        const double t = l.vertical ? (l.value - xr.first) / (xr.second - xr.first)
                                    : (l.value - yr.first) / (yr.second - yr.first);
        const bool hit = l.vertical ? (t >= u0 && t <= u0 + fx) : (t >= v0 && t <= v0 + fy);
        // A labelled horizontal line has its label at the right end.
        if (hit) cost += !l.vertical && right && !l.label.empty() ? 1.0 : 0.5;
      }
      if (cost < best_cost - 1e-12) {
        best_cost = cost;
        best = corner;
      }
    }
    return best;
  }

  int width_;
  int height_;
  double mm_per_px_;
  int next_color_ = kFirstFreeColor;
};

int ColorCount(const PlotGrid& grid) {
  size_t count = kFirstFreeColor;
  for (const PlotSpec& p : grid.panels) count += p.series.size() + p.lines.size();
  return static_cast<int>(count);
}

// Draws the grid on a fresh stream of `device` and returns the file's bytes. Call with the
// mutex held.
std::string Render(const PlotGrid& grid, const char* device, int width, int height) {
  char* buffer = nullptr;
  size_t size = 0;
  FILE* file = open_memstream(&buffer, &size);
  if (file == nullptr) throw std::runtime_error("WritePlot: cannot open a memory stream");

  PLINT previous_stream = 0;
  plgstrm(&previous_stream);
  PLINT stream = 0;
  plmkstrm(&stream);
  plsexit(OnPlplotExit);
  plsabort(OnPlplotAbort);
  AbortMessage().clear();
  std::string error;
  try {
    plsdev(device);
    plsfile(file);  // PLplot closes it in plend1()
    plspage(0.0, 0.0, width, height, 0, 0);
    plscmap0n(ColorCount(grid));
    plscol0(kBackground, 255, 255, 255);
    plscol0(kInk, 0, 0, 0);
    plscol0(kGridColor, 222, 222, 222);
    plscol0(kLegendFrame, 200, 200, 200);
    plsfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_MEDIUM);
    plinit();
    pladv(0);
    PLFLT x_mm0 = 0.0;
    PLFLT x_mm1 = 0.0;
    PLFLT y_mm0 = 0.0;
    PLFLT y_mm1 = 0.0;
    plgspa(&x_mm0, &x_mm1, &y_mm0, &y_mm1);
    Painter painter(width, height, (x_mm1 - x_mm0) / width);

    const Fonts page_fonts = FontsFor(width, height);
    const double title_px = 1.35 * FontsFor(width / grid.cols, height / grid.rows).tick;
    const double top = grid.title.empty() ? 0.0 : 2.3 * title_px;
    const double cell_w = static_cast<double>(width) / grid.cols;
    const double cell_h = (height - top) / grid.rows;
    const Fonts fonts = grid.panels.size() == 1 ? page_fonts : FontsFor(cell_w, cell_h);
    for (size_t i = 0; i < grid.panels.size(); ++i) {
      const int row = static_cast<int>(i) / grid.cols;
      const int col = static_cast<int>(i) % grid.cols;
      const Box cell{col * cell_w + 0.3 * fonts.tick, (col + 1) * cell_w - 0.3 * fonts.tick,
                     height - top - (row + 1) * cell_h + 0.3 * fonts.tick,
                     height - top - row * cell_h - 0.3 * fonts.tick};
      painter.Panel(grid.panels[i], cell, fonts);
    }
    if (!grid.title.empty()) {
      painter.PageCoordinates();
      painter.Text(0.5 * width, height - 1.2 * title_px, title_px, 0.5, grid.title);
    }
    plend1();
  } catch (const PlplotExit& e) {
    error = std::string("PLplot failed: ") + e.what();
  } catch (...) {
    try {
      plend1();
    } catch (...) {
    }
    plsstrm(previous_stream);
    std::free(buffer);
    throw;
  }
  if (!error.empty()) {
    try {
      plend1();  // what plexit() itself does after its handler
    } catch (...) {
    }
  }
  plsstrm(previous_stream);
  std::string bytes;
  if (buffer != nullptr) bytes.assign(buffer, size);
  std::free(buffer);
  if (error.empty() && !AbortMessage().empty()) error = "PLplot error: " + AbortMessage();
  if (error.empty() && bytes.empty()) error = std::string("PLplot wrote no ") + device + " data";
  if (!error.empty()) throw std::runtime_error(error);
  return bytes;
}

// Cairo names the SVG's top group after a process-wide surface counter (id="surface385");
// nothing refers to it, so it is renamed "surface1" to make equal plots equal files.
std::string WithoutSurfaceId(std::string svg) {
  const std::string key = "<g id=\"surface";
  const size_t start = svg.find(key);
  if (start == std::string::npos) return svg;
  const size_t digits = start + key.size();
  size_t end = digits;
  while (end < svg.size() && svg[end] >= '0' && svg[end] <= '9') ++end;
  if (end < svg.size() && svg[end] == '"') svg.replace(digits, end - digits, "1");
  return svg;
}

void Write(const PlotGrid& grid, const std::filesystem::path& png, const std::filesystem::path& svg,
           int width, int height, const char* function) {
  const Checker checker(png.empty() ? std::string(function) : png.string());
  if (png.empty()) {
    checker.Fail("", "the PNG path is empty; give a file name such as out/plot.png");
  }
  checker.Size(width, height);
  checker.Text("", "title", grid.title);
  if (grid.rows < 1 || grid.cols < 1) {
    checker.Fail("", "the grid is " + std::to_string(grid.rows) + "x" + std::to_string(grid.cols) +
                         "; give rows >= 1 and cols >= 1");
  }
  if (grid.panels.empty()) checker.Fail("", "nothing to plot: the grid has no panel");
  if (grid.panels.size() > static_cast<size_t>(grid.rows) * static_cast<size_t>(grid.cols)) {
    checker.Fail("", std::to_string(grid.panels.size()) + " panels do not fit a " +
                         std::to_string(grid.rows) + "x" + std::to_string(grid.cols) +
                         " grid; give more rows or cols");
  }
  for (size_t i = 0; i < grid.panels.size(); ++i) {
    checker.Spec(grid.panels[i], grid.panels.size() == 1 ? std::string()
                                                         : "panel " + std::to_string(i) + " (" +
                                                               Quoted(grid.panels[i].title) + ")");
  }
  if (!svg.empty() && svg == png) {
    checker.Fail("", "the SVG path is the PNG path; give another name, e.g. plot.svg");
  }
  CheckOutputPath(png);
  if (!svg.empty()) CheckOutputPath(svg);

  std::string png_bytes;
  std::string svg_bytes;
  {
    const std::lock_guard<std::mutex> lock(PlplotMutex());
    for (const char* device : {"pngcairo", "svgcairo"}) {
      if (!HasDevice(device)) {
        throw std::runtime_error(std::string(function) + ": PLplot has no " + device +
                                 " driver; install the Debian package plplot-driver-cairo");
      }
    }
    try {
      png_bytes = Render(grid, "pngcairo", width, height);
      if (!svg.empty()) svg_bytes = WithoutSurfaceId(Render(grid, "svgcairo", width, height));
    } catch (const InputError& e) {
      checker.Fail("", e.what());
    }
  }
  WriteFileAtomically(png, png_bytes);
  if (!svg.empty()) WriteFileAtomically(svg, svg_bytes);
}

}  // namespace

PlotColor DefaultPlotColor(int index) {
  static const PlotColor kTab10[10] = {
      {0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
      {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
      {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812}};
  const int i = ((index % 10) + 10) % 10;
  return kTab10[i];
}

void WritePlot(const PlotSpec& spec, const std::filesystem::path& png,
               const std::filesystem::path& svg, int width, int height) {
  PlotGrid grid;
  grid.panels.push_back(spec);
  Write(grid, png, svg, width, height, "WritePlot");
}

void WritePlotGrid(const PlotGrid& grid, const std::filesystem::path& png,
                   const std::filesystem::path& svg, int width, int height) {
  Write(grid, png, svg, width, height, "WritePlotGrid");
}

}  // namespace reflex::render
