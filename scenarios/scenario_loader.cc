#include "scenarios/scenario_loader.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "engine/limits.h"
#include "engine/simulator.h"
#include "ik/errors.h"
#include "scenarios/description.h"
#include "scenarios/loader/reader.h"
#include "scenarios/loader/registry.h"
#include "scenarios/loader/sweeps.h"
#include "world/manipulability_reference.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;
using engine::Scenario;
using loader::Entry;
using loader::Format;
using loader::Item;
using loader::Join;
using loader::Map;
using loader::Printable;
using loader::Suggestion;
using loader::Where;

static_assert(kMaxRuns == loader::kMaxSweepRuns);

/// The top-level keys of a scenario file (`report` is read by the suite report, not here).
const std::vector<std::string> kTopLevelKeys = {
    "name",   "run",      "title",     "description", "family", "robot",           "initial",
    "path",   "duration", "obstacles", "controller",  "plant",  "safety_substeps", "faults",
    "output", "sweep",    "report"};

/// The robot model of one URDF and the chains taken from it.
struct RobotData {
  world::RobotModel model;
  std::map<std::pair<std::string, std::string>, ik::ChainDescription> chains;
};

/// What one section of a run leaves for the later ones.
struct Context {
  const world::RobotModel* model = nullptr;
  const ik::ChainDescription* chain = nullptr;
  int n = 0;  // joints on the chain
  std::string reference_file;
  Where reference_where;
  std::string rows_name = "all";
  bool t_final_given = false;
  std::vector<std::string> obstacle_names;
};

/// The scenario schema: one reader per section, in the order a run is built (a later section may
/// use an earlier one's values: the chain's size, the duration, the obstacles' names).
class Loader : public loader::Reader {
 public:
  using Reader::Reader;

  std::vector<Scenario> Load(const std::string& text);

 private:
  Scenario Build(const YAML::Node& root);

  void ReadIdentity(const Map& top, Scenario& s);
  void ReadDuration(const Map& top, Scenario& s);
  void ReadRobot(const Map& top, Scenario& s, Context& x);
  void ReadController(const Map& top, Scenario& s, Context& x);
  void ReadReference(Scenario& s, Context& x);
  void ReadInitial(const Map& top, Scenario& s, Context& x);
  void ReadPath(const Map& top, Scenario& s);
  void ReadObstacles(const Map& top, Scenario& s, Context& x);
  void ReadFaults(const Map& top, Scenario& s, Context& x);
  void ReadPlant(const Map& top, Scenario& s);
  void ReadOutput(const Map& top, Scenario& s);
  void CheckWhole(Scenario& s);

  RobotData& LoadRobot(const std::string& urdf, const Where& w);
  const ik::ChainDescription& LoadChain(RobotData* robot, const std::string& base,
                                        const std::string& tip, const Where& w) const;
  const world::ManipulabilityReference& LoadReference(const std::string& path, const Where& w);

  bool zip_ = false;
  std::string fixed_run_;  // the `run` key
  std::optional<Where> run_where_;
  std::map<std::string, std::unique_ptr<RobotData>> robots_;
  std::map<std::string, world::ManipulabilityReference> references_;
};

RobotData& Loader::LoadRobot(const std::string& urdf, const Where& w) {
  auto it = robots_.find(urdf);
  if (it != robots_.end()) return *it->second;
  auto robot = std::make_unique<RobotData>();
  const std::string prefix = source() + ":" + std::to_string(w.mark.line + 1) + ":" +
                             std::to_string(w.mark.column + 1) + ": error: " + w.path + ": ";
  try {
    robot->model = world::LoadRobotModel(urdf);
  } catch (const ModelError& e) {
    throw ModelError(prefix + e.what());
  } catch (const std::exception& e) {
    throw InputError(prefix + e.what());
  }
  return *robots_.emplace(urdf, std::move(robot)).first->second;
}

const ik::ChainDescription& Loader::LoadChain(RobotData* robot, const std::string& base,
                                              const std::string& tip, const Where& w) const {
  const auto key = std::make_pair(base, tip);
  auto it = robot->chains.find(key);
  if (it != robot->chains.end()) return it->second;
  try {
    return robot->chains.emplace(key, world::ExtractChain(robot->model, base, tip)).first->second;
  } catch (const ModelError& e) {
    Fail(w.mark, w.path, e.what());
  } catch (const std::exception& e) {
    Fail(w.mark, w.path, e.what());
  }
}

