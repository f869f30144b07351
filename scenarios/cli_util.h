#pragma once

// Small helpers shared by the command-line programs: atomic text output and the error policy
// (only main() catches; input errors exit 2, output and other runtime failures 3).

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ik/errors.h"
#include "world/atomic_file.h"

namespace reflex::scenarios {

/// Creates `dir` (and parents) and checks that a file can be written there.
/// @throws std::runtime_error (exit status 3) naming the folder if it cannot be.
inline void PrepareOutputDir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir, ec)) {
    throw std::runtime_error(dir.string() + ": error: cannot create the output folder (" +
                             (ec ? ec.message() : std::string("a file is in the way")) +
                             "); choose a writable folder with --out");
  }
  const std::filesystem::path probe = dir / ".reflex-write-probe";
  bool written = false;
  {
    std::ofstream f(probe);
    f << "probe\n";
    f.flush();
    written = static_cast<bool>(f);
  }
  std::filesystem::remove(probe, ec);
  if (!written) {
    throw std::runtime_error(dir.string() +
                             ": error: the output folder is not writable (or full); choose "
                             "another with --out");
  }
}

/// Writes `content` to `path` through a temporary file and a rename.
/// @throws std::runtime_error (exit status 3) naming the path if it cannot be written.
inline void WriteTextAtomically(const std::filesystem::path& path, const std::string& content) {
  try {
    world::WriteFileAtomically(path, content);
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
}

/// Parses `--flag value` pairs into `values` (keys without the dashes). Returns false after
/// printing `usage` for --help or -h.
/// @throws std::exception (reflex::InputError) for an unknown flag or a missing value.
inline bool ParseFlags(int argc, char** argv, const char* usage,
                       const std::vector<std::string>& known,
                       std::map<std::string, std::string>* values) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(usage, stdout);
      return false;
    }
    const std::string key = arg.rfind("--", 0) == 0 ? arg.substr(2) : std::string();
    bool is_known = false;
    for (const auto& k : known) is_known = is_known || k == key;
    if (!is_known) throw InputError(arg + ": unknown flag (see --help)");
    if (i + 1 >= argc) throw InputError(arg + ": missing value (see --help)");
    (*values)[key] = argv[++i];
  }
  return true;
}

/// Prints an error message to stderr, prefixed with "error: " unless it already carries the
/// `file:line: error:` form.
inline void PrintError(const char* what) {
  const std::string message = what;
  if (message.find(": error: ") != std::string::npos) {
    std::fprintf(stderr, "%s\n", what);
  } else {
    std::fprintf(stderr, "error: %s\n", what);
  }
}

/// Runs `body`, printing the error and returning 2 for input and model errors, 3 otherwise
/// (an output that cannot be written, or any other failure).
inline int RunMain(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    PrintError(e.what());
    return 2;
  } catch (const ModelError& e) {
    PrintError(e.what());
    return 2;
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 3;
  } catch (...) {
    PrintError("an unexpected error (not a std::exception)");
    return 3;
  }
}

}  // namespace reflex::scenarios
