#include "scenarios/suite_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "render/plot.h"
#include "scenarios/format.h"
#include "scenarios/frames.h"
#include "scenarios/paper_figures.h"
#include "world/atomic_file.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

const auto Format = FormatNumber;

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

// Text as one markdown table cell: no line break, no unescaped '|'.
std::string MarkdownCell(const std::string& text) {
  std::string cell;
  for (const char c : text)
    cell += c == '|' ? std::string("\\|") : std::string(1, c == '\n' ? ' ' : c);
  return cell;
}

// The named QP rows a run listed most often (RunSummary::RowTally): "name (k), …", or "—".
std::string RowTallyText(const std::vector<engine::RunSummary::RowTally>& tally) {
  std::string text;
  for (const auto& t : tally) {
    text += (text.empty() ? "" : ", ") + t.row + " (" + std::to_string(t.ticks) + ")";
  }
  return text.empty() ? "—" : text;
}
bool HasRowTallies(const engine::RunSummary& s) {
  return !s.top_binding_rows.empty() || !s.top_violated_rows.empty() ||
         !s.top_conflict_rows.empty();
}
constexpr const char* kQpRowsIntro =
    "The QP's named rows (ik/constraints/): per run, the rows most often binding (in the final "
    "working set of the solve used, the task's equalities left out), violated by the command "
    "beyond the check tolerance (with the collision rows fallback 3 let through), and in an "
    "infeasibility verdict (the constraint the dual active-set solver could not add and the "
    "working-set rows of its dual ray: a set with no common point, not necessarily a smallest "
    "one; its inequalities, the task's equality rows left out); in parentheses the number of "
    "ticks.";

std::string QpRowsMarkdown(const std::vector<RunOutcome>& all) {
  std::ostringstream md;
  md << kQpRowsIntro
     << "\n\n| scenario | run | binding | violated | infeasible |\n|---|---|---|---|---|\n";
  for (const RunOutcome& o : all) {
    if (!o.ok || !HasRowTallies(o.summary)) continue;
    const engine::RunSummary& s = o.summary;
    md << "| " << s.scenario << " | " << s.run << " | "
       << MarkdownCell(RowTallyText(s.top_binding_rows)) << " | "
       << MarkdownCell(RowTallyText(s.top_violated_rows)) << " | "
       << MarkdownCell(RowTallyText(s.top_conflict_rows)) << " |\n";
  }
  return md.str();
}

// Sweep plots of one scenario file: m/m_max for every run, distance, hand paths (x, y, z and the
// orientation error against time). Legends name each run by what sets it apart (RunLabel); a
// sweep of more than kMaxLegend runs has none (its table lists the runs).
std::vector<std::string> WriteSweepPlots(const std::vector<const RunOutcome*>& runs,
                                         const fs::path& dir) {
  constexpr std::size_t kMaxLegend = 12;
  std::vector<std::string> stems;
  if (runs.empty()) return stems;
  const std::string name = runs.front()->scenario.name;
  const bool legend = runs.size() <= kMaxLegend;
  render::PlotSpec m;
  m.title = "Normalised manipulability — " + name;
  m.x_label = "t / s";
  m.y_label = "m / m_max";
  render::PlotSpec d;
  d.title = "Minimum distance to the obstacles — " + name;
  d.x_label = "t / s";
  d.y_label = "distance / m";
  render::PlotGrid p;
  p.title = "Hand path: reference and computed, and the orientation error — " + name;
  p.rows = 2;
  p.cols = 2;
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 4; ++a) {
    render::PlotSpec panel;
    panel.x_label = "t / s";
    panel.y_label = a < 3 ? std::string("hand ") + axes[a] + " / m" : "orientation error / °";
    panel.legend = a == 0 && legend ? render::LegendPosition::kBest : render::LegendPosition::kNone;
    p.panels.push_back(panel);
  }
  bool obstacles = false;
  int i = 0;
  for (const RunOutcome* o : runs) {
    const RunSeries& series = *o->series;
    const std::string label = legend ? RunLabel(*o, runs) : std::string();
    const render::PlotColor colour = render::DefaultPlotColor(i++);
    m.series.push_back({label, series.t, series.m_normalised, colour});
    if (o->summary.num_obstacles > 0) {
      obstacles = true;
      d.series.push_back({label, series.t, series.min_distance, colour});
    }
    for (int a = 0; a < 4; ++a) {
      std::vector<double> y;
      if (a < 3) {
        for (const Eigen::Vector3d& v : series.p_hand) y.push_back(v[a]);
      } else {
        for (double e : series.orientation_error) y.push_back(e * 180.0 / M_PI);
      }
      p.panels[a].series.push_back({label, series.t, y, colour});
    }
  }
  for (int a = 0; a < 3; ++a) {
    std::vector<double> y;
    for (const Eigen::Vector3d& v : runs.front()->series->p_ref) y.push_back(v[a]);
    p.panels[a].series.push_back({"reference", runs.front()->series->t, y,
                                  render::PlotColor(0, 0, 0), render::PlotStyle::kDashed, 2.0});
  }
  if (!legend) m.legend = d.legend = render::LegendPosition::kNone;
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
  render::WritePlotGrid(p, dir / "sweep_path.png", dir / "sweep_path.svg", 1400, 900);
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

