#pragma once

/// @file
/// The `reflex` command line, shared by the runner and the per-family scenario executables.

#include <string>
#include <vector>

namespace reflex::scenarios {

/// `reflex run FILE... [flags]` / `reflex list [DIR]`. With `default_files` non-empty (a
/// family executable), `run` may be omitted and no FILE given: those files are run. Installs
/// handlers for SIGINT and SIGTERM (stop at the next tick) for the call.
/// Exit codes: 0 every run completed or stopped safely, 1 a run failed, 2 bad input (nothing
/// written), 3 an output could not be written (the previous summary.md and report.html left in
/// place), 128 + the signal (130 SIGINT, 143 SIGTERM) when interrupted.
int Main(int argc, char** argv, const std::string& program,
         const std::vector<std::string>& default_files);

/// The same without touching the signal handlers: the arguments after the program name. Never
/// throws; every outcome is one of the exit codes above (the in-process entry of the fuzz target
/// reflex_cli).
int Main(const std::vector<std::string>& args, const std::string& program,
         const std::vector<std::string>& default_files);

/// The scenario files (*.yaml) of a folder, sorted by name.
std::vector<std::string> ScenarioFiles(const std::string& dir);

}  // namespace reflex::scenarios
