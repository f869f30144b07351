#include "scenarios/runner.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "engine/qp_file.h"
#include "ik/errors.h"
#include "render/plot.h"
#include "render/png_writer.h"
#include "scenarios/run_record.h"
#include "scenarios/video_encoder.h"
#include "world/atomic_file.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;
using render::PlotLine;
using render::PlotSeries;
using render::PlotSpec;
using render::PlotStyle;

std::vector<double> Column(const engine::SimulationResult& r,
                           const std::function<double(const engine::TickRecord&)>& f) {
  std::vector<double> v;
  v.reserve(r.ticks.size());
  for (const engine::TickRecord& t : r.ticks) v.push_back(f(t));
  return v;
}

std::vector<double> Times(const engine::SimulationResult& r) {
  return Column(r, [](const engine::TickRecord& t) { return t.t; });
}

PlotSeries Series(std::string label, std::vector<double> x, std::vector<double> y) {
  PlotSeries s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

PlotLine Line(double value, std::string label, PlotStyle style) {
  PlotLine l;
  l.value = value;
  l.label = std::move(label);
  l.style = style;
  return l;
}

std::string RunLabel(const engine::Scenario& s) { return s.name + " / " + s.run; }

// Vertical marks at the joint-limit events (engine::JointLimitEvent) of joint `joint`, or of every
// joint (-1): "<joint> at limit (< ρ_i rad)" (orange, dotted) where a joint enters its limit zone
// (within the joint damper's influence distance ρ_i of a limit), "<joint> beyond limit" (red,
// solid) where a breach starts. At most kMaxMarks of each kind, so that a
// joint that chatters at its limit does not hide the plot; the counts are in summary.json.
void AddJointEventLines(const engine::Simulator& sim, int joint, std::vector<PlotLine>* lines) {
  constexpr int kMaxMarks = 8;
  int zone = 0, breach = 0;
  for (const engine::JointLimitEvent& e : sim.result().joint_events) {
    if (joint >= 0 && e.joint != joint) continue;
    const bool entered = e.kind == engine::JointLimitEvent::kEnteredZone;
    if ((entered ? zone : breach) >= kMaxMarks) continue;
    ++(entered ? zone : breach);
    const std::string& name =
        sim.chain().description().joints[static_cast<std::size_t>(e.joint)].name;
    std::string label = joint >= 0 ? std::string(e.side < 0 ? "lower" : "upper") : name;
    if (entered) {
      char text[48];
      std::snprintf(text, sizeof(text), " at limit (< %.2g rad)",
                    sim.controller().options().joint_damper.influence);
      label += text;
    } else {
      label += " beyond limit";
    }
    lines->push_back({e.t, label, true, entered ? PlotStyle::kDotted : PlotStyle::kSolid,
                      entered ? render::PlotColor(0.9, 0.5, 0.0) : render::PlotColor(0.8, 0.1, 0.1),
                      1.2});
  }
}

// Writes a file through `<path>.tmp.<pid>` and a rename, streaming it (world/atomic_file.h
// holds a whole string; a long run's time series need not be held twice).
void WriteStreamAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path temp = path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::error_code ignored;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (out) write(out);
    out.flush();
    if (!out) {
      fs::remove(temp, ignored);
      throw InputError(path.string() +
                       ": error: cannot write the file (is the folder writable? choose another "
                       "output folder)");
    }
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ignored);
    throw InputError(path.string() + ": error: cannot replace the file: " + ec.message());
  }
}

static_assert(kSeriesBytesPerTick == 112, "update RunSeries' comment and README's Bounded memory");

// What the suite keeps of a run (RunSeries).
std::shared_ptr<const RunSeries> KeepSeries(const engine::Simulator& sim) {
  const engine::SimulationResult& r = sim.result();
  const ik::KinematicChain& chain = sim.chain();
  const auto& lo = chain.lower_limits();
  const auto& hi = chain.upper_limits();
  auto series = std::make_shared<RunSeries>();
  const std::size_t n = r.ticks.size();
  series->t.reserve(n);
  series->m_normalised.reserve(n);
  series->min_distance.reserve(n);
  series->position_error.reserve(n);
  series->orientation_error.reserve(n);
  series->slack_norm.reserve(n);
  series->p_hand.reserve(n);
  series->p_ref.reserve(n);
  series->nearest_limit.reserve(n);
  for (const auto& joint : chain.description().joints) series->joints.push_back(joint.name);
  for (const engine::TickRecord& k : r.ticks) {
    series->t.push_back(k.t);
    series->m_normalised.push_back(k.diagnostics.m_normalised);
    series->min_distance.push_back(k.min_distance);
    series->position_error.push_back(k.diagnostics.position_error);
    series->orientation_error.push_back(k.diagnostics.orientation_error);
    series->slack_norm.push_back(k.diagnostics.slack_norm);
    series->p_hand.push_back(k.p_hand);
    series->p_ref.push_back(k.p_ref);
    RunSeries::NearestLimit nearest;
    nearest.margin = std::numeric_limits<double>::infinity();
    for (int i = 0; i < chain.num_joints(); ++i) {  // ties: the lower index, lower side first
      if (k.q[i] - lo[i] < nearest.margin) nearest = {k.q[i] - lo[i], i, -1};
      if (hi[i] - k.q[i] < nearest.margin) nearest = {hi[i] - k.q[i], i, +1};
    }
    series->nearest_limit.push_back(nearest);
  }
  return series;
}

