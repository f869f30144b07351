#include "scenarios/runner.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "ik/errors.h"
#include "render/plot.h"
#include "render/png_writer.h"
#include "world/atomic_file.h"

namespace reflex::suite {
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

static_assert(kSeriesBytesPerTick == 104, "update RunSeries' comment and README's Bounded memory");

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

// The first executable called `name` on PATH, or empty.
fs::path FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir) / name;
    if (!dir.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

// A frame sequence at the scenario's video_fps, and an MP4 from it when ffmpeg is installed.
void WriteVideo(render::Renderer* renderer, const engine::Simulator& sim, const fs::path& dir,
                std::vector<std::string>* notes) {
  const engine::OutputSpec& o = sim.scenario().output;
  if (!(o.video_fps > 0.0)) return;
  const auto& ticks = sim.result().ticks;
  const double dt = sim.controller().options().dt;
  const fs::path frames = dir / "frames";
  fs::create_directories(frames);
  int index = 0;
  for (double t = 0.0; t <= ticks.back().t + 1e-9; t += 1.0 / o.video_fps, ++index) {
    const int k =
        std::min(static_cast<int>(std::lround(t / dt)), static_cast<int>(ticks.size()) - 1);
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%05d.png", index);
    render::WritePng((frames / name).string(),
                     RenderTick(renderer, sim, k, o.width, o.height, Caption(sim, k)));
  }
  const fs::path ffmpeg = FindOnPath("ffmpeg");
  if (ffmpeg.empty()) {
    notes->push_back("ffmpeg is not installed: the video's frames are in frames/, no MP4 made");
    return;
  }
  char fps[32];
  std::snprintf(fps, sizeof(fps), "%g", o.video_fps);
  const std::string command = "'" + ffmpeg.string() + "' -loglevel error -y -framerate " + fps +
                              " -i '" + (frames / "frame_%05d.png").string() +
                              "' -pix_fmt yuv420p -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' '" +
                              (dir / "video.mp4").string() + "'";
  if (std::system(command.c_str()) != 0) {
    notes->push_back("ffmpeg failed: no MP4 made (the frames are in frames/)");
  }
}

// Writes one run into a hidden folder, then renames it into place.
RunOutcome RunOne(const engine::Scenario& s, const RunOptions& options,
                  render::Renderer* renderer) {
  RunOutcome outcome;
  outcome.scenario = s;
  const fs::path final_dir = RunFolder(options.out, s);
  const fs::path partial =
      final_dir.parent_path() / ("." + s.run + ".partial-" + std::to_string(::getpid()));
  try {
    std::error_code ec;
    fs::remove_all(partial, ec);
    fs::create_directories(partial);
    auto simulator = std::make_unique<engine::Simulator>(s);
    const auto start = std::chrono::steady_clock::now();
    simulator->Run();
    outcome.wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const engine::SimulationResult& r = simulator->result();
    outcome.summary = engine::Summarise(*simulator);
    auto stats = [&](double engine::TickTiming::*field) {
      std::vector<double> v;
      v.reserve(r.timing.size());
      for (const engine::TickTiming& t : r.timing) v.push_back(t.*field);
      return engine::Stats(v);
    };
    outcome.tick = stats(&engine::TickTiming::tick_s);
    outcome.solve = stats(&engine::TickTiming::solve_s);
    outcome.plant = stats(&engine::TickTiming::plant_s);
    outcome.monitor = stats(&engine::TickTiming::monitor_s);
    WriteStreamAtomically(partial / "timeseries.csv",
                          [&](std::ostream& out) { engine::WriteTimeseriesCsv(*simulator, out); });
    WriteStreamAtomically(partial / "obstacles.csv",
                          [&](std::ostream& out) { engine::WriteObstaclesCsv(*simulator, out); });
    world::WriteFileAtomically(partial / "joint_events.csv", engine::JointEventsCsv(*simulator));
    world::WriteFileAtomically(partial / "summary.json", engine::SummaryJson(outcome.summary));
    world::WriteFileAtomically(partial / "timing.csv", engine::TimingCsv(r));
    world::WriteFileAtomically(partial / "timing.json", engine::TimingJson(r));
    if (options.plots) WritePlots(*simulator, partial, &outcome.plots);
    if (options.images && renderer != nullptr) {
      WriteFrames(renderer, *simulator, partial, &outcome.frames);
      WriteVideo(renderer, *simulator, partial, &outcome.notes);
    }
    fs::remove_all(final_dir, ec);
    fs::rename(partial, final_dir);
    outcome.dir = final_dir;
    outcome.series = KeepSeries(*simulator);
    outcome.ok = true;
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    outcome.error = e.what();
  }
  return outcome;
}

}  // namespace

fs::path RunFolder(const fs::path& out, const engine::Scenario& s) { return out / s.name / s.run; }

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
    throw InputError(options.out.string() + ": error: cannot create the output folder (" +
                     ec.message() + "); choose a writable folder with --out");
  }
  for (const engine::Scenario& s : runs) {
    fs::create_directories(options.out / s.name, ec);
    if (ec) {
      throw InputError((options.out / s.name).string() +
                       ": error: cannot create the output folder (" + ec.message() + ")");
    }
  }
  std::vector<RunOutcome> outcomes(runs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex print;
  const int jobs = std::max(
      1, std::min<int>(options.jobs > 0 ? options.jobs
                                        : static_cast<int>(std::thread::hardware_concurrency()),
                       static_cast<int>(runs.size())));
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
      outcomes[i] = RunOne(runs[i], options, renderer.get());
      const int finished = ++done;
      if (options.quiet) continue;
      std::lock_guard<std::mutex> lock(print);
      const RunOutcome& o = outcomes[i];
      if (!o.ok) {
        std::fprintf(stderr, "[%3d/%zu] %-44s FAILED: %s\n", finished, runs.size(),
                     RunLabel(runs[i]).c_str(), o.error.c_str());
        continue;
      }
      const engine::RunSummary& s = o.summary;
      char distance[48] = "";
      if (s.num_obstacles > 0) {
        std::snprintf(distance, sizeof(distance), "  min d %.4f m", s.min_distance);
      }
      for (const std::string& note : o.notes) {
        std::fprintf(stderr, "note: %s: %s\n", RunLabel(runs[i]).c_str(), note.c_str());
      }
      std::printf("[%3d/%zu] %-44s max m/m_max %.3f%s  fallbacks %d  %.2f s (%.0f× real time)\n",
                  finished, runs.size(), RunLabel(runs[i]).c_str(), s.max_m_normalised, distance,
                  s.fallback_ticks, o.wall_s, o.wall_s > 0 ? runs[i].duration / o.wall_s : 0.0);
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  return outcomes;
}

}  // namespace reflex::suite
