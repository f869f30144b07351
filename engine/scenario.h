#pragma once

/// @file
/// Everything about one closed-loop run, in memory: the robot and chain, the initial state, the
/// Cartesian reference, the obstacles, the controller, the plant, the duration, injected faults
/// and what to output. The scenario files (YAML, scenarios/*.yaml) are parsed into this struct
/// by scenarios/scenario_loader.h; the Simulator (engine/simulator.h) runs it.
///
/// A Scenario is a description (plain values, copyable, comparable): the Simulator builds the
/// live objects from it (the collision world and its obstacles, the plant, the controller). An
/// obstacle's motion law is kept by name and parameters only (MotionSpec, written back by
/// `reflex run --dump-config`); the Simulator builds the law by the motion-law registry
/// (world/collision/motion_registry.h) when it builds its world.
///
/// Units: SI throughout (m, s, rad, N·m). Frames: positions and velocities in the chain base B.

#include <array>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/plant/dynamic_plant.h"
#include "engine/plant/plant_registry.h"
#include "engine/plant/series_elastic_plant.h"
#include "ik/ik_controller.h"
#include "world/collision/motion_spec.h"
#include "world/collision/obstacles.h"

namespace reflex::engine {

/// How a path segment is timed: s(u), u = (t − t_start) / (t_end − t_start) ∈ [0, 1].
enum class TimeScaling {
  kLinear,   ///< s = u (constant speed; velocity jumps at the waypoints).
  kCubic,    ///< s = 3u² − 2u³ (rest to rest, the paper's choice).
  kQuintic,  ///< s = 10u³ − 15u⁴ + 6u⁵ (rest to rest with zero acceleration at both ends).
};
const char* ToString(TimeScaling scaling);

/// One waypoint of the hand reference, reached at `time` and left at rest (every segment is
/// timed rest to rest by the path's scaling, except with kLinear).
struct PathWaypoint {
  double time = 0.0;  ///< Arrival time [s], strictly increasing along the path, > 0.
  /// Position: an offset from the start position (relative) or p_BT itself (absolute) [m].
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool relative = true;
  /// Orientation change from the start orientation, as a rotation vector in B (axis · angle,
  /// rad): R = exp([rotation]×) R_start.
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
};

/// The hand reference: it starts at the hand pose of the initial q (t = 0) and passes through
/// the waypoints; after the last one it holds.
struct PathSpec {
  TimeScaling scaling = TimeScaling::kCubic;
  std::vector<PathWaypoint> waypoints;
};

/// PlantKind, the plants' names and factories: engine/plant/plant_registry.h.

/// A fault injected into the loop, for the reliability tests.
struct FaultSpec {
  enum class Kind {
    kNonFiniteMeasurement,  ///< The measured q reads NaN for `ticks` ticks.
    kFrozenSensor,          ///< The measured q and q̇ repeat their last value for `ticks` ticks.
    kQpIterationLimit,      ///< The controller's QP starts cold with 0 iterations allowed.
    kObstacleJump,          ///< Obstacle `obstacle` is displaced by `offset` from `time` on.
  };
  Kind kind = Kind::kNonFiniteMeasurement;
  double time = 0.0;  ///< First tick affected: the first with t ≥ time [s].
  int ticks = 1;      ///< Number of ticks affected (not used by kObstacleJump).
  int obstacle = 0;   ///< Index into Scenario::obstacles (kObstacleJump).
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< Displacement [m] (kObstacleJump).
  bool operator==(const FaultSpec& o) const {
    return kind == o.kind && time == o.time && ticks == o.ticks && obstacle == o.obstacle &&
           offset == o.offset;
  }
};
/// The faults' names in scenario files and records: the one list (ToString and the loader's
/// fault registry, scenarios/loader/registry.h, both read it).
inline constexpr std::array<std::pair<FaultSpec::Kind, const char*>, 4> kFaultNames = {{
    {FaultSpec::Kind::kNonFiniteMeasurement, "nan_measurement"},
    {FaultSpec::Kind::kFrozenSensor, "frozen_sensor"},
    {FaultSpec::Kind::kQpIterationLimit, "qp_iteration_limit"},
    {FaultSpec::Kind::kObstacleJump, "obstacle_jump"},
}};
const char* ToString(FaultSpec::Kind kind);

/// A motion law by name and parameters (world/collision/motion_spec.h): what a scenario keeps.
using MotionParam = world::collision::MotionParam;
using MotionSpec = world::collision::MotionSpec;

/// One spherical obstacle of a scenario, as plain data: its name, radius, colour and motion law
/// by name and parameters. The Simulator builds the live world::collision::SphereObstacle (Build())
/// when it builds its world; `reflex run --dump-config` writes the spec back.
struct ObstacleSpec {
  std::string name;
  double radius = 0.0;                                         ///< [m], > 0.
  Eigen::Vector4d rgba = Eigen::Vector4d(0.9, 0.2, 0.2, 1.0);  ///< Components in [0, 1].
  MotionSpec motion;