const world::ManipulabilityReference& Loader::LoadReference(const std::string& path,
                                                            const Where& w) {
  auto it = references_.find(path);
  if (it != references_.end()) return it->second;
  try {
    return references_.emplace(path, world::ReadManipulabilityReference(path)).first->second;
  } catch (const std::exception& e) {
    Fail(w.mark, w.path, e.what());
  }
}

Scenario Loader::Build(const YAML::Node& root) {
  Scenario s;
  s.source = source();
  ClearMarks();
  const Map top(*this, root, "", "", YAML::Mark(), kTopLevelKeys, "a mapping (the scenario)");
  Context x;
  ReadIdentity(top, s);
  ReadDuration(top, s);
  ReadRobot(top, s, x);
  ReadController(top, s, x);
  ReadReference(s, x);
  ReadInitial(top, s, x);
  ReadPath(top, s);
  // Relaxation horizon: by default the task ends at the last waypoint.
  if (!x.t_final_given) {
    s.controller.relaxation.stiffness.t_final =
        s.path.waypoints.empty() ? s.duration : s.path.waypoints.back().time;
  }
  ReadObstacles(top, s, x);
  ReadFaults(top, s, x);
  ReadPlant(top, s);
  Integer(top, "safety_substeps", engine::kMinSafetySubsteps, engine::kMaxSafetySubsteps,
          &s.safety_substeps);
  ReadOutput(top, s);
  CheckWhole(s);
  return s;
}

void Loader::ReadIdentity(const Map& top, Scenario& s) {
  // Identity.
  s.name = loader::DefaultName(source());
  if (const auto w = Text(top, "name", &s.name, false)) {
    if (!loader::IsValidName(s.name)) {
      Fail(w->mark, w->path,
           "found '" + Printable(s.name) +
               "'; expected a file-name-safe identifier ([A-Za-z0-9_.-], not starting with '.')");
    }
  }
  Text(top, "title", &s.title, false);
  if (const auto w = Text(top, "description", &s.description, false)) {
    std::vector<Placeholder> placeholders;
    std::size_t offset = 0;
    const std::string error = ParseDescription(s.description, &placeholders, &offset);
    if (!error.empty()) {  // the mark is the value's start (folded text has no exact column)
      Fail(w->mark, w->path,
           error + " (at '" + Printable(s.description.substr(offset, 40)) +
               "'; see scenarios/description.h)");
    }
  }
  Text(top, "family", &s.family, false);
  Enum<bool>(top, "sweep", {{"product", false}, {"zip", true}}, &zip_, false);
  // A single run's name, as `reflex run --dump-config` writes it (a sweep names its runs).
  fixed_run_.clear();
  run_where_ = Text(top, "run", &fixed_run_, false);
  if (run_where_ && !loader::IsValidName(fixed_run_)) {
    Fail(run_where_->mark, run_where_->path,
         "found '" + Printable(fixed_run_) +
             "'; expected a file-name-safe identifier ([A-Za-z0-9_.-], not starting with '.')");
  }
}

void Loader::ReadDuration(const Map& top, Scenario& s) {
  // Duration.
  Require(top, "duration", "the simulated time in seconds (a number > 0)");
  const auto duration_where = Number(top, "duration", &s.duration);
  Positive(s.duration, duration_where);
}

