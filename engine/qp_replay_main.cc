// reflex_qp_replay: solves reflex-qp files (engine/qp_file.h) with reflex::ik::qp::QpSolver.
//
//   reflex_qp_replay [--kkt] [--cold] FILE   solves one file
//   reflex_qp_replay [--kkt] [--cold] DIR    solves every *.qp file of DIR in name order, as a
//                                            sequence warm-started from the previous solve
//
// Exit status: 0 if every problem is solved to optimality, 1 if some is not (infeasible,
// unbounded, ...),
// 2 for a usage error, a missing file or a malformed file.

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/qp_file.h"
#include "ik/errors.h"
#include "ik/qp/qp_solver.h"

namespace {

constexpr char kUsage[] =
    "usage: reflex_qp_replay [--kkt] [--cold] PATH\n"
    "\n"
    "Solves reflex-qp files with Reflex's QP solver and prints, for each, the status, the\n"
    "iterations, the objective and x (with --kkt also the KKT residuals). The status is one\n"
    "of optimal, infeasible, unbounded, max_iterations, not_convex, invalid_input.\n"
    "\n"
    "  PATH     a .qp file, or a folder: every *.qp file in it is solved in name order as a\n"
    "           sequence, each solve warm-started from the previous one's active set\n"
    "  --kkt    also print the relative KKT residuals (stationarity, primal, dual,\n"
    "           complementarity)\n"
    "  --cold   in a folder, solve every file from a cold start\n"
    "  --help   print this help\n"
    "\n"
    "Exit status: 0 if all problems are optimal, 1 if some is not, 2 on a usage error or an\n"
    "unreadable or malformed file.\n";

void PrintVector(const char* label, const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::printf("  %s =", label);
  for (Eigen::Index i = 0; i < v.size(); ++i) std::printf(" %.17g", v(i));
  std::printf("\n");
}

int Run(int argc, char** argv) {
  bool kkt = false;
  bool cold = false;
  std::string path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--kkt") {
      kkt = true;
    } else if (arg == "--cold") {
      cold = true;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "error: unknown option '%s' (expected --kkt, --cold or --help)\n",
                   arg.c_str());
      std::fputs(kUsage, stderr);
      return 2;
    } else if (!path.empty()) {
      std::fprintf(stderr, "error: more than one PATH ('%s' and '%s')\n", path.c_str(),
                   arg.c_str());
      return 2;
    } else {
      path = arg;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr, "error: missing PATH\n");
    std::fputs(kUsage, stderr);
    return 2;
  }

  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    std::fprintf(stderr, "%s: error: no such file or folder\n", path.c_str());
    return 2;
  }
  std::vector<std::string> files;
  const bool folder = fs::is_directory(path, ec);
  if (folder) {
    for (const fs::directory_entry& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file() && entry.path().extension() == ".qp") {
        files.push_back(entry.path().string());
      }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      std::fprintf(stderr, "%s: error: no *.qp file in this folder\n", path.c_str());
      return 2;
    }
  } else {
    files.push_back(path);
  }

  // Read everything first, so that a malformed file stops the run before any output.
  std::vector<reflex::ik::qp::QpProblem> problems;
  int max_vars = 1;
  int max_rows = 0;
  for (const std::string& file : files) {
    problems.push_back(reflex::engine::ReadQpFile(file));
    max_vars = std::max(max_vars, problems.back().num_vars());
    max_rows = std::max(max_rows, problems.back().num_rows());
  }

  reflex::ik::qp::QpSolver solver(max_vars, max_rows);
  bool all_optimal = true;
  bool have_previous = false;
  for (std::size_t f = 0; f < files.size(); ++f) {
    const reflex::ik::qp::QpProblem& p = problems[f];
    const bool warm = folder && !cold && have_previous;
    const reflex::ik::qp::QpResult r = solver.Solve(p, warm ? &solver.active_set() : nullptr);
    have_previous = true;
    all_optimal = all_optimal && r.ok();
    std::printf("%s: status %s, iterations %d%s, objective %.17g, active %d%s\n", files[f].c_str(),
                reflex::ik::qp::ToString(r.status), r.iterations, warm ? " (warm)" : "",
                r.objective, r.num_active, r.regularized ? ", regularized" : "");
    PrintVector("x", solver.x());
    if (kkt) {
      if (p.Validate(nullptr)) {
        const reflex::ik::qp::KktResiduals k =
            reflex::ik::qp::ComputeKktResiduals(p, solver.x(), solver.y_rows(), solver.y_bounds());
        std::printf("  kkt: stationarity %.3g, primal %.3g, dual %.3g, complementarity %.3g\n",
                    k.stationarity, k.primal_feasibility, k.dual_feasibility, k.complementarity);
      } else {
        std::printf("  kkt: not available (invalid problem)\n");
      }
    }
  }
  return all_optimal ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const reflex::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  }
}
