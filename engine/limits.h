#pragma once

/// @file
/// Every limit a Scenario must satisfy before it runs, in one place: the Simulator's constructor
/// enforces them (engine/simulator.h) and the scenario loader (scenarios/scenario_loader.h) calls
/// the very same checks, Simulator::Check(), on every run it expands, so a scenario that loads
/// runs: the loader adds FILE:LINE:COL to the key that ScenarioError names.
///
/// The limits and why:
///  - safety_substeps in [kMinSafetySubsteps, kMaxSafetySubsteps]: the dense check needs at least
///    10 samples per tick to bound what happens between the ticks (engine/simulator.h), and more
///    than 1000 per tick only costs time (each sub-step is a forward kinematics and one distance
///    query per nearby pair);
///  - at most kMaxObstacles obstacles: the records' nearest-16 selection refreshes a lower bound
///    of every obstacle's distance at its epochs (CollisionWorld::NearestObstacles), a rebuild of
///    the far obstacles' wake-up queue (a run started again, a new motion law) is linear in them,
///    and so is the certified check's scan of the obstacles when a fast one is about; a tick
///    itself touches only the near ones and the far ones whose wake-up time has come;
///  - duration: at least one tick (llround(duration / T) ≥ 1) and at most kMaxTicks ticks, so
///    that one run's records stay bounded in memory (kRecordBytesPerTick bytes per tick,
///    engine/simulator.h);
///  - path waypoints: |position| ≤ kMaxPathPosition and |rotation| ≤ kMaxPathRotation, and the
///    reference evaluated over the whole duration finite (ReferencePath::FirstNonFinite): a
///    rotation of 1e154 rad overflows |r|² and made every tick's reference NaN;
///  - no obstacle within the security distance d_s of the arm at t = 0;
///  - controller.preset "paper" or "reflex"; the relaxation's bounds delta_upper ≥ 0 and
///    delta_lower ≤ 0, each named by its key;
///  - the controller's options (ik::ControllerOptions::IsValid), the plant's options (the plant's
///    constructor), the initial q inside the joint limits, the faults' times and obstacles.

#include <string>
#include <utility>

#include "ik/errors.h"

namespace reflex::engine {

inline constexpr int kMinSafetySubsteps = 10;
inline constexpr int kMaxSafetySubsteps = 1000;
/// The most obstacles a scenario may have.
inline constexpr int kMaxObstacles = 4096;
/// The longest run: 10⁵ ticks (1000 s at T = 0.01 s). A run holds kRecordBytesPerTick bytes of
/// records per tick in memory until its files are written (2944 bytes on x86-64 with
/// kMaxJoints = 16 and kMaxRecordedObstacles = 16: engine/simulator.h), so one run's records
/// take at most kMaxTicks · kRecordBytesPerTick = 294 MB, under kMaxRunRecordBytes (checked at
/// compile time).
inline constexpr long kMaxTicks = 100'000;
/// The bound on one run's records in memory [bytes].
inline constexpr long kMaxRunRecordBytes = 512L << 20;
/// The largest waypoint position (offset or absolute) [m]: far beyond any arm's reach, small
/// enough that differences and squares of positions stay finite and exact to < 1 nm.
inline constexpr double kMaxPathPosition = 1e3;
/// The largest waypoint rotation vector [rad]: a rotation is only defined modulo 2π, and at
/// 1e3 rad the angle still has 13 exact decimals.
inline constexpr double kMaxPathRotation = 1e3;

/// The bounds of the scenario file's integer and rate keys that no engine check covers (the loader
/// reads them: scenarios/scenario_loader.cc and scenarios/loader/registry.cc), kept here beside
/// the others so that every limit has one home.
inline constexpr int kMaxQpIterations = 1'000'000;   ///< controller.qp.max_iterations.
inline constexpr long kMaxCvodeSteps = 100'000'000;  ///< plant.max_steps.
inline constexpr int kMaxFaultTicks = 1'000'000;     ///< faults[].ticks.
inline constexpr int kMaxFilmStrip = 1000;           ///< output.film_strip (frames).
inline constexpr int kMaxImageSize = 4096;           ///< output.width and height [pixels].
inline constexpr double kMaxVideoFps = 1000.0;       ///< output.video_fps [frames/s].

/// A scenario that breaks one of the limits above. key() is the scenario file's key it concerns
/// (dotted, list items as `obstacles[3]`, `path.waypoints[0].rotation`, `initial.q[2]`);
/// message() says what was found, what is expected and the fix; what() is
/// "SOURCE: error: KEY: MESSAGE".
class ScenarioError : public InputError {
 public:
  ScenarioError(const std::string& source, std::string key, std::string message)
      : InputError(source + ": error: " + key + ": " + message),
        key_(std::move(key)),
        message_(std::move(message)) {}
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string key_;
  std::string message_;
};

}  // namespace reflex::engine