constexpr const char* kPhaseIntro =
    "Wall time of each phase of the control tick (engine::TickTiming), in µs: median / p99 / "
    "max over the run's ticks. world: measurement, kinematics, world update and obstacle motion; "
    "distances: proximity pairs and constraint rows; controller: the reference and the QP "
    "controller (solve: its QP solves); record: the tick's records; plant: the plant's "
    "integration over the tick; check: the between-tick safety check. Runs share the machine's "
    "cores, so these are the suite's conditions, not a benchmark (see README, Benchmarks).";

// The wall time of each phase of the tick per run (engine::kTickPhases; µs, "median / p99 /
// max"), and the largest p99/median of the phases that take ≥ 1 µs at the median (a phase
// of a few hundred nanoseconds has a p99 dominated by the clock and the scheduler). Failed
// runs are left out: their timings cover an incomplete run.
std::string PhaseTable(const std::vector<RunOutcome>& all, bool markdown) {
  std::ostringstream t;
  const char* open = markdown ? "| " : "<tr><td>";
  const char* sep = markdown ? " | " : "</td><td>";
  const char* close = markdown ? " |\n" : "</td></tr>\n";
  if (markdown) {
    t << "| scenario | run";
    for (const engine::TickPhase& p : engine::kTickPhases) t << " | " << p.name;
    t << " | worst p99/median |\n|---|---";
    for (std::size_t p = 0; p < engine::kTickPhases.size(); ++p) t << "|---";
    t << "|---|\n";
  } else {
    t << "<table><tr><th>scenario</th><th>run</th>";
    for (const engine::TickPhase& p : engine::kTickPhases) t << "<th>" << p.name << "</th>";
    t << "<th>worst p99/median</th></tr>\n";
  }
  for (const RunOutcome& o : all) {
    if (!o.ok) continue;
    t << open << (markdown ? o.scenario.name : Html(o.scenario.name)) << sep
      << (markdown ? o.scenario.run : Html(o.scenario.run));
    double worst = 0.0;
    std::string worst_phase = "—";
    for (std::size_t p = 0; p < engine::kTickPhases.size(); ++p) {
      const engine::TimeStats& st = o.phases[p];
      t << sep << Format("%.1f", st.median * 1e6) << " / " << Format("%.1f", st.p99 * 1e6) << " / "
        << Format("%.0f", st.max * 1e6);
      if (st.median >= 1e-6 && st.p99 / st.median > worst) {
        worst = st.p99 / st.median;
        worst_phase = engine::kTickPhases[p].name;
      }
    }
    t << sep << (worst > 0.0 ? Format("%.2f", worst) + " (" + worst_phase + ")" : "—") << close;
  }
  if (!markdown) t << "</table>\n";
  return t.str();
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

// The sensitivity sweeps of the relaxation (their files' report.pareto): the figure of merit
// against the largest position and orientation deviation, one marker per run, the Pareto front
// of each α as a line, the strict run(s) and the chosen defaults (paper_s*_relaxed, reflex
// preset) as their own markers, and the paper's reported values as horizontal lines (the paper
// gives no deviation). Scenario 1: the peak of m; scenario 2: m at the time of the strict α = 0
// run's minimum (near the singularity), as in claims C6 and C7.
std::vector<std::string> WriteParetoPlot(const std::vector<RunOutcome>& all,
                                         const std::vector<const RunOutcome*>& runs,
                                         const ParetoSpec& spec, const fs::path& dir) {
  if (runs.empty()) return {};
  const std::string name = runs.front()->scenario.name;
  const bool s1 = !spec.singularity;
  // "SCENARIO/RUN" with {alpha} replaced.
  auto find = [&](std::string ref, const std::string& alpha) -> const RunOutcome* {
    for (std::size_t at = ref.find("{alpha}"); at != std::string::npos; at = ref.find("{alpha}"))
      ref.replace(at, 7, alpha);
    const std::size_t slash = ref.find('/');
    if (slash == std::string::npos) return nullptr;
    return FindRun(all, ref.substr(0, slash), ref.substr(slash + 1));
  };
  double t_sing = 0.0;
  if (!s1) {
    const RunOutcome* zero = find(spec.singularity_of, "");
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
      const RunOutcome* strict = find(spec.strict, a);
      const RunOutcome* chosen = find(spec.chosen, a);
      if (strict != nullptr) {
        p.series.push_back({"α = " + a + ", strict",
                            {deviation(*strict)},
                            {merit(*strict)},
                            render::PlotColor(0, 0, 0),
                            render::PlotStyle::kMarkers,
                            2.5});
      }
      if (chosen != nullptr) {
        p.series.push_back({"α = " + a + ", " + spec.chosen_label,
                            {deviation(*chosen)},
                            {merit(*chosen)},
                            render::PlotColor(0.85, 0.1, 0.1),
                            render::PlotStyle::kMarkers,
                            2.5});
      }
    }
    for (const auto& [value, label] : spec.paper_lines) {
      p.lines.push_back(
          {value, label, false, render::PlotStyle::kDashed, render::PlotColor(0.4, 0.4, 0.4)});
    }
    grid.panels.push_back(std::move(p));
  }
  render::WritePlotGrid(grid, dir / "relaxation_pareto.png", dir / "relaxation_pareto.svg");
  return {"relaxation_pareto"};
}

