#include "scenarios/paper_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "render/camera.h"
#include "render/plot.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "scenarios/claims.h"
#include "scenarios/format.h"
#include "scenarios/frames.h"
#include "scenarios/report_yaml.h"
#include "scenarios/run_selection.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

// The preset every figure is drawn from (see the file comment).
constexpr const char* kFigurePreset = "paper";

const auto F = FormatNumber;

// The completed (or safely stopped) runs of scenario `name` under the figure preset that pass
// `keep`, sorted by α (file order among equal α).
template <typename Keep>
Runs Select(const std::vector<RunOutcome>& all, const std::string& name, Keep keep) {
  Runs runs;
  for (const RunOutcome& o : all) {
    if (o.ok && o.series && o.scenario.name == name && o.scenario.preset == kFigurePreset &&
        keep(o.summary)) {
      runs.push_back(&o);
    }
  }
  std::stable_sort(runs.begin(), runs.end(), [](const RunOutcome* a, const RunOutcome* b) {
    return a->summary.alpha < b->summary.alpha;
  });
  return runs;
}
Runs Select(const std::vector<RunOutcome>& all, const std::string& name) {
  return Select(all, name, [](const engine::RunSummary&) { return true; });
}

std::string AlphaText(double alpha) {
  return alpha == 0.0 ? std::string("α = 0 (m not maximised)") : "α = " + F("%g", alpha);
}

const render::PlotColor kBlack(0.0, 0.0, 0.0);
const render::PlotColor kGrey(0.35, 0.35, 0.35);
const render::PlotColor kPaperColour(0.55, 0.0, 0.55);  // every "paper: …" marker and line

render::PlotSeries MSeries(const RunOutcome& o, const std::string& label,
                           const render::PlotColor& colour,
                           render::PlotStyle style = render::PlotStyle::kSolid,
                           double width = 1.8) {
  return {label, o.series->t, o.series->m_normalised, colour, style, width};
}

// A panel of m/m_max against time.
render::PlotSpec MPanel(const std::string& title) {
  render::PlotSpec p;
  p.title = title;
  p.x_label = "t / s";
  p.y_label = "m / m_max";
  return p;
}

// m/m_max of a run at the tick nearest t.
double MAt(const RunOutcome& o, double t) {
  const RunSeries& s = *o.series;
  std::size_t best = 0;
  for (std::size_t k = 1; k < s.t.size(); ++k) {
    if (std::abs(s.t[k] - t) < std::abs(s.t[best] - t)) best = k;
  }
  return s.m_normalised.empty() ? std::nan("") : s.m_normalised[best];
}

// A marker on each curve where a joint enters its limit zone (joint-limit events of the runs),
// one legend entry for all of them; nothing if no joint did.
void AddZoneMarkers(const Runs& runs, render::PlotSpec* spec) {
  render::PlotSeries markers{"a joint enters its limit zone", {}, {}, kBlack,
                             render::PlotStyle::kMarkers,     2.2};
  for (const RunOutcome* o : runs) {
    for (const engine::RunSummary::JointEvent& e : o->summary.joint_events) {
      if (e.kind != "entered_zone") continue;
      markers.x.push_back(e.t);
      markers.y.push_back(MAt(*o, e.t));
    }
  }
  if (!markers.x.empty()) spec->series.push_back(std::move(markers));
}

// The values the paper reports, from the figure's entry: a labelled horizontal line in the
// paper's colour for each value reported without an x, after the plot's own lines; a labelled
// point for each reported at a known x (or at the singularity's time `t_sing`, skipped when that
// is unknown), after the plot's own series.
void AddPaperMarks(const FigureSpec& s, render::PlotSpec* p, double t_sing = std::nan("")) {
  for (const FigureSpec::PaperLine& l : s.paper_lines) {
    p->lines.push_back({l.value, l.label, false, render::PlotStyle::kDashed, kPaperColour, 1.4});
  }
  for (const FigureSpec::PaperPoint& m : s.paper_points) {
    const double x = m.at_singularity ? t_sing : m.x;
    if (!std::isfinite(x)) continue;
    p->series.push_back({m.label, {x}, {m.y}, kPaperColour, render::PlotStyle::kMarkers, m.size});
  }
}

// The first time the nearest obstacle comes within `d` and the last time it is still within it.
std::pair<double, double> WithinInterval(const RunOutcome& o, double d) {
  double first = std::nan(""), last = std::nan("");
  for (std::size_t k = 0; k < o.series->t.size(); ++k) {
    if (o.series->min_distance[k] <= d) {
      if (std::isnan(first)) first = o.series->t[k];
      last = o.series->t[k];
    }
  }
  return {first, last};
}

// The time of the last waypoint of a run's path (where the task ends; the rest is holding).
double TaskEnd(const RunOutcome& o) {
  const auto& waypoints = o.scenario.path.waypoints;
  return waypoints.empty() ? o.scenario.duration : waypoints.back().time;
}

