#include "tests/fuzz/cli_sandbox.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "world/atomic_file.h"

namespace reflex::fuzz {
namespace {
namespace fs = std::filesystem;
}  // namespace

bool SplitCliInput(const std::string& input, CliInput* out) {
  out->args.clear();
  out->file.clear();
  std::size_t start = 0;
  while (start < input.size()) {
    const std::size_t end = std::min(input.find('\n', start), input.size());
    const std::string line = input.substr(start, end - start);
    if (line == "%%") {
      if (end < input.size()) out->file = input.substr(end + 1);
      break;
    }
    if (line.size() > 4096 || line.find('/') != std::string::npos ||
        line.find("..") != std::string::npos || line.find('\0') != std::string::npos) {
      return false;
    }
    out->args.push_back(line);
    if (out->args.size() > 64) return false;
    start = end + 1;
  }
  return true;
}

std::string FreshSandbox() {
  static const std::string root = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/reflex_cli_fuzz_XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return pattern;
  }();
  for (const auto& entry : fs::directory_iterator(root)) fs::remove_all(entry.path());
  // libFuzzer's timeout timer (SIGALRM, a handler without SA_RESTART) interrupts sendfile:
  // fs::copy alone failed on EINTR once in CI (reflex_cli, stop 20).
  world::CopyTree(fs::path(REFLEX_ASSET_DIR) / "baxter", fs::path(root) / "baxter");
  return root;
}

std::vector<std::string> ListTree(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::string name = fs::relative(it->path(), dir).string();
    std::error_code ignored;
    if (it->is_directory(ignored)) name += '/';
    out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

int InDirectory(const std::string& dir, int (*body)(void*), void* context) {
  const fs::path back = fs::current_path();
  std::fflush(stdout);
  const int saved = ::dup(1);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) {
    ::dup2(null, 1);
    ::close(null);
  }
  fs::current_path(dir);
  const int status = body(context);
  std::fflush(stdout);
  fs::current_path(back);
  if (saved >= 0) {
    ::dup2(saved, 1);
    ::close(saved);
  }
  return status;
}

std::vector<std::string> HalfWritten(const std::vector<std::string>& tree) {
  std::vector<std::string> out;
  for (const std::string& entry : tree) {
    const std::string name =
        fs::path(entry.back() == '/' ? entry.substr(0, entry.size() - 1) : entry)
            .filename()
            .string();
    // A marker followed by a number (the writer's pid).
    for (const char* marker : {".partial-", ".tmp.", ".tmp-"}) {
      const std::size_t at = name.find(marker);
      const std::size_t digit = at + std::char_traits<char>::length(marker);
      if (at != std::string::npos && digit < name.size() && name[digit] >= '0' &&
          name[digit] <= '9') {
        out.push_back(entry);
        break;
      }
    }
  }
  return out;
}

}  // namespace reflex::fuzz
