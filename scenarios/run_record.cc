#include "scenarios/run_record.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include <yaml-cpp/yaml.h>

#include "ik/errors.h"
#include "scenarios/cli_util.h"
#include "scenarios/scenario_loader.h"
#include "scenarios/suite_report.h"
#include "world/atomic_file.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

constexpr int kRecordVersion = 1;

// The RunSummary fields written and read by name (all but time_to_0_8, joint_events and qp).
// clang-format off
#define REFLEX_SUMMARY_FIELDS(X)                                                              \
  X(scenario) X(run) X(title) X(family) X(plant) X(alpha) X(epsilon) X(relaxed)               \
  X(obstacle_avoidance) X(num_obstacles) X(ticks) X(completed) X(failure)                     \
  X(max_m_normalised) X(mean_m_normalised) X(final_m_normalised) X(min_m_normalised)          \
  X(time_of_min_m) X(min_distance) X(min_distance_time) X(security_distance)                  \
  X(distance_margin) X(self_collision) X(min_self_distance) X(min_self_distance_time)         \
  X(min_self_pair) X(violation_samples) X(max_position_error) X(final_position_error)         \
  X(final_orientation_error) X(max_orientation_error) X(max_path_deviation) X(max_slack_norm) \
  X(min_joint_margin) X(joint_zone_entries) X(joint_limit_breaches)                           \
  X(commanded_joint_breaches) X(max_joint_breach) X(goal_reached) X(infeasible_ticks)         \
  X(fallback_ticks) X(relaxed_fallbacks) X(soft_fallbacks) X(safe_stops)                      \
  X(unreported_fallbacks) X(check_failures) X(non_finite_values) X(fault_ticks)               \
  X(held_ticks) X(loop_safe_stops) X(max_joint_acceleration) X(max_joint_jerk)                \
  X(max_joint_speed_ratio) X(max_iterations)
// clang-format on

#define REFLEX_QP_FIELDS(X) \
  X(median_iterations) X(p99_iterations) X(median_rows) X(max_rows) X(median_active) X(max_active)

void Stats(YAML::Emitter& e, const char* key, const engine::TimeStats& t) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << t.median << t.p99 << t.max
    << YAML::EndSeq;
}

template <typename T, typename F>
void Column(YAML::Emitter& e, const char* key, const std::vector<T>& v, F value) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const T& x : v) e << value(x);
  e << YAML::EndSeq;
}

Outcome OutcomeFrom(const std::string& text, const std::string& where) {
  for (Outcome o : {Outcome::kCompleted, Outcome::kStoppedSafely, Outcome::kFailed}) {
    if (text == ToString(o)) return o;
  }
  throw InputError(where + ": error: outcome '" + text +
                   "' (expected completed, stopped safely or failed)");
}

// The fields of one record file, without the scenario (loaded from its file afterwards).
struct Record {
  RunOutcome outcome;
  std::string scenario_file, scenario_hash, scenario, run;
  fs::path file;
};

