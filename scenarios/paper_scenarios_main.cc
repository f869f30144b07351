// reflex_paper_scenarios: the paper's two scenarios (first and second order, the sphere near the
// elbow, relaxation), from scenarios/paper_*.yaml. Same flags as `reflex run`.

#include "scenarios/command.h"

int main(int argc, char** argv) {
  std::vector<std::string> files;
  for (const std::string& f : reflex::scenarios::ScenarioFiles(REFLEX_SCENARIO_DIR)) {
    if (f.find("/paper_") != std::string::npos) files.push_back(f);
  }
  return reflex::scenarios::Main(argc, argv, "reflex_paper_scenarios", files);
}
