#include "scenarios/suite_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "render/plot.h"
#include "render/png_writer.h"
#include "world/atomic_file.h"

namespace reflex::suite {
namespace {

namespace fs = std::filesystem;
using Predicate = std::function<bool(const engine::RunSummary&)>;

// printf-style formatting of one number (the formats are literals at every call).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
std::string Format(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}
#pragma GCC diagnostic pop

std::vector<const RunOutcome*> Select(const std::vector<RunOutcome>& all, const std::string& name,
                                      const Predicate& keep = nullptr) {
  std::vector<const RunOutcome*> out;
  for (const RunOutcome& o : all) {
    if (o.ok && o.scenario.name == name && (!keep || keep(o.summary))) out.push_back(&o);
  }
  return out;
}

const RunOutcome* Best(const std::vector<const RunOutcome*>& runs) {
  const RunOutcome* best = nullptr;
  for (const RunOutcome* o : runs) {
    if (best == nullptr || o->summary.max_m_normalised > best->summary.max_m_normalised) best = o;
  }
  return best;
}

}  // namespace

namespace {

std::string Cell(const std::optional<double>& v, const char* format) {
  return v ? Format(format, *v) : "—";
}

// The outcome cell of a run: "completed", "stopped safely: …" or "**FAILED**: …".
std::string OutcomeText(const RunOutcome& o, bool markdown) {
  if (o.outcome == Outcome::kCompleted) return "completed";
  const std::string head =
      o.outcome == Outcome::kFailed ? (markdown ? "**FAILED**" : "FAILED") : "stopped safely";
  std::string text = head + ": " + o.reason;
  if (markdown) {  // one table cell: no line break, no unescaped '|'
    std::string cell;
    for (const char c : text)
      cell += c == '|' ? std::string("\\|") : std::string(1, c == '\n' ? ' ' : c);
    text = cell;
  }
  return text;
}

std::string RunsTable(const std::vector<RunOutcome>& all) {
  std::ostringstream md;
  md << "| scenario | run | outcome | plant | α | ε | relaxed | max m/m_max | mean | t(0.8) s | "
        "min d m | margin to d_s m | max pos. err. m | goal | fallbacks | joint at limit / beyond "
        "| max q̈ rad/s² | max jerk rad/s³ | tick median µs | × real time "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RunOutcome& o : all) {
    const engine::RunSummary& s = o.summary;
    if (!o.ok) {  // no figures: a failed run claims nothing
      md << "| " << o.scenario.name << " | " << o.scenario.run << " | " << OutcomeText(o, true)
         << " ||||||||||||||||||\n";  // the 17 empty cells of the figures
      continue;
    }
    const bool obstacles = s.num_obstacles > 0;
    md << "| " << s.scenario << " | " << s.run << " | " << OutcomeText(o, true) << " | " << s.plant
       << " | " << Format("%g", s.alpha) << " | " << Format("%g", s.epsilon) << " | "
       << (s.relaxed ? "yes" : "no") << " | " << Format("%.3f", s.max_m_normalised) << " | "
       << Format("%.3f", s.mean_m_normalised) << " | " << Cell(s.time_to_0_8, "%.2f") << " | "
       << (obstacles ? Format("%.4f", s.min_distance) : "—") << " | "
       << (obstacles ? Format("%+.4f", s.distance_margin) : "—") << " | "
       << Format("%.2e", s.max_position_error) << " | " << (s.goal_reached ? "yes" : "no") << " | "
       << s.fallback_ticks << " | " << s.joint_zone_entries << " / " << s.joint_limit_breaches
       << " | " << Format("%.1f", s.max_joint_acceleration) << " | "
       << Format("%.0f", s.max_joint_jerk) << " | " << Format("%.1f", o.tick.median * 1e6) << " | "
       << Format("%.0f", o.wall_s > 0 ? o.scenario.duration / o.wall_s : 0.0) << " |\n";
  }
  return md.str();
}

// Sweep plots of one scenario file: m/m_max for every run, distance, hand paths.
std::vector<std::string> WriteSweepPlots(const std::vector<const RunOutcome*>& runs,
                                         const fs::path& dir) {
  std::vector<std::string> stems;
  if (runs.empty()) return stems;
  const std::string name = runs.front()->scenario.name;
  render::PlotSpec m;
  m.title = "Normalised manipulability — " + name;
  m.x_label = "t / s";
  m.y_label = "m / m_max";
  render::PlotSpec d;
  d.title = "Minimum distance to the obstacles — " + name;
  d.x_label = "t / s";
  d.y_label = "distance / m";
  render::PlotSpec p;
  p.title = "Hand path (y–z): reference and computed — " + name;
  p.x_label = "y / m";
  p.y_label = "z / m";
  p.equal_aspect = true;
  bool obstacles = false;
  int i = 0;
  for (const RunOutcome* o : runs) {
    const RunSeries& series = *o->series;
    const std::vector<double>& t = series.t;
    const std::vector<double>& mn = series.m_normalised;
    const std::vector<double>& dist = series.min_distance;
    std::vector<double> y, z;
    for (const Eigen::Vector3d& p_hand : series.p_hand) {
      y.push_back(p_hand.y());
      z.push_back(p_hand.z());
    }
    m.series.push_back({o->scenario.run, t, mn, render::DefaultPlotColor(i)});
    if (o->summary.num_obstacles > 0) {
      obstacles = true;
      d.series.push_back({o->scenario.run, t, dist, render::DefaultPlotColor(i)});
    }
    p.series.push_back({o->scenario.run, y, z, render::DefaultPlotColor(i)});
    ++i;
  }
  {
    std::vector<double> y, z;
    for (const Eigen::Vector3d& p_ref : runs.front()->series->p_ref) {
      y.push_back(p_ref.y());
      z.push_back(p_ref.z());
    }
    p.series.push_back(
        {"reference", y, z, render::PlotColor(0, 0, 0), render::PlotStyle::kDashed, 2.0});
  }
  render::WritePlot(m, dir / "sweep_manipulability.png", dir / "sweep_manipulability.svg");
  stems.push_back("sweep_manipulability");
  if (obstacles) {
    const auto& c = runs.front()->scenario.controller;
    d.lines.push_back({c.security_distance, "d_s", false, render::PlotStyle::kDashed,
                       render::PlotColor(0.8, 0.1, 0.1)});
    d.lines.push_back({c.influence_distance, "d_i", false, render::PlotStyle::kDashed,
                       render::PlotColor(0.2, 0.5, 0.2)});
    render::WritePlot(d, dir / "sweep_distance.png", dir / "sweep_distance.svg");
    stems.push_back("sweep_distance");
  }
  render::WritePlot(p, dir / "sweep_path.png", dir / "sweep_path.svg");
  stems.push_back("sweep_path");
  return stems;
}

std::string Html(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Figures 7 and 13: the same instant side by side.
std::vector<std::pair<std::string, std::string>> WritePaperFigures(
    const std::vector<RunOutcome>& all, const fs::path& out) {
  std::vector<std::pair<std::string, std::string>> figures;
  render::Renderer renderer;
  auto pick = [&](const std::string& name, const Predicate& keep) -> const RunOutcome* {
    const auto runs = Select(all, name, keep);
    return runs.empty() ? nullptr : runs.front();
  };
  const RunOutcome* without = pick("paper_s1_obstacle", [](const engine::RunSummary& s) {
    return !s.obstacle_avoidance && s.alpha == 0.0;
  });
  const RunOutcome* with = pick("paper_s1_obstacle", [](const engine::RunSummary& s) {
    return s.obstacle_avoidance && s.alpha == 0.0;
  });
  if (without != nullptr && with != nullptr) {
    const double t = without->summary.min_distance_time;
    const int k = static_cast<int>(std::lround(t / without->scenario.controller.dt));
    const engine::OutputSpec& o = with->scenario.output;
    const std::unique_ptr<engine::Simulator> sim_without = Replay(*without);
    const std::unique_ptr<engine::Simulator> sim_with = Replay(*with);
    const render::Image a =
        RenderTick(&renderer, *sim_without, k, o.width, o.height,
                   "(a) without the obstacle constraint   " + Caption(*sim_without, k));
    const render::Image b =
        RenderTick(&renderer, *sim_with, k, o.width, o.height,
                   "(b) with the obstacle constraint   " + Caption(*sim_with, k));
    render::WritePng((out / "figure_7.png").string(), SideBySide({a, b}));
    figures.push_back({"figure_7.png", "Fig. 7: the same instant (t = " + Format("%.2f", t) +
                                           " s) without and with the obstacle constraint"});
  }
  const RunOutcome* strict = pick(
      "paper_s2_alpha", [](const engine::RunSummary& s) { return s.alpha == 0.0 && !s.relaxed; });
  const RunOutcome* relaxed = Best(Select(all, "paper_s2_relaxed", [](const engine::RunSummary& s) {
    return s.relaxed && s.alpha > 0.0;
  }));
  if (strict != nullptr && relaxed != nullptr) {
    const std::unique_ptr<engine::Simulator> sim_strict = Replay(*strict);
    const std::unique_ptr<engine::Simulator> sim_relaxed = Replay(*relaxed);
    const int ka = static_cast<int>(sim_strict->result().ticks.size()) - 1;
    const int kb = static_cast<int>(sim_relaxed->result().ticks.size()) - 1;
    const engine::OutputSpec& o = strict->scenario.output;
    const render::Image a =
        RenderTick(&renderer, *sim_strict, ka, o.width, o.height,
                   "I) no relaxation, no manipulability term   " + Caption(*sim_strict, ka));
    const render::Image b =
        RenderTick(&renderer, *sim_relaxed, kb, o.width, o.height,
                   "II) relaxation and manipulability (" + relaxed->scenario.run + ")   " +
                       Caption(*sim_relaxed, kb));
    render::WritePng((out / "figure_13.png").string(), SideBySide({a, b}));
    figures.push_back({"figure_13.png",
                       "Fig. 13: final configurations of scenario 2, I) without relaxation nor "
                       "manipulability optimisation, II) with both"});
  }
  return figures;
}

}  // namespace

// m/m_max of a run at the tick nearest t.
double MAtTime(const RunOutcome& o, double t) {
  const RunSeries& s = *o.series;
  double best = std::nan(""), gap = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    if (std::abs(s.t[k] - t) < gap) {
      gap = std::abs(s.t[k] - t);
      best = s.m_normalised[k];
    }
  }
  return best;
}

