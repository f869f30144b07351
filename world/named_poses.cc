#include "world/named_poses.h"

#include <cmath>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "ik/errors.h"

namespace reflex::world {
namespace {

constexpr const char* kFormat =
    "the file must be 'poses:' followed by pose names, each a map of joint: value (see "
    "world/named_poses.h)";

int Line(const YAML::Node& node) { return node.Mark().line + 1; }

std::string At(const std::string& path, int line) { return path + ":" + std::to_string(line); }

bool IsName(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string Number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Throws unless `value` lies within [lower, upper] (a small tolerance for values written to a
// few digits, e.g. the Panda's ready pose at exactly a rounded limit).
void CheckLimits(const NamedPoses& file, const NamedPose& pose, const PoseJoint& j, double lower,
                 double upper) {
  constexpr double kTolerance = 1e-9;
  if (j.value < lower - kTolerance || j.value > upper + kTolerance) {
    throw InputError(At(file.path, j.line) + ": error: pose '" + pose.name + "': " + j.name +
                     " = " + Number(j.value) + " lies outside the joint's limits [" +
                     Number(lower) + ", " + Number(upper) + "]; use a value within them");
  }
}

}  // namespace

const NamedPose& NamedPoses::Find(const std::string& name) const {
  std::string names;
  for (const NamedPose& p : poses) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw InputError(path + ": error: no pose '" + name +
                   "'; the file has: " + (names.empty() ? std::string("none") : names));
}

NamedPoses ReadNamedPoses(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": error: cannot read the poses file; check the path");
  } catch (const YAML::Exception& e) {
    throw InputError(At(path, e.mark.line + 1) + ": error: not valid YAML (" + e.msg + "); " +
                     kFormat);
  }
  if (!root.IsMap()) {
    throw InputError(At(path, root.IsDefined() && !root.IsNull() ? Line(root) : 1) +
                     ": error: not a map of keys; " + kFormat);
  }
  NamedPoses out;
  out.path = path;
  YAML::Node list;
  bool found = false;
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    if (key != "poses") {
      throw InputError(At(path, Line(entry.first)) + ": error: unknown key '" + key +
                       "'; the only top-level key is 'poses'");
    }
    if (found) {
      throw InputError(At(path, Line(entry.first)) + ": error: 'poses' given twice; merge them");
    }
    list = entry.second;
    found = true;
  }
  if (!found) throw InputError(At(path, Line(root)) + ": error: missing key 'poses'; " + kFormat);
  if (!list.IsMap() || list.size() == 0) {
    throw InputError(At(path, Line(list)) +
                     ": error: 'poses' must be a non-empty map of pose names; " + kFormat);
  }
  std::set<std::string> pose_names;
  for (const auto& p : list) {
    NamedPose pose;
    pose.name = p.first.IsScalar() ? p.first.Scalar() : std::string();
    pose.line = Line(p.first);
    if (!IsName(pose.name)) {
      throw InputError(At(path, pose.line) + ": error: pose name '" + pose.name +
                       "' is not a name; use letters, digits, '_' and '-'");
    }
    if (!pose_names.insert(pose.name).second) {
      throw InputError(At(path, pose.line) + ": error: pose '" + pose.name +
                       "' given twice; rename or remove one");
    }
    if (!p.second.IsMap() || p.second.size() == 0) {
      throw InputError(At(path, pose.line) + ": error: pose '" + pose.name +
                       "' must be a non-empty map of joint: value, e.g. 'joint_1: 0.5'");
    }
    std::set<std::string> joint_names;
    for (const auto& j : p.second) {
      PoseJoint joint;
      joint.name = j.first.IsScalar() ? j.first.Scalar() : std::string();
      joint.line = Line(j.first);
      if (joint.name.empty()) {
        throw InputError(At(path, joint.line) + ": error: pose '" + pose.name +
                         "': a joint name must be a plain name");
      }
      if (!joint_names.insert(joint.name).second) {
        throw InputError(At(path, joint.line) + ": error: pose '" + pose.name + "': joint '" +
                         joint.name + "' given twice; keep one");
      }
      bool number = j.second.IsScalar();
      if (number) {
        try {
          joint.value = j.second.as<double>();
        } catch (const YAML::Exception&) {
          number = false;
        }
      }
      if (!number || !std::isfinite(joint.value)) {
        throw InputError(At(path, joint.line) + ": error: pose '" + pose.name + "': " + joint.name +
                         " = '" + (j.second.IsScalar() ? j.second.Scalar() : "") +
                         "' is not a finite number; give the angle in rad, e.g. " + joint.name +
                         ": 0.5");
      }
      pose.joints.push_back(joint);
    }
    out.poses.push_back(pose);
  }
  return out;
}

std::map<std::string, double> PoseJoints(const NamedPoses& file, const NamedPose& pose,
                                         const RobotModel& model) {
  std::map<std::string, double> q;
  for (const PoseJoint& j : pose.joints) {
    const int index = model.FindJoint(j.name);
    if (index < 0 || model.joints[index].type == JointModel::kFixed ||
        model.joints[index].type == JointModel::kFloating ||
        model.joints[index].type == JointModel::kPlanar) {
      std::string names;
      for (const JointModel& m : model.joints) {
        if (m.type == JointModel::kRevolute || m.type == JointModel::kContinuous ||
            m.type == JointModel::kPrismatic) {
          names += (names.empty() ? "" : " ") + m.name;
        }
      }
      throw InputError(At(file.path, j.line) + ": error: pose '" + pose.name + "': '" + j.name +
                       "' is not a " + (index < 0 ? "" : "movable ") + "joint of " + model.name +
                       " (" + model.source + "); its movable joints are: " + names);
    }
    const JointModel& m = model.joints[index];
    if (m.has_limits && m.type != JointModel::kContinuous)
      CheckLimits(file, pose, j, m.lower, m.upper);
    q[j.name] = j.value;
  }
  return q;
}

Eigen::VectorXd PoseOnChain(const NamedPoses& file, const NamedPose& pose,
                            const ik::ChainDescription& chain) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(chain.joints.size()));
  for (const PoseJoint& j : pose.joints) {
    std::size_t i = 0;
    while (i < chain.joints.size() && chain.joints[i].name != j.name) ++i;
    if (i == chain.joints.size()) {
      std::string names;
      for (const ik::JointDescription& d : chain.joints)
        names += (names.empty() ? "" : " ") + d.name;
      throw InputError(At(file.path, j.line) + ": error: pose '" + pose.name + "': '" + j.name +
                       "' is not a joint of the chain " + chain.base_link + " -> " +
                       chain.tip_link + " (" + chain.source + "); its joints are: " + names);
    }
    CheckLimits(file, pose, j, chain.joints[i].limits.lower, chain.joints[i].limits.upper);
    q[static_cast<Eigen::Index>(i)] = j.value;
  }
  return q;
}

}  // namespace reflex::world
