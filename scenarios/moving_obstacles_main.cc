// reflex_moving_obstacles: the scenarios with moving obstacles on the rigid plant, from
// scenarios/moving_*.yaml. Same flags as `reflex run`.

#include "scenarios/command.h"

int main(int argc, char** argv) {
  std::vector<std::string> files;
  for (const std::string& f : reflex::scenarios::ScenarioFiles(REFLEX_SCENARIO_DIR)) {
    if (f.find("/moving_") != std::string::npos) files.push_back(f);
  }
  return reflex::scenarios::Main(argc, argv, "reflex_moving_obstacles", files);
}
