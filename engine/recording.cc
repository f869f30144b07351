#include "engine/recording.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

namespace reflex::engine {
namespace {

// 10 significant digits; "inf"/"-inf"/"nan" spelled the same on every platform.
void Number(std::string* out, double v) {
  if (std::isnan(v)) {
    *out += "nan";
  } else if (std::isinf(v)) {
    *out += v > 0 ? "inf" : "-inf";
  } else {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.10g", v);
    *out += buf;
  }
}

void JsonString(std::string* out, const std::string& v) {
  *out += '"';
  for (char c : v) {
    if (c == '"' || c == '\\') {
      *out += '\\';
      *out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      *out += buf;
    } else {
      *out += c;
    }
  }
  *out += '"';
}

class Json {
 public:
  void Key(const char* key) {
    Separator();
    out_ += "  \"";
    out_ += key;
    out_ += "\": ";
  }
  void Field(const char* key, double v) {
    Key(key);
    if (std::isfinite(v)) {
      Number(&out_, v);
    } else {
      out_ += "null";
    }
  }
  void Field(const char* key, long v) {
    Key(key);
    out_ += std::to_string(v);
  }
  void Field(const char* key, int v) { Field(key, static_cast<long>(v)); }
  void Field(const char* key, bool v) {
    Key(key);
    out_ += v ? "true" : "false";
  }
  void Field(const char* key, const std::string& v) {
    Key(key);
    JsonString(&out_, v);
  }
  void Field(const char* key, const std::optional<double>& v) {
    if (v) {
      Field(key, *v);
    } else {
      Key(key);
      out_ += "null";
    }
  }
  /// A value written as is (an array built with JsonString / Number).
  void Raw(const char* key, const std::string& json) {
    Key(key);
    out_ += json;
  }
  std::string Finish() { return "{\n" + out_ + "\n}\n"; }

 private:
  void Separator() {
    if (!out_.empty()) out_ += ",\n";
  }
  std::string out_;
};

}  // namespace

TimeStats Stats(std::vector<double> seconds) {
  TimeStats s;
  if (seconds.empty()) return s;
  std::sort(seconds.begin(), seconds.end());
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(seconds.size())));
    return seconds[std::min(seconds.size() - 1, i == 0 ? 0 : i - 1)];
  };
  s.median = at(0.5);
  s.p99 = at(0.99);
  s.max = seconds.back();
  return s;
}

