#pragma once

/// @file
/// Runs scenarios and writes what each run leaves behind, in parallel on the machine's cores.
///
/// Per run, in OUT/<scenario>/<run>/: timeseries.csv, obstacles.csv, joint_events.csv,
/// summary.json (engine/recording.h, plus the run's `outcome` and `outcome_reason`), timing.csv,
/// timing.json, and unless disabled the plots
/// (manipulability, distance, path, joints, solver; PNG and SVG), the key frames (PNG) and, when
/// WantsVideo(), video.mp4 (scenarios/video_encoder.h; without ffmpeg, or when it fails, a note
/// instead: RunOutcome::notes, summary.json's "notes"), record.yaml (what `reflex report` merges,
/// scenarios/run_record.h) and the marker file `.reflex-run` that says Reflex made the folder.
/// summary.json is written last, with "video" and "notes".
///
/// How the folders change (the output folder holds exactly what the new summary lists):
///  1. At the start, the leftovers of a killed Reflex (hidden `.<run>.partial-<pid>` folders and
///     `*.tmp.<pid>` files whose process no longer exists) are removed.
///  2. Each run writes into a hidden sibling folder `.<run>.partial-<pid>`, marked first.
///  3. Only when every run has finished (none interrupted, no output error) are the hidden
///     folders renamed into place, each replacing the old folder of its run; a run that failed
///     before it had records leaves no folder at all (so no earlier results); then the marked
///     run folders of the same scenarios that the new expansion no longer has, and their old
///     sweep plots, are removed. Folders without the marker are never removed.
///  4. On a stop request (SIGINT, SIGTERM: RequestStop) or an output error (a full disk, an
///     unwritable folder) every hidden folder of this process is removed instead, so the
///     previous output is left exactly as it was.
///
/// Outcomes (engine/recording.h gives the figures; Classify decides):
///  - failed: the run ended before its duration (a plant failure: CVODE's message), the run
///    could not be set up (the exception's message), or a record holds a non-finite value
///    (RunSummary::non_finite_values > 0). A failed run never claims its goal.
///  - stopped safely: it ran to its duration, but its last tick was a safety stop (the loop's
///    kEventSafeStop after a held non-finite measurement or a frozen sensor, or the controller's
///    safe-stop fallback): the motion was ended by a safety reaction; the reason gives when.
///  - completed: it ran to its duration and its last tick was not a safety stop.

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/recording.h"
#include "engine/scenario.h"
#include "engine/simulator.h"
#include "scenarios/frames.h"

