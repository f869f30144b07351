// Fuzz target urdf_loader: the URDF loader with all its model checks (LoadRobotModelFromString,
// the in-memory form of LoadRobotModel), the chain extraction (ExtractChain, what
// LoadChainFromUrdf does after loading) and the chain's own checks (ik::KinematicChain).

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "ik/errors.h"
#include "ik/kinematic_chain.h"
#include "tests/fuzz/fuzz_target.h"
#include "world/urdf_loader.h"

namespace {
// Chains tried per model: the root to each of its first links (plus Baxter's left arm).
constexpr int kMaxChains = 32;
}  // namespace

REFLEX_FUZZ_TARGET(urdf_loader) {
  using reflex::InputError;
  using reflex::ModelError;
  using reflex::fuzz::ExpectCleanError;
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
  if (model.links.empty()) reflex::fuzz::Violated("a loaded model has no link");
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
