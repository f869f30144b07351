#include "scenarios/command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "ik/errors.h"
#include "scenarios/cli_util.h"
#include "scenarios/runner.h"
#include "scenarios/scenario_loader.h"
#include "scenarios/suite_report.h"

namespace reflex::suite {
namespace {

namespace fs = std::filesystem;

void Usage(const std::string& program, bool family) {
  std::printf(
      "usage: %s%s [--out DIR] [--jobs N] [--no-images] [--no-plots] [--quiet]\n"
      "       %s list [DIR]\n\n"
      "Runs closed-loop scenarios of the Baxter arm (scenario files: YAML, see\n"
      "scenarios/README.md). Every file is validated before anything runs; a sweep expands\n"
      "into one run per value, and the runs share the machine's cores.\n\n"
      "Writes, under DIR (default out/): <scenario>/<run>/timeseries.csv, summary.json,\n"
      "timing.csv, timing.json, plots (PNG, SVG) and key frames (PNG); per scenario the sweep\n"
      "plots; and summary.md (all runs and the paper's claims), figure_7.png, figure_13.png\n"
      "and report.html.\n\n"
      "  --out DIR     output folder (created; each run's folder is replaced atomically)\n"
      "  --jobs N      worker threads (default: one per core)\n"
      "  --no-images   skip the rendered frames and figures (faster)\n"
      "  --no-plots    skip the plots\n"
      "  --quiet       no progress lines\n"
      "  list [DIR]    list the scenario files of DIR (default: the scenarios folder)\n\n"
      "Exit status: 0 all runs completed, 1 a run failed, 2 bad input (nothing written),\n"
      "3 another error.\n",
      program.c_str(), family ? " [run] [FILE...]" : " run FILE...", program.c_str());
}

int List(const std::string& dir) {
  for (const std::string& file : ScenarioFiles(dir)) {
    const std::vector<engine::Scenario> runs = scenario::LoadScenarioFile(file);
    std::printf("%-28s %3zu run%s  %s\n", runs.front().name.c_str(), runs.size(),
                runs.size() == 1 ? " " : "s", runs.front().title.c_str());
  }
  return 0;
}

}  // namespace

std::vector<std::string> ScenarioFiles(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir + ": error: not a folder of scenario files");
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

int Main(int argc, char** argv, const std::string& program,
         const std::vector<std::string>& default_files) {
  return cli::RunMain([&]() -> int {
    std::vector<std::string> args(argv + 1, argv + argc);
    const bool family = !default_files.empty();
    if (args.empty() && !family) {
      Usage(program, family);
      return 2;
    }
    for (const std::string& a : args) {
      if (a == "--help" || a == "-h") {
        Usage(program, family);
        return 0;
      }
    }
    std::size_t i = 0;
    std::string command = "run";
    if (!args.empty() && (args[0] == "run" || args[0] == "list")) command = args[i++];
    if (!family && args[0] != "run" && args[0] != "list") {
      throw InputError(args[0] + ": unknown command; use `run` or `list` (see --help)");
    }
    if (command == "list") {
      if (i + 1 < args.size()) throw InputError("list takes at most one folder");
      return List(i < args.size()
                      ? args[i]
                      : fs::path(default_files.empty() ? std::string(REFLEX_SCENARIO_DIR)
                                                       : default_files.front())
                            .parent_path()
                            .string());
    }
    RunOptions options;
    std::vector<std::string> files;
    for (; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw InputError(a + ": missing value (see --help)");
        return args[++i];
      };
      if (a == "--out") {
        options.out = value();
      } else if (a == "--jobs") {
        const std::string v = value();
        char* end = nullptr;
        const long jobs = std::strtol(v.c_str(), &end, 10);
        if (end == v.c_str() || *end != '\0' || jobs < 1 || jobs > 256) {
          throw InputError("--jobs " + v + ": expected a whole number in [1, 256]");
        }
        options.jobs = static_cast<int>(jobs);
      } else if (a == "--no-images") {
        options.images = false;
      } else if (a == "--no-plots") {
        options.plots = false;
      } else if (a == "--quiet") {
        options.quiet = true;
      } else if (a.rfind("--", 0) == 0) {
        throw InputError(a + ": unknown flag (see --help)");
      } else {
        files.push_back(a);
      }
    }
    if (files.empty()) files = default_files;
    if (files.empty()) throw InputError("run: give at least one scenario file (see --help)");

    // Validate everything before anything runs or is written.
    std::vector<engine::Scenario> runs;
    for (const std::string& file : files) {
      std::vector<engine::Scenario> expanded = scenario::LoadScenarioFile(file);
      for (engine::Scenario& s : expanded) {
        for (const engine::Scenario& other : runs) {
          if (other.name == s.name && other.run == s.run) {
            throw InputError(file + ": error: scenario name '" + s.name + "' is also used by " +
                             other.source + "; give one of them another `name`");
          }
        }
        runs.push_back(std::move(s));
      }
    }
    cli::PrepareOutputDir(options.out);
    if (!options.quiet) {
      std::printf("reflex: %zu run%s from %zu file%s into %s\n", runs.size(),
                  runs.size() == 1 ? "" : "s", files.size(), files.size() == 1 ? "" : "s",
                  options.out.string().c_str());
    }
    const auto start = std::chrono::steady_clock::now();
    const std::vector<RunOutcome> outcomes = RunAll(runs, options);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WriteSuiteReport(outcomes, options.out, elapsed, options.images, options.plots);
    int failed = 0;
    for (const RunOutcome& o : outcomes) failed += !o.ok;
    if (!options.quiet) {
      std::printf("reflex: %zu runs, %d failed, %.1f s; wrote %s and %s\n", outcomes.size(), failed,
                  elapsed, (options.out / "summary.md").string().c_str(),
                  (options.out / "report.html").string().c_str());
    }
    return failed > 0 ? 1 : 0;
  });
}

}  // namespace reflex::suite
