#include "world/urdf_loader.h"

#include <tinyxml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "ik/errors.h"
#include "ik/kinematic_chain.h"

namespace reflex::world {
namespace {

// Suffixes of the three elements that encode one capsule (see urdf_loader.h).
constexpr char kCapsuleSuffix[] = "_capsule";
constexpr char kCap0Suffix[] = "_cap0";
constexpr char kCap1Suffix[] = "_cap1";
// A zero-length axis is rejected below this norm.
constexpr double kMinAxisNorm = 1e-9;
// Capsule triples must agree to these tolerances (radius in m, cap centre in m).
constexpr double kCapsuleRadiusTolerance = 1e-9;
constexpr double kCapsuleCapTolerance = 1e-6;
// How many link names an "unknown link" message lists.
constexpr int kNamesToList = 8;

// Throws ModelError as "<file>:<line>: error: <element>: <what>. Fix: <fix>".
[[noreturn]] void Fail(const std::string& file, int line, const std::string& element,
                       const std::string& what, const std::string& fix) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line;
  os << ": error: ";
  if (!element.empty()) os << element << ": ";
  os << what << ". Fix: " << fix << ".";
  throw ModelError(os.str());
}

std::string Quoted(const std::string& kind, const std::string& name) {
  return kind + " '" + name + "'";
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string FormatVector(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

// ------------------------------------------------------------------------------------------------
// Capturing urdfdom's console output.

// While alive, collects console_bridge messages (warnings and errors) instead of printing them.
class ConsoleCapture final : public console_bridge::OutputHandler {
 public:
  ConsoleCapture() : previous_level_(console_bridge::getLogLevel()) {
    console_bridge::useOutputHandler(this);
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  }
  ~ConsoleCapture() override {
    console_bridge::restorePreviousOutputHandler();
    console_bridge::setLogLevel(previous_level_);
  }
  ConsoleCapture(const ConsoleCapture&) = delete;
  ConsoleCapture& operator=(const ConsoleCapture&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_.push_back(text);
  }

  const std::vector<std::string>& messages() const { return messages_; }

 private:
  console_bridge::LogLevel previous_level_;
  std::vector<std::string> messages_;
};

// ------------------------------------------------------------------------------------------------
// Pre-parse with TinyXML: XML errors with line numbers, element lines, number checks.

// One <joint> as the XML states it, before urdfdom sees it.
struct JointEdge {
  std::string name;
  int line = 0;
  std::string parent;  // <parent link="...">; empty if absent
  std::string child;   // <child link="...">; empty if absent
};

struct SourceIndex {
  std::map<std::string, int> link_line;   // link name -> line of its <link>
  std::map<std::string, int> link_order;  // link name -> position in the file
  std::map<std::string, int> joint_line;  // joint name -> line of its <joint>
  // link name -> lines of its <collision> and <visual> children, in file order.
  std::map<std::string, std::vector<int>> collision_lines;
  std::map<std::string, std::vector<int>> visual_lines;
  std::vector<std::string> links;  // link names in file order
  std::vector<JointEdge> joints;   // joints in file order
};

// The numeric URDF attributes: three numbers each, four for rgba, and single numbers.
// clang-format off
constexpr const char* kVectorAttributes[] = {"xyz", "rpy", "size", "scale"};
constexpr const char* kScalarAttributes[] = {
    "lower", "upper", "velocity", "effort", "damping", "friction", "value", "ixx", "ixy", "ixz",
    "iyy", "iyz", "izz", "radius", "length", "soft_lower_limit", "soft_upper_limit", "k_position",
    "k_velocity", "multiplier", "offset", "rising", "falling"};
// clang-format on

int LineOf(const std::map<std::string, int>& lines, const std::string& name) {
  const auto it = lines.find(name);
  return it == lines.end() ? 0 : it->second;
}

// How many numbers an attribute holds; 0 if it is not numeric.
int NumberCount(const std::string& attribute) {
  for (const char* name : kVectorAttributes) {
    if (attribute == name) return 3;
  }
  if (attribute == "rgba") return 4;
  for (const char* name : kScalarAttributes) {
    if (attribute == name) return 1;
  }
  return 0;
}

// Checks that every numeric attribute in the subtree of `element` holds finite numbers.
void CheckNumbers(const std::string& file, const std::string& owner, const TiXmlElement& element) {
  for (const TiXmlAttribute* attribute = element.FirstAttribute(); attribute != nullptr;
       attribute = attribute->Next()) {
    const int expected = NumberCount(attribute->Name());
    if (expected == 0) continue;
    const std::string where = owner + ", <" + element.ValueStr() + " " + attribute->Name() + "=\"" +
                              attribute->ValueStr() + "\">";
    std::istringstream tokens(attribute->ValueStr());
    std::string token;
    int count = 0;
    while (tokens >> token) {
      ++count;
      const char* begin = token.c_str();
      if (*begin == '+') ++begin;
      const char* end = token.c_str() + token.size();
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(begin, end, value);
      if (ec == std::errc::result_out_of_range) {
        Fail(file, element.Row(), where, "'" + token + "' is out of the range of a double",
             "write a finite number");
      }
      if (ec != std::errc() || ptr != end) {
        Fail(file, element.Row(), where, "'" + token + "' is not a number",
             "write a decimal number such as 0.25 or 1e-3");
      }
      if (!std::isfinite(value)) {
        Fail(file, element.Row(), where, "'" + token + "' is not a finite number",
             "write a finite number (nan and inf are not allowed)");
      }
    }
    if (count != expected) {
      Fail(file, element.Row(), where,
           "expected " + std::to_string(expected) + " number(s), found " + std::to_string(count),
           "write exactly " + std::to_string(expected) + " space-separated number(s)");
    }
  }
  for (const TiXmlElement* child = element.FirstChildElement(); child != nullptr;
       child = child->NextSiblingElement()) {
    CheckNumbers(file, owner, *child);
  }
}

// Lists up to kNamesToList quoted names, then how many there are in all.
std::string ListNames(const std::vector<std::string>& names) {
  std::string list;
  const int count = static_cast<int>(names.size());
  for (int i = 0; i < count && i < kNamesToList; ++i) {
    if (i > 0) list += ", ";
    list += "'" + names[i] + "'";
  }
  if (count > kNamesToList) list += ", ... (" + std::to_string(count) + " in all)";
  return list;
}

// Checks that the joints connect the links into one tree, on the XML before urdfdom sees it:
// urdfdom accepts a link with two parent joints (it keeps the last) and a cycle below the root,
// and the loaders would then recurse forever. In this order: every joint names two different
// links that exist; no link is the child of two joints; no cycle; one root (no disconnected
// part). Each failure names the joint or link, its line and the fix.
void CheckGraph(const std::string& file, const SourceIndex& index) {
  if (index.links.empty()) {
    Fail(file, 0, "", "the robot has no <link>", "add the robot's links and joints");
  }
  const int num_links = static_cast<int>(index.links.size());
  std::map<std::string, int> link_id;
  for (int i = 0; i < num_links; ++i) link_id.emplace(index.links[i], i);
  for (const JointEdge& joint : index.joints) {
    const std::string where = Quoted("joint", joint.name);
    for (const bool is_parent : {true, false}) {
      const std::string& link = is_parent ? joint.parent : joint.child;
      if (link_id.count(link) == 0) {
        Fail(file, joint.line, where,
             std::string("the ") + (is_parent ? "parent" : "child") + " link '" + link +
                 "' is not defined by any <link> (the links are " + ListNames(index.links) + ")",
             "add <link name=\"" + link + "\"/> or correct the link name");
      }
    }
    if (joint.parent == joint.child) {
      Fail(file, joint.line, where,
           "the joint's parent and child are the same link '" + joint.child + "'",
           "connect two different links");
    }
  }
  // parent_joint[l]: index into index.joints of the joint whose child is link l, or -1.
  std::vector<int> parent_joint(num_links, -1);
  for (int j = 0; j < static_cast<int>(index.joints.size()); ++j) {
    const JointEdge& joint = index.joints[j];
    const int child = link_id.at(joint.child);
    if (parent_joint[child] >= 0) {
      const JointEdge& first = index.joints[parent_joint[child]];
      Fail(file, joint.line, Quoted("joint", joint.name),
           "link '" + joint.child + "' already has the parent joint '" + first.name + "' (line " +
               std::to_string(first.line) +
               "); a second parent joint closes a kinematic loop, and a URDF describes a tree in "
               "which every link has at most one parent joint",
           "remove joint '" + joint.name + "' or '" + first.name +
               "', or give it a new child link (closed chains are not supported)");
    }
    parent_joint[child] = j;
  }
  // Cycles: with at most one parent per link, walk up from every link; meeting a link of the
  // current walk again closes a cycle. state: 0 unvisited, 1 on the current walk, 2 finished.
  std::vector<int> state(num_links, 0);
  for (int start = 0; start < num_links; ++start) {
    std::vector<int> walk;
    int l = start;
    while (l >= 0 && state[l] == 0) {
      state[l] = 1;
      walk.push_back(l);
      l = parent_joint[l] < 0 ? -1 : link_id.at(index.joints[parent_joint[l]].parent);
    }
    if (l >= 0 && state[l] == 1) {
      // The cycle is the part of the walk from l on: l, parent(l), ..., x with parent(x) = l.
      // Listed top-down: l -> x -> ... -> parent(l) -> l, each link with its parent joint.
      const auto pos = std::find(walk.begin(), walk.end(), l);
      std::vector<int> down(pos + 1, walk.end());
      std::reverse(down.begin(), down.end());
      down.push_back(l);
      std::string links = "'" + index.links[l] + "'";
      std::string joints;
      int line = 0;
      for (const int child : down) {
        const JointEdge& joint = index.joints[parent_joint[child]];
        if (!joints.empty()) joints += ", ";
        joints += "'" + joint.name + "' (line " + std::to_string(joint.line) + ")";
        line = std::max(line, joint.line);
        links += " -> '" + index.links[child] + "'";
      }
      Fail(
          file, line, "",
          "the joints " + joints + " form a cycle: link " + links + "; a URDF must describe a tree",
          "remove one joint of the cycle (closed chains are not supported)");
    }
    for (const int k : walk) state[k] = 2;
  }
  // One root: the links without a parent joint. The tree with the most links is the robot;
  // every other one is disconnected from it.
  std::vector<int> root(num_links, -1);
  std::vector<int> tree_size(num_links, 0);  // root -> links in its tree
  std::vector<std::string> roots;
  for (int l = 0; l < num_links; ++l) {
    std::vector<int> walk;  // up to the first link whose root is known, or to a root
    int r = l;
    while (root[r] < 0 && parent_joint[r] >= 0) {
      walk.push_back(r);
      r = link_id.at(index.joints[parent_joint[r]].parent);
    }
    if (root[r] < 0) root[r] = r;
    for (const int k : walk) root[k] = root[r];
    if (parent_joint[l] < 0) roots.push_back(index.links[l]);
  }
  for (int l = 0; l < num_links; ++l) ++tree_size[root[l]];
  if (roots.size() > 1) {
    int main_root = -1;  // the largest tree; the first in file order among equals
    for (int r = 0; r < num_links; ++r) {
      if (parent_joint[r] < 0 && (main_root < 0 || tree_size[r] > tree_size[main_root])) {
        main_root = r;
      }
    }
    for (int l = 0; l < num_links; ++l) {
      if (parent_joint[l] >= 0 || l == main_root) continue;
      const std::string& name = index.links[l];
      const int size = tree_size[l];
      Fail(file, LineOf(index.link_line, name), Quoted("link", name),
           "the link" +
               (size > 1 ? " and its " + std::to_string(size - 1) + " descendant link(s)"
                         : std::string()) +
               " are not connected to the tree of root link '" + index.links[main_root] +
               "' (the file has " + std::to_string(roots.size()) + " separate trees, with roots " +
               ListNames(roots) + ")",
           "connect '" + name +
               "' to the robot with a joint (a fixed joint if it does not move), "
               "or remove it");
    }
  }
}

SourceIndex PreParse(const std::string& file, const std::string& text) {
  TiXmlDocument document;
  document.Parse(text.c_str());
  if (document.Error()) {
    Fail(file, document.ErrorRow(), "", std::string("malformed XML: ") + document.ErrorDesc(),
         "correct the XML syntax at or before that line (unclosed or mismatched tags, missing "
         "quotes)");
  }
  const TiXmlElement* robot = document.RootElement();
  if (robot == nullptr || robot->ValueStr() != "robot") {
    Fail(file, robot == nullptr ? 0 : robot->Row(), "", "the top-level element is not <robot>",
         "wrap the links and joints in <robot name=\"...\">");
  }
  SourceIndex index;
  int order = 0;
  for (const TiXmlElement* element = robot->FirstChildElement(); element != nullptr;
       element = element->NextSiblingElement()) {
    const std::string tag = element->ValueStr();
    if (tag != "link" && tag != "joint" && tag != "material") continue;
    const char* name_attribute = element->Attribute("name");
    if (name_attribute == nullptr) {
      Fail(file, element->Row(), "<" + tag + ">", "the element has no name attribute",
           "give every <" + tag + "> a unique name=\"...\"");
    }
    const std::string name = name_attribute;
    const std::string owner = Quoted(tag, name);
    CheckNumbers(file, owner, *element);
    if (tag == "link") {
      if (const int first = LineOf(index.link_line, name); first > 0) {
        Fail(file, element->Row(), owner,
             "a second link has this name (the first is at line " + std::to_string(first) + ")",
             "give every <link> a unique name");
      }
      index.link_line.emplace(name, element->Row());
      index.link_order.emplace(name, order++);
      index.links.push_back(name);
      for (const TiXmlElement* child = element->FirstChildElement(); child != nullptr;
           child = child->NextSiblingElement()) {
        if (child->ValueStr() == "collision") index.collision_lines[name].push_back(child->Row());
        if (child->ValueStr() == "visual") index.visual_lines[name].push_back(child->Row());
      }
    } else if (tag == "joint") {
      if (const int first = LineOf(index.joint_line, name); first > 0) {
        Fail(file, element->Row(), owner,
             "a second joint has this name (the first is at line " + std::to_string(first) + ")",
             "give every <joint> a unique name");
      }
      index.joint_line.emplace(name, element->Row());
      JointEdge edge;
      edge.name = name;
      edge.line = element->Row();
      for (const char* end : {"parent", "child"}) {
        const TiXmlElement* link = element->FirstChildElement(end);
        const char* link_name = link == nullptr ? nullptr : link->Attribute("link");
        if (link_name == nullptr || *link_name == '\0') {
          Fail(file, link == nullptr ? element->Row() : link->Row(), owner,
               std::string("the joint has no <") + end + " link=\"...\"/>",
               std::string("add <") + end + " link=\"NAME\"/> naming the " + end +
                   " link of the joint");
        }
        (std::string(end) == "parent" ? edge.parent : edge.child) = link_name;
      }
      index.joints.push_back(std::move(edge));
      const char* type = element->Attribute("type");
      const std::string type_name = type == nullptr ? "" : type;
      if ((type_name == "revolute" || type_name == "prismatic") &&
          element->FirstChildElement("limit") == nullptr) {
        Fail(file, element->Row(), owner, "a " + type_name + " joint has no <limit> element",
             "add <limit lower=\"...\" upper=\"...\" velocity=\"...\" effort=\"...\"/> "
             "(Reflex needs position and velocity limits on every " +
                 type_name + " joint)");
      }
    }
  }
  CheckGraph(file, index);
  return index;
}

// ------------------------------------------------------------------------------------------------
// From urdfdom's types to Eigen.

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

JointModel::Type ToJointType(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return JointModel::kRevolute;
    case urdf::Joint::CONTINUOUS:
      return JointModel::kContinuous;
    case urdf::Joint::PRISMATIC:
      return JointModel::kPrismatic;
    case urdf::Joint::FLOATING:
      return JointModel::kFloating;
    case urdf::Joint::PLANAR:
      return JointModel::kPlanar;
    default:
      return JointModel::kFixed;
  }
}

std::string JointTypeName(JointModel::Type type) {
  switch (type) {
    case JointModel::kFixed:
      return "fixed";
    case JointModel::kRevolute:
      return "revolute";
    case JointModel::kContinuous:
      return "continuous";
    case JointModel::kPrismatic:
      return "prismatic";
    case JointModel::kFloating:
      return "floating";
    case JointModel::kPlanar:
      return "planar";
  }
  return "unknown";
}

// ------------------------------------------------------------------------------------------------
// Geometry.

// `kind` is "collision" or "visual"; used in messages only.
Primitive ToPrimitive(const std::string& file, int line, const std::string& link_name,
                      const std::string& kind, const std::string& element_name,
                      const urdf::Geometry* geometry, const urdf::Pose& origin) {
  const std::string where = Quoted("link", link_name) + ", " + kind + " '" + element_name + "'";
  if (geometry == nullptr) {
    Fail(file, line, where, "the element has no geometry", "add a <geometry> with a primitive");
  }
  Primitive primitive;
  primitive.name = element_name;
  primitive.X_LG = ToIsometry(origin);
  switch (geometry->type) {
    case urdf::Geometry::SPHERE: {
      const auto& sphere = static_cast<const urdf::Sphere&>(*geometry);
      primitive.type = Primitive::kSphere;
      primitive.size = Eigen::Vector3d(sphere.radius, 0.0, 0.0);
      break;
    }
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      primitive.type = Primitive::kBox;
      primitive.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*geometry);
      primitive.type = Primitive::kCylinder;
      primitive.size = Eigen::Vector3d(cylinder.radius, cylinder.length, 0.0);
      break;
    }
    default:
      Fail(file, line, where,
           "mesh geometry is not supported; Reflex's collision world and renderer use primitives "
           "only",
           "replace the <mesh> by a <box>, <sphere>, <cylinder> or capsule triple that covers it");
  }
  if ((primitive.size.array() < 0.0).any()) {
    Fail(file, line, where, "a size or radius is negative", "give non-negative dimensions");
  }
  return primitive;
}

