#include "scenarios/suite_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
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

// m / m_max of a run at time t (nearest tick).
double MAt(const RunOutcome& o, double t) {
  const std::vector<double>& m = o.series->m_normalised;
  const double dt = o.scenario.controller.dt;
  const auto k = static_cast<std::size_t>(
      std::clamp<long>(std::lround(t / dt), 0L, static_cast<long>(m.size()) - 1));
  return m[k];
}

std::string Verdict(bool holds) { return holds ? "holds" : "does not hold"; }

Claim NotRun(const std::string& statement, const std::string& paper) {
  return {statement, paper, "—", "not run"};
}

}  // namespace

std::vector<Claim> EvaluateClaims(const std::vector<RunOutcome>& all) {
  std::vector<Claim> claims;
  auto strict_first = [](const engine::RunSummary& s) { return s.epsilon == 0.0 && !s.relaxed; };

  {  // Scenario 1, first order: an optimal α exists.
    const std::string statement =
        "Scenario 1, first order: an optimal α exists; beyond it the peak of m falls";
    const std::string paper = "peak 0.91 at α = 5000; lower at α = 25000 (Fig. 3)";
    const auto runs = Select(all, "paper_s1_alpha", strict_first);
    const RunOutcome* zero = nullptr;
    const RunOutcome* largest = nullptr;
    for (const RunOutcome* o : runs) {
      if (o->summary.alpha == 0.0) zero = o;
      if (largest == nullptr || o->summary.alpha > largest->summary.alpha) largest = o;
    }
    const RunOutcome* best = Best(runs);
    std::vector<const RunOutcome*> by_alpha = runs;
    std::sort(by_alpha.begin(), by_alpha.end(), [](const RunOutcome* a, const RunOutcome* b) {
      return a->summary.alpha < b->summary.alpha;
    });
    std::string peaks;
    for (const RunOutcome* o : by_alpha) {
      peaks += (peaks.empty() ? "peak of m/m_max: " : ", ") +
               Format("α = %.0f ", o->summary.alpha) + Format("%.3f", o->summary.max_m_normalised);
    }
    if (zero == nullptr || best == nullptr) {
      claims.push_back(NotRun(statement, paper));
    } else {
      const bool holds = best != largest &&
                         best->summary.max_m_normalised > zero->summary.max_m_normalised + 0.01 &&
                         largest->summary.max_m_normalised < best->summary.max_m_normalised;
      claims.push_back({statement, paper, peaks, Verdict(holds)});
    }
  }

  {  // Second order adds nothing.
    const std::string statement =
        "Scenario 1: the second order (ε = 1) adds nothing over the best first order, and costs "
        "more";
    const std::string paper = "no improvement; the Hessian needs 4n² Jacobians (Fig. 4)";
    auto first = Select(all, "paper_s1_alpha", strict_first);
    auto order = Select(all, "paper_s1_order");
    std::vector<const RunOutcome*> firsts = first, seconds;
    for (const RunOutcome* o : order) {
      (o->summary.epsilon == 0.0 ? firsts : seconds).push_back(o);
    }
    const RunOutcome* b1 = Best(firsts);
    const RunOutcome* b2 = Best(seconds);
    if (b1 == nullptr || b2 == nullptr) {
      claims.push_back(NotRun(statement, paper));
    } else {
      const bool holds = b2->summary.max_m_normalised <= b1->summary.max_m_normalised + 0.01;
      claims.push_back({statement, paper,
                        "best second order " + Format("%.3f", b2->summary.max_m_normalised) +
                            " (α = " + Format("%.0f", b2->summary.alpha) +
                            ") vs best first order " +
                            Format("%.3f", b1->summary.max_m_normalised) +
                            " (α = " + Format("%.0f", b1->summary.alpha) + "); median solve " +
                            Format("%.1f", b2->solve.median * 1e6) + " µs vs " +
                            Format("%.1f", b1->solve.median * 1e6) + " µs",
                        Verdict(holds)});
    }
  }

  {  // Obstacle: never below d_s, still reaches the goal; without the constraint it would.
    const std::string statement =
        "Scenario 1 with a sphere near the elbow: with the distance constraint the arm never "
        "comes within d_s and still reaches the goal; without it, it does come within d_s";
    const std::string paper = "never crosses d_s, goal reached (Fig. 5, 7)";
    const auto with = Select(all, "paper_s1_obstacle",
                             [](const engine::RunSummary& s) { return s.obstacle_avoidance; });
    const auto without = Select(all, "paper_s1_obstacle",
                                [](const engine::RunSummary& s) { return !s.obstacle_avoidance; });
    if (with.empty() || without.empty()) {
      claims.push_back(NotRun(statement, paper));
    } else {
      double min_with = 1e9, min_without = 1e9;
      bool goals = true;
      for (const RunOutcome* o : with) {
        min_with = std::min(min_with, o->summary.min_distance);
        goals = goals && o->summary.goal_reached;
      }
      for (const RunOutcome* o : without) {
        min_without = std::min(min_without, o->summary.min_distance);
      }
      const double d_s = with.front()->summary.security_distance;
      claims.push_back({statement, paper,
                        "min distance " + Format("%.4f", min_with) + " m with, " +
                            Format("%.4f", min_without) +
                            " m without (d_s = " + Format("%.3f", d_s) + " m); goal " +
                            (goals ? "reached" : "not reached"),
                        Verdict(min_with >= d_s && goals && min_without < d_s)});
    }
  }

  {  // Manipulability and avoidance compete.
    const std::string statement =
        "Maximising m and avoiding the obstacle compete: with the constraint the peak of m is "
        "no higher than without it";
    const std::string paper = "near the obstacle m falls back to the non-optimised value (Fig. 6)";
    const auto with = Select(all, "paper_s1_obstacle", [](const engine::RunSummary& s) {
      return s.obstacle_avoidance && s.alpha > 0;
    });
    const auto without = Select(all, "paper_s1_obstacle", [](const engine::RunSummary& s) {
      return !s.obstacle_avoidance && s.alpha > 0;
    });
    if (with.empty() || without.empty()) {
      claims.push_back(NotRun(statement, paper));
    } else {
      const double a = Best(with)->summary.max_m_normalised;
      const double b = Best(without)->summary.max_m_normalised;
      claims.push_back({statement, paper,
                        "peak " + Format("%.3f", a) + " with, " + Format("%.3f", b) + " without",
                        Verdict(a <= b + 0.005)});
    }
  }

  {  // Relaxation in scenario 1.
    const std::string statement =
        "Scenario 1 relaxed: the peak of m rises by about 0.05 and m reaches 0.8 in about half "
        "the time";
    const std::string paper = "+0.05 (to 0.96); 0.8 in 0.87 s instead of 1.72 s (Fig. 9)";
    const auto relaxed =
        Select(all, "paper_s1_relaxed", [](const engine::RunSummary& s) { return s.relaxed; });
    const auto strict =
        Select(all, "paper_s1_relaxed", [](const engine::RunSummary& s) { return !s.relaxed; });
    const RunOutcome* r = Best(relaxed);
    const RunOutcome* s = Best(strict);
    if (r == nullptr || s == nullptr) {
      claims.push_back(NotRun(statement, paper));
    } else {
      const double gain = r->summary.max_m_normalised - s->summary.max_m_normalised;
      const auto& tr = r->summary.time_to_0_8;
      const auto& ts = s->summary.time_to_0_8;
      std::string times = "0.8 reached in " + (tr ? Format("%.2f s", *tr) : "never") +
                          " instead of " + (ts ? Format("%.2f s", *ts) : "never");
      const bool faster = tr && (!ts || *tr <= 0.75 * *ts);
      claims.push_back({statement, paper,
                        Format("%+.3f", gain) + " (to " +
                            Format("%.3f", r->summary.max_m_normalised) + "); " + times +
                            (r->summary.goal_reached ? "; goal reached" : "; goal NOT reached"),
                        Verdict(gain >= 0.02 && faster && r->summary.goal_reached)});
    }
  }

  // Scenario 2: the m of a strict run at the moment the α = 0 run is nearest the singularity.
  const auto s2 = Select(all, "paper_s2_alpha", strict_first);
  const RunOutcome* s2_zero = nullptr;
  for (const RunOutcome* o : s2) {
    if (o->summary.alpha == 0.0) s2_zero = o;
  }
  {
    const std::string statement =
        "Scenario 2 (towards a singularity): α raises m along the path but hardly near the "
        "singularity";
    const std::string paper = "very slight impact near the singularity (Fig. 8)";
    if (s2_zero == nullptr || s2.size() < 2) {
      claims.push_back(NotRun(statement, paper));
    } else {
      const double t_sing = s2_zero->summary.time_of_min_m;
      double best_mean = 0.0, best_at = 0.0;
      for (const RunOutcome* o : s2) {
        if (o->summary.alpha == 0.0) continue;
        best_mean = std::max(best_mean, o->summary.mean_m_normalised);
        best_at = std::max(best_at, MAt(*o, t_sing));
      }
      const double zero_at = s2_zero->summary.min_m_normalised;
      claims.push_back(
          {statement, paper,
           "at t = " + Format("%.2f s", t_sing) + ": α = 0 " + Format("%.3f", zero_at) +
               ", best α " + Format("%.3f", best_at) + "; mean m " +
               Format("%.3f", s2_zero->summary.mean_m_normalised) + " → " +
               Format("%.3f", best_mean),
           Verdict(best_at - zero_at < 0.15 && best_mean >= s2_zero->summary.mean_m_normalised)});
    }
  }
  {
    const std::string statement =
        "Scenario 2 relaxed: near the singularity m stays high, higher with larger α";
    const std::string paper = "≈ 0.93 at α = 90000, ≈ 0.82 at α = 15000 (Fig. 11)";
    const auto relaxed =
        Select(all, "paper_s2_relaxed", [](const engine::RunSummary& s) { return s.relaxed; });
    const RunOutcome* r15 = nullptr;
    const RunOutcome* r90 = nullptr;
    for (const RunOutcome* o : relaxed) {
      if (o->summary.alpha == 15000.0) r15 = o;
      if (o->summary.alpha == 90000.0) r90 = o;
    }
    if (s2_zero == nullptr || r15 == nullptr || r90 == nullptr) {
      claims.push_back(NotRun(statement, paper));
    } else {
      const double t_sing = s2_zero->summary.time_of_min_m;
      const double m15 = MAt(*r15, t_sing), m90 = MAt(*r90, t_sing);
      const double m0 = s2_zero->summary.min_m_normalised;
      claims.push_back(
          {statement, paper,
           "at t = " + Format("%.2f s", t_sing) + ": " + Format("%.3f", m90) + " (α = 90000), " +
               Format("%.3f", m15) + " (α = 15000), strict α = 0 " + Format("%.3f", m0) +
               ((r15->summary.goal_reached && r90->summary.goal_reached) ? "; goal reached"
                                                                         : "; goal NOT reached"),
           Verdict(m90 >= m15 - 0.02 && m15 >= m0 + 0.2 && r15->summary.goal_reached &&
                   r90->summary.goal_reached)});
    }
  }

  {  // Every obstacle run.
    const std::string statement =
        "Every run with the distance constraint (moving obstacles included) keeps the arm "
        "outside d_s, or reports the fallback that let it in (an obstacle too fast to escape)";
    const std::string paper = "static sphere only: never below d_s";
    int runs = 0, kept = 0, reported = 0, hidden = 0;
    double worst = 1e9;
    for (const RunOutcome& o : all) {
      if (!o.ok || o.summary.num_obstacles == 0 || !o.summary.obstacle_avoidance) continue;
      ++runs;
      worst = std::min(worst, o.summary.distance_margin);
      if (o.summary.violation_samples == 0) {
        ++kept;
      } else if (o.summary.soft_fallbacks > 0 || o.summary.fault_ticks > 0) {
        ++reported;
      } else {
        ++hidden;
      }
    }
    if (runs == 0) {
      claims.push_back(NotRun(statement, paper));
    } else {
      claims.push_back({statement, paper,
                        std::to_string(runs) + " runs: " + std::to_string(kept) +
                            " never below d_s, " + std::to_string(reported) +
                            " below with the fallback reported, " + std::to_string(hidden) +
                            " unreported; smallest margin " + Format("%+.4f m", worst),
                        Verdict(hidden == 0)});
    }
  }
  return claims;
}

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
        "| "
        "tick median µs | × real time "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RunOutcome& o : all) {
    const engine::RunSummary& s = o.summary;
    if (!o.ok) {  // no figures: a failed run claims nothing
      md << "| " << o.scenario.name << " | " << o.scenario.run << " | " << OutcomeText(o, true)
         << " ||||||||||||||||\n";  // the 15 empty cells of the figures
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
       << " | " << Format("%.1f", o.tick.median * 1e6) << " | "
       << Format("%.0f", o.wall_s > 0 ? o.scenario.duration / o.wall_s : 0.0) << " |\n";
  }
  return md.str();
}

