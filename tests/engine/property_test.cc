// Closed-loop property campaign: ≥ 500 seeded random runs of the whole loop (Simulator: world,
// distances, controller, plant, dense safety check) on Baxter's left arm, with invariants checked
// at every control tick and, through the dense-check fields, at every sub-step.
//
// What is drawn (run index i, generator seeded by (kSeed, i, attempt)):
//  - q0 uniform in [q_min + 0.3, q_max − 0.3] rad (outside the joint dampers' influence zone);
//  - a hand path of 1 or 2 waypoints, offsets of ≤ 0.15 m from the start pose and rotations of
//    ≤ 0.3 rad, cubic, quintic or linear timing, each segment slow enough that the reference's
//    peak speed is ≤ kHandSpeed = 0.3 m/s and ≤ 1 rad/s (so the goal is reachable in general; a
//    goal at the edge of the workspace, or behind an obstacle, shows up as a reported fallback);
//  - 1–2 spheres (half the runs) or 3–8, of radius 0.02–0.08 m, each placed 0.06–0.3 m (pushed
//    out until ≥ d_s + 5 mm from the arm) from the origin of a random link from the elbow on
//    (link poses from a probe CollisionWorld at q0), so that the distance rows bind; motion laws:
//    static, constant velocity towards the link, linear oscillation, circle, Catmull–Rom and
//    piecewise-linear waypoints, intruder chasing a link;
//  - α = 0 (a quarter of the runs) or log-uniform in [10, 25000], ε ∈ {0, 1}, relaxation on or
//    off, T = 0.01 s, 1–2 s simulated, rigid plant (75 %) or kinematic plant (25 %).
// A draw whose obstacle starts within d_s (the Simulator throws InputError) is redrawn with the
// next attempt.
//
// Obstacle classes. The distance damper keeps d ≥ d_s + μ for the linearised, sampled loop when
// the obstacle's velocity at the tick, which the row uses, describes its motion over the tick:
// an obstacle with acceleration a moves a·T²/2 off that prediction, so with μ = 2e-4 m and
// T = 0.01 s the guarantee needs |a| ≤ 2μ/T² = 4 m/s². And the arm must be able to retreat at the
// obstacle's speed: ξ = 0.5 m/s is the damper's largest closing rate, and the elbow and wrist
// links of Baxter move at well over 0.5 m/s within the joint velocity limits, so the speed bound
// leaves a factor 2.5. Hence the "slow" class (the one that must never violate d_s):
//   |v_obstacle| ≤ v_max = kSlowSpeed = 0.2 m/s and |a_obstacle| ≤ kSlowAcceleration = 2 m/s²,
// measured on each pure law by sampling it every 1 ms over the run (the intruder changes heading
// only at the ticks, where the controller sees it, so only its speed counts). Everything else is
// "fast": speeds 0.3–1.5 m/s, or piecewise-linear waypoints whose velocity jumps mid-tick.
//
// Every dip below d_s must be reported: the record's event bit, dense_min_distance,
// SimulationResult's violation_samples and violations list must agree, and the exact distance at
// the next tick must never be below d_s unless the tick before was flagged. For the fast class
// that is all. For a slow obstacle a dip must also be explained, else the test fails; flagged
// ticks are attributed, in this order, to:
//  1. a reported fallback that gives up the collision rows (kSoftConstraints, a safe stop) on the
//     tick or one of the kExcuseTicks before: a slow obstacle can still pin the arm against a
//     joint limit or squeeze it with another one;
//  2. the episode it continues (the previous tick flagged for cause 1 or 3): the damper brings
//     the arm back out of d_s over several ticks;
//  3. a fast arm: |q̇_cmd| or |q̇| above kFastArm = 2 rad/s on the tick or the kExcuseTicks
//     before. The rows are first order: a witness point under a constant q̇ has an acceleration
//     |J̇ q̇| ≲ R |q̇|² (R ≈ 1 m, the arm's reach), so the row's prediction is off by ½ R |q̇|² T²,
//     which μ covers only while |q̇| ≤ √(2μ/R)/T = 2 rad/s; on the rigid plant a fast arm also
//     cannot brake within a tick (effort limits). See "Findings".
//  4. otherwise, on the rigid plant only, the servo lag: the velocity loop's time constant
//     τ_servo = 5 ms carries the arm on by τ_servo · Δḋ_cmd when the commanded normal velocity
//     jumps; near d_s the row bounds that jump by about 2 v_max, hence kRigidLagDip = 5 ms ·
//     0.4 m/s = 2 mm. On the kinematic plant nothing else is allowed.
//
// Invariants per tick (every one of every run):
//  - no NaN or inf in q, q̇, the command, τ, the hand pose, the reference, m, the errors, the
//    obstacle samples, dense_min_joint_margin (dense_min_distance may be +inf: no pair within d_i);
//  - the run completes (no plant failure);
//  - |q̇_cmd,i| ≤ q̇_max,i (chain.velocity_limits()) exactly, and the controller's own post-solve
//    check (check_failed) is clean;
//  - joints: the measured q and every dense sub-step keep a margin to the limits of at least
//    ρ_s − tolerance, ρ_s = 0.02 rad the joint damper's security distance. Kinematic plant:
//    tolerance 1e-9 (the damper is exact for q += q̇ T with ξ T ≤ ρ_i − ρ_s). Rigid plant: the
//    plant lags the command (5 ms servo) and, when the arm whips at its velocity limits, the
//    effort limits keep it from braking within a tick (seen: w0 still at +0.66 rad/s one tick
//    after a −0.27 rad/s command), so the damper's ρ_s is eaten into (measured down to
//    ρ_s − 17.6 mrad); the tolerance is ρ_s itself: the joints never leave their URDF limits;
//  - joint-limit breaches are events (engine/simulator.h JointLimitEvent): a tick carries
//    kEventJointLimitBreach exactly when its dense margin is negative, every breach event is
//    explained (never `commanded`: the damper's bounds keep q + T q̇_cmd inside the limits; on
//    the kinematic plant there is none at all, on the rigid plant it can only be the plant's),
//    and the event list agrees with the count;
//  - every fallback is reported: fallback ≠ kNone ⇒ first_status ≠ kOptimal or invalid_input,
//    and fallback = kNone ⇒ first_status = qp_status = kOptimal;
//  - the QP used (controller().last_problem(), read after each Simulator::Step()) matches the
//    fallback (7, 13 or 14 variables); when the controller reports it optimal it is solved again
//    from a cold start by a fresh QpSolver: that must be optimal too, with KKT residuals
//    (ComputeKktResiduals) ≤ kKktTolerance both for its own point and for the controller's
//    command substituted into it, and the two points must agree to kCommandTolerance.
// The summary printed at the end counts what was exercised (binding rows, fallbacks by kind,
// dips by class and cause, worst KKT residual, worst joint margin).
//
// Findings (December 2026):
//  - the command could exceed a joint velocity limit by an ulp or two (the QP meets its bounds
//    to its feasibility tolerance): fixed in IkController::SolveProblem, which clamps the QP's x
//    onto the joint bounds; pinned by CommandNeverExceedsTheVelocityLimitsEvenByAnUlp;
//  - cause 3 above is real and unreported by the controller: with the arm above ~2 rad/s (pose
//    feedback on a large error after the path was blocked, K e = 20/s · 0.26 m = 5 m/s; a large
//    α in the relaxed fallback driving the joints to their limits; or the arm still moving fast
//    after a soft-constraint tick) slow obstacles were entered by up to ~3 cm on the rigid plant
//    while the controller reported only kRelaxed or nothing. The Simulator's dense check reports
//    every such dip (violation_samples), so it is not hidden; the campaign counts them. Since
//    then the pose feedback is capped (0.25 m/s, 0.5 rad/s) and the joint dampers limit the
//    command's acceleration to 10 rad/s² by default: the campaign now sees no such tick
//    (before: 266 ticks, up to 18.8 mm inside d_s);
//  - an intermediate version of the collision world that skipped PlaceObstacle() for obstacles
//    whose position had not changed since the last placement lost a fast intruder from
//    ComputeProximity: neither avoided nor seen by the dense check (d = −0.04 m at the ticks with
//    no violation flagged). The "flagged before" invariant caught it; that version was not kept.
//
// Count: kBaseRuns = 500 runs (≈ 15–25 s in Release on two cores). REFLEX_PROPERTY_SCALE (a
// positive number, default 1) multiplies it; under AddressSanitizer the default is 0.1. Only a
// scale ≥ 1 asserts the ≥ 500 of the reliability issue and the coverage counts.
// REFLEX_PROPERTY_ONLY=i runs run i alone and prints its draw and every tick.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/simulator.h"
#include "ik/errors.h"
#include "ik/qp/qp_solver.h"
#include "tests/engine/test_scenarios.h"
#include "world/collision/collision_world.h"

