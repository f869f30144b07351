#pragma once

/// @file
/// Line plots of number series as PNG and SVG files, drawn by PLplot's cairo drivers: one panel
/// (PlotSpec) or a grid of panels under one title (PlotGrid). It knows nothing about the
/// controller; callers hand it plain series of numbers and the words to print.
///
/// The look follows a matplotlib figure in a paper: white background, a black frame with
/// outward ticks on the left and bottom, light grey grid lines at the major ticks, "nice" tick
/// steps (1, 2, 2.5 or 5 × 10^k), a legend with line samples in a white box, DejaVu Sans text
/// (any UTF-8, e.g. "m / m_max", "α = 5000", "d_s"; PLplot's escape character '#' is printed
/// literally). Text sizes scale with the panel: at 960 × 600 tick labels are 15 px high.
///
/// Thread safety: PLplot keeps global state, so every call of WritePlot and WritePlotGrid holds
/// one process-wide mutex and draws on a fresh PLplot stream, which it ends before returning.
/// Calls from several threads are safe (they run one after another); other code in the process
/// must not use PLplot directly at the same time.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace reflex::render {

/// How a series or a reference line is stroked.
enum class PlotStyle {
  kSolid,
  kDashed,
  kDotted,
  kMarkers,  ///< A filled circle at every point, no line (for series only).
};

/// Where the legend of a panel goes, inside the axes.
enum class LegendPosition {
  kBest,  ///< The corner that covers the fewest data points (ties: top right, top left, ...).
  kTopRight,
  kTopLeft,
  kBottomRight,
  kBottomLeft,
  kNone,  ///< No legend.
};

/// An RGB colour with components in [0, 1].
using PlotColor = Eigen::Vector3d;

/// The default colour cycle (matplotlib's "tab10"): series i without a colour gets entry
/// i mod 10 of it, counted within its panel.
PlotColor DefaultPlotColor(int index);

/// One curve: y against x, point by point.
///
/// Points whose x or y is not finite (NaN, ±inf) are skipped and break the line there, as in
/// matplotlib; a series may have no finite point at all (it is then only in the legend).
struct PlotSeries {
  std::string label;  ///< Legend text; empty: the series is not in the legend.
  std::vector<double> x;
  std::vector<double> y;         ///< Same length as x.
  std::optional<PlotColor> rgb;  ///< Default: DefaultPlotColor(index of the series).
  PlotStyle style = PlotStyle::kSolid;
  double width = 1.5;  ///< Line width, or marker diameter / 4, in pixels; > 0.
};

/// A reference line across the whole panel: horizontal at y = value (e.g. d_s and d_i, a joint
/// limit) or vertical at x = value (a time mark). Its label is written next to it, in its
/// colour, at the right end (horizontal) or the top (vertical), not in the legend.
struct PlotLine {
  double value = 0.0;  ///< Finite.
  std::string label;   ///< May be empty.
  bool vertical = false;
  PlotStyle style = PlotStyle::kDashed;  ///< kSolid, kDashed or kDotted.
  std::optional<PlotColor> rgb;          ///< Default: dark grey (0.25, 0.25, 0.25).
  double width = 1.2;                    ///< Pixels; > 0.
};

/// One panel: axes, series, reference lines and a legend. Units belong in the axis labels
/// (e.g. "t / s").
struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotLine> lines;
  /// Axis ranges (min < max, finite). Default: the finite data and the reference lines, with a
  /// 5 % margin on y (and on x when a series has markers or the aspect is equal), tight on x.
  std::optional<std::pair<double, double>> x_range;
  std::optional<std::pair<double, double>> y_range;
  /// One unit of x as long as one unit of y (for paths, e.g. the hand's y–z): the ranges are
  /// widened, about their centres, until the aspect matches the panel.
  bool equal_aspect = false;
  LegendPosition legend = LegendPosition::kBest;
};

/// Panels on a rows × cols grid under a common title, filled row by row; cells beyond
/// `panels.size()` stay empty. Example: the seven joints of an arm against their limits.
struct PlotGrid {
  std::string title;
  int rows = 1;
  int cols = 1;
  std::vector<PlotSpec> panels;  ///< 1 ≤ size ≤ rows · cols.
};

/// Draws `spec` and writes it as a PNG of width × height pixels at `png` and, if `svg` is not
/// empty, as an SVG of width × height points at `svg`. Each file is written to a temporary name
/// in its folder and then renamed over the target, so readers never see a partial file; the
/// same input gives the same PNG and SVG bytes.
/// @throws reflex::InputError whose message names the file (or the panel and series) and the
/// fix, before anything is written, if: a folder does not exist or is not writable; `png` is
/// empty or a folder; width or height is outside [16, 16384]; a series has x and y of different
/// lengths or a width ≤ 0; a line value, width or range is not finite (or a range has
/// min ≥ max); a label is not valid UTF-8 or holds a control character such as '\n'; there is
/// nothing to plot (no series with a finite point and no reference line).
/// @throws reflex::InputError naming the path if a file cannot be written or renamed (the
/// temporary file is removed; a PNG already written stays when only the SVG fails).
/// @throws std::runtime_error if PLplot or its cairo driver fails (e.g. plplot-driver-cairo is
/// not installed); PLplot never exits the process.
void WritePlot(const PlotSpec& spec, const std::filesystem::path& png,
               const std::filesystem::path& svg = {}, int width = 960, int height = 600);

/// Draws the panels of `grid` and writes them like WritePlot (same errors; also rows or cols
/// < 1, no panel, or more panels than cells). Text sizes follow the size of one cell.
void WritePlotGrid(const PlotGrid& grid, const std::filesystem::path& png,
                   const std::filesystem::path& svg = {}, int width = 1500, int height = 900);

}  // namespace reflex::render