RunSummary Summarise(const Simulator& simulator) {
  const Scenario& sc = simulator.scenario();
  const SimulationResult& r = simulator.result();
  const ik::ControllerOptions& c = simulator.controller().options();
  const ik::KinematicChain& chain = simulator.chain();
  const int n = chain.num_joints();
  RunSummary s;
  s.scenario = sc.name;
  s.run = sc.run;
  s.title = sc.title;
  s.family = sc.family;
  s.plant = ToString(sc.plant);
  s.alpha = c.alpha;
  s.epsilon = c.epsilon;
  s.relaxed = c.relaxation.enabled;
  s.obstacle_avoidance = sc.obstacle_avoidance;
  s.num_obstacles = static_cast<int>(sc.obstacles.size());
  s.ticks = static_cast<int>(r.ticks.size());
  s.completed = r.completed;
  s.failure = r.failure;
  s.security_distance = c.security_distance;
  s.min_distance = r.min_distance;
  s.min_distance_time = r.min_distance_time;
  s.distance_margin = r.min_distance - c.security_distance;
  s.self_collision = sc.self_collision;
  s.min_self_distance = r.min_self_distance;
  s.min_self_distance_time = r.min_self_distance_time;
  if (r.min_self_link >= 0 && r.min_self_body >= 0) {
    s.min_self_pair = simulator.world().arm_link_name(r.min_self_link) + "–" +
                      simulator.world().body_link_name(r.min_self_body);
  }
  s.violation_samples = r.violation_samples;
  s.joint_zone_entries = r.joint_zone_entries;
  s.joint_limit_breaches = r.joint_breaches;
  s.commanded_joint_breaches = r.commanded_joint_breaches;
  s.max_joint_breach = r.max_joint_breach;
  for (const JointLimitEvent& e : r.joint_events) {
    if (static_cast<int>(s.joint_events.size()) >= RunSummary::kMaxListedJointEvents) break;
    s.joint_events.push_back({e.t, ToString(e.kind),
                              chain.description().joints[static_cast<std::size_t>(e.joint)].name,
                              e.side, e.margin, e.commanded});
  }
  s.min_m_normalised = std::numeric_limits<double>::infinity();
  s.min_joint_margin = std::numeric_limits<double>::infinity();
  const double dt = c.dt;
  double sum_m = 0.0;
  for (std::size_t k = 0; k < r.ticks.size(); ++k) {
    const TickRecord& t = r.ticks[k];
    const ik::TickDiagnostics& d = t.diagnostics;
    const double mn = d.m_normalised;
    s.max_m_normalised = std::max(s.max_m_normalised, mn);
    if (mn < s.min_m_normalised) {
      s.min_m_normalised = mn;
      s.time_of_min_m = t.t;
    }
    sum_m += mn;
    if (!s.time_to_0_8 && mn >= 0.8) s.time_to_0_8 = t.t;
    s.max_position_error = std::max(s.max_position_error, d.position_error);
    s.max_orientation_error = std::max(s.max_orientation_error, d.orientation_error);
    if (c.relaxation.enabled)
      s.max_path_deviation = std::max(s.max_path_deviation, d.position_error);
    s.max_slack_norm = std::max(s.max_slack_norm, d.slack_norm);
    s.min_joint_margin = std::min(s.min_joint_margin, t.dense_min_joint_margin);
    s.infeasible_ticks += d.first_status == ik::qp::QpStatus::kInfeasible;
    if (d.fallback != ik::Fallback::kNone) {
      ++s.fallback_ticks;
      s.relaxed_fallbacks += d.fallback == ik::Fallback::kRelaxed;
      s.soft_fallbacks += d.fallback == ik::Fallback::kSoftConstraints;
      s.safe_stops += d.fallback == ik::Fallback::kSafeStop;
      // A fallback is reported when the configured problem's status says why it was needed.
      if (d.first_status == ik::qp::QpStatus::kOptimal && !d.invalid_input)
        ++s.unreported_fallbacks;
    }
    s.check_failures += d.check_failed;
    s.max_iterations = std::max(s.max_iterations, d.iterations);
    const bool finite = t.q.allFinite() && t.qdot.allFinite() && t.command.allFinite() &&
                        t.tau.allFinite() && std::isfinite(d.m);
    s.non_finite_values += !finite;
    s.fault_ticks += (t.events & kEventFaultInjected) != 0;
    s.held_ticks += (t.events & kEventHeldMeasurement) != 0;
    s.loop_safe_stops += (t.events & kEventSafeStop) != 0;
    for (int i = 0; i < n; ++i) {
      s.max_joint_speed_ratio =
          std::max(s.max_joint_speed_ratio, std::abs(t.command[i]) / chain.velocity_limits()[i]);
    }
    if (k >= 1) {
      const ik::JointVector a = (t.command - r.ticks[k - 1].command) / dt;
      s.max_joint_acceleration = std::max(s.max_joint_acceleration, a.cwiseAbs().maxCoeff());
      if (k >= 2) {
        const ik::JointVector a0 = (r.ticks[k - 1].command - r.ticks[k - 2].command) / dt;
        s.max_joint_jerk = std::max(s.max_joint_jerk, ((a - a0) / dt).cwiseAbs().maxCoeff());
      }
    }
  }
  {
    // The QP figures (RunSummary::QpFigures).
    std::vector<double> iterations, rows, active;
    for (const TickRecord& t : r.ticks) {
      iterations.push_back(t.diagnostics.iterations);
      rows.push_back(t.diagnostics.qp_rows);
      active.push_back(t.diagnostics.active_constraints);
    }
    const TimeStats it = Stats(iterations), ro = Stats(rows), ac = Stats(active);
    s.qp = {it.median, it.p99, ro.median, ro.max, ac.median, ac.max};
  }
  {
    // The named rows most often listed (RunSummary::RowTally).
    const ik::IkController& controller = simulator.controller();
    std::map<std::tuple<int, int, int>, std::string> names;
    auto name = [&](const ik::constraints::QpRowRef& row) -> const std::string& {
      const std::tuple<int, int, int> key(row.block, static_cast<int>(row.side), row.key);
      auto it = names.find(key);
      if (it == names.end()) it = names.emplace(key, controller.RowName(row)).first;
      return it->second;
    };
    auto top = [&](ik::constraints::QpRowList ik::TickDiagnostics::*list) {
      std::map<std::string, int> ticks;
      for (const TickRecord& t : r.ticks) {
        const ik::constraints::QpRowList& rows = t.diagnostics.*list;
        std::vector<const std::string*> seen;
        for (int i = 0; i < rows.listed(); ++i) {
          // The task's equality rows are in nearly every verdict of the strict problem: the
          // tally is of the inequalities (timeseries.csv lists both).
          if (list == &ik::TickDiagnostics::qp_conflict &&
              rows.rows[static_cast<std::size_t>(i)].side == ik::qp::QpSide::kEquality) {
            continue;
          }
          const std::string& row = name(rows.rows[static_cast<std::size_t>(i)]);
          if (std::find(seen.begin(), seen.end(), &row) != seen.end()) continue;
          seen.push_back(&row);
          ++ticks[row];
        }
      }
      std::vector<RunSummary::RowTally> tally;
      for (const auto& [row, count] : ticks) tally.push_back({row, count});
      std::stable_sort(tally.begin(), tally.end(),
                       [](const auto& a, const auto& b) { return a.ticks > b.ticks; });
      if (static_cast<int>(tally.size()) > RunSummary::kMaxListedRows) {
        tally.resize(RunSummary::kMaxListedRows);
      }
      return tally;
    };
    s.top_binding_rows = top(&ik::TickDiagnostics::qp_binding);
    s.top_violated_rows = top(&ik::TickDiagnostics::qp_violated);
    s.top_conflict_rows = top(&ik::TickDiagnostics::qp_conflict);
  }
  if (!r.ticks.empty()) {
    s.mean_m_normalised = sum_m / static_cast<double>(r.ticks.size());
    const ik::TickDiagnostics& last = r.ticks.back().diagnostics;
    s.final_m_normalised = last.m_normalised;
    s.final_position_error = last.position_error;
    s.final_orientation_error = last.orientation_error;
    s.goal_reached = last.position_error <= 1e-3 && last.orientation_error <= 1e-2;
  }
  return s;
}