// Paths as the paper's Figs. 10 and 12 give them, in a form that can be read: the hand's x, y and
// z against time (reference dashed black, one line per run) and the orientation error.
render::PlotGrid PathGrid(const std::string& title,
                          const std::vector<std::pair<const RunOutcome*, std::string>>& runs) {
  render::PlotGrid grid;
  grid.title = title;
  grid.rows = 2;
  grid.cols = 2;
  const char* axes[] = {"x", "y", "z"};
  const RunOutcome& first = *runs.front().first;
  for (int a = 0; a < 4; ++a) {
    render::PlotSpec p;
    p.x_label = "t / s";
    p.y_label = a < 3 ? std::string("hand ") + axes[a] + " / m" : "orientation error / °";
    p.title =
        a < 3 ? std::string("hand ") + axes[a] + " against time" : "orientation error against time";
    int i = 0;
    for (const auto& [o, label] : runs) {
      std::vector<double> y;
      if (a < 3) {
        for (const Eigen::Vector3d& v : o->series->p_hand) y.push_back(v[a]);
      } else {
        for (double e : o->series->orientation_error) y.push_back(e * 180.0 / M_PI);
      }
      p.series.push_back(
          {label, o->series->t, y, render::DefaultPlotColor(i++), render::PlotStyle::kSolid, 1.8});
    }
    if (a < 3) {
      std::vector<double> y;
      for (const Eigen::Vector3d& v : first.series->p_ref) y.push_back(v[a]);
      p.series.push_back(
          {"reference", first.series->t, y, kBlack, render::PlotStyle::kDashed, 2.0});
    }
    p.lines.push_back({TaskEnd(first), "last waypoint", true, render::PlotStyle::kDotted, kGrey});
    p.legend = a == 0 ? render::LegendPosition::kBest : render::LegendPosition::kNone;
    grid.panels.push_back(std::move(p));
  }
  return grid;
}

// The largest |p − p_ref| and orientation error of a run [m, rad].
std::pair<double, double> Deviation(const RunOutcome& o) {
  return {std::max(o.summary.max_path_deviation, o.summary.max_position_error),
          o.summary.max_orientation_error};
}

std::string DeviationText(const RunOutcome& o) {
  const auto [p, r] = Deviation(o);
  return F("%.1f cm", 100.0 * p) + " and " + F("%.1f°", r * 180.0 / M_PI);
}

struct Writer {
  fs::path dir;  // out/paper
  bool plots = true, images = true;
  std::vector<PaperFigure> figures;

  PaperFigure& Add(const FigureSpec& spec) {
    PaperFigure f;
    f.number = spec.number;
    f.anchor = "fig" + std::to_string(spec.number);
    f.title = spec.title;
    f.paper = spec.paper;
    f.claims = spec.claims;
    f.scenarios = spec.scenarios;
    figures.push_back(std::move(f));
    return figures.back();
  }
  void Plot(PaperFigure* f, const render::PlotSpec& spec, const std::string& stem) {
    if (!plots) return;
    render::WritePlot(spec, dir / (stem + ".png"), dir / (stem + ".svg"), 1100, 640);
    f->files.push_back("paper/" + stem + ".png");
  }
  void Grid(PaperFigure* f, const render::PlotGrid& grid, const std::string& stem) {
    if (!plots) return;
    render::WritePlotGrid(grid, dir / (stem + ".png"), dir / (stem + ".svg"), 1400, 900);
    f->files.push_back("paper/" + stem + ".png");
  }
};

std::string Missing(const std::string& what) {
  return "not drawn: " + what + " did not run (or failed) under the " + kFigurePreset + " preset";
}

// Figs. 7 and 13: two runs at one tick each, side by side and overlaid (b opaque, a as a
// ghost), from a camera that shows where the two configurations differ.
void Comparison(Writer* w, PaperFigure* f, const RunOutcome& a, int ka, const std::string& label_a,
                const RunOutcome& b, int kb, const std::string& label_b, const std::string& stem) {
  if (!w->images) return;
  render::Renderer renderer;
  const std::unique_ptr<engine::Simulator> sim_a = Replay(a);
  const std::unique_ptr<engine::Simulator> sim_b = Replay(b);
  ka = std::clamp(ka, 0, static_cast<int>(sim_a->result().ticks.size()) - 1);
  kb = std::clamp(kb, 0, static_cast<int>(sim_b->result().ticks.size()) - 1);
  const engine::OutputSpec& o = b.scenario.output;
  render::Scene scene_a = BuildScene(*sim_a, ka, Caption(*sim_a, ka));
  render::Scene scene_b = BuildScene(*sim_b, kb, Caption(*sim_b, kb));
  for (render::Scene* s : {&scene_a, &scene_b}) {  // d_s stays; the d_i shell would hide the arm
    s->shapes.erase(std::remove_if(s->shapes.begin(), s->shapes.end(),
                                   [](const render::Shape& x) { return x.name == "d_i shell"; }),
                    s->shapes.end());
  }
  const render::Camera camera = ComparisonCamera(scene_a, scene_b, o.width, o.height);
  scene_a.caption = {label_a, Caption(*sim_a, ka)};
  scene_b.caption = {label_b, Caption(*sim_b, kb)};
  render::Scene overlay = GhostOverlay(scene_b, scene_a);
  overlay.caption = {"both: " + label_b + " (solid), " + label_a + " (ghost)"};
  const render::Image ia = renderer.Render(scene_a, camera);
  const render::Image ib = renderer.Render(scene_b, camera);
  const render::Image io = renderer.Render(overlay, camera);
  render::WritePng((w->dir / (stem + ".png")).string(), SideBySide({ia, ib, io}));
  f->files.push_back("paper/" + stem + ".png");
}

bool StrictFirst(const engine::RunSummary& s) { return !s.relaxed && s.epsilon == 0.0; }

// Each drawing fills `f` (files and reading) from the runs of the scenarios `s` names by role.
using Draw = void (*)(Writer&, PaperFigure&, const std::vector<RunOutcome>&, const FigureSpec&);

