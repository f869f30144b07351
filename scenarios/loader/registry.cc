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
  if (law->check != nullptr) {
    std::size_t param = 0;
    const std::string what = law->check(spec, &param);
    if (!what.empty()) r.Fail(wheres.at(param).mark, wheres.at(param).path, what);
  }
  try {
    world::collision::BuildMotionLaw(spec, name);  // The law's own checks (Validate()), once, here.
  } catch (const std::exception& e) {
    r.Fail(item.mark, item.path,
           std::string(e.what()) + "; expected valid parameters for this motion law");
  }
  return engine::ObstacleSpec(std::move(name), radius, std::move(spec), rgba);
}

void WriteMotion(YAML::Emitter& out, const engine::MotionSpec& spec) {
  const MotionLawEntry* law = FindMotionLaw(spec.type);
  if (law == nullptr) {
    throw InputError("cannot write motion type '" + spec.type +
                     "': it is not registered; expected a law of world::MotionLaws()");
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
