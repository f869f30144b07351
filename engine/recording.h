#pragma once

/// @file
/// What a run leaves behind: its time series and its summary, as text.
///
/// timeseries.csv, one row per control tick (SI units; angles in rad):
///   t; q_<joint> (measured), qdot_<joint> (measured), cmd_<joint> (the command held over the
///   tick), tau_<joint> (actuator torque, N·m); m, m_normalised (m / m_max); hand_x, hand_y,
///   hand_z, hand_qw, hand_qx, hand_qy, hand_qz (hand pose in the base frame, unit quaternion);
///   ref_x … ref_qz (the reference pose); position_error [m], orientation_error [rad];
///   slack_norm (|δ| of the relaxed forms); min_distance (exact, to the nearest obstacle, at the
///   tick), dense_min_distance (the dense check's minimum over (t, t + T]), joint_margin (the
///   dense check's smallest distance of a joint to its limit), self_distance (exact, from the arm
///   to the robot's other bodies, with or without self-collision rows); per obstacle <name>_x, _y,
///   _z, _distance; qp_status (of the solve used), first_status (of the configured problem),
///   fallback, iterations, collision_rows, events (TickEvent bits, decimal).
/// Numbers are printed with 10 significant digits ("inf" when no obstacle is near); the file is
/// byte-identical for identical runs.
///
/// summary.json: the run's figures (RunSummary), also byte-identical for identical runs.
/// timing.csv / timing.json: wall-clock times (not deterministic, so kept apart).

#include <optional>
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
  bool goal_reached = false;      ///< Final position error ≤ 1 mm and orientation ≤ 0.01 rad.
  int infeasible_ticks = 0;       ///< The configured problem was infeasible.
  int fallback_ticks = 0, relaxed_fallbacks = 0, soft_fallbacks = 0, safe_stops = 0;
  int unreported_fallbacks = 0;  ///< Fallbacks without a non-optimal first status: must be 0.
  int check_failures = 0;
  int non_finite_values = 0;  ///< NaN or inf in q, q̇, command, τ or m: must be 0.
  int fault_ticks = 0, held_ticks = 0, loop_safe_stops = 0;
  double max_joint_acceleration = 0.0;  ///< Of the command, |Δq̇_cmd| / T [rad/s²].
  double max_joint_jerk = 0.0;          ///< [rad/s³].
  double max_joint_speed_ratio = 0.0;   ///< max |q̇_cmd,i| / q̇_max,i.
  int max_iterations = 0;
};

/// Computes the figures of a finished run.
RunSummary Summarise(const Simulator& simulator);

/// The time series, as documented above.
std::string TimeseriesCsv(const Simulator& simulator);
std::string SummaryJson(const RunSummary& summary);
/// Wall times per tick, and their statistics.
std::string TimingCsv(const SimulationResult& result);
std::string TimingJson(const SimulationResult& result);
TimeStats Stats(std::vector<double> seconds);

}  // namespace reflex::engine
