#pragma once

/// @file
/// The closed loop: every control tick reads the plant's measured state, updates the Bullet
/// world, queries the distances, solves the controller's QP, holds the command over the tick
/// while the plant integrates, then checks safety densely between the ticks.
///
/// One tick k, at t_k = k·T:
///  1. measure (q, q̇) from the plant (with injected sensor faults, if any) and validate it;
///  2. forward kinematics; CollisionWorld::Update, SetObstaclesTime(t_k), ComputeProximity,
///     MakeCollisionRows;
///  3. the hand reference at t_k and IkController::Tick → q̇_cmd;
///  4. record everything at t_k (state, command, controller diagnostics, hand pose and
///     reference, every obstacle's position and exact distance);
///  5. Plant::Step(q̇_cmd, T);
///  6. the dense safety check: at `safety_substeps` equally spaced instants of (t_k, t_k + T] the
///     plant's state within the step (Plant::SampleWithinLastStep) and the obstacles' positions
///     give the true distance of every link–obstacle pair that was within d_i at t_k; every dip
///     below d_s is recorded with its time, size, link and obstacle. A pair farther than d_i at
///     both ends of a tick cannot come within d_s in between unless the pair approaches at more
///     than 2 (d_i − d_s) / T (24 m/s with the defaults), far above anything the arm or the
///     scenarios' obstacles do; the pair's end state is checked exactly at the next tick.
///
/// Measurement faults (defined reactions, each recorded in TickRecord::events):
///  - a non-finite measured q or q̇: the last valid measurement is held for up to
///    kMaxHeldTicks ticks, then the loop commands a stop (q̇ = 0) until the sensor recovers;
///  - a frozen sensor (the measured q bitwise unchanged for kFrozenTicks ticks while the last
///    command asked for motion): the loop commands a stop for kFrozenStopTicks ticks, then
///    resumes (and re-arms the detection);
///  - a QP that hits its iteration limit, and an obstacle that jumps inside d_s, are handled by
///    the controller's fallbacks (relaxed, soft collision rows, safe stop), which it reports.
/// A plant failure (CVODE error, non-finite state) ends the run; SimulationResult says why.
///
/// Determinism: the same Scenario gives the same records bit for bit (no wall-clock input
/// reaches the loop; the wall times are recorded apart in TickTiming).
///
/// Real time: after the constructor and Reset(), Step() does not allocate (the records are
/// reserved for the whole duration), throw or do I/O.

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/plant/plant.h"
#include "engine/reference_path.h"
#include "engine/scenario.h"
#include "ik/ik_controller.h"
#include "ik/kinematic_chain.h"
#include "world/collision/collision_world.h"
#include "world/robot_model.h"

namespace reflex::engine {

/// The most obstacles a scenario may have.
inline constexpr int kMaxObstacles = 4096;
/// The obstacles whose position and exact distance every TickRecord holds (the first ones of the
/// scenario; records are fixed-size). Obstacles beyond them still constrain the arm and are still
/// checked densely and counted in SimulationResult::min_distance, through the d_i-culled pairs.
inline constexpr int kMaxRecordedObstacles = 16;

/// One obstacle at one tick.
struct ObstacleSample {
  Eigen::Vector3d p_BSo = Eigen::Vector3d::Zero();  ///< Centre [m].
  Eigen::Vector3d v_BSo = Eigen::Vector3d::Zero();  ///< Velocity [m/s].
  double distance = 0.0;  ///< Exact signed distance to the arm at the tick [m].
  Eigen::Vector3d p_link = Eigen::Vector3d::Zero();      ///< Closest point on the arm [m].
  Eigen::Vector3d p_obstacle = Eigen::Vector3d::Zero();  ///< Closest point on the sphere [m].
};

/// Bits of TickRecord::events.
enum TickEvent : unsigned {
  kEventNonFiniteMeasurement = 1u << 0,  ///< The sensor gave NaN/inf (fault or plant).
  kEventHeldMeasurement = 1u << 1,       ///< The last valid measurement was used.
  kEventFrozenSensor = 1u << 2,          ///< A frozen sensor was detected: stop commanded.
  kEventSafeStop = 1u << 3,              ///< The loop commanded q̇ = 0 (see the file comment).
  kEventFaultInjected = 1u << 4,         ///< A scenario fault acted on this tick.
  kEventSecurityViolation = 1u << 5,     ///< The dense check saw d < d_s within this tick.
  kEventPlantFailure = 1u << 6,          ///< The plant step failed; the run ends here.
};

/// Everything recorded at one control tick.
struct TickRecord {
  double t = 0.0;
  JointVector q, qdot;  ///< The measurement used by the controller.
  JointVector command;  ///< The joint-velocity command held over [t, t + T].
  JointVector tau;      ///< Actuator torques at the end of the tick (0 for kinematic).
  Eigen::Vector3d p_hand = Eigen::Vector3d::Zero();  ///< Hand position at q [m].
  Eigen::Quaterniond R_hand = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();  ///< Reference position [m].
  Eigen::Quaterniond R_ref = Eigen::Quaterniond::Identity();
  ik::TickDiagnostics diagnostics;  ///< The controller's report (solve_time_s zeroed).
  /// Dense check over (t, t + T]: the smallest distance to any obstacle, its time, and the
  /// smallest margin of any joint to its nearest limit (negative beyond it) [m, s, rad].
  double dense_min_distance = 0.0;
  double dense_min_distance_time = 0.0;
  double dense_min_joint_margin = 0.0;
  /// Exact distance at t from the arm to the robot's other bodies (CollisionWorld::
  /// SelfDistance(): recorded with and without self-collision rows) [m].
  double self_distance = 0.0;
  unsigned events = 0;    ///< TickEvent bits.
  int num_obstacles = 0;  ///< Recorded obstacles: min(scenario's, kMaxRecordedObstacles).
  std::array<ObstacleSample, kMaxRecordedObstacles> obstacles;
};

/// Wall times of one tick (not deterministic, so kept apart from TickRecord).
struct TickTiming {
  double solve_s = 0.0;    ///< The controller's QP solves.
  double control_s = 0.0;  ///< Steps 1–3 (measurement, world, distances, controller).
  double plant_s = 0.0;    ///< Step 5.
  double monitor_s = 0.0;  ///< Step 6.
  double tick_s = 0.0;     ///< The whole tick, recording included.
};

/// A dip below the security distance found by the dense check.
struct SecurityViolation {
  double t = 0.0;
  double distance = 0.0;  ///< The distance at that instant (< d_s) [m].
  int obstacle = -1;      ///< Obstacle index, or -1 for a self pair.
  int link = -1;          ///< Arm link index in the CollisionWorld.
};

struct SimulationResult {
  std::vector<TickRecord> ticks;
  std::vector<TickTiming> timing;
  /// Dips below d_s, at most kMaxRecordedViolations (the count is exact).
  std::vector<SecurityViolation> violations;
  long violation_samples = 0;
  /// The smallest distance to any obstacle seen at the ticks and by the dense check, and when.
  double min_distance = 0.0;
  double min_distance_time = 0.0;
  /// The smallest TickRecord::self_distance and, with self-collision rows, the dense check's
  /// smallest self-pair distance, and when (+infinity: no self pair is checked).
  double min_self_distance = 0.0;
  double min_self_distance_time = 0.0;
  /// The pair at min_self_distance: arm link and body link indices of the CollisionWorld.
  int min_self_link = -1, min_self_body = -1;
  bool completed = false;  ///< The run reached its duration (no plant failure).
  std::string failure;     ///< Why it stopped early (the plant's message), else empty.

