#include "engine/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include <Eigen/Cholesky>

#include "engine/plant/plant_registry.h"
#include "engine/plant/rigid_body_dynamics.h"
#include "ik/errors.h"
#include "world/collision/motion_registry.h"
#include "world/urdf_loader.h"

namespace reflex::engine {
namespace {

using Clock = std::chrono::steady_clock;

// An obstacle displaced by `offset` from time `t_jump` on (the kObstacleJump fault).
class JumpMotion final : public world::collision::MotionLaw {
 public:
  JumpMotion(std::unique_ptr<world::collision::MotionLaw> inner, double t_jump,
             Eigen::Vector3d offset)
      : inner_(std::move(inner)), t_jump_(t_jump), offset_(std::move(offset)) {}
  world::collision::MotionState Evaluate(double t) const override {
    world::collision::MotionState s = inner_->Evaluate(t);
    if (t >= t_jump_) s.p_BSo += offset_;
    return s;
  }
  void Advance(double t, const world::collision::LinkPoseSource& links) override {
    inner_->Advance(t, links);
  }
  bool IsStateful() const override { return inner_->IsStateful(); }
  std::unique_ptr<world::collision::MotionLaw> Clone() const override {
    return std::make_unique<JumpMotion>(inner_->Clone(), t_jump_, offset_);
  }
  // The law without the jump: the jump is the scenario's fault (Scenario::faults), not the law's.
  world::collision::MotionSpec Describe() const override { return inner_->Describe(); }
  void Validate(const std::string& name) const override { inner_->Validate(name); }
  world::collision::MotionBound BoundOver(double t0, double t1) const override {
    world::collision::MotionBound b = inner_->BoundOver(t0, t1);
    if (t_jump_ >= t0 && t_jump_ <= t1) b.continuous = false;  // The teleport.
    return b;
  }