std::string JoinRowNames(const ik::IkController& controller,
                         const ik::constraints::QpRowList& rows) {
  std::string out;
  for (int i = 0; i < rows.listed(); ++i) {
    if (i > 0) out += ';';
    out += controller.RowName(rows.rows[static_cast<std::size_t>(i)]);
  }
  if (rows.count > rows.listed())
    out += ";+" + std::to_string(rows.count - rows.listed()) + " more";
  return out;
}

void CsvField(std::string* out, const std::string& field) {
  bool quote = field.empty() ? false : (field.front() == ' ' || field.back() == ' ');
  for (const char c : field) {
    const auto u = static_cast<unsigned char>(c);
    if (c == ',' || c == '"' || c == '\r' || c == '\n' || u >= 0x80 || u < 0x20) quote = true;
  }
  if (!quote) {
    *out += field;
    return;
  }
  *out += '"';
  for (const char c : field) {
    if (c == '"') *out += '"';
    *out += c;
  }
  *out += '"';
}

namespace {

// Flushes `buffer` to `out` once it holds more than about 1 MiB, so that a long run's text is
// never held whole in memory.
void Drain(std::string* buffer, std::ostream& out, bool force = false) {
  if (force || buffer->size() > (std::size_t{1} << 20)) {
    out.write(buffer->data(), static_cast<std::streamsize>(buffer->size()));
    buffer->clear();
  }
}

}  // namespace

