#pragma once

/// @file
/// What a run leaves behind: its time series and its summary, as text.
///
/// Every .csv file is RFC 4180: comma-separated, one header line, '\n' line ends, and a field is
/// written between double quotes (an inner quote doubled) when it holds a comma, a quote, a line
/// break, a control or non-ASCII byte, or leading or trailing spaces (names come from the URDF and
/// the scenario file). Every row has exactly as many fields as the header, for any number of
/// joints and obstacles.
///
/// timeseries.csv, one row per control tick, fixed width (4n + 35 fields for n joints, whatever
/// the number of obstacles; SI units; angles in rad):
///   t; q_<joint> (measured), qdot_<joint> (measured), cmd_<joint> (the command held over the
///   tick), tau_<joint> (actuator torque, N·m); m, m_normalised (m / m_max); hand_x, hand_y,
///   hand_z, hand_qw, hand_qx, hand_qy, hand_qz (hand pose in the base frame, unit quaternion);
///   ref_x … ref_qz (the reference pose); position_error [m], orientation_error [rad];
///   slack_norm (|δ| of the relaxed forms); min_distance (exact, to the nearest of all obstacles,
///   at the tick), dense_min_distance (the dense check's minimum over (t, t + T]), joint_margin
///   (the dense check's smallest distance of a joint to its limit), self_distance (exact, from the
///   arm to the robot's other bodies, at the tick, with or without self-collision rows);
///   qp_status (of the solve used), first_status (of the configured problem), fallback, iterations
///   (QP iterations over the tick's solves), collision_rows, qp_rows (general rows of the last QP
///   solved: 6 task rows, the collision rows, the floor row if on; no padding), qp_active (its
///   working-set size, rows and bounds), events (TickEvent bits, decimal; 128: a joint entered its
///   limit zone, 256: a joint was beyond its limit); qp_binding, qp_violated, qp_conflict (the
///   named rows of ik::TickDiagnostics, JoinRowNames: e.g. "collision left_w1 ↔ ball;joint
///   left_e1 upper", quoted as every field with non-ASCII bytes). The QP's solve time per tick
///   is timing.csv's solve_us.
/// obstacles.csv, long format: one row per recorded obstacle per tick,
///   t, obstacle (index in the scenario's list), name, x, y, z (centre, m), distance (exact, m).
///   With at most kMaxRecordedObstacles (16) obstacles every obstacle has a row at every tick;
///   with more, each tick has 16 rows: every one of the 16 nearest to the arm at that tick (ties
///   by index) that is within the recording range (max(0.5 m, 2 d_i): engine/simulator.h,
///   kMaxRecordedObstacles) with its exact distance, and in the other rows obstacles beyond the
///   range with a lower bound of their distance (≥ the range) in the distance column.
///   No obstacle: the header only.
/// joint_events.csv: t, event (entered_zone | breach), joint, side (lower | upper), margin (to that
///   limit then, rad; negative beyond it), commanded (1: the command itself would have crossed
///   the limit). See JointLimitEvent in engine/simulator.h.
/// Numbers are printed with 10 significant digits ("inf" when no obstacle is near); the files are
/// byte-identical for identical runs.
/// Memory: the records these files are made from are held by the Simulator, kRecordBytesPerTick
/// bytes per tick, for at most kMaxTicks ticks (engine/limits.h); the Write… functions stream the
/// text to the file with at most ~1 MiB buffered, so writing adds no per-tick memory.
///
/// summary.json: the run's figures (RunSummary), also byte-identical for identical runs.
/// timing.csv / timing.json: wall-clock times (not deterministic, so kept apart).

#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/scenario.h"
#include "engine/simulator.h"

namespace reflex::engine {

/// Order statistics of a set of durations [s].
struct TimeStats {
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

/// The figures of one run.
struct RunSummary {
  std::string scenario, run, title, family, plant;
  double alpha = 0.0, epsilon = 0.0;
  bool relaxed = false;
  bool obstacle_avoidance = true;
  int num_obstacles = 0;
  int ticks = 0;
  bool completed = false;
  std::string failure;

