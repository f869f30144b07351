// Fuzz target reflex_cli: the whole `reflex` command line in-process (scenarios::Main), with a
// scenario file s.yaml beside it, in a scratch folder (cli_sandbox.h gives the input format).
// Every input must end with a documented exit code (0, 1, 2, 3: no signal reaches an in-process
// call), without a crash, and with nothing half-written: no hidden partial folder and no
// temporary file is left; bad input (2), --help and `list` write nothing at all; a finished
// suite (0, 1) leaves summary.md and report.html, a summary.json with an outcome in every run
// folder, and exit 0 only when no run failed.
//
// Cost: a scenario that expands into more than 2 runs or 400 ticks in all, or that would be run
// without both --no-images and --no-plots, is replaced by an empty file (the command then refuses
// it, exit 2), so that one input stays well under the fuzzer's 10 s timeout in the sanitized fuzz
// build on a loaded machine: there a 2-run sweep with 70 x 48 key frames took 10 s (most of it
// setting up OSMesa), and one run's plots (PLplot, cairo) 11 s. Key frames are fuzzed through
// render_cli; frames and plots are tested in tests/scenarios and tests/render.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ik/errors.h"
#include "scenarios/command.h"
#include "scenarios/scenario_loader.h"
#include "tests/fuzz/cli_sandbox.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

namespace fuzz = reflex::fuzz;

struct Call {
  std::vector<std::string> args;
  int status = -1;
};

int CallMain(void* context) {
  auto* call = static_cast<Call*>(context);
  call->status = reflex::scenarios::Main(call->args, "reflex", {});
  return call->status;
}

// Whether running `text` as asked stays cheap (see the file comment); true when it is refused.
bool Cheap(const std::string& text, const std::string& dir, bool drawing) {
  try {
    const auto runs = reflex::scenarios::LoadScenarioFromString(text, "s.yaml", dir);
    if (drawing || runs.size() > 2) return false;
    double ticks = 0.0;
    for (const auto& s : runs) ticks += s.duration / s.controller.dt;
    return std::isfinite(ticks) && ticks <= 400.0;
  } catch (const std::exception&) {
    return true;  // refused before anything runs
  }
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

REFLEX_FUZZ_TARGET(reflex_cli) {
  fuzz::CliInput in;
  if (!fuzz::SplitCliInput(input, &in)) return;
  const std::string dir = fuzz::FreshSandbox();
  bool images = true, plots = true;
  for (const std::string& a : in.args) {
    images = images && a != "--no-images";
    plots = plots && a != "--no-plots";
  }
  std::string file = in.file;
  if (!Cheap(file, dir, images || plots)) file.clear();
  { std::ofstream(dir + "/s.yaml", std::ios::binary) << file; }
  const std::vector<std::string> before = fuzz::ListTree(dir);
  Call call;
  call.args = in.args;
  fuzz::InDirectory(dir, &CallMain, &call);
  const std::vector<std::string> after = fuzz::ListTree(dir);

  const int status = call.status;
  if (status < 0 || status > 3) {
    fuzz::Violated("reflex exited with the undocumented status " + std::to_string(status));
  }
  for (const std::string& entry : fuzz::HalfWritten(after)) {
    fuzz::Violated("reflex left a half-written entry: " + entry);
  }
  bool writes_nothing = status == 2 || (!in.args.empty() && in.args[0] == "list");
  for (const std::string& a : in.args)
    writes_nothing = writes_nothing || a == "--help" || a == "-h";
  if (in.args.empty()) writes_nothing = true;  // the usage, exit 2
  if (writes_nothing && after != before) {
    fuzz::Violated("reflex exited " + std::to_string(status) +
                   " (bad input, --help or list) but changed the folder");
  }
  if (!writes_nothing && (status == 0 || status == 1)) {
    std::string out = "out";
    for (std::size_t i = 0; i + 1 < in.args.size(); ++i) {
      if (in.args[i] == "--out") out = in.args[i + 1];
    }
    const std::string root = dir + "/" + out;
    for (const char* name : {"/summary.md", "/report.html"}) {
      if (!std::ifstream(root + name)) {
        fuzz::Violated("a finished suite (exit " + std::to_string(status) + ") without " + out +
                       name);
      }
    }
    bool any_failed = false;
    for (const std::string& entry : fuzz::ListTree(root)) {
      const std::size_t slash = entry.find('/');
      if (entry.size() < 14 || entry.compare(entry.size() - 13, 13, "/summary.json") != 0 ||
          slash == entry.size() - 13) {
        continue;  // only OUT/<scenario>/<run>/summary.json
      }
      const std::string json = ReadAll(root + "/" + entry);
      if (json.find("\"outcome\": ") == std::string::npos) {
        fuzz::Violated(entry + " has no outcome");
      }
      any_failed = any_failed || json.find("\"outcome\": \"failed\"") != std::string::npos;
    }
    if (status == 0 && any_failed) fuzz::Violated("exit 0 although a run failed");
  }
}