void WriteTimeseriesCsv(const Simulator& simulator, std::ostream& stream) {
  const SimulationResult& r = simulator.result();
  const ik::KinematicChain& chain = simulator.chain();
  const int n = chain.num_joints();
  std::string out;
  out += "t";
  for (const char* prefix : {"q_", "qdot_", "cmd_", "tau_"}) {
    for (int i = 0; i < n; ++i) {
      out += ',';
      CsvField(&out, prefix + chain.description().joints[i].name);
    }
  }
  out +=
      ",m,m_normalised,hand_x,hand_y,hand_z,hand_qw,hand_qx,hand_qy,hand_qz,ref_x,ref_y,ref_z,"
      "ref_qw,ref_qx,ref_qy,ref_qz,position_error,orientation_error,slack_norm,min_distance,"
      "dense_min_distance,joint_margin,self_distance,qp_status,first_status,fallback,iterations,"
      "collision_rows,qp_rows,qp_active,events,qp_binding,qp_violated,qp_conflict\n";
  for (const TickRecord& t : r.ticks) {
    const ik::TickDiagnostics& d = t.diagnostics;
    Number(&out, t.t);
    for (const ik::JointVector* v : {&t.q, &t.qdot, &t.command, &t.tau}) {
      for (int i = 0; i < n; ++i) {
        out += ',';
        Number(&out, (*v)[i]);
      }
    }
    const double values[] = {d.m,
                             d.m_normalised,
                             t.p_hand.x(),
                             t.p_hand.y(),
                             t.p_hand.z(),
                             t.R_hand.w(),
                             t.R_hand.x(),
                             t.R_hand.y(),
                             t.R_hand.z(),
                             t.p_ref.x(),
                             t.p_ref.y(),
                             t.p_ref.z(),
                             t.R_ref.w(),
                             t.R_ref.x(),
                             t.R_ref.y(),
                             t.R_ref.z(),
                             d.position_error,
                             d.orientation_error,
                             d.slack_norm,
                             t.min_distance,
                             t.dense_min_distance,
                             t.dense_min_joint_margin,
                             t.self_distance};
    for (double v : values) {
      out += ',';
      Number(&out, v);
    }
    out += ',';
    out += ik::qp::ToString(d.qp_status);
    out += ',';
    out += ik::qp::ToString(d.first_status);
    out += ',';
    out += ik::ToString(d.fallback);
    out += ',' + std::to_string(d.iterations) + ',' + std::to_string(d.collision_rows) + ',' +
           std::to_string(d.qp_rows) + ',' + std::to_string(d.active_constraints) + ',' +
           std::to_string(t.events);
    for (const ik::constraints::QpRowList* rows : {&d.qp_binding, &d.qp_violated, &d.qp_conflict}) {
      out += ',';
      CsvField(&out, JoinRowNames(simulator.controller(), *rows));
    }
    out += '\n';
    Drain(&out, stream);
  }
  Drain(&out, stream, true);
}

void WriteObstaclesCsv(const Simulator& simulator, std::ostream& stream) {
  const SimulationResult& r = simulator.result();
  std::vector<std::string> names;
  for (int o = 0; o < simulator.world().num_obstacles(); ++o) {
    std::string name;
    CsvField(&name, simulator.world().obstacle(o).name());
    names.push_back(std::move(name));
  }
  std::string out = "t,obstacle,name,x,y,z,distance\n";
  for (const TickRecord& t : r.ticks) {
    for (int j = 0; j < t.num_obstacles; ++j) {
      const ObstacleSample& s = t.obstacles[static_cast<std::size_t>(j)];
      Number(&out, t.t);
      out += ',' + std::to_string(s.index) + ',' + names[static_cast<std::size_t>(s.index)];
      for (double v : {s.p_BSo.x(), s.p_BSo.y(), s.p_BSo.z(), s.distance}) {
        out += ',';
        Number(&out, v);
      }
      out += '\n';
    }
    Drain(&out, stream);
  }
  Drain(&out, stream, true);
}

const char* ToString(JointLimitEvent::Kind kind) {
  return kind == JointLimitEvent::kEnteredZone ? "entered_zone" : "breach";
}

