// reflex_max_manipulability: estimates the maximum manipulability of a chain within its joint
// limits (multi-start ascent on the exact gradient) and stores it beside the URDF.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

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
  --base LINK        chain base link (default: base)
  --tip LINK         chain tip link (default: left_hand)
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

}  // namespace

int main(int argc, char** argv) {
  return reflex::cli::RunMain([&]() -> int {
    std::string urdf, out, base = "base", tip = "left_hand";
    reflex::ik::MaxManipulabilityOptions options;
    options.starts = 256;
    std::map<std::string, std::string> flags;
    if (!reflex::cli::ParseFlags(argc, argv, kUsage,
                                 {"urdf", "out", "base", "tip", "starts", "iterations", "seed"},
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
    const reflex::ik::KinematicChain chain(reflex::world::LoadChainFromUrdf(urdf, base, tip));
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
