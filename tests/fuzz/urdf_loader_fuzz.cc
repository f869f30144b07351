// Fuzz target urdf_loader: the URDF loader with all its model checks (LoadRobotModelFromString,
// the in-memory form of LoadRobotModel), the chain extraction (ExtractChain, what
// LoadChainFromUrdf does after loading) and the chain's own checks (ik::KinematicChain).
//
// Two kinds of input:
//  - URDF text, loaded as it is;
//  - a graph recipe: an input that starts with 'G' is turned into a URDF whose links and joints
//    follow the bytes (see BuildGraphUrdf), so that byte mutations change the kinematic graph
//    itself: loops (a link with two parent joints), cycles, joints naming missing links or
//    joining a link to itself, disconnected parts, long chains and duplicate joint names. The
//    recipe also tells what the loader must answer: a valid tree must load, every other graph
//    must be refused with a clean error, and a chain must be refused exactly when it is longer
//    than ik::kMaxJoints or crosses a joint the chain does not support.

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "ik/errors.h"
#include "ik/kinematic_chain.h"
#include "tests/fuzz/fuzz_target.h"
#include "world/urdf_loader.h"

namespace {

using reflex::InputError;
using reflex::ModelError;
using reflex::fuzz::ExpectCleanError;
using reflex::fuzz::Violated;

// Chains tried per model: the root to each of its first links (plus Baxter's left arm).
constexpr int kMaxChains = 32;

// Graph recipes: up to kMaxLinks links and kMaxRecipeJoints joints (enough for chains longer
// than ik::kMaxJoints = 16).
constexpr int kMaxLinks = 40;
constexpr int kMaxRecipeJoints = 64;

// One joint of a recipe. parent or child == number of links stands for a link that no <link>
// defines.
struct RecipeJoint {
  int parent = 0;
  int child = 0;
  enum Kind { kRevolute, kFixed, kContinuous, kPrismatic } kind = kRevolute;
  bool duplicate_name = false;  // named like joint 0
};

struct Recipe {
  int links = 1;
  std::vector<RecipeJoint> joints;
};

// Recipe bytes after the 'G': [links] then one triple [parent, child, kind] per joint. The link
// count is 1 + byte % kMaxLinks; a parent or child byte is taken modulo (links + 1), the value
// `links` naming a missing link; kind % 8: 0–3 revolute, 4 fixed, 5 continuous, 6 prismatic,
// 7 revolute named like the first joint. A trailing partial triple is ignored.
Recipe ParseRecipe(const std::string& input) {
  Recipe recipe;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(input[i]); };
  if (input.size() < 2) return recipe;
  recipe.links = 1 + byte(1) % kMaxLinks;
  for (std::size_t i = 2; i + 2 < input.size() && recipe.joints.size() < kMaxRecipeJoints; i += 3) {
    RecipeJoint joint;
    joint.parent = byte(i) % (recipe.links + 1);
    joint.child = byte(i + 1) % (recipe.links + 1);
    const int kind = byte(i + 2) % 8;
    joint.kind = kind <= 3 || kind == 7 ? RecipeJoint::kRevolute
                 : kind == 4            ? RecipeJoint::kFixed
                 : kind == 5            ? RecipeJoint::kContinuous
                                        : RecipeJoint::kPrismatic;
    joint.duplicate_name = kind == 7 && !recipe.joints.empty();
    recipe.joints.push_back(joint);
  }
  return recipe;
}

std::string LinkName(const Recipe& recipe, int i) {
  return i == recipe.links ? std::string("missing") : "l" + std::to_string(i);
}

std::string BuildGraphUrdf(const Recipe& recipe) {
  std::string text = "<?xml version=\"1.0\"?>\n<robot name=\"graph\">\n";
  for (int i = 0; i < recipe.links; ++i) {
    text += "  <link name=\"" + LinkName(recipe, i) +
            "\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" "
            "iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n";
  }
  static const char* const kTypes[] = {"revolute", "fixed", "continuous", "prismatic"};
  for (std::size_t j = 0; j < recipe.joints.size(); ++j) {
    const RecipeJoint& joint = recipe.joints[j];
    const std::string name = joint.duplicate_name ? "j0" : "j" + std::to_string(j);
    text += "  <joint name=\"" + name + "\" type=\"" + kTypes[joint.kind] + "\">\n";
    text += "    <parent link=\"" + LinkName(recipe, joint.parent) + "\"/>\n";
    text += "    <child link=\"" + LinkName(recipe, joint.child) + "\"/>\n";
    text += "    <origin xyz=\"0 0.05 0.1\" rpy=\"0 0 0\"/>\n";
    text += std::string("    <axis xyz=\"") + (j % 2 == 0 ? "0 0 1" : "0 1 0") + "\"/>\n";
    text += "    <limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"10\"/>\n  </joint>\n";
  }
  return text + "</robot>\n";
}

