#pragma once

/// @file
/// Sweep expansion (scenario_loader.h, "Sweeps" and "Run names"): from the swept fields met while
/// reading a file's first run to the value index of every sweep in every run, and the runs' names.

#include <map>
#include <string>
#include <vector>

#include "scenarios/loader/reader.h"

namespace reflex::scenarios::loader {

/// One run of a sweep: its name and the value index of every swept path.
struct SweepRun {
  std::string name;
  std::map<std::string, int> selection;
};

/// Every run of `sweeps` (sorted into file order): all combinations, the first sweep varying
/// slowest (product), or the i-th value of each (zip: every sweep of the same length). Fails
/// through `reader` at a sweep's position on unequal zip lengths or more than kMaxSweepRuns runs.
std::vector<SweepRun> ExpandSweeps(const Reader& reader, std::vector<SweepPoint> sweeps, bool zip);

}  // namespace reflex::scenarios::loader