 private:
  std::unique_ptr<world::collision::MotionLaw> inner_;
  double t_jump_;
  Eigen::Vector3d offset_;
};

// Distance of each joint to its nearest limit (negative beyond it); the minimum over joints.
double JointMargin(const ik::KinematicChain& chain, const ik::JointVector& q) {
  double margin = std::numeric_limits<double>::infinity();
  const double* lo = chain.lower_limits().data();
  const double* hi = chain.upper_limits().data();
  const double* x = q.data();
  for (int i = 0, n = chain.num_joints(); i < n; ++i) {
    // std::min({margin, to_lower, to_upper}): the first smallest.
    const double to_lower = x[i] - lo[i], to_upper = hi[i] - x[i];
    if (to_lower < margin) margin = to_lower;
    if (to_upper < margin) margin = to_upper;
  }
  return margin;
}

}  // namespace

const char* ToString(FaultSpec::Kind kind) {
  for (const auto& [k, name] : kFaultNames) {
    if (k == kind) return name;
  }
  return "?";
}

world::collision::SphereObstacle ObstacleSpec::Build() const {
  return world::collision::SphereObstacle(name, radius,
                                          world::collision::BuildMotionLaw(motion, name), rgba);
}

world::collision::MotionState ObstacleSpec::StateAt(double t) const {
  return world::collision::BuildMotionLaw(motion, name)->Evaluate(t);
}

Simulator::Simulator(const Scenario& scenario) : Simulator(scenario, true) {}

void Simulator::Check(const Scenario& scenario) { Simulator check(scenario, false); }

Simulator::Simulator(const Scenario& scenario, bool reserve_records) : scenario_(scenario) {
  const std::string source = scenario_.source.empty() ? scenario_.name : scenario_.source;
  auto fail = [&](const std::string& key, const std::string& what) {
    throw ScenarioError(source, key, what);
  };
  auto number = [](double v) {
    std::ostringstream os;
    os.precision(10);
    os << v;
    return os.str();
  };
  const ik::ControllerOptions& c = scenario_.controller;
  dt_ = c.dt;
  if (!(std::isfinite(scenario_.duration) && scenario_.duration > 0.0)) {
    fail("duration", "found " + number(scenario_.duration) + "; expected a finite time > 0 s");
  }
  if (!(std::isfinite(dt_) && dt_ > 0.0)) {
    fail("controller.period", "found " + number(dt_) + "; expected a finite period > 0 s");
  }
  {
    // Checked in double first: duration / T may not fit a long.
    const double ticks = scenario_.duration / dt_;
    if (!(ticks < static_cast<double>(kMaxTicks) + 0.5)) {
      fail("duration", "found " + number(scenario_.duration) + " s, which is " + number(ticks) +
                           " control periods of " + number(dt_) + " s; expected at most " +
                           std::to_string(kMaxTicks) + " ticks (a run holds " +
                           std::to_string(kRecordBytesPerTick) +
                           " bytes of records per tick in memory); shorten the run, split it, "
                           "or lengthen controller.period");
    }
    num_ticks_ = static_cast<int>(std::llround(ticks));
    if (num_ticks_ < 1) {
      fail("duration",
           "found " + number(scenario_.duration) +
               " s, shorter than half a control period (controller.period = " + number(dt_) +
               " s), so the run has no tick; expected a duration of " + "at least one period");
    }
  }
  if (scenario_.safety_substeps < kMinSafetySubsteps ||
      scenario_.safety_substeps > kMaxSafetySubsteps) {
    fail("safety_substeps", "found " + std::to_string(scenario_.safety_substeps) +
                                "; expected an integer in [" + std::to_string(kMinSafetySubsteps) +
                                ", " + std::to_string(kMaxSafetySubsteps) +
                                "] (the dense check needs at least 10 samples per tick)");
  }
  if (static_cast<int>(scenario_.obstacles.size()) > kMaxObstacles) {
    fail("obstacles", "found " + std::to_string(scenario_.obstacles.size()) +
                          " obstacles; expected at most " + std::to_string(kMaxObstacles) +
                          " (every tick measures every obstacle's exact distance)");
  }
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i) {
    const FaultSpec& f = scenario_.faults[i];
    const std::string key = "faults[" + std::to_string(i) + "]";
    if (!std::isfinite(f.time))
      fail(key + ".time", "found " + number(f.time) + "; expected a finite time");
    if (f.ticks < 1) {
      fail(key + ".ticks", "found " + std::to_string(f.ticks) + "; expected an integer >= 1");
    }
    if (!f.offset.allFinite()) fail(key + ".offset", "expected 3 finite numbers");
    if (f.kind == FaultSpec::Kind::kObstacleJump &&
        (f.obstacle < 0 || f.obstacle >= static_cast<int>(scenario_.obstacles.size()))) {
      fail(key + ".obstacle", "unknown obstacle index " + std::to_string(f.obstacle) +
                                  "; expected one of the scenario's obstacles");
    }
  }
  {
    double previous = 0.0;
    for (std::size_t i = 0; i < scenario_.path.waypoints.size(); ++i) {
      const PathWaypoint& w = scenario_.path.waypoints[i];
      const std::string key = "path.waypoints[" + std::to_string(i) + "]";
      if (!(std::isfinite(w.time) && w.time > previous)) {
        fail(key + ".time", "found " + number(w.time) + "; expected a finite time after " +
                                number(previous) + " s (times strictly increasing, > 0)");
      }
      previous = w.time;
      const std::string position_key = key + (w.relative ? ".offset" : ".position");
      if (!(w.position.allFinite() && w.position.stableNorm() <= kMaxPathPosition)) {
        fail(position_key, "found |p| = " + number(w.position.stableNorm()) +
                               " m; expected at most " + number(kMaxPathPosition) + " m");
      }
      if (!(w.rotation.allFinite() && w.rotation.stableNorm() <= kMaxPathRotation)) {
        fail(key + ".rotation", "found |r| = " + number(w.rotation.stableNorm()) +
                                    " rad; expected at most " + number(kMaxPathRotation) +
                                    " rad (a rotation vector is defined modulo 2π: reduce it)");
      }
    }
  }