#if defined(__SANITIZE_ADDRESS__)
#define REFLEX_PROPERTY_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REFLEX_PROPERTY_ASAN 1
#endif
#endif

namespace reflex::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kSeed = 20261213;
constexpr int kBaseRuns = 500;
constexpr int kMaxAttempts = 50;
constexpr double kT = 0.01;
constexpr double kJointMarginAtStart = 0.3;  // [rad]
constexpr double kMaxOffset = 0.15;          // [m]
constexpr double kMaxRotation = 0.3;         // [rad]
constexpr double kHandSpeed = 0.3;           // [m/s], peak of the reference
constexpr double kHandRate = 1.0;            // [rad/s], peak of the reference
constexpr double kSlowSpeed = 0.2;           // v_max [m/s], see the file comment
constexpr double kSlowAcceleration = 2.0;    // a_max [m/s²]
constexpr int kExcuseTicks = 3;              // a reported soft/stop fallback this close excuses
constexpr double kKinematicJointTolerance = 1e-9;  // [rad]
constexpr double kRigidJointTolerance = 0.02;      // [rad] = ρ_s: inside the URDF limits
constexpr double kFastArm = 2.0;                   // [rad/s], see the file comment
constexpr double kRigidLagDip = 2e-3;              // [m], servo lag, see the file comment
constexpr double kKktTolerance = 1e-8;             // as tests/qp/qp_campaign_test.cc
constexpr double kCommandTolerance = 1e-7;         // [rad/s], cold re-solve vs the command
constexpr int kMaxReportedFailures = 25;
// The brute-force reference of the certified between-tick check: the sampled check at this many
// instants per tick (the 100-sample brute force).
constexpr int kBruteForceSamples = 100;
constexpr double kPi = 3.14159265358979323846;
constexpr double kProbe = 1e-3;  // radius of the placement probes [m]

double PropertyScale() {
#ifdef REFLEX_PROPERTY_ASAN
  double scale = 0.1;
#else
  double scale = 1.0;
#endif
  if (const char* env = std::getenv("REFLEX_PROPERTY_SCALE")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && std::isfinite(v) && v > 0.0) scale = v;
  }
  return scale;
}

// A portable generator: mt19937_64 from a seed sequence, doubles from its raw 53 bits (the
// standard distributions differ between library implementations).
class Rng {
 public:
  Rng(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
    std::seed_seq seq{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(a >> 32),
                      static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(c)};
    gen_.seed(seq);
  }
  double Uniform(double lo, double hi) {
    const double u = static_cast<double>(gen_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }
  int Int(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(gen_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }
  Eigen::Vector3d UnitVector() {
    for (;;) {
      const Eigen::Vector3d v(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1));
      const double norm = v.norm();
      if (norm > 0.1 && norm <= 1.0) return v / norm;
    }
  }

  // A random direction times a random length in [lo, hi] (drawn in that order).
  Eigen::Vector3d Vector(double lo, double hi) {
    const Eigen::Vector3d u = UnitVector();
    return u * Uniform(lo, hi);
  }

 private:
  std::mt19937_64 gen_;
};

enum class Law {
  kStatic,
  kConstantVelocity,
  kOscillation,
  kCircle,
  kCatmullRom,
  kPiecewiseLinear,
  kIntruder,
  kCount
};
constexpr int kNumLaws = static_cast<int>(Law::kCount);
const char* LawName(Law law) {
  static constexpr std::array<const char*, kNumLaws> kNames = {
      "static",      "const_velocity", "oscillation", "circle",
      "catmull_rom", "piecewise_lin",  "intruder"};
  return kNames[static_cast<int>(law)];
}

struct ObstacleInfo {
  Law law = Law::kStatic;
  bool slow = true;
  double peak_speed = 0.0, peak_acceleration = 0.0;
};

struct RunCase {
  Scenario scenario;
  std::vector<ObstacleInfo> obstacles;
  bool fast = false;  // some obstacle is above the bound
  int attempt = 0;
};

// Peak speed and acceleration of a pure law over [0, duration], sampled every 1 ms.
void MeasureLaw(const world::collision::MotionLaw& law, double duration, ObstacleInfo* info) {
  constexpr double h = 1e-3;
  Eigen::Vector3d previous = law.Evaluate(0.0).v_BSo;
  info->peak_speed = previous.norm();
  info->peak_acceleration = 0.0;
  for (int j = 1; j * h <= duration + kT; ++j) {
    const Eigen::Vector3d v = law.Evaluate(j * h).v_BSo;
    info->peak_speed = std::max(info->peak_speed, v.norm());
    info->peak_acceleration = std::max(info->peak_acceleration, (v - previous).norm() / h);
    previous = v;
  }
}

// The fixed part: the robot, a probe world to place obstacles, the limits.
class Campaign {
 public:
  Campaign()
      : base_(MakeBase()),
        probe_(base_),
        world_(probe_.model(), probe_.chain(), WorldOptions(base_)),
        data_(probe_.chain().MakeData()),
        solver_(probe_.chain().num_joints() + 7, 6 + base_.controller.max_collision_rows + 1,
                base_.controller.qp) {
    for (int j = 0; j < 8; ++j) {
      world_.AddObstacle(world::collision::SphereObstacle(
          "probe_" + std::to_string(j), kProbe,
          world::collision::MakeStaticMotion(Eigen::Vector3d(9, 9, 9))));
    }
    for (int l = 0; l < world_.num_arm_links(); ++l) {
      if (world_.arm_link_frame(l) >= 2) movable_links_.push_back(world_.arm_link_name(l));
    }
  }