// Fig. 3: scenario 1, first order, m against t for each α (and the α plots).
void MAgainstTimePerAlpha(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                          const FigureSpec& s) {
  const std::string& sweep = s.Scenario("sweep");
  const Runs runs = Select(all, sweep, StrictFirst);
  if (runs.empty()) {
    f.reading = Missing(sweep);
    return;
  }
  render::PlotSpec p = MPanel(s.plot_title);
  int i = 0;
  for (const RunOutcome* o : runs) {
    p.series.push_back(MSeries(*o, AlphaText(o->summary.alpha), render::DefaultPlotColor(i++)));
  }
  AddZoneMarkers(runs, &p);
  AddPaperMarks(s, &p);
  p.legend = render::LegendPosition::kBottomRight;
  w.Plot(&f, p, "fig3_m");
  if (w.plots) {
    for (const std::string& stem : WriteAlphaSweepPlots(all, sweep, w.dir.string())) {
      f.files.push_back("paper/" + stem + ".png");
    }
  }
  const RunOutcome* best = HighestPeak(runs);
  const RunOutcome* a5000 = WithAlpha(runs, 5000.0);
  f.reading =
      "Highest peak " + F("%.3f", best->summary.max_m_normalised) + " at " +
      AlphaText(best->summary.alpha) +
      (a5000 ? "; at α = 5000: " + F("%.3f", a5000->summary.max_m_normalised) + " (paper 0.91)"
             : std::string()) +
      ". The second and third images give the peak and the infeasible strict ticks "
      "against α for both presets.";
}

// Fig. 4: second order against the best first order.
void SecondAgainstFirstOrder(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                             const FigureSpec& s) {
  const Runs second = Select(all, s.Scenario("second_order"));
  const Runs first = Select(all, s.Scenario("first_order"), StrictFirst);
  if (second.empty() || first.empty()) {
    f.reading = Missing(second.empty() ? s.Scenario("second_order") : s.Scenario("first_order"));
    return;
  }
  render::PlotSpec p = MPanel(s.plot_title);
  int i = 0;
  for (const RunOutcome* o : second) {
    const render::PlotColor c = render::DefaultPlotColor(i++);
    p.series.push_back(MSeries(*o, "second order, " + AlphaText(o->summary.alpha), c));
    if (const RunOutcome* same = WithAlpha(first, o->summary.alpha)) {
      p.series.push_back(MSeries(*same, "first order, " + AlphaText(o->summary.alpha), c,
                                 render::PlotStyle::kDotted, 1.6));
    }
  }
  const RunOutcome* best = HighestPeak(first);
  p.series.push_back(MSeries(*best, "best first order (" + AlphaText(best->summary.alpha) + ")",
                             kBlack, render::PlotStyle::kDashed, 2.4));
  AddZoneMarkers(second, &p);
  AddPaperMarks(s, &p);
  p.legend = render::LegendPosition::kBottomRight;
  w.Plot(&f, p, "fig4_m");
  const RunOutcome* best_second = HighestPeak(second);
  f.reading = "Best second order " + F("%.3f", best_second->summary.max_m_normalised) + " (" +
              AlphaText(best_second->summary.alpha) + "), best first order " +
              F("%.3f", best->summary.max_m_normalised) + " (" + AlphaText(best->summary.alpha) +
              ").";
}

// Fig. 5: scenario 1 with the sphere near the elbow, the distance against time.
void DistanceToObstacle(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                        const FigureSpec& s) {
  const Runs obstacle = Select(all, s.Scenario("obstacle"));
  if (obstacle.empty()) {
    f.reading = Missing(s.Scenario("obstacle"));
    return;
  }
  render::PlotSpec p;
  p.title = s.plot_title;
  p.x_label = "t / s";
  p.y_label = "distance / m";
  int i = 0;
  std::string reading;
  for (const RunOutcome* o : obstacle) {
    const std::string label =
        AlphaText(o->summary.alpha) +
        (o->summary.obstacle_avoidance ? ", with the constraint" : ", without the constraint");
    p.series.push_back(
        {label, o->series->t, o->series->min_distance, render::DefaultPlotColor(i++),
         o->summary.obstacle_avoidance ? render::PlotStyle::kSolid : render::PlotStyle::kDashed,
         1.8});
    reading +=
        (reading.empty() ? "" : "; ") + label + ": minimum " + F("%.4f m", o->summary.min_distance);
  }
  const auto& c = obstacle.front()->scenario.controller;
  p.lines.push_back({c.security_distance, "d_s (paper: never crossed with the constraint)", false,
                     render::PlotStyle::kDashed, render::PlotColor(0.8, 0.1, 0.1)});
  p.lines.push_back({c.influence_distance, "d_i", false, render::PlotStyle::kDashed,
                     render::PlotColor(0.2, 0.5, 0.2)});
  AddPaperMarks(s, &p);
  p.legend = render::LegendPosition::kBottomLeft;
  w.Plot(&f, p, "fig5_distance");
  f.reading = reading + " (d_s = " + F("%.3f m", c.security_distance) + ").";
}