Record ReadRecord(const fs::path& file) {
  const std::string where = file.string();
  Record r;
  r.file = file;
  try {
    const YAML::Node n = YAML::LoadFile(where);
    if (!n.IsMap() || !n["reflex_run_record"] ||
        n["reflex_run_record"].as<int>() != kRecordVersion) {
      throw InputError(where + ": error: not a version " + std::to_string(kRecordVersion) +
                       " run record (expected `reflex_run_record: 1`); make the run again with "
                       "this reflex");
    }
    r.scenario_file = n["scenario_file"].as<std::string>();
    r.scenario_hash = n["scenario_hash"].as<std::string>();
    r.scenario = n["scenario"].as<std::string>();
    r.run = n["run"].as<std::string>();
    RunOutcome& o = r.outcome;
    o.outcome = OutcomeFrom(n["outcome"].as<std::string>(), where);
    o.ok = o.outcome != Outcome::kFailed;
    o.reason = n["reason"].as<std::string>();
    if (!o.ok) o.error = o.reason;
    o.wall_s = n["wall_s"].as<double>();
    o.video = n["video"].as<std::string>();
    for (const YAML::Node& x : n["notes"]) o.notes.push_back(x.as<std::string>());
    for (const YAML::Node& x : n["plots"]) o.plots.push_back(x.as<std::string>());
    for (const YAML::Node& x : n["frames"]) {
      o.frames.push_back(
          {x["name"].as<std::string>(), x["what"].as<std::string>(), x["tick"].as<int>()});
    }
    auto stats = [&](const YAML::Node& v) {
      return engine::TimeStats{v[0].as<double>(), v[1].as<double>(), v[2].as<double>()};
    };
    o.tick = stats(n["tick"]);
    o.solve = stats(n["solve"]);
    const YAML::Node phases = n["phases"];
    for (std::size_t p = 0; p < engine::kTickPhases.size(); ++p) {
      o.phases[p] = stats(phases[engine::kTickPhases[p].name]);
    }
    const YAML::Node s = n["summary"];
    engine::RunSummary& m = o.summary;
#define REFLEX_READ(f) m.f = s[#f].as<decltype(m.f)>();
    REFLEX_SUMMARY_FIELDS(REFLEX_READ)
#undef REFLEX_READ
#define REFLEX_READ_QP(f) m.qp.f = s["qp"][#f].as<double>();
    REFLEX_QP_FIELDS(REFLEX_READ_QP)
#undef REFLEX_READ_QP
    if (s["time_to_0_8"] && !s["time_to_0_8"].IsNull()) {
      m.time_to_0_8 = s["time_to_0_8"].as<double>();
    }
    for (const YAML::Node& x : s["joint_events"]) {
      m.joint_events.push_back({x["t"].as<double>(), x["kind"].as<std::string>(),
                                x["joint"].as<std::string>(), x["side"].as<int>(),
                                x["margin"].as<double>(), x["commanded"].as<bool>()});
    }
    if (const YAML::Node c = n["series"]; c && !c.IsNull()) {
      auto series = std::make_shared<RunSeries>();
      auto doubles = [&](const char* key) { return c[key].as<std::vector<double>>(); };
      series->t = doubles("t");
      series->m_normalised = doubles("m_normalised");
      series->min_distance = doubles("min_distance");
      series->position_error = doubles("position_error");
      series->orientation_error = doubles("orientation_error");
      series->slack_norm = doubles("slack_norm");
      const std::size_t ticks = series->t.size();
      std::vector<double> hand[3], ref[3];
      const char* axes[] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        hand[a] = doubles((std::string("hand_") + axes[a]).c_str());
        ref[a] = doubles((std::string("ref_") + axes[a]).c_str());
      }
      const std::vector<double> margin = doubles("limit_margin");
      const std::vector<int> joint = c["limit_joint"].as<std::vector<int>>();
      const std::vector<int> side = c["limit_side"].as<std::vector<int>>();
      for (const std::vector<double>* v : std::initializer_list<const std::vector<double>*>{
               &series->m_normalised, &series->min_distance, &series->position_error,
               &series->orientation_error, &series->slack_norm, &hand[0], &hand[1], &hand[2],
               &ref[0], &ref[1], &ref[2], &margin}) {
        if (v->size() != ticks) {
          throw InputError(where + ": error: the series' columns differ in length (expected " +
                           std::to_string(ticks) + " values each)");
        }
      }
      if (joint.size() != ticks || side.size() != ticks) {
        throw InputError(where + ": error: the series' columns differ in length");
      }
      for (std::size_t k = 0; k < ticks; ++k) {
        series->p_hand.emplace_back(hand[0][k], hand[1][k], hand[2][k]);
        series->p_ref.emplace_back(ref[0][k], ref[1][k], ref[2][k]);
        series->nearest_limit.push_back({margin[k], joint[k], side[k]});
      }
      series->joints = c["joints"].as<std::vector<std::string>>();
      o.series = series;
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(where + ": error: malformed run record (" + e.what() +
                     "); make the run again with this reflex");
  }
  return r;
}

}  // namespace

std::string FileHash(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "";
  std::uint64_t h = 14695981039346656037ull;
  char buf[65536];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string RunRecordYaml(const RunOutcome& o) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  std::error_code ec;
  const fs::path source = fs::absolute(o.scenario.source, ec).lexically_normal();
  e << YAML::BeginMap;
  e << YAML::Key << "reflex_run_record" << YAML::Value << kRecordVersion;
  e << YAML::Key << "scenario_file" << YAML::Value << source.string();
  e << YAML::Key << "scenario_hash" << YAML::Value << FileHash(o.scenario.source);
  e << YAML::Key << "scenario" << YAML::Value << o.scenario.name;
  e << YAML::Key << "run" << YAML::Value << o.scenario.run;
  e << YAML::Key << "outcome" << YAML::Value << ToString(o.outcome);
  e << YAML::Key << "reason" << YAML::Value << YAML::DoubleQuoted << o.reason;
  e << YAML::Key << "wall_s" << YAML::Value << o.wall_s;
  e << YAML::Key << "video" << YAML::Value << YAML::DoubleQuoted << o.video;
  e << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
  for (const std::string& note : o.notes) e << YAML::DoubleQuoted << note;
  e << YAML::EndSeq;
  e << YAML::Key << "plots" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const std::string& p : o.plots) e << p;
  e << YAML::EndSeq;
  e << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const Frame& f : o.frames) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << f.name << YAML::Key
      << "what" << YAML::Value << YAML::DoubleQuoted << f.what << YAML::Key << "tick" << YAML::Value
      << f.tick << YAML::EndMap;
  }
  e << YAML::EndSeq;
  Stats(e, "tick", o.tick);
  Stats(e, "solve", o.solve);
  e << YAML::Key << "phases" << YAML::Value << YAML::BeginMap;
  for (std::size_t p = 0; p < engine::kTickPhases.size(); ++p) {
    Stats(e, engine::kTickPhases[p].name, o.phases[p]);
  }
  e << YAML::EndMap;
  const engine::RunSummary& s = o.summary;
  e << YAML::Key << "summary" << YAML::Value << YAML::BeginMap;