void WritePlots(const engine::Simulator& sim, const fs::path& dir, std::vector<std::string>* out) {
  const engine::SimulationResult& r = sim.result();
  const engine::Scenario& sc = sim.scenario();
  const std::vector<double> t = Times(r);
  const ik::ControllerOptions& c = sim.controller().options();
  auto save = [&](const PlotSpec& spec, const std::string& stem) {
    render::WritePlot(spec, dir / (stem + ".png"), dir / (stem + ".svg"));
    out->push_back(stem);
  };

  PlotSpec m;
  m.title = "Normalised manipulability — " + RunLabel(sc);
  m.x_label = "t / s";
  m.y_label = "m / m_max";
  m.series.push_back(Series("m / m_max", t, Column(r, [](const engine::TickRecord& k) {
                              return k.diagnostics.m_normalised;
                            })));
  m.lines.push_back(Line(0.8, "0.8", PlotStyle::kDotted));
  AddJointEventLines(sim, -1, &m.lines);
  save(m, "manipulability");

  if (!sc.obstacles.empty()) {
    PlotSpec d;
    d.title = "Distance to the obstacles — " + RunLabel(sc);
    d.x_label = "t / s";
    d.y_label = "distance / m";
    // One curve per obstacle while every obstacle has a slot at every tick (slot o is obstacle
    // o then); beyond kMaxRecordedObstacles the records hold the nearest ones only, so the plot
    // shows the nearest distance of all.
    if (static_cast<int>(sc.obstacles.size()) <= engine::kMaxRecordedObstacles) {
      for (int o = 0; o < static_cast<int>(sc.obstacles.size()); ++o) {
        d.series.push_back(Series(
            sim.world().obstacle(o).name(), t,
            Column(r, [o](const engine::TickRecord& k) { return k.obstacles[o].distance; })));
      }
    } else {
      d.series.push_back(Series("nearest obstacle", t, Column(r, [](const engine::TickRecord& k) {
                                  return k.min_distance;
                                })));
    }
    d.series.push_back({"dense check (min per tick)", t,
                        Column(r,
                               [](const engine::TickRecord& k) {
                                 return std::isfinite(k.dense_min_distance)
                                            ? k.dense_min_distance
                                            : std::numeric_limits<double>::quiet_NaN();
                               }),
                        render::PlotColor(0.3, 0.3, 0.3), PlotStyle::kDotted, 1.2});
    d.lines.push_back(
        {c.security_distance, "d_s", false, PlotStyle::kDashed, render::PlotColor(0.8, 0.1, 0.1)});
    d.lines.push_back(
        {c.influence_distance, "d_i", false, PlotStyle::kDashed, render::PlotColor(0.2, 0.5, 0.2)});
    double top = 0.0;
    for (const auto& s : d.series) {
      for (double v : s.y) {
        if (std::isfinite(v)) top = std::max(top, v);
      }
    }
    d.y_range = std::make_pair(std::min(0.0, r.min_distance - 0.01),
                               std::max(top, c.influence_distance) * 1.05 + 1e-3);
    save(d, "distance");
  }

  // With self-collision rows, or without them when the arm came within d_s of its own body.
  if (sc.self_collision || r.min_self_distance < c.security_distance) {
    PlotSpec d;
    d.title = std::string("Distance to the robot's own bodies, ") +
              (sc.self_collision ? "with" : "without") + " self-collision rows — " + RunLabel(sc);
    d.x_label = "t / s";
    d.y_label = "distance / m";
    d.series.push_back(
        Series("arm to torso, head, other arm", t, Column(r, [](const engine::TickRecord& k) {
                 return std::isfinite(k.self_distance) ? k.self_distance
                                                       : std::numeric_limits<double>::quiet_NaN();
               })));
    d.lines.push_back(
        {c.security_distance, "d_s", false, PlotStyle::kDashed, render::PlotColor(0.8, 0.1, 0.1)});
    d.lines.push_back(
        {c.influence_distance, "d_i", false, PlotStyle::kDashed, render::PlotColor(0.2, 0.5, 0.2)});
    save(d, "self_distance");
  }

  render::PlotGrid path;
  path.title = "Hand path: reference and computed — " + RunLabel(sc);
  path.rows = 1;
  path.cols = 3;
  const char* axes[3][2] = {{"x", "y"}, {"x", "z"}, {"y", "z"}};
  const int index[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int p = 0; p < 3; ++p) {
    PlotSpec s;
    s.x_label = std::string(axes[p][0]) + " / m";
    s.y_label = std::string(axes[p][1]) + " / m";
    s.equal_aspect = true;
    const int a = index[p][0], b = index[p][1];
    s.series.push_back({"reference",
                        Column(r, [a](const engine::TickRecord& k) { return k.p_ref[a]; }),
                        Column(r, [b](const engine::TickRecord& k) { return k.p_ref[b]; }),
                        render::PlotColor(0.1, 0.35, 0.95), PlotStyle::kDashed, 2.0});
    s.series.push_back({"computed",
                        Column(r, [a](const engine::TickRecord& k) { return k.p_hand[a]; }),
                        Column(r, [b](const engine::TickRecord& k) { return k.p_hand[b]; }),
                        render::PlotColor(0.9, 0.2, 0.5), PlotStyle::kSolid, 1.5});
    path.panels.push_back(s);
  }
  render::WritePlotGrid(path, dir / "path.png", dir / "path.svg", 1500, 560);
  out->push_back("path");

  render::PlotGrid joints;
  joints.title = "Joint angles and their limits — " + RunLabel(sc);
  const int n = sim.chain().num_joints();
  joints.rows = 2;
  joints.cols = (n + 1) / 2;
  for (int i = 0; i < n; ++i) {
    PlotSpec s;
    s.title = sim.chain().description().joints[i].name;
    s.x_label = "t / s";
    s.y_label = "q / rad";
    s.legend = render::LegendPosition::kNone;
    s.series.push_back(
        Series("q", t, Column(r, [i](const engine::TickRecord& k) { return k.q[i]; })));
    s.lines.push_back({sim.chain().lower_limits()[i], "min", false, PlotStyle::kDashed,
                       render::PlotColor(0.8, 0.1, 0.1)});
    s.lines.push_back({sim.chain().upper_limits()[i], "max", false, PlotStyle::kDashed,
                       render::PlotColor(0.8, 0.1, 0.1)});
    AddJointEventLines(sim, i, &s.lines);
    joints.panels.push_back(s);
  }
  render::WritePlotGrid(joints, dir / "joints.png", dir / "joints.svg", 1600, 800);
  out->push_back("joints");

  render::PlotGrid solver;
  solver.title = "Slack and QP solve time — " + RunLabel(sc);
  solver.rows = 1;
  solver.cols = 2;
  PlotSpec slack;
  slack.x_label = "t / s";
  slack.y_label = "|δ| (m/s, rad/s)";
  slack.legend = render::LegendPosition::kNone;
  slack.series.push_back(Series(
      "|δ|", t, Column(r, [](const engine::TickRecord& k) { return k.diagnostics.slack_norm; })));
  PlotSpec solve;
  solve.x_label = "t / s";
  solve.y_label = "QP solve time / µs";
  solve.legend = render::LegendPosition::kNone;
  std::vector<double> us;
  us.reserve(r.timing.size());
  for (const engine::TickTiming& k : r.timing) us.push_back(k.solve_s * 1e6);
  solve.series.push_back({"solve", t, us, std::nullopt, PlotStyle::kMarkers, 0.6});
  solver.panels = {slack, solve};
  render::WritePlotGrid(solver, dir / "solver.png", dir / "solver.svg", 1500, 520);
  out->push_back("solver");
}