// Merges capsule triples (cylinder "<n>_capsule" + spheres "<n>_capsule_cap0/1") into one
// kCapsule, checking that they describe one capsule. lines[i] is the source line of raw[i].
std::vector<Primitive> MergeCapsules(const std::string& file, const std::string& link_name,
                                     const std::string& kind, const std::vector<Primitive>& raw,
                                     const std::vector<int>& lines) {
  const std::string convention =
      "a capsule is a <cylinder> named <n>_capsule plus <sphere>s of the same radius named "
      "<n>_capsule_cap0 and <n>_capsule_cap1 at -length/2 and +length/2 along the cylinder's "
      "z axis";
  const auto where = [&](const std::string& name) {
    return Quoted("link", link_name) + ", " + kind + " '" + name + "'";
  };
  const std::string cap0 = std::string(kCapsuleSuffix) + kCap0Suffix;
  const std::string cap1 = std::string(kCapsuleSuffix) + kCap1Suffix;
  // Every element that takes part in a capsule triple, by name.
  std::map<std::string, int> by_name;
  for (int i = 0; i < static_cast<int>(raw.size()); ++i) {
    const std::string& name = raw[i].name;
    if (!EndsWith(name, kCapsuleSuffix) && !EndsWith(name, cap0) && !EndsWith(name, cap1)) {
      continue;
    }
    if (!by_name.emplace(name, i).second) {
      Fail(file, lines[i], where(name), "two elements of the link have this name",
           "give each element of a capsule triple a unique name (" + convention + ")");
    }
  }
  // Caps must belong to a cylinder and be spheres.
  for (const auto& [name, i] : by_name) {
    if (EndsWith(name, kCapsuleSuffix)) continue;
    const std::string cylinder_name = name.substr(0, name.size() - std::strlen(kCap0Suffix));
    if (by_name.count(cylinder_name) == 0) {
      Fail(file, lines[i], where(name), "a capsule cap has no cylinder '" + cylinder_name + "'",
           "add the cylinder or rename the sphere (" + convention + ")");
    }
    if (raw[i].type != Primitive::kSphere) {
      Fail(file, lines[i], where(name), "a capsule cap must be a <sphere>",
           "make it a sphere of the cylinder's radius (" + convention + ")");
    }
  }
  std::vector<Primitive> merged;
  for (int i = 0; i < static_cast<int>(raw.size()); ++i) {
    const Primitive& cylinder = raw[i];
    if (by_name.count(cylinder.name) == 0) {
      merged.push_back(cylinder);  // not part of a capsule
      continue;
    }
    if (!EndsWith(cylinder.name, kCapsuleSuffix)) continue;  // a cap, merged with its cylinder
    if (cylinder.type != Primitive::kCylinder) {
      Fail(file, lines[i], where(cylinder.name),
           "an element named like a capsule (*_capsule) must be a <cylinder>",
           "make it a cylinder or rename it (" + convention + ")");
    }
    const double radius = cylinder.size(0);
    const double length = cylinder.size(1);
    const char* const suffixes[2] = {kCap0Suffix, kCap1Suffix};
    for (int end = 0; end < 2; ++end) {
      const std::string cap_name = cylinder.name + suffixes[end];
      const auto it = by_name.find(cap_name);
      if (it == by_name.end()) {
        Fail(file, lines[i], where(cylinder.name), "the capsule has no sphere '" + cap_name + "'",
             "add it (" + convention + ")");
      }
      const Primitive& cap = raw[it->second];
      const int cap_line = lines[it->second];
      if (std::abs(cap.size(0) - radius) > kCapsuleRadiusTolerance) {
        std::ostringstream what;
        what << "the cap radius " << cap.size(0) << " differs from the cylinder radius " << radius;
        Fail(file, cap_line, where(cap_name), what.str(),
             "give both caps the cylinder's radius (" + convention + ")");
      }
      const Eigen::Vector3d expected =
          cylinder.X_LG * Eigen::Vector3d(0.0, 0.0, (end == 0 ? -0.5 : 0.5) * length);
      const Eigen::Vector3d actual = cap.X_LG.translation();
      if ((actual - expected).norm() > kCapsuleCapTolerance) {
        Fail(file, cap_line, where(cap_name),
             "the cap centre " + FormatVector(actual) + " is not at the cylinder's " +
                 (end == 0 ? "-z" : "+z") + " end " + FormatVector(expected),
             "move the sphere to " + FormatVector(expected) + " in the link frame (" + convention +
                 ")");
      }
    }
    Primitive capsule = cylinder;
    capsule.type = Primitive::kCapsule;
    capsule.size = Eigen::Vector3d(radius, length, 0.0);
    merged.push_back(capsule);
  }
  return merged;
}

