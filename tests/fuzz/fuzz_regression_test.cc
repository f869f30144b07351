// Replays every seed (tests/fuzz/corpus/<target>/) and every input the fuzzers once crashed on
// (tests/fuzz/regressions/<target>/) through the fuzz targets' bodies: each must be accepted or
// rejected with a clean Reflex error (see fuzz_target.h).

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fuzz/fuzz_target.h"

namespace reflex::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = REFLEX_FUZZ_DIR;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The files of dir/<target>/, sorted.
std::vector<fs::path> Inputs(const fs::path& dir, const std::string& target) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir / target)) return files;
  for (const auto& entry : fs::directory_iterator(dir / target)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void ReplayAll(const std::string& folder) {
  ASSERT_FALSE(Registry().empty());
  for (const auto& [target, body] : Registry()) {
    for (const fs::path& file : Inputs(kFuzzDir / folder, target)) {
      SCOPED_TRACE(file.string());
      EXPECT_NO_THROW(body(ReadAll(file)));
    }
  }
}

TEST(FuzzRegressionTest, EveryFolderBelongsToATarget) {
  for (const char* folder : {"corpus", "regressions"}) {
    for (const auto& entry : fs::directory_iterator(kFuzzDir / folder)) {
      EXPECT_EQ(Registry().count(entry.path().filename().string()), 1u)
          << entry.path() << " names no fuzz target";
    }
  }
  for (const auto& [target, body] : Registry()) {
    EXPECT_FALSE(Inputs(kFuzzDir / "corpus", target).empty()) << target << " has no seed";
  }
}

TEST(FuzzRegressionTest, SeedCorpusIsHandledCleanly) { ReplayAll("corpus"); }

TEST(FuzzRegressionTest, CrashInputsAreHandledCleanly) { ReplayAll("regressions"); }

}  // namespace
}  // namespace reflex::fuzz
