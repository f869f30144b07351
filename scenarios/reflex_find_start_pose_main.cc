// reflex_find_start_pose: finds a start pose for the paper's scenario 1 at which its claim C1
// can be tested (the maximum of m over the self-motion manifold along the path strictly inside
// the joint limits, α raising the peak of m) and stores it as YAML. The
// search is described in scenarios/start_pose_search.h; it is seeded and deterministic.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ik/errors.h"
#include "scenarios/cli_util.h"
#include "scenarios/start_pose_search.h"

namespace {

constexpr const char* kUsage =
    R"(usage: reflex_find_start_pose --urdf FILE --reference FILE --box X0,Y0,Z0,X1,Y1,Z1 --out FILE
       [options]

Draws seeded start poses with the hand (the reference's tip) in the box, runs scenario 1's path
(the hand rises 0.2 m in 4 s, cubic, held 1 s; paper preset, strict, first order, kinematic
plant) at a large alpha and keeps the first pose at which no joint comes within the dampers'
influence distance of a limit, and no alpha of the sweep brings a joint within twice that,
while alpha raises the peak of m/m_max by at least 0.1 (scenarios/start_pose_search.h).
Writes the pose, its margin to every joint limit, the sweep and the settings as YAML (through a
temporary file and a rename). Exits with status 1, writing nothing, if no draw passes.

options:
  --urdf FILE        robot description (required)
  --reference FILE   stored maximum-manipulability estimate, for m_max (required)
  --box X0,Y0,Z0,X1,Y1,Z1
                     the hand box in the chain base frame [m], lower then upper corner
                     (required; a stored result's settings hold the box it was found with)
  --out FILE         where to write the YAML (required)
  --seed N           seed of the generator (default: 1)
  --candidates N     draws (default: 4000)
  --verbose 1        print every swept draw's peaks (alpha:peak/min joint margin/infeasible)
  --help             this text
)";

int ParsePositive(const std::string& flag, const std::string& value) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || v <= 0 || v > 100000000) {
    throw reflex::InputError(flag + " " + value + ": expected a whole number from 1 to 100000000");
  }
  return static_cast<int>(v);
}

// Six comma-separated finite numbers: the box's lower and upper corners.
void ParseBox(const std::string& value, Eigen::Vector3d* lower, Eigen::Vector3d* upper) {
  double v[6];
  std::size_t start = 0;
  for (int k = 0; k < 6; ++k) {
    const std::size_t comma = value.find(',', start);
    const std::string item =
        value.substr(start, comma == std::string::npos ? comma : comma - start);
    char* end = nullptr;
    v[k] = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v[k]) ||
        (k < 5 && comma == std::string::npos) || (k == 5 && comma != std::string::npos)) {
      throw reflex::InputError("--box " + value +
                               ": expected six comma-separated finite numbers X0,Y0,Z0,X1,Y1,Z1, "
                               "e.g. --box 0.55,0.15,-0.15,0.85,0.75,0.15");
    }
    start = comma + 1;
  }
  *lower = Eigen::Vector3d(v[0], v[1], v[2]);
  *upper = Eigen::Vector3d(v[3], v[4], v[5]);
  if (!(lower->array() < upper->array()).all()) {
    throw reflex::InputError("--box " + value +
                             ": the lower corner X0,Y0,Z0 must be below the upper X1,Y1,Z1 on "
                             "every axis");
  }
}

}  // namespace

int main(int argc, char** argv) {
  return reflex::scenarios::RunMain([&]() -> int {
    std::map<std::string, std::string> flags;
    if (!reflex::scenarios::ParseFlags(
            argc, argv, kUsage,
            {"urdf", "reference", "box", "out", "seed", "candidates", "verbose"}, &flags)) {
      return 0;
    }
    reflex::scenarios::StartPoseSearchOptions options;
    options.urdf = flags["urdf"];
    options.reference = flags["reference"];
    const std::string out = flags["out"];
    if (options.urdf.empty() || options.reference.empty() || out.empty() || !flags.count("box")) {
      throw reflex::InputError("--urdf, --reference, --box and --out are required (see --help)");
    }
    ParseBox(flags["box"], &options.box_lower, &options.box_upper);
    if (flags.count("seed")) {
      options.seed = static_cast<std::uint64_t>(ParsePositive("--seed", flags["seed"]));
    }
    options.verbose = flags.count("verbose") > 0;
    if (flags.count("candidates")) {
      options.max_candidates = ParsePositive("--candidates", flags["candidates"]);
    }
    const reflex::scenarios::StartPoseSearchResult r = reflex::scenarios::FindStartPose(options);
    std::printf(
        "%d draws, %d in the box, %d followed inside the limits, %d passed; %d of the %d swept "
        "have an interior optimum of the peak against alpha\n",
        r.draws, r.in_box, r.followed, r.passed, r.interior_optimum, r.followed);
    if (!r.found) {
      std::fprintf(stderr,
                   "error: no draw passed every test; nothing written. Fix: more --candidates or "
                   "another --seed\n");
      return 1;
    }
    for (const auto& a : r.sweep) {
      std::printf("alpha %8.0f: peak m/m_max %.4f, min joint margin %.3f rad, %d infeasible\n",
                  a.alpha, a.peak_m, a.min_margin, a.infeasible_ticks);
    }
    reflex::scenarios::WriteTextAtomically(out, reflex::scenarios::StartPoseYaml(options, r));
    std::printf("draw %d, best alpha %g; wrote %s\n", r.candidate, r.best_alpha, out.c_str());
    return 0;
  });
}