void Loader::ReadRobot(const Map& top, Scenario& s, Context& x) {
  // Robot.
  Require(top, "robot", "a mapping with urdf and manipulability_reference");
  const Map robot =
      Sub(top, "robot",
          {"urdf", "base", "tip", "manipulability_reference", "fixed_joints", "self_collision"});
  Require(robot, "urdf", "the path of the robot's URDF file");
  Require(robot, "manipulability_reference",
          "the path of the stored maximum-manipulability estimate (YAML)");
  std::string urdf_file;
  const Where urdf_where = *Text(robot, "urdf", &urdf_file);
  const auto base_where = Text(robot, "base", &s.base_link);
  const auto tip_where = Text(robot, "tip", &s.tip_link);
  x.reference_where = *Text(robot, "manipulability_reference", &x.reference_file);
  Bool(robot, "self_collision", &s.self_collision);

  s.urdf = ResolveFile(urdf_file, urdf_where, "robot's URDF file");
  RobotData& robot_data = LoadRobot(s.urdf, urdf_where);
  if (!base_where || !tip_where) {
    // Without robot.base or robot.tip, the chain is the one the stored manipulability reference
    // was computed for (it names its base and tip links).
    const world::ManipulabilityReference& ref = LoadReference(
        ResolveFile(x.reference_file, x.reference_where, "stored manipulability reference (YAML)"),
        x.reference_where);
    if (!base_where) s.base_link = ref.base_link;
    if (!tip_where) s.tip_link = ref.tip_link;
  }
  const world::RobotModel& model = robot_data.model;
  x.model = &model;
  // A link taken from the reference is reported at the reference's key.
  CheckLink(model, s.base_link, base_where ? *base_where : x.reference_where);
  const Where tip_at = tip_where ? *tip_where : x.reference_where;
  CheckLink(model, s.tip_link, tip_at);
  const ik::ChainDescription& chain = LoadChain(&robot_data, s.base_link, s.tip_link, tip_at);
  x.chain = &chain;
  x.n = static_cast<int>(chain.joints.size());

  {
    const Map fixed = Sub(robot, "fixed_joints", {});
    std::vector<std::string> joint_names;
    for (const auto& j : model.joints) joint_names.push_back(j.name);
    for (const auto& e : fixed.entries()) {
      const Where kw{fixed.Path(e.key), e.key_mark};
      const int index = model.FindJoint(e.key);
      if (index < 0) {
        Fail(kw.mark, kw.path,
             "'" + Printable(e.key) + "' is not a joint of the URDF" +
                 Suggestion(e.key, joint_names) + "; expected joints off the chain");
      }
      for (const auto& cj : chain.joints) {
        if (cj.name == e.key) {
          Fail(kw.mark, kw.path,
               "joint '" + e.key + "' is on the chain " + s.base_link + " -> " + s.tip_link +
                   "; expected joints off the chain (set chain joints in initial.q)");
        }
      }
      const world::JointModel& joint = model.joints[static_cast<std::size_t>(index)];
      if (joint.type == world::JointModel::kFixed || joint.type == world::JointModel::kFloating ||
          joint.type == world::JointModel::kPlanar) {
        Fail(kw.mark, kw.path,
             "joint '" + e.key + "' is not a revolute, continuous or prismatic joint; expected " +
                 "a joint that has a position");
      }
      double value = 0.0;
      const auto w = Number(fixed, e.key, &value);
      if (joint.has_limits && joint.type != world::JointModel::kContinuous &&
          (value < joint.lower || value > joint.upper)) {
        Fail(w->mark, w->path,
             "found " + Format(value) + ", outside the limits of " + e.key + " [" +
                 Format(joint.lower) + ", " + Format(joint.upper) +
                 "]; expected a value within them");
      }
      s.fixed_joints[e.key] = value;
    }
  }
}

