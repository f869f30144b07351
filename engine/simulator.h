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
///     reference, the exact distance of the nearest obstacle, and the position and exact distance
///     of the recorded ones: see kMaxRecordedObstacles; CollisionWorld::NearestObstacles finds
///     them without measuring the far obstacles, and beyond 16 obstacles measures only those
///     within the recording range); a joint that enters its limit zone is a JointLimitEvent;
///  5. Plant::Step(q̇_cmd, T);
///  6. the dense safety check over [t_k, t_k + T] (SafetyCheck::kCertified, the default:
///     engine/interval_check.h): from the plant's dense output (Plant::SampleWithinLastStep), the
///     chain's geometry and the obstacles' motion bounds, it proves d ≥ d_s over the whole tick
///     for every link–obstacle pair (and link–body pair with self-collision rows), running the
///     narrowphase only where the bound cannot (conservative advancement); every evaluated dip
///     below d_s is recorded with its time, size, link and obstacle, and so is a possible dip the
///     bound cannot rule out (within 1e-9 m of d_s; not seen in the tests). dense_min_distance is
///     the smallest evaluated distance (the tick's own distances included). SafetyCheck::kSampled
///     is the former check, kept for comparison: the distances of the pairs within d_i at t_k at
///     `safety_substeps` equally spaced instants of (t_k, t_k + T]. Either way, `safety_substeps`
///     equally spaced instants (and the tick itself) check every joint against its URDF limits: a
///     joint beyond one starts a breach JointLimitEvent.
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
///
/// Memory: a run holds kRecordBytesPerTick bytes of records per tick (TickRecord and TickTiming,
/// fixed-size), reserved for the whole duration at Reset(); the duration is limited to
/// kMaxTicks ticks (engine/limits.h), so one run's records are bounded.

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/interval_check.h"
#include "engine/limits.h"
#include "engine/plant/plant.h"
#include "engine/reference_path.h"
#include "engine/scenario.h"
#include "ik/ik_controller.h"
#include "ik/kinematic_chain.h"
#include "world/collision/collision_world.h"
#include "world/robot_model.h"