  static constexpr int kMaxRecordedViolations = 4096;
};

class Simulator {
 public:
  static constexpr int kMaxHeldTicks = 3;
  static constexpr int kFrozenTicks = 3;
  static constexpr int kFrozenStopTicks = 10;

  /// Loads the robot and builds the world, the controller and the plant.
  /// @throws std::exception (reflex::InputError, reflex::ModelError) naming the scenario and the
  /// cause: an unreadable URDF, a wrong q0, more than kMaxObstacles obstacles, an invalid
  /// controller or plant option, an obstacle that starts within d_s of the arm, safety_substeps
  /// < 10, a fault naming an unknown obstacle.
  explicit Simulator(const Scenario& scenario);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Puts everything at t = 0 and clears the records.
  void Reset();
  /// One control tick; false when the run is over (duration reached or plant failure).
  bool Step();
  /// Reset() and Step() until the end.
  const SimulationResult& Run();

  const SimulationResult& result() const { return result_; }
  const Scenario& scenario() const { return scenario_; }
  const ik::KinematicChain& chain() const { return *chain_; }
  const world::RobotModel& model() const { return *model_; }
  const world::CollisionWorld& world() const { return *world_; }
  const ReferencePath& path() const { return *path_; }
  const ik::IkController& controller() const { return *controller_; }
  const Plant& plant() const { return *plant_; }
  /// Number of ticks of the whole run.
  int num_ticks() const { return num_ticks_; }

 private:
  void BuildWorld();
  void Measure(double t, unsigned* events);
  bool FaultActive(const FaultSpec& fault, double t) const;
  void CheckDensely(double t0, TickRecord* record);
  void ApplyFaults(double t);

  Scenario scenario_;
  std::unique_ptr<world::RobotModel> model_;
  std::unique_ptr<ik::KinematicChain> chain_;
  std::unique_ptr<world::CollisionWorld> world_;
  std::unique_ptr<ReferencePath> path_;
  std::unique_ptr<ik::IkController> controller_;
  std::unique_ptr<Plant> plant_;
  std::vector<std::unique_ptr<world::MotionLaw>> initial_motions_;

  double dt_ = 0.01;
  int num_ticks_ = 0;
  int k_ = 0;
  bool done_ = false;
  ik::KinematicsData data_, monitor_data_;
  std::vector<world::ProximityPair> pairs_;
  std::vector<ik::CollisionRow> rows_;
  std::array<double, kMaxRecordedObstacles> distances_{};
  std::array<Eigen::Vector3d, kMaxRecordedObstacles> p_link_, p_obstacle_;
  world::ProximityPair scratch_pair_;

  JointVector q_meas_, qdot_meas_;  // The measurement given to the controller.
  JointVector q_good_, qdot_good_;  // The last valid measurement.
  JointVector q_previous_raw_;      // The last raw measurement (frozen detection).
  JointVector last_command_;
  JointVector zero_;
  int held_ticks_ = 0;
  int unchanged_ticks_ = 0;
  int frozen_stop_left_ = 0;
  bool iteration_fault_active_ = false;

  SimulationResult result_;
};

}  // namespace reflex::engine