  model_ = std::make_unique<world::RobotModel>(world::LoadRobotModel(scenario_.urdf));
  if (scenario_.base_link.empty()) scenario_.base_link = model_->links.front().name;
  if (scenario_.tip_link.empty()) {
    // The URDF's leaf links (no joint below them) are the usual tips: name them as the fix.
    std::vector<bool> has_child(model_->links.size(), false);
    for (const world::JointModel& j : model_->joints) {
      if (j.parent_link_index >= 0) has_child[static_cast<std::size_t>(j.parent_link_index)] = true;
    }
    std::string leaves;
    for (std::size_t i = 0; i < model_->links.size(); ++i) {
      if (!has_child[i]) leaves += (leaves.empty() ? "" : ", ") + model_->links[i].name;
    }
    fail("robot.tip", "found no tip link; expected the name of the chain's tip link in " +
                          scenario_.urdf + " (its leaf links: " + leaves + ")");
  }
  chain_ = std::make_unique<ik::KinematicChain>(
      world::ExtractChain(*model_, scenario_.base_link, scenario_.tip_link));
  const int n = chain_->num_joints();
  if (scenario_.q0.size() != n || !scenario_.q0.allFinite()) {
    fail("initial.q", "found " + std::to_string(scenario_.q0.size()) + " values; expected " +
                          std::to_string(n) + " finite joint angles");
  }
  for (int i = 0; i < n; ++i) {
    if (scenario_.q0[i] < chain_->lower_limits()[i] ||
        scenario_.q0[i] > chain_->upper_limits()[i]) {
      fail("initial.q[" + std::to_string(i) + "]",
           "found " + number(scenario_.q0[i]) + ", outside the limits of joint " +
               chain_->description().joints[i].name + " [" + number(chain_->lower_limits()[i]) +
               ", " + number(chain_->upper_limits()[i]) + "]; expected a value within them");
    }
  }
  if (scenario_.qdot0.size() != 0 &&
      (scenario_.qdot0.size() != n || !scenario_.qdot0.allFinite())) {
    fail("initial.qdot", "expected nothing or " + std::to_string(n) + " finite values");
  }

  if (scenario_.preset != "paper" && scenario_.preset != "reflex") {
    fail("controller.preset", "found \"" + scenario_.preset +
                                  "\"; expected paper or reflex (ik::ControllerOptions::Paper, "
                                  "Reflex)");
  }
  // The controller's ranges: ik::ControllerOptions::IsValid(), their one home, reported at the
  // scenario file's key of the field (controller.period for dt).
  ik::ControllerOptions options = scenario_.controller;
  if (scenario_.m_max > 0.0) options.m_max = scenario_.m_max;
  {
    std::string error;
    std::string field;
    if (!options.IsValid(n, &error, &field)) {
      const std::string prefix = "controller." + field + ": ";
      if (error.rfind(prefix, 0) == 0) error.erase(0, prefix.size());
      fail(field == "dt" ? "controller.period" : "controller." + field, error);
    }
  }
  controller_ = std::make_unique<ik::IkController>(*chain_, options);

  BuildWorld();
  // The controller names its collision rows after the world's links and obstacles.
  controller_->SetCollisionPairNames(world_->PairNames());

  try {
    plant_ = plant::PlantFor(scenario_.plant)
                 .make(chain_->description(), scenario_.plant_options, scenario_.series_elastic);
  } catch (const InputError& e) {
    fail("plant", std::string(e.what()) + "; expected plant options that satisfy this");
  } catch (const ModelError& e) {
    fail("robot.urdf", std::string(e.what()) + "; expected a model this plant can integrate");
  }
  if (plant::PlantFor(scenario_.plant).dynamic) {
    // The dynamic plants solve M q̈ = τ − h every step: a mass matrix that is not positive
    // definite at q0 (a moving link, and everything beyond it, without mass or inertia) would
    // fail the run at its first tick.
    const plant::RigidBodyDynamics dynamics(chain_->description(),
                                            scenario_.plant_options.gravity_B);
    ik::JointMatrix M;
    dynamics.MassMatrix(scenario_.q0, &M);
    const Eigen::LLT<ik::JointMatrix> llt(M);
    const double scale = std::max(1.0, M.diagonal().cwiseAbs().maxCoeff());
    bool definite = M.allFinite() && llt.info() == Eigen::Success;
    for (int i = 0; definite && i < n; ++i) {
      const double pivot = llt.matrixLLT()(i, i);
      definite = pivot * pivot > 1e-12 * scale;
    }
    if (!definite) {
      int worst = 0;
      for (int i = 1; i < n; ++i) {
        if (M(i, i) < M(worst, worst)) worst = i;
      }
      fail("robot.urdf", "the mass matrix at the initial q is not positive definite (joint '" +
                             chain_->description().joints[static_cast<std::size_t>(worst)].name +
                             "' moves " + number(M(worst, worst)) + " kg·m²), so the " +
                             ToString(scenario_.plant) +
                             " plant cannot integrate it; expected a mass and an inertia on "
                             "every moving link of the URDF, or plant.type: kinematic");
    }
  }
  data_ = chain_->MakeData();
  monitor_data_ = chain_->MakeData();
  chain_->ForwardKinematics(scenario_.q0, &data_);
  path_ = std::make_unique<ReferencePath>(data_.X_BT, scenario_.path);
  // The reference the controller will see, at every tick: finite, or the scenario is refused.
  for (int k = 0; k < num_ticks_; ++k) {
    const double t = k * dt_;
    const ik::TipReference r = path_->Evaluate(t);
    if (!r.X_BT.matrix().allFinite() || !r.V.allFinite()) {
      std::size_t segment = 0;
      while (segment + 1 < scenario_.path.waypoints.size() &&
             scenario_.path.waypoints[segment].time <= t) {
        ++segment;
      }
      fail("path.waypoints[" + std::to_string(segment) + "]",
           "the hand reference is not finite at t = " + number(t) +
               " s; expected waypoints whose positions, rotations and times give a finite "
               "reference (reduce the offset or rotation, or space the times further apart)");
    }
  }