namespace reflex::scenarios {

struct RunOptions {
  std::filesystem::path out = "out";  ///< Root output folder.
  bool images = true;                 ///< Render the key frames.
  bool plots = true;                  ///< Draw the per-run plots.
  int jobs = 0;                       ///< Worker threads; 0: one per core.
  bool quiet = false;                 ///< No progress lines.
  /// A progress bar under the run lines (runs done, failed, elapsed, estimated time left),
  /// redrawn in place: by default when standard output is a terminal (isatty), else plain lines.
  enum class Progress { kAuto, kBar, kLines } progress = Progress::kAuto;
  /// When not empty (`--dump-qp DIR`): every tick's QP (the one whose solution the tick used,
  /// ik::IkController::last_problem) in the reflex-qp replay format (engine/qp_file.h), as
  /// DIR/<scenario>/<run>/tick_<k>.qp (k from 0, five digits), written between the ticks by the
  /// runner, never inside the tick. The run's folder in DIR is emptied first.
  std::filesystem::path dump_qp;
  /// The (scenario, run) names of the whole expansion when `runs` is a part of it (`--shard`):
  /// step 3 of the file comment then keeps the folders of the other parts. Empty: `runs` is all.
  std::vector<std::pair<std::string, std::string>> expansion;
};

/// The progress bar's line for `done` of `total` runs, `failed` of them failed, after `elapsed_s`
/// seconds, at most `width` columns (≥ 20): "[#####·····]  45/133 runs  0 failed  12 s elapsed
/// ~24 s left". The time left is elapsed · (total − done) / done ("~? left" before the first run
/// is done); minutes and seconds from 100 s on ("2 min 05 s").
std::string ProgressBar(int done, int failed, int total, double elapsed_s, int width);

/// How a run ended (see the file comment).
enum class Outcome { kCompleted, kStoppedSafely, kFailed };
/// "completed", "stopped safely" or "failed".
const char* ToString(Outcome outcome);

/// An output could not be written (a full disk, an unwritable folder): exit status 3. The
/// message names the path.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// RunAll stopped at the request of a signal (RequestStop); its hidden folders are removed.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Asks every RunAll of the process to stop at the next tick boundary (workers check an atomic
/// flag between ticks and between the files they write). Async-signal-safe: the handlers of
/// SIGINT and SIGTERM call it with their signal.
void RequestStop(int signal);
/// The signal of the pending stop request, or 0.
int StopRequested();
/// Withdraws a stop request (for a later RunAll in the same process).
void ClearStopRequest();

/// The few series of a run that the suite-level figures and claims use, one value per tick (112
/// bytes per tick): what the suite keeps of a run once its files are written, instead of the
/// whole Simulator (engine::kRecordBytesPerTick bytes per tick), so that a sweep's memory grows by
/// far less than its records. A figure that needs the whole run (a rendered frame) replays it
/// with Replay(): the run is deterministic.
struct RunSeries {
  std::vector<double> t, m_normalised;
  std::vector<double> min_distance;       ///< Exact, to the nearest obstacle; +inf without any.
  std::vector<double> position_error;     ///< |p − p_ref| of the controller at the tick [m].
  std::vector<double> orientation_error;  ///< Angle of R_ref⁻¹ R_hand at the tick [rad].
  std::vector<double> slack_norm;         ///< |δ| of the relaxed forms.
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
/// RunSeries' bytes per tick, as documented above (x86-64: 6 doubles, 2 vectors, NearestLimit).
inline constexpr std::size_t kSeriesBytesPerTick =
    6 * sizeof(double) + 2 * sizeof(Eigen::Vector3d) + sizeof(RunSeries::NearestLimit);

/// What one run gave.
struct RunOutcome {
  engine::Scenario scenario;
  std::shared_ptr<const RunSeries> series;  ///< Kept for suite-level figures (null if !ok).
  engine::RunSummary summary;
  engine::TimeStats tick, solve;  ///< Wall time of the whole tick and of its QP solves.
  /// Every phase of the tick, in engine::kTickPhases' order (the suite's phase table).
  std::array<engine::TimeStats, engine::kTickPhases.size()> phases;
  double wall_s = 0.0;  ///< Simulation wall time (without files, plots, images).
  std::filesystem::path dir;
  std::vector<Frame> frames;       ///< Key frames written (frame.name + ".png").
  std::vector<std::string> plots;  ///< Plot stems written (stem + ".png" / ".svg").
  /// The run's MP4 in `dir` ("video.mp4"), or empty when none was made (WantsVideo() false,
  /// images off, or the encoder missing or failing: then a note says why).
  std::string video;
  std::vector<std::string> notes;  ///< What was skipped and why (e.g. no ffmpeg for the video).
  Outcome outcome = Outcome::kFailed;
  std::string reason;  ///< Why it failed or stopped safely (empty when completed).
  bool ok = false;     ///< outcome != kFailed (its records and figures can be used).
  std::string error;   ///< Why it failed (== reason when failed, else empty).
};

/// The outcome of a finished simulation from its summary and records (see the file comment);
/// `reason` says why when it is not kCompleted.
Outcome Classify(const engine::RunSummary& summary, const engine::SimulationResult& result,
                 std::string* reason);

/// Runs every scenario (in parallel) and writes its files (steps 1–4 above). Never throws for a
/// failing run: its outcome says why. Results are in the order of `runs`, whatever the thread
/// schedule.
/// @throws OutputError (naming the path) if the output folder or a run's file cannot be written;
/// Interrupted after a stop request. Either way the previous output is left as it was.
std::vector<RunOutcome> RunAll(const std::vector<engine::Scenario>& runs,
                               const RunOptions& options);

/// Runs `outcome`'s scenario again (deterministic: the same records bit for bit), for a figure
/// that needs the whole run.
/// @throws std::exception as engine::Simulator.
std::unique_ptr<engine::Simulator> Replay(const RunOutcome& outcome);

/// Whether an obstacle of `s` has a motion law other than static.
bool HasMovingObstacle(const engine::Scenario& s);
/// Whether the run of `s` gets a video: output.video on, or auto and HasMovingObstacle(s).
bool WantsVideo(const engine::Scenario& s);

/// The folder of one run: OUT/<scenario>/<run>.
std::filesystem::path RunFolder(const std::filesystem::path& out, const engine::Scenario& s);

/// Removes what a killed Reflex left in `out` (step 1 above); returns how many entries.
int RemoveLeftovers(const std::filesystem::path& out);

/// The file of every run folder that `reflex report` merges from (scenarios/run_record.h).
inline constexpr const char* kRunRecord = "record.yaml";

/// The marker file of every run folder Reflex makes.
inline constexpr const char* kRunMarker = ".reflex-run";

}  // namespace reflex::scenarios