void Loader::ReadController(const Map& top, Scenario& s, Context& x) {
  // Controller.
  ik::ControllerOptions& c = s.controller;
  // The keys: the controller's own, then each constraint kind's parameters (their registry,
  // ik/constraints/registry.cc, is the only list of them).
  std::vector<std::string> keys = {"preset",
                                   "period",
                                   "alpha",
                                   "epsilon",
                                   "derivatives",
                                   "manipulability_rows",
                                   "joint_weight",
                                   "position_gain",
                                   "orientation_gain",
                                   "influence_distance",
                                   "security_distance",
                                   "security_margin",
                                   "max_feedback_speed",
                                   "max_feedback_rate",
                                   "collision_gain",
                                   "activation_blend",
                                   "max_collision_rows"};
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    keys.emplace_back(p->key);
  }
  for (const char* key : {"min_hessian_eigenvalue", "violation_weight", "obstacle_avoidance",
                          "joint_damper", "relaxation", "qp"}) {
    keys.emplace_back(key);
  }
  const Map ctl = Sub(top, "controller", keys);
  // The preset first (ik::ControllerOptions::Paper / Reflex); every key below overrides it.
  std::vector<std::pair<std::string, const loader::PresetEntry*>> presets;
  for (const loader::PresetEntry& p : loader::Presets()) presets.emplace_back(p.name, &p);
  const loader::PresetEntry* preset = presets.front().second;
  Enum<const loader::PresetEntry*>(ctl, "preset", presets, &preset);
  s.preset = preset->name;
  c = preset->make();
  // The ranges of the options are ik::ControllerOptions::IsValid()'s, checked once through
  // engine::Simulator::Check() in CheckWhole() and reported at the key read here.
  Number(ctl, "period", &c.dt);
  Number(ctl, "alpha", &c.alpha);
  Number(ctl, "epsilon", &c.epsilon);
  Enum<ik::DerivativeMethod>(ctl, "derivatives",
                             {{"exact", ik::DerivativeMethod::kExact},
                              {"finite_difference", ik::DerivativeMethod::kFiniteDifference}},
                             &c.derivatives);
  x.rows_name = "all";
  {
    const std::vector<std::pair<std::string, ik::ManipulabilityRows>> rows = {
        {"all", ik::ManipulabilityRows::kAll},
        {"translation", ik::ManipulabilityRows::kTranslation},
        {"rotation", ik::ManipulabilityRows::kRotation}};
    Enum<ik::ManipulabilityRows>(ctl, "manipulability_rows", rows, &c.manipulability.rows);
    for (const auto& r : rows) {
      if (r.second == c.manipulability.rows) x.rows_name = r.first;
    }
  }
  Number(ctl, "joint_weight", &c.joint_weight);
  Number(ctl, "position_gain", &c.position_gain);
  Number(ctl, "orientation_gain", &c.orientation_gain);
  Number(ctl, "influence_distance", &c.influence_distance);
  Number(ctl, "security_distance", &c.security_distance);
  Number(ctl, "security_margin", &c.security_margin);
  Number(ctl, "max_feedback_speed", &c.max_feedback_speed);
  Number(ctl, "max_feedback_rate", &c.max_feedback_rate);
  Number(ctl, "collision_gain", &c.collision_gain);
  Number(ctl, "activation_blend", &c.activation_blend);
  Integer(ctl, "max_collision_rows", 0, ik::kMaxCollisionRows, &c.max_collision_rows);
  // The constraint kinds' parameters (ranges: their schemas, checked by IsValid as above).
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    double value = c.Parameter(p->key);
    if (Number(ctl, p->key, &value)) c.SetParameter(p->key, value);
  }
  Number(ctl, "min_hessian_eigenvalue", &c.min_hessian_eigenvalue);
  Number(ctl, "violation_weight", &c.violation_weight);
  Bool(ctl, "obstacle_avoidance", &s.obstacle_avoidance);
  {
    const Map damper =
        Sub(ctl, "joint_damper", {"influence", "security", "gain", "max_acceleration"});
    ik::JointDamperOptions& d = c.joint_damper;
    Number(damper, "influence", &d.influence);
    Number(damper, "security", &d.security);
    Number(damper, "gain", &d.gain);
    Number(damper, "max_acceleration", &d.max_acceleration, true);
  }
  {
    const Map relax =
        Sub(ctl, "relaxation",
            {"enabled", "q_high", "q_low", "t_rho", "t_final", "delta_lower", "delta_upper"});
    ik::RelaxationOptions& r = c.relaxation;
    Bool(relax, "enabled", &r.enabled);
    Positive(r.stiffness.q_high, Number(relax, "q_high", &r.stiffness.q_high));
    Positive(r.stiffness.q_low, Number(relax, "q_low", &r.stiffness.q_low));
    Positive(r.stiffness.t_rho, Number(relax, "t_rho", &r.stiffness.t_rho));
    const auto t_final_where = Number(relax, "t_final", &r.stiffness.t_final);
    Positive(r.stiffness.t_final, t_final_where);
    x.t_final_given = t_final_where.has_value();
    Eigen::VectorXd v;
    bool lower_given = false;
    if (Vector(relax, "delta_lower", 6, &v)) {
      lower_given = true;
      r.delta_lower = v;
    }
    if (Vector(relax, "delta_upper", 6, &v)) {
      r.delta_upper = v;
      // Symmetric bounds by default: delta_upper alone also sets delta_lower = −delta_upper (so a
      // sweep of the bounds is a sweep of one key).
      if (!lower_given) r.delta_lower = -v;
    }
  }
  {
    const Map qp = Sub(ctl, "qp", {"max_iterations"});
    Integer(qp, "max_iterations", 1, engine::kMaxQpIterations, &c.qp.max_iterations);
  }
}

