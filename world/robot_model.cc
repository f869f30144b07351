#include "world/robot_model.h"

#include <cmath>
#include <sstream>

#include "ik/errors.h"

namespace reflex::world {
namespace {

// The motion of a joint at position q, in its child frame.
Eigen::Isometry3d JointMotion(const JointModel& joint, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  switch (joint.type) {
    case JointModel::kRevolute:
    case JointModel::kContinuous:
      X.linear() = Eigen::AngleAxisd(q, joint.axis_C).toRotationMatrix();
      break;
    case JointModel::kPrismatic:
      X.translation() = q * joint.axis_C;
      break;
    case JointModel::kFixed:
    case JointModel::kFloating:
    case JointModel::kPlanar:
      break;
  }
  return X;
}

}  // namespace

int RobotModel::FindLink(const std::string& link_name) const {
  for (int i = 0; i < static_cast<int>(links.size()); ++i) {
    if (links[i].name == link_name) return i;
  }
  return -1;
}

int RobotModel::FindJoint(const std::string& joint_name) const {
  for (int i = 0; i < static_cast<int>(joints.size()); ++i) {
    if (joints[i].name == joint_name) return i;
  }
  return -1;
}

std::vector<Eigen::Isometry3d> ComputeLinkPoses(const RobotModel& model,
                                                const std::vector<double>& q) {
  if (q.size() != model.joints.size()) {
    std::ostringstream os;
    os << "ComputeLinkPoses: q has " << q.size() << " entries but robot '" << model.name << "' has "
       << model.joints.size() << " joints; pass one value per joint, indexed like "
       << "RobotModel::joints";
    throw InputError(os.str());
  }
  std::vector<Eigen::Isometry3d> X_RL(model.links.size(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 1; i < model.links.size(); ++i) {
    const LinkModel& link = model.links[i];
    const JointModel& joint = model.joints[link.parent_joint_index];
    const double q_j = q[link.parent_joint_index];
    if (!std::isfinite(q_j)) {
      throw InputError("ComputeLinkPoses: the position of joint '" + joint.name +
                       "' is not finite; pass finite joint positions");
    }
    X_RL[i] = X_RL[link.parent_link_index] * joint.X_PC * JointMotion(joint, q_j);
  }
  return X_RL;
}

std::vector<Eigen::Isometry3d> ComputeLinkPoses(
    const RobotModel& model, const std::map<std::string, double>& joint_positions) {
  std::vector<double> q(model.joints.size(), 0.0);
  for (const auto& [joint_name, value] : joint_positions) {
    const int index = model.FindJoint(joint_name);
    if (index < 0) {
      throw InputError("ComputeLinkPoses: '" + joint_name + "' is not a joint of robot '" +
                       model.name + "' (" + model.source + "); check the joint name");
    }
    q[index] = value;
  }
  return ComputeLinkPoses(model, q);
}

}  // namespace reflex::world
