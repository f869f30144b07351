#pragma once

/// @file
/// The `reflex` command line, shared by the runner and the per-family scenario executables.

#include <string>
#include <vector>

namespace reflex::suite {

/// `reflex run FILE... [flags]` / `reflex list [DIR]`. With `default_files` non-empty (a
/// family executable), `run` may be omitted and no FILE given: those files are run.
/// Exit codes: 0 success, 1 some run failed, 2 bad input (nothing written), 3 other failure.
int Main(int argc, char** argv, const std::string& program,
         const std::vector<std::string>& default_files);

/// The scenario files (*.yaml) of a folder, sorted by name.
std::vector<std::string> ScenarioFiles(const std::string& dir);

}  // namespace reflex::suite