void Loader::ReadReference(Scenario& s, Context& x) {
  // Manipulability reference.
  {
    const std::string path =
        ResolveFile(x.reference_file, x.reference_where, "stored manipulability reference (YAML)");
    const world::ManipulabilityReference& ref = LoadReference(path, x.reference_where);
    if (ref.base_link != s.base_link || ref.tip_link != s.tip_link) {
      Fail(x.reference_where.mark, x.reference_where.path,
           "the reference is for the chain " + Printable(ref.base_link) + " -> " +
               Printable(ref.tip_link) + " but the robot's chain is " + Printable(s.base_link) +
               " -> " + Printable(s.tip_link) + "; expected a reference for the same chain");
    }
    try {
      s.m_max = ref.Find(x.rows_name).m_max;
    } catch (const std::exception& e) {
      Fail(x.reference_where.mark, x.reference_where.path, e.what());
    }
    s.controller.m_max = s.m_max;
    s.manipulability_reference = path;
  }
}

void Loader::ReadInitial(const Map& top, Scenario& s, Context& x) {
  // Initial state.
  {
    Require(top, "initial", "a mapping with q (the initial joint angles)");
    const Map initial = Sub(top, "initial", {"q", "qdot"});
    Require(initial, "q",
            "a list of " + std::to_string(x.n) + " joint angles [rad] for " + s.base_link + " -> " +
                s.tip_link);
    std::vector<YAML::Mark> marks;
    const Where qw = *Vector(initial, "q", x.n, &s.q0, &marks);
    for (int i = 0; i < x.n; ++i) {
      const ik::JointDescription& j = x.chain->joints[static_cast<std::size_t>(i)];
      if (s.q0(i) < j.limits.lower || s.q0(i) > j.limits.upper) {
        Fail(marks[static_cast<std::size_t>(i)], qw.path + "[" + std::to_string(i) + "]",
             "found " + Format(s.q0(i)) + ", outside the limits of joint " + j.name + " [" +
                 Format(j.limits.lower) + ", " + Format(j.limits.upper) +
                 "]; expected a value within them");
      }
    }
    marks.clear();
    if (const auto w = Vector(initial, "qdot", x.n, &s.qdot0, &marks)) {
      for (int i = 0; i < x.n; ++i) {
        const ik::JointDescription& j = x.chain->joints[static_cast<std::size_t>(i)];
        if (std::abs(s.qdot0(i)) > j.limits.velocity) {
          Fail(marks[static_cast<std::size_t>(i)], w->path + "[" + std::to_string(i) + "]",
               "found " + Format(s.qdot0(i)) + ", beyond the velocity limit of joint " + j.name +
                   " (" + Format(j.limits.velocity) + " rad/s); expected |qdot| within it");
        }
      }
    }
  }
}

void Loader::ReadPath(const Map& top, Scenario& s) {
  // Path.
  {
    const Map path = Sub(top, "path", {"scaling", "waypoints"});
    Enum<engine::TimeScaling>(path, "scaling",
                              {{"linear", engine::TimeScaling::kLinear},
                               {"cubic", engine::TimeScaling::kCubic},
                               {"quintic", engine::TimeScaling::kQuintic}},
                              &s.path.scaling);
    double previous = 0.0;
    for (const Item& item : List(path, "waypoints", "a list of waypoints {time, offset}")) {
      const std::vector<std::string> keys = {"time", "offset", "position", "rotation"};
      const Map wp(*this, item.node, item.where.path, "waypoints", item.where.mark, keys,
                   "a mapping with keys " + Join(keys));
      engine::PathWaypoint waypoint;
      Require(wp, "time", "the arrival time in seconds (a number > 0)");
      const auto tw = Number(wp, "time", &waypoint.time);
      Positive(waypoint.time, tw);
      if (!(waypoint.time > previous)) {
        Fail(tw->mark, tw->path,
             "found " + Format(waypoint.time) + ", not after the previous waypoint's time " +
                 Format(previous) + "; expected strictly increasing times");
      }
      previous = waypoint.time;
      if (wp.Has("offset") && wp.Has("position")) {
        Fail(wp.Find("position")->key_mark, wp.Path("position"),
             "both offset and position are given; expected exactly one of them");
      }
      if (!wp.Has("offset") && !wp.Has("position")) {
        Fail(wp.mark(), wp.Path("offset"),
             "missing; expected exactly one of offset (relative, m) or position (absolute, m)");
      }
      if (wp.Has("offset")) {
        Vec3(wp, "offset", &waypoint.position);
        waypoint.relative = true;
      } else {
        Vec3(wp, "position", &waypoint.position);
        waypoint.relative = false;
      }
      Vec3(wp, "rotation", &waypoint.rotation);
      s.path.waypoints.push_back(waypoint);
    }
  }
}