  const std::size_t pairs = static_cast<std::size_t>(world_->num_arm_links()) *
                            (scenario_.obstacles.size() + world_->num_body_links() + 1);
  pairs_.reserve(pairs);
  rows_.reserve(pairs);
  zero_ = ik::JointVector::Zero(n);
  const std::size_t num_obstacles = static_cast<std::size_t>(world_->num_obstacles());
  distances_.assign(num_obstacles, 0.0);
  p_link_.assign(num_obstacles, Eigen::Vector3d::Zero());
  p_obstacle_.assign(num_obstacles, Eigen::Vector3d::Zero());
  exact_.assign(num_obstacles, 1);
  order_.assign(num_obstacles, 0);
  interval_check_ = std::make_unique<IntervalCheck>(
      *chain_, world_.get(), options.security_distance, scenario_.safety_substeps);

  // An obstacle that starts within d_s is a scenario error, not something to recover from.
  world_->Update(data_);
  try {
    world_->SetObstaclesTime(0.0);
  } catch (const std::exception& e) {
    fail("obstacles", std::string(e.what()) + "; expected obstacles whose motion can be evaluated");
  }
  world_->ObstacleDistances(distances_.data());
  for (int o = 0; o < world_->num_obstacles(); ++o) {
    const double d = distances_[static_cast<std::size_t>(o)];
    if (d < options.security_distance) {
      std::ostringstream os;
      os << "obstacle '" << world_->obstacle(o).name() << "' starts " << d
         << " m from the arm, within the security distance d_s = " << options.security_distance
         << " m; expected at least d_s at t = 0: move it away or lower "
            "controller.security_distance";
      fail("obstacles[" + std::to_string(o) + "]", os.str());
    }
  }
  if (reserve_records) Reset();
}

Simulator::~Simulator() = default;

void Simulator::BuildWorld() {
  world::collision::CollisionWorldOptions world_options;
  world_options.influence_distance = controller_->options().influence_distance;
  world_options.fixed_joint_positions = scenario_.fixed_joints;
  world_options.self_collision = scenario_.self_collision;
  const std::string source = scenario_.source.empty() ? scenario_.name : scenario_.source;
  try {
    world_ = std::make_unique<world::collision::CollisionWorld>(*model_, *chain_, world_options);
  } catch (const InputError& e) {
    throw ScenarioError(source, "robot", std::string(e.what()) + "; expected a usable robot");
  }
  for (std::size_t o = 0; o < scenario_.obstacles.size(); ++o) {
    std::optional<world::collision::SphereObstacle> built;
    try {
      built.emplace(scenario_.obstacles[o].Build());
    } catch (const std::exception& e) {
      throw ScenarioError(source, "obstacles[" + std::to_string(o) + "]",
                          std::string(e.what()) + "; expected a valid obstacle");
    }
    world::collision::SphereObstacle obstacle = std::move(*built);
    for (const FaultSpec& f : scenario_.faults) {
      if (f.kind == FaultSpec::Kind::kObstacleJump && f.obstacle == static_cast<int>(o)) {
        obstacle = world::collision::SphereObstacle(
            obstacle.name(), obstacle.radius(),
            std::make_unique<JumpMotion>(obstacle.motion().Clone(), f.time, f.offset),
            obstacle.rgba());
      }
    }
    initial_motions_.push_back(obstacle.motion().Clone());
    try {
      world_->AddObstacle(std::move(obstacle));
    } catch (const std::exception& e) {
      throw ScenarioError(source, "obstacles[" + std::to_string(o) + "]",
                          std::string(e.what()) + "; expected a valid obstacle");
    }
  }
}