std::string JointEventsCsv(const Simulator& simulator) {
  const SimulationResult& r = simulator.result();
  std::string out = "t,event,joint,side,margin,commanded\n";
  for (const JointLimitEvent& e : r.joint_events) {
    Number(&out, e.t);
    out += ',';
    out += ToString(e.kind);
    out += ',';
    CsvField(&out, simulator.chain().description().joints[static_cast<std::size_t>(e.joint)].name);
    out += e.side < 0 ? ",lower," : ",upper,";
    Number(&out, e.margin);
    out += e.commanded ? ",1\n" : ",0\n";
  }
  return out;
}

std::string TimeseriesCsv(const Simulator& simulator) {
  std::ostringstream out;
  WriteTimeseriesCsv(simulator, out);
  return out.str();
}

std::string ObstaclesCsv(const Simulator& simulator) {
  std::ostringstream out;
  WriteObstaclesCsv(simulator, out);
  return out.str();
}

std::string SummaryJson(const RunSummary& s) {
  Json j;
  j.Field("scenario", s.scenario);
  j.Field("run", s.run);
  j.Field("title", s.title);
  j.Field("family", s.family);
  j.Field("plant", s.plant);
  j.Field("alpha", s.alpha);
  j.Field("epsilon", s.epsilon);
  j.Field("relaxed", s.relaxed);
  j.Field("obstacle_avoidance", s.obstacle_avoidance);
  j.Field("num_obstacles", s.num_obstacles);
  j.Field("ticks", s.ticks);
  j.Field("completed", s.completed);
  j.Field("failure", s.failure);
  j.Field("max_m_normalised", s.max_m_normalised);
  j.Field("mean_m_normalised", s.mean_m_normalised);
  j.Field("final_m_normalised", s.final_m_normalised);
  j.Field("min_m_normalised", s.min_m_normalised);
  j.Field("time_of_min_m", s.time_of_min_m);
  j.Field("time_to_0_8", s.time_to_0_8);
  j.Field("min_distance", s.min_distance);
  j.Field("min_distance_time", s.min_distance_time);
  j.Field("security_distance", s.security_distance);
  j.Field("distance_margin", s.distance_margin);
  j.Field("self_collision", s.self_collision);
  j.Field("min_self_distance", s.min_self_distance);
  j.Field("min_self_distance_time", s.min_self_distance_time);
  j.Field("min_self_pair", s.min_self_pair);
  j.Field("violation_samples", s.violation_samples);
  j.Field("max_position_error", s.max_position_error);
  j.Field("max_orientation_error", s.max_orientation_error);
  j.Field("final_position_error", s.final_position_error);
  j.Field("final_orientation_error", s.final_orientation_error);
  j.Field("goal_reached", s.goal_reached);
  j.Field("max_path_deviation", s.max_path_deviation);
  j.Field("max_slack_norm", s.max_slack_norm);
  j.Field("min_joint_margin", s.min_joint_margin);
  j.Field("joint_zone_entries", s.joint_zone_entries);
  j.Field("joint_limit_breaches", s.joint_limit_breaches);
  j.Field("commanded_joint_breaches", s.commanded_joint_breaches);
  j.Field("max_joint_breach", s.max_joint_breach);
  {
    std::string events = "[";
    for (std::size_t i = 0; i < s.joint_events.size(); ++i) {
      const RunSummary::JointEvent& e = s.joint_events[i];
      events += i == 0 ? "\n    {\"t\": " : ",\n    {\"t\": ";
      Number(&events, e.t);
      events += ", \"event\": ";
      JsonString(&events, e.kind);
      events += ", \"joint\": ";
      JsonString(&events, e.joint);
      events += e.side < 0 ? ", \"side\": \"lower\", \"margin\": "
                           : ", \"side\": \"upper\", \"margin\": ";
      Number(&events, e.margin);
      events += e.commanded ? ", \"commanded\": true}" : ", \"commanded\": false}";
    }
    events += s.joint_events.empty() ? "]" : "\n  ]";
    j.Raw("joint_events", events);
  }
  j.Field("infeasible_ticks", s.infeasible_ticks);
  j.Field("fallback_ticks", s.fallback_ticks);
  j.Field("relaxed_fallbacks", s.relaxed_fallbacks);
  j.Field("soft_fallbacks", s.soft_fallbacks);
  j.Field("safe_stops", s.safe_stops);
  j.Field("unreported_fallbacks", s.unreported_fallbacks);
  j.Field("check_failures", s.check_failures);
  j.Field("non_finite_values", s.non_finite_values);
  j.Field("fault_ticks", s.fault_ticks);
  j.Field("held_ticks", s.held_ticks);
  j.Field("loop_safe_stops", s.loop_safe_stops);
  j.Field("max_joint_acceleration", s.max_joint_acceleration);
  j.Field("max_joint_jerk", s.max_joint_jerk);
  j.Field("max_joint_speed_ratio", s.max_joint_speed_ratio);
  j.Field("max_iterations", s.max_iterations);
  // The QP block (issue 16 item 5).
  j.Field("qp_median_iterations", s.qp.median_iterations);
  j.Field("qp_p99_iterations", s.qp.p99_iterations);
  j.Field("qp_median_rows", s.qp.median_rows);
  j.Field("qp_max_rows", s.qp.max_rows);
  j.Field("qp_median_active", s.qp.median_active);
  j.Field("qp_max_active", s.qp.max_active);
  // The named rows most often binding, violated and in an infeasibility verdict.
  auto rows = [&j](const char* key, const std::vector<RunSummary::RowTally>& tally) {
    std::string text = "[";
    for (std::size_t i = 0; i < tally.size(); ++i) {
      text += i == 0 ? "\n    {\"row\": " : ",\n    {\"row\": ";
      JsonString(&text, tally[i].row);
      text += ", \"ticks\": " + std::to_string(tally[i].ticks) + "}";
    }
    text += tally.empty() ? "]" : "\n  ]";
    j.Raw(key, text);
  };
  rows("qp_binding_rows", s.top_binding_rows);
  rows("qp_violated_rows", s.top_violated_rows);
  rows("qp_conflict_rows", s.top_conflict_rows);
  return j.Finish();
}