// Line of the i-th element in `lines`, or `fallback` if unknown.
int ElementLine(const std::map<std::string, std::vector<int>>& lines, const std::string& link,
                std::size_t i, int fallback) {
  const auto it = lines.find(link);
  return it != lines.end() && i < it->second.size() ? it->second[i] : fallback;
}

void ReadGeometry(const std::string& file, const SourceIndex& index, int link_line,
                  const urdf::Link& link, LinkModel* out) {
  std::vector<Primitive> collision;
  std::vector<int> collision_lines;
  for (std::size_t i = 0; i < link.collision_array.size(); ++i) {
    const auto& element = link.collision_array[i];
    if (element == nullptr) continue;
    const int line = ElementLine(index.collision_lines, link.name, i, link_line);
    collision.push_back(ToPrimitive(file, line, link.name, "collision", element->name,
                                    element->geometry.get(), element->origin));
    collision_lines.push_back(line);
  }
  std::vector<Primitive> visual;
  std::vector<int> visual_lines;
  for (std::size_t i = 0; i < link.visual_array.size(); ++i) {
    const auto& element = link.visual_array[i];
    if (element == nullptr) continue;
    const int line = ElementLine(index.visual_lines, link.name, i, link_line);
    Primitive primitive = ToPrimitive(file, line, link.name, "visual", element->name,
                                      element->geometry.get(), element->origin);
    if (element->material != nullptr) {
      const urdf::Color& color = element->material->color;
      const Eigen::Vector4d rgba(static_cast<double>(color.r), static_cast<double>(color.g),
                                 static_cast<double>(color.b), static_cast<double>(color.a));
      if (!rgba.isZero()) primitive.rgba = rgba;
    }
    visual.push_back(primitive);
    visual_lines.push_back(line);
  }
  out->collision = MergeCapsules(file, link.name, "collision", collision, collision_lines);
  out->visual = MergeCapsules(file, link.name, "visual", visual, visual_lines);
}

