#include "engine/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "engine/plant/kinematic_plant.h"
#include "engine/plant/rigid_plant.h"
#include "engine/plant/series_elastic_plant.h"
#include "ik/errors.h"
#include "world/urdf_loader.h"

namespace reflex::engine {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// An obstacle displaced by `offset` from time `t_jump` on (the kObstacleJump fault).
class JumpMotion final : public world::MotionLaw {
 public:
  JumpMotion(std::unique_ptr<world::MotionLaw> inner, double t_jump, Eigen::Vector3d offset)
      : inner_(std::move(inner)), t_jump_(t_jump), offset_(std::move(offset)) {}
  world::MotionState Evaluate(double t) const override {
    world::MotionState s = inner_->Evaluate(t);
    if (t >= t_jump_) s.p_BSo += offset_;
    return s;
  }
  void Advance(double t, const world::LinkPoseSource& links) override { inner_->Advance(t, links); }
  std::unique_ptr<world::MotionLaw> Clone() const override {
    return std::make_unique<JumpMotion>(inner_->Clone(), t_jump_, offset_);
  }
  void Validate(const std::string& name) const override { inner_->Validate(name); }

 private:
  std::unique_ptr<world::MotionLaw> inner_;
  double t_jump_;
  Eigen::Vector3d offset_;
};

// Distance of each joint to its nearest limit (negative beyond it); the minimum over joints.
double JointMargin(const ik::KinematicChain& chain, const JointVector& q) {
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < chain.num_joints(); ++i) {
    margin = std::min({margin, q[i] - chain.lower_limits()[i], chain.upper_limits()[i] - q[i]});
  }
  return margin;
}

std::unique_ptr<Plant> MakePlant(const Scenario& s, const ik::ChainDescription& chain) {
  switch (s.plant) {
    case PlantKind::kKinematic:
      return std::make_unique<KinematicPlant>(static_cast<int>(chain.joints.size()),
                                              s.plant_options.num_step_samples);
    case PlantKind::kRigid:
      return std::make_unique<RigidPlant>(chain, s.plant_options);
    case PlantKind::kSeriesElastic:
      return std::make_unique<SeriesElasticPlant>(chain, s.plant_options, s.series_elastic);
  }
  throw InputError("unknown plant kind");
}

}  // namespace

const char* ToString(PlantKind kind) {
  switch (kind) {
    case PlantKind::kKinematic:
      return "kinematic";
    case PlantKind::kRigid:
      return "rigid";
    case PlantKind::kSeriesElastic:
      return "series_elastic";
  }
  return "?";
}

const char* ToString(FaultSpec::Kind kind) {
  switch (kind) {
    case FaultSpec::Kind::kNonFiniteMeasurement:
      return "nan_measurement";
    case FaultSpec::Kind::kFrozenSensor:
      return "frozen_sensor";
    case FaultSpec::Kind::kQpIterationLimit:
      return "qp_iteration_limit";
    case FaultSpec::Kind::kObstacleJump:
      return "obstacle_jump";
  }
  return "?";
}