std::string ClaimsTable(const std::vector<Claim>& claims) {
  std::ostringstream md;
  md << "| claim | paper | Reflex | verdict |\n|---|---|---|---|\n";
  for (const Claim& c : claims) {
    md << "| " << c.statement << " | " << c.paper << " | " << c.reflex << " | **" << c.verdict
       << "** |\n";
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
     << ClaimsTable(claims) << "\n## All runs\n\n"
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
    }
  }
  std::vector<std::pair<std::string, std::string>> figures;
  if (images) figures = WritePaperFigures(all, out);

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
    << "<h2>The paper's claims</h2>\n<table><tr><th>claim</th><th>paper</th><th>Reflex</th>"
       "<th>verdict</th></tr>\n";
  for (const Claim& c : claims) {
    h << "<tr><td>" << Html(c.statement) << "</td><td>" << Html(c.paper) << "</td><td>"
      << Html(c.reflex) << "</td><td class=\"" << (c.verdict == "holds" ? "holds" : "not")
      << "\"><b>" << c.verdict << "</b></td></tr>\n";
  }
  h << "</table>\n";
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
         "<th>files</th></tr>\n";
    for (const RunOutcome* o : listed[name]) {
      const engine::RunSummary& s = o->summary;
      if (!o->ok) {  // no figures: a failed run claims nothing
        h << "<tr><td>" << Html(o->scenario.run) << "</td><td class=\"not\" colspan=\"11\">"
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