// ------------------------------------------------------------------------------------------------
// The whole model.

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    Fail(path, 0, "", "the URDF path is a folder, not a file",
         "give the path of the .urdf file itself (e.g. " +
             (std::filesystem::path(path) / "robot.urdf").string() + ")");
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) {
    Fail(path, 0, "", "cannot open the URDF file (it does not exist or is not readable)",
         "check the path; a relative path is resolved against the working directory");
  }
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

// Turns urdfdom's captured messages into one error, pointing at the first element they name.
[[noreturn]] void FailFromUrdfdom(const std::string& file, const SourceIndex& index,
                                  const std::vector<std::string>& messages) {
  std::string joined;
  for (const std::string& message : messages) {
    if (!joined.empty()) joined += "; ";
    joined += message;
  }
  if (joined.empty()) joined = "no details given";
  int line = 0;
  std::string element;
  const std::regex bracketed(R"(\[([^\]]*)\])");
  for (auto it = std::sregex_iterator(joined.begin(), joined.end(), bracketed);
       it != std::sregex_iterator() && line == 0; ++it) {
    const std::string name = (*it)[1].str();
    if (const int joint_line = LineOf(index.joint_line, name); joint_line > 0) {
      line = joint_line;
      element = Quoted("joint", name);
    } else if (const int link_line = LineOf(index.link_line, name); link_line > 0) {
      line = link_line;
      element = Quoted("link", name);
    }
  }
  Fail(file, line, element, "urdfdom rejected the file: " + joined,
       "correct the element urdfdom names (every joint needs a parent and child that exist, "
       "the links must form a single tree, and limits need velocity and effort)");
}