// Fig. 6: m against time with the sphere.
void MNearObstacle(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                   const FigureSpec& s) {
  const std::string& name = s.Scenario("obstacle");
  const Runs with =
      Select(all, name, [](const engine::RunSummary& r) { return r.obstacle_avoidance; });
  const Runs without =
      Select(all, name, [](const engine::RunSummary& r) { return !r.obstacle_avoidance; });
  if (with.empty()) {
    f.reading = Missing(name);
    return;
  }
  render::PlotSpec p = MPanel(s.plot_title);
  int i = 0;
  for (const RunOutcome* o : with) {
    p.series.push_back(MSeries(*o, AlphaText(o->summary.alpha) + ", with the constraint",
                               render::DefaultPlotColor(i++)));
  }
  for (const RunOutcome* o : without) {
    if (o->summary.alpha == 0.0) continue;  // the α = 0 baseline is the constrained one
    p.series.push_back(MSeries(*o, AlphaText(o->summary.alpha) + ", without the constraint",
                               render::DefaultPlotColor(i++), render::PlotStyle::kDashed));
  }
  AddZoneMarkers(with, &p);
  const RunOutcome* optimised = with.back();
  const double d_i = optimised->scenario.controller.influence_distance;
  const auto [enter, leave] = WithinInterval(*optimised, d_i);
  if (std::isfinite(enter)) {
    p.lines.push_back({enter, "within d_i", true, render::PlotStyle::kDotted, kGrey});
    p.lines.push_back({leave, "leaves d_i", true, render::PlotStyle::kDotted, kGrey});
    f.reading = "With " + AlphaText(optimised->summary.alpha) + " the sphere is within d_i from " +
                F("%.2f s", enter) + " to " + F("%.2f s", leave) +
                " (dotted lines); claim C4 measures the gap to α = 0 there.";
  } else {
    f.reading = "The sphere never comes within d_i of the arm in the α = " +
                F("%g", optimised->summary.alpha) + " run.";
  }
  AddPaperMarks(s, &p);
  p.legend = render::LegendPosition::kBottomRight;
  w.Plot(&f, p, "fig6_m");
}

// Fig. 7: the arm at the closest approach, without and with the constraint (α = 0).
void ConfigurationsAtClosestApproach(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                                     const FigureSpec& s) {
  const RunOutcome* without = nullptr;
  const RunOutcome* with = nullptr;
  for (const RunOutcome* o : Select(all, s.Scenario("obstacle"))) {
    if (o->summary.alpha != 0.0) continue;
    (o->summary.obstacle_avoidance ? with : without) = o;
  }
  if (without == nullptr || with == nullptr) {
    f.reading = Missing(s.Scenario("obstacle") + " at α = 0");
    return;
  }
  const double t = without->summary.min_distance_time;
  const int k = static_cast<int>(std::lround(t / without->scenario.controller.dt));
  Comparison(&w, &f, *without, k, "(a) without the obstacle constraint", *with, k,
             "(b) with the obstacle constraint", "fig7_configurations");
  f.reading = "At t = " + F("%.2f s", t) +
              " (the unconstrained run's closest approach), α = 0: (a), (b), and (b) solid "
              "with (a) as a ghost; the camera looks across the links that moved most.";
}

// Scenario 2's strict first-order α = 0 run (its minimum of m is "the singularity"), or null.
const RunOutcome* StrictZero(const std::vector<RunOutcome>& all, const std::string& name) {
  return WithAlpha(Select(all, name, StrictFirst), 0.0);
}
double SingularityTime(const RunOutcome* zero) {
  return zero ? zero->summary.time_of_min_m : std::nan("");
}

// Fig. 8: scenario 2, α swept.
void MTowardsSingularity(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                         const FigureSpec& s) {
  const std::string& sweep = s.Scenario("sweep");
  const double t_sing = SingularityTime(StrictZero(all, sweep));
  const Runs runs = Select(all, sweep, StrictFirst);
  if (runs.empty()) {
    f.reading = Missing(sweep);
    return;
  }
  render::PlotSpec p = MPanel(s.plot_title);
  int i = 0;
  for (const RunOutcome* o : runs) {
    const int fallbacks = o->summary.fallback_ticks;
    p.series.push_back(MSeries(
        *o,
        AlphaText(o->summary.alpha) +
            (fallbacks > 0 ? " (" + std::to_string(fallbacks) + " fallback ticks)" : std::string()),
        render::DefaultPlotColor(i++)));
  }
  AddZoneMarkers(runs, &p);
  if (std::isfinite(t_sing)) {
    p.lines.push_back(
        {t_sing, "singularity (minimum of α = 0)", true, render::PlotStyle::kDotted, kGrey});
  }
  AddPaperMarks(s, &p, t_sing);
  p.legend = render::LegendPosition::kBest;
  w.Plot(&f, p, "fig8_m");
  std::string reading = "At the singularity (t = " + F("%.2f s", t_sing) + "): ";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    reading += (k ? ", " : "") + AlphaText(runs[k]->summary.alpha) + " " +
               F("%.3f", MAt(*runs[k], t_sing));
  }
  f.reading = reading + ". The paper gives no value for this figure.";
}

