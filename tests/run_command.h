#pragma once

/// @file
/// Running a program from a test: its exit status and everything it wrote.

#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace reflex::tests {

/// Runs `command` through the shell with its stderr joined to its stdout, stores all it wrote in
/// `output` (bytes as written) and returns its exit status: -1 if it could not be started or did
/// not exit normally (a signal).
inline int RunCommand(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output->append(buffer, got);
  const int status = ::pclose(pipe);
  return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace reflex::tests