namespace {

// The run a description's placeholder names ("RUN" of the scenario `name`, or "SCENARIO/RUN"),
// or for a path-level key the scenario's first usable run.
const RunOutcome* PlaceholderRun(const std::vector<RunOutcome>& all, const std::string& name,
                                 const Placeholder& p) {
  std::string scenario = name, run = p.run;
  if (const std::size_t slash = run.find('/'); slash != std::string::npos) {
    scenario = run.substr(0, slash);
    run = run.substr(slash + 1);
  }
  for (const RunOutcome& o : all) {
    if (o.ok && o.series && o.scenario.name == scenario && (run.empty() || o.scenario.run == run)) {
      return &o;
    }
  }
  return nullptr;
}

std::optional<double> PlaceholderValue(const RunOutcome& o, const std::string& key,
                                       std::string* why) {
  const engine::RunSummary& s = o.summary;
  const RunSeries& series = *o.series;
  if (key == "task_time") {
    const auto& w = o.scenario.path.waypoints;
    return w.empty() ? o.scenario.duration : w.back().time;
  }
  if (key == "reach_cm") {
    double reach = 0.0;
    for (const Eigen::Vector3d& p : series.p_ref)
      reach = std::max(reach, (p - series.p_ref[0]).norm());
    return 100.0 * reach;
  }
  if (key == "start_m") return series.m_normalised.empty() ? 0.0 : series.m_normalised.front();
  if (key == "max_m") return s.max_m_normalised;
  if (key == "min_m") return s.min_m_normalised;
  if (key == "final_m") return s.final_m_normalised;
  if (key == "t_min_m") return s.time_of_min_m;
  if (key == "deviation_cm") return 100.0 * std::max(s.max_path_deviation, s.max_position_error);
  if (key == "orientation_deg") return s.max_orientation_error * 180.0 / M_PI;
  if (key == "final_error_mm") return 1e3 * s.final_position_error;
  if (key == "fallback_ticks") return s.fallback_ticks;
  if (key == "infeasible_ticks") return s.infeasible_ticks;
  if (key == "min_distance_cm") {
    if (s.num_obstacles == 0) *why = "the run has no obstacle";
    if (s.num_obstacles == 0) return std::nullopt;
    return 100.0 * s.min_distance;
  }
  if (key == "start_distance_cm") {
    if (s.num_obstacles == 0 || series.min_distance.empty()) *why = "the run has no obstacle";
    if (s.num_obstacles == 0 || series.min_distance.empty()) return std::nullopt;
    return 100.0 * series.min_distance.front();
  }
  if (key == "min_self_distance_cm") return 100.0 * s.min_self_distance;
  if (key == "self_penetration_cm") return -100.0 * s.min_self_distance;
  *why = "no such key";
  return std::nullopt;
}

// The robots the runs of one part of the report ran on, from their scenarios: each distinct
// chain as "<code>baxter.urdf</code> (base → left_hand)", in run order; "" if none.
std::string RobotsOf(const std::vector<RunOutcome>& all, bool paper) {
  std::vector<std::string> seen;
  std::string text;
  for (const RunOutcome& o : all) {
    if (IsPaperScenario(o.scenario) != paper) continue;
    const std::string file = std::filesystem::path(o.scenario.urdf).filename().string();
    const std::string chain =
        (o.scenario.base_link.empty() ? std::string("its root") : o.scenario.base_link) + " → " +
        o.scenario.tip_link;
    const std::string item = "<code>" + Html(file) + "</code> (" + Html(chain) + ")";
    if (std::find(seen.begin(), seen.end(), item) != seen.end()) continue;
    seen.push_back(item);
    text += (text.empty() ? "" : ", ") + item;
  }
  return text;
}

}  // namespace