void WriteFrames(render::Renderer* renderer, const engine::Simulator& sim, const fs::path& dir,
                 std::vector<Frame>* frames) {
  const engine::OutputSpec& o = sim.scenario().output;
  for (const Frame& f : KeyFrames(sim)) {
    const render::Image image =
        RenderTick(renderer, sim, f.tick, o.width, o.height, Caption(sim, f.tick));
    render::WritePng((dir / (f.name + ".png")).string(), image);
    frames->push_back(f);
  }
  if (o.film_strip > 0) {
    std::vector<render::Image> strip;
    const int last = static_cast<int>(sim.result().ticks.size()) - 1;
    const int w = std::max(16, o.width / 2), h = std::max(16, o.height / 2);
    for (int i = 0; i < o.film_strip; ++i) {
      const int k = o.film_strip == 1 ? last : last * i / (o.film_strip - 1);
      char caption[64];
      std::snprintf(caption, sizeof(caption), "t = %.2f s", sim.result().ticks[k].t);
      strip.push_back(RenderTick(renderer, sim, k, w, h, caption));
    }
    render::WritePng((dir / "film_strip.png").string(), SideBySide(strip, 4));
    frames->push_back({"film_strip", "film strip", 0});
  }
}

// The number of video frames of a run whose last tick is at `last_t`: one every 1 / fps seconds
// from t = 0 up to and including last_t (1e-9 s of slack for the rounding of the tick times).
int VideoFrameCount(double last_t, double fps) {
  return static_cast<int>(std::floor(last_t * fps + 1e-9)) + 1;
}

