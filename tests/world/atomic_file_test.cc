// world/atomic_file.h: whole-file writes and a tree copy that a signal storm does not fail.

#include "world/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/time.h>

namespace reflex::world {
namespace {

namespace fs = std::filesystem;

fs::path Scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("reflex_atomic_file_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(AtomicFileTest, WritesTheWholeContentAndLeavesNoTemporaryFile) {
  const fs::path dir = Scratch("write");
  WriteFileAtomically(dir / "a.txt", "first");
  WriteFileAtomically(dir / "a.txt", "second, longer");
  EXPECT_EQ(ReadAll(dir / "a.txt"), "second, longer");
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) entries += entry.exists();
  EXPECT_EQ(entries, 1);
  EXPECT_THROW(WriteFileAtomically(dir / "missing" / "a.txt", "x"), InputError);
  fs::remove_all(dir);
}

extern "C" void IgnoreAlarm(int) {}

// A timer firing every 20 us into a handler installed without SA_RESTART (as libFuzzer's timeout
// timer is) interrupts the sendfile that copies file contents: plain std::filesystem::copy then
// fails with EINTR (from half to nearly all of the time for a 16 MiB file, depending on the disk;
// the count is printed), so often that restarting the whole copy 20 times did not always succeed.
// CopyTree must copy the whole tree every time.
TEST(AtomicFileTest, CopyTreeSurvivesASignalStorm) {
  const fs::path dir = Scratch("copy");
  fs::create_directories(dir / "src" / "sub");
  const std::string block(1 << 20, 'r');
  {
    std::ofstream big(dir / "src" / "sub" / "big.bin", std::ios::binary);
    for (int i = 0; i < 16; ++i) big << block;
  }
  WriteFileAtomically(dir / "src" / "small.txt", "small");

  struct sigaction action = {}, old_action = {};
  action.sa_handler = IgnoreAlarm;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  ASSERT_EQ(::sigaction(SIGALRM, &action, &old_action), 0);
  itimerval storm = {{0, 20}, {0, 20}}, off = {{0, 0}, {0, 0}};
  ASSERT_EQ(::setitimer(ITIMER_REAL, &storm, nullptr), 0);
  int plain_failures = 0, copy_tree_failures = 0;
  for (int i = 0; i < 8; ++i) {
    std::error_code ec;
    fs::remove_all(dir / "plain");
    fs::copy(dir / "src", dir / "plain", fs::copy_options::recursive, ec);
    plain_failures += static_cast<bool>(ec);
    fs::remove_all(dir / "tree");
    try {
      CopyTree(dir / "src", dir / "tree");
    } catch (const fs::filesystem_error& e) {
      ++copy_tree_failures;
      ADD_FAILURE() << e.what();
    }
    if (copy_tree_failures == 0) {
      EXPECT_EQ(fs::file_size(dir / "tree" / "sub" / "big.bin"), 16u << 20);
      EXPECT_EQ(ReadAll(dir / "tree" / "small.txt"), "small");
    }
  }
  ::setitimer(ITIMER_REAL, &off, nullptr);
  ::sigaction(SIGALRM, &old_action, nullptr);
  std::printf("plain std::filesystem::copy failed %d of 8 times under the storm\n", plain_failures);
  EXPECT_EQ(copy_tree_failures, 0);
  EXPECT_THROW(CopyTree(dir / "no such folder", dir / "other"), fs::filesystem_error);
  EXPECT_FALSE(fs::exists(dir / "other"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace reflex::world