const RunOutcome* FindRun(const std::vector<RunOutcome>& all, const std::string& scenario,
                          const std::string& run) {
  for (const RunOutcome& o : all) {
    if (o.ok && o.scenario.name == scenario && o.scenario.run == run) return &o;
  }
  return nullptr;
}

// The sensitivity sweeps of the relaxation (relaxation_sweep_s1/_s2): the figure of merit
// against the largest position and orientation deviation, one marker per run, the Pareto front
// of each α as a line, the strict run(s) and the chosen defaults (paper_s*_relaxed, reflex
// preset) as their own markers, and the paper's reported values as horizontal lines (the paper
// gives no deviation). Scenario 1: the peak of m; scenario 2: m at the time of the strict α = 0
// run's minimum (near the singularity), as in claims C6 and C7.
std::vector<std::string> WriteParetoPlot(const std::vector<RunOutcome>& all,
                                         const std::vector<const RunOutcome*>& runs,
                                         const fs::path& dir) {
  if (runs.empty()) return {};
  const std::string name = runs.front()->scenario.name;
  const bool s1 = name == "relaxation_sweep_s1";
  double t_sing = 0.0;
  if (!s1) {
    const RunOutcome* zero = FindRun(all, "paper_s2_alpha", "preset_reflex-alpha_0");
    if (zero == nullptr) return {};
    t_sing = zero->summary.time_of_min_m;
  }
  auto merit = [&](const RunOutcome& o) {
    return s1 ? o.summary.max_m_normalised : MAtTime(o, t_sing);
  };
  std::map<double, std::vector<const RunOutcome*>> by_alpha;
  for (const RunOutcome* o : runs) by_alpha[o->summary.alpha].push_back(o);
  render::PlotGrid grid;
  grid.title = std::string("Relaxation: ") + (s1 ? "peak of m" : "m near the singularity") +
               " against the largest deviation (Q_low, T_ρ, δ bounds swept) — " + name;
  grid.cols = 2;
  for (int panel = 0; panel < 2; ++panel) {
    const bool position = panel == 0;
    auto deviation = [&](const RunOutcome& o) {
      return position ? 100.0 * std::max(o.summary.max_path_deviation, o.summary.max_position_error)
                      : o.summary.max_orientation_error * 180.0 / M_PI;
    };
    render::PlotSpec p;
    p.x_label = position ? "largest position deviation / cm" : "largest orientation deviation / °";
    p.y_label = s1 ? "peak m / m_max" : "m / m_max at t = " + Format("%.2f s", t_sing);
    int i = 0;
    for (const auto& [alpha, list] : by_alpha) {
      const render::PlotColor color = render::DefaultPlotColor(i++);
      std::vector<std::pair<double, double>> points;
      for (const RunOutcome* o : list) points.push_back({deviation(*o), merit(*o)});
      std::sort(points.begin(), points.end());
      render::PlotSeries all_points{"α = " + Format("%g", alpha) + ", every run",
                                    {},
                                    {},
                                    color,
                                    render::PlotStyle::kMarkers,
                                    1.2};
      render::PlotSeries front{"α = " + Format("%g", alpha) + ", Pareto front",
                               {},
                               {},
                               color,
                               render::PlotStyle::kSolid,
                               1.5};
      double best = -std::numeric_limits<double>::infinity();
      for (const auto& [x, y] : points) {
        all_points.x.push_back(x);
        all_points.y.push_back(y);
        if (y > best) {  // no run deviates less and reaches more
          best = y;
          front.x.push_back(x);
          front.y.push_back(y);
        }
      }
      p.series.push_back(std::move(all_points));
      p.series.push_back(std::move(front));
      const std::string a = Format("%g", alpha);
      const RunOutcome* strict =
          s1 ? FindRun(all, "paper_s1_relaxed", "preset_reflex-alpha_" + a + "-relaxation_off")
             : FindRun(all, "paper_s2_alpha", "preset_reflex-alpha_" + a);
      const RunOutcome* chosen =
          s1 ? FindRun(all, "paper_s1_relaxed", "preset_reflex-alpha_" + a + "-relaxation_on")
             : FindRun(all, "paper_s2_relaxed", "preset_reflex-alpha_" + a);
      if (strict != nullptr) {
        p.series.push_back({"α = " + a + ", strict",
                            {deviation(*strict)},
                            {merit(*strict)},
                            render::PlotColor(0, 0, 0),
                            render::PlotStyle::kMarkers,
                            2.5});
      }
      if (chosen != nullptr) {
        p.series.push_back({"α = " + a + ", the defaults (paper_s" + (s1 ? "1" : "2") + "_relaxed)",
                            {deviation(*chosen)},
                            {merit(*chosen)},
                            render::PlotColor(0.85, 0.1, 0.1),
                            render::PlotStyle::kMarkers,
                            2.5});
      }
    }
    if (s1) {
      p.lines.push_back({0.96, "paper: 0.96 relaxed (deviation not given)", false,
                         render::PlotStyle::kDashed, render::PlotColor(0.4, 0.4, 0.4)});
    } else {
      p.lines.push_back({0.82, "paper: 0.82 at α = 15000", false, render::PlotStyle::kDashed,
                         render::PlotColor(0.4, 0.4, 0.4)});
      p.lines.push_back({0.93, "paper: 0.93 at α = 90000", false, render::PlotStyle::kDashed,
                         render::PlotColor(0.4, 0.4, 0.4)});
    }
    grid.panels.push_back(std::move(p));
  }
  render::WritePlotGrid(grid, dir / "relaxation_pareto.png", dir / "relaxation_pareto.svg");
  return {"relaxation_pareto"};
}