// video.mp4 (scenarios/video_encoder.h): a frame every 1 / output.video_fps seconds of the run,
// rendered and captioned like the key frames and piped straight to ffmpeg (no frame files). The
// width and height are rounded up to even numbers (yuv420p halves both). Returns false, with
// nothing left behind, when `stopping` turned true in the middle.
// @throws VideoError (no ffmpeg, ffmpeg failed: its message) with nothing left behind.
bool WriteVideo(render::Renderer* renderer, const engine::Simulator& sim, const fs::path& dir,
                const std::function<bool()>& stopping) {
  const engine::OutputSpec& o = sim.scenario().output;
  const auto& ticks = sim.result().ticks;
  const double dt = sim.controller().options().dt;
  const int width = o.width + o.width % 2, height = o.height + o.height % 2;
  const int last = static_cast<int>(ticks.size()) - 1;
  Mp4Writer mp4(dir / "video.mp4", width, height, o.video_fps);
  const int frames = VideoFrameCount(ticks.back().t, o.video_fps);
  for (int i = 0; i < frames; ++i) {
    if (stopping()) return false;  // ~Mp4Writer stops ffmpeg and removes its file
    const int k = std::min(static_cast<int>(std::lround(i / o.video_fps / dt)), last);
    mp4.Add(RenderTick(renderer, sim, k, width, height, Caption(sim, k)));
  }
  mp4.Finish();
  return true;
}

// The stop request of RequestStop: 0 or the signal. A lock-free atomic int, so that a signal
// handler may store it.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag must be lock-free");

// A run's hidden folder while it is written, beside its final folder.
fs::path PartialFolder(const fs::path& out, const engine::Scenario& s) {
  return RunFolder(out, s).parent_path() /
         ("." + s.run + ".partial-" + std::to_string(static_cast<long>(::getpid())));
}

