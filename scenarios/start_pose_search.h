#pragma once

/// @file
/// A start pose for the paper's scenario 1 at which its claim C1 (an optimal α exists; beyond it
/// the peak of m falls) can be tested at all: one where the maximum of m over the self-motion
/// manifold along the path lies strictly inside the joint limits, so that no high-α curve is
/// pinned by a joint at its limit.
///
/// The search (deterministic for a seed):
///  1. candidate q: uniform within the joint limits shrunk by `start_margin` (std::mt19937_64,
///     ik::UnitInterval, so identical on every platform), kept only if the hand is in front of
///     the robot as in the paper's Fig. 7 (x, y, z of the hand in the box given) and m/m_max at
///     the start lies in [min_start_m, max_start_m] (the paper: "already high", with room left);
///  2. the path of scenario 1 (the hand rises `lift` along z in `rise_time`, cubic, held until
///     `duration`), on the ideal kinematic plant, strict, first order, the `paper` preset;
///  3. the follow run at α = `follow_alpha`: the arm climbs the self-motion manifold and rides
///     its maximum; accepted only if no joint comes within `limit_zone` of a limit (the joint
///     dampers' influence distance ρ_i, where the bounds start to bite) at any tick, no tick
///     needed a fallback, and the goal is reached;
///  4. the α sweep (`alphas`, which must contain follow_alpha): accepted if every α of it keeps
///     every joint at least `min_sweep_margin` from its limits (twice ρ_i: the maximiser sits a
///     full influence distance clear of where the dampers act, so neither a larger α nor the
///     other preset's bounds reach a limit) and the best peak of m/m_max beats α = 0's by at
///     least `min_gain` (α matters, as in the paper's Fig. 3).
/// Every draw is examined (for the counts); the first that passes every step is the result.
/// The search also counts the swept draws whose peak-against-α curve has an interior optimum
/// with a fall beyond it (the paper's Fig. 3): with the first-order term, the arm climbs to the
/// maximum of m over the self-motion manifold and rides it, so beyond the α that reaches it the
/// peak stays (a plateau), unless a limit interferes.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/scenario.h"

namespace reflex::scenarios {

struct StartPoseSearchOptions {
  std::string urdf;       ///< Robot description.
  std::string reference;  ///< Stored maximum-manipulability estimate (for m_max).
  std::uint64_t seed = 1;
  int max_candidates = 4000;  ///< Random draws (most fail the cheap box test of step 1).
  double start_margin = 0.3;  ///< [rad] from every limit for the draw.
  /// The hand box in the chain base frame [m]: a property of the robot and the task, so there
  /// is no default (NaN: FindStartPose refuses it; reflex_find_start_pose --box sets it).
  Eigen::Vector3d box_lower = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d box_upper = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double min_start_m = 0.5, max_start_m = 0.8;  ///< m/m_max at the start.
  double lift = 0.2, rise_time = 4.0, duration = 5.0;
  double follow_alpha = 25000.0;
  std::vector<double> alphas = {0, 1000, 2500, 5000, 10000, 25000, 50000, 100000, 250000, 1e6};
  double limit_zone = 0.15;       ///< [rad]; the dampers' ρ_i.
  double min_sweep_margin = 0.3;  ///< [rad] from every limit, every α of the sweep.
  double min_gain = 0.1;          ///< Best peak of m/m_max over α = 0's.
  double min_fall = 0.005;  ///< "Falls": the largest α peaks below the best by more than this.
  bool verbose = false;     ///< Print each swept candidate's peaks to stdout.
};

/// One α of the sweep at the chosen pose.
struct AlphaPeak {
  double alpha = 0.0;
  double peak_m = 0.0;       ///< max over the run of m/m_max.
  double min_margin = 0.0;   ///< Smallest distance of any joint to a limit over the run [rad].
  int infeasible_ticks = 0;  ///< Ticks whose configured (strict) QP was not solved.
};

struct StartPoseSearchResult {
  bool found = false;
  int candidate = -1;        ///< Index of the draw (0-based).
  int draws = 0;             ///< Draws made.
  int in_box = 0;            ///< Draws that passed step 1.
  int followed = 0;          ///< Of those, passed step 3 (and were swept).
  int passed = 0;            ///< Of those, passed step 4.
  int interior_optimum = 0;  ///< Swept draws whose peak against α has an interior optimum.
  Eigen::VectorXd q;         ///< The start pose.
  Eigen::Vector3d hand = Eigen::Vector3d::Zero();  ///< Its hand position [m].
  double start_m = 0.0;                            ///< m/m_max at q.
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower, upper;                              ///< Joint limits [rad].
  Eigen::VectorXd start_lower_margin, start_upper_margin;    ///< q − lower, upper − q.
  Eigen::VectorXd follow_lower_margin, follow_upper_margin;  ///< Minima over the follow run.
  std::vector<AlphaPeak> sweep;
  double best_alpha = 0.0;
};

/// The scenario the search runs for one candidate (public so the test can check that the
/// suite's paper_s1 files agree with it).
engine::Scenario StartPoseScenario(const StartPoseSearchOptions& options, const Eigen::VectorXd& q0,
                                   double m_max, double alpha);

/// Runs the search. @throws std::exception (reflex::InputError) on unreadable inputs or options
/// that make no sense (follow_alpha not in alphas, fewer than three α, no hand box).
StartPoseSearchResult FindStartPose(const StartPoseSearchOptions& options);

/// The result as YAML (settings, pose, margins, sweep), as stored beside the robot's URDF.
std::string StartPoseYaml(const StartPoseSearchOptions& options,
                          const StartPoseSearchResult& result);

}  // namespace reflex::scenarios