Simulator::Simulator(const Scenario& scenario) : scenario_(scenario) {
  const std::string where = (scenario_.source.empty() ? scenario_.name : scenario_.source) + ": ";
  auto fail = [&](const std::string& what) { throw InputError(where + "error: " + what); };
  const ik::ControllerOptions& c = scenario_.controller;
  dt_ = c.dt;
  if (!(std::isfinite(scenario_.duration) && scenario_.duration > 0.0)) {
    fail("duration must be finite and > 0 s");
  }
  if (!(std::isfinite(dt_) && dt_ > 0.0)) fail("controller period must be finite and > 0 s");
  if (scenario_.safety_substeps < 10 || scenario_.safety_substeps > 1000) {
    fail("safety_substeps must be in [10, 1000] (the dense check needs at least 10 per tick)");
  }
  if (static_cast<int>(scenario_.obstacles.size()) > kMaxObstacles) {
    fail("at most " + std::to_string(kMaxObstacles) + " obstacles, got " +
         std::to_string(scenario_.obstacles.size()));
  }
  for (const FaultSpec& f : scenario_.faults) {
    if (!std::isfinite(f.time) || f.ticks < 1 || !f.offset.allFinite()) {
      fail(std::string("fault ") + ToString(f.kind) + ": time must be finite, ticks ≥ 1");
    }
    if (f.kind == FaultSpec::Kind::kObstacleJump &&
        (f.obstacle < 0 || f.obstacle >= static_cast<int>(scenario_.obstacles.size()))) {
      fail("fault obstacle_jump: unknown obstacle index " + std::to_string(f.obstacle));
    }
  }

  model_ = std::make_unique<world::RobotModel>(world::LoadRobotModel(scenario_.urdf));
  chain_ = std::make_unique<ik::KinematicChain>(
      world::ExtractChain(*model_, scenario_.base_link, scenario_.tip_link));
  const int n = chain_->num_joints();
  if (scenario_.q0.size() != n || !scenario_.q0.allFinite()) {
    fail("initial q must have " + std::to_string(n) + " finite values");
  }
  for (int i = 0; i < n; ++i) {
    if (scenario_.q0[i] < chain_->lower_limits()[i] ||
        scenario_.q0[i] > chain_->upper_limits()[i]) {
      std::ostringstream os;
      os << "initial q of joint " << chain_->description().joints[i].name << " = "
         << scenario_.q0[i] << " is outside its limits [" << chain_->lower_limits()[i] << ", "
         << chain_->upper_limits()[i] << "]";
      fail(os.str());
    }
  }
  if (scenario_.qdot0.size() != 0 &&
      (scenario_.qdot0.size() != n || !scenario_.qdot0.allFinite())) {
    fail("initial qdot must be empty or have " + std::to_string(n) + " finite values");
  }

  ik::ControllerOptions options = scenario_.controller;
  if (scenario_.m_max > 0.0) options.m_max = scenario_.m_max;
  std::string error;
  if (!options.IsValid(n, &error)) fail("controller: " + error);
  controller_ = std::make_unique<ik::IkController>(*chain_, options);

  BuildWorld();

  plant_ = MakePlant(scenario_, chain_->description());
  data_ = chain_->MakeData();
  monitor_data_ = chain_->MakeData();
  chain_->ForwardKinematics(scenario_.q0, &data_);
  path_ = std::make_unique<ReferencePath>(data_.X_BT, scenario_.path);

  num_ticks_ = static_cast<int>(std::llround(scenario_.duration / dt_));
  if (num_ticks_ < 1 || num_ticks_ > 10'000'000) {
    fail("duration / period must give between 1 and 10^7 ticks");
  }
  const std::size_t pairs = static_cast<std::size_t>(world_->num_arm_links()) *
                            (scenario_.obstacles.size() + world_->num_body_links() + 1);
  pairs_.reserve(pairs);
  rows_.reserve(pairs);
  zero_ = JointVector::Zero(n);

  // An obstacle that starts within d_s is a scenario error, not something to recover from.
  world_->Update(data_);
  world_->SetObstaclesTime(0.0);
  std::vector<double> start_distances(static_cast<std::size_t>(world_->num_obstacles()));
  world_->ObstacleDistances(start_distances.data());
  for (int o = 0; o < world_->num_obstacles(); ++o) {
    const double d = start_distances[static_cast<std::size_t>(o)];
    if (d < options.security_distance) {
      std::ostringstream os;
      os << "obstacle '" << world_->obstacle(o).name() << "' starts " << d
         << " m from the arm, within the security distance d_s = " << options.security_distance
         << " m; move it away or lower controller.security_distance";
      fail(os.str());
    }
  }
  Reset();
}

Simulator::~Simulator() = default;