// Fig. 9: scenario 1 relaxed, with the strict runs of the same file.
void MRelaxedAndStrict(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                       const FigureSpec& s) {
  const Runs runs = Select(all, s.Scenario("relaxed"));
  if (runs.empty()) {
    f.reading = Missing(s.Scenario("relaxed"));
    return;
  }
  render::PlotSpec p = MPanel(s.plot_title);
  std::map<double, render::PlotColor> colour;
  for (const RunOutcome* o : runs) {
    if (!colour.count(o->summary.alpha)) {
      colour.emplace(o->summary.alpha, render::DefaultPlotColor(int(colour.size())));
    }
  }
  std::string reading;
  for (const RunOutcome* o : runs) {
    const bool relaxed = o->summary.relaxed;
    p.series.push_back(MSeries(*o,
                               AlphaText(o->summary.alpha) + (relaxed ? ", relaxed" : ", strict"),
                               colour[o->summary.alpha],
                               relaxed ? render::PlotStyle::kSolid : render::PlotStyle::kDashed));
    if (relaxed) {
      reading +=
          (reading.empty() ? "" : "; ") + AlphaText(o->summary.alpha) + ": peak " +
          F("%.3f", o->summary.max_m_normalised) + ", 0.8 at " +
          (o->summary.time_to_0_8 ? F("%.2f s", *o->summary.time_to_0_8) : std::string("never"));
    }
  }
  AddZoneMarkers(runs, &p);
  p.lines.push_back({0.8, "m / m_max = 0.8", false, render::PlotStyle::kDotted, kGrey});
  AddPaperMarks(s, &p);
  p.legend = render::LegendPosition::kBottomRight;
  w.Plot(&f, p, "fig9_m");
  f.reading = reading + " (relaxed runs; the dashed curves are the strict runs at the same α).";
}

// Fig. 10: scenario 1 relaxed, the hand's path, with whether each run reached its goal.
void HandPathAndGoal(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                     const FigureSpec& s) {
  const Runs runs =
      Select(all, s.Scenario("relaxed"), [](const engine::RunSummary& r) { return r.relaxed; });
  if (runs.empty()) {
    f.reading = Missing(s.Scenario("relaxed") + " (relaxed runs)");
    return;
  }
  std::vector<std::pair<const RunOutcome*, std::string>> labelled;
  std::string reading;
  for (const RunOutcome* o : runs) {
    labelled.push_back({o, AlphaText(o->summary.alpha) + ", relaxed"});
    reading += (reading.empty() ? "Largest deviation: " : "; ") + AlphaText(o->summary.alpha) +
               " " + DeviationText(*o) +
               (o->summary.goal_reached ? ", goal reached" : ", goal NOT reached");
  }
  w.Grid(&f, PathGrid(s.plot_title, labelled), "fig10_path");
  f.reading = reading + ".";
}

// Fig. 11: scenario 2 relaxed near the singularity, with the strict runs at the same α.
void MRelaxedNearSingularity(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                             const FigureSpec& s) {
  const Runs s2_relaxed = Select(all, s.Scenario("relaxed"));
  const RunOutcome* s2_zero = StrictZero(all, s.Scenario("strict"));
  const double t_sing = SingularityTime(s2_zero);
  if (s2_relaxed.empty()) {
    f.reading = Missing(s.Scenario("relaxed"));
    return;
  }
  render::PlotSpec p = MPanel(s.plot_title);
  const Runs strict = Select(all, s.Scenario("strict"), StrictFirst);
  int i = 0;
  std::string reading = "At t = " + F("%.2f s", t_sing) + ": ";
  for (const RunOutcome* o : s2_relaxed) {
    const render::PlotColor c = render::DefaultPlotColor(i++);
    p.series.push_back(MSeries(*o, AlphaText(o->summary.alpha) + ", relaxed", c));
    if (const RunOutcome* r = WithAlpha(strict, o->summary.alpha)) {
      p.series.push_back(MSeries(*r, AlphaText(o->summary.alpha) + ", strict", c,
                                 render::PlotStyle::kDashed, 1.5));
    }
    reading += AlphaText(o->summary.alpha) + " relaxed " + F("%.3f", MAt(*o, t_sing)) + ", ";
  }
  if (s2_zero != nullptr) {
    p.series.push_back(
        MSeries(*s2_zero, "α = 0, strict (baseline)", kBlack, render::PlotStyle::kDotted, 2.0));
    reading += "strict α = 0 " + F("%.3f", MAt(*s2_zero, t_sing));
  }
  AddZoneMarkers(s2_relaxed, &p);
  if (std::isfinite(t_sing)) {
    p.lines.push_back(
        {t_sing, "singularity (minimum of α = 0)", true, render::PlotStyle::kDotted, kGrey});
  }
  AddPaperMarks(s, &p, t_sing);
  p.legend = render::LegendPosition::kBottomRight;
  w.Plot(&f, p, "fig11_m");
  f.reading = reading +
              " (the paper does not give the time of its singularity; its values "
              "are drawn at this path's).";
}

// Fig. 12: scenario 2 relaxed, the hand's path.
void HandPath(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all, const FigureSpec& s) {
  const Runs s2_relaxed = Select(all, s.Scenario("relaxed"));
  if (s2_relaxed.empty()) {
    f.reading = Missing(s.Scenario("relaxed"));
    return;
  }
  std::vector<std::pair<const RunOutcome*, std::string>> labelled;
  std::string reading;
  for (const RunOutcome* o : s2_relaxed) {
    labelled.push_back({o, AlphaText(o->summary.alpha) + ", relaxed"});
    reading += (reading.empty() ? "Largest deviation: " : "; ") + AlphaText(o->summary.alpha) +
               " " + DeviationText(*o);
  }
  w.Grid(&f, PathGrid(s.plot_title, labelled), "fig12_path");
  f.reading = reading + ".";
}