  static Scenario MakeBase() {
    Scenario s = testing::BaxterLiftScenario(plant::PlantKind::kRigid);
    s.name = "property";
    s.path.waypoints.clear();
    s.controller.dt = kT;
    return s;
  }
  static world::collision::CollisionWorldOptions WorldOptions(const Scenario& s) {
    world::collision::CollisionWorldOptions o;
    o.influence_distance = s.controller.influence_distance;
    return o;
  }

  const ik::KinematicChain& chain() const { return probe_.chain(); }
  const Scenario& base() const { return base_; }
  ik::qp::QpSolver& solver() { return solver_; }

  // Draws run `index`: the first attempt whose Simulator constructs.
  std::unique_ptr<Simulator> Make(std::uint64_t index, RunCase* c) {
    for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
      Draw(index, attempt, c);
      try {
        return std::make_unique<Simulator>(c->scenario);
      } catch (const InputError&) {
        continue;  // an obstacle within d_s at t = 0 despite the placement: redraw
      }
    }
    return nullptr;
  }

 private:
  void Draw(std::uint64_t index, int attempt, RunCase* c) {
    Rng rng(kSeed, index, static_cast<std::uint64_t>(attempt));
    const ik::KinematicChain& ch = chain();
    const int n = ch.num_joints();
    Scenario s = base_;
    s.name = "property_" + std::to_string(index);
    s.q0.resize(n);
    for (int i = 0; i < n; ++i) {
      s.q0[i] = rng.Uniform(ch.lower_limits()[i] + kJointMarginAtStart,
                            ch.upper_limits()[i] - kJointMarginAtStart);
    }
    s.plant = rng.Chance(0.75) ? plant::PlantKind::kRigid : plant::PlantKind::kKinematic;
    s.plant_options.nominal_q = s.q0;
    s.duration = rng.Int(100, 200) * kT;
    ik::ControllerOptions& o = s.controller;
    o.alpha = rng.Chance(0.25) ? 0.0 : std::pow(10.0, rng.Uniform(1.0, std::log10(25000.0)));
    o.epsilon = rng.Chance(0.3) ? 1.0 : 0.0;
    o.relaxation.enabled = rng.Chance(0.5);

    // The hand path.
    const int segments = rng.Int(1, 2);
    s.path.scaling = static_cast<TimeScaling>(rng.Int(0, 2));
    const double peak = s.path.scaling == TimeScaling::kLinear
                            ? 1.0
                            : (s.path.scaling == TimeScaling::kCubic ? 1.5 : 1.875);
    double t = 0.0;
    Eigen::Vector3d last_p = Eigen::Vector3d::Zero(), last_r = Eigen::Vector3d::Zero();
    for (int w = 0; w < segments; ++w) {
      PathWaypoint wp;
      wp.position = rng.Vector(0.0, kMaxOffset);
      if (rng.Chance(0.5)) wp.rotation = rng.Vector(0.0, kMaxRotation);
      const double shortest = std::max({0.2, peak * (wp.position - last_p).norm() / kHandSpeed,
                                        peak * (wp.rotation - last_r).norm() / kHandRate});
      t += shortest * rng.Uniform(1.0, 2.0);
      wp.time = t;
      last_p = wp.position;
      last_r = wp.rotation;
      s.path.waypoints.push_back(wp);
    }

    // Obstacles, placed with the probe world at q0.
    world_.Update(Fk(s.q0));
    // Half the runs with one or two spheres (a 7-joint arm on a 6-D task has one degree of
    // redundancy: two binding rows already make the strict problem infeasible), half with 3–8.
    const int count = rng.Chance(0.5) ? rng.Int(1, 2) : rng.Int(3, 8);
    c->fast = rng.Chance(0.3);
    c->obstacles.clear();
    s.obstacles.clear();
    for (int j = 0; j < count; ++j) {
      const bool slow = !(c->fast && (j == 0 || rng.Chance(0.4)));
      ObstacleInfo info;
      const double radius = rng.Uniform(0.02, 0.08);
      const std::string link = RandomLink(rng);
      const Eigen::Vector3d p_L = world_.FindLinkPose(link)->translation();
      const Eigen::Vector3d u = rng.UnitVector();
      double gap = rng.Uniform(0.06, 0.3);
      // Push the sphere out along u until it starts at least d_s + 5 mm from the arm.
      Eigen::Vector3d p0 = p_L + u * (radius + gap);
      for (int guard = 0; guard < 20 && SphereDistance(j, p0, radius) < o.security_distance + 5e-3;
           ++guard) {
        gap += 0.03;
        p0 = p_L + u * (radius + gap);
      }
      std::unique_ptr<world::collision::MotionLaw> law =
          MakeLaw(rng, slow, p0, u, p_L, link, RandomLink(rng), s.duration, &info);
      s.obstacles.emplace_back("ball_" + std::to_string(j), radius, std::move(law));
      c->obstacles.push_back(info);
    }
    c->fast = false;
    for (const ObstacleInfo& info : c->obstacles) c->fast = c->fast || !info.slow;
    c->scenario = std::move(s);
    c->attempt = attempt;
  }