// The recipe's verdict: the parent joint of each link if the graph is one valid tree (else an
// empty vector), and its root.
std::vector<int> TreeParents(const Recipe& recipe, int* root) {
  const int n = recipe.links;
  std::vector<int> parent_joint(n, -1);
  for (std::size_t j = 0; j < recipe.joints.size(); ++j) {
    const RecipeJoint& joint = recipe.joints[j];
    if (joint.duplicate_name) return {};
    if (joint.parent == n || joint.child == n || joint.parent == joint.child) return {};
    if (parent_joint[joint.child] >= 0) return {};  // a second parent
    parent_joint[joint.child] = static_cast<int>(j);
  }
  *root = -1;
  for (int l = 0; l < n; ++l) {
    if (parent_joint[l] >= 0) continue;
    if (*root >= 0) return {};  // a second root: disconnected
    *root = l;
  }
  if (*root < 0) return {};  // every link has a parent: a cycle
  for (int l = 0; l < n; ++l) {
    // A tree iff every walk up reaches the root within n steps (else it is caught in a cycle).
    int k = l;
    for (int steps = 0; k != *root && steps <= n; ++steps) {
      k = recipe.joints[parent_joint[k]].parent;
    }
    if (k != *root) return {};
  }
  return parent_joint;
}

void FuzzGraph(const std::string& input) {
  const std::string source = "graph.urdf";
  const Recipe recipe = ParseRecipe(input);
  const std::string text = BuildGraphUrdf(recipe);
  int root = -1;
  const std::vector<int> parent_joint = TreeParents(recipe, &root);
  const bool valid = !parent_joint.empty();
  reflex::world::RobotModel model;
  try {
    model = reflex::world::LoadRobotModelFromString(text, source);
  } catch (const ModelError& e) {
    ExpectCleanError(e, source);
    if (valid) Violated(std::string("a valid tree was refused: ") + e.what());
    return;
  }
  if (!valid) Violated("a graph that is not one tree was loaded:\n" + text);
  if (static_cast<int>(model.links.size()) != recipe.links) {
    Violated("the model lost links: " + std::to_string(model.links.size()) + " of " +
             std::to_string(recipe.links));
  }
  // Chains from the root to every link: refused exactly when the path crosses a continuous or
  // prismatic joint, has no revolute joint, or has more revolute joints than kMaxJoints.
  for (int tip = 0; tip < recipe.links; ++tip) {
    int revolute = 0;
    bool unsupported = false;
    for (int l = tip; l != root; l = recipe.joints[parent_joint[l]].parent) {
      const RecipeJoint::Kind kind = recipe.joints[parent_joint[l]].kind;
      revolute += kind == RecipeJoint::kRevolute ? 1 : 0;
      unsupported |= kind == RecipeJoint::kContinuous || kind == RecipeJoint::kPrismatic;
    }
    const bool too_long = revolute > reflex::ik::kMaxJoints;
    const bool expect_ok = !unsupported && revolute > 0 && !too_long;
    try {
      const reflex::ik::ChainDescription chain =
          reflex::world::ExtractChain(model, LinkName(recipe, root), LinkName(recipe, tip));
      if (!expect_ok) Violated("an unsupported chain was extracted to " + LinkName(recipe, tip));
      if (static_cast<int>(chain.joints.size()) != revolute) Violated("a chain lost joints");
      const reflex::ik::KinematicChain checked(chain);
    } catch (const ModelError& e) {
      ExpectCleanError(e, source);
      if (expect_ok) Violated(std::string("a supported chain was refused: ") + e.what());
      const std::string message = e.what();
      if (too_long && !unsupported && message.find("ik::kMaxJoints") == std::string::npos) {
        Violated("a chain longer than kMaxJoints is refused without naming the limit: " + message);
      }
    }
  }
}

void FuzzText(const std::string& input) {
  const std::string source = "fuzz.urdf";
  reflex::world::RobotModel model;
  try {
    model = reflex::world::LoadRobotModelFromString(input, source);
  } catch (const ModelError& e) {
    ExpectCleanError(e, source);
    return;
  } catch (const InputError& e) {
    ExpectCleanError(e, source);
    return;
  }
  if (model.links.empty()) Violated("a loaded model has no link");
  std::vector<std::pair<std::string, std::string>> chains = {{"base", "left_hand"}};
  const int links = std::min(static_cast<int>(model.links.size()), kMaxChains);
  for (int i = 0; i < links; ++i) chains.emplace_back(model.links[0].name, model.links[i].name);
  chains.emplace_back(model.links.back().name, model.links[0].name);  // tip above the base
  for (const auto& [base, tip] : chains) {
    reflex::ik::ChainDescription description;
    try {
      description = reflex::world::ExtractChain(model, base, tip);
    } catch (const ModelError& e) {
      ExpectCleanError(e, source);
      continue;
    } catch (const InputError& e) {
      ExpectCleanError(e, source);
      continue;
    }
    try {
      const reflex::ik::KinematicChain chain(std::move(description));
    } catch (const ModelError& e) {
      ExpectCleanError(e, source, /* error_form = */ false);  // ik's messages: "<source>: ..."
    }
  }
}

}  // namespace

REFLEX_FUZZ_TARGET(urdf_loader) {
  if (!input.empty() && input[0] == 'G') {
    FuzzGraph(input);
  } else {
    FuzzText(input);
  }
}