// `path` names the source in messages and in RobotModel::source.
RobotModel ParseModel(const std::string& text, const std::string& path, bool with_geometry) {
  const SourceIndex index = PreParse(path, text);

  urdf::ModelInterfaceSharedPtr urdf_model;
  {
    ConsoleCapture capture;
    std::vector<std::string> messages;
    try {
      urdf_model = urdf::parseURDF(text);
    } catch (const std::exception& e) {
      messages.push_back(e.what());
    }
    if (urdf_model == nullptr) {
      messages.insert(messages.begin(), capture.messages().begin(), capture.messages().end());
      FailFromUrdfdom(path, index, messages);
    }
  }
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (root == nullptr) {
    Fail(path, 0, "", "the URDF has no root link", "make the links form one tree");
  }

  RobotModel model;
  model.name = urdf_model->getName();
  model.source = path;

  // Depth-first from the root, children in file order, so parents come first. An explicit stack
  // (CheckGraph has made the links a tree) so that a deep chain cannot overflow the call stack.
  std::vector<std::pair<const urdf::Link*, int>> stack;  // (link, parent index)
  const std::function<void(const urdf::Link&, int)> add_link = [&](const urdf::Link& link,
                                                                   int parent_index) {
    const int line = LineOf(index.link_line, link.name);
    LinkModel out;
    out.name = link.name;
    out.source_line = line;
    out.parent_link_index = parent_index;
    if (parent_index >= 0) {
      const urdf::Joint& joint = *link.parent_joint;
      const std::string where = Quoted("joint", joint.name);
      const int joint_line = LineOf(index.joint_line, joint.name);
      JointModel j;
      j.name = joint.name;
      j.type = ToJointType(joint.type);
      j.parent_link = joint.parent_link_name;
      j.child_link = joint.child_link_name;
      j.parent_link_index = parent_index;
      j.child_link_index = static_cast<int>(model.links.size());
      j.X_PC = ToIsometry(joint.parent_to_joint_origin_transform);
      j.source_line = joint_line;
      if (j.type != JointModel::kFixed && j.type != JointModel::kFloating) {
        const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
        if (axis.norm() < kMinAxisNorm) {
          Fail(path, joint_line, where,
               "the " + JointTypeName(j.type) + " joint's <axis xyz> is the zero vector",
               "give a non-zero axis in the child frame, e.g. <axis xyz=\"0 0 1\"/>");
        }
        j.axis_C = axis.normalized();
      }
      if (joint.limits != nullptr) {
        j.has_limits = true;
        j.lower = joint.limits->lower;
        j.upper = joint.limits->upper;
        j.velocity = joint.limits->velocity;
        j.effort = joint.limits->effort;
      }
      if (j.type == JointModel::kRevolute || j.type == JointModel::kPrismatic) {
        if (!j.has_limits) {
          Fail(path, joint_line, where, "the joint has no <limit> element",
               "add <limit lower=\"...\" upper=\"...\" velocity=\"...\" effort=\"...\"/>");
        }
        if (j.lower > j.upper) {
          std::ostringstream what;
          what << "<limit> lower " << j.lower << " is greater than upper " << j.upper;
          Fail(path, joint_line, where, what.str(), "swap them or correct the limit values");
        }
        if (!(j.velocity > 0.0)) {
          std::ostringstream what;
          what << "<limit> velocity " << j.velocity << " is not positive";
          Fail(path, joint_line, where, what.str(),
               "give the joint's maximum speed as a positive velocity");
        }
        if (j.effort < 0.0) {
          std::ostringstream what;
          what << "<limit> effort " << j.effort << " is negative";
          Fail(path, joint_line, where, what.str(), "give a non-negative effort limit");
        }
      }
      if (joint.dynamics != nullptr) {
        j.damping = joint.dynamics->damping;
        j.friction = joint.dynamics->friction;
      }
      out.parent_joint = j.name;
      out.parent_joint_index = static_cast<int>(model.joints.size());
      model.joints.push_back(std::move(j));
    }
    if (link.inertial != nullptr) {
      const urdf::Inertial& inertial = *link.inertial;
      if (inertial.mass < 0.0) {
        std::ostringstream what;
        what << "the <mass value> " << inertial.mass << " is negative";
        Fail(path, line, Quoted("link", link.name), what.str(), "give a non-negative mass");
      }
      const Eigen::Isometry3d X_LI = ToIsometry(inertial.origin);
      Eigen::Matrix3d I_I;
      I_I << inertial.ixx, inertial.ixy, inertial.ixz,  //
          inertial.ixy, inertial.iyy, inertial.iyz,     //
          inertial.ixz, inertial.iyz, inertial.izz;
      out.mass = inertial.mass;
      out.p_LoLcm_L = X_LI.translation();
      out.I_Lcm_L = X_LI.linear() * I_I * X_LI.linear().transpose();
    }
    if (with_geometry) ReadGeometry(path, index, line, link, &out);
    const int this_index = static_cast<int>(model.links.size());
    model.links.push_back(std::move(out));

    std::vector<urdf::LinkSharedPtr> children = link.child_links;
    std::sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return LineOf(index.link_order, a->name) < LineOf(index.link_order, b->name);
    });
    for (auto it = children.rbegin(); it != children.rend(); ++it) {
      stack.emplace_back(it->get(), this_index);
    }
  };
  stack.emplace_back(root.get(), -1);
  while (!stack.empty()) {
    const auto [link, parent_index] = stack.back();
    stack.pop_back();
    add_link(*link, parent_index);
  }
  return model;
}