  ObstacleSpec() = default;
  ObstacleSpec(std::string name_, double radius_, MotionSpec motion_,
               const Eigen::Vector4d& rgba_ = Eigen::Vector4d(0.9, 0.2, 0.2, 1.0))
      : name(std::move(name_)), radius(radius_), rgba(rgba_), motion(std::move(motion_)) {}
  /// The description of a law code built (tests, benchmarks, examples): law->Describe().
  ObstacleSpec(std::string name_, double radius_,
               const std::unique_ptr<world::collision::MotionLaw>& law,
               const Eigen::Vector4d& rgba_ = Eigen::Vector4d(0.9, 0.2, 0.2, 1.0))
      : ObstacleSpec(std::move(name_), radius_, law->Describe(), rgba_) {}
  /// A live obstacle's description (its law's Describe(): a stateful law as it was built).
  explicit ObstacleSpec(const world::collision::SphereObstacle& live)
      : ObstacleSpec(live.name(), live.radius(), live.motion().Describe(), live.rgba()) {}

  /// The live obstacle: the law built from `motion` (world::collision::BuildMotionLaw()).
  /// @throws std::exception (reflex::InputError) naming the obstacle, the field and the fix.
  world::collision::SphereObstacle Build() const;
  /// The centre at time t of a freshly built law (set-up and tests; it allocates).
  world::collision::MotionState StateAt(double t) const;

  bool operator==(const ObstacleSpec& o) const {
    return name == o.name && radius == o.radius && rgba == o.rgba && motion == o.motion;
  }
  bool operator!=(const ObstacleSpec& o) const { return !(*this == o); }
};

/// What the scenario asks to be drawn (by the scenario programs; the Simulator ignores it).
struct OutputSpec {
  /// Key frames: start, end, the moment of minimum distance and the moment of minimum m.
  bool key_frames = true;
  /// Extra frames at these times [s].
  std::vector<double> frame_times;
  /// A film strip of this many evenly spaced frames (0: none).
  int film_strip = 0;
  /// Whether the run gets an MP4 video (video.mp4, encoded by ffmpeg: scenarios/runner.h).
  enum class Video {
    kAuto,  ///< Only when an obstacle has a motion law other than static (HasMovingObstacle).
    kOn,
    kOff,
  };
  Video video = Video::kAuto;
  /// The video's frame rate [frames/s], in (0, 1000].
  double video_fps = 25.0;
  std::string camera = "three_quarter";  ///< front, side, top, three_quarter.
  int width = 640;
  int height = 480;
  bool show_shells = true;  ///< Translucent shells at d_i and d_s around the obstacles.
};

/// One closed-loop run.
struct Scenario {
  std::string name;         ///< Identifier (file stem), also the output folder name.
  std::string run;          ///< Run name inside a sweep ("alpha_5000"), or "default".
  std::string title;        ///< One line for tables and captions.
  std::string description;  ///< What the run shows (a paragraph, for the report).
  std::string source;       ///< The scenario file, for messages.
  std::string family;       ///< Group of related scenarios (e.g. "paper_scenario_1").

  std::string urdf;  ///< Path of the robot's URDF (resolved against the scenario file).
  /// The chain: from `base_link` (empty: the URDF's root link) to `tip_link` (e.g. "left_hand"
  /// on Baxter, the flange "panda_link8" on the Panda; the scenario loader takes both from the
  /// manipulability reference when the file does not name them).
  std::string base_link;
  std::string tip_link;
  /// Joints off the chain (the other arm, head_pan) by name, held at these angles.
  std::map<std::string, double> fixed_joints;
  /// The stored manipulability reference m_max was read from (resolved like urdf; "" when code
  /// set m_max directly).
  std::string manipulability_reference;
  /// m_max for the normalised index (from the stored manipulability reference); > 0.
  double m_max = 0.0;

  Eigen::VectorXd q0;     ///< Initial joint angles, inside the limits.
  Eigen::VectorXd qdot0;  ///< Initial joint velocities (empty: zero).
  PathSpec path;
  double duration = 5.0;  ///< Simulated time [s].

  std::vector<ObstacleSpec> obstacles;
  bool self_collision = false;  ///< Also keep the arm away from the robot's other bodies.

  /// The controller preset the options started from ("paper" or "reflex", controller.preset).
  std::string preset = "reflex";
  ik::ControllerOptions controller;  ///< dt is the control period T.
  /// Give the distance rows to the controller. false reproduces the paper's runs without the
  /// distance constraint: the world is still queried and the safety check still records.
  bool obstacle_avoidance = true;

  plant::PlantKind plant = plant::PlantKind::kKinematic;
  plant::DynamicPlantOptions plant_options;
  plant::SeriesElasticOptions series_elastic;

  /// Dense safety check: sub-steps per tick at which the true distances are evaluated (≥ 10).
  int safety_substeps = 10;

  std::vector<FaultSpec> faults;
  OutputSpec output;
};

}  // namespace reflex::engine
