#include "scenarios/claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "ik/errors.h"
#include "render/plot.h"
#include "scenarios/format.h"
#include "scenarios/report_yaml.h"
#include "scenarios/run_selection.h"

namespace reflex::scenarios {
namespace {

using Predicate = std::function<bool(const engine::RunSummary&)>;
constexpr double kInf = std::numeric_limits<double>::infinity();

const auto F = FormatNumber;

std::string Alpha(double a) { return "α = " + F("%.0f", a); }

// The completed runs of `name` under `preset` that pass `keep`, in file order.
Runs Select(const std::vector<RunOutcome>& all, const std::string& preset, const std::string& name,
            const Predicate& keep = nullptr) {
  Runs out;
  for (const RunOutcome& o : all) {
    if (o.ok && o.series && o.scenario.name == name && o.scenario.preset == preset &&
        (!keep || keep(o.summary))) {
      out.push_back(&o);
    }
  }
  return out;
}

Runs ByAlpha(Runs runs) {
  std::stable_sort(runs.begin(), runs.end(), [](const RunOutcome* a, const RunOutcome* b) {
    return a->summary.alpha < b->summary.alpha;
  });
  return runs;
}

bool StrictFirst(const engine::RunSummary& s) { return s.epsilon == 0.0 && !s.relaxed; }

// m / m_max of a run at time t (nearest tick).
double MAt(const RunOutcome& o, double t) {
  const std::vector<double>& m = o.series->m_normalised;
  const double dt = o.scenario.controller.dt;
  const auto k = static_cast<std::size_t>(
      std::clamp<long>(std::lround(t / dt), 0L, static_cast<long>(m.size()) - 1));
  return m[k];
}

// max_t |m_a(t) − m_b(t)| over the common ticks.
double MaxDifference(const RunOutcome& a, const RunOutcome& b) {
  const std::vector<double>& ma = a.series->m_normalised;
  const std::vector<double>& mb = b.series->m_normalised;
  double d = 0.0;
  for (std::size_t k = 0; k < std::min(ma.size(), mb.size()); ++k) {
    d = std::max(d, std::abs(ma[k] - mb[k]));
  }
  return d;
}

// The first tick at which a joint is within `zone` of one of its limits.
struct LimitEntry {
  bool found = false;
  double t = 0.0;
  std::string joint;
  bool lower = false;
};

std::string JointName(const RunOutcome& o, int joint) {
  const auto& joints = o.series->joints;
  return joint >= 0 && joint < static_cast<int>(joints.size())
             ? joints[static_cast<std::size_t>(joint)]
             : "joint " + std::to_string(joint);
}

// From the series of the joint nearest its limit at each tick.
LimitEntry FirstWithin(const RunOutcome& o, double zone) {
  const RunSeries& s = *o.series;
  for (std::size_t k = 0; k < s.nearest_limit.size(); ++k) {
    const RunSeries::NearestLimit& e = s.nearest_limit[k];
    if (e.margin < zone) return {true, s.t[k], JointName(o, e.joint), e.side < 0};
  }
  return {};
}

// "At its limit": held by the damper within 5 mrad of the security distance ρ_s, where it
// stops the joint (the damper closes the gap to ρ_s at ξ/(ρ_i − ρ_s) ≈ 7.7 /s, so a joint driven
// against its limit gets there within about 0.4 s of entering the zone).
LimitEntry FirstAtLimit(const RunOutcome& o) {
  return FirstWithin(o, o.scenario.controller.joint_damper.security + 0.005);
}
// "In its limit zone": within the damper's influence distance ρ_i, where the bounds bite: the
// run's first JointLimitEvent::kEnteredZone (the summary lists the events in time order).
LimitEntry FirstInZone(const RunOutcome& o) {
  for (const engine::RunSummary::JointEvent& e : o.summary.joint_events) {
    if (e.kind == "entered_zone") return {true, e.t, e.joint, e.side < 0};
  }
  return {};
}

std::string Describe(const LimitEntry& e, const char* what) {
  return e.joint + " " + what + " " + (e.lower ? "lower" : "upper") + " limit from " +
         F("%.2f s", e.t);
}

ClaimCheck NotRun(const std::string& why) { return {"—", "not run", why}; }

ClaimCheck Check(std::string figures, bool holds, std::string cause) {
  return {std::move(figures), holds ? "holds" : "does not hold", holds ? "" : std::move(cause)};
}

std::string Join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

void Append(std::string* list, const std::string& item) {
  if (item.empty()) return;
  *list += (list->empty() ? "" : "; ") + item;
}

// ---------------------------------------------------------------------------------------------
// C1. Thresholds: the optimum must beat α = 0 by more than 0.01 (a visible gain on the paper's
// 0–1 axis) and the largest α must peak lower than the optimum by more than 0.005, five times
// the 1e-3 accuracy of the m_max estimate and far above the run-to-run noise (runs are
// deterministic), so a plateau does not count as a fall.
ClaimCheck C1(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  const std::string& sweep = spec.Scenario("sweep");
  const double min_gain = spec.Threshold("min_gain"), min_fall = spec.Threshold("min_fall");
  const Runs runs = ByAlpha(Select(all, preset, sweep, StrictFirst));
  if (runs.size() < 3 || runs.front()->summary.alpha != 0.0) {
    return NotRun("needs " + sweep + " with α = 0 and at least two α > 0");
  }
  const std::size_t best = static_cast<std::size_t>(
      std::find(runs.begin(), runs.end(), HighestPeak(runs)) - runs.begin());
  const double peak = runs[best]->summary.max_m_normalised;
  const double last = runs.back()->summary.max_m_normalised;
  const bool interior = best != 0 && best + 1 != runs.size();
  const bool rises = peak > runs.front()->summary.max_m_normalised + min_gain;
  const bool falls = last < peak - min_fall;
  const RunOutcome* onset = nullptr;
  std::string peaks, infeasible;
  for (const RunOutcome* o : runs) {
    Append(&peaks, F("%.0f", o->summary.alpha) + ": " + F("%.3f", o->summary.max_m_normalised));
    if (o->summary.infeasible_ticks > 0) {
      if (onset == nullptr) onset = o;
      Append(&infeasible,
             F("%.0f", o->summary.alpha) + ": " + std::to_string(o->summary.infeasible_ticks));
    }
  }
  std::string figures = "peak m/m_max by α (" + peaks + "); optimum " +
                        Alpha(runs[best]->summary.alpha) + F(" (%.3f)", peak) + "; ";
  figures +=
      onset ? "infeasible strict ticks (" + infeasible + "), from " + Alpha(onset->summary.alpha)
            : "no infeasible strict tick";
  std::string cause;
  if (!rises) Append(&cause, "no α beats α = 0 by more than " + F("%g", min_gain));
  if (best + 1 == runs.size()) {
    Append(&cause, "the peak still rises at the largest α of the sweep");
  } else if (!falls) {
    // The plateau: the first α whose peak is within min_fall of the best.
    double from = runs[best]->summary.alpha;
    for (const RunOutcome* o : runs) {
      if (o->summary.max_m_normalised >= peak - min_fall) {
        from = o->summary.alpha;
        break;
      }
    }
    Append(&cause, "no fall beyond the optimum: a plateau, every peak from " + Alpha(from) +
                       " to " + Alpha(runs.back()->summary.alpha) + " within " + F("%g", min_fall) +
                       F(" of %.3f", peak));
  }
  if (!falls || !interior) {
    // What pins the high-α curves: a joint at its limit (with six task rows and seven joints,
    // one pinned joint fixes the configuration).
    std::string pinned;
    for (const RunOutcome* o : runs) {
      if (o->summary.alpha == 0.0) continue;
      const LimitEntry e = FirstAtLimit(*o);
      if (e.found) Append(&pinned, Describe(e, "at its") + " (" + Alpha(o->summary.alpha) + ")");
    }
    Append(&cause, pinned.empty() ? "no joint at its limit in any run" : pinned);
  }
  if (onset == nullptr) {
    std::string s2;  // where the strict QP does become infeasible: scenario 2
    for (const RunOutcome* o :
         ByAlpha(Select(all, preset, spec.Scenario("infeasible_elsewhere"), StrictFirst))) {
      if (o->summary.infeasible_ticks > 0) {
        Append(&s2, Alpha(o->summary.alpha) + ": " + std::to_string(o->summary.infeasible_ticks));
      }
    }
    Append(&cause, "no strict tick infeasible up to " + Alpha(runs.back()->summary.alpha) +
                       (s2.empty() ? std::string(" (nor in scenario 2)")
                                   : " (scenario 2's strict QP is infeasible on " + s2 +
                                         " ticks, hidden by the relaxed fallback)"));
  }
  return Check(figures, interior && rises && falls && onset != nullptr, cause);
}

// C2. The second-order model changes the QP's Hessian, not the reachable set: it "adds
// nothing" if its best peak is no more than 0.01 above the best first-order peak.
ClaimCheck C2(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  const std::string &first = spec.Scenario("first_order"), &second = spec.Scenario("second_order");
  Runs firsts = Select(all, preset, first, StrictFirst);
  Runs seconds;
  for (const RunOutcome* o : Select(all, preset, second)) {
    (o->summary.epsilon == 0.0 ? firsts : seconds).push_back(o);
  }
  const RunOutcome* b1 = HighestPeak(firsts);
  const RunOutcome* b2 = HighestPeak(seconds);
  if (b1 == nullptr || b2 == nullptr) return NotRun("needs " + first + " and " + second);
  const double gain = b2->summary.max_m_normalised - b1->summary.max_m_normalised;
  const std::string figures =
      "best second order " + F("%.3f", b2->summary.max_m_normalised) + " (" +
      Alpha(b2->summary.alpha) + "), best first order " + F("%.3f", b1->summary.max_m_normalised) +
      " (" + Alpha(b1->summary.alpha) + "); median solve " + F("%.0f", b2->solve.median * 1e6) +
      " µs vs " + F("%.0f", b1->solve.median * 1e6) + " µs";
  return Check(figures, gain <= spec.Threshold("max_gain"),
               "the second order peaks higher by " + F("%.3f", gain) + " (" +
                   Alpha(b2->summary.alpha) + ")");
}

// C3. d_s is a hard constraint of the method: no tolerance below it.
ClaimCheck C3(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  const std::string& name = spec.Scenario("obstacle");
  const Runs with =
      Select(all, preset, name, [](const engine::RunSummary& s) { return s.obstacle_avoidance; });
  const Runs without =
      Select(all, preset, name, [](const engine::RunSummary& s) { return !s.obstacle_avoidance; });
  if (with.empty() || without.empty()) return NotRun("needs " + name + " with and without");
  double min_with = kInf, min_without = kInf;
  std::string not_reached;
  for (const RunOutcome* o : with) {
    min_with = std::min(min_with, o->summary.min_distance);
    if (!o->summary.goal_reached) Append(&not_reached, Alpha(o->summary.alpha));
  }
  for (const RunOutcome* o : without) min_without = std::min(min_without, o->summary.min_distance);
  const double d_s = with.front()->summary.security_distance;
  const std::string figures = "min distance " + F("%.4f", min_with) + " m with, " +
                              F("%.4f", min_without) + " m without (d_s = " + F("%.3f", d_s) +
                              " m); goal " + (not_reached.empty() ? "reached" : "not reached");
  std::string cause;
  if (min_with < d_s) Append(&cause, "with the constraint the arm came within d_s");
  if (!not_reached.empty())
    Append(&cause, "goal not reached with the constraint (" + not_reached + ")");
  if (!(min_without < d_s)) {
    Append(&cause, "without the constraint the arm stays outside d_s: the obstacle tests nothing");
  }
  return Check(figures, min_with >= d_s && not_reached.empty() && min_without < d_s, cause);
}

// C4. While the obstacle is within d_i of the arm, the distance row takes the one redundant
// degree of freedom (seven joints, six task rows) once it binds, and the configuration is then
// fixed by the task and the distance: m of the optimised run equals the α = 0 run's. The claim
// holds if |m_α − m_0| ≤ 0.02 on every such tick (0.02: a line width on the paper's 0–1 axis of
// Fig. 6, where the two curves are drawn on top of each other).
ClaimCheck C4(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  const std::string& name = spec.Scenario("obstacle");
  const double max_gap = spec.Threshold("max_gap");
  const Runs with =
      Select(all, preset, name, [](const engine::RunSummary& s) { return s.obstacle_avoidance; });
  const RunOutcome* zero = WithAlpha(with, 0.0);
  const RunOutcome* opt = nullptr;
  for (const RunOutcome* o : with) {
    if (o->summary.alpha > 0.0 && (opt == nullptr || o->summary.alpha > opt->summary.alpha)) {
      opt = o;
    }
  }
  if (zero == nullptr || opt == nullptr) {
    return NotRun("needs " + name + " with the constraint at α = 0 and α > 0");
  }
  const double d_i = opt->scenario.controller.influence_distance;
  const RunSeries& a = *opt->series;
  const RunSeries& b = *zero->series;
  double in_max = 0.0, in_sum = 0.0, out_sum = 0.0, worst_t = 0.0, worst_d = 0.0;
  int in = 0, out = 0;
  for (std::size_t k = 0; k < std::min(a.t.size(), b.t.size()); ++k) {
    const double diff = std::abs(a.m_normalised[k] - b.m_normalised[k]);
    const double d = a.min_distance[k];
    if (d <= d_i) {
      ++in;
      in_sum += diff;
      if (diff > in_max) {
        in_max = diff;
        worst_t = a.t[k];
        worst_d = d;
      }
    } else {
      ++out;
      out_sum += diff;
    }
  }
  if (in == 0) {
    return Check("the obstacle never comes within d_i of the " + Alpha(opt->summary.alpha) + " run",
                 false, "the obstacle never comes within d_i: the claim is not exercised");
  }
  const std::string figures = "gap between m(" + Alpha(opt->summary.alpha) +
                              ") and m(α = 0) within d_i (" + std::to_string(in) + " ticks): max " +
                              F("%.3f", in_max) + ", mean " + F("%.3f", in_sum / in) +
                              "; beyond d_i: mean " + F("%.3f", out > 0 ? out_sum / out : 0.0);
  const double t_close = opt->summary.min_distance_time;
  const double gap_close = std::abs(MAt(*opt, t_close) - MAt(*zero, t_close));
  return Check(figures + "; at the closest approach (" + F("t = %.2f s", t_close) + ") " +
                   F("%.3f", gap_close),
               in_max <= max_gap,
               "the gap reaches " + F("%.3f", in_max) + " at " + F("t = %.2f s", worst_t) +
                   ", the obstacle " + F("%.3f m", worst_d) + " away (d_i = " + F("%.2f m", d_i) +
                   ")");
}

// The time of the α = 0 strict run's minimum of m in scenario 2 (the singularity).
const RunOutcome* S2Zero(const std::vector<RunOutcome>& all, const std::string& preset,
                         const std::string& name) {
  return WithAlpha(Select(all, preset, name, StrictFirst), 0.0);
}

// C5. "Raises m along the path": the best run's mean of m over the run is above α = 0's by at
// least 0.02 (a visible gap on a 0–1 axis); "hardly near the singularity": at the α = 0 run's
// minimum of m the same run gains at most 0.05 (a quarter of what the relaxed form gains there
// in the paper, 0.82 − ~0.6). Runs with fallbacks left the strict method and are excluded.
ClaimCheck C5(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  const std::string& sweep = spec.Scenario("sweep");
  const double min_mean_gain = spec.Threshold("min_mean_gain");
  const double max_singularity_gain = spec.Threshold("max_singularity_gain");
  const double identical_within = spec.Threshold("identical_within");
  const Runs runs = ByAlpha(Select(all, preset, sweep, StrictFirst));
  const RunOutcome* zero = WithAlpha(runs, 0.0);
  if (zero == nullptr || runs.size() < 2) {
    return NotRun("needs " + sweep + " with α = 0 and α > 0");
  }
  const double t_sing = zero->summary.time_of_min_m;
  const double m0_sing = MAt(*zero, t_sing);
  std::string excluded, identical, rows;
  const RunOutcome* best = nullptr;
  double best_gain = -kInf;
  for (const RunOutcome* o : runs) {
    if (o == zero) continue;
    if (o->summary.fallback_ticks > 0) {
      Append(&excluded, Alpha(o->summary.alpha) + " (" + std::to_string(o->summary.fallback_ticks) +
                            " fallback ticks, " + std::to_string(o->summary.infeasible_ticks) +
                            " infeasible)");
      continue;
    }
    const double gain = o->summary.mean_m_normalised - zero->summary.mean_m_normalised;
    Append(&rows, Alpha(o->summary.alpha) + ": mean " + F("%+.3f", gain) + ", at the singularity " +
                      F("%+.3f", MAt(*o, t_sing) - m0_sing));
    if (MaxDifference(*o, *zero) < identical_within) Append(&identical, Alpha(o->summary.alpha));
    if (gain > best_gain) {
      best_gain = gain;
      best = o;
    }
  }
  std::string figures = "singularity at " + F("t = %.2f s", t_sing) + F(" (α = 0: %.3f)", m0_sing) +
                        "; gain over α = 0: " + (rows.empty() ? "no run kept" : rows);
  if (!excluded.empty()) figures += "; excluded: " + excluded;
  if (best == nullptr) return Check(figures, false, "every α > 0 run needed fallbacks");
  const double sing_gain = MAt(*best, t_sing) - m0_sing;
  std::string cause;
  if (best_gain < min_mean_gain) {
    std::string why = "α does not raise m along the path (best mean gain " + F("%+.3f", best_gain) +
                      ", " + Alpha(best->summary.alpha) + ")";
    const LimitEntry z = FirstInZone(*best);
    if (z.found) why += "; in that run " + Describe(z, "is within ρ_i of its");
    Append(&cause, why);
  }
  if (!identical.empty()) {
    std::string why = "identical to α = 0 (m within " + F("%g", identical_within) +
                      " at every tick): " + identical;
    const LimitEntry e = FirstAtLimit(*zero);
    if (e.found) why += ", with " + Describe(e, "at its") + " in the α = 0 run";
    Append(&cause, why);
  }
  if (sing_gain > max_singularity_gain) {
    Append(&cause, "near the singularity m gains " + F("%+.3f", sing_gain) + " (" +
                       Alpha(best->summary.alpha) + ")");
  }
  return Check(figures, best_gain >= min_mean_gain && sing_gain <= max_singularity_gain, cause);
}

// The last time the hand came onto the goal to stay (position error ≤ 1 mm from then on).
std::optional<double> OnGoalFrom(const RunOutcome& o) {
  const RunSeries& s = *o.series;
  std::optional<double> t;
  for (std::size_t k = s.t.size(); k-- > 0;) {
    if (s.position_error[k] > 1e-3) break;
    t = s.t[k];
  }
  return t;
}

// The end of a run's task: its last waypoint's time (the duration if it has none).
double TaskEnd(const RunOutcome& o) {
  const auto& w = o.scenario.path.waypoints;
  return w.empty() ? o.scenario.duration : w.back().time;
}

// C6. The paper's figures with read-off tolerances: a peak gain of at least half its +0.05,
// 0.8 reached in at most 0.75 of the strict time (the paper: 0.87 / 1.72 = 0.51), deviations a
// reader calls small — at most 5 cm (a quarter of the 0.2 m path) and 10° — and the hand on the
// goal by the end of the task.
ClaimCheck C6(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  // The α whose strict run peaks highest (the scenario's optimum), strict against relaxed.
  const std::string& name = spec.Scenario("relaxed");
  const double min_peak_gain = spec.Threshold("min_peak_gain");
  const double max_time_ratio = spec.Threshold("max_time_ratio");
  const double max_deviation = spec.Threshold("max_deviation");
  const double max_orientation = spec.Threshold("max_orientation_deg") * M_PI / 180.0;
  const RunOutcome* s = HighestPeak(
      Select(all, preset, name, [](const engine::RunSummary& x) { return !x.relaxed; }));
  if (s == nullptr) return NotRun("needs " + name + ", strict and relaxed");
  const RunOutcome* r =
      WithAlpha(Select(all, preset, name, [](const engine::RunSummary& x) { return x.relaxed; }),
                s->summary.alpha);
  if (r == nullptr) return NotRun("needs " + name + ", strict and relaxed at the same α");
  const engine::RunSummary& rs = r->summary;
  const double gain = rs.max_m_normalised - s->summary.max_m_normalised;
  const auto& tr = rs.time_to_0_8;
  const auto& ts = s->summary.time_to_0_8;
  const bool faster = tr && (!ts || *tr <= max_time_ratio * *ts);
  // The task ends at the last waypoint (the stiffness ramp may end before it).
  const double t_task = TaskEnd(*r);
  const std::optional<double> on_goal = OnGoalFrom(*r);
  const bool back = on_goal && *on_goal <= t_task + 1e-9;
  const std::string figures =
      Alpha(rs.alpha) + ": " + F("%+.3f", gain) + F(" (to %.3f)", rs.max_m_normalised) +
      "; 0.8 in " + (tr ? F("%.2f s", *tr) : "never") + " instead of " +
      (ts ? F("%.2f s", *ts) : "never") + "; deviation " + F("%.3f m", rs.max_path_deviation) +
      ", " + F("%.1f°", rs.max_orientation_error * 180.0 / M_PI) + "; final m " +
      F("%.3f", rs.final_m_normalised) + " (strict " + F("%.3f", s->summary.final_m_normalised) +
      "); on the goal " + (on_goal ? "from " + F("%.2f s", *on_goal) : std::string("never")) +
      " (task ends " + F("%.2f s", t_task) + "); max jerk " + F("%.0f rad/s³", rs.max_joint_jerk);
  std::string cause;
  if (gain < min_peak_gain) {
    Append(&cause, "peak gain " + F("%+.3f", gain) + " < " + F("%+g", min_peak_gain));
  }
  if (!faster) {
    Append(&cause, "0.8 not reached in ≤ " + F("%g", max_time_ratio) + " of the strict time");
  }
  if (rs.max_path_deviation > max_deviation) {
    Append(&cause, "position deviation " + F("%.3f m", rs.max_path_deviation) + " > " +
                       F("%g m", max_deviation));
  }
  if (rs.max_orientation_error > max_orientation) {
    Append(&cause, "orientation deviation " + F("%.1f°", rs.max_orientation_error * 180.0 / M_PI) +
                       " > " + F("%g°", spec.Threshold("max_orientation_deg")));
  }
  bool all_on_goal = true;  // every relaxed run of the file, whatever its α
  for (const RunOutcome* o :
       Select(all, preset, name, [](const engine::RunSummary& x) { return x.relaxed; })) {
    if (o->summary.goal_reached) continue;
    all_on_goal = false;
    Append(&cause, Alpha(o->summary.alpha) + " relaxed ends off the goal (position error " +
                       F("%.4f m", o->summary.final_position_error) + ", orientation error " +
                       F("%.3f rad", o->summary.final_orientation_error) + ")");
  }
  if (!back) {
    Append(&cause, on_goal ? "the hand is back on the goal only at " + F("%.2f s", *on_goal) +
                                 ", after the task's end"
                           : std::string("the hand does not end on the goal"));
  }
  return Check(figures,
               gain >= min_peak_gain && faster && rs.max_path_deviation <= max_deviation &&
                   rs.max_orientation_error <= max_orientation && back && all_on_goal,
               cause);
}

// C7. Values read off the paper's Fig. 11 ("close to 0.93", "0.82"): within 0.05 of them;
// "increasing α increases the deviations": the larger α deviates more; and the goal is reached.
ClaimCheck C7(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  const std::string &name = spec.Scenario("relaxed"), &strict = spec.Scenario("strict");
  const double a15 = spec.Threshold("alpha_low"), a90 = spec.Threshold("alpha_high");
  const double p15 = spec.Threshold("m_low"), p90 = spec.Threshold("m_high");
  const double tolerance = spec.Threshold("tolerance");
  const Runs relaxed =
      Select(all, preset, name, [](const engine::RunSummary& s) { return s.relaxed; });
  const RunOutcome* r15 = WithAlpha(relaxed, a15);
  const RunOutcome* r90 = WithAlpha(relaxed, a90);
  const RunOutcome* zero = S2Zero(all, preset, strict);
  if (zero == nullptr || r15 == nullptr || r90 == nullptr) {
    return NotRun("needs " + name + " at α = " + F("%.0f", a15) + " and " + F("%.0f", a90) +
                  " and " + strict + " at α = 0");
  }
  const double t_sing = zero->summary.time_of_min_m;
  const double m15 = MAt(*r15, t_sing), m90 = MAt(*r90, t_sing);
  const double dev15 = r15->summary.max_path_deviation, dev90 = r90->summary.max_path_deviation;
  // On the goal by the task's end (the last waypoint), not only at the end of the run.
  const std::optional<double> on15 = OnGoalFrom(*r15), on90 = OnGoalFrom(*r90);
  const bool goals = r15->summary.goal_reached && r90->summary.goal_reached && on15 && on90 &&
                     *on15 <= TaskEnd(*r15) + 1e-9 && *on90 <= TaskEnd(*r90) + 1e-9;
  const std::string figures =
      "at " + F("t = %.2f s", t_sing) + ": " + F("%.3f", m90) + " (" + Alpha(a90) + "), " +
      F("%.3f", m15) + " (" + Alpha(a15) + "), strict α = 0 " + F("%.3f", MAt(*zero, t_sing)) +
      "; deviation " + F("%.3f m", dev15) + " (" + F("%.0f", a15) + "), " + F("%.3f m", dev90) +
      " (" + F("%.0f", a90) + "); goal " + (goals ? "reached" : "NOT reached") + " by " +
      F("%.2f s", TaskEnd(*r15)) + "; max acceleration " +
      F("%.1f",
        std::max(r15->summary.max_joint_acceleration, r90->summary.max_joint_acceleration)) +
      " rad/s², jerk " +
      F("%.0f rad/s³", std::max(r15->summary.max_joint_jerk, r90->summary.max_joint_jerk));
  std::string cause;
  for (const auto& [run, m, paper] : {std::tuple{r15, m15, p15}, std::tuple{r90, m90, p90}}) {
    if (m >= paper - tolerance) continue;
    std::string c = Alpha(run->summary.alpha) + ": " + F("%.3f", m) + " < " + F("%.2f", paper) +
                    " − " + F("%g", tolerance);
    // δ at its bounds: |δ| within 1 % of the norm of the bound vector means every component
    // is at its bound.
    const auto& rel = run->scenario.controller.relaxation;
    const double bound = rel.delta_upper.cwiseMin(-rel.delta_lower).norm();
    double first = -1.0, last = -1.0;
    int at_bound = 0;
    const RunSeries& series = *run->series;
    for (std::size_t k = 0; k < series.t.size(); ++k) {
      if (series.slack_norm[k] >= 0.99 * bound) {
        if (first < 0.0) first = series.t[k];
        last = series.t[k];
        ++at_bound;
      }
    }
    if (first >= 0.0) {
      c += ", every δ component at its bound (norm of δ within 1 % of the bounds') on " +
           std::to_string(at_bound) + " ticks between " + F("%.2f s", first) + " and " +
           F("%.2f s", last);
    }
    Append(&cause, c);
  }
  if (!(dev90 > dev15)) {
    Append(&cause, "the deviation does not grow with α (" + F("%.3f m", dev15) + " at " +
                       F("%.0f", a15) + ", " + F("%.3f m", dev90) + " at " + F("%.0f", a90) + ")");
  }
  if (!goals) Append(&cause, "goal not reached by the task's end");
  return Check(figures, m15 >= p15 - tolerance && m90 >= p90 - tolerance && dev90 > dev15 && goals,
               cause);
}

// C8. "Improved": the run's mean of m/m_max above the α = 0 run's of the same scenario by more
// than 1e-3 (the accuracy of the m_max estimate; identical runs differ by 0).
ClaimCheck C8(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  std::string rows, cause;
  int checked = 0, improved = 0;
  double alpha_max = 0.0;
  const double min_gain = spec.Threshold("min_gain"), alpha_dt = spec.Threshold("max_alpha_dt");
  const std::vector<std::string>& names = spec.Scenarios("sweeps");
  for (const std::string& name : names) {
    const Runs runs = ByAlpha(Select(all, preset, name, StrictFirst));
    const RunOutcome* zero = WithAlpha(runs, 0.0);
    if (zero == nullptr) continue;
    alpha_max = alpha_dt / zero->scenario.controller.dt;
    for (const RunOutcome* o : runs) {
      if (o->summary.alpha <= 0.0 || o->summary.alpha > alpha_max) continue;
      ++checked;
      const double gain = o->summary.mean_m_normalised - zero->summary.mean_m_normalised;
      if (gain > min_gain) {
        ++improved;
        continue;
      }
      std::string c = name + " " + Alpha(o->summary.alpha) + ": mean m " + F("%+.3f", gain) +
                      " against α = 0 (largest gap at any tick " +
                      F("%.4f", MaxDifference(*o, *zero)) + ")";
      const LimitEntry e = FirstAtLimit(*o);
      if (e.found) c += " (" + Describe(e, "at its") + ")";
      Append(&cause, c);
    }
  }
  if (checked == 0) return NotRun("needs " + Join(names, " or ") + " with α = 0");
  const std::string figures = std::to_string(improved) + " of " + std::to_string(checked) +
                              " strict first-order runs with 0 < α ≤ " + F("%g", alpha_dt) +
                              "/T = " + F("%.0f", alpha_max) + " raise the mean of m above α = 0";
  return Check(figures, improved == checked, cause);
}

// C9. Real time: the computation of a tick must fit in the period T. The tick's median is held
// against T, and so is the p99 of the QP solve (the part the paper's claim is about). The p99 of
// the whole tick is reported but not tested: the suite runs on a shared, non-real-time machine
// with several runs in parallel, where the p99 and the maximum of a 20–60 µs tick measure how
// often the thread was preempted (up to tens of ms), not what the controller computes.
ClaimCheck C9(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& spec) {
  double median = 0.0, p99 = 0.0, solve_p99 = 0.0, dt = 0.0;
  int runs = 0;
  const std::vector<std::string>& names = spec.Scenarios("scenarios");
  for (const RunOutcome& o : all) {
    if (!o.ok || o.scenario.preset != preset ||
        std::find(names.begin(), names.end(), o.scenario.name) == names.end() ||
        !StrictFirst(o.summary)) {
      continue;
    }
    ++runs;
    dt = o.scenario.controller.dt;
    median = std::max(median, o.tick.median);
    p99 = std::max(p99, o.tick.p99);
    solve_p99 = std::max(solve_p99, o.solve.p99);
  }
  if (runs == 0) return NotRun("needs strict first-order runs of " + Join(names, ", "));
  const std::string figures =
      "worst of " + std::to_string(runs) + " runs: tick median " + F("%.0f µs", median * 1e6) +
      ", QP solve p99 " + F("%.0f µs", solve_p99 * 1e6) + "; T = " + F("%.0f µs", dt * 1e6) +
      " (tick p99 " + F("%.0f µs", p99 * 1e6) + ", preemption on a shared machine included)";
  std::string cause;
  if (!(median < dt)) Append(&cause, "tick median " + F("%.0f µs", median * 1e6) + " ≥ T");
  if (!(solve_p99 < dt)) Append(&cause, "QP solve p99 " + F("%.0f µs", solve_p99 * 1e6) + " ≥ T");
  return Check(figures, median < dt && solve_p99 < dt, cause);
}

// R1. Reflex's own claim: d_s held on every run with the constraint, or the fallback reported.
ClaimCheck R1(const std::vector<RunOutcome>& all, const std::string& preset,
              const ClaimSpec& /*spec: every run with obstacles*/) {
  int runs = 0, kept = 0, reported = 0, hidden = 0;
  double worst = kInf;
  for (const RunOutcome& o : all) {
    if (!o.ok || o.scenario.preset != preset || o.summary.num_obstacles == 0 ||
        !o.summary.obstacle_avoidance) {
      continue;
    }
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
  if (runs == 0) return NotRun("no run with obstacles and the distance constraint");
  return Check(std::to_string(runs) + " runs: " + std::to_string(kept) + " never below d_s, " +
                   std::to_string(reported) + " below with the fallback reported, " +
                   std::to_string(hidden) + " unreported; smallest margin " + F("%+.4f m", worst),
               hidden == 0, std::to_string(hidden) + " runs below d_s without a fallback");
}

// The claims' computations, registered by name: the scenario files' `report: claims:` entries
// name them (`check:`) and give the scenarios they read (`runs:`, by role) and their thresholds.
struct Computation {
  const char* name;
  ClaimCheck (*evaluate)(const std::vector<RunOutcome>&, const std::string&, const ClaimSpec&);
  std::vector<const char*> roles;       ///< runs: role -> a scenario name or a list of them
  std::vector<const char*> thresholds;  ///< thresholds: name -> number
};

const std::vector<Computation>& Computations() {
  static const std::vector<Computation> computations = {
      {"alpha_optimum", C1, {"sweep", "infeasible_elsewhere"}, {"min_gain", "min_fall"}},
      {"second_order_adds_nothing", C2, {"first_order", "second_order"}, {"max_gain"}},
      {"distance_constraint", C3, {"obstacle"}, {}},
      {"m_falls_back_near_obstacle", C4, {"obstacle"}, {"max_gap"}},
      {"little_gain_near_singularity",
       C5,
       {"sweep"},
       {"min_mean_gain", "max_singularity_gain", "identical_within"}},
      {"relaxed_gain_and_speed",
       C6,
       {"relaxed"},
       {"min_peak_gain", "max_time_ratio", "max_deviation", "max_orientation_deg"}},
      {"relaxed_near_singularity",
       C7,
       {"relaxed", "strict"},
       {"alpha_low", "alpha_high", "m_low", "m_high", "tolerance"}},
      {"alpha_improves_m", C8, {"sweeps"}, {"min_gain", "max_alpha_dt"}},
      {"real_time", C9, {"scenarios"}, {}},
      {"distance_kept_or_reported", R1, {}, {}},
  };
  return computations;
}

const Computation* FindComputation(const std::string& name) {
  for (const Computation& c : Computations()) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

std::optional<ParetoSpec> ParetoOf(const std::string& file, const YAML::Node& report) {
  const YAML::Node p = report["pareto"];
  if (!p) return std::nullopt;
  const std::string path = "report.pareto";
  if (!p.IsMap())
    throw InputError(ReportPlace(file, p) + ": error: " + path + ": expected a mapping");
  CheckReportKeys(file, p, path,
                  {"merit", "singularity_of", "strict", "chosen", "chosen_label", "paper_lines"});
  ParetoSpec spec;
  const std::string merit = ReportText(file, p, "merit", path);
  if (merit != "peak_m" && merit != "m_at_singularity") {
    throw InputError(ReportPlace(file, p["merit"]) + ": error: " + path +
                     ".merit: expected peak_m or m_at_singularity");
  }
  spec.singularity = merit == "m_at_singularity";
  if (spec.singularity) spec.singularity_of = ReportText(file, p, "singularity_of", path);
  spec.strict = ReportText(file, p, "strict", path);
  spec.chosen = ReportText(file, p, "chosen", path);
  spec.chosen_label = ReportText(file, p, "chosen_label", path);
  for (const char* key : {"strict", "chosen"}) {
    const std::string v = p[key].Scalar();
    if (v.find('/') == std::string::npos || v.find("{alpha}") == std::string::npos) {
      throw InputError(ReportPlace(file, p[key]) + ": error: " + path + "." + key +
                       ": expected SCENARIO/RUN with {alpha}, e.g. paper_s2_alpha/alpha_{alpha}");
    }
  }
  if (const YAML::Node lines = p["paper_lines"]) {
    if (!lines.IsSequence()) {
      throw InputError(ReportPlace(file, lines) + ": error: " + path +
                       ".paper_lines: expected a list of {value, label}");
    }
    for (const YAML::Node& l : lines) {
      double v = 0.0;
      if (!l.IsMap() || !l["value"] || !YAML::convert<double>::decode(l["value"], v) ||
          !std::isfinite(v)) {
        throw InputError(ReportPlace(file, l) + ": error: " + path +
                         ".paper_lines: expected {value: NUMBER, label: TEXT}");
      }
      spec.paper_lines.push_back({v, ReportText(file, l, "label", path + ".paper_lines")});
    }
  }
  return spec;
}

// The claims of one scenario file's `report:` section (none without one).
std::vector<ClaimSpec> ReadFile(const std::string& file) {
  std::vector<ClaimSpec> specs;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return specs;  // e.g. a scenario from a string
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const std::exception& e) {
    throw InputError(file + ": error: cannot read the scenario file (" + std::string(e.what()) +
                     ")");
  }
  if (!root.IsMap() || !root["report"]) return specs;
  const YAML::Node report = root["report"];
  if (!report.IsMap()) {
    throw InputError(ReportPlace(file, report) +
                     ": error: report: expected a mapping with `claims:` and/or `part:`");
  }
  CheckReportKeys(file, report, "report", {"claims", "part", "pareto", "figures"});
  if (const YAML::Node part = report["part"]) {
    if (!part.IsScalar() || (part.Scalar() != "paper" && part.Scalar() != "reflex")) {
      throw InputError(ReportPlace(file, part) +
                       ": error: report.part: expected paper (the paper's reproduction) or "
                       "reflex (Reflex's own scenarios)");
    }
  }
  (void)ParetoOf(file, report);  // checked here, read by ReadParetoSpec
  const YAML::Node claims = report["claims"];
  if (!claims) return specs;
  ForEachReportEntry(
      file, claims, "report.claims", "a list of claims",
      "a mapping (id, check, statement, paper, runs, thresholds)",
      {"id", "check", "statement", "paper", "runs", "thresholds"},
      [&](const YAML::Node& c, const std::string& path) {
        ClaimSpec spec;
        spec.source = ReportPlace(file, c);
        spec.id = ReportText(file, c, "id", path);
        spec.check = ReportText(file, c, "check", path);
        spec.statement = ReportText(file, c, "statement", path);
        spec.paper = ReportText(file, c, "paper", path);
        const Computation* computation = FindComputation(spec.check);
        if (computation == nullptr) {
          throw InputError(ReportPlace(file, c["check"]) + ": error: " + path + ".check: '" +
                           spec.check + "' is not a claim computation (expected one of " +
                           ReportNamesOf(Computations()) + ")");
        }
        const YAML::Node runs = c["runs"];
        if (runs && !runs.IsMap()) {
          throw InputError(ReportPlace(file, runs) + ": error: " + path +
                           ".runs: expected a mapping of roles to scenario names");
        }
        if (runs) {
          for (const auto& kv : runs) {
            const std::string role = kv.first.as<std::string>();
            bool known = false;
            for (const char* r : computation->roles) known = known || role == r;
            if (!known) {
              throw InputError(ReportPlace(file, kv.first) + ": error: " + path + ".runs." + role +
                               ": not a role of " + spec.check);
            }
            std::vector<std::string> names;
            if (kv.second.IsScalar()) {
              names.push_back(kv.second.Scalar());
            } else if (kv.second.IsSequence() && kv.second.size() > 0) {
              for (const YAML::Node& n : kv.second) {
                if (!n.IsScalar()) {
                  throw InputError(ReportPlace(file, n) + ": error: " + path + ".runs." + role +
                                   ": expected scenario names");
                }
                names.push_back(n.Scalar());
              }
            } else {
              throw InputError(ReportPlace(file, kv.second) + ": error: " + path + ".runs." + role +
                               ": expected a scenario name or a list of them");
            }
            spec.runs[role] = names;
          }
        }
        for (const char* role : computation->roles) {
          if (!spec.runs.count(role)) {
            throw InputError(ReportPlace(file, c) + ": error: " + path + ".runs." + role +
                             ": missing (" + spec.check + " reads the runs of that scenario)");
          }
        }
        const YAML::Node thresholds = c["thresholds"];
        if (thresholds && !thresholds.IsMap()) {
          throw InputError(ReportPlace(file, thresholds) + ": error: " + path +
                           ".thresholds: expected a mapping of names to numbers");
        }
        if (thresholds) {
          for (const auto& kv : thresholds) {
            const std::string name = kv.first.as<std::string>();
            bool known = false;
            for (const char* t : computation->thresholds) known = known || name == t;
            if (!known) {
              throw InputError(ReportPlace(file, kv.first) + ": error: " + path + ".thresholds." +
                               name + ": not a threshold of " + spec.check);
            }
            double v = 0.0;
            if (!kv.second.IsScalar() || !YAML::convert<double>::decode(kv.second, v) ||
                !std::isfinite(v)) {
              throw InputError(ReportPlace(file, kv.second) + ": error: " + path + ".thresholds." +
                               name + ": expected a finite number");
            }
            spec.thresholds[name] = v;
          }
        }
        for (const char* t : computation->thresholds) {
          if (!spec.thresholds.count(t)) {
            throw InputError(ReportPlace(file, c) + ": error: " + path + ".thresholds." + t +
                             ": missing (" + spec.check + " needs it)");
          }
        }
        specs.push_back(std::move(spec));
      });
  return specs;
}

std::string Cell(const ClaimCheck& c) {
  return c.reflex + (c.cause.empty() ? "" : ". **Cause:** " + c.cause);
}

}  // namespace

const std::string& ClaimSpec::Scenario(const std::string& role) const {
  return Scenarios(role).front();
}

const std::vector<std::string>& ClaimSpec::Scenarios(const std::string& role) const {
  const auto it = runs.find(role);
  if (it == runs.end() || it->second.empty()) {
    throw std::logic_error(source + ": claim " + id + " has no runs." + role);
  }
  return it->second;
}

double ClaimSpec::Threshold(const std::string& name) const {
  const auto it = thresholds.find(name);
  if (it == thresholds.end()) {
    throw std::logic_error(source + ": claim " + id + " has no thresholds." + name);
  }
  return it->second;
}

std::vector<ClaimSpec> ReadClaimSpecs(const std::vector<std::string>& files) {
  std::vector<ClaimSpec> specs;
  std::set<std::string> read;
  std::map<std::string, std::string> ids;  // id -> where
  for (const std::string& file : files) {
    if (!read.insert(file).second) continue;
    for (ClaimSpec& spec : ReadFile(file)) {
      const auto [it, fresh] = ids.emplace(spec.id, spec.source);
      if (!fresh) {
        throw InputError(spec.source + ": error: claim " + spec.id + " is also defined at " +
                         it->second + "; give each claim one id");
      }
      specs.push_back(std::move(spec));
    }
  }
  // C1 … C9, then R1 …: by the letter, then the number.
  auto key = [](const std::string& id) {
    std::size_t digits = id.find_first_of("0123456789");
    if (digits == std::string::npos) digits = id.size();
    return std::make_pair(id.substr(0, digits), std::atol(id.c_str() + digits));
  };
  std::stable_sort(specs.begin(), specs.end(),
                   [&](const ClaimSpec& a, const ClaimSpec& b) { return key(a.id) < key(b.id); });
  return specs;
}

std::string ReportPart(const std::string& file) {
  try {
    const YAML::Node root = YAML::LoadFile(file);
    if (root.IsMap() && root["report"] && root["report"].IsMap() && root["report"]["part"] &&
        root["report"]["part"].IsScalar()) {
      return root["report"]["part"].Scalar();
    }
  } catch (const std::exception&) {
  }
  return "reflex";
}

std::optional<ParetoSpec> ReadParetoSpec(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  const YAML::Node root = YAML::LoadFile(file);
  if (!root.IsMap() || !root["report"] || !root["report"].IsMap()) return std::nullopt;
  return ParetoOf(file, root["report"]);
}

std::vector<Claim> EvaluateClaims(const std::vector<RunOutcome>& all,
                                  const std::vector<ClaimSpec>& specs) {
  std::vector<Claim> claims;
  for (const ClaimSpec& spec : specs) {
    const Computation* c = FindComputation(spec.check);
    if (c == nullptr) throw InputError(spec.source + ": error: unknown check " + spec.check);
    claims.push_back({spec.id, spec.statement, spec.paper, c->evaluate(all, "paper", spec),
                      c->evaluate(all, "reflex", spec)});
  }
  return claims;
}

std::vector<Claim> EvaluateClaims(const std::vector<RunOutcome>& all) {
  std::vector<std::string> files;
  for (const RunOutcome& o : all) files.push_back(o.scenario.source);
  return EvaluateClaims(all, ReadClaimSpecs(files));
}

std::string ClaimsTableMarkdown(const std::vector<Claim>& claims) {
  std::ostringstream md;
  md << "| | claim | paper | Reflex, `paper` preset | verdict | Reflex, `reflex` preset | "
        "verdict |\n|---|---|---|---|---|---|---|\n";
  for (const Claim& c : claims) {
    md << "| " << c.id << " | " << c.statement << " | " << c.paper << " | " << Cell(c.paper_preset)
       << " | **" << c.paper_preset.verdict << "** | " << Cell(c.reflex_preset) << " | **"
       << c.reflex_preset.verdict << "** |\n";
  }
  return md.str();
}

std::string VerdictTableMarkdown(const std::vector<Claim>& claims) {
  std::ostringstream md;
  md << "| | claim | `paper` preset | `reflex` preset |\n|---|---|---|---|\n";
  for (const Claim& c : claims) {
    md << "| " << c.id << " | " << c.statement << " | " << c.paper_preset.verdict << " | "
       << c.reflex_preset.verdict << " |\n";
  }
  return md.str();
}

std::string AlphaSweepMarkdown(const std::vector<RunOutcome>& all, const std::string& sweep) {
  std::ostringstream md;
  md << "| preset | α | peak m/m_max | infeasible strict ticks | fallback ticks | first joint "
        "within ρ_i of a limit | first joint at its limit |\n|---|---|---|---|---|---|---|\n";
  for (const char* preset : kPresets) {
    for (const RunOutcome* o : ByAlpha(Select(all, preset, sweep, StrictFirst))) {
      const LimitEntry e = FirstAtLimit(*o);
      const LimitEntry z = FirstInZone(*o);
      md << "| " << preset << " | " << F("%.0f", o->summary.alpha) << " | "
         << F("%.3f", o->summary.max_m_normalised) << " | " << o->summary.infeasible_ticks << " | "
         << o->summary.fallback_ticks << " | "
         << (z.found ? Describe(z, "near its") : std::string("none")) << " | "
         << (e.found ? Describe(e, "at its") : std::string("none")) << " |\n";
    }
  }
  return md.str();
}

std::vector<std::string> WriteAlphaSweepPlots(const std::vector<RunOutcome>& all,
                                              const std::string& sweep, const std::string& dir) {
  render::PlotSpec peak;
  peak.title = "Scenario 1: peak of m against α (strict, first order)";
  peak.x_label = "log10 α";
  peak.y_label = "peak m / m_max";
  render::PlotSpec infeasible;
  infeasible.title = "Scenario 1: infeasible strict QP ticks against α";
  infeasible.x_label = "log10 α";
  infeasible.y_label = "infeasible ticks";
  int i = 0;
  std::vector<double> zeros;
  for (const char* preset : kPresets) {
    std::vector<double> x, y, n;
    for (const RunOutcome* o : ByAlpha(Select(all, preset, sweep, StrictFirst))) {
      if (o->summary.alpha <= 0.0) {
        zeros.push_back(o->summary.max_m_normalised);
        continue;
      }
      x.push_back(std::log10(o->summary.alpha));
      y.push_back(o->summary.max_m_normalised);
      n.push_back(o->summary.infeasible_ticks);
    }
    if (x.empty()) continue;
    // The second preset dashed: where the two coincide, both stay visible.
    const render::PlotStyle style = i == 0 ? render::PlotStyle::kSolid : render::PlotStyle::kDashed;
    peak.series.push_back({std::string(preset) + " preset", x, y, render::DefaultPlotColor(i),
                           style, i == 0 ? 3.0 : 1.5});
    peak.series.push_back({"", x, y, render::DefaultPlotColor(i), render::PlotStyle::kMarkers});
    infeasible.series.push_back({std::string(preset) + " preset", x, n, render::DefaultPlotColor(i),
                                 style, i == 0 ? 3.0 : 1.5});
    infeasible.series.push_back(
        {"", x, n, render::DefaultPlotColor(i), render::PlotStyle::kMarkers});
    ++i;
  }
  if (peak.series.empty()) return {};
  if (zeros.size() == 2 && zeros[0] == zeros[1]) zeros.pop_back();
  for (std::size_t k = 0; k < zeros.size(); ++k) {
    peak.lines.push_back({zeros[k],
                          zeros.size() == 1 ? std::string("α = 0, both presets")
                                            : std::string("α = 0, ") + kPresets[k] + " preset",
                          false, render::PlotStyle::kDotted, render::DefaultPlotColor(int(k))});
  }
  peak.series.push_back({"paper: 0.91 at α = 5000",
                         {std::log10(5000.0)},
                         {0.91},
                         render::PlotColor(0.0, 0.0, 0.0),
                         render::PlotStyle::kMarkers,
                         2.5});
  const std::filesystem::path d(dir);
  render::WritePlot(peak, d / "alpha_peak_m.png", d / "alpha_peak_m.svg");
  render::WritePlot(infeasible, d / "alpha_infeasible.png", d / "alpha_infeasible.svg");
  return {"alpha_peak_m", "alpha_infeasible"};
}

}  // namespace reflex::scenarios
