#pragma once

/// @file
/// Runs scenarios and writes what each run leaves behind, in parallel on the machine's cores.
///
/// Per run, in OUT/<scenario>/<run>/: timeseries.csv, obstacles.csv, joint_events.csv,
/// summary.json (engine/recording.h),
/// timing.csv, timing.json, and unless disabled the plots (manipulability, distance, path,
/// joints, solver; PNG and SVG) and the key frames (PNG). A run's files are written into a
/// hidden sibling folder that is renamed into place when the run is complete, so an
/// interrupted run never leaves a folder that looks complete, and a second run into the same
/// place replaces the first cleanly.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/recording.h"
#include "engine/scenario.h"
#include "engine/simulator.h"
#include "scenarios/frames.h"

namespace reflex::suite {

struct RunOptions {
  std::filesystem::path out = "out";  ///< Root output folder.
  bool images = true;                 ///< Render the key frames.
  bool plots = true;                  ///< Draw the per-run plots.
  int jobs = 0;                       ///< Worker threads; 0: one per core.
  bool quiet = false;                 ///< No progress lines.
};

/// The few series of a run that the suite-level figures and claims use, one value per tick (104
/// bytes per tick): what the suite keeps of a run once its files are written, instead of the
/// whole Simulator (engine::kRecordBytesPerTick bytes per tick), so that a sweep's memory grows by
/// far less than its records. A figure that needs the whole run (a rendered frame) replays it
/// with Replay(): the run is deterministic.
struct RunSeries {
  std::vector<double> t, m_normalised;
  std::vector<double> min_distance;    ///< Exact, to the nearest obstacle; +inf without any.
  std::vector<double> position_error;  ///< |p − p_ref| of the controller at the tick [m].
  std::vector<double> slack_norm;      ///< |δ| of the relaxed forms.
  std::vector<Eigen::Vector3d> p_hand, p_ref;
  /// The joint nearest one of its URDF limits at the tick (measured q).
  struct NearestLimit {
    double margin = 0.0;  ///< Distance to that limit [rad] (negative: beyond it).
    int joint = 0;        ///< Chain joint index.
    int side = -1;        ///< -1: lower limit, +1: upper limit.
  };
  std::vector<NearestLimit> nearest_limit;
  std::vector<std::string> joints;  ///< The chain's joint names (per run, not per tick).
};
/// RunSeries' bytes per tick, as documented above (x86-64: 5 doubles, 2 vectors, NearestLimit).
inline constexpr std::size_t kSeriesBytesPerTick =
    5 * sizeof(double) + 2 * sizeof(Eigen::Vector3d) + sizeof(RunSeries::NearestLimit);

/// What one run gave.
struct RunOutcome {
  engine::Scenario scenario;
  std::shared_ptr<const RunSeries> series;  ///< Kept for suite-level figures (null if !ok).
  engine::RunSummary summary;
  engine::TimeStats tick, solve, plant, monitor;
  double wall_s = 0.0;  ///< Simulation wall time (without files, plots, images).
  std::filesystem::path dir;
  std::vector<Frame> frames;       ///< Key frames written (frame.name + ".png").
  std::vector<std::string> plots;  ///< Plot stems written (stem + ".png" / ".svg").
  std::vector<std::string> notes;  ///< What was skipped and why (e.g. no ffmpeg for the video).
  bool ok = false;
  std::string error;
};

/// Runs every scenario (in parallel) and writes its files. Never throws for a failing run: its
/// outcome says why. Results are in the order of `runs`, whatever the thread schedule.
/// @throws std::exception (reflex::InputError) if the output folder cannot be created.
std::vector<RunOutcome> RunAll(const std::vector<engine::Scenario>& runs,
                               const RunOptions& options);

/// Runs `outcome`'s scenario again (deterministic: the same records bit for bit), for a figure
/// that needs the whole run.
/// @throws std::exception as engine::Simulator.
std::unique_ptr<engine::Simulator> Replay(const RunOutcome& outcome);

/// The folder of one run: OUT/<scenario>/<run>.
std::filesystem::path RunFolder(const std::filesystem::path& out, const engine::Scenario& s);

}  // namespace reflex::suite