  std::unique_ptr<world::collision::MotionLaw> MakeLaw(
      Rng& rng, bool slow, const Eigen::Vector3d& p0, const Eigen::Vector3d& u,
      const Eigen::Vector3d& p_L, const std::string& link, const std::string& other_link,
      double duration, ObstacleInfo* info) {
    const double speed = slow ? rng.Uniform(0.02, kSlowSpeed) : rng.Uniform(0.3, 1.5);
    // Slow: static, constant velocity, oscillation, circle, Catmull–Rom, intruder. Fast: the
    // moving ones at fast speeds, and piecewise-linear waypoints.
    Law law = Law::kStatic;
    if (slow) {
      static constexpr std::array<Law, 6> kSlow = {Law::kStatic,      Law::kConstantVelocity,
                                                   Law::kOscillation, Law::kCircle,
                                                   Law::kCatmullRom,  Law::kIntruder};
      law = kSlow[static_cast<std::size_t>(rng.Int(0, 5))];
    } else {
      static constexpr std::array<Law, 6> kFast = {Law::kConstantVelocity, Law::kOscillation,
                                                   Law::kCircle,           Law::kCatmullRom,
                                                   Law::kPiecewiseLinear,  Law::kIntruder};
      law = kFast[static_cast<std::size_t>(rng.Int(0, 5))];
    }
    info->law = law;
    std::unique_ptr<world::collision::MotionLaw> result;
    switch (law) {
      case Law::kStatic:
        result = world::collision::MakeStaticMotion(p0);
        break;
      case Law::kConstantVelocity: {
        const Eigen::Vector3d dir = (-u + 0.5 * rng.UnitVector()).normalized();
        result = world::collision::MakeConstantVelocityMotion(p0, speed * dir);
        break;
      }
      case Law::kOscillation:
      case Law::kCircle: {
        const double amplitude = rng.Uniform(0.02, 0.1);
        const double omega_max =
            slow ? std::min(speed / amplitude, std::sqrt(kSlowAcceleration / amplitude))
                 : speed / amplitude;
        const double frequency = omega_max * rng.Uniform(0.5, 1.0) / (2.0 * kPi);
        const double phase = rng.Uniform(0.0, 2.0 * kPi);
        if (law == Law::kOscillation) {
          const Eigen::Vector3d axis = rng.Chance(0.5) ? u : rng.UnitVector();
          result = world::collision::MakeLinearOscillation(p0 - amplitude * std::sin(phase) * axis,
                                                           axis, amplitude, frequency, phase);
        } else {
          const Eigen::Vector3d normal = rng.UnitVector();
          const Eigen::Vector3d a = normal.unitOrthogonal(), b = normal.cross(a);
          result = world::collision::MakeCircularMotion(
              p0 - amplitude * (std::cos(phase) * a + std::sin(phase) * b), normal, amplitude,
              frequency, phase);
        }
        break;
      }
      case Law::kCatmullRom:
      case Law::kPiecewiseLinear: {
        const int count = rng.Int(3, 5);
        std::vector<Eigen::Vector3d> positions = {p0};
        std::vector<double> times = {0.0};
        for (int k = 1; k < count; ++k) {
          positions.push_back(p_L + rng.Vector(0.1, 0.25));
          const double length = (positions[k] - positions[k - 1]).norm();
          times.push_back(times.back() + std::max(0.05, length / speed));
        }
        const auto interpolation = law == Law::kCatmullRom
                                       ? world::collision::WaypointInterpolation::kCatmullRom
                                       : world::collision::WaypointInterpolation::kPiecewiseLinear;
        result = world::collision::MakeWaypointMotion(times, positions, interpolation);
        if (slow) {
          // Stretch time until the sampled speed and acceleration are within the bound.
          for (int guard = 0; guard < 40; ++guard) {
            MeasureLaw(*result, duration, info);
            if (info->peak_speed <= kSlowSpeed && info->peak_acceleration <= kSlowAcceleration) {
              break;
            }
            for (double& time : times) time *= 1.25;
            result = world::collision::MakeWaypointMotion(times, positions, interpolation);
          }
        }
        break;
      }
      case Law::kIntruder:
        result =
            world::collision::MakeIntruderMotion(p0, rng.Chance(0.5) ? link : other_link, speed);
        break;
      case Law::kCount:
        break;
    }
    if (law == Law::kIntruder) {
      info->peak_speed = speed;
      info->peak_acceleration = 0.0;  // heading changes only at the ticks (see the file comment)
    } else {
      MeasureLaw(*result, duration, info);
    }
    info->slow = info->peak_speed <= kSlowSpeed && info->peak_acceleration <= kSlowAcceleration;
    return result;
  }

  const ik::KinematicsData& Fk(const Eigen::VectorXd& q) {
    chain().ForwardKinematics(q, &data_);
    return data_;
  }
  // A random link that moves with e0 or a later joint: points on the two shoulder links (frames
  // 0 and 1) lie within a few centimetres of the s0 and s1 axes and can hardly move away, so an
  // obstacle placed there mostly tests the soft fallback, which the other links reach anyway.
  std::string RandomLink(Rng& rng) const {
    return movable_links_[static_cast<std::size_t>(
        rng.Int(0, static_cast<int>(movable_links_.size()) - 1))];
  }
  // Distance from the arm to a sphere of `radius` at p: probe sphere `slot` (radius kProbe) is
  // put there, and distance(sphere) = distance(centre) − radius (exact while it is positive).
  double SphereDistance(int slot, const Eigen::Vector3d& p, double radius) {
    world_.SetObstacleMotion(slot, world::collision::MakeStaticMotion(p));
    world_.SetObstaclesTime(0.0);
    std::array<double, kMaxObstacles> d{};
    world_.ObstacleDistances(d.data());
    return d[static_cast<std::size_t>(slot)] + kProbe - radius;
  }

  Scenario base_;
  Simulator probe_;
  world::collision::CollisionWorld world_;
  ik::KinematicsData data_;
  ik::qp::QpSolver solver_;
  std::vector<std::string> movable_links_;
};

// --- Statistics ------------------------------------------------------------------------------

struct Stats {
  // Ticks with a dip: certified check, sampled at 10 and at 100 instants, certified only.
  long certified_dip_ticks = 0, sampled_dip_ticks = 0, brute_dip_ticks = 0,
       certified_only_ticks = 0;
  int runs = 0, kinematic = 0, rigid = 0, relaxed = 0, second_order = 0, fast_runs = 0;
  long obstacles = 0;
  std::array<long, kNumLaws> laws_slow{}, laws_fast{};
  long redraws = 0;
  long ticks = 0, ticks_with_rows = 0, ticks_binding = 0, ticks_binding_no_fallback = 0;
  int runs_with_rows = 0, runs_binding = 0, runs_with_fallback = 0;
  std::array<long, 4> fallbacks{};
  long kkt_checks = 0;
  double max_kkt = 0.0, max_kkt_command = 0.0, max_command_gap = 0.0;
  double max_speed_ratio = 0.0;
  double worst_margin_kinematic = kInf, worst_margin_rigid = kInf;  // minus ρ_s
  long breach_ticks = 0, breaches = 0, zone_entries = 0;            // joint-limit events
  int slow_violation_runs = 0, fast_violation_runs = 0;
  long slow_violation_samples = 0, fast_violation_samples = 0;
  long slow_excused = 0;
  long fast_arm_ticks = 0;        // slow class, no fallback, |q̇| > kFastArm
  double deepest_fast_arm = 0.0;  // [m] below d_s
  long lag_dip_ticks = 0;         // rigid plant, slow class, no fallback: servo lag
  double deepest_lag_dip =
      0.0;  // [m] below d_s  // flagged ticks with a reported soft/stop fallback nearby
  long fast_flagged_ticks = 0, fast_flagged_with_fallback = 0;
  double deepest_slow = kInf, deepest_fast = kInf;  // smallest distance (m)
  long check_failures = 0;
  int failures = 0;
  std::map<std::string, int> failure_kinds;
  double seconds = 0.0;
};

bool AllFinite(const TickRecord& r) {
  bool ok = r.q.allFinite() && r.qdot.allFinite() && r.command.allFinite() && r.tau.allFinite() &&
            r.p_hand.allFinite() && r.R_hand.coeffs().allFinite() && r.p_ref.allFinite() &&
            r.R_ref.coeffs().allFinite() && std::isfinite(r.diagnostics.m) &&
            std::isfinite(r.diagnostics.position_error) &&
            std::isfinite(r.diagnostics.orientation_error) &&
            std::isfinite(r.diagnostics.slack_norm) &&
            std::isfinite(r.diagnostics.collision_violation) &&
            !std::isnan(r.diagnostics.min_distance) && std::isfinite(r.dense_min_joint_margin) &&
            !std::isnan(r.dense_min_distance) && std::isfinite(r.dense_min_distance_time);
  for (int o = 0; o < r.num_obstacles; ++o) {
    const ObstacleSample& s = r.obstacles[static_cast<std::size_t>(o)];
    ok = ok && s.p_BSo.allFinite() && s.v_BSo.allFinite() && std::isfinite(s.distance) &&
         s.p_link.allFinite() && s.p_obstacle.allFinite();
  }
  return ok;
}