void Loader::ReadObstacles(const Map& top, Scenario& s, Context& x) {
  // Obstacles.
  for (const Item& item : List(top, "obstacles", "a list of obstacles {name, radius, motion}")) {
    const std::vector<std::string> keys = {"name", "radius", "color", "motion"};
    const Map ob(*this, item.node, item.where.path, "obstacles", item.where.mark, keys,
                 "a mapping with keys " + Join(keys));
    Require(ob, "name", "a unique obstacle name");
    Require(ob, "radius", "the sphere radius in metres (a number > 0)");
    Require(ob, "motion", "a mapping with type and the parameters of that motion law");
    std::string name;
    const Where name_where = *Text(ob, "name", &name, false);
    if (name.empty()) Fail(name_where.mark, name_where.path, "found ''; expected a non-empty name");
    if (std::find(x.obstacle_names.begin(), x.obstacle_names.end(), name) !=
        x.obstacle_names.end()) {
      Fail(name_where.mark, name_where.path,
           "obstacle '" + Printable(name) + "' is defined twice; expected unique names");
    }
    double radius = 0.0;
    Positive(radius, Number(ob, "radius", &radius));
    Eigen::Vector4d rgba(0.9, 0.2, 0.2, 1.0);
    Eigen::VectorXd color;
    if (const auto w = Vector(ob, "color", -1, &color)) {
      if (color.size() != 3 && color.size() != 4) {
        Fail(w->mark, w->path,
             "found " + std::to_string(color.size()) +
                 " values; expected [r, g, b] or [r, g, b, a] in [0, 1]");
      }
      if (!((color.array() >= 0.0).all() && (color.array() <= 1.0).all())) {
        Fail(w->mark, w->path, "found a component outside [0, 1]; expected values in [0, 1]");
      }
      rgba.head<3>() = color.head<3>();
      rgba(3) = color.size() == 4 ? color(3) : 1.0;
    }

    const Map motion = Sub(ob, "motion", {});
    s.obstacles.push_back(
        loader::ReadObstacleMotion(*this, motion, name, radius, rgba, *x.model, item.where));
    x.obstacle_names.push_back(name);
  }
}

void Loader::ReadFaults(const Map& top, Scenario& s, Context& x) {
  std::vector<std::pair<std::string, const loader::FaultEntry*>> types;
  std::vector<std::string> names;
  for (const loader::FaultEntry& f : loader::Faults()) {
    types.emplace_back(engine::ToString(f.kind), &f);
    names.push_back(engine::ToString(f.kind));
  }
  for (const Item& item : List(top, "faults", "a list of faults {type, time, ...}")) {
    const std::vector<std::string> keys = {"type", "time", "ticks", "obstacle", "offset"};
    const Map fm(*this, item.node, item.where.path, "faults", item.where.mark, keys,
                 "a mapping with keys " + Join(keys));
    engine::FaultSpec fault;
    Require(fm, "type", "one of " + Join(names, " | "));
    const loader::FaultEntry* entry = types.front().second;
    Enum<const loader::FaultEntry*>(fm, "type", types, &entry, false);
    fault.kind = entry->kind;
    NonNegative(fault.time, Number(fm, "time", &fault.time));
    entry->read(*this, fm, x.obstacle_names, &fault);
    s.faults.push_back(fault);
  }
}