namespace reflex::engine {

/// The obstacles whose position and exact distance every TickRecord holds: with at most this
/// many obstacles, all of them, in scenario order (TickRecord::obstacles[o].index == o); with more,
/// kMaxRecordedObstacles of them, in increasing index order (records are fixed-size, so Step()
/// does not allocate): every obstacle that is among the kMaxRecordedObstacles nearest to the arm
/// at that tick and closer than the recording range (RecordingRange(): max(kRecordingRange,
/// 2 d_i)) with its exact distance, the nearest of all likewise, and in the other slots the
/// obstacles beyond the range with the smallest lower bounds (ObstacleSample::exact false: the
/// distance is that lower bound, ≥ the range; CollisionWorld::NearestObstacles with a range), so
/// that the obstacles beyond the range cost no narrowphase. Every obstacle, recorded or not,
/// constrains the arm, is checked densely and counts in SimulationResult::min_distance (exact at
/// every tick).
inline constexpr int kMaxRecordedObstacles = 16;
/// The smallest recording range [m] (see kMaxRecordedObstacles); it is at least 2 d_i, the
/// distance within which the frames draw an obstacle's closest-point segment.
inline constexpr double kRecordingRange = 0.5;
/// Joint-limit events kept in SimulationResult::joint_events (the counts are exact).
inline constexpr int kMaxRecordedJointEvents = 4096;

/// One obstacle at one tick.
struct ObstacleSample {
  int index = 0;      ///< Index into Scenario::obstacles (and CollisionWorld::obstacle()).
  bool exact = true;  ///< Whether `distance` is the exact distance (see `distance`).
  Eigen::Vector3d p_BSo = Eigen::Vector3d::Zero();  ///< Centre [m].
  Eigen::Vector3d v_BSo = Eigen::Vector3d::Zero();  ///< Velocity [m/s].
  /// Exact signed distance to the arm at the tick [m]; with more than kMaxRecordedObstacles
  /// obstacles, for one beyond the recording range (exact false) a lower bound of it (≥ the
  /// range), and p_link, p_obstacle its centre.
  double distance = 0.0;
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
  /// A joint entered its limit zone at this tick (a JointLimitEvent::kEnteredZone).
  kEventJointLimitZone = 1u << 7,
  /// The dense check saw a joint beyond its URDF limit within (t, t + T] (or at t).
  kEventJointLimitBreach = 1u << 8,
};

/// A joint at its limit, an event like a dip below d_s.
///  - kEnteredZone: the measured q of a joint comes within the joint damper's influence
///    distance ρ_i (ik::JointDamperOptions::influence, 0.15 rad by default) of a limit, where it
///    was not at the previous tick (a joint that starts in the zone enters it at t = 0). This is
///    the zone where the damper starts to bound the joint's velocity: the "joint at limit" event
///    of the m plots.
///  - kBreach: the dense check (the tick and its safety_substeps samples) finds the joint beyond
///    its URDF limit where it was not beyond at the previous sample: one event per episode.
///    `commanded` says whether the command itself would take it there (q + q̇_cmd·T beyond the
///    limit: the controller's doing, which its damper rules out) or only the plant did (the
///    plant did not follow the command: servo lag, effort limits, a fault).
struct JointLimitEvent {
  enum Kind { kEnteredZone, kBreach };
  Kind kind = kEnteredZone;
  double t = 0.0;       ///< When [s] (a tick for kEnteredZone, a dense sample for kBreach).
  int joint = 0;        ///< Chain joint index.
  int side = -1;        ///< -1: lower limit, +1: upper limit.
  double margin = 0.0;  ///< Distance to that limit then (negative: beyond) [rad].
  bool commanded = false;
};

/// Everything recorded at one control tick.
struct TickRecord {
  double t = 0.0;
  ik::JointVector q, qdot;  ///< The measurement used by the controller.
  ik::JointVector command;  ///< The joint-velocity command held over [t, t + T].
  ik::JointVector tau;      ///< Actuator torques at the end of the tick (0 for kinematic).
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
  /// The exact distance of the nearest obstacle (recorded or not) at the tick [m]; +inf
  /// without obstacles.
  double min_distance = 0.0;
  unsigned events = 0;    ///< TickEvent bits (beside num_obstacles: no padding between them).
  int num_obstacles = 0;  ///< Recorded obstacles: min(scenario's, kMaxRecordedObstacles).
  std::array<ObstacleSample, kMaxRecordedObstacles> obstacles;
};

/// Wall times of one tick (not deterministic, so kept apart from TickRecord), one per phase of
/// Step() (steady_clock): the six phases other than solve_s tile the tick (each clock read ends
/// one phase and starts the next), solve_s is the controller's own measurement within its phase.
struct TickTiming {
  double world_s = 0.0;       ///< Steps 1–2a: measurement, FK, world update, obstacles' motion.
  double distances_s = 0.0;   ///< Step 2b: ComputeProximity and MakeCollisionRows.
  double controller_s = 0.0;  ///< Step 3: the reference and IkController::Tick (solves included).
  double solve_s = 0.0;       ///< Of controller_s, the QP solves.
  double record_s = 0.0;      ///< Step 4: recording, obstacle and self distances, joint zones.
  double plant_s = 0.0;       ///< Step 5.
  double check_s = 0.0;       ///< Step 6: the between-tick safety check.
  double tick_s = 0.0;        ///< The whole tick.
};

/// The phases of TickTiming by name, in the order of the tick (timing.csv, timing.json, the
/// suite's phase table and the latency benchmark use this list).
struct TickPhase {
  const char* name;
  double TickTiming::*field;
};
inline constexpr std::array<TickPhase, 8> kTickPhases = {{
    {"world", &TickTiming::world_s},
    {"distances", &TickTiming::distances_s},
    {"controller", &TickTiming::controller_s},
    {"solve", &TickTiming::solve_s},
    {"record", &TickTiming::record_s},
    {"plant", &TickTiming::plant_s},
    {"check", &TickTiming::check_s},
    {"tick", &TickTiming::tick_s},
}};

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
  /// Joint-limit events in time order, at most kMaxRecordedJointEvents; the counts are exact.
  std::vector<JointLimitEvent> joint_events;
  int joint_zone_entries = 0;
  int joint_breaches = 0;            ///< Breach episodes.
  int commanded_joint_breaches = 0;  ///< Of them, the ones the command itself caused.
  double max_joint_breach = 0.0;     ///< The deepest breach beyond a limit [rad] (≥ 0).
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

/// Bytes of the records held in memory per tick (TickRecord + TickTiming); a run holds
/// num_ticks of them until its files are written (at most kMaxTicks, engine/limits.h).
inline constexpr std::size_t kRecordBytesPerTick = sizeof(TickRecord) + sizeof(TickTiming);
static_assert(static_cast<long>(kRecordBytesPerTick) * kMaxTicks <= kMaxRunRecordBytes,
              "the longest run's records must fit kMaxRunRecordBytes (engine/limits.h)");

class Simulator {
 public:
  /// The between-tick check of step 6 (see the file comment).
  enum class SafetyCheck { kCertified, kSampled };