int ExpectedVars(ik::Fallback f, bool relaxed, int n) {
  switch (f) {
    case ik::Fallback::kNone:
      return relaxed ? n + 6 : n;
    case ik::Fallback::kRelaxed:
      return n + 6;
    case ik::Fallback::kSoftConstraints:
      return n + 7;
    case ik::Fallback::kSafeStop:
      return -1;
  }
  return -1;
}

class Checker {
 public:
  Checker(Campaign* campaign, Stats* stats) : campaign_(*campaign), stats_(*stats) {}

  void Fail(std::uint64_t index, const std::string& what) {
    // Counted by kind: the message up to its first number.
    ++stats_.failure_kinds[what.substr(
        0, std::min<std::size_t>(what.find_first_of("-0123456789"), 48))];
    if (++stats_.failures <= kMaxReportedFailures) {
      ADD_FAILURE() << "run " << index << ": " << what << " (replay: REFLEX_PROPERTY_ONLY=" << index
                    << ")";
    }
  }

  void Run(std::uint64_t index, bool verbose) {
    RunCase c;
    std::unique_ptr<Simulator> sim = campaign_.Make(index, &c);
    if (sim == nullptr) {
      Fail(index, "no valid draw in " + std::to_string(kMaxAttempts) + " attempts");
      return;
    }
    const Scenario& s = c.scenario;
    const ik::KinematicChain& chain = sim->chain();
    const int n = chain.num_joints();
    const ik::ControllerOptions& o = sim->controller().options();
    const double rho_s = o.joint_damper.security;
    const bool rigid = s.plant == plant::PlantKind::kRigid;
    const double joint_tolerance = rigid ? kRigidJointTolerance : kKinematicJointTolerance;
    ++stats_.runs;
    stats_.redraws += c.attempt;
    (rigid ? stats_.rigid : stats_.kinematic)++;
    stats_.relaxed += o.relaxation.enabled;
    stats_.second_order += o.epsilon > 0.0 && o.alpha > 0.0;
    stats_.fast_runs += c.fast;
    stats_.obstacles += static_cast<long>(c.obstacles.size());
    for (const ObstacleInfo& info : c.obstacles) {
      (info.slow ? stats_.laws_slow : stats_.laws_fast)[static_cast<std::size_t>(info.law)]++;
    }
    if (verbose) {
      std::printf("run %llu attempt %d: plant %s, alpha %g, epsilon %g, relaxed %d, %g s\n",
                  static_cast<unsigned long long>(index), c.attempt, ToString(s.plant), o.alpha,
                  o.epsilon, o.relaxation.enabled ? 1 : 0, s.duration);
      for (std::size_t j = 0; j < c.obstacles.size(); ++j) {
        std::printf("  obstacle %zu: %s, r %.3f, %s, peak v %.3f m/s, a %.3f m/s^2\n", j,
                    LawName(c.obstacles[j].law), s.obstacles[j].radius,
                    c.obstacles[j].slow ? "slow" : "fast", c.obstacles[j].peak_speed,
                    c.obstacles[j].peak_acceleration);
      }
    }

    bool any_rows = false, any_binding = false, any_fallback = false;
    sim->Reset();
    bool more = true;
    while (more) {
      more = sim->Step();
      const SimulationResult& result = sim->result();
      const std::size_t k = result.ticks.size() - 1;
      const TickRecord& r = result.ticks[k];
      const ik::TickDiagnostics& d = r.diagnostics;
      const std::string at = " at tick " + std::to_string(k);
      ++stats_.ticks;
      if (verbose) {
        double dmin = kInf;
        for (int q = 0; q < r.num_obstacles; ++q) {
          dmin = std::min(dmin, r.obstacles[static_cast<std::size_t>(q)].distance);
        }
        std::printf(
            "t %.2f fallback %s first %s rows %d d %.6f dense %.6f soft %.3g events %u "
            "e_p %.4f |cmd| %.3f\n",
            r.t, ik::ToString(d.fallback), ik::qp::ToString(d.first_status), d.collision_rows, dmin,
            r.dense_min_distance, d.collision_violation, r.events, d.position_error,
            r.command.norm());
      }
      if (!AllFinite(r)) Fail(index, "non-finite record" + at);
      // Velocity limits, exactly.
      for (int i = 0; i < n; ++i) {
        const double ratio = std::abs(r.command[i]) / chain.velocity_limits()[i];
        stats_.max_speed_ratio = std::max(stats_.max_speed_ratio, ratio);
        if (!(std::abs(r.command[i]) <= chain.velocity_limits()[i])) {
          char excess[64];
          std::snprintf(excess, sizeof(excess), "%.3g",
                        std::abs(r.command[i]) - chain.velocity_limits()[i]);
          Fail(index, "command beyond its velocity limit, joint " + std::to_string(i) + " by " +
                          excess + at);
        }
      }
      if (d.check_failed) {
        ++stats_.check_failures;
        Fail(index, "post-solve check failed by " + std::to_string(d.check_violation) + at);
      }
      // Joint limits: the measured q and the dense sub-steps.
      double margin = r.dense_min_joint_margin;
      for (int i = 0; i < n; ++i) {
        margin =
            std::min({margin, r.q[i] - chain.lower_limits()[i], chain.upper_limits()[i] - r.q[i]});
      }
      double& worst = rigid ? stats_.worst_margin_rigid : stats_.worst_margin_kinematic;
      worst = std::min(worst, margin - rho_s);
      if (!(margin >= rho_s - joint_tolerance)) {
        Fail(index, "joint margin " + std::to_string(margin) + " rad below rho_s - tolerance" + at);
      }
      // Joint-limit breaches are events: the tick's bit says whether the dense check saw a joint
      // beyond its URDF limit, and every breach is explained. The controller's damper never
      // commands a crossing (q + T q̇_cmd stays inside), so a breach may only be the plant's: on
      // the rigid plant the servo lag and the effort limits (see the margin tolerance above);
      // on the kinematic plant (q ← q + T q̇_cmd exactly) nothing explains one.
      const bool breach_bit = (r.events & kEventJointLimitBreach) != 0;
      if (breach_bit != (margin < 0.0)) {
        Fail(index, "breach event bit " + std::to_string(breach_bit) + " but joint margin " +
                        std::to_string(margin) + at);
      }
      if (breach_bit) {
        ++stats_.breach_ticks;
        if (!rigid) Fail(index, "joint beyond its limit on the kinematic plant" + at);
      }
      // Fallbacks reported.
      stats_.fallbacks[static_cast<std::size_t>(d.fallback)]++;
      any_fallback = any_fallback || d.fallback != ik::Fallback::kNone;
      if (d.fallback != ik::Fallback::kNone) {
        if (d.first_status == ik::qp::QpStatus::kOptimal && !d.invalid_input) {
          Fail(index, std::string("fallback ") + ik::ToString(d.fallback) +
                          " with an optimal first status" + at);
        }
      } else if (d.first_status != ik::qp::QpStatus::kOptimal ||
                 d.qp_status != ik::qp::QpStatus::kOptimal || d.invalid_input) {
        Fail(index, "no fallback reported but the QP was not optimal" + at);
      }
      if (d.collision_rows > 0) {
        ++stats_.ticks_with_rows;
        any_rows = true;
      }
      // The QP: matches the fallback, and is optimal when the controller says so.
      if (d.fallback != ik::Fallback::kSafeStop && d.qp_status == ik::qp::QpStatus::kOptimal) {
        const ik::qp::QpProblem& p = sim->controller().last_problem();
        if (p.num_vars() != ExpectedVars(d.fallback, o.relaxation.enabled, n)) {
          Fail(index, "last_problem has " + std::to_string(p.num_vars()) + " variables" + at);
        } else {
          any_binding = CheckQp(index, p, r.command, d, at) || any_binding;
        }
      }
    }

    const SimulationResult& result = sim->result();
    if (!result.completed) Fail(index, "plant failure: " + result.failure);
    // Every breach event is explained: none was commanded (the command alone would have kept the
    // joint inside its limits), and the list agrees with the counts.
    {
      int breaches = 0;
      for (const JointLimitEvent& e : result.joint_events) {
        if (e.kind != JointLimitEvent::kBreach) continue;
        ++breaches;
        if (e.commanded) {
          Fail(index, "commanded breach of joint " + std::to_string(e.joint) +
                          " at t = " + std::to_string(e.t));
        }
      }
      if (static_cast<int>(result.joint_events.size()) < kMaxRecordedJointEvents &&
          breaches != result.joint_breaches) {
        Fail(index, "breach events listed " + std::to_string(breaches) + " but counted " +
                        std::to_string(result.joint_breaches));
      }
      stats_.breaches += result.joint_breaches;
      stats_.zone_entries += result.joint_zone_entries;
    }
    if (static_cast<int>(result.ticks.size()) != sim->num_ticks()) {
      Fail(index, "ticks recorded: " + std::to_string(result.ticks.size()));
    }
    CheckViolations(index, c, *sim);
    CompareChecks(index, c, *sim);
    stats_.runs_with_rows += any_rows;
    stats_.runs_binding += any_binding;
    stats_.runs_with_fallback += any_fallback;
  }

