// The scenario writer (scenario_loader.h: DumpScenario): one resolved run as a scenario file
// with every key the loader reads given explicitly, so that loading it gives the same run.

#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/scenario.h"
#include "ik/errors.h"
#include "scenarios/loader/registry.h"
#include "scenarios/scenario_loader.h"

namespace reflex::scenarios::loader {
namespace {

namespace fs = std::filesystem;
using loader::NumberText;

YAML::Emitter& Key(YAML::Emitter& out, const char* key) {
  return out << YAML::Key << key << YAML::Value;
}

void Number(YAML::Emitter& out, const char* key, double v) { Key(out, key) << NumberText(v); }
void Integer(YAML::Emitter& out, const char* key, long long v) {
  Key(out, key) << std::to_string(v);
}
void Bool(YAML::Emitter& out, const char* key, bool v) { Key(out, key) << (v ? "true" : "false"); }
void Text(YAML::Emitter& out, const char* key, const std::string& v) {
  Key(out, key) << YAML::DoubleQuoted << v;
}
void Numbers(YAML::Emitter& out, const char* key, const double* v, Eigen::Index n) {
  Key(out, key) << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < n; ++i) out << NumberText(v[i]);
  out << YAML::EndSeq;
}
void Numbers(YAML::Emitter& out, const char* key, const Eigen::VectorXd& v) {
  Numbers(out, key, v.data(), v.size());
}
void Numbers(YAML::Emitter& out, const char* key, const Eigen::Vector3d& v) {
  Numbers(out, key, v.data(), 3);
}

// `path` relative to `folder` (the dump file's folder), as the loader resolves it: the dump moved
// with its assets still loads, and no path of this machine is written.
std::string Relative(const std::string& path, const std::string& folder) {
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec).lexically_normal();
  if (ec) return path;
  const fs::path base = fs::absolute(folder.empty() ? "." : folder, ec).lexically_normal();
  if (ec) return path;
  const fs::path relative = p.lexically_relative(base);
  return relative.empty() ? p.string() : relative.string();
}

template <typename E>
std::string NameOf(const std::vector<std::pair<std::string, E>>& options, E value) {
  for (const auto& o : options) {
    if (o.second == value) return o.first;
  }
  return options.front().first;
}

void WriteController(YAML::Emitter& out, const engine::Scenario& s) {
  const ik::ControllerOptions& c = s.controller;
  Key(out, "controller");
  out << YAML::BeginMap;
  Key(out, "preset") << s.preset;
  Number(out, "period", c.dt);
  Number(out, "alpha", c.alpha);
  Number(out, "epsilon", c.epsilon);
  Key(out, "derivatives") << (c.derivatives == ik::DerivativeMethod::kExact ? "exact"
                                                                            : "finite_difference");
  Key(out, "manipulability_rows") << NameOf<ik::ManipulabilityRows>(
      {{"all", ik::ManipulabilityRows::kAll},
       {"translation", ik::ManipulabilityRows::kTranslation},
       {"rotation", ik::ManipulabilityRows::kRotation}},
      c.manipulability.rows);
  Number(out, "joint_weight", c.joint_weight);
  Number(out, "position_gain", c.position_gain);
  Number(out, "orientation_gain", c.orientation_gain);
  Number(out, "influence_distance", c.influence_distance);
  Number(out, "security_distance", c.security_distance);
  Number(out, "security_margin", c.security_margin);
  Number(out, "max_feedback_speed", c.max_feedback_speed);
  Number(out, "max_feedback_rate", c.max_feedback_rate);
  Number(out, "collision_gain", c.collision_gain);
  Number(out, "activation_blend", c.activation_blend);
  Integer(out, "max_collision_rows", c.max_collision_rows);
  // Every constraint kind's parameters, in the registry's order (ik/constraints/registry.cc).
  for (const ik::constraints::ParameterSchema* p : ik::constraints::RegisteredParameters()) {
    Number(out, p->key, c.Parameter(p->key));
  }
  Number(out, "min_hessian_eigenvalue", c.min_hessian_eigenvalue);
  Number(out, "violation_weight", c.violation_weight);
  Bool(out, "obstacle_avoidance", s.obstacle_avoidance);
  Key(out, "joint_damper");
  out << YAML::BeginMap;
  Number(out, "influence", c.joint_damper.influence);
  Number(out, "security", c.joint_damper.security);
  Number(out, "gain", c.joint_damper.gain);
  Number(out, "max_acceleration", c.joint_damper.max_acceleration);
  out << YAML::EndMap;
  const ik::RelaxationOptions& r = c.relaxation;
  Key(out, "relaxation");
  out << YAML::BeginMap;
  Bool(out, "enabled", r.enabled);
  Number(out, "q_high", r.stiffness.q_high);
  Number(out, "q_low", r.stiffness.q_low);
  Number(out, "t_rho", r.stiffness.t_rho);
  Number(out, "t_final", r.stiffness.t_final);
  Numbers(out, "delta_lower", Eigen::VectorXd(r.delta_lower));
  Numbers(out, "delta_upper", Eigen::VectorXd(r.delta_upper));
  out << YAML::EndMap;
  Key(out, "qp");
  out << YAML::BeginMap;
  Integer(out, "max_iterations", c.qp.max_iterations);
  out << YAML::EndMap;
  out << YAML::EndMap;
}

