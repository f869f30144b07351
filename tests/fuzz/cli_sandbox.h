#pragma once

/// @file
/// A scratch folder for the command-line fuzz targets (reflex_cli, render_cli): the programs'
/// entry points run in-process with the folder as the working directory, beside a copy of the
/// Baxter assets, so that whatever the arguments say is written there and nowhere else.
///
/// An input is text: one argument per line (an empty line is an empty argument) up to a line
/// "%%" or the end; what follows the "%%" line is the scenario file `s.yaml` (reflex_cli only).
/// Inputs whose arguments could reach outside the folder (a '/', "..", a NUL byte) are skipped, as
/// are arguments longer than 4096 bytes.

#include <string>
#include <vector>

namespace reflex::fuzz {

struct CliInput {
  std::vector<std::string> args;
  std::string file;  ///< The text after the "%%" line.
};

/// Splits an input as above; false when it must be skipped.
bool SplitCliInput(const std::string& input, CliInput* out);

/// The process's scratch folder (made once under TMPDIR), emptied, with assets/baxter copied to
/// baxter/ inside it.
std::string FreshSandbox();

/// Every entry below `dir`, relative, sorted (folders end with '/').
std::vector<std::string> ListTree(const std::string& dir);

/// Runs `body` with the working directory set to `dir` and stdout sent to /dev/null; restores
/// both.
int InDirectory(const std::string& dir, int (*body)(void*), void* context);

/// The entries of `tree` that look half-written: Reflex's hidden partial folders and the
/// temporary files of its atomic writers ("*.partial-*", "*.tmp.*", "*.tmp-*").
std::vector<std::string> HalfWritten(const std::vector<std::string>& tree);

}  // namespace reflex::fuzz