void Simulator::BuildWorld() {
  world::CollisionWorldOptions world_options;
  world_options.influence_distance = controller_->options().influence_distance;
  world_options.fixed_joint_positions = scenario_.fixed_joints;
  world_options.self_collision = scenario_.self_collision;
  world_ = std::make_unique<world::CollisionWorld>(*model_, *chain_, world_options);
  for (std::size_t o = 0; o < scenario_.obstacles.size(); ++o) {
    world::SphereObstacle obstacle = scenario_.obstacles[o];
    for (const FaultSpec& f : scenario_.faults) {
      if (f.kind == FaultSpec::Kind::kObstacleJump && f.obstacle == static_cast<int>(o)) {
        obstacle = world::SphereObstacle(
            obstacle.name(), obstacle.radius(),
            std::make_unique<JumpMotion>(obstacle.motion().Clone(), f.time, f.offset),
            obstacle.rgba());
      }
    }
    initial_motions_.push_back(obstacle.motion().Clone());
    world_->AddObstacle(std::move(obstacle));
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
  last_command_ = JointVector::Zero(n);
  held_ticks_ = unchanged_ticks_ = frozen_stop_left_ = 0;
  result_ = SimulationResult();
  result_.ticks.reserve(static_cast<std::size_t>(num_ticks_));
  result_.timing.reserve(static_cast<std::size_t>(num_ticks_));
  result_.violations.reserve(SimulationResult::kMaxRecordedViolations);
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
  JointVector q = plant_->q();
  JointVector qdot = plant_->qdot();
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

bool Simulator::Step() {
  if (done_ || k_ >= num_ticks_) {
    done_ = true;
    return false;
  }
  const Clock::time_point start = Clock::now();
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
  world_->ComputeProximity(&pairs_);
  world_->MakeCollisionRows(data_, pairs_, &rows_);

  const ik::TipReference reference = path_->Evaluate(t);
  const int num_rows = scenario_.obstacle_avoidance ? static_cast<int>(rows_.size()) : 0;
  const JointVector& command = controller_->Tick(t, q_meas_, reference, rows_.data(), num_rows);
  r.command = (r.events & kEventSafeStop) ? zero_ : command;
  const Clock::time_point controlled = Clock::now();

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
  r.num_obstacles = std::min(world_->num_obstacles(), kMaxRecordedObstacles);
  world_->ObstacleDistances(distances_.data(), p_link_.data(), p_obstacle_.data(), r.num_obstacles);
  for (const world::ProximityPair& pair : pairs_) {  // the unrecorded ones within d_i
    if (pair.kind == world::ProximityPair::kObstacle && pair.other >= kMaxRecordedObstacles &&
        pair.distance < result_.min_distance) {
      result_.min_distance = pair.distance;
      result_.min_distance_time = t;
    }
  }
  r.self_distance = world_->SelfDistance(&scratch_pair_);
  if (r.self_distance < result_.min_self_distance) {
    result_.min_self_distance = r.self_distance;
    result_.min_self_distance_time = t;
    result_.min_self_link = scratch_pair_.link;
    result_.min_self_body = scratch_pair_.other;
  }
  for (int o = 0; o < r.num_obstacles; ++o) {
    r.obstacles[o].p_link = p_link_[o];
    r.obstacles[o].p_obstacle = p_obstacle_[o];
    r.obstacles[o].p_BSo = world_->obstacle_state(o).p_BSo;
    r.obstacles[o].v_BSo = world_->obstacle_state(o).v_BSo;
    r.obstacles[o].distance = distances_[o];
    if (distances_[o] < result_.min_distance) {
      result_.min_distance = distances_[o];
      result_.min_distance_time = t;
    }
  }

  // Integrate the plant over the tick with the command held.
  const Clock::time_point plant_start = Clock::now();
  const PlantStepStatus status = plant_->Step(r.command, dt_);
  const Clock::time_point plant_end = Clock::now();
  r.tau = plant_->tau();
  last_command_ = r.command;
  if (!status.ok()) {
    r.events |= kEventPlantFailure;
    r.dense_min_distance = std::numeric_limits<double>::infinity();
    r.dense_min_joint_margin = JointMargin(*chain_, q_meas_);
    result_.failure = status.message;
    done_ = true;
  } else {
    CheckDensely(t, &r);
  }
  const Clock::time_point end = Clock::now();
  timing.control_s = Seconds(start, controlled);
  timing.plant_s = Seconds(plant_start, plant_end);
  timing.monitor_s = Seconds(plant_end, end);
  timing.tick_s = Seconds(start, end);
  ++k_;
  if (k_ >= num_ticks_ && !done_) {
    result_.completed = true;
    done_ = true;
  }
  return !done_;
}

void Simulator::CheckDensely(double t0, TickRecord* r) {
  const double d_s = controller_->options().security_distance;
  const int S = scenario_.safety_substeps;
  double best = std::numeric_limits<double>::infinity();
  double best_t = t0;
  double margin = JointMargin(*chain_, q_meas_);
  JointVector q;
  for (int j = 1; j <= S; ++j) {
    const double s = static_cast<double>(j) / S;
    const double t = t0 + s * dt_;
    if (!plant_->SampleWithinLastStep(s, &q)) break;
    margin = std::min(margin, JointMargin(*chain_, q));
    if (pairs_.empty()) continue;
    chain_->ForwardKinematics(q, &monitor_data_);
    world_->SetQueryPose(monitor_data_, t, &pairs_);
    for (const world::ProximityPair& pair : pairs_) {
      world_->PairDistance(pair, &scratch_pair_);
      const double d = scratch_pair_.distance;
      if (pair.kind == world::ProximityPair::kSelf) {  // self rows: their own minimum
        if (d < result_.min_self_distance) {
          result_.min_self_distance = d;
          result_.min_self_distance_time = t;
          result_.min_self_link = pair.link;
          result_.min_self_body = pair.other;
        }
        if (d < d_s) {
          r->events |= kEventSecurityViolation;
          ++result_.violation_samples;
          if (static_cast<int>(result_.violations.size()) <
              SimulationResult::kMaxRecordedViolations) {
            result_.violations.push_back({t, d, -1, pair.link});
          }
        }
        continue;
      }
      if (d < best) {
        best = d;
        best_t = t;
      }
      if (d < d_s) {
        r->events |= kEventSecurityViolation;
        ++result_.violation_samples;
        if (static_cast<int>(result_.violations.size()) <
            SimulationResult::kMaxRecordedViolations) {
          result_.violations.push_back({t, d, pair.other, pair.link});
        }
      }
    }
  }
  r->dense_min_distance = best;
  r->dense_min_distance_time = best_t;
  r->dense_min_joint_margin = margin;
  if (best < result_.min_distance) {
    result_.min_distance = best;
    result_.min_distance_time = best_t;
  }
}

const SimulationResult& Simulator::Run() {
  Reset();
  while (Step()) {
  }
  return result_;
}

}  // namespace reflex::engine