  static constexpr int kMaxHeldTicks = 3;
  static constexpr int kFrozenTicks = 3;
  static constexpr int kFrozenStopTicks = 10;

  /// Loads the robot and builds the world, the controller and the plant.
  /// @throws ScenarioError (engine/limits.h) naming the scenario, the key and the fix for every
  /// limit of engine/limits.h: a duration of less than one tick or more than kMaxTicks, a wrong
  /// q0, more than kMaxObstacles obstacles, an invalid controller or plant option, an obstacle
  /// that starts within d_s of the arm, safety_substeps outside [10, 1000], a waypoint too large
  /// or a reference that is not finite over the duration, a fault naming an unknown obstacle;
  /// reflex::ModelError or InputError for an unreadable URDF or chain.
  explicit Simulator(const Scenario& scenario);
  /// Every check of the constructor, without reserving the records: what the scenario loader
  /// calls on each run it expands (so that a scenario that loads, runs).
  /// @throws as the constructor.
  static void Check(const Scenario& scenario);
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
  const world::collision::CollisionWorld& world() const { return *world_; }
  const ReferencePath& path() const { return *path_; }
  const ik::IkController& controller() const { return *controller_; }
  const plant::Plant& plant() const { return *plant_; }
  /// Number of ticks of the whole run.
  int num_ticks() const { return num_ticks_; }
  /// Chooses the between-tick check (kCertified unless set; takes effect at the next Step()).
  void set_safety_check(SafetyCheck check) { safety_check_ = check; }
  SafetyCheck safety_check() const { return safety_check_; }
  /// The certified check's counts at the last tick.
  const IntervalCheck::Stats& interval_check_stats() const { return interval_check_->stats(); }

 private:
  Simulator(const Scenario& scenario, bool reserve_records);
  void BuildWorld();
  void RecordObstacles(double t, TickRecord* record);
  void UpdateJointZones(double t, TickRecord* record);
  void CheckJointLimits(double t, const ik::JointVector& q, TickRecord* record);
  void Measure(double t, unsigned* events);
  bool FaultActive(const FaultSpec& fault, double t) const;
  void CheckDensely(double t0, TickRecord* record);
  void CheckDenselySampled(double t0, TickRecord* record, double* best, double* best_t);
  void RecordDistance(const world::collision::ProximityPair& pair, double t, double d, double d_s,
                      TickRecord* record, double* best, double* best_t);
  class CheckObserver;
  void ApplyFaults(double t);

  Scenario scenario_;
  std::unique_ptr<world::RobotModel> model_;
  std::unique_ptr<ik::KinematicChain> chain_;
  std::unique_ptr<world::collision::CollisionWorld> world_;
  std::unique_ptr<ReferencePath> path_;
  std::unique_ptr<ik::IkController> controller_;
  std::unique_ptr<plant::Plant> plant_;
  std::unique_ptr<IntervalCheck> interval_check_;
  SafetyCheck safety_check_ = SafetyCheck::kCertified;
  std::vector<std::unique_ptr<world::collision::MotionLaw>> initial_motions_;

  double dt_ = 0.01;
  int num_ticks_ = 0;
  int k_ = 0;
  bool done_ = false;
  static double Now();  // steady_clock, in seconds
  ik::KinematicsData data_, monitor_data_;
  std::vector<world::collision::ProximityPair> pairs_;
  std::vector<ik::CollisionRow> rows_;
  std::vector<double> distances_;  // Every obstacle's exact distance at the tick.
  std::vector<Eigen::Vector3d> p_link_, p_obstacle_;
  std::vector<char> exact_;    // Per recorded slot: NearestObstacles' exact flags.
  std::vector<int> order_;     // Obstacle indices, for the nearest kMaxRecordedObstacles.
  ik::JointVector zone_side_;  // Per joint: -1/+1 inside the lower/upper limit zone, else 0.
  ik::JointVector beyond_;     // Per joint: 1 while beyond a limit (dense samples), else 0.
  world::collision::ProximityPair scratch_pair_;

  ik::JointVector q_meas_, qdot_meas_;  // The measurement given to the controller.
  ik::JointVector q_good_, qdot_good_;  // The last valid measurement.
  ik::JointVector q_previous_raw_;      // The last raw measurement (frozen detection).
  ik::JointVector last_command_;
  ik::JointVector zero_;
  int held_ticks_ = 0;
  int unchanged_ticks_ = 0;
  int frozen_stop_left_ = 0;
  bool iteration_fault_active_ = false;

  SimulationResult result_;
};

}  // namespace reflex::engine