void Simulator::Reset() {
  const int n = chain_->num_joints();
  const Eigen::VectorXd qdot0 =
      scenario_.qdot0.size() == n ? scenario_.qdot0 : Eigen::VectorXd::Zero(n);
  plant_->Reset(scenario_.q0, qdot0);
  controller_->Reset();
  controller_->SetConfiguredProblemIterationLimit(-1);
  iteration_fault_active_ = false;
  // Stateful laws (the intruder) start again from their initial state.
  world_->SetObstaclesTime(0.0);
  for (int o = 0; o < world_->num_obstacles(); ++o) {
    world_->SetObstacleMotion(o, initial_motions_[o]->Clone());
  }
  k_ = 0;
  done_ = false;
  q_good_ = scenario_.q0;
  qdot_good_ = qdot0;
  q_previous_raw_ = scenario_.q0;
  last_command_ = ik::JointVector::Zero(n);
  held_ticks_ = unchanged_ticks_ = frozen_stop_left_ = 0;
  result_ = SimulationResult();
  result_.ticks.reserve(static_cast<std::size_t>(num_ticks_));
  result_.timing.reserve(static_cast<std::size_t>(num_ticks_));
  result_.violations.reserve(SimulationResult::kMaxRecordedViolations);
  result_.joint_events.reserve(kMaxRecordedJointEvents);
  zone_side_ = ik::JointVector::Zero(n);
  beyond_ = ik::JointVector::Zero(n);
  result_.min_distance = std::numeric_limits<double>::infinity();
  result_.min_self_distance = std::numeric_limits<double>::infinity();
}

void Simulator::ApplyFaults(double t) {
  bool iteration_fault = false;
  for (const FaultSpec& f : scenario_.faults) {
    if (f.kind != FaultSpec::Kind::kQpIterationLimit) continue;
    if (FaultActive(f, t)) iteration_fault = true;
  }
  // While active, every tick starts cold with no iteration allowed: any tick that needs one
  // hits the limit.
  if (iteration_fault || iteration_fault_active_) {
    controller_->SetConfiguredProblemIterationLimit(iteration_fault ? 0 : -1);
    iteration_fault_active_ = iteration_fault;
  }
}

bool Simulator::FaultActive(const FaultSpec& fault, double t) const {
  // The first tick with t ≥ fault.time and the `ticks` that follow (1e-9 s absorbs k·T round-off).
  return t >= fault.time - 1e-9 && t < fault.time + fault.ticks * dt_ - 1e-9;
}

void Simulator::Measure(double t, unsigned* events) {
  ik::JointVector q = plant_->q();
  ik::JointVector qdot = plant_->qdot();
  for (const FaultSpec& f : scenario_.faults) {
    if (!FaultActive(f, t)) continue;
    if (f.kind == FaultSpec::Kind::kNonFiniteMeasurement) {
      q.setConstant(std::numeric_limits<double>::quiet_NaN());
      *events |= kEventFaultInjected;
    } else if (f.kind == FaultSpec::Kind::kFrozenSensor) {
      q = q_previous_raw_;
      qdot = qdot_good_;
      *events |= kEventFaultInjected;
    } else if (f.kind == FaultSpec::Kind::kQpIterationLimit) {
      *events |= kEventFaultInjected;
    }
  }
  if (!q.allFinite() || !qdot.allFinite()) {
    *events |= kEventNonFiniteMeasurement;
    q_meas_ = q_good_;
    qdot_meas_ = qdot_good_;
    if (++held_ticks_ <= kMaxHeldTicks) {
      *events |= kEventHeldMeasurement;
    } else {
      *events |= kEventHeldMeasurement | kEventSafeStop;
    }
    return;
  }
  held_ticks_ = 0;
  // Frozen sensor: bitwise the same q while the last command asked for motion.
  const bool moving = last_command_.cwiseAbs().maxCoeff() > 1e-9;
  if (moving && q == q_previous_raw_) {
    ++unchanged_ticks_;
  } else if (!(q == q_previous_raw_)) {
    unchanged_ticks_ = 0;
  }
  q_previous_raw_ = q;
  if (unchanged_ticks_ >= kFrozenTicks && frozen_stop_left_ == 0) {
    frozen_stop_left_ = kFrozenStopTicks;
    unchanged_ticks_ = 0;
  }
  if (frozen_stop_left_ > 0) {
    --frozen_stop_left_;
    *events |= kEventFrozenSensor | kEventSafeStop;
  }
  q_meas_ = q;
  qdot_meas_ = qdot;
  q_good_ = q;
  qdot_good_ = qdot;
}