void WriteSuiteReport(const std::vector<RunOutcome>& all, const fs::path& out, double elapsed_s,
                      bool images, bool plots) {
  const std::vector<Claim> claims = EvaluateClaims(all);
  // Outcomes: every run that did not complete is listed first, FAILED ones by name.
  int failed = 0, stopped = 0;
  double simulated = 0.0;  // what was simulated: a run that ended early counts its ticks only
  std::string failures_md, failures_html;
  for (const RunOutcome& o : all) {
    failed += o.outcome == Outcome::kFailed;
    stopped += o.outcome == Outcome::kStoppedSafely;
    simulated += o.summary.ticks * o.scenario.controller.dt;
    if (o.outcome == Outcome::kFailed) {
      failures_md +=
          "- **FAILED** " + o.scenario.name + " / " + o.scenario.run + ": " + o.reason + "\n";
      failures_html += "<li><b>FAILED</b> " + Html(o.scenario.name + " / " + o.scenario.run) +
                       ": " + Html(o.reason) + "</li>";
    }
  }
  const std::string counts = std::to_string(all.size()) + (all.size() == 1 ? " run (" : " runs (") +
                             std::to_string(static_cast<int>(all.size()) - failed - stopped) +
                             " completed, " + std::to_string(stopped) + " stopped safely, " +
                             std::to_string(failed) + " failed), " + Format("%.1f", simulated) +
                             " s simulated";
  std::ostringstream md;
  md << "# Reflex suite summary\n\n"
     << counts << " in " << Format("%.1f", elapsed_s) << " s of wall time.\n\n"
     << failures_md << (failures_md.empty() ? "" : "\n") << "## The paper's claims\n\n"
     << "Each claim is a test on the runs (scenarios/claims.h), evaluated once per controller "
        "preset.\n\n"
     << ClaimsTableMarkdown(claims) << "\n### Verdicts\n\n"
     << VerdictTableMarkdown(claims)
     << "\n### Scenario 1: peak of m and infeasible strict ticks against α\n\n"
     << AlphaSweepMarkdown(all) << "\n## All runs\n\n"
     << RunsTable(all);

  // Group the runs by scenario (file order).
  std::vector<std::string> names;
  std::map<std::string, std::vector<const RunOutcome*>> groups, listed;
  for (const RunOutcome& o : all) {
    if (!listed.count(o.scenario.name)) names.push_back(o.scenario.name);
    listed[o.scenario.name].push_back(&o);
    if (o.ok) groups[o.scenario.name].push_back(&o);
  }
  std::map<std::string, std::vector<std::string>> sweep_plots;
  if (plots) {
    for (const std::string& name : names) {
      if (groups[name].empty()) continue;
      sweep_plots[name] = WriteSweepPlots(groups[name], out / name);
      if (name.rfind("relaxation_sweep_", 0) == 0) {
        for (const std::string& stem : WriteParetoPlot(all, groups[name], out / name)) {
          sweep_plots[name].push_back(stem);
        }
      }
    }
  }
  std::vector<std::pair<std::string, std::string>> figures;
  if (images) figures = WritePaperFigures(all, out);
  std::vector<std::string> alpha_plots;
  if (plots) alpha_plots = WriteAlphaSweepPlots(all, out.string());

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<title>Reflex suite report</title><style>"
    << "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}"
    << "table{border-collapse:collapse;font-size:13px;margin:1em 0}"
    << "td,th{border:1px solid #ccc;padding:3px 6px;text-align:left}th{background:#eef}"
    << "img{max-width:100%;border:1px solid #ddd;margin:4px 0}"
    << ".thumbs img{width:32%;vertical-align:top}.holds{color:#070}.not{color:#b00}"
    << "details{margin:.5em 0}</style></head><body>\n"
    << "<h1>Reflex suite report</h1>\n<p>" << counts << " in " << Format("%.1f", elapsed_s)
    << " s. Method: Dufour and Suleiman, <i>On Integrating Manipulability Index into Inverse "
       "Kinematics Solver</i>, reproduced on Baxter's left arm. Summary as Markdown: "
       "<a href=\"summary.md\">summary.md</a>.</p>\n"
    << (failures_html.empty() ? "" : "<ul class=\"not\">" + failures_html + "</ul>\n")
    << "<h2>The paper's claims</h2>\n<p>Each claim is a test on the runs, evaluated once per "
       "controller preset (<code>paper</code>: only the paper's equations; <code>reflex</code>: "
       "Reflex's defaults).</p>\n<table><tr><th></th><th>claim</th><th>paper</th>"
       "<th>Reflex, <code>paper</code> preset</th><th>verdict</th><th>Reflex, <code>reflex</code> "
       "preset</th><th>verdict</th></tr>\n";
  for (const Claim& c : claims) {
    h << "<tr><td>" << c.id << "</td><td>" << Html(c.statement) << "</td><td>" << Html(c.paper)
      << "</td>";
    for (const ClaimCheck* k : {&c.paper_preset, &c.reflex_preset}) {
      h << "<td>" << Html(k->reflex)
        << (k->cause.empty() ? "" : "<br><b>Cause:</b> " + Html(k->cause)) << "</td><td class=\""
        << (k->verdict == "holds" ? "holds" : "not") << "\"><b>" << k->verdict << "</b></td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
  for (const std::string& stem : alpha_plots) {
    h << "<img src=\"" << stem << ".png\" alt=\"" << stem << "\" style=\"width:49%\">\n";
  }
  for (const auto& [file, caption] : figures) {
    h << "<figure><img src=\"" << file << "\" alt=\"" << Html(caption) << "\"><figcaption>"
      << Html(caption) << "</figcaption></figure>\n";
  }
  for (const std::string& name : names) {
    const auto& runs = groups[name];
    h << "<h2 id=\"" << Html(name) << "\">" << Html(name) << "</h2>\n";
    {
      const engine::Scenario& first = listed[name].front()->scenario;
      h << "<p><b>" << Html(first.title) << "</b></p><p>" << Html(first.description) << "</p>\n";
    }
    h << "<table><tr><th>run</th><th>outcome</th><th>plant</th><th>α</th><th>ε</th><th>relaxed</th>"
         "<th>max m/m_max</th><th>t(0.8) s</th><th>min d m</th><th>goal</th><th>fallbacks</th>"
         "<th>max q̈ rad/s²</th><th>max jerk rad/s³</th><th>files</th></tr>\n";
    for (const RunOutcome* o : listed[name]) {
      const engine::RunSummary& s = o->summary;
      if (!o->ok) {  // no figures: a failed run claims nothing
        h << "<tr><td>" << Html(o->scenario.run) << "</td><td class=\"not\" colspan=\"13\">"
          << Html(OutcomeText(*o, false)) << "</td></tr>\n";
        continue;
      }
      h << "<tr><td>" << Html(s.run) << "</td><td"
        << (o->outcome == Outcome::kCompleted ? "" : " class=\"not\"") << ">"
        << Html(OutcomeText(*o, false)) << "</td><td>" << s.plant << "</td><td>"
        << Format("%g", s.alpha) << "</td><td>" << Format("%g", s.epsilon) << "</td><td>"
        << (s.relaxed ? "yes" : "no") << "</td><td>" << Format("%.3f", s.max_m_normalised)
        << "</td><td>" << Cell(s.time_to_0_8, "%.2f") << "</td><td>"
        << (s.num_obstacles > 0 ? Format("%.4f", s.min_distance) : "—") << "</td><td>"
        << (s.goal_reached ? "yes" : "no") << "</td><td>" << s.fallback_ticks << "</td><td>"
        << Format("%.1f", s.max_joint_acceleration) << "</td><td>"
        << Format("%.0f", s.max_joint_jerk) << "</td><td>"
        << "<a href=\"" << Html(name + "/" + s.run) << "/summary.json\">summary</a> · <a href=\""
        << Html(name + "/" + s.run) << "/timeseries.csv\">timeseries</a></td></tr>\n";
    }
    h << "</table>\n";
    for (const std::string& stem : sweep_plots[name]) {
      h << "<img src=\"" << Html(name + "/" + stem) << ".png\" alt=\"" << stem << "\">\n";
    }
    for (const RunOutcome* o : runs) {
      h << "<details><summary>" << Html(o->scenario.run) << ": plots and key frames</summary>"
        << "<div class=\"thumbs\">";
      const std::string base = name + "/" + o->scenario.run + "/";
      for (const std::string& stem : o->plots) {
        h << "<a href=\"" << Html(base + stem) << ".svg\"><img src=\"" << Html(base + stem)
          << ".png\" alt=\"" << stem << "\"></a>";
      }
      for (const Frame& f : o->frames) {
        h << "<img src=\"" << Html(base + f.name) << ".png\" alt=\"" << Html(f.what)
          << "\" title=\"" << Html(f.what) << "\">";
      }
      h << "</div></details>\n";
    }
  }
  h << "</body></html>\n";
  // The two summaries last (each atomically), so that a failure before leaves the old ones.
  world::WriteFileAtomically(out / "summary.md", md.str());
  world::WriteFileAtomically(out / "report.html", h.str());
}

}  // namespace reflex::suite