 private:
  // Re-solves the controller's QP from cold; returns whether a collision row binds.
  bool CheckQp(std::uint64_t index, const ik::qp::QpProblem& p, const ik::JointVector& command,
               const ik::TickDiagnostics& d, const std::string& at) {
    ik::qp::QpSolver& solver = campaign_.solver();
    const ik::qp::QpResult res = solver.Solve(p);
    ++stats_.kkt_checks;
    if (res.status != ik::qp::QpStatus::kOptimal) {
      Fail(index,
           std::string("cold re-solve of an optimal QP: ") + ik::qp::ToString(res.status) + at);
      return false;
    }
    const int n = static_cast<int>(command.size());
    const Eigen::VectorXd x = solver.x();
    const ik::qp::KktResiduals own =
        ik::qp::ComputeKktResiduals(p, x, solver.y_rows(), solver.y_bounds());
    Eigen::VectorXd x_command = x;
    x_command.head(n) = command;
    const ik::qp::KktResiduals mine =
        ik::qp::ComputeKktResiduals(p, x_command, solver.y_rows(), solver.y_bounds());
    const double gap = (x.head(n) - command).cwiseAbs().maxCoeff();
    stats_.max_kkt = std::max(stats_.max_kkt, own.Max());
    stats_.max_kkt_command = std::max(stats_.max_kkt_command, mine.Max());
    stats_.max_command_gap = std::max(stats_.max_command_gap, gap);
    if (!(own.Max() <= kKktTolerance) || !(mine.Max() <= kKktTolerance)) {
      Fail(index, "KKT residual " + std::to_string(std::max(own.Max(), mine.Max())) + at);
    }
    if (!(gap <= kCommandTolerance)) {
      Fail(index, "command differs from the cold re-solve by " + std::to_string(gap) + at);
    }
    // Collision rows are rows 6 … 6 + collision_rows − 1 (ik_controller.cc, FillProblem).
    bool binding = false;
    for (int r = 0; r < d.collision_rows; ++r) {
      binding = binding || solver.y_rows()[6 + r] != 0.0;
    }
    stats_.ticks_binding += binding;
    stats_.ticks_binding_no_fallback += binding && d.fallback == ik::Fallback::kNone;
    return binding;
  }