std::string ScenarioDescription(const std::vector<RunOutcome>& all, const engine::Scenario& s,
                                std::vector<std::string>* unresolved) {
  return scenarios::ExpandDescription(
      s.description,
      [&](const Placeholder& p, std::string* why) -> std::optional<double> {
        const RunOutcome* o = PlaceholderRun(all, s.name, p);
        if (o == nullptr) {
          *why = p.run.empty() ? "no run of " + s.name + " completed"
                               : "no completed run '" + p.run + "'";
          return std::nullopt;
        }
        return PlaceholderValue(*o, p.key, why);
      },
      unresolved);
}

void WriteSuiteReport(const std::vector<RunOutcome>& all, const fs::path& out, double elapsed_s,
                      bool images, bool plots, int merged_from) {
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
  std::string notes_md, notes_html;  // what a run skipped and why (e.g. no ffmpeg for its video)
  for (const RunOutcome& o : all) {
    for (const std::string& note : o.notes) {
      notes_md += "- note: " + o.scenario.name + " / " + o.scenario.run + ": " + note + "\n";
      notes_html += "<li>note: " + Html(o.scenario.name + " / " + o.scenario.run) + ": " +
                    Html(note) + "</li>";
    }
  }
  const std::string counts = std::to_string(all.size()) + (all.size() == 1 ? " run (" : " runs (") +
                             std::to_string(static_cast<int>(all.size()) - failed - stopped) +
                             " completed, " + std::to_string(stopped) + " stopped safely, " +
                             std::to_string(failed) + " failed), " + Format("%.1f", simulated) +
                             " s simulated";

  double run_wall = 0.0;  // the runs' own simulation wall times
  for (const RunOutcome& o : all) run_wall += o.wall_s;
  const std::string wall = merged_from > 0
                               ? ", merged by `reflex report` from " + std::to_string(merged_from) +
                                     " folder" + (merged_from == 1 ? "" : "s") + " in " +
                                     Format("%.1f", elapsed_s) + " s (the runs' simulations took " +
                                     Format("%.1f", run_wall) + " s of wall time)"
                               : " in " + Format("%.1f", elapsed_s) + " s of wall time";

  // Group the runs by scenario (file order); the paper's scenarios first, then Reflex's own.
  std::vector<std::string> paper_names, own_names;
  std::map<std::string, std::vector<const RunOutcome*>> groups, listed;
  for (const RunOutcome& o : all) {
    if (!listed.count(o.scenario.name)) {
      (IsPaperScenario(o.scenario) ? paper_names : own_names).push_back(o.scenario.name);
    }
    listed[o.scenario.name].push_back(&o);
    if (o.ok) groups[o.scenario.name].push_back(&o);
  }
  std::map<std::string, std::vector<std::string>> sweep_plots;
  if (plots) {
    for (const auto* names : {&paper_names, &own_names}) {
      for (const std::string& name : *names) {
        if (groups[name].empty()) continue;
        sweep_plots[name] = WriteSweepPlots(groups[name], out / name);
        if (const std::optional<ParetoSpec> pareto =
                ReadParetoSpec(groups[name].front()->scenario.source)) {
          for (const std::string& stem : WriteParetoPlot(all, groups[name], *pareto, out / name)) {
            sweep_plots[name].push_back(stem);
          }
        }
      }
    }
  }
  const std::vector<FigureSpec> figure_specs = ReadFigureSpecs(all);
  // The figures are those of the files run (their report: figures: entries).
  static constexpr const char* kNoFigures =
      "No figure of the paper: none of the scenario files run lists one under report: figures: "
      "(the paper's are in scenarios/paper_*.yaml).";
  const std::vector<PaperFigure> figures = WritePaperFigures(all, figure_specs, out, plots, images);
  auto figure_links = [&](const std::string& id, bool markdown) {
    std::string links;
    for (const PaperFigure& f : figures) {  // in the paper's order
      if (std::find(f.claims.begin(), f.claims.end(), id) != f.claims.end()) {
        const std::string text = "Fig. " + std::to_string(f.number);
        if (markdown) {
          links += (links.empty() ? "" : ", ") +
                   (f.files.empty() ? text : "[" + text + "](" + f.files.front() + ")");
        } else {
          links += (links.empty() ? "" : ", ") + std::string("<a href=\"#") + f.anchor + "\">" +
                   text + "</a>";
        }
      }
    }
    return links.empty() ? std::string("—") : links;
  };
  std::vector<std::string> unresolved;  // description placeholders the runs could not fill

  // summary.md
  std::ostringstream md;
  md << "# Reflex suite summary\n\n"
     << counts << wall << ".\n\n"
     << failures_md << notes_md << (failures_md.empty() && notes_md.empty() ? "" : "\n")
     << "## The paper's claims\n\n"
     << "Each claim is a test on the runs (scenarios/claims.h), evaluated once per controller "
        "preset.\n\n"
     << ClaimsTableMarkdown(claims) << "\n### Verdicts\n\n"
     << VerdictTableMarkdown(claims) << "\n### The paper's figures, reproduced\n\n"
     << "| claim | figures |\n|---|---|\n";
  for (const Claim& c : claims) md << "| " << c.id << " | " << figure_links(c.id, true) << " |\n";
  md << "\n";
  if (figures.empty()) md << kNoFigures << "\n";
  for (const PaperFigure& f : figures) {
    md << "- **Fig. " << f.number << "** " << f.title << ": " << f.reading;
    for (const std::string& file : f.files) md << " [" << file << "](" << file << ")";
    md << "\n";
  }
  md << "\n### Scenario 1: peak of m and infeasible strict ticks against α\n\n"
     << AlphaSweepMarkdown(all, AlphaSweepScenario(figure_specs)) << "\n## All runs\n\n"
     << RunsTable(all) << "\n## Tick phases\n\n"
     << kPhaseIntro << "\n\n"
     << PhaseTable(all, true) << "\n## QP rows\n\n"
     << QpRowsMarkdown(all);

  const std::string paper_robots = RobotsOf(all, true), own_robots = RobotsOf(all, false);
  // report.html: the paper's reproduction first (claims, figures, its scenarios), then Reflex's
  // own scenarios; a table of contents links every part.
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<title>Reflex suite report</title><style>"
    << "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}"
    << "table{border-collapse:collapse;font-size:13px;margin:1em 0}"
    << "td,th{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}"
    << "th{background:#eef}img,video{max-width:100%;border:1px solid #ddd;margin:4px 0}"
    << ".thumbs img{width:32%;vertical-align:top}.holds{color:#070}.not{color:#b00}"
    << "figure{margin:1em 0 2em 0}figcaption{font-size:14px;max-width:1100px}"
    << "nav ol{margin:.2em 0}details{margin:.5em 0}</style></head><body>\n"
    << "<h1>Reflex suite report</h1>\n<p>" << counts << wall
    << ". Method: Dufour and Suleiman, <i>On Integrating Manipulability Index into Inverse "
       "Kinematics Solver</i>, reproduced on "
    << (paper_robots.empty() ? std::string("no robot (none of its scenarios ran)") : paper_robots)
    << (own_robots.empty() ? std::string() : "; Reflex's own scenarios run on " + own_robots)
    << ". Summary as Markdown: <a href=\"summary.md\">summary.md</a>.</p>\n"
    << (failures_html.empty() ? "" : "<ul class=\"not\">" + failures_html + "</ul>\n")
    << (notes_html.empty() ? "" : "<ul class=\"not\">" + notes_html + "</ul>\n");
  // Contents.
  h << "<nav><h2>Contents</h2><ol>\n<li><a href=\"#paper\">The paper's reproduction</a><ol>"
    << "<li><a href=\"#claims\">The claims, tested</a></li>"
    << "<li><a href=\"#figures\">The paper's figures 3–13</a><ol>";
  for (const PaperFigure& f : figures) {
    h << "<li><a href=\"#" << f.anchor << "\">Fig. " << f.number << "</a>: " << Html(f.title)
      << "</li>";
  }
  h << "</ol></li><li><a href=\"#paper-scenarios\">The paper's scenarios and sweeps</a><ol>";
  for (const std::string& name : paper_names) {
    h << "<li><a href=\"#" << Html(name) << "\">" << Html(name) << "</a></li>";
  }
  h << "</ol></li></ol></li>\n<li><a href=\"#reflex\">Reflex's own scenarios</a><ol>";
  for (const std::string& name : own_names) {
    h << "<li><a href=\"#" << Html(name) << "\">" << Html(name) << "</a></li>";
  }
  h << "</ol></li>\n<li><a href=\"#phases\">Tick phases</a></li></ol></nav>\n";

  // The claims.
  h << "<h2 id=\"paper\">The paper's reproduction</h2>\n<h3 id=\"claims\">The claims, tested</h3>"
    << "<p>Each claim is a test on the runs, evaluated once per controller preset "
       "(<code>paper</code>: only the paper's equations; <code>reflex</code>: Reflex's "
       "defaults). The figures column links each claim to its figures below.</p>\n"
    << "<table><tr><th></th><th>claim</th><th>paper</th><th>figures</th>"
       "<th>Reflex, <code>paper</code> preset</th><th>verdict</th><th>Reflex, <code>reflex</code> "
       "preset</th><th>verdict</th></tr>\n";
  for (const Claim& c : claims) {
    h << "<tr id=\"" << c.id << "\"><td>" << c.id << "</td><td>" << Html(c.statement) << "</td><td>"
      << Html(c.paper) << "</td><td>" << figure_links(c.id, false) << "</td>";
    for (const ClaimCheck* k : {&c.paper_preset, &c.reflex_preset}) {
      h << "<td>" << Html(k->reflex)
        << (k->cause.empty() ? "" : "<br><b>Cause:</b> " + Html(k->cause)) << "</td><td class=\""
        << (k->verdict == "holds" ? "holds" : "not") << "\"><b>" << k->verdict << "</b></td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";

  // The figures.
  h << "<h3 id=\"figures\">The paper's figures 3–13</h3>\n<p>Each figure is drawn from the "
       "<code>paper</code> preset's runs; the paper's reported values are overlaid in purple "
       "(\"paper: …\"). The <code>reflex</code> preset's runs are in each scenario's own plots."
       "</p>\n";
  if (figures.empty()) h << "<p>" << Html(kNoFigures) << "</p>\n";
  for (const PaperFigure& f : figures) {
    h << "<figure id=\"" << f.anchor << "\"><h4>Fig. " << f.number << ": " << Html(f.title)
      << "</h4>\n";
    for (const std::string& file : f.files) {
      const bool png = file.size() > 4 && file.compare(file.size() - 4, 4, ".png") == 0;
      const std::string vector = png ? file.substr(0, file.size() - 4) + ".svg" : file;
      h << "<a href=\"" << Html(fs::exists(out / vector) ? vector : file) << "\"><img src=\""
        << Html(file) << "\" alt=\"Fig. " << f.number << "\"></a>\n";
    }
    h << "<figcaption><b>Paper:</b> " << Html(f.paper) << "<br><b>Reflex:</b> " << Html(f.reading)
      << "<br>Claims: ";
    for (std::size_t k = 0; k < f.claims.size(); ++k) {
      const bool evaluated = std::any_of(claims.begin(), claims.end(),
                                         [&](const Claim& c) { return c.id == f.claims[k]; });
      h << (k ? ", " : "");
      if (evaluated) {
        h << "<a href=\"#" << f.claims[k] << "\">" << f.claims[k] << "</a>";
      } else {  // its scenario file was not run: no row in the claims table
        h << f.claims[k] << " (not evaluated)";
      }
    }
    h << ". Runs: ";
    for (std::size_t k = 0; k < f.scenarios.size(); ++k) {
      h << (k ? ", " : "");
      if (listed.count(f.scenarios[k])) {
        h << "<a href=\"#" << Html(f.scenarios[k]) << "\">" << Html(f.scenarios[k]) << "</a>";
      } else {
        h << Html(f.scenarios[k]) << " (not run)";
      }
    }
    h << ".</figcaption></figure>\n";
  }

  // The scenarios: a section each.
  auto section = [&](const std::string& name) {
    const auto& runs = groups[name];
    const engine::Scenario& first = listed[name].front()->scenario;
    h << "<h3 id=\"" << Html(name) << "\">" << Html(name) << "</h3>\n<p><b>" << Html(first.title)
      << "</b></p><p>" << Html(ScenarioDescription(all, first, &unresolved)) << "</p>\n";
    h << "<table><tr><th>run</th><th>outcome</th><th>plant</th><th>α</th><th>ε</th><th>relaxed</th>"
         "<th>max m/m_max</th><th>t(0.8) s</th><th>min d m</th><th>goal</th><th>fallbacks</th>"
         "<th>joint at limit / beyond</th><th>max q̈ rad/s²</th><th>max jerk rad/s³</th>"
         "<th>files</th></tr>\n";
    for (const RunOutcome* o : listed[name]) {
      const engine::RunSummary& s = o->summary;
      if (!o->ok) {  // no figures: a failed run claims nothing
        h << "<tr><td>" << Html(o->scenario.run) << "</td><td class=\"not\" colspan=\"14\">"
          << Html(OutcomeText(*o, false)) << "</td></tr>\n";
        continue;
      }
      const std::string base = Html(name + "/" + s.run) + "/";
      h << "<tr><td>" << Html(s.run) << "</td><td"
        << (o->outcome == Outcome::kCompleted ? "" : " class=\"not\"") << ">"
        << Html(OutcomeText(*o, false)) << "</td><td>" << s.plant << "</td><td>"
        << Format("%g", s.alpha) << "</td><td>" << Format("%g", s.epsilon) << "</td><td>"
        << (s.relaxed ? "yes" : "no") << "</td><td>" << Format("%.3f", s.max_m_normalised)
        << "</td><td>" << Cell(s.time_to_0_8, "%.2f") << "</td><td>"
        << (s.num_obstacles > 0 ? Format("%.4f", s.min_distance) : "—") << "</td><td>"
        << (s.goal_reached ? "yes" : "no") << "</td><td>" << s.fallback_ticks << "</td><td>"
        << s.joint_zone_entries << " / " << s.joint_limit_breaches << "</td><td>"
        << Format("%.1f", s.max_joint_acceleration) << "</td><td>"
        << Format("%.0f", s.max_joint_jerk) << "</td><td><a href=\"" << base
        << "summary.json\">summary</a> · <a href=\"" << base
        << "timeseries.csv\">timeseries</a> · <a href=\"" << base
        << "joint_events.csv\">joint events</a>"
        << (s.num_obstacles > 0 ? " · <a href=\"" + base + "obstacles.csv\">obstacles</a>" : "")
        << "</td></tr>\n";
    }
    h << "</table>\n";
    {
      std::ostringstream rows;
      for (const RunOutcome* o : listed[name]) {
        const engine::RunSummary& s = o->summary;
        if (!o->ok || !HasRowTallies(s)) continue;
        rows << "<tr><td>" << Html(s.run) << "</td><td>" << Html(RowTallyText(s.top_binding_rows))
             << "</td><td>" << Html(RowTallyText(s.top_violated_rows)) << "</td><td>"
             << Html(RowTallyText(s.top_conflict_rows)) << "</td></tr>\n";
      }
      if (!rows.str().empty()) {
        h << "<details><summary>QP rows: binding, violated, infeasible</summary><p>"
          << Html(kQpRowsIntro) << "</p><table><tr><th>run</th><th>binding</th><th>violated</th>"
          << "<th>infeasible</th></tr>\n"
          << rows.str() << "</table></details>\n";
      }
    }
    for (const std::string& stem : sweep_plots[name]) {
      h << "<a href=\"" << Html(name + "/" + stem) << ".svg\"><img src=\""
        << Html(name + "/" + stem) << ".png\" alt=\"" << stem << "\"></a>\n";
    }
    for (const RunOutcome* o : runs) {  // the videos in view, not folded away
      if (o->video.empty()) continue;
      const std::string file = Html(name + "/" + o->scenario.run + "/" + o->video);
      h << "<figure><video controls preload=\"metadata\" width=\"" << o->scenario.output.width
        << "\" src=\"" << file << "\"></video><figcaption>" << Html(o->scenario.run) << " ("
        << Html(RunInWords(o->scenario)) << "): <a href=\"" << file << "\">" << Html(o->video)
        << "</a></figcaption></figure>\n";
    }
    for (const RunOutcome* o : runs) {
      const std::string base = name + "/" + o->scenario.run + "/";
      h << "<details><summary>" << Html(o->scenario.run) << " (" << Html(RunLabel(*o, runs))
        << "): plots and key frames</summary>";
      h << "<div class=\"thumbs\">";
      for (const std::string& stem : o->plots) {
        h << "<a href=\"" << Html(base + stem) << ".svg\"><img src=\"" << Html(base + stem)
          << ".png\" alt=\"" << stem << "\"></a>";
      }
      for (const Frame& f : o->frames) {
        h << "<a href=\"" << Html(base + f.name) << ".png\"><img src=\"" << Html(base + f.name)
          << ".png\" alt=\"" << Html(f.what) << "\" title=\"" << Html(f.what) << "\"></a>";
      }
      h << "</div>";
      for (const std::string& note : o->notes) h << "<p class=\"not\">" << Html(note) << "</p>";
      h << "</details>\n";
    }
  };
  h << "<h3 id=\"paper-scenarios\">The paper's scenarios and sweeps</h3>\n";
  for (const std::string& name : paper_names) section(name);
  h << "<h2 id=\"reflex\">Reflex's own scenarios</h2>\n";
  for (const std::string& name : own_names) section(name);
  h << "<h2 id=\"phases\">Tick phases</h2>\n<p>" << Html(kPhaseIntro) << "</p>\n"
    << PhaseTable(all, false);
  if (!unresolved.empty()) {
    h << "<p class=\"not\">Description figures that could not be measured: ";
    for (const std::string& u : unresolved) h << Html(u) << "; ";
    h << "</p>\n";
  }
  h << "</body></html>\n";
  // The two summaries last (each atomically), so that a failure before leaves the old ones.
  world::WriteFileAtomically(out / "summary.md", md.str());
  world::WriteFileAtomically(out / "report.html", h.str());
}

bool IsPaperScenario(const engine::Scenario& s) { return ReportPart(s.source) == "paper"; }

}  // namespace reflex::scenarios
