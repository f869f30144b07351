#pragma once

/// @file
/// The whole robot as a tree of links and joints with primitive collision and visual geometry:
/// what the collision world and the renderer consume. Eigen types only; the URDF parsing lives in
/// urdf_loader.h.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace reflex::world {

/// One primitive shape attached to a link.
///
/// The shape is centred on the origin of its frame G, whose pose in the link frame L is X_LG.
/// Cylinders and capsules run along G's z axis: a capsule is the set of points within `size(0)`
/// of the segment from (0, 0, -length/2) to (0, 0, +length/2) in G.
struct Primitive {
  enum Type { kSphere, kBox, kCylinder, kCapsule };

  Type type = kSphere;
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  /// Sphere: (radius, 0, 0). Box: full edge lengths (x, y, z). Cylinder and capsule:
  /// (radius, length, 0), where a capsule's length is that of its segment (without the caps).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// Colour in [0, 1]. Visuals take it from their URDF <material>; collision geometry and visuals
  /// without a colour keep this default grey.
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
  std::string name;  ///< The URDF element's name attribute (may be empty).
};

/// One URDF link.
struct LinkModel {
  std::string name;
  std::string parent_joint;     ///< Empty for the root link.
  int parent_joint_index = -1;  ///< Index into RobotModel::joints; -1 for the root.
  int parent_link_index = -1;   ///< Index into RobotModel::links; -1 for the root.
  /// Mass properties in the link frame L: mass, centre of mass p_LoLcm_L and the inertia about
  /// the centre of mass in L's axes (the URDF inertial frame's rotation already applied). All
  /// zero when the link has no <inertial>.
  double mass = 0.0;
  Eigen::Vector3d p_LoLcm_L = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_Lcm_L = Eigen::Matrix3d::Zero();
  std::vector<Primitive> collision;
  std::vector<Primitive> visual;
  int source_line = 0;  ///< Line of the <link> element in the source file; 0 if unknown.
};

/// One URDF joint between two links.
struct JointModel {
  enum Type { kFixed, kRevolute, kContinuous, kPrismatic, kFloating, kPlanar };

  std::string name;
  Type type = kFixed;
  std::string parent_link;
  std::string child_link;
  int parent_link_index = -1;
  int child_link_index = -1;
  /// Pose of the child link frame C in the parent link frame P at zero joint position.
  Eigen::Isometry3d X_PC = Eigen::Isometry3d::Identity();
  /// Unit motion axis in C (rotation axis, translation direction or plane normal). Unused for
  /// fixed and floating joints.
  Eigen::Vector3d axis_C = Eigen::Vector3d::UnitZ();
  bool has_limits =
      false;              ///< Whether the URDF gave a <limit>; the four values below are 0 if not.
  double lower = 0.0;     ///< rad or m.
  double upper = 0.0;     ///< rad or m.
  double velocity = 0.0;  ///< rad/s or m/s.
  double effort = 0.0;    ///< N·m or N.
  double damping = 0.0;
  double friction = 0.0;
  int source_line = 0;  ///< Line of the <joint> element in the source file; 0 if unknown.
};

/// A whole robot: every link and joint of a URDF tree.
///
/// Links are sorted parents first, so `links[0]` is the root and every link's parent comes
/// before it; joints are sorted the same way (the parent joint of a link comes before the parent
/// joints of its descendants).
struct RobotModel {
  std::string name;    ///< The URDF robot name.
  std::string source;  ///< Where it came from (a file path), for error messages.
  std::vector<LinkModel> links;
  std::vector<JointModel> joints;

  /// Index of the link called `link_name`, or -1.
  int FindLink(const std::string& link_name) const;
  /// Index of the joint called `joint_name`, or -1.
  int FindJoint(const std::string& joint_name) const;
};

/// Poses X_RL of every link L in the root link frame R (`links[0]`, "base" for Baxter), indexed
/// like `model.links`. `q` holds one position per joint, indexed like `model.joints`; the value
/// of a fixed joint is ignored. Revolute and continuous joints rotate about their axis, prismatic
/// joints translate along it; floating and planar joints are held at their origin.
/// @throws std::exception if q.size() != model.joints.size() or an entry is not finite.
std::vector<Eigen::Isometry3d> ComputeLinkPoses(const RobotModel& model,
                                                const std::vector<double>& q);

/// The same, with positions given by joint name; joints not named are at 0 and values given for
/// fixed joints are ignored.
/// @throws std::exception if a name is not a joint of `model` or a value is not finite.
std::vector<Eigen::Isometry3d> ComputeLinkPoses(
    const RobotModel& model, const std::map<std::string, double>& joint_positions);

}  // namespace reflex::world