  void CheckViolations(std::uint64_t index, const RunCase& c, const Simulator& sim) {
    const SimulationResult& result = sim.result();
    const double d_s = sim.controller().options().security_distance;
    const std::vector<TickRecord>& ticks = result.ticks;
    const int K = static_cast<int>(ticks.size());
    long flagged = 0;
    for (int k = 0; k < K; ++k) {
      const TickRecord& r = ticks[static_cast<std::size_t>(k)];
      const bool flag = (r.events & kEventSecurityViolation) != 0;
      flagged += flag;
      if (flag != (r.dense_min_distance < d_s)) {
        Fail(index, "tick " + std::to_string(k) + ": violation flag and dense minimum disagree");
      }
      if (!(r.dense_min_distance >= result.min_distance)) {
        Fail(index, "tick " + std::to_string(k) + ": dense minimum below the run's minimum");
      }
      // The exact distance at the next tick is the dense check's last sub-step of this one.
      if (k + 1 < K) {
        const TickRecord& next = ticks[static_cast<std::size_t>(k) + 1];
        for (int o = 0; o < next.num_obstacles; ++o) {
          if (next.obstacles[static_cast<std::size_t>(o)].distance < d_s - 1e-9 && !flag) {
            Fail(index, "tick " + std::to_string(k + 1) + ": obstacle " + std::to_string(o) +
                            " within d_s at the tick, not flagged by the dense check before");
          }
        }
      }
    }
    if ((result.violation_samples > 0) != (flagged > 0)) {
      Fail(index, "violation_samples " + std::to_string(result.violation_samples) +
                      " but flagged ticks " + std::to_string(flagged));
    }
    const long recorded =
        std::min<long>(result.violation_samples, SimulationResult::kMaxRecordedViolations);
    if (static_cast<long>(result.violations.size()) != recorded) {
      Fail(index, "violations list size " + std::to_string(result.violations.size()));
    }
    // Why a flagged tick dipped: the controller reported, on it or on one of the kExcuseTicks
    // ticks before, that it gave up the collision rows (kSoftConstraints, a safe stop); or the
    // arm moved faster than the first-order rows are good for (|q̇| > kFastArm, see the file
    // comment); or neither. A flagged tick right after a soft or fast-arm one continues that
    // episode: the damper brings the arm back out of d_s over several ticks.
    enum Cause : char { kCauseNone, kCauseSoft, kCauseFastArm, kCauseUnexplained };
    std::vector<Cause> cause(static_cast<std::size_t>(K), kCauseNone);
    for (int k = 0; k < K; ++k) {
      const TickRecord& r = ticks[static_cast<std::size_t>(k)];
      if (!(r.events & kEventSecurityViolation)) continue;
      bool soft = false;
      double arm_speed = 0.0;
      for (int j = std::max(0, k - kExcuseTicks); j <= k; ++j) {
        const TickRecord& rj = ticks[static_cast<std::size_t>(j)];
        soft = soft || rj.diagnostics.fallback == ik::Fallback::kSoftConstraints ||
               rj.diagnostics.fallback == ik::Fallback::kSafeStop || (rj.events & kEventSafeStop);
        arm_speed = std::max({arm_speed, rj.command.norm(), rj.qdot.norm()});
      }
      const Cause previous = k > 0 ? cause[static_cast<std::size_t>(k) - 1] : kCauseNone;
      Cause why = kCauseUnexplained;
      if (soft) {
        why = kCauseSoft;
      } else if (previous == kCauseSoft || previous == kCauseFastArm) {
        why = previous;
      } else if (arm_speed > kFastArm) {
        why = kCauseFastArm;
      }
      cause[static_cast<std::size_t>(k)] = why;
    }
    const bool rigid = sim.scenario().plant != plant::PlantKind::kKinematic;
    bool slow_run_violation = false, fast_run_violation = false;
    int last_tick = -1;
    for (const SecurityViolation& v : result.violations) {
      // Violations are in (t_k, t_k + T] (the certified check may evaluate just after t_k).
      const int k = static_cast<int>(std::ceil(v.t / kT - 1e-9)) - 1;
      if (k < 0 || k >= K || v.obstacle < 0 || v.obstacle >= static_cast<int>(c.obstacles.size()) ||
          !(v.distance < d_s)) {
        Fail(index, "malformed violation at t = " + std::to_string(v.t));
        continue;
      }
      const TickRecord& r = ticks[static_cast<std::size_t>(k)];
      if (!(r.events & kEventSecurityViolation) || v.distance < r.dense_min_distance) {
        Fail(index, "violation at t = " + std::to_string(v.t) + " not in its tick's record");
      }
      bool any_fallback = false;
      for (int j = std::max(0, k - kExcuseTicks); j <= std::min(K - 1, k + 1); ++j) {
        any_fallback = any_fallback || ticks[static_cast<std::size_t>(j)].diagnostics.fallback !=
                                           ik::Fallback::kNone;
      }
      const bool new_tick = k != last_tick;
      last_tick = k;
      const ObstacleInfo& info = c.obstacles[static_cast<std::size_t>(v.obstacle)];
      if (!info.slow) {
        fast_run_violation = true;
        ++stats_.fast_violation_samples;
        stats_.deepest_fast = std::min(stats_.deepest_fast, v.distance);
        if (new_tick) {
          ++stats_.fast_flagged_ticks;
          stats_.fast_flagged_with_fallback += any_fallback;
        }
        continue;
      }
      slow_run_violation = true;
      ++stats_.slow_violation_samples;
      const Cause why = cause[static_cast<std::size_t>(k)];
      if (why == kCauseSoft) {
        stats_.slow_excused += new_tick;
        stats_.deepest_slow = std::min(stats_.deepest_slow, v.distance);
        continue;
      }
      const double depth = d_s - v.distance;
      if (why == kCauseFastArm) {
        stats_.fast_arm_ticks += new_tick;
        stats_.deepest_fast_arm = std::max(stats_.deepest_fast_arm, depth);
        continue;
      }
      if (rigid) {
        stats_.lag_dip_ticks += new_tick;
        stats_.deepest_lag_dip = std::max(stats_.deepest_lag_dip, depth);
      }
      if (!rigid || depth > kRigidLagDip) {
        Fail(index, std::string(ToString(sim.scenario().plant)) + " plant: slow obstacle " +
                        std::to_string(v.obstacle) + " (" + LawName(info.law) + ") " +
                        std::to_string(depth * 1e3) +
                        " mm inside d_s at t = " + std::to_string(v.t) +
                        " with the arm slow and no soft-constraint fallback reported");
      }
    }
    stats_.slow_violation_runs += slow_run_violation;
    stats_.fast_violation_runs += fast_run_violation;
  }

  // The certified between-tick check (the Simulator's default) against brute force: the same run
  // with the sampled check at the scenario's safety_substeps (10) and at 100 instants per tick
  // (the check only records, so the three runs follow the same trajectory bit for bit). Every
  // tick on which either sampled check sees a dip below d_s must be flagged by the certified one.
  void CompareChecks(std::uint64_t index, const RunCase& c, const Simulator& certified) {
    Simulator sampled(c.scenario);
    sampled.set_safety_check(Simulator::SafetyCheck::kSampled);
    Scenario brute_scenario = c.scenario;
    brute_scenario.safety_substeps = kBruteForceSamples;
    Simulator brute(brute_scenario);
    brute.set_safety_check(Simulator::SafetyCheck::kSampled);
    const std::vector<TickRecord>& a = certified.result().ticks;
    const std::vector<TickRecord>& b = sampled.Run().ticks;
    const std::vector<TickRecord>& x = brute.Run().ticks;
    if (a.size() != b.size() || a.size() != x.size()) {
      Fail(index, "check comparison: the runs differ in length");
      return;
    }
    for (std::size_t k = 0; k < a.size(); ++k) {
      const bool flag = (a[k].events & kEventSecurityViolation) != 0;
      const bool flag10 = (b[k].events & kEventSecurityViolation) != 0;
      const bool flag100 = (x[k].events & kEventSecurityViolation) != 0;
      if (!(a[k].q == x[k].q) || !(a[k].command == x[k].command)) {
        Fail(index, "check comparison: the runs diverge at tick " + std::to_string(k));
        return;
      }
      stats_.certified_dip_ticks += flag;
      stats_.sampled_dip_ticks += flag10;
      stats_.brute_dip_ticks += flag100;
      stats_.certified_only_ticks += flag && !flag10 && !flag100;
      if ((flag10 || flag100) && !flag) {
        Fail(index, "tick " + std::to_string(k) + ": the " + (flag100 ? "100" : "10") +
                        "-sample check sees a dip below d_s that the certified check misses");
      }
    }
  }

  Campaign& campaign_;
  Stats& stats_;
};

