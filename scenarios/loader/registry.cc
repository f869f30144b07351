#include "scenarios/loader/registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <utility>

#include "engine/limits.h"
#include "ik/errors.h"
#include "world/collision/obstacles.h"

namespace reflex::scenarios::loader {
namespace {

using engine::MotionParam;
using engine::MotionSpec;

// A parameter of a spec read by ReadObstacleMotion (which fills every parameter of the schema).
const MotionParam& Get(const MotionSpec& s, const char* key) {
  const MotionParam* p = s.Find(key);
  if (p == nullptr) throw InputError(std::string("motion parameter '") + key + "' is missing");
  return *p;
}
Eigen::Vector3d V(const MotionSpec& s, const char* key) {
  const std::vector<double>& n = Get(s, key).numbers;
  if (n.size() != 3)
    throw InputError(std::string("motion parameter '") + key + "' is not 3 numbers");
  return Eigen::Vector3d(n[0], n[1], n[2]);
}
double D(const MotionSpec& s, const char* key) {
  const std::vector<double>& n = Get(s, key).numbers;
  if (n.size() != 1)
    throw InputError(std::string("motion parameter '") + key + "' is not a number");
  return n[0];
}
const std::string& T(const MotionSpec& s, const char* key) { return Get(s, key).text; }

MotionParam Zero() {
  MotionParam p;
  p.numbers = {0.0};
  return p;
}
MotionParam Word(const char* text) {
  MotionParam p;
  p.text = text;
  return p;
}

ParamSchema Vec3(const char* key, const char* doc) {
  return {key, ParamKind::kVec3, true, doc, {}, {}};
}
ParamSchema Num(const char* key, const char* doc) {
  return {key, ParamKind::kNumber, true, doc, {}, {}};
}
ParamSchema NonNeg(const char* key, const char* doc) {
  return {key, ParamKind::kNonNegative, true, doc, {}, {}};
}
ParamSchema Optional(ParamSchema p, MotionParam fallback) {
  p.required = false;
  p.fallback = std::move(fallback);
  return p;
}

void CheckWaypoints(const Reader& reader, const MotionSpec& spec, const std::vector<Where>& at) {
  // Schema order: interpolation, times, positions.
  const std::size_t times = spec.params[1].numbers.size();
  const std::size_t positions = spec.params[2].points.size();
  if (positions != times) {
    reader.Fail(at[2].mark, at[2].path,
                "found " + std::to_string(positions) + " positions for " + std::to_string(times) +
                    " times (" + at[1].path + "); expected one position per time");
  }
}

std::vector<MotionLawEntry> MakeMotionLaws() {
  std::vector<MotionLawEntry> laws;
  laws.push_back(
      {"static",
       "does not move",
       {Vec3("position", "the sphere centre [x, y, z] in metres")},
       [](const MotionSpec& s) { return world::collision::MakeStaticMotion(V(s, "position")); },
       nullptr});
  laws.push_back({"constant_velocity",
                  "p(t) = position + velocity (t - t0)",
                  {Vec3("position", "the centre at t0 [x, y, z] in metres"),
                   Vec3("velocity", "the velocity [vx, vy, vz] in m/s"),
                   Optional(Num("t0", "the time [s] at which it is at position"), Zero())},
                  [](const MotionSpec& s) {
                    return world::collision::MakeConstantVelocityMotion(
                        V(s, "position"), V(s, "velocity"), D(s, "t0"));
                  },
                  nullptr});
  laws.push_back({"oscillation",
                  "p(t) = centre + amplitude sin(2 pi frequency t + phase) axis/|axis|",
                  {Vec3("centre", "the centre [x, y, z] in metres"),
                   Vec3("axis", "the direction [x, y, z] of the oscillation"),
                   Num("amplitude", "the amplitude in metres"),
                   NonNeg("frequency", "the frequency in Hz (>= 0)"),
                   Optional(Num("phase", "the phase [rad]"), Zero())},
                  [](const MotionSpec& s) {
                    return world::collision::MakeLinearOscillation(
                        V(s, "centre"), V(s, "axis"), D(s, "amplitude"), D(s, "frequency"),
                        D(s, "phase"));
                  },
                  nullptr});
  laws.push_back(
      {"circle",
       "a circle of radius about centre in the plane normal to normal, counter-clockwise about "
       "it for frequency > 0",
       {Vec3("centre", "the circle centre [x, y, z] in metres"),
        Vec3("normal", "the normal [x, y, z] of the circle's plane"),
        NonNeg("radius", "the circle radius in metres (>= 0)"),
        NonNeg("frequency", "the frequency in Hz (>= 0)"),
        Optional(Num("phase", "the phase [rad]"), Zero())},
       [](const MotionSpec& s) {
         return world::collision::MakeCircularMotion(V(s, "centre"), V(s, "normal"), D(s, "radius"),
                                                     D(s, "frequency"), D(s, "phase"));
       },
       nullptr});
  laws.push_back(
      {"waypoints",
       "passes through positions[i] at times[i], holding the first and last positions outside",
       {Optional({"interpolation",
                  ParamKind::kChoice,
                  false,
                  "how positions are joined (linear: straight segments; catmull_rom: C1 "
                  "cubic segments, at rest at the ends)",
                  {},
                  {"linear", "catmull_rom"}},
                 Word("linear")),
        {"times",
         ParamKind::kTimes,
         true,
         "a list of strictly increasing times in seconds",
         {},
         {}},
        {"positions",
         ParamKind::kPositions,
         true,
         "a list of positions [x, y, z] in metres, one per time",
         {},
         {}}},
       [](const MotionSpec& s) {
         const auto interpolation = T(s, "interpolation") == "catmull_rom"
                                        ? world::collision::WaypointInterpolation::kCatmullRom
                                        : world::collision::WaypointInterpolation::kPiecewiseLinear;
         return world::collision::MakeWaypointMotion(Get(s, "times").numbers,
                                                     Get(s, "positions").points, interpolation);
       },
       CheckWaypoints});
  laws.push_back(
      {"intruder",
       "heads for the origin of a robot link at a constant speed (re-aimed every tick)",
       {Vec3("position", "the centre at t0 [x, y, z] in metres"),
        {"target", ParamKind::kLink, true, "the name of the robot link it heads for", {}, {}},
        NonNeg("speed", "the speed in m/s (>= 0)"),
        Optional(Num("t0", "the time [s] at which it starts"), Zero())},
       [](const MotionSpec& s) {
         return world::collision::MakeIntruderMotion(V(s, "position"), T(s, "target"),
                                                     D(s, "speed"), D(s, "t0"));
       },
       nullptr});
  return laws;
}

// Reads one parameter by its schema; `where` is set to its position (or the mapping's, if absent).
MotionParam ReadParam(Reader& r, const Map& motion, const ParamSchema& p,
                      const world::RobotModel& model, Where* where) {
  MotionParam out = p.fallback;
  out.key = p.key;
  *where = Where{motion.Path(p.key), motion.mark()};
  switch (p.kind) {
    case ParamKind::kVec3: {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      if (const auto w = r.Vec3(motion, p.key, &v)) *where = *w;
      out.numbers = {v.x(), v.y(), v.z()};
      break;
    }
    case ParamKind::kNumber:
    case ParamKind::kNonNegative: {
      double v = out.numbers.empty() ? 0.0 : out.numbers[0];
      const auto w = r.Number(motion, p.key, &v);
      if (p.kind == ParamKind::kNonNegative) r.NonNegative(v, w);
      if (w) *where = *w;
      out.numbers = {v};
      break;
    }
    case ParamKind::kTimes: {
      Eigen::VectorXd v;
      if (const auto w = r.Vector(motion, p.key, -1, &v)) *where = *w;
      out.numbers.assign(v.data(), v.data() + v.size());
      break;
    }
    case ParamKind::kPositions: {
      Where w;
      const auto node =
          r.Leaf(motion, p.key,
                 LeafSpec{Shape::kMatrix, false, true, "a list of positions [x, y, z]"}, &w);
      if (node) {
        out.points = r.ToPositions(*node, w);
        *where = w;
      }
      break;
    }
    case ParamKind::kLink: {
      if (const auto w = r.Text(motion, p.key, &out.text)) {
        r.CheckLink(model, out.text, *w);
        *where = *w;
      }
      break;
    }
    case ParamKind::kChoice: {
      std::vector<std::pair<std::string, std::string>> options;
      for (const auto& c : p.choices) options.emplace_back(c, c);
      if (const auto w = r.Enum<std::string>(motion, p.key, options, &out.text)) *where = *w;
      break;
    }
  }
  return out;
}

void WriteNumbers(YAML::Emitter& out, const std::vector<double>& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (const double x : v) out << NumberText(x);
  out << YAML::EndSeq;
}

void ReadTicksFault(Reader& r, const Map& fm, const std::vector<std::string>&,
                    engine::FaultSpec* fault) {
  for (const char* key : {"obstacle", "offset"}) {
    if (fm.Has(key)) {
      r.Fail(fm.Find(key)->key_mark, fm.Path(key),
             "only used by obstacle_jump; expected type, time and ticks here");
    }
  }
  r.Integer(fm, "ticks", 1, engine::kMaxFaultTicks, &fault->ticks);
}

void WriteTicksFault(YAML::Emitter& out, const engine::FaultSpec& f,
                     const std::vector<std::string>&) {
  out << YAML::Key << "ticks" << YAML::Value << std::to_string(f.ticks);
}

void ReadJumpFault(Reader& r, const Map& fm, const std::vector<std::string>& obstacle_names,
                   engine::FaultSpec* fault) {
  if (fm.Has("ticks")) {
    r.Fail(fm.Find("ticks")->key_mark, fm.Path("ticks"),
           "not used by obstacle_jump; expected only type, time, obstacle and offset");
  }
  r.Require(fm, "obstacle", "the name of the obstacle that jumps");
  r.Require(fm, "offset", "the displacement [x, y, z] in metres");
  std::string obstacle;
  const Where ow = *r.Text(fm, "obstacle", &obstacle, false);
  const auto found = std::find(obstacle_names.begin(), obstacle_names.end(), obstacle);
  if (found == obstacle_names.end()) {
    r.Fail(ow.mark, ow.path,
           "found '" + Printable(obstacle) + "', which is not an obstacle of this scenario" +
               Suggestion(obstacle, obstacle_names) + "; expected one of the obstacles' names");
  }
  fault->obstacle = static_cast<int>(found - obstacle_names.begin());
  r.Vec3(fm, "offset", &fault->offset);
}

void WriteJumpFault(YAML::Emitter& out, const engine::FaultSpec& f,
                    const std::vector<std::string>& obstacle_names) {
  out << YAML::Key << "obstacle" << YAML::Value << YAML::DoubleQuoted
      << obstacle_names.at(static_cast<std::size_t>(f.obstacle));
  out << YAML::Key << "offset" << YAML::Value;
  WriteNumbers(out, {f.offset.x(), f.offset.y(), f.offset.z()});
}

}  // namespace

const std::vector<MotionLawEntry>& MotionLaws() {
  static const std::vector<MotionLawEntry> laws = MakeMotionLaws();
  return laws;
}

const MotionLawEntry* FindMotionLaw(const std::string& name) {
  for (const MotionLawEntry& e : MotionLaws()) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

engine::ObstacleSpec ReadObstacleMotion(Reader& r, const Map& motion, std::string name,
                                        double radius, const Eigen::Vector4d& rgba,
                                        const world::RobotModel& model, const Where& item) {
  std::vector<std::pair<std::string, const MotionLawEntry*>> types;
  std::vector<std::string> names;
  for (const MotionLawEntry& e : MotionLaws()) {
    types.emplace_back(e.name, &e);
    names.push_back(e.name);
  }
  r.Require(motion, "type", "one of " + Join(names, " | "));
  const MotionLawEntry* law = &MotionLaws().front();
  r.Enum<const MotionLawEntry*>(motion, "type", types, &law, false);
  std::vector<std::string> allowed = {"type"};
  for (const ParamSchema& p : law->params) allowed.push_back(p.key);
  motion.CheckAllowed(allowed, "for motion type " + law->name);
  for (const ParamSchema& p : law->params) {
    if (p.required) r.Require(motion, p.key, p.doc);
  }
  MotionSpec spec;
  spec.type = law->name;
  std::vector<Where> wheres(law->params.size());
  for (std::size_t i = 0; i < law->params.size(); ++i) {
    spec.params.push_back(ReadParam(r, motion, law->params[i], model, &wheres[i]));
  }
  if (law->check != nullptr) law->check(r, spec, wheres);
  try {
    std::unique_ptr<world::collision::MotionLaw> live = law->build(spec);
    return engine::ObstacleSpec(std::move(name), radius, std::move(live), rgba, std::move(spec));
  } catch (const std::exception& e) {
    r.Fail(item.mark, item.path,
           std::string(e.what()) + "; expected valid parameters for this motion law");
  }
}

void WriteMotion(YAML::Emitter& out, const engine::MotionSpec& spec) {
  const MotionLawEntry* law = FindMotionLaw(spec.type);
  if (law == nullptr) {
    throw InputError(
        "cannot write a motion law built by code (no registered type); expected an "
        "obstacle read from a scenario file");
  }
  out << YAML::BeginMap << YAML::Key << "type" << YAML::Value << law->name;
  for (const ParamSchema& p : law->params) {
    const engine::MotionParam* v = spec.Find(p.key);
    if (v == nullptr) continue;
    out << YAML::Key << p.key << YAML::Value;
    switch (p.kind) {
      case ParamKind::kVec3:
      case ParamKind::kTimes:
        WriteNumbers(out, v->numbers);
        break;
      case ParamKind::kNumber:
      case ParamKind::kNonNegative:
        out << NumberText(v->numbers.at(0));
        break;
      case ParamKind::kPositions:
        out << YAML::BeginSeq;
        for (const Eigen::Vector3d& q : v->points) WriteNumbers(out, {q.x(), q.y(), q.z()});
        out << YAML::EndSeq;
        break;
      case ParamKind::kLink:
        out << YAML::DoubleQuoted << v->text;
        break;
      case ParamKind::kChoice:
        out << v->text;
        break;
    }
  }
  out << YAML::EndMap;
}

const std::vector<PlantEntry>& Plants() {
  static const std::vector<PlantEntry> plants = {
      {engine::PlantKind::kKinematic,
       "q advances by exactly qdot T (the paper's idealised setting)",
       {"samples_per_step"}},
      {engine::PlantKind::kRigid,
       "rigid-body arm under joint velocity servos, integrated by CVODE",
       {"servo", "servo_time_constant", "relative_tolerance", "absolute_tolerance", "max_steps",
        "samples_per_step", "joint_losses", "clip_to_effort_limits"}},
      {engine::PlantKind::kSeriesElastic,
       "series-elastic joints (motor, spring, link) under the same servos, integrated by CVODE",
       {"servo", "servo_time_constant", "relative_tolerance", "absolute_tolerance", "max_steps",
        "samples_per_step", "joint_losses", "clip_to_effort_limits", "spring_damping_ratio"}},
  };
  return plants;
}

const std::vector<std::pair<std::string, engine::plant::ServoMode>>& ServoModes() {
  static const std::vector<std::pair<std::string, engine::plant::ServoMode>> modes = {
      {"gravity_compensated_pd", engine::plant::ServoMode::kGravityCompensatedPd},
      {"computed_torque", engine::plant::ServoMode::kComputedTorque},
      {"zero_torque", engine::plant::ServoMode::kZeroTorque}};
  return modes;
}

const std::vector<FaultEntry>& Faults() {
  static const std::vector<FaultEntry> faults = {
      {engine::FaultSpec::Kind::kNonFiniteMeasurement,
       "the measured q reads NaN for `ticks` ticks",
       {"ticks"},
       ReadTicksFault,
       WriteTicksFault},
      {engine::FaultSpec::Kind::kFrozenSensor,
       "the measured q and qdot repeat their last value for `ticks` ticks",
       {"ticks"},
       ReadTicksFault,
       WriteTicksFault},
      {engine::FaultSpec::Kind::kQpIterationLimit,
       "the QP starts cold with 0 iterations allowed for `ticks` ticks",
       {"ticks"},
       ReadTicksFault,
       WriteTicksFault},
      {engine::FaultSpec::Kind::kObstacleJump,
       "obstacle `obstacle` is displaced by `offset` from `time` on",
       {"obstacle", "offset"},
       ReadJumpFault,
       WriteJumpFault},
  };
  return faults;
}

const FaultEntry& FaultFor(engine::FaultSpec::Kind kind) {
  for (const FaultEntry& f : Faults()) {
    if (f.kind == kind) return f;
  }
  return Faults().front();
}

const std::vector<PresetEntry>& Presets() {
  static const std::vector<PresetEntry> presets = {
      {"reflex", "this project's defaults (ik::ControllerOptions::Reflex)",
       &ik::ControllerOptions::Reflex},
      {"paper", "the paper's settings (ik::ControllerOptions::Paper)",
       &ik::ControllerOptions::Paper},
  };
  return presets;
}

std::string NumberText(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char buffer[64];
  for (const int precision : {15, 16, 17}) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, v);
    if (std::strtod(buffer, nullptr) == v) break;
  }
  return buffer;
}

}  // namespace reflex::scenarios::loader
