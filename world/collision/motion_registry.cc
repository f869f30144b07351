#include "world/collision/motion_registry.h"

#include <algorithm>
#include <utility>

#include "ik/errors.h"

namespace reflex::world::collision {
namespace {

// A parameter of a spec that CheckMotionSpec() passed (every parameter present, right shape).
const MotionParam& Get(const MotionSpec& s, const char* key) {
  const MotionParam* p = s.Find(key);
  if (p == nullptr) throw InputError(std::string("motion parameter '") + key + "' is missing");
  return *p;
}
Eigen::Vector3d V(const MotionSpec& s, const char* key) {
  const std::vector<double>& n = Get(s, key).numbers;
  return Eigen::Vector3d(n.at(0), n.at(1), n.at(2));
}
double D(const MotionSpec& s, const char* key) { return Get(s, key).numbers.at(0); }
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

std::string CheckWaypoints(const MotionSpec& spec, std::size_t* param) {
  // Schema order: interpolation, times, positions.
  const std::size_t times = spec.params[1].numbers.size();
  const std::size_t positions = spec.params[2].points.size();
  if (positions == times) return "";
  *param = 2;
  return "found " + std::to_string(positions) + " positions for " + std::to_string(times) +
         " times; expected one position per time";
}

std::vector<MotionLawEntry> MakeMotionLaws() {
  std::vector<MotionLawEntry> laws;
  laws.push_back({"static",
                  "does not move",
                  {Vec3("position", "the sphere centre [x, y, z] in metres")},
                  [](const MotionSpec& s) { return MakeStaticMotion(V(s, "position")); },
                  nullptr});
  laws.push_back({"constant_velocity",
                  "p(t) = position + velocity (t - t0)",
                  {Vec3("position", "the centre at t0 [x, y, z] in metres"),
                   Vec3("velocity", "the velocity [vx, vy, vz] in m/s"),
                   Optional(Num("t0", "the time [s] at which it is at position"), Zero())},
                  [](const MotionSpec& s) {
                    return MakeConstantVelocityMotion(V(s, "position"), V(s, "velocity"),
                                                      D(s, "t0"));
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
                    return MakeLinearOscillation(V(s, "centre"), V(s, "axis"), D(s, "amplitude"),
                                                 D(s, "frequency"), D(s, "phase"));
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
         return MakeCircularMotion(V(s, "centre"), V(s, "normal"), D(s, "radius"),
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
                                        ? WaypointInterpolation::kCatmullRom
                                        : WaypointInterpolation::kPiecewiseLinear;
         return MakeWaypointMotion(Get(s, "times").numbers, Get(s, "positions").points,
                                   interpolation);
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
         return MakeIntruderMotion(V(s, "position"), T(s, "target"), D(s, "speed"), D(s, "t0"));
       },
       nullptr});
  return laws;
}

[[noreturn]] void Fail(const std::string& obstacle, const std::string& what) {
  throw InputError("obstacle '" + obstacle + "': " + what);
}

std::string Names() {
  std::string names;
  for (const MotionLawEntry& e : MotionLaws()) names += (names.empty() ? "" : " | ") + e.name;
  return names;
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

void CheckMotionSpec(const MotionSpec& spec, const std::string& obstacle) {
  const MotionLawEntry* law = FindMotionLaw(spec.type);
  if (law == nullptr) {
    Fail(obstacle, "motion type '" + spec.type + "' is not registered; expected one of " + Names());
  }
  if (spec.params.size() != law->params.size()) {
    Fail(obstacle, "motion " + law->name + " has " + std::to_string(spec.params.size()) +
                       " parameters; expected " + std::to_string(law->params.size()) +
                       " (every parameter of the law, defaults filled, in schema order)");
  }
  for (std::size_t i = 0; i < law->params.size(); ++i) {
    const ParamSchema& s = law->params[i];
    const MotionParam& p = spec.params[i];
    const std::string where = "motion " + law->name + " parameter " + std::to_string(i);
    if (p.key != s.key) Fail(obstacle, where + " is '" + p.key + "'; expected '" + s.key + "'");
    const std::string at = "motion." + s.key + " ";
    switch (s.kind) {
      case ParamKind::kVec3:
        if (p.numbers.size() != 3) Fail(obstacle, at + "is not 3 numbers; expected " + s.doc);
        break;
      case ParamKind::kNumber:
      case ParamKind::kNonNegative:
        if (p.numbers.size() != 1) Fail(obstacle, at + "is not one number; expected " + s.doc);
        if (s.kind == ParamKind::kNonNegative && !(p.numbers[0] >= 0.0)) {
          Fail(obstacle, at + "is negative or not a number; expected " + s.doc);
        }
        break;
      case ParamKind::kTimes:
        break;
      case ParamKind::kPositions:
        if (!p.numbers.empty()) Fail(obstacle, at + "holds numbers; expected " + s.doc);
        break;
      case ParamKind::kLink:
        if (p.text.empty()) Fail(obstacle, at + "is empty; expected " + s.doc);
        break;
      case ParamKind::kChoice:
        if (std::find(s.choices.begin(), s.choices.end(), p.text) == s.choices.end()) {
          std::string choices;
          for (const std::string& c : s.choices) choices += (choices.empty() ? "" : " | ") + c;
          Fail(obstacle, at + "is '" + p.text + "'; expected one of " + choices);
        }
        break;
    }
  }
  if (law->check != nullptr) {
    std::size_t param = 0;
    const std::string what = law->check(spec, &param);
    if (!what.empty()) Fail(obstacle, "motion." + law->params.at(param).key + ": " + what);
  }
}

std::unique_ptr<MotionLaw> BuildMotionLaw(const MotionSpec& spec, const std::string& obstacle) {
  CheckMotionSpec(spec, obstacle);
  std::unique_ptr<MotionLaw> law = FindMotionLaw(spec.type)->build(spec);
  law->Validate(obstacle);
  return law;
}

}  // namespace reflex::world::collision