RobotModel ReadModel(const std::string& path, bool with_geometry) {
  return ParseModel(ReadFile(path), path, with_geometry);
}

// ------------------------------------------------------------------------------------------------
// Chain extraction.

std::string SomeLinkNames(const RobotModel& model) {
  std::string names;
  const int count = static_cast<int>(model.links.size());
  for (int i = 0; i < count && i < kNamesToList; ++i) {
    if (i > 0) names += ", ";
    names += "'" + model.links[i].name + "'";
  }
  if (count > kNamesToList) names += ", ... (" + std::to_string(count) + " links)";
  return names;
}

// One link's mass properties expressed in a chain frame F.
struct MassItem {
  double mass = 0.0;
  Eigen::Vector3d p_FoLcm_F;
  Eigen::Matrix3d I_Lcm_F;  // about the link's centre of mass, in F's axes
};

// Combines rigidly attached masses into one body: total mass, centre of mass and the inertia
// about that centre of mass (parallel-axis theorem).
ik::BodyInertia Combine(const std::vector<MassItem>& items) {
  ik::BodyInertia body;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  for (const MassItem& item : items) {
    body.mass += item.mass;
    first_moment += item.mass * item.p_FoLcm_F;
  }
  if (body.mass <= 0.0) return body;
  body.p_BoBcm_B = first_moment / body.mass;
  for (const MassItem& item : items) {
    const Eigen::Vector3d d = item.p_FoLcm_F - body.p_BoBcm_B;
    body.I_Bcm_B += item.I_Lcm_F +
                    item.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return body;
}

}  // namespace