void WritePlant(YAML::Emitter& out, const engine::Scenario& s) {
  const engine::plant::DynamicPlantOptions& o = s.plant_options;
  Key(out, "plant");
  out << YAML::BeginMap;
  Key(out, "type") << engine::plant::ToString(s.plant);
  Key(out, "servo") << NameOf(loader::ServoModes(), o.servo);
  Number(out, "servo_time_constant", o.servo_time_constant);
  Number(out, "relative_tolerance", o.cvode.relative_tolerance);
  Number(out, "absolute_tolerance", o.cvode.absolute_tolerance);
  Integer(out, "max_steps", o.cvode.max_steps);
  Integer(out, "samples_per_step", o.num_step_samples);
  Bool(out, "joint_losses", o.joint_losses);
  Bool(out, "clip_to_effort_limits", o.clip_to_effort_limits);
  Number(out, "spring_damping_ratio", s.series_elastic.spring_damping_ratio);
  out << YAML::EndMap;
}

void WriteOutput(YAML::Emitter& out, const engine::OutputSpec& o) {
  Key(out, "output");
  out << YAML::BeginMap;
  Bool(out, "key_frames", o.key_frames);
  Key(out, "frame_times") << YAML::Flow << YAML::BeginSeq;
  for (const double t : o.frame_times) out << NumberText(t);
  out << YAML::EndSeq;
  Integer(out, "film_strip", o.film_strip);
  Key(out, "video") << (o.video == engine::OutputSpec::Video::kAuto ? "auto"
                        : o.video == engine::OutputSpec::Video::kOn ? "true"
                                                                    : "false");
  Number(out, "video_fps", o.video_fps);
  Key(out, "camera") << o.camera;
  Integer(out, "width", o.width);
  Integer(out, "height", o.height);
  Bool(out, "shells", o.show_shells);
  out << YAML::EndMap;
}

/// scenarios::DumpScenario (below): declared in scenarios/scenario_loader.h, written here.
std::string DumpText(const engine::Scenario& s, const std::string& folder) {
  if (s.manipulability_reference.empty()) {
    throw InputError(s.name +
                     ": error: the run has no manipulability reference file (m_max was "
                     "set by code); expected a run read from a scenario file");
  }
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  Text(out, "name", s.name);
  Text(out, "run", s.run);
  Text(out, "title", s.title);
  Text(out, "description", s.description);
  Text(out, "family", s.family);
  Number(out, "duration", s.duration);

  Key(out, "robot");
  out << YAML::BeginMap;
  Text(out, "urdf", Relative(s.urdf, folder));
  Text(out, "base", s.base_link);
  Text(out, "tip", s.tip_link);
  Text(out, "manipulability_reference", Relative(s.manipulability_reference, folder));
  Key(out, "fixed_joints");
  if (s.fixed_joints.empty()) out << YAML::Flow;
  out << YAML::BeginMap;
  for (const auto& [joint, value] : s.fixed_joints) {
    out << YAML::Key << YAML::DoubleQuoted << joint << YAML::Value << NumberText(value);
  }
  out << YAML::EndMap;
  Bool(out, "self_collision", s.self_collision);
  out << YAML::EndMap;

  WriteController(out, s);

  Key(out, "initial");
  out << YAML::BeginMap;
  Numbers(out, "q", s.q0);
  if (s.qdot0.size() > 0) Numbers(out, "qdot", s.qdot0);
  out << YAML::EndMap;

  Key(out, "path");
  out << YAML::BeginMap;
  Key(out, "scaling") << engine::ToString(s.path.scaling);
  Key(out, "waypoints");
  if (s.path.waypoints.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const engine::PathWaypoint& w : s.path.waypoints) {
    out << YAML::BeginMap;
    Number(out, "time", w.time);
    Numbers(out, w.relative ? "offset" : "position", w.position);
    Numbers(out, "rotation", w.rotation);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;

  std::vector<std::string> obstacle_names;
  Key(out, "obstacles");
  if (s.obstacles.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const engine::ObstacleSpec& o : s.obstacles) {
    out << YAML::BeginMap;
    Text(out, "name", o.name);
    Number(out, "radius", o.radius);
    Numbers(out, "color", o.rgba.data(), 4);
    Key(out, "motion");
    loader::WriteMotion(out, o.motion);
    out << YAML::EndMap;
    obstacle_names.push_back(o.name);
  }
  out << YAML::EndSeq;

  Key(out, "faults");
  if (s.faults.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const engine::FaultSpec& f : s.faults) {
    out << YAML::BeginMap;
    Key(out, "type") << engine::ToString(f.kind);
    Number(out, "time", f.time);
    loader::FaultFor(f.kind).write(out, f, obstacle_names);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  WritePlant(out, s);
  Integer(out, "safety_substeps", s.safety_substeps);
  WriteOutput(out, s.output);
  out << YAML::EndMap;
  if (!out.good()) {
    throw InputError(s.name + ": error: cannot write the run as YAML: " + out.GetLastError());
  }
  return std::string(out.c_str()) + "\n";
}

}  // namespace
}  // namespace reflex::scenarios::loader

std::string reflex::scenarios::DumpScenario(const engine::Scenario& s, const std::string& folder) {
  return loader::DumpText(s, folder);
}