std::string TimingCsv(const SimulationResult& r) {
  std::string out = "t";
  for (const TickPhase& phase : kTickPhases) {
    out += ',';
    out += phase.name;
    out += "_us";
  }
  out += '\n';
  for (std::size_t k = 0; k < r.timing.size(); ++k) {
    const TickTiming& t = r.timing[k];
    Number(&out, r.ticks[k].t);
    for (const TickPhase& phase : kTickPhases) {
      out += ',';
      Number(&out, t.*phase.field * 1e6);
    }
    out += '\n';
  }
  return out;
}

std::array<TimeStats, kTickPhases.size()> PhaseStats(const SimulationResult& r) {
  std::array<TimeStats, kTickPhases.size()> stats;
  std::vector<double> v;
  v.reserve(r.timing.size());
  for (std::size_t p = 0; p < kTickPhases.size(); ++p) {
    v.clear();
    for (const TickTiming& t : r.timing) v.push_back(t.*kTickPhases[p].field);
    stats[p] = Stats(v);
  }
  return stats;
}

std::string TimingJson(const SimulationResult& r) {
  Json j;
  const std::array<TimeStats, kTickPhases.size()> stats = PhaseStats(r);
  for (std::size_t p = 0; p < kTickPhases.size(); ++p) {
    const TimeStats& s = stats[p];
    const std::string base(kTickPhases[p].name);
    j.Field((base + "_median_us").c_str(), s.median * 1e6);
    j.Field((base + "_p99_us").c_str(), s.p99 * 1e6);
    j.Field((base + "_max_us").c_str(), s.max * 1e6);
    j.Field((base + "_p99_over_median").c_str(), s.median > 0.0 ? s.p99 / s.median : 0.0);
  }
  double total = 0.0;
  for (const TickTiming& t : r.timing) total += t.tick_s;
  j.Field("total_s", total);
  return j.Finish();
}

}  // namespace reflex::engine