// Whether the process `pid` exists (a kill(2) probe; EPERM: it exists but is another user's).
bool ProcessAlive(long pid) {
  if (pid <= 0) return false;
  if (pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// The pid in a leftover's name: ".<run>.partial-<pid>", "<file>.tmp.<pid>[.<n>]" or
// "<file>.tmp-<pid>" (the temporary names of Reflex's atomic writers); -1 if it is not one.
long LeftoverPid(const std::string& name, bool directory) {
  auto digits = [](const std::string& text) {
    return !text.empty() && text.size() <= 9 &&
           std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (directory) {
    const std::size_t at = name.rfind(".partial-");
    if (name.size() < 2 || name[0] != '.' || at == std::string::npos || at == 0) return -1;
    const std::string pid = name.substr(at + 9);
    return digits(pid) ? std::stol(pid) : -1;
  }
  std::size_t at = name.rfind(".tmp-");
  if (at != std::string::npos && digits(name.substr(at + 5))) return std::stol(name.substr(at + 5));
  at = name.rfind(".tmp.");
  if (at == std::string::npos) return -1;
  std::string rest = name.substr(at + 5);
  const std::size_t dot = rest.find('.');
  if (dot != std::string::npos) {
    if (!digits(rest.substr(dot + 1))) return -1;
    rest = rest.substr(0, dot);
  }
  return digits(rest) ? std::stol(rest) : -1;
}

// A hidden partial folder is Reflex's when it carries the run marker (written first) or is
// still empty (killed between mkdir and the marker).
bool MadeByReflex(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / kRunMarker, ec) || fs::is_empty(dir, ec);
}

// Whether a small file can still be written in `dir` (after a failed plot or frame: a full disk
// or a lost folder is an output error, anything else a note on the run).
bool StillWritable(const fs::path& dir) {
  const fs::path probe = dir / (".reflex-probe-" + std::to_string(static_cast<long>(::getpid())));
  bool ok = false;
  {
    std::ofstream f(probe, std::ios::binary | std::ios::trunc);
    const std::string block(4096, 'x');
    f << block;
    f.flush();
    ok = static_cast<bool>(f);
  }
  std::error_code ec;
  fs::remove(probe, ec);
  return ok;
}

// " (N KiB free in OUT)": what an output error message adds, so that a full disk shows as one.
std::string FreeSpace(const fs::path& out) {
  std::error_code ec;
  const fs::space_info space = fs::space(out, ec);
  if (ec) return "";
  char buf[96];
  std::snprintf(buf, sizeof(buf), " (%.0f KiB free in ",
                static_cast<double>(space.available) / 1024);
  return buf + out.string() + ")";
}

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// summary.json: the run's summary, its outcome, its video ("video.mp4" or "") and the notes on
// what was not made and why (e.g. no video without ffmpeg).
std::string SummaryWithOutcome(const RunOutcome& o) {
  std::string json = engine::SummaryJson(o.summary);
  const std::size_t close = json.rfind("\n}");
  if (close == std::string::npos) return json;
  std::string notes = "[";
  for (std::size_t i = 0; i < o.notes.size(); ++i) {
    notes += (i == 0 ? "" : ", ") + JsonString(o.notes[i]);
  }
  notes += "]";
  return json.substr(0, close) + ",\n  \"outcome\": " + JsonString(ToString(o.outcome)) +
         ",\n  \"outcome_reason\": " + JsonString(o.reason) +
         ",\n  \"video\": " + JsonString(o.video) + ",\n  \"notes\": " + notes + json.substr(close);
}

// Runs the loop to its duration, checking the stop flags between ticks (an atomic load: the tick
// itself stays free of I/O and allocation). False when stopped.
// With `dump` not empty, every tick's QP is written there between the ticks (--dump-qp), as
// tick_<k>.qp for the k-th record (the row of timeseries.csv, from 0).
bool Simulate(engine::Simulator* simulator, const std::atomic<bool>& abort, const fs::path& dump) {
  simulator->Reset();
  for (;;) {
    const std::size_t before = simulator->result().ticks.size();
    const bool more = simulator->Step();
    if (!dump.empty() && simulator->result().ticks.size() > before) {
      char name[32];
      std::snprintf(name, sizeof(name), "tick_%05zu.qp", before);
      engine::WriteQpFile((dump / name).string(), simulator->controller().last_problem());
    }
    if (!more) return true;
    if (g_stop_signal.load(std::memory_order_relaxed) != 0 ||
        abort.load(std::memory_order_relaxed)) {
      return false;
    }
  }
}

// What RunAll needs besides the outcome.
struct Pending {
  fs::path partial;  // The hidden folder, when there is one.
  bool interrupted = false;
  std::string output_error;
};

// Simulates one run and writes it into its hidden folder (renamed into place by Commit).
RunOutcome RunOne(const engine::Scenario& s, const RunOptions& options, render::Renderer* renderer,
                  const std::atomic<bool>& abort, Pending* pending) {
  RunOutcome outcome;
  outcome.scenario = s;
  auto stopping = [&]() { return g_stop_signal.load() != 0 || abort.load(); };
  auto fail = [&](const std::string& why) {
    outcome.outcome = Outcome::kFailed;
    outcome.reason = outcome.error = why;
    outcome.ok = false;
  };

  std::unique_ptr<engine::Simulator> simulator;
  try {
    simulator = std::make_unique<engine::Simulator>(s);
  } catch (const std::exception& e) {
    fail(e.what());
    return outcome;
  }
  fs::path dump;
  if (!options.dump_qp.empty()) {
    dump = RunFolder(options.dump_qp, s);
    try {
      std::error_code ec;
      fs::remove_all(dump, ec);
      fs::create_directories(dump);
    } catch (const std::exception& e) {
      pending->output_error = dump.string() + ": error: cannot create the QP dump folder (" +
                              e.what() + "); choose a writable folder with --dump-qp";
      return outcome;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  bool simulated = false;
  try {
    simulated = Simulate(simulator.get(), abort, dump);
  } catch (const std::exception& e) {  // only a QP file can throw here
    pending->output_error = e.what() + FreeSpace(options.dump_qp);
    return outcome;
  }
  if (!simulated) {
    pending->interrupted = true;
    return outcome;
  }
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const engine::SimulationResult& r = simulator->result();
  outcome.summary = engine::Summarise(*simulator);
  outcome.outcome = Classify(outcome.summary, r, &outcome.reason);
  outcome.ok = outcome.outcome != Outcome::kFailed;
  if (!outcome.ok) {
    outcome.error = outcome.reason;
    outcome.summary.goal_reached = false;  // a run that did not complete claims no goal
  }
  outcome.phases = engine::PhaseStats(r);
  for (std::size_t p = 0; p < engine::kTickPhases.size(); ++p) {
    if (engine::kTickPhases[p].field == &engine::TickTiming::tick_s)
      outcome.tick = outcome.phases[p];
    if (engine::kTickPhases[p].field == &engine::TickTiming::solve_s)
      outcome.solve = outcome.phases[p];
  }

  // Writing: a file that cannot be written is an output error (the suite stops, exit 3).
  const fs::path partial = PartialFolder(options.out, s);
  pending->partial = partial;
  auto abandon = [&]() {
    std::error_code ec;
    fs::remove_all(partial, ec);
    pending->partial.clear();
  };
  try {
    std::error_code ec;
    fs::remove_all(partial, ec);
    fs::create_directories(partial);
    world::WriteFileAtomically(
        partial / kRunMarker,
        "Made by reflex: replaced or removed by the next run of " + s.name + ".\n");
    WriteStreamAtomically(partial / "timeseries.csv",
                          [&](std::ostream& out) { engine::WriteTimeseriesCsv(*simulator, out); });
    WriteStreamAtomically(partial / "obstacles.csv",
                          [&](std::ostream& out) { engine::WriteObstaclesCsv(*simulator, out); });
    world::WriteFileAtomically(partial / "joint_events.csv", engine::JointEventsCsv(*simulator));
    world::WriteFileAtomically(partial / "timing.csv", engine::TimingCsv(r));
    world::WriteFileAtomically(partial / "timing.json", engine::TimingJson(r));
  } catch (const std::exception& e) {
    abandon();
    pending->output_error = e.what() + FreeSpace(options.out);
    return outcome;
  }
  // Plots and frames: a failure that leaves the folder writable (odd data) is a note on the run.
  auto stage = [&](const char* what, const std::function<void()>& body) {
    if (stopping()) return false;
    try {
      body();
    } catch (const std::exception& e) {
      if (!StillWritable(partial)) {
        pending->output_error = e.what() + FreeSpace(options.out);
        return false;
      }
      outcome.notes.push_back(std::string("no ") + what + ": " + e.what());
    }
    return !stopping();
  };
  bool ok = true;
  if (options.plots)
    ok = stage("plots", [&]() { WritePlots(*simulator, partial, &outcome.plots); });
  if (ok && options.images && renderer != nullptr) {
    ok =
        stage("key frames", [&]() { WriteFrames(renderer, *simulator, partial, &outcome.frames); });
  }
  // The video. Without ffmpeg (or when it fails) the run keeps its outcome and gets a note that
  // names the fix, printed on the console even with --quiet, in summary.json's "notes" and in
  // RunOutcome::notes (for the report), and counted in the warning at the end of RunAll: the
  // run's records, plots and frames are whole and its verdicts do not depend on the video, so
  // failing the run (exit 1) would misreport the controller; but the suite promised a video, so
  // its absence is never silent.
  if (ok && options.images && renderer != nullptr && WantsVideo(s)) {
    ok = stage("video", [&]() {
      if (WriteVideo(renderer, *simulator, partial, stopping)) outcome.video = "video.mp4";
    });
  }
  if (outcome.ok) outcome.series = KeepSeries(*simulator);
  if (ok) {
    try {
      world::WriteFileAtomically(partial / kRunRecord, RunRecordYaml(outcome));
      world::WriteFileAtomically(partial / "summary.json", SummaryWithOutcome(outcome));
    } catch (const std::exception& e) {
      ok = false;
      pending->output_error = e.what() + FreeSpace(options.out);
    }
  }
  if (!ok) {
    abandon();
    if (pending->output_error.empty()) pending->interrupted = true;
    return outcome;
  }
  return outcome;
}

// Step 3 of the file comment: the hidden folders into place, then the stale run folders out.
void Commit(const std::vector<engine::Scenario>& runs, const RunOptions& options,
            std::vector<RunOutcome>* outcomes, std::vector<Pending>* pending) {
  const fs::path& out = options.out;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const fs::path final_dir = RunFolder(out, runs[i]);
    std::error_code ec;
    fs::remove_all(final_dir, ec);
    if (ec) {
      throw OutputError(final_dir.string() + ": error: cannot remove the old run folder (" +
                        ec.message() + ")");
    }
    Pending& p = (*pending)[i];
    if (p.partial.empty()) continue;
    fs::rename(p.partial, final_dir, ec);
    if (ec) {
      throw OutputError(final_dir.string() + ": error: cannot move the run's folder into place (" +
                        ec.message() + ")");
    }
    p.partial.clear();
    (*outcomes)[i].dir = final_dir;
  }
  std::map<std::string, std::set<std::string>> expansion;
  for (const engine::Scenario& s : runs) expansion[s.name].insert(s.run);
  for (const auto& [name, run] : options.expansion) {  // a shard: keep the other shards' runs
    if (expansion.count(name)) expansion[name].insert(run);
  }
  for (const auto& [name, names] : expansion) {
    std::error_code ec;
    for (fs::directory_iterator it(out / name, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string entry = it->path().filename().string();
      std::error_code ignored;
      if (entry.empty() || entry[0] == '.') continue;
      if (it->is_directory(ignored)) {
        if (!names.count(entry) && fs::exists(it->path() / kRunMarker, ignored)) {
          fs::remove_all(it->path(), ignored);
        }
      } else if (entry.rfind("sweep_", 0) == 0 &&
                 (it->path().extension() == ".png" || it->path().extension() == ".svg")) {
        fs::remove(it->path(), ignored);  // the report writes this scenario's sweep plots again
      }
    }
  }
}

}  // namespace

namespace {

std::string Duration(double s) {
  char buf[48];
  if (!(s >= 0.0) || !std::isfinite(s)) return "?";
  if (s < 100.0) {
    std::snprintf(buf, sizeof(buf), "%.0f s", s);
  } else {
    const long total = std::lround(s);
    std::snprintf(buf, sizeof(buf), "%ld min %02ld s", total / 60, total % 60);
  }
  return buf;
}

}  // namespace

std::string ProgressBar(int done, int failed, int total, double elapsed_s, int width) {
  total = std::max(total, 1);
  done = std::clamp(done, 0, total);
  char counts[160];
  const std::string left =
      done > 0 ? "~" + Duration(elapsed_s * (total - done) / done) + " left" : "~? left";
  std::snprintf(counts, sizeof(counts), "  %d/%d runs  %d failed  %s elapsed  %s", done, total,
                failed, Duration(elapsed_s).c_str(), left.c_str());
  const int cells = std::max(10, width - static_cast<int>(std::string(counts).size()) - 2);
  const int full = static_cast<int>(static_cast<long>(cells) * done / total);
  std::string line = "[";
  line.append(static_cast<std::size_t>(full), '#');
  line.append(static_cast<std::size_t>(cells - full), '.');
  return line + "]" + counts;
}

const char* ToString(Outcome outcome) {
  switch (outcome) {
    case Outcome::kCompleted:
      return "completed";
    case Outcome::kStoppedSafely:
      return "stopped safely";
    case Outcome::kFailed:
      return "failed";
  }
  return "failed";
}

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") +
                         (signal == SIGINT    ? "SIGINT"
                          : signal == SIGTERM ? "SIGTERM"
                                              : "signal " + std::to_string(signal))),
      signal_(signal) {}

void RequestStop(int signal) { g_stop_signal.store(signal == 0 ? SIGTERM : signal); }
int StopRequested() { return g_stop_signal.load(); }
void ClearStopRequest() { g_stop_signal.store(0); }

Outcome Classify(const engine::RunSummary& s, const engine::SimulationResult& r,
                 std::string* reason) {
  char buf[160];
  if (r.ticks.empty()) {
    *reason = "no tick was recorded";
    return Outcome::kFailed;
  }
  if (!s.completed) {
    std::snprintf(buf, sizeof(buf), "ended early at t = %.3f s (tick %zu): ", r.ticks.back().t,
                  r.ticks.size());
    *reason =
        buf + (s.failure.empty() ? std::string("the run stopped before its duration") : s.failure);
    return Outcome::kFailed;
  }
  if (s.non_finite_values > 0) {
    *reason = std::to_string(s.non_finite_values) +
              " non-finite value(s) (NaN or inf) in the records (non_finite_values in "
              "summary.json)";
    return Outcome::kFailed;
  }
  auto safety_stop = [](const engine::TickRecord& t) {
    return (t.events & engine::kEventSafeStop) != 0 ||
           t.diagnostics.fallback == ik::Fallback::kSafeStop;
  };
  const engine::TickRecord& last = r.ticks.back();
  if (!safety_stop(last)) {
    reason->clear();
    return Outcome::kCompleted;
  }
  std::size_t first = r.ticks.size() - 1;
  while (first > 0 && safety_stop(r.ticks[first - 1])) --first;
  const char* why = (last.events & engine::kEventFrozenSensor) != 0
                        ? "the loop's safe stop (frozen sensor)"
                    : (last.events & engine::kEventSafeStop) != 0
                        ? "the loop's safe stop (non-finite measurement held too long)"
                        : "the controller's safe-stop fallback (no QP could be solved)";
  std::snprintf(buf, sizeof(buf), " held the arm from t = %.3f s to the end (%zu ticks)",
                r.ticks[first].t, r.ticks.size() - first);
  *reason = why + std::string(buf);
  return Outcome::kStoppedSafely;
}

fs::path RunFolder(const fs::path& out, const engine::Scenario& s) { return out / s.name / s.run; }

bool HasMovingObstacle(const engine::Scenario& s) {
  return std::any_of(s.obstacles.begin(), s.obstacles.end(),
                     [](const engine::ObstacleSpec& o) { return o.motion.type != "static"; });
}

bool WantsVideo(const engine::Scenario& s) {
  switch (s.output.video) {
    case engine::OutputSpec::Video::kOn:
      return true;
    case engine::OutputSpec::Video::kOff:
      return false;
    case engine::OutputSpec::Video::kAuto:
      break;
  }
  return HasMovingObstacle(s);
}

int RemoveLeftovers(const fs::path& out) {
  int removed = 0;
  auto sweep = [&](const fs::path& dir, bool folders) {
    std::error_code ec;
    std::vector<fs::path> doomed;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code ignored;
      const bool is_dir = it->is_directory(ignored) && !it->is_symlink(ignored);
      const bool is_file = it->is_regular_file(ignored) && !it->is_symlink(ignored);
      if (!is_dir && !is_file) continue;
      if (is_dir && !folders) continue;
      const long pid = LeftoverPid(it->path().filename().string(), is_dir);
      if (pid < 0 || ProcessAlive(pid)) continue;
      if (is_dir && !MadeByReflex(it->path())) continue;
      doomed.push_back(it->path());
    }
    for (const fs::path& p : doomed) {
      std::error_code ignored;
      if (fs::remove_all(p, ignored) > 0) ++removed;
    }
  };
  sweep(out, false);
  std::error_code ec;
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code ignored;
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.' || it->is_symlink(ignored) || !it->is_directory(ignored)) {
      continue;
    }
    sweep(it->path(), true);
  }
  return removed;
}