  double max_m_normalised = 0.0, mean_m_normalised = 0.0, final_m_normalised = 0.0,
         min_m_normalised = 0.0;
  double time_of_min_m = 0.0;
  std::optional<double> time_to_0_8;  ///< First tick with m / m_max ≥ 0.8.
  double min_distance = 0.0;          ///< Dense check and ticks, over all obstacles [m].
  double min_distance_time = 0.0;
  double security_distance = 0.0;
  double distance_margin = 0.0;  ///< min_distance − d_s (negative: violated).
  bool self_collision = false;   ///< The run had self-collision rows (robot.self_collision).
  /// Arm to the robot's other bodies, at the ticks and (with self rows) densely [m].
  double min_self_distance = 0.0;
  double min_self_distance_time = 0.0;
  std::string min_self_pair;  ///< "arm link–body link" at min_self_distance; empty if none.
  long violation_samples = 0;
  double max_position_error = 0.0, final_position_error = 0.0, final_orientation_error = 0.0;
  double max_orientation_error = 0.0;
  double max_path_deviation = 0.0;  ///< Relaxed runs: max |p − p_ref| while δ was free [m].
  double max_slack_norm = 0.0;
  double min_joint_margin = 0.0;  ///< [rad], dense.
  /// Joint-limit events (engine/simulator.h JointLimitEvent): entries into a limit zone, breach
  /// episodes beyond a URDF limit, those of them the command itself caused, the deepest [rad].
  int joint_zone_entries = 0;
  int joint_limit_breaches = 0;
  int commanded_joint_breaches = 0;
  double max_joint_breach = 0.0;
  struct JointEvent {
    double t = 0.0;
    std::string kind;   ///< "entered_zone" or "breach".
    std::string joint;  ///< Joint name.
    int side = -1;      ///< -1 lower, +1 upper.
    double margin = 0.0;
    bool commanded = false;
  };
  /// The first kMaxListedJointEvents of them (joint_events.csv has every recorded one).
  std::vector<JointEvent> joint_events;
  static constexpr int kMaxListedJointEvents = 100;
  bool goal_reached = false;  ///< Final position error ≤ 1 mm and orientation ≤ 0.01 rad.
  int infeasible_ticks = 0;   ///< The configured problem was infeasible.
  int fallback_ticks = 0, relaxed_fallbacks = 0, soft_fallbacks = 0, safe_stops = 0;
  int unreported_fallbacks = 0;  ///< Fallbacks without a non-optimal first status: must be 0.
  int check_failures = 0;
  int non_finite_values = 0;  ///< NaN or inf in q, q̇, command, τ or m: must be 0.
  int fault_ticks = 0, held_ticks = 0, loop_safe_stops = 0;
  double max_joint_acceleration = 0.0;  ///< Of the command, |Δq̇_cmd| / T [rad/s²].
  double max_joint_jerk = 0.0;          ///< [rad/s³].
  double max_joint_speed_ratio = 0.0;   ///< max |q̇_cmd,i| / q̇_max,i.
  int max_iterations = 0;
  /// The QP over the ticks (summary.json's qp_* block, nearest-rank statistics as Stats): the
  /// median and 99th percentile of the iterations per tick (their maximum is max_iterations),
  /// the median and maximum of the QP's rows (qp_rows) and of its working-set size (qp_active).
  /// Deterministic; the solve times are in timing.json (solve_*).
  struct QpFigures {
    double median_iterations = 0.0, p99_iterations = 0.0;
    double median_rows = 0.0, max_rows = 0.0;
    double median_active = 0.0, max_active = 0.0;
  };
  QpFigures qp;
  /// The named QP rows (ik::TickDiagnostics::qp_binding, qp_violated, qp_conflict) most often
  /// listed over the run: each row's name and the number of ticks that listed it, most frequent
  /// first (ties by name), at most kMaxListedRows. Counted over the rows a tick lists (its first
  /// ik::constraints::QpRowList::kCapacity = 8), which is every row unless a tick has more; the
  /// conflict tally leaves out the equality rows (the task's, in nearly every verdict of the strict
  /// QP).
  struct RowTally {
    std::string row;
    int ticks = 0;
  };
  std::vector<RowTally> top_binding_rows, top_violated_rows, top_conflict_rows;
  static constexpr int kMaxListedRows = 5;
};

/// The names of @p rows joined by ';' (IkController::RowName), with ";+k more" when the tick
/// had more than it lists; "" for none.
std::string JoinRowNames(const ik::IkController& controller,
                         const ik::constraints::QpRowList& rows);

/// Computes the figures of a finished run.
RunSummary Summarise(const Simulator& simulator);

/// Appends `field` as one RFC 4180 field: as is, or between double quotes (inner quotes
/// doubled) when it holds a comma, a quote, a line break, a control or non-ASCII byte, or
/// leading or trailing spaces.
void CsvField(std::string* out, const std::string& field);

/// The time series, as documented above, streamed to `out` (at most ~1 MiB of text is buffered).
void WriteTimeseriesCsv(const Simulator& simulator, std::ostream& out);
std::string TimeseriesCsv(const Simulator& simulator);
/// The recorded obstacles, long format, as documented above.
void WriteObstaclesCsv(const Simulator& simulator, std::ostream& out);
std::string ObstaclesCsv(const Simulator& simulator);
/// The joint-limit events, as documented above.
std::string JointEventsCsv(const Simulator& simulator);
const char* ToString(JointLimitEvent::Kind kind);
std::string SummaryJson(const RunSummary& summary);
/// Wall times per tick, one column per phase of kTickPhases (µs).
std::string TimingCsv(const SimulationResult& result);
/// Per phase of kTickPhases: `<phase>_median_us`, `<phase>_p99_us`, `<phase>_max_us` and
/// `<phase>_p99_over_median`; then `total_s`, the sum of the ticks' wall times.
std::string TimingJson(const SimulationResult& result);
/// Median (the ⌈n/2⌉-th smallest), p99 (the ⌈0.99 n⌉-th smallest) and maximum; zeros when empty.
TimeStats Stats(std::vector<double> seconds);
/// Stats() of every phase of kTickPhases over the run's ticks, in kTickPhases' order.
std::array<TimeStats, kTickPhases.size()> PhaseStats(const SimulationResult& result);

}  // namespace reflex::engine