void Loader::ReadPlant(const Map& top, Scenario& s) {
  // Every key some registered plant uses is allowed (a plant ignores the others' keys), listed
  // from the plant with the most keys (registered last) first.
  std::vector<std::string> keys = {"type"};
  std::vector<std::pair<std::string, engine::plant::PlantKind>> kinds;
  for (const engine::plant::PlantEntry& p : engine::plant::Plants())
    kinds.emplace_back(p.name, p.kind);
  for (auto p = engine::plant::Plants().rbegin(); p != engine::plant::Plants().rend(); ++p) {
    for (const std::string& k : p->keys) {
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    }
  }
  const Map plant = Sub(top, "plant", keys);
  const auto type_where = Enum<engine::plant::PlantKind>(plant, "type", kinds, &s.plant);
  engine::plant::DynamicPlantOptions& o = s.plant_options;
  const auto servo_where =
      Enum<engine::plant::ServoMode>(plant, "servo", loader::ServoModes(), &o.servo);
  if (s.plant == engine::plant::PlantKind::kSeriesElastic &&
      o.servo == engine::plant::ServoMode::kComputedTorque) {
    const Where w = servo_where ? *servo_where : *type_where;
    Fail(w.mark, w.path,
         "computed_torque is not supported by the series_elastic plant; expected "
         "gravity_compensated_pd or zero_torque");
  }
  Positive(o.servo_time_constant, Number(plant, "servo_time_constant", &o.servo_time_constant));
  Positive(o.cvode.relative_tolerance,
           Number(plant, "relative_tolerance", &o.cvode.relative_tolerance));
  Positive(o.cvode.absolute_tolerance,
           Number(plant, "absolute_tolerance", &o.cvode.absolute_tolerance));
  Integer(plant, "max_steps", 1, engine::kMaxCvodeSteps, &o.cvode.max_steps);
  Integer(plant, "samples_per_step", 1, engine::plant::kMaxStepSamples, &o.num_step_samples);
  Bool(plant, "joint_losses", &o.joint_losses);
  Bool(plant, "clip_to_effort_limits", &o.clip_to_effort_limits);
  Positive(s.series_elastic.spring_damping_ratio,
           Number(plant, "spring_damping_ratio", &s.series_elastic.spring_damping_ratio));
}

void Loader::ReadOutput(const Map& top, Scenario& s) {
  // Output.
  {
    const Map out = Sub(top, "output",
                        {"key_frames", "frame_times", "film_strip", "video", "video_fps", "camera",
                         "width", "height", "shells"});
    engine::OutputSpec& o = s.output;
    Bool(out, "key_frames", &o.key_frames);
    Eigen::VectorXd times;
    std::vector<YAML::Mark> marks;
    if (const auto w = Vector(out, "frame_times", -1, &times, &marks)) {
      for (Eigen::Index i = 0; i < times.size(); ++i) {
        if (times(i) < 0.0 || times(i) > s.duration) {
          Fail(marks[static_cast<std::size_t>(i)], w->path + "[" + std::to_string(i) + "]",
               "found " + Format(times(i)) +
                   "; expected a time in [0, duration = " + Format(s.duration) + "]");
        }
      }
      o.frame_times.assign(times.data(), times.data() + times.size());
    }
    Integer(out, "film_strip", 0, engine::kMaxFilmStrip, &o.film_strip);
    {
      std::string video;
      if (const auto w = Text(out, "video", &video, false)) {
        if (video == "auto") {
          o.video = engine::OutputSpec::Video::kAuto;
        } else if (video == "true" || video == "True" || video == "TRUE") {
          o.video = engine::OutputSpec::Video::kOn;
        } else if (video == "false" || video == "False" || video == "FALSE") {
          o.video = engine::OutputSpec::Video::kOff;
        } else {
          Fail(w->mark, w->path,
               "found '" + Printable(video) + "'" + Suggestion(video, {"auto", "true", "false"}) +
                   "; expected auto (a video when an obstacle moves), true or false");
        }
      }
    }
    {
      const auto w = Number(out, "video_fps", &o.video_fps);
      Check(o.video_fps > 0.0 && o.video_fps <= engine::kMaxVideoFps, o.video_fps, w,
            "a frame rate in (0, " + Format(engine::kMaxVideoFps) +
                "] frames/s (to switch the video off, write video: false)");
    }
    const auto camera_where = Text(out, "camera", &o.camera);
    if (camera_where && o.camera != "front" && o.camera != "side" && o.camera != "top" &&
        o.camera != "three_quarter") {
      Fail(camera_where->mark, camera_where->path,
           "found '" + Printable(o.camera) + "'" +
               Suggestion(o.camera, {"front", "side", "top", "three_quarter"}) +
               "; expected one of front | side | top | three_quarter");
    }
    Integer(out, "width", 1, engine::kMaxImageSize, &o.width);
    Integer(out, "height", 1, engine::kMaxImageSize, &o.height);
    Bool(out, "shells", &o.show_shells);
  }
}