// Fig. 13: the final configurations, strict α = 0 against the relaxed run with the highest peak.
void FinalConfigurations(Writer& w, PaperFigure& f, const std::vector<RunOutcome>& all,
                         const FigureSpec& s) {
  const RunOutcome* s2_zero = StrictZero(all, s.Scenario("strict"));
  const RunOutcome* relaxed = HighestPeak(Select(all, s.Scenario("relaxed")));
  if (s2_zero == nullptr || relaxed == nullptr) {
    f.reading =
        Missing(s2_zero == nullptr ? s.Scenario("strict") + " at α = 0" : s.Scenario("relaxed"));
    return;
  }
  Comparison(&w, &f, *s2_zero, std::numeric_limits<int>::max(), "I) strict, α = 0", *relaxed,
             std::numeric_limits<int>::max(), "II) relaxed, " + AlphaText(relaxed->summary.alpha),
             "fig13_configurations");
  f.reading = "Final ticks; II) is the relaxed run with the highest peak. Final m/m_max: I) " +
              F("%.3f", s2_zero->summary.final_m_normalised) + ", II) " +
              F("%.3f", relaxed->summary.final_m_normalised) + "; final hand position error " +
              F("%.1f mm", 1e3 * s2_zero->summary.final_position_error) + " and " +
              F("%.1f mm", 1e3 * relaxed->summary.final_position_error) + ".";
}

// The drawings, registered by name: the scenario files' `report: figures:` entries name them
// (`draw:`) and give the scenarios they read (`runs:`, by role).
struct Drawing {
  const char* name;
  Draw draw;
  std::vector<const char*> roles;
  enum Kind { kPlot, kGrid, kRenders };
  Kind kind = kPlot;  ///< kPlot: plot_title, paper_lines, paper_points; kGrid: plot_title only.
  bool singularity = false;  ///< Knows the singularity's time (paper_points' x: singularity).
};

const std::vector<Drawing>& Drawings() {
  static const std::vector<Drawing> drawings = {
      {"m_against_time_per_alpha", MAgainstTimePerAlpha, {"sweep"}},
      {"second_against_first_order", SecondAgainstFirstOrder, {"second_order", "first_order"}},
      {"distance_to_obstacle", DistanceToObstacle, {"obstacle"}},
      {"m_near_obstacle", MNearObstacle, {"obstacle"}},
      {"configurations_at_closest_approach",
       ConfigurationsAtClosestApproach,
       {"obstacle"},
       Drawing::kRenders},
      {"m_towards_singularity", MTowardsSingularity, {"sweep"}, Drawing::kPlot, true},
      {"m_relaxed_and_strict", MRelaxedAndStrict, {"relaxed"}},
      {"hand_path_and_goal", HandPathAndGoal, {"relaxed"}, Drawing::kGrid},
      {"m_relaxed_near_singularity",
       MRelaxedNearSingularity,
       {"relaxed", "strict"},
       Drawing::kPlot,
       true},
      {"hand_path", HandPath, {"relaxed"}, Drawing::kGrid},
      {"final_configurations", FinalConfigurations, {"strict", "relaxed"}, Drawing::kRenders},
  };
  return drawings;
}

