// Fuzz target scenario_yaml: the scenario file loader with its validation and sweep expansion
// (LoadScenarioFromString, what LoadScenarioFile does after reading the file). Relative robot
// paths resolve against the repository's scenarios/ folder, so the seeds load the real Baxter.

#include <string>

#include "ik/errors.h"
#include "scenarios/scenario_loader.h"
#include "tests/fuzz/fuzz_target.h"

REFLEX_FUZZ_TARGET(scenario_yaml) {
  const std::string source = "fuzz.yaml";
  try {
    const auto runs =
        reflex::scenarios::LoadScenarioFromString(input, source, REFLEX_FUZZ_SCENARIO_DIR);
    if (runs.empty()) reflex::fuzz::Violated("a valid file expanded into no run");
    for (const auto& run : runs) {
      if (run.q0.size() == 0) reflex::fuzz::Violated("a run without an initial q");
    }
  } catch (const reflex::InputError& e) {
    reflex::fuzz::ExpectCleanError(e, source);
  } catch (const reflex::ModelError& e) {
    reflex::fuzz::ExpectCleanError(e, source);
  }
}