ik::ChainDescription ExtractChain(const RobotModel& model, const std::string& base_link,
                                  const std::string& tip_link) {
  const std::string& file = model.source;
  const int base_index = model.FindLink(base_link);
  if (base_index < 0) {
    Fail(file, 0, Quoted("link", base_link),
         "the chain base link is not in robot '" + model.name + "'; valid link names include " +
             SomeLinkNames(model),
         "pass one of the model's link names as base_link");
  }
  const int tip_index = model.FindLink(tip_link);
  if (tip_index < 0) {
    Fail(file, 0, Quoted("link", tip_link),
         "the chain tip link is not in robot '" + model.name + "'; valid link names include " +
             SomeLinkNames(model),
         "pass one of the model's link names as tip_link");
  }

  // Joints from the base down to the tip.
  std::vector<int> path;
  int link_index = tip_index;
  while (link_index != base_index && link_index > 0) {
    path.push_back(model.links[link_index].parent_joint_index);
    link_index = model.links[link_index].parent_link_index;
  }
  if (link_index != base_index) {
    std::string ancestors;
    for (int i = tip_index; i >= 0; i = model.links[i].parent_link_index) {
      ancestors += (ancestors.empty() ? "'" : " <- '") + model.links[i].name + "'";
    }
    Fail(file, model.links[tip_index].source_line, Quoted("link", tip_link),
         "the tip is not a descendant of base link '" + base_link +
             "' (the path from the tip to the root is " + ancestors + ")",
         "choose a base link among the tip's ancestors, or swap base and tip");
  }
  std::reverse(path.begin(), path.end());

  ik::ChainDescription chain;
  chain.source = file;
  chain.base_link = base_link;
  chain.tip_link = tip_link;
  std::vector<int> frame_links = {base_index};  // frame f + 1 -> its link
  Eigen::Isometry3d X_PL = Eigen::Isometry3d::Identity();
  for (const int joint_index : path) {
    const JointModel& joint = model.joints[joint_index];
    if (joint.type == JointModel::kFixed) {
      X_PL = X_PL * joint.X_PC;
      continue;
    }
    if (joint.type != JointModel::kRevolute) {
      Fail(file, joint.source_line, Quoted("joint", joint.name),
           "a " + JointTypeName(joint.type) + " joint lies on the chain from '" + base_link +
               "' to '" + tip_link +
               "', but Reflex's chain supports only revolute joints (fixed joints are folded in)",
           "make the joint revolute (with <limit>) or fixed, or choose a base and tip whose path "
           "avoids it");
    }
    if (static_cast<int>(chain.joints.size()) == ik::kMaxJoints) {
      int revolute = 0;
      for (const int j : path) revolute += model.joints[j].type == JointModel::kRevolute ? 1 : 0;
      Fail(file, joint.source_line, Quoted("joint", joint.name),
           "the chain from '" + base_link + "' to '" + tip_link + "' has " +
               std::to_string(revolute) + " revolute joints, more than the " +
               std::to_string(ik::kMaxJoints) +
               " Reflex supports (ik::kMaxJoints, the fixed capacity that keeps the control tick "
               "free of heap allocation); this is the first joint beyond the limit",
           "choose a base and tip at most " + std::to_string(ik::kMaxJoints) +
               " revolute joints apart, or make the extra joints fixed");
    }
    ik::JointDescription description;
    description.name = joint.name;
    description.child_link = joint.child_link;
    description.X_PJ = X_PL * joint.X_PC;
    description.axis_J = joint.axis_C;
    description.limits.lower = joint.lower;
    description.limits.upper = joint.upper;
    description.limits.velocity = joint.velocity;
    description.limits.effort = joint.effort;
    description.damping = joint.damping;
    description.friction = joint.friction;
    chain.joints.push_back(description);
    frame_links.push_back(joint.child_link_index);
    X_PL = Eigen::Isometry3d::Identity();
  }
  if (chain.joints.empty()) {
    Fail(file, model.links[tip_index].source_line,
         "chain '" + base_link + "' -> '" + tip_link + "'",
         "the chain has no revolute joint (all " + std::to_string(path.size()) +
             " joint(s) between base and tip are fixed)",
         "choose a tip link that at least one revolute joint below the base moves");
  }
  chain.X_LT = X_PL;

  // Links that move rigidly with each frame: everything reachable through fixed joints.
  std::vector<std::vector<int>> child_joints(model.links.size());
  for (int j = 0; j < static_cast<int>(model.joints.size()); ++j) {
    child_joints[model.joints[j].parent_link_index].push_back(j);
  }
  for (int f = 0; f < static_cast<int>(frame_links.size()); ++f) {
    const int frame = f - 1;  // -1: the base
    std::vector<std::pair<int, Eigen::Isometry3d>> queue = {
        {frame_links[f], Eigen::Isometry3d::Identity()}};
    std::set<int> visited = {frame_links[f]};
    std::vector<MassItem> items;
    for (std::size_t k = 0; k < queue.size(); ++k) {
      const int l = queue[k].first;
      const Eigen::Isometry3d X_FL = queue[k].second;
      const LinkModel& link = model.links[l];
      chain.attached_links.push_back({link.name, frame, X_FL});
      if (link.mass > 0.0) {
        items.push_back({link.mass, X_FL * link.p_LoLcm_L,
                         X_FL.linear() * link.I_Lcm_L * X_FL.linear().transpose()});
      }
      if (link.parent_joint_index >= 0) {
        const JointModel& up = model.joints[link.parent_joint_index];
        if (up.type == JointModel::kFixed && visited.insert(up.parent_link_index).second) {
          queue.emplace_back(up.parent_link_index, X_FL * up.X_PC.inverse());
        }
      }
      for (const int j : child_joints[l]) {
        const JointModel& down = model.joints[j];
        if (down.type == JointModel::kFixed && visited.insert(down.child_link_index).second) {
          queue.emplace_back(down.child_link_index, X_FL * down.X_PC);
        }
      }
    }
    if (frame >= 0) chain.joints[frame].body = Combine(items);
  }
  return chain;
}

ik::ChainDescription LoadChainFromUrdf(const std::string& urdf_path, const std::string& base_link,
                                       const std::string& tip_link) {
  return ExtractChain(ReadModel(urdf_path, /* with_geometry = */ false), base_link, tip_link);
}

RobotModel LoadRobotModel(const std::string& urdf_path) {
  return ReadModel(urdf_path, /* with_geometry = */ true);
}

RobotModel LoadRobotModelFromString(const std::string& urdf_text, const std::string& source_name) {
  return ParseModel(urdf_text, source_name, /* with_geometry = */ true);
}

}  // namespace reflex::world
