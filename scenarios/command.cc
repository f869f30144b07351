#include "scenarios/command.h"

#include <signal.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "ik/errors.h"
#include "scenarios/claims.h"
#include "scenarios/cli_util.h"
#include "scenarios/paper_figures.h"
#include "scenarios/run_record.h"
#include "scenarios/runner.h"
#include "scenarios/scenario_loader.h"
#include "scenarios/suite_report.h"
#include "world/atomic_file.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

void Usage(const std::string& program, bool family) {
  std::printf(
      "usage: %s%s [--out DIR] [--jobs N] [--no-images] [--no-plots] [--quiet]\n"
      "           [--progress auto|bar|lines] [--shard K/N] [--dump-qp DIR]\n"
      "           [--dump-config DIR]\n"
      "       %s validate FILE...\n"
      "       %s report DIR... [--out OUT] [--no-images] [--no-plots] [--quiet]\n"
      "       %s list [DIR]\n\n"
      "Runs closed-loop scenarios of robot arms (scenario files: YAML, see\n"
      "scenarios/README.md). Every file is validated before anything runs; a sweep expands\n"
      "into one run per value, and the runs share the machine's cores.\n\n"
      "Writes, under DIR (default out/): <scenario>/<run>/timeseries.csv, obstacles.csv,\n"
      "joint_events.csv, summary.json, timing.csv, timing.json, plots (PNG, SVG), key\n"
      "frames (PNG) and, when an obstacle moves, video.mp4 (by ffmpeg: the Debian package\n"
      "ffmpeg; REFLEX_FFMPEG names another); per scenario the sweep plots; and summary.md\n"
      "(all runs and the paper's claims), paper/ (the paper's figures 3-13) and report.html.\n\n"
      "  --out DIR     output folder (created; each run's folder is replaced atomically)\n"
      "  --jobs N      worker threads (default: one per core)\n"
      "  --no-images   skip the rendered frames, videos and figures (faster)\n"
      "  --no-plots    skip the plots\n"
      "  --quiet       no progress lines (failed runs are still reported)\n"
      "  --progress P  auto (default): a progress bar under the run lines (runs done, failed,\n"
      "                elapsed, time left) when standard output is a terminal, plain lines\n"
      "                otherwise; bar or lines to choose\n"
      "  --dump-config DIR  run nothing: write every resolved run (all defaults filled in) as\n"
      "                DIR/<scenario>/<run>.yaml, a scenario file that loads back to that run\n"
      "  --shard K/N   run only the K-th of N parts of the expanded runs (1 <= K <= N): the\n"
      "                runs sorted by scenario file path, then in each file's expansion order,\n"
      "                the i-th (from 0) going to part i mod N + 1; the same files give the same\n"
      "                parts on any machine. Merge the parts' folders with `report`\n"
      "  --dump-qp DIR also write every tick's QP as DIR/<scenario>/<run>/tick_<k>.qp (the\n"
      "                reflex-qp format; replay with reflex_qp_replay)\n"
      "  report DIR... merge the run folders of output folders written anywhere (other\n"
      "                machines, shards) into OUT (default out/): copies the runs there and\n"
      "                writes the sweep plots, the paper's figures, summary.md and report.html\n"
      "                as `run` does for the same runs; the scenario files must be where the\n"
      "                runs were made and unchanged\n"
      "  validate      check the files as `run` would (schema, ranges, sweeps, names) and run\n"
      "                nothing: one line per file, its first error with FILE:LINE:COL\n"
      "  list [DIR]    list the scenario files of DIR (default: the scenarios folder)\n\n"
      "Each run ends completed, stopped safely (it ran to its duration but a safety stop\n"
      "held the arm at the end) or FAILED with its reason (it ended early, e.g. the plant\n"
      "failed, or a record holds a non-finite value); summary.md, report.html and each\n"
      "summary.json say which. SIGINT or SIGTERM stops at the next tick and leaves the\n"
      "previous output as it was.\n\n"
      "Exit status:\n"
      "  0    every run completed or stopped safely\n"
      "  1    a run failed (the others' results are written)\n"
      "  2    bad input: a flag, a scenario file (FILE:LINE:COL: error: ...); nothing written\n"
      "       (validate: a file is invalid)\n"
      "  3    an output could not be written (full disk, unwritable folder; the message names\n"
      "       the path); the previous summary.md and report.html are left in place\n"
      "  130  interrupted by SIGINT, 143 by SIGTERM (nothing new written)\n",
      program.c_str(), family ? " [run] [FILE...]" : " run FILE...", program.c_str(),
      program.c_str(), program.c_str());
}