void PrintSummary(const Stats& s, double scale) {
  std::printf("Closed-loop property campaign, %d runs (REFLEX_PROPERTY_SCALE = %g), %.1f s:\n",
              s.runs, scale, s.seconds);
  std::printf(
      "  plants: %d rigid, %d kinematic; %d relaxed, %d second-order (eps = 1, alpha > 0)"
      "; %ld redraws\n",
      s.rigid, s.kinematic, s.relaxed, s.second_order, s.redraws);
  std::printf("  obstacles: %ld in all; runs with a fast obstacle: %d\n", s.obstacles, s.fast_runs);
  std::printf("  %-16s %6s %6s\n", "law", "slow", "fast");
  for (int l = 0; l < kNumLaws; ++l) {
    std::printf("  %-16s %6ld %6ld\n", LawName(static_cast<Law>(l)),
                s.laws_slow[static_cast<std::size_t>(l)], s.laws_fast[static_cast<std::size_t>(l)]);
  }
  std::printf(
      "  ticks: %ld; with collision rows: %ld (%d runs); with a binding row: %ld (%d runs), "
      "%ld of them solved without a fallback\n",
      s.ticks, s.ticks_with_rows, s.runs_with_rows, s.ticks_binding, s.runs_binding,
      s.ticks_binding_no_fallback);
  std::printf("  fallback ticks: relaxed %ld, soft_constraints %ld, safe_stop %ld (%d runs)\n",
              s.fallbacks[1], s.fallbacks[2], s.fallbacks[3], s.runs_with_fallback);
  std::printf(
      "  violations, slow class: %d runs, %ld samples; %ld flagged ticks after a reported "
      "soft/stop fallback (deepest %.4g m);\n    without one: %ld ticks with the arm "
      "above %g rad/s (deepest %.3g mm inside d_s), %ld rigid-plant servo-lag ticks (deepest "
      "%.3g mm)\n",
      s.slow_violation_runs, s.slow_violation_samples, s.slow_excused,
      s.slow_excused > 0 ? s.deepest_slow : 0.0, s.fast_arm_ticks, kFastArm,
      s.deepest_fast_arm * 1e3, s.lag_dip_ticks, s.deepest_lag_dip * 1e3);
  std::printf(
      "  violations, fast class: %d runs, %ld samples in %ld ticks (%ld with a fallback "
      "within the ticks around), deepest %.4g m\n",
      s.fast_violation_runs, s.fast_violation_samples, s.fast_flagged_ticks,
      s.fast_flagged_with_fallback, s.fast_violation_samples > 0 ? s.deepest_fast : 0.0);
  std::printf(
      "  KKT re-solves: %ld, max residual %.2e (own point), %.2e (the command); max "
      "|command - cold optimum| %.2e rad/s\n",
      s.kkt_checks, s.max_kkt, s.max_kkt_command, s.max_command_gap);
  std::printf(
      "  max |qdot_cmd| / qdot_max %.6f; worst joint margin - rho_s: kinematic %.3g rad, "
      "rigid %.3g rad; check failures %ld; invariant failures %d\n",
      s.max_speed_ratio, s.worst_margin_kinematic, s.worst_margin_rigid, s.check_failures,
      s.failures);
  std::printf("  joint-limit events: %ld zone entries, %ld breaches (%ld ticks)\n", s.zone_entries,
              s.breaches, s.breach_ticks);
  std::printf(
      "  between-tick checks, ticks with a dip: certified %ld, sampled (10) %ld, brute force "
      "(%d) %ld, certified only %ld\n",
      s.certified_dip_ticks, s.sampled_dip_ticks, kBruteForceSamples, s.brute_dip_ticks,
      s.certified_only_ticks);
  for (const auto& [kind, count] : s.failure_kinds) {
    std::printf("  failures of kind '%s...': %d\n", kind.c_str(), count);
  }
}

// Found by the campaign: with a joint-velocity bound active, the QP's x can exceed it by an
// ulp or two (|q̇_cmd| = 1.5000000000000002 on a 1.5 rad/s joint): the solver meets bounds to
// its feasibility tolerance, not exactly. The URDF limit is a hard contract of the command, so
// the controller clamps the QP's x to the joint bounds it gave the QP (a move of at most that
// tolerance). Here: hand references far faster than the arm, so bounds saturate.
TEST(ClosedLoopPropertyTest, CommandNeverExceedsTheVelocityLimitsEvenByAnUlp) {
  const Simulator probe(testing::BaxterLiftScenario());
  const ik::KinematicChain& chain = probe.chain();
  ik::ControllerOptions options;
  // From rest, the default acceleration limit (10 rad/s²) would keep every command far below
  // the velocity limits; this test is about those limits.
  options.joint_damper.max_acceleration = std::numeric_limits<double>::infinity();
  ik::IkController controller(chain, options);
  ik::KinematicsData data = chain.MakeData();
  Rng rng(kSeed, 0, 0);
  int saturated = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) {
      q[i] = rng.Uniform(chain.lower_limits()[i] + 0.3, chain.upper_limits()[i] - 0.3);
    }
    chain.ForwardKinematics(q, &data);
    ik::TipReference reference;
    reference.X_BT = data.X_BT;
    reference.V.head<3>() = rng.Vector(0.5, 3.0);
    reference.V.tail<3>() = rng.Vector(0.0, 3.0);
    controller.Reset();
    const ik::JointVector& command = controller.Tick(0.0, q, reference, nullptr, 0);
    for (int i = 0; i < chain.num_joints(); ++i) {
      saturated += std::abs(command[i]) >= chain.velocity_limits()[i] - 1e-12;
      ASSERT_LE(std::abs(command[i]), chain.velocity_limits()[i])
          << "trial " << trial << ", joint " << i << ": excess "
          << std::abs(command[i]) - chain.velocity_limits()[i];
    }
  }
  EXPECT_GT(saturated, 100);  // the bounds were active
}

TEST(ClosedLoopPropertyTest, RandomRunsKeepEveryInvariant) {
  const double scale = PropertyScale();
  const int runs = std::max(1, static_cast<int>(std::lround(kBaseRuns * scale)));
  Campaign campaign;
  Stats stats;
  Checker checker(&campaign, &stats);
  const auto start = std::chrono::steady_clock::now();
  if (const char* only = std::getenv("REFLEX_PROPERTY_ONLY")) {
    checker.Run(std::strtoull(only, nullptr, 10), true);
  } else {
    for (int i = 0; i < runs; ++i) checker.Run(static_cast<std::uint64_t>(i), false);
    if (scale >= 1.0) {
      EXPECT_GE(stats.runs, kBaseRuns);
    }
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  PrintSummary(stats, scale);
  EXPECT_EQ(stats.failures, 0);
  if (std::getenv("REFLEX_PROPERTY_ONLY") == nullptr && scale >= 1.0) {
    // The campaign must exercise what it claims to check (today: 451 of 500 runs with a binding
    // row, 12,810 binding ticks solved without a fallback, 149 runs with a fast obstacle, both
    // fallbacks by the thousand, dips in both classes).
    EXPECT_GT(stats.runs_binding, runs / 2);
    EXPECT_GT(stats.ticks_binding_no_fallback, 1000);
    EXPECT_GT(stats.fast_runs, runs / 10);
    EXPECT_GT(stats.kinematic, runs / 10);
    EXPECT_GT(stats.fallbacks[static_cast<std::size_t>(ik::Fallback::kRelaxed)], 100);
    EXPECT_GT(stats.fallbacks[static_cast<std::size_t>(ik::Fallback::kSoftConstraints)], 100);
    EXPECT_GT(stats.fast_violation_runs, 0);
    // The check comparison is not vacuous: both brute-force checks see dips (today: see the
    // summary line "between-tick checks").
    EXPECT_GT(stats.sampled_dip_ticks, 0);
    EXPECT_GT(stats.brute_dip_ticks, 0);
  }
}

}  // namespace
}  // namespace reflex::engine
