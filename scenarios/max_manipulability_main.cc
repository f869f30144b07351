// reflex_max_manipulability: estimates the maximum manipulability of a chain within its joint
// limits (multi-start ascent on the exact gradient) and stores it beside the URDF.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "ik/errors.h"
#include "ik/max_manipulability.h"
#include "scenarios/cli_util.h"
#include "world/manipulability_reference.h"
#include "world/urdf_loader.h"

namespace {

constexpr const char* kUsage = R"(usage: reflex_max_manipulability --urdf FILE --out FILE [options]

Estimates max m(q) = sqrt(det(J J^T)) of the chain base -> tip within the joint limits, for the
three row choices (all six rows, translation, rotation), by a seeded multi-start projected
gradient ascent, and writes the result as YAML (through a temporary file and a rename).

options:
  --urdf FILE        robot description (required)
  --out FILE         where to write the YAML (required)
  --base LINK        chain base link (default: the URDF's root link)
  --tip LINK         chain tip link (default: the only leaf link below the base, if there is
                     one; required otherwise, e.g. for a robot with two arms)
  --starts N         random starts (default: 256)
  --iterations N     ascent iterations per start (default: 400)
  --seed N           seed of the generator (default: 1)
  --help             this text
)";

int ParsePositive(const std::string& flag, const std::string& value) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || v <= 0 || v > 1000000) {
    throw reflex::InputError(flag + " " + value + ": expected a whole number from 1 to 1000000");
  }
  return static_cast<int>(v);
}

// The only leaf link of the subtree of `base`, for a default --tip.
std::string OnlyLeafBelow(const reflex::world::RobotModel& model, const std::string& base,
                          const std::string& urdf) {
  const int b = model.FindLink(base);
  if (b < 0) throw reflex::InputError("--base " + base + ": no such link in " + urdf);
  std::vector<bool> below(model.links.size(), false), has_child(model.links.size(), false);
  below[b] = true;
  for (std::size_t i = 0; i < model.links.size(); ++i) {  // parents come first
    const int parent = model.links[i].parent_link_index;
    if (parent >= 0) has_child[parent] = true;
    if (parent >= 0 && below[parent]) below[i] = true;
  }
  std::vector<std::string> leaves;
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    if (below[i] && !has_child[i]) leaves.push_back(model.links[i].name);
  }
  if (leaves.size() != 1) {
    std::string names;
    for (const std::string& l : leaves) names += (names.empty() ? "" : ", ") + l;
    throw reflex::InputError(urdf + " has " + std::to_string(leaves.size()) + " leaf links below " +
                             base + " (" + names + "); name the chain's tip with --tip LINK");
  }
  return leaves.front();
}

}  // namespace

int main(int argc, char** argv) {
  return reflex::scenarios::RunMain([&]() -> int {
    std::string urdf, out, base, tip;
    reflex::ik::MaxManipulabilityOptions options;
    options.starts = 256;
    std::map<std::string, std::string> flags;
    if (!reflex::scenarios::ParseFlags(
            argc, argv, kUsage, {"urdf", "out", "base", "tip", "starts", "iterations", "seed"},
            &flags)) {
      return 0;
    }
    urdf = flags["urdf"];
    out = flags["out"];
    if (flags.count("base")) base = flags["base"];
    if (flags.count("tip")) tip = flags["tip"];
    if (flags.count("starts")) options.starts = ParsePositive("--starts", flags["starts"]);
    if (flags.count("iterations")) {
      options.max_iterations = ParsePositive("--iterations", flags["iterations"]);
    }
    if (flags.count("seed")) {
      options.seed = static_cast<std::uint64_t>(ParsePositive("--seed", flags["seed"]));
    }
    if (urdf.empty() || out.empty()) throw reflex::InputError("--urdf and --out are required");
    const reflex::world::RobotModel model = reflex::world::LoadRobotModel(urdf);
    if (base.empty()) base = model.links.front().name;
    if (tip.empty()) tip = OnlyLeafBelow(model, base, urdf);
    const reflex::ik::KinematicChain chain(reflex::world::ExtractChain(model, base, tip));
    reflex::world::ManipulabilityReference ref;
    const std::filesystem::path out_dir = std::filesystem::absolute(out).parent_path();
    ref.urdf = std::filesystem::relative(std::filesystem::absolute(urdf), out_dir).string();
    ref.base_link = base;
    ref.tip_link = tip;
    ref.seed = options.seed;
    ref.starts = options.starts;
    ref.max_iterations = options.max_iterations;
    const std::pair<const char*, reflex::ik::ManipulabilityRows> rows[] = {
        {"all", reflex::ik::ManipulabilityRows::kAll},
        {"translation", reflex::ik::ManipulabilityRows::kTranslation},
        {"rotation", reflex::ik::ManipulabilityRows::kRotation}};
    for (const auto& [name, which] : rows) {
      reflex::ik::ManipulabilityEvaluator eval(chain, {which});
      const auto result = reflex::ik::EstimateMaxManipulability(&eval, options);
      reflex::world::ManipulabilityEstimate e;
      e.rows = name;
      e.m_max = result.m_max;
      e.q_best.assign(result.q_best.data(), result.q_best.data() + result.q_best.size());
      ref.estimates.push_back(e);
      std::printf("%-12s m_max = %.9g (best of %d starts: start %d, %d iterations in all)\n", name,
                  result.m_max, options.starts, result.best_start, result.total_iterations);
    }
    reflex::world::WriteManipulabilityReference(out, ref);
    std::printf("wrote %s\n", out.c_str());
    return 0;
  });
}