#define REFLEX_WRITE(f) e << YAML::Key << #f << YAML::Value << s.f;
  REFLEX_SUMMARY_FIELDS(REFLEX_WRITE)
#undef REFLEX_WRITE
  e << YAML::Key << "time_to_0_8" << YAML::Value;
  if (s.time_to_0_8) {
    e << *s.time_to_0_8;
  } else {
    e << YAML::Null;
  }
  e << YAML::Key << "qp" << YAML::Value << YAML::Flow << YAML::BeginMap;
#define REFLEX_WRITE_QP(f) e << YAML::Key << #f << YAML::Value << s.qp.f;
  REFLEX_QP_FIELDS(REFLEX_WRITE_QP)
#undef REFLEX_WRITE_QP
  e << YAML::EndMap;
  e << YAML::Key << "joint_events" << YAML::Value << YAML::BeginSeq;
  for (const engine::RunSummary::JointEvent& j : s.joint_events) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "t" << YAML::Value << j.t << YAML::Key
      << "kind" << YAML::Value << j.kind << YAML::Key << "joint" << YAML::Value << j.joint
      << YAML::Key << "side" << YAML::Value << j.side << YAML::Key << "margin" << YAML::Value
      << j.margin << YAML::Key << "commanded" << YAML::Value << j.commanded << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  e << YAML::Key << "series" << YAML::Value;
  if (o.series) {
    const RunSeries& r = *o.series;
    const auto same = [](double x) { return x; };
    e << YAML::BeginMap;
    Column(e, "t", r.t, same);
    Column(e, "m_normalised", r.m_normalised, same);
    Column(e, "min_distance", r.min_distance, same);
    Column(e, "position_error", r.position_error, same);
    Column(e, "orientation_error", r.orientation_error, same);
    Column(e, "slack_norm", r.slack_norm, same);
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      Column(e, (std::string("hand_") + axes[a]).c_str(), r.p_hand,
             [a](const Eigen::Vector3d& v) { return v[a]; });
    }
    for (int a = 0; a < 3; ++a) {
      Column(e, (std::string("ref_") + axes[a]).c_str(), r.p_ref,
             [a](const Eigen::Vector3d& v) { return v[a]; });
    }
    Column(e, "limit_margin", r.nearest_limit,
           [](const RunSeries::NearestLimit& l) { return l.margin; });
    Column(e, "limit_joint", r.nearest_limit,
           [](const RunSeries::NearestLimit& l) { return l.joint; });
    Column(e, "limit_side", r.nearest_limit,
           [](const RunSeries::NearestLimit& l) { return l.side; });
    e << YAML::Key << "joints" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& j : r.joints) e << j;
    e << YAML::EndSeq << YAML::EndMap;
  } else {
    e << YAML::Null;
  }
  e << YAML::EndMap;
  if (!e.good()) throw std::runtime_error("run record: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

std::vector<RunOutcome> ReadRunFolders(const std::vector<fs::path>& dirs) {
  std::vector<Record> records;
  for (const fs::path& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      throw InputError(dir.string() +
                       ": error: not a folder (expected an output folder of `reflex run`)");
    }
    std::vector<fs::path> found;
    for (fs::directory_iterator s(dir, ec), end; !ec && s != end; s.increment(ec)) {
      const std::string name = s->path().filename().string();
      if (name.empty() || name[0] == '.' || !s->is_directory()) continue;
      std::error_code ec2;
      for (fs::directory_iterator r(s->path(), ec2); !ec2 && r != end; r.increment(ec2)) {
        const std::string run = r->path().filename().string();
        if (run.empty() || run[0] == '.' || !r->is_directory()) continue;
        if (fs::exists(r->path() / kRunRecord)) found.push_back(r->path() / kRunRecord);
      }
    }
    if (found.empty()) {
      throw InputError(dir.string() + ": error: no run folder with a " + kRunRecord +
                       " (expected DIR/<scenario>/<run>/" + kRunRecord +
                       ", as `reflex run --out DIR` writes)");
    }
    std::sort(found.begin(), found.end());
    for (const fs::path& f : found) records.push_back(ReadRecord(f));
  }
  // Each scenario file once: loaded, checked against its hash, its expansion indexed.
  struct Loaded {
    std::vector<engine::Scenario> runs;
    std::map<std::pair<std::string, std::string>, std::size_t> index;
  };
  std::map<std::string, Loaded> files;
  std::map<std::pair<std::string, std::string>, fs::path> seen;
  std::vector<std::pair<std::pair<std::string, std::size_t>, RunOutcome>> ordered;
  for (Record& r : records) {
    const std::string where = r.file.string();
    if (const auto [it, fresh] = seen.emplace(std::make_pair(r.scenario, r.run), r.file); !fresh) {
      throw InputError(where + ": error: the run " + r.scenario + " / " + r.run + " is also in " +
                       it->second.string() +
                       "; give each run once (e.g. the folders of different shards)");
    }
    if (!files.count(r.scenario_file)) {
      if (!fs::exists(r.scenario_file)) {
        throw InputError(where + ": error: its scenario file " + r.scenario_file +
                         " does not exist here; run `reflex report` where the scenario files "
                         "are at the same place");
      }
      Loaded l;
      l.runs = scenarios::LoadScenarioFile(r.scenario_file);
      for (std::size_t i = 0; i < l.runs.size(); ++i) {
        l.index[{l.runs[i].name, l.runs[i].run}] = i;
      }
      files.emplace(r.scenario_file, std::move(l));
    }
    if (FileHash(r.scenario_file) != r.scenario_hash) {
      throw InputError(where + ": error: the scenario file " + r.scenario_file +
                       " has changed since the run was made; run it again, or restore the file");
    }
    const Loaded& l = files.at(r.scenario_file);
    const auto at = l.index.find({r.scenario, r.run});
    if (at == l.index.end()) {
      throw InputError(where + ": error: " + r.scenario_file + " has no run " + r.scenario + " / " +
                       r.run);
    }
    r.outcome.scenario = l.runs[at->second];
    r.outcome.dir = r.file.parent_path();
    ordered.push_back({{r.scenario_file, at->second}, std::move(r.outcome)});
  }
  std::stable_sort(ordered.begin(), ordered.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<RunOutcome> out;
  out.reserve(ordered.size());
  for (auto& [key, o] : ordered) out.push_back(std::move(o));
  return out;
}

int MergeReport(const std::vector<fs::path>& dirs, const fs::path& out, bool images, bool plots,
                bool quiet) {
  const auto start = std::chrono::steady_clock::now();
  if (dirs.empty()) throw InputError("report: give at least one output folder (see --help)");
  std::vector<RunOutcome> all = ReadRunFolders(dirs);
  try {
    scenarios::PrepareOutputDir(out);
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  // Copy the runs that live elsewhere: each into a hidden folder, then renamed over its place.
  std::error_code ec;
  for (RunOutcome& o : all) {
    const fs::path target = RunFolder(out, o.scenario);
    if (fs::weakly_canonical(o.dir, ec) == fs::weakly_canonical(target, ec)) continue;
    const fs::path partial =
        target.parent_path() / ("." + o.scenario.run + ".partial-" + std::to_string(::getpid()));
    try {
      fs::create_directories(target.parent_path());
      fs::remove_all(partial);
      world::CopyTree(o.dir, partial);
      fs::remove_all(target);
      fs::rename(partial, target);
    } catch (const std::exception& e) {
      std::error_code ignored;
      fs::remove_all(partial, ignored);
      throw OutputError(target.string() + ": error: cannot copy the run folder " + o.dir.string() +
                        " here (" + e.what() + ")");
    }
    o.dir = target;
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  try {
    WriteSuiteReport(all, out, elapsed, images, plots, static_cast<int>(dirs.size()));
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  int failed = 0;
  for (const RunOutcome& o : all) failed += o.outcome == Outcome::kFailed;
  if (!quiet) {
    std::printf("reflex: merged %zu runs from %zu folder%s (%d failed); wrote %s and %s\n",
                all.size(), dirs.size(), dirs.size() == 1 ? "" : "s", failed,
                (out / "summary.md").string().c_str(), (out / "report.html").string().c_str());
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace reflex::scenarios