const Drawing* FindDrawing(const std::string& name) {
  for (const Drawing& d : Drawings()) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

// The figures of one scenario file's `report:` section (none without one; the rest of the
// section is checked by ReadClaimSpecs).
std::vector<FigureSpec> ReadFile(const std::string& file) {
  std::vector<FigureSpec> specs;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return specs;  // e.g. a scenario from a string
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const std::exception& e) {
    throw InputError(file + ": error: cannot read the scenario file (" + std::string(e.what()) +
                     ")");
  }
  if (!root.IsMap() || !root["report"] || !root["report"].IsMap()) return specs;
  const YAML::Node figures = root["report"]["figures"];
  if (!figures) return specs;
  ForEachReportEntry(
      file, figures, "report.figures", "a list of figures",
      "a mapping (figure, draw, title, paper, claims, runs)",
      {"figure", "draw", "title", "paper", "claims", "runs", "plot_title", "paper_lines",
       "paper_points"},
      [&](const YAML::Node& e, const std::string& path) {
        FigureSpec spec;
        spec.source = ReportPlace(file, e);
        const YAML::Node number = e["figure"];
        if (!number || !number.IsScalar() || !YAML::convert<int>::decode(number, spec.number) ||
            spec.number < 1) {
          throw InputError(ReportPlace(file, number ? number : e) + ": error: " + path +
                           ".figure: expected the paper's figure number, e.g. figure: 3");
        }
        spec.draw = ReportText(file, e, "draw", path);
        spec.title = ReportText(file, e, "title", path);
        spec.paper = ReportText(file, e, "paper", path);
        const Drawing* drawing = FindDrawing(spec.draw);
        if (drawing == nullptr) {
          throw InputError(ReportPlace(file, e["draw"]) + ": error: " + path + ".draw: '" +
                           spec.draw + "' is not a figure drawing (expected one of " +
                           ReportNamesOf(Drawings()) + ")");
        }
        const YAML::Node claims = e["claims"];
        if (claims) {
          if (!claims.IsSequence()) {
            throw InputError(ReportPlace(file, claims) + ": error: " + path +
                             ".claims: expected a list of claim ids, e.g. claims: [C1, C8]");
          }
          for (const YAML::Node& c : claims) {
            if (!c.IsScalar() || c.Scalar().empty()) {
              throw InputError(ReportPlace(file, c) + ": error: " + path +
                               ".claims: expected a list of claim ids, e.g. claims: [C1, C8]");
            }
            spec.claims.push_back(c.Scalar());
          }
        }
        const YAML::Node runs = e["runs"];
        if (runs && !runs.IsMap()) {
          throw InputError(ReportPlace(file, runs) + ": error: " + path +
                           ".runs: expected a mapping of roles to scenario names");
        }
        if (runs) {
          for (const auto& kv : runs) {
            const std::string role = kv.first.as<std::string>();
            bool known = false;
            std::string roles;
            for (const char* r : drawing->roles) {
              known = known || role == r;
              roles += (roles.empty() ? "" : ", ") + std::string(r);
            }
            if (!known) {
              throw InputError(ReportPlace(file, kv.first) + ": error: " + path + ".runs." + role +
                               ": not a role of " + spec.draw + " (its roles: " + roles + ")");
            }
            if (!kv.second.IsScalar() || kv.second.Scalar().empty()) {
              throw InputError(ReportPlace(file, kv.second) + ": error: " + path + ".runs." + role +
                               ": expected a scenario name");
            }
            spec.runs[role] = kv.second.Scalar();
            if (std::find(spec.scenarios.begin(), spec.scenarios.end(), kv.second.Scalar()) ==
                spec.scenarios.end()) {
              spec.scenarios.push_back(kv.second.Scalar());
            }
          }
        }
        if (drawing->kind != Drawing::kRenders)
          spec.plot_title = ReportText(file, e, "plot_title", path);
        for (const char* key : {"plot_title", "paper_lines", "paper_points"}) {
          const bool takes = drawing->kind == Drawing::kPlot ||
                             (drawing->kind == Drawing::kGrid && std::string(key) == "plot_title");
          if (e[key] && !takes) {
            throw InputError(ReportPlace(file, e[key]) + ": error: " + path + "." + key + ": " +
                             spec.draw +
                             (drawing->kind == Drawing::kRenders ? " draws renders, not a plot"
                                                                 : " draws a grid of paths") +
                             "; remove the key");
          }
        }
        auto number_of = [&](const YAML::Node& m, const char* key, const std::string& where) {
          double v = 0.0;
          if (!m[key] || !m[key].IsScalar() || !YAML::convert<double>::decode(m[key], v) ||
              !std::isfinite(v)) {
            throw InputError(ReportPlace(file, m[key] ? m[key] : m) + ": error: " + where + "." +
                             key + ": expected a finite number");
          }
          return v;
        };
        if (const YAML::Node lines = e["paper_lines"]) {
          ForEachReportEntry(
              file, lines, path + ".paper_lines", "a list of {value: NUMBER, label: TEXT}",
              "{value: NUMBER, label: TEXT}", {"value", "label"},
              [&](const YAML::Node& l, const std::string& where) {
                const double value = number_of(l, "value", where);
                spec.paper_lines.push_back({value, ReportText(file, l, "label", where)});
              });
        }
        if (const YAML::Node points = e["paper_points"]) {
          ForEachReportEntry(
              file, points, path + ".paper_points", "a list of {x, y, label, size}",
              "{x: NUMBER or singularity, y: NUMBER, label: TEXT, size: NUMBER (default 3)}",
              {"x", "y", "label", "size"}, [&](const YAML::Node& m, const std::string& where) {
                FigureSpec::PaperPoint point;
                if (m["x"] && m["x"].IsScalar() && m["x"].Scalar() == "singularity") {
                  if (!drawing->singularity) {
                    throw InputError(ReportPlace(file, m["x"]) + ": error: " + where + ".x: " +
                                     spec.draw + " has no singularity; give the x as a number");
                  }
                  point.at_singularity = true;
                } else {
                  point.x = number_of(m, "x", where);
                }
                point.y = number_of(m, "y", where);
                point.label = ReportText(file, m, "label", where);
                if (m["size"]) {
                  point.size = number_of(m, "size", where);
                  if (point.size <= 0.0) {
                    throw InputError(ReportPlace(file, m["size"]) + ": error: " + where +
                                     ".size: expected a positive marker size");
                  }
                }
                spec.paper_points.push_back(std::move(point));
              });
        }
        for (const char* role : drawing->roles) {
          if (!spec.runs.count(role)) {
            throw InputError(ReportPlace(file, e) + ": error: " + path + ".runs." + role +
                             ": missing (" + spec.draw + " draws the runs of that scenario)");
          }
        }
        specs.push_back(std::move(spec));
      });
  return specs;
}

}  // namespace

const std::string& FigureSpec::Scenario(const std::string& role) const {
  const auto it = runs.find(role);
  if (it == runs.end()) throw std::logic_error(source + ": figure has no runs." + role);
  return it->second;
}

std::vector<FigureSpec> ReadFigureSpecs(const std::vector<std::string>& files) {
  std::vector<FigureSpec> specs;
  std::set<std::string> read;
  std::map<int, std::string> numbers;  // figure -> where
  for (const std::string& file : files) {
    if (!read.insert(file).second) continue;
    for (FigureSpec& spec : ReadFile(file)) {
      const auto [it, fresh] = numbers.emplace(spec.number, spec.source);
      if (!fresh) {
        throw InputError(spec.source + ": error: figure " + std::to_string(spec.number) +
                         " is also defined at " + it->second +
                         "; give each figure one number, in one file");
      }
      specs.push_back(std::move(spec));
    }
  }
  std::stable_sort(specs.begin(), specs.end(),
                   [](const FigureSpec& a, const FigureSpec& b) { return a.number < b.number; });
  return specs;
}