void Loader::CheckWhole(Scenario& s) {
  // Every limit the Simulator will check (engine/limits.h), by the Simulator's own code: a
  // scenario that loads, runs.
  try {
    engine::Simulator::Check(s);
  } catch (const engine::ScenarioError& e) {
    Fail(MarkFor(e.key()), e.key(), e.message());
  }
}

std::vector<Scenario> Loader::Load(const std::string& text) {
  if (text.size() > loader::kMaxTextBytes) {
    Fail(YAML::Mark(), "",
         "the file has " + std::to_string(text.size()) + " bytes; expected at most " +
             std::to_string(loader::kMaxTextBytes));
  }
  int line = 0;
  int column = 0;
  if (!loader::NestingWithinLimits(text, &line, &column)) {
    throw InputError(source() + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
                     ": error: the YAML nests too deeply; expected at most " +
                     std::to_string(loader::kMaxFlowDepth) +
                     " nested brackets and block content within " +
                     std::to_string(loader::kMaxBlockColumn) + " columns");
  }
  if (!loader::RootStartsWithAKey(text, &line, &column)) {
    throw InputError(source() + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
                     ": error: the document does not start with a key in the first column; "
                     "expected a block mapping of scenario keys (name:, robot:, ...) at the top "
                     "level, not indented");
  }
  if (!loader::NoLineStartsWithAComma(text, &line, &column)) {
    throw InputError(source() + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
                     ": error: a line starts with ',' outside brackets; expected a key, a list "
                     "item or a value (write lists as [a, b] on one line or with '- ' items)");
  }
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    Fail(e.mark, "", "YAML syntax error: " + e.msg + "; expected valid YAML");
  }
  if (documents.empty() || documents.front().IsNull()) {
    Fail(YAML::Mark(), "",
         "the file is empty; expected a mapping with at least robot, initial and duration");
  }
  if (documents.size() > 1) {
    Fail(loader::MarkOr(documents[1], YAML::Mark()), "",
         "found a second YAML document; expected one scenario per file");
  }
  const YAML::Node root(documents.front());
  if (!root.IsMap()) {
    Fail(loader::MarkOr(root, YAML::Mark()), "",
         "found " + loader::Describe(root) +
             " at the top level; expected a mapping with at least robot, initial and duration");
  }

  set_collecting(true);
  Scenario first = Build(root);
  set_collecting(false);
  if (sweeps().empty()) {
    first.run = fixed_run_.empty() ? "default" : fixed_run_;
    std::vector<Scenario> single;
    single.push_back(std::move(first));
    return single;
  }
  if (run_where_) {
    Fail(run_where_->mark, run_where_->path,
         "names the run of a file without sweeps, but this file sweeps " + sweeps().front().path +
             " (line " + std::to_string(sweeps().front().mark.line + 1) +
             "); expected no `run` key in a sweep (its runs are named after the swept values)");
  }
  std::vector<Scenario> scenarios;
  for (loader::SweepRun& run : loader::ExpandSweeps(*this, sweeps(), zip_)) {
    const std::string name = run.name;
    Select(std::move(run.selection), name);
    Scenario s = Build(root);
    s.run = name;
    scenarios.push_back(std::move(s));
  }
  Select({}, "");
  return scenarios;
}

std::vector<Scenario> Guarded(Loader* loader, const std::string& source, const std::string& text) {
  try {
    return loader->Load(text);
  } catch (const InputError&) {
    throw;
  } catch (const ModelError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    const int column = e.mark.is_null() ? 1 : e.mark.column + 1;
    throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                     ": error: " + e.msg);
  } catch (const std::exception& e) {
    throw InputError(source + ": error: " + e.what());
  }
}

}  // namespace

std::vector<engine::Scenario> LoadScenarioFromString(const std::string& text,
                                                     const std::string& source_name,
                                                     const std::string& base_dir) {
  Loader loader(source_name, base_dir);
  return Guarded(&loader, source_name, text);
}

std::vector<engine::Scenario> LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path + ": error: cannot read the scenario file (it does not exist or is " +
                     "not a regular file); expected the path of a scenario YAML file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": error: cannot open the scenario file for reading");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > loader::kMaxTextBytes) break;  // Load() reports the size.
  }
  std::string base_dir = fs::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  return LoadScenarioFromString(text, path, base_dir);
}

}  // namespace reflex::scenarios