std::unique_ptr<engine::Simulator> Replay(const RunOutcome& outcome) {
  auto simulator = std::make_unique<engine::Simulator>(outcome.scenario);
  simulator->Run();
  return simulator;
}

std::vector<RunOutcome> RunAll(const std::vector<engine::Scenario>& runs,
                               const RunOptions& options) {
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) {
    throw OutputError(options.out.string() + ": error: cannot create the output folder (" +
                      (ec ? ec.message() : std::string("not a folder")) +
                      "); choose a writable folder with --out");
  }
  if (const int signal = StopRequested(); signal != 0) throw Interrupted(signal);
  RemoveLeftovers(options.out);
  // The scenario folders: made now so that an unusable one fails before any run, and removed
  // again (when new and still empty) if nothing is committed.
  std::vector<fs::path> made;
  for (const engine::Scenario& s : runs) {
    const fs::path dir = options.out / s.name;
    if (!fs::exists(dir, ec)) made.push_back(dir);
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      throw OutputError(dir.string() + ": error: cannot create the output folder (" +
                        (ec ? ec.message() : std::string("a file is in the way")) +
                        "); choose a writable folder with --out");
    }
  }
  std::vector<RunOutcome> outcomes(runs.size());
  std::vector<Pending> pending(runs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::atomic<bool> abort{false};
  std::mutex print;
  const int jobs = std::max(
      1, std::min<int>(options.jobs > 0 ? options.jobs
                                        : static_cast<int>(std::thread::hardware_concurrency()),
                       static_cast<int>(runs.size())));
  // The progress bar (a terminal only): drawn on the last line, cleared before every run line
  // and redrawn after it, cleared at the end.
  const bool bar =
      !options.quiet &&
      (options.progress == RunOptions::Progress::kBar ||
       (options.progress == RunOptions::Progress::kAuto && ::isatty(STDOUT_FILENO) == 1));
  const auto suite_start = std::chrono::steady_clock::now();
  std::atomic<int> failed_runs{0};
  auto draw_bar = [&](int finished) {  // under `print`
    if (!bar) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - suite_start).count();
    std::printf("\r\033[K%s", ProgressBar(finished, failed_runs.load(),
                                          static_cast<int>(runs.size()), elapsed, 78)
                                  .c_str());
    std::fflush(stdout);
  };
  auto clear_bar = [&]() {  // under `print`
    if (bar) std::printf("\r\033[K");
  };
  {
    std::lock_guard<std::mutex> lock(print);
    draw_bar(0);
  }
  auto worker = [&]() {
    std::unique_ptr<render::Renderer> renderer;
    if (options.images) {
      try {
        renderer = std::make_unique<render::Renderer>();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(print);
        std::fprintf(stderr, "warning: no images (%s)\n", e.what());
      }
    }
    for (std::size_t i = next++; i < runs.size(); i = next++) {
      if (StopRequested() != 0 || abort.load()) {
        pending[i].interrupted = true;
        continue;
      }
      outcomes[i] = RunOne(runs[i], options, renderer.get(), abort, &pending[i]);
      if (!pending[i].output_error.empty()) abort.store(true);
      if (pending[i].interrupted || !pending[i].output_error.empty()) continue;
      const int finished = ++done;
      std::lock_guard<std::mutex> lock(print);
      const RunOutcome& o = outcomes[i];
      clear_bar();
      if (o.outcome == Outcome::kFailed) {  // also with --quiet
        ++failed_runs;
        std::fflush(stdout);
        std::fprintf(stderr, "[%3d/%zu] %-44s FAILED: %s\n", finished, runs.size(),
                     RunLabel(runs[i]).c_str(), o.error.c_str());
        draw_bar(finished);
        continue;
      }
      std::fflush(stdout);
      for (const std::string& note : o.notes) {
        std::fprintf(stderr, "note: %s: %s\n", RunLabel(runs[i]).c_str(), note.c_str());
      }
      if (options.quiet) continue;
      const engine::RunSummary& s = o.summary;
      char distance[48] = "";
      if (s.num_obstacles > 0) {
        std::snprintf(distance, sizeof(distance), "  min d %.4f m", s.min_distance);
      }
      std::printf(
          "[%3d/%zu] %-44s max m/m_max %.3f%s  fallbacks %d  loop %.1f ms (%.0f× real time)%s%s\n",
          finished, runs.size(), RunLabel(runs[i]).c_str(), s.max_m_normalised, distance,
          s.fallback_ticks, 1e3 * o.wall_s, o.wall_s > 0 ? runs[i].duration / o.wall_s : 0.0,
          o.outcome == Outcome::kStoppedSafely ? "\n          stopped safely: " : "",
          o.outcome == Outcome::kStoppedSafely ? o.reason.c_str() : "");
      draw_bar(finished);
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (bar) {
    std::printf("\r\033[K");
    std::fflush(stdout);
  }

  auto discard = [&]() {
    std::error_code ignored;
    for (Pending& p : pending) {
      if (!p.partial.empty()) fs::remove_all(p.partial, ignored);
      p.partial.clear();
    }
    for (const fs::path& dir : made) {
      if (fs::is_empty(dir, ignored)) fs::remove(dir, ignored);
    }
  };
  for (const Pending& p : pending) {
    if (!p.output_error.empty()) {
      discard();
      throw OutputError(p.output_error);
    }
  }
  if (const int signal = StopRequested(); signal != 0) {
    discard();
    throw Interrupted(signal);
  }
  try {
    Commit(runs, options, &outcomes, &pending);
  } catch (...) {
    discard();
    throw;
  }
  // A promised video that was not made is repeated at the end, where it is not lost among the
  // progress lines (each run's note above says why).
  int missing = 0, wanted = 0;
  for (const RunOutcome& o : outcomes) {
    if (!options.images || o.dir.empty() || !WantsVideo(o.scenario)) continue;
    ++wanted;
    if (o.video.empty()) ++missing;
  }
  if (missing > 0) {
    std::fprintf(stderr,
                 "warning: %d of the %d videos (video.mp4) were not made; the notes above say why "
                 "and how to fix it\n",
                 missing, wanted);
  }
  return outcomes;
}

}  // namespace reflex::scenarios