std::vector<FigureSpec> ReadFigureSpecs(const std::vector<RunOutcome>& all) {
  std::vector<std::string> files;
  for (const RunOutcome& o : all) files.push_back(o.scenario.source);
  std::vector<FigureSpec> specs = ReadFigureSpecs(files);  // checked before the runs
  // The paper's other figures: those of the paper-part files beside a paper-part file run, so
  // that a figure whose file was not run is listed and says so. Such a file is not run: one that
  // cannot be read is left out here (`validate` reports it), and a number already given by a
  // file run is that file's.
  std::set<int> numbers;
  for (const FigureSpec& f : specs) numbers.insert(f.number);
  std::set<std::string> run(files.begin(), files.end()), folders;
  for (const std::string& file : run) {
    std::error_code ec;
    if (fs::is_regular_file(file, ec) && ReportPart(file) == "paper") {
      folders.insert(fs::path(file).parent_path().string());
    }
  }
  for (const std::string& folder : folders) {
    std::vector<std::string> siblings;
    std::error_code ec;
    for (fs::directory_iterator it(folder.empty() ? "." : folder, ec), end; !ec && it != end;
         it.increment(ec)) {
      const fs::path p = folder.empty() ? it->path().filename() : it->path();
      if (p.extension() == ".yaml" && !run.count(p.string())) siblings.push_back(p.string());
    }
    std::sort(siblings.begin(), siblings.end());
    for (const std::string& sibling : siblings) {
      if (ReportPart(sibling) != "paper") continue;
      std::vector<FigureSpec> more;
      try {
        more = ReadFile(sibling);
      } catch (const InputError&) {
        continue;
      }
      for (FigureSpec& f : more) {
        if (numbers.insert(f.number).second) specs.push_back(std::move(f));
      }
    }
  }
  std::stable_sort(specs.begin(), specs.end(),
                   [](const FigureSpec& a, const FigureSpec& b) { return a.number < b.number; });
  return specs;
}

std::string AlphaSweepScenario(const std::vector<FigureSpec>& specs) {
  for (const FigureSpec& s : specs) {
    if (s.draw == "m_against_time_per_alpha") return s.Scenario("sweep");
  }
  return "";
}

std::string RunLabel(const RunOutcome& run, const std::vector<const RunOutcome*>& group) {
  // Each attribute in words; only those that differ within the group are named.
  using Attributes = std::vector<std::pair<std::string, std::string>>;
  auto attributes = [](const RunOutcome& o) {
    const engine::RunSummary& s = o.summary;
    const ik::RelaxationOptions& r = o.scenario.controller.relaxation;
    Attributes a;
    a.push_back({"preset", o.scenario.preset + " preset"});
    a.push_back({"alpha", AlphaText(s.alpha)});
    a.push_back({"epsilon", s.epsilon == 0.0   ? std::string("first order")
                            : s.epsilon == 1.0 ? std::string("second order")
                                               : "ε = " + F("%g", s.epsilon)});
    a.push_back({"relaxed", s.relaxed ? "relaxed" : "strict"});
    a.push_back({"avoidance", s.obstacle_avoidance ? "with the distance constraint"
                                                   : "without the distance constraint"});
    a.push_back({"self", o.scenario.self_collision ? "with self-collision rows"
                                                   : "without self-collision rows"});
    a.push_back({"plant", s.plant + " plant"});
    if (s.relaxed) {
      a.push_back({"q_low", "Q_low = " + F("%g", r.stiffness.q_low)});
      a.push_back({"t_rho", "T_ρ = " + F("%g", r.stiffness.t_rho) + " s"});
      a.push_back({"delta", "|δ| ≤ " + F("%g", r.delta_upper[0]) + " m/s, " +
                                F("%g", r.delta_upper[3]) + " rad/s"});
    }
    return a;
  };
  const Attributes mine = attributes(run);
  std::map<std::string, std::set<std::string>> values;
  for (const RunOutcome* o : group) {
    for (const auto& [key, text] : attributes(*o)) values[key].insert(text);
  }
  std::string label;
  for (const auto& [key, text] : mine) {
    if (values[key].size() < 2) continue;
    label += (label.empty() ? "" : ", ") + text;
  }
  return label.empty() ? run.scenario.run : label;
}

std::vector<PaperFigure> WritePaperFigures(const std::vector<RunOutcome>& all,
                                           const std::vector<FigureSpec>& specs,
                                           const fs::path& out, bool plots, bool images) {
  Writer w;
  w.dir = out / "paper";
  w.plots = plots;
  w.images = images;
  if (plots || images) fs::create_directories(w.dir);
  {
    std::error_code ec;  // stale figures of an earlier suite go first, whatever is drawn now
    for (fs::directory_iterator it(w.dir, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& p = it->path();
      std::error_code ignored;
      if (p.extension() == ".png" || p.extension() == ".svg") fs::remove(p, ignored);
    }
  }
  for (const FigureSpec& spec : specs) {
    const Drawing* drawing = FindDrawing(spec.draw);
    if (drawing == nullptr) {
      throw InputError(spec.source + ": error: '" + spec.draw + "' is not a figure drawing");
    }
    PaperFigure& f = w.Add(spec);
    drawing->draw(w, f, all, spec);
  }
  return w.figures;
}

std::vector<PaperFigure> WritePaperFigures(const std::vector<RunOutcome>& all, const fs::path& out,
                                           bool plots, bool images) {
  return WritePaperFigures(all, ReadFigureSpecs(all), out, plots, images);
}

}  // namespace reflex::scenarios