int List(const std::string& dir) {
  const std::vector<std::string> files = ScenarioFiles(dir);
  if (files.empty()) {
    throw InputError(dir + ": error: no scenario files (*.yaml) in this folder; give the folder " +
                     "that holds them, e.g. `list scenarios`");
  }
  for (const std::string& file : files) {
    const std::vector<engine::Scenario> runs = scenarios::LoadScenarioFile(file);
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

namespace {

// The scenario's `name:` key in its file (a top-level key at column 1), as "FILE:LINE:COL", or
// "FILE:1:1" when the name comes from the file name.
std::string NamePlace(const engine::Scenario& s, bool* from_key) {
  *from_key = false;
  std::ifstream in(s.source, std::ios::binary);
  std::string line;
  for (int number = 1; std::getline(in, line) && number <= 100000; ++number) {
    std::size_t at = 0;
    if (number == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) at = 3;  // a UTF-8 BOM
    if (line.compare(at, 5, "name:") != 0) continue;
    std::size_t column = at + 5;
    while (column < line.size() && (line[column] == ' ' || line[column] == '\t')) ++column;
    *from_key = true;
    return s.source + ":" + std::to_string(number) + ":" + std::to_string(column - at + 1);
  }
  return s.source + ":1:1";
}

// Scenario and run names become folders beside and inside the suite's own files: refuse those that
// would collide with them (or leave the output folder).
void CheckOutputNames(const engine::Scenario& s) {
  std::string stem = s.name.substr(0, s.name.find('.'));
  std::transform(stem.begin(), stem.end(), stem.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* reserved : {"summary", "report", "kinematics", "paper"}) {
    if (stem != reserved) continue;
    bool from_key = false;
    const std::string place = NamePlace(s, &from_key);
    throw InputError(place + ": error: the scenario name '" + s.name +
                     "' collides with the suite's own outputs (summary.md, report.html, "
                     "kinematics/, paper/); " +
                     (from_key ? "give `name:` another value, e.g. '" + s.name + "_scenario'"
                               : "rename the file or give it a `name:` key, e.g. 'name: " + s.name +
                                     "_scenario'"));
  }
  const std::string& run = s.run;
  const bool hidden = run.empty() || run[0] == '.' || run.find('/') != std::string::npos;
  if (hidden || run.rfind("sweep_", 0) == 0) {
    throw InputError(s.source + ": error: the sweep gives a run the name '" + run +
                     "', which collides with the folder's own files (sweep_*.png, hidden "
                     "folders); change the swept values' text");
  }
}

// reflex validate FILE...: every file checked as `run` would (schema, ranges, sweeps, names),
// nothing run or written; each file's verdict on its own line, its first error with its place.
int Validate(std::vector<std::string> files, const std::vector<std::string>& default_files) {
  for (const std::string& f : files) {
    if (f.rfind("-", 0) == 0) throw InputError(f + ": unknown flag for validate (see --help)");
  }
  if (files.empty()) files = default_files;
  if (files.empty()) throw InputError("validate: give at least one scenario file (see --help)");
  int bad = 0;
  std::map<std::pair<std::string, std::string>, std::string> seen;  // (name, run) -> file
  std::map<int, std::string> figures_seen;                          // figure -> where
  for (const std::string& file : files) {
    try {
      std::vector<engine::Scenario> runs = scenarios::LoadScenarioFile(file);
      (void)ReadClaimSpecs({file});  // the report: section (scenarios/claims.h)
      for (const FigureSpec& f : ReadFigureSpecs({file})) {  // its figures (paper_figures.h)
        const auto [it, fresh] = figures_seen.emplace(f.number, f.source);
        if (!fresh) {
          throw InputError(f.source + ": error: figure " + std::to_string(f.number) +
                           " is also defined at " + it->second +
                           "; give each figure one number, in one file");
        }
      }
      for (const engine::Scenario& s : runs) {
        CheckOutputNames(s);
        const auto [it, fresh] = seen.emplace(std::make_pair(s.name, s.run), file);
        if (!fresh && it->second != file) {
          throw InputError(file + ": error: scenario name '" + s.name + "' is also used by " +
                           it->second + "; give one of them another `name`");
        }
      }
      std::printf("%s: ok, %zu run%s (%s)\n", file.c_str(), runs.size(),
                  runs.size() == 1 ? "" : "s", runs.empty() ? "" : runs.front().name.c_str());
    } catch (const std::exception& e) {
      ++bad;
      std::fflush(stdout);
      scenarios::PrintError(e.what());
    }
  }
  std::fflush(stdout);
  if (bad > 0) {
    std::fprintf(stderr, "reflex: %d of %zu file%s invalid\n", bad, files.size(),
                 files.size() == 1 ? "" : "s");
  }
  return bad > 0 ? 2 : 0;
}

// The K-th of N parts of the expanded runs (see --help), in their order; `expansion` gets the
// names of every run (their folders are kept by step 3 of runner.h).
std::vector<engine::Scenario> Shard(std::vector<engine::Scenario> runs, int k, int n,
                                    std::vector<std::pair<std::string, std::string>>* expansion) {
  std::vector<std::pair<std::pair<std::string, std::size_t>, std::size_t>> order;
  std::map<std::string, std::size_t> in_file;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::error_code ec;
    const std::string file = fs::absolute(runs[i].source, ec).lexically_normal().string();
    order.push_back({{file, in_file[file]++}, i});
    expansion->emplace_back(runs[i].name, runs[i].run);
  }
  std::sort(order.begin(), order.end());
  std::vector<bool> mine(runs.size(), false);
  for (std::size_t j = 0; j < order.size(); ++j) {
    if (static_cast<int>(j % static_cast<std::size_t>(n)) == k - 1) mine[order[j].second] = true;
  }
  std::vector<engine::Scenario> part;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (mine[i]) part.push_back(std::move(runs[i]));
  }
  return part;
}

// reflex run --dump-config DIR FILE...: every resolved run written as DIR/<scenario>/<run>.yaml
// (scenarios::DumpScenario: each loads back to the same run); nothing runs. Every text is made
// before the first file is written, and each file is written atomically.
int DumpConfigs(const std::vector<engine::Scenario>& runs, const fs::path& dir, bool quiet) {
  std::vector<std::pair<fs::path, std::string>> files;
  for (const engine::Scenario& s : runs) {
    const fs::path path = dir / s.name / (s.run + ".yaml");
    files.emplace_back(path, scenarios::DumpScenario(s, path.parent_path().string()));
  }
  try {
    for (const auto& [path, text] : files) {
      std::error_code ec;
      fs::create_directories(path.parent_path(), ec);
      if (ec) {
        throw InputError(path.parent_path().string() + ": error: cannot create the folder (" +
                         ec.message() + "); choose another folder with --dump-config");
      }
      world::WriteFileAtomically(path, text);
    }
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  if (!quiet) {
    std::printf("reflex: wrote %zu resolved run%s under %s (nothing was run)\n", files.size(),
                files.size() == 1 ? "" : "s", dir.string().c_str());
  }
  return 0;
}

int Execute(const std::vector<std::string>& args, const std::string& program,
            const std::vector<std::string>& default_files) {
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
  if (!args.empty() &&
      (args[0] == "run" || args[0] == "list" || args[0] == "validate" || args[0] == "report")) {
    command = args[i++];
  }
  if (!family && args[0] != "run" && args[0] != "list" && args[0] != "validate" &&
      args[0] != "report") {
    throw InputError(args[0] +
                     ": unknown command; use `run`, `validate`, `report` or `list` (see --help)");
  }
  if (command == "report") {
    fs::path out = "out";
    bool images = true, plots = true, quiet = false;
    std::vector<fs::path> dirs;
    for (; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--out") {
        if (i + 1 >= args.size() || args[i + 1].empty()) {
          throw InputError("--out: expected a folder name; e.g. --out out");
        }
        out = args[++i];
      } else if (a == "--no-images") {
        images = false;
      } else if (a == "--no-plots") {
        plots = false;
      } else if (a == "--quiet") {
        quiet = true;
      } else if (a.rfind("-", 0) == 0) {
        throw InputError(a + ": unknown flag for report (see --help)");
      } else {
        dirs.emplace_back(a);
      }
    }
    return MergeReport(dirs, out, images, plots, quiet);
  }
  if (command == "validate") return Validate({args.begin() + 1, args.end()}, default_files);
  if (command == "list") {
    if (i + 1 < args.size()) throw InputError("list takes at most one folder (see --help)");
    // Default: the repository's scenarios folder, or the folder of the family's files.
    return List(i < args.size()         ? args[i]
                : default_files.empty() ? std::string(REFLEX_SCENARIO_DIR)
                                        : fs::path(default_files.front()).parent_path().string());
  }
  RunOptions options;
  std::vector<std::string> files;
  long shard = 0, shards = 0;
  fs::path dump_dir;  // --dump-config: write the resolved runs there instead of running them
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw InputError(a + ": missing value (see --help)");
      return args[++i];
    };
    if (a == "--out") {
      options.out = value();
      if (options.out.empty()) {
        throw InputError("--out: expected a folder name, found ''; e.g. --out out");
      }
    } else if (a == "--jobs") {
      const std::string v = value();
      char* end = nullptr;
      errno = 0;
      const long jobs = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || errno != 0 || jobs < 1 || jobs > 256) {
        throw InputError("--jobs " + v + ": expected a whole number in [1, 256]");
      }
      options.jobs = static_cast<int>(jobs);
    } else if (a == "--dump-config") {
      dump_dir = value();
      if (dump_dir.empty()) {
        throw InputError(
            "--dump-config: expected a folder name, found ''; e.g. --dump-config "
            "out/config");
      }
    } else if (a == "--no-images") {
      options.images = false;
    } else if (a == "--no-plots") {
      options.plots = false;
    } else if (a == "--quiet") {
      options.quiet = true;
    } else if (a == "--progress") {
      const std::string v = value();
      if (v == "auto") {
        options.progress = RunOptions::Progress::kAuto;
      } else if (v == "bar") {
        options.progress = RunOptions::Progress::kBar;
      } else if (v == "lines") {
        options.progress = RunOptions::Progress::kLines;
      } else {
        throw InputError("--progress " + v + ": expected auto, bar or lines");
      }
    } else if (a == "--shard") {
      const std::string v = value();
      char* end = nullptr;
      errno = 0;
      shard = std::strtol(v.c_str(), &end, 10);
      const bool slash = end != v.c_str() && *end == '/';
      const char* rest = slash ? end + 1 : end;
      shards = slash ? std::strtol(rest, &end, 10) : 0;
      if (!slash || end == rest || *end != '\0' || errno != 0 || shards < 1 || shards > 100000 ||
          shard < 1 || shard > shards) {
        throw InputError("--shard " + v +
                         ": expected K/N with whole numbers 1 <= K <= N <= 100000, e.g. 2/8");
      }
    } else if (a == "--dump-qp") {
      options.dump_qp = value();
      if (options.dump_qp.empty()) {
        throw InputError("--dump-qp: expected a folder name, found ''; e.g. --dump-qp out/qp");
      }
    } else if (a.rfind("-", 0) == 0) {
      throw InputError(a + ": unknown flag (see --help)");
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) files = default_files;
  if (files.empty()) throw InputError("run: give at least one scenario file (see --help)");

  // Validate everything before anything runs or is written (the report: sections too).
  std::vector<engine::Scenario> runs;
  for (const std::string& file : files) {
    std::vector<engine::Scenario> expanded = scenarios::LoadScenarioFile(file);
    for (engine::Scenario& s : expanded) {
      CheckOutputNames(s);
      for (const engine::Scenario& other : runs) {
        if (other.name == s.name && other.run == s.run) {
          throw InputError(file + ": error: scenario name '" + s.name + "' is also used by " +
                           other.source + "; give one of them another `name`");
        }
      }
      runs.push_back(std::move(s));
    }
  }
  (void)ReadClaimSpecs(files);   // after the loader's checks of the same files
  (void)ReadFigureSpecs(files);  // the figures' drawings, roles and numbers
  const std::size_t expanded = runs.size();
  if (shards > 0) {
    runs = Shard(std::move(runs), static_cast<int>(shard), static_cast<int>(shards),
                 &options.expansion);
    if (runs.empty()) {
      throw InputError(
          "--shard " + std::to_string(shard) + "/" + std::to_string(shards) +
          ": the files expand into " + std::to_string(expanded) +
          " runs only, so this part has none; choose N <= " + std::to_string(expanded));
    }
  }
  if (!dump_dir.empty()) return DumpConfigs(runs, dump_dir, options.quiet);
  std::error_code ec;
  if (!options.dump_qp.empty()) {
    try {
      scenarios::PrepareOutputDir(options.dump_qp);
    } catch (const std::exception& e) {
      throw OutputError(e.what());
    }
  }
  const bool out_existed = fs::exists(options.out, ec);
  try {
    scenarios::PrepareOutputDir(options.out);
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  if (!options.quiet) {
    const std::string part = shards > 0 ? " (part " + std::to_string(shard) + "/" +
                                              std::to_string(shards) + " of " +
                                              std::to_string(expanded) + ")"
                                        : "";
    std::printf("reflex: %zu run%s%s from %zu file%s into %s\n", runs.size(),
                runs.size() == 1 ? "" : "s", part.c_str(), files.size(),
                files.size() == 1 ? "" : "s", options.out.string().c_str());
    std::fflush(stdout);
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<RunOutcome> outcomes;
  try {
    outcomes = RunAll(runs, options);
  } catch (const std::exception&) {  // interrupted or an output error: nothing new is left
    if (!out_existed && fs::is_empty(options.out, ec)) fs::remove(options.out, ec);
    throw;
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  try {
    WriteSuiteReport(outcomes, options.out, elapsed, options.images, options.plots);
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  int failed = 0, stopped = 0;
  for (const RunOutcome& o : outcomes) {
    failed += o.outcome == Outcome::kFailed;
    stopped += o.outcome == Outcome::kStoppedSafely;
  }
  const std::string wrote = "wrote " + (options.out / "summary.md").string() + " and " +
                            (options.out / "report.html").string();
  if (failed > 0) {  // also with --quiet
    std::fprintf(stderr, "reflex: %d of %zu run%s FAILED (%d completed, %d stopped safely); %s\n",
                 failed, outcomes.size(), outcomes.size() == 1 ? "" : "s",
                 static_cast<int>(outcomes.size()) - failed - stopped, stopped, wrote.c_str());
  } else if (!options.quiet) {
    std::printf("reflex: %zu runs, %d completed, %d stopped safely, 0 failed, %.1f s; %s\n",
                outcomes.size(), static_cast<int>(outcomes.size()) - stopped, stopped, elapsed,
                wrote.c_str());
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace

int Main(const std::vector<std::string>& args, const std::string& program,
         const std::vector<std::string>& default_files) {
  return scenarios::RunMain([&]() -> int {
    try {
      return Execute(args, program, default_files);
    } catch (const Interrupted& e) {
      std::fflush(stdout);
      std::fprintf(stderr,
                   "reflex: %s: the runs stopped at the next tick, their partial folders are "
                   "removed, and the output folder is left as it was (nothing new written)\n",
                   e.what());
      return 128 + e.signal();
    } catch (const OutputError& e) {
      std::fflush(stdout);
      scenarios::PrintError(e.what());
      std::fprintf(stderr,
                   "reflex: an output could not be written; the previous summary.md and "
                   "report.html are left in place. Fix: free space or choose another folder "
                   "with --out\n");
      return 3;
    }
  });
}

namespace {
extern "C" void OnStopSignal(int signal) { RequestStop(signal); }
}  // namespace

int Main(int argc, char** argv, const std::string& program,
         const std::vector<std::string>& default_files) {
  // SIGINT and SIGTERM: stop at the next tick boundary (SA_RESTART: a file copy or write under
  // way is not failed by EINTR). SA_RESETHAND: a second signal ends the
  // process at once (the next start removes what it leaves).
  struct sigaction action = {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  struct sigaction old_int = {}, old_term = {};
  ::sigaction(SIGINT, &action, &old_int);
  ::sigaction(SIGTERM, &action, &old_term);
  const int status = Main(std::vector<std::string>(argv + 1, argv + argc), program, default_files);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  return status;
}

}  // namespace reflex::scenarios