double Simulator::Now() {
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

bool Simulator::Step() {
  if (done_ || k_ >= num_ticks_) {
    done_ = true;
    return false;
  }
  const double start = Now();
  const double t = k_ * dt_;
  TickRecord& r = result_.ticks.emplace_back();
  TickTiming& timing = result_.timing.emplace_back();
  r.t = t;
  ApplyFaults(t);
  Measure(t, &r.events);

  // World and distances at the measured state.
  chain_->ForwardKinematics(q_meas_, &data_);
  world_->Update(data_);
  world_->SetObstaclesTime(t);
  const double world_end = Now();
  world_->ComputeProximity(&pairs_);
  world_->MakeCollisionRows(data_, pairs_, &rows_);
  const double distances_end = Now();

  const ik::TipReference reference = path_->Evaluate(t);
  const int num_rows = scenario_.obstacle_avoidance ? static_cast<int>(rows_.size()) : 0;
  const ik::JointVector& command = controller_->Tick(t, q_meas_, reference, rows_.data(), num_rows);
  r.command = (r.events & kEventSafeStop) ? zero_ : command;
  const double controlled = Now();

  // Record the tick.
  r.q = q_meas_;
  r.qdot = qdot_meas_;
  r.diagnostics = controller_->diagnostics();
  timing.solve_s = r.diagnostics.solve_time_s;
  r.diagnostics.solve_time_s = 0.0;
  r.p_hand = data_.X_BT.translation();
  r.R_hand = Eigen::Quaterniond(data_.X_BT.linear());
  r.p_ref = reference.X_BT.translation();
  r.R_ref = Eigen::Quaterniond(reference.X_BT.linear());
  RecordObstacles(t, &r);
  r.self_distance = world_->SelfDistance(&scratch_pair_);
  if (r.self_distance < result_.min_self_distance) {
    result_.min_self_distance = r.self_distance;
    result_.min_self_distance_time = t;
    result_.min_self_link = scratch_pair_.link;
    result_.min_self_body = scratch_pair_.other;
  }
  UpdateJointZones(t, &r);

  // Integrate the plant over the tick with the command held.
  const double plant_start = Now();
  const plant::PlantStepStatus status = plant_->Step(r.command, dt_);
  const double plant_end = Now();
  r.tau = plant_->tau();
  last_command_ = r.command;
  if (!status.ok()) {
    r.events |= kEventPlantFailure;
    r.dense_min_distance = std::numeric_limits<double>::infinity();
    r.dense_min_joint_margin = JointMargin(*chain_, q_meas_);
    CheckJointLimits(t, q_meas_, &r);
    result_.failure = status.message;
    done_ = true;
  } else {
    CheckDensely(t, &r);
  }
  const double end = Now();
  timing.world_s = (world_end - start);
  timing.distances_s = (distances_end - world_end);
  timing.controller_s = (controlled - distances_end);
  timing.record_s = (plant_start - controlled);
  timing.plant_s = (plant_end - plant_start);
  timing.check_s = (end - plant_end);
  timing.tick_s = (end - start);
  ++k_;
  if (k_ >= num_ticks_ && !done_) {
    result_.completed = true;
    done_ = true;
  }
  return !done_;
}

void Simulator::RecordObstacles(double t, TickRecord* r) {
  const int num = world_->num_obstacles();
  r->min_distance = std::numeric_limits<double>::infinity();
  if (num == 0) return;
  // The kMaxRecordedObstacles nearest (ties by index, so the choice is deterministic) in index
  // order, and the nearest of all: CollisionWorld::NearestObstacles gives exactly what the exact
  // distance of every obstacle and this selection would, without measuring the far ones; with
  // more obstacles than slots, only those within the recording range are measured (see
  // kMaxRecordedObstacles). With at most kMaxRecordedObstacles, every one is exact.
  std::array<int, kMaxRecordedObstacles> index{};
  const double range = num > kMaxRecordedObstacles
                           ? std::max(kRecordingRange, 2.0 * world_->influence_distance())
                           : std::numeric_limits<double>::infinity();
  r->num_obstacles =
      world_->NearestObstacles(kMaxRecordedObstacles, range, index.data(), distances_.data(),
                               p_link_.data(), p_obstacle_.data(), exact_.data(), &r->min_distance);
  for (int j = 0; j < r->num_obstacles; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    const int o = index[u];
    ObstacleSample& sample = r->obstacles[u];
    sample.index = o;
    sample.p_link = p_link_[u];
    sample.p_obstacle = p_obstacle_[u];
    sample.p_BSo = world_->obstacle_state(o).p_BSo;
    sample.v_BSo = world_->obstacle_state(o).v_BSo;
    sample.distance = distances_[u];
    sample.exact = exact_[u] != 0;
  }
  if (r->min_distance < result_.min_distance) {
    result_.min_distance = r->min_distance;
    result_.min_distance_time = t;
  }
}

void Simulator::UpdateJointZones(double t, TickRecord* r) {
  const double zone = controller_->options().joint_damper.influence;
  const auto& lo = chain_->lower_limits();
  const auto& hi = chain_->upper_limits();
  for (int i = 0; i < chain_->num_joints(); ++i) {
    const double to_lower = q_meas_[i] - lo[i];
    const double to_upper = hi[i] - q_meas_[i];
    int side = 0;
    if (to_lower < zone && to_lower <= to_upper) side = -1;
    if (to_upper < zone && to_upper < to_lower) side = +1;
    if (side != 0 && side != static_cast<int>(zone_side_[i])) {
      r->events |= kEventJointLimitZone;
      ++result_.joint_zone_entries;
      if (static_cast<int>(result_.joint_events.size()) < kMaxRecordedJointEvents) {
        result_.joint_events.push_back(
            {JointLimitEvent::kEnteredZone, t, i, side, side < 0 ? to_lower : to_upper, false});
      }
    }
    zone_side_[i] = side;
  }
}

void Simulator::CheckJointLimits(double t, const ik::JointVector& q, TickRecord* r) {
  const auto& lo = chain_->lower_limits();
  const auto& hi = chain_->upper_limits();
  for (int i = 0; i < chain_->num_joints(); ++i) {
    const double to_lower = q[i] - lo[i];
    const double to_upper = hi[i] - q[i];
    const double margin = std::min(to_lower, to_upper);
    if (!(margin < 0.0)) {
      beyond_[i] = 0.0;
      continue;
    }
    r->events |= kEventJointLimitBreach;
    result_.max_joint_breach = std::max(result_.max_joint_breach, -margin);
    if (beyond_[i] != 0.0) continue;  // The same episode.
    beyond_[i] = 1.0;
    const int side = to_lower < to_upper ? -1 : +1;
    // Would the command held over the tick have taken the joint there by itself?
    const double q_commanded = q_meas_[i] + r->command[i] * dt_;
    const bool commanded = side < 0 ? q_commanded < lo[i] : q_commanded > hi[i];
    ++result_.joint_breaches;
    result_.commanded_joint_breaches += commanded;
    if (static_cast<int>(result_.joint_events.size()) < kMaxRecordedJointEvents) {
      result_.joint_events.push_back({JointLimitEvent::kBreach, t, i, side, margin, commanded});
    }
  }
}

// Records what the certified check evaluates, as the sampled check records its samples.
class Simulator::CheckObserver final : public IntervalCheck::Observer {
 public:
  CheckObserver(Simulator* sim, TickRecord* r, double t0, double d_s)
      : sim_(sim), r_(r), t0_(t0), d_s_(d_s) {}
  void Evaluated(const world::collision::ProximityPair& pair, double t, double d,
                 bool bound_only) override {
    if (!(t > t0_)) {
      // The tick's start belongs to the previous tick's interval (t_{k−1}, t_k], whose check
      // reported any dip there: it counts in the minimum only at or above d_s, so that a tick is
      // flagged exactly when its minimum is below d_s.
      if (d >= d_s_ && pair.kind == world::collision::ProximityPair::kObstacle && d < best) {
        best = d;
        best_t = t;
      }
      return;
    }
    // A possible dip (a lower bound within 1e-9 m of d_s) is recorded just below d_s.
    if (bound_only) d = std::min(d, std::nextafter(d_s_, -1.0));
    sim_->RecordDistance(pair, t, d, d_s_, r_, &best, &best_t);
  }
  double best = std::numeric_limits<double>::infinity();
  double best_t = 0.0;

 private:
  Simulator* sim_;
  TickRecord* r_;
  double t0_, d_s_;
};

void Simulator::RecordDistance(const world::collision::ProximityPair& pair, double t, double d,
                               double d_s, TickRecord* r, double* best, double* best_t) {
  if (pair.kind == world::collision::ProximityPair::kSelf) {  // self rows: their own minimum
    if (d < result_.min_self_distance) {
      result_.min_self_distance = d;
      result_.min_self_distance_time = t;
      result_.min_self_link = pair.link;
      result_.min_self_body = pair.other;
    }
    if (d < d_s) {
      r->events |= kEventSecurityViolation;
      ++result_.violation_samples;
      if (static_cast<int>(result_.violations.size()) < SimulationResult::kMaxRecordedViolations) {
        result_.violations.push_back({t, d, -1, pair.link});
      }
    }
    return;
  }
  if (d < *best) {
    *best = d;
    *best_t = t;
  }
  if (d < d_s) {
    r->events |= kEventSecurityViolation;
    ++result_.violation_samples;
    if (static_cast<int>(result_.violations.size()) < SimulationResult::kMaxRecordedViolations) {
      result_.violations.push_back({t, d, pair.other, pair.link});
    }
  }
}

void Simulator::CheckDensely(double t0, TickRecord* r) {
  const double d_s = controller_->options().security_distance;
  const int S = scenario_.safety_substeps;
  double best = std::numeric_limits<double>::infinity();
  double best_t = t0;
  bool certified = false;
  if (safety_check_ == SafetyCheck::kSampled) {
    CheckDenselySampled(t0, r, &best, &best_t);
  } else {
    CheckObserver observer(this, r, t0, d_s);
    certified = interval_check_->Run(*plant_, t0, dt_, q_meas_, pairs_, scenario_.self_collision,
                                     &observer);
    best = observer.best;
    best_t = observer.best_t;
  }
  // The joints at the tick and at the safety_substeps instants (the certified check read the
  // plant's nodes already: the same values when the instants are nodes).
  // A configuration with every joint inside its limits (margin ≥ 0) only ends any episode
  // beyond a limit: CheckJointLimits would set beyond_ to 0 and record nothing.
  auto check_limits = [&](double t, const ik::JointVector& q, double q_margin) {
    if (q_margin >= 0.0) {
      beyond_.setZero();
      return;
    }
    CheckJointLimits(t, q, r);
  };
  double margin = JointMargin(*chain_, q_meas_);
  check_limits(t0, q_meas_, margin);
  ik::JointVector q;
  for (int j = 1; j <= S; ++j) {
    const double s = static_cast<double>(j) / S;
    const ik::JointVector* node = certified ? interval_check_->SubstepNode(j) : nullptr;
    if (node == nullptr) {
      if (!plant_->SampleWithinLastStep(s, &q)) break;
      node = &q;
    }
    const double node_margin = JointMargin(*chain_, *node);
    margin = std::min(margin, node_margin);
    check_limits(t0 + s * dt_, *node, node_margin);
  }
  r->dense_min_distance = best;
  r->dense_min_distance_time = best_t;
  r->dense_min_joint_margin = margin;
  if (best < result_.min_distance) {
    result_.min_distance = best;
    result_.min_distance_time = best_t;
  }
}

void Simulator::CheckDenselySampled(double t0, TickRecord* r, double* best, double* best_t) {
  const double d_s = controller_->options().security_distance;
  const int S = scenario_.safety_substeps;
  ik::JointVector q;
  for (int j = 1; j <= S && !pairs_.empty(); ++j) {
    const double s = static_cast<double>(j) / S;
    const double t = t0 + s * dt_;
    if (!plant_->SampleWithinLastStep(s, &q)) break;
    chain_->ForwardKinematics(q, &monitor_data_);
    world_->SetQueryPose(monitor_data_, t, &pairs_);
    for (const world::collision::ProximityPair& pair : pairs_) {
      world_->PairDistance(pair, &scratch_pair_);
      RecordDistance(pair, t, scratch_pair_.distance, d_s, r, best, best_t);
    }
  }
}

const SimulationResult& Simulator::Run() {
  Reset();
  while (Step()) {
  }
  return result_;
}

}  // namespace reflex::engine
