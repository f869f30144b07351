// The claim of ik/constraints/registry.cc, checked on the sources: a constraint kind is its own
// .cc file and one line of the registry. Outside tests, scenario files and documents (.yaml, .md),
// no file of ik/ engine/ world/ scenarios/ render/ cmake/ benchmarks/ examples/ (nor the top
// CMakeLists.txt) names a kind's parameter keys or its class, besides the kind's own file and its
// X(<Name>) line in the registry.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ik/constraints/constraint_block.h"

namespace reflex::ik::constraints {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = REFLEX_SOURCE_ROOT;

// Every source file (not .yaml or .md) of the folders the claim is about, relative to the root,
// with its text.
std::map<std::string, std::string> Sources() {
  std::map<std::string, std::string> files;
  auto add = [&files](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    files[p.lexically_relative(kRoot).generic_string()] = text.str();
  };
  for (const char* folder :
       {"ik", "engine", "world", "scenarios", "render", "cmake", "benchmarks", "examples"}) {
    if (!fs::is_directory(kRoot / folder)) continue;
    for (const auto& e : fs::recursive_directory_iterator(kRoot / folder)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && ext != ".yaml" && ext != ".md") add(e.path());
    }
  }
  add(kRoot / "CMakeLists.txt");
  return files;
}

std::vector<std::string> FilesNaming(const std::map<std::string, std::string>& files,
                                     const std::string& word) {
  std::vector<std::string> found;
  for (const auto& [path, text] : files) {
    if (text.find(word) != std::string::npos) found.push_back(path);
  }
  return found;
}

// The lines of `text` that contain `word`.
std::vector<std::string> LinesNaming(const std::string& text, const std::string& word) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.find(word) != std::string::npos) lines.push_back(line);
  }
  return lines;
}

std::string Joined(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += i + "; ";
  return s;
}

TEST(ConstraintKindTest, TheSourcesAreFound) {
  const auto files = Sources();
  EXPECT_GT(files.size(), 50u);
  ASSERT_TRUE(files.count("ik/constraints/registry.cc"));
  ASSERT_TRUE(files.count("ik/ik_controller.h"));
  ASSERT_TRUE(files.count("scenarios/scenario_loader.cc"));
  ASSERT_TRUE(files.count("scenarios/loader/writer.cc"));
  ASSERT_TRUE(files.count("ik/CMakeLists.txt"));
  // The check can fail: a key the loader does name is found there.
  EXPECT_FALSE(FilesNaming(files, "\"max_collision_rows\"").empty());
}

// A kind's class appears in its own file and on one line of the registry, X(<Name>); its
// parameter keys in its own file only.
void ExpectOneFileAndOneLine(const std::string& own_file, const std::string& class_name,
                             const std::vector<std::string>& keys) {
  SCOPED_TRACE(own_file);
  const auto files = Sources();
  ASSERT_TRUE(files.count(own_file)) << own_file;
  for (const std::string& key : keys) {
    EXPECT_EQ(FilesNaming(files, key), std::vector<std::string>{own_file})
        << key << " is named in " << Joined(FilesNaming(files, key));
  }
  const std::vector<std::string> naming = FilesNaming(files, class_name);
  EXPECT_EQ(naming, (std::vector<std::string>{own_file, "ik/constraints/registry.cc"}))
      << class_name << " is named in " << Joined(naming);
  const std::vector<std::string> lines =
      LinesNaming(files.at("ik/constraints/registry.cc"), class_name);
  ASSERT_EQ(lines.size(), 1u) << Joined(lines);
  EXPECT_NE(lines.front().find("X(" + class_name + ")"), std::string::npos) << lines.front();
}

TEST(ConstraintKindTest, TheHandAngularSpeedCapIsOneFileAndOneRegistrationLine) {
  ExpectOneFileAndOneLine("ik/constraints/hand_angular_speed_cap.cc", "HandAngularSpeedCap",
                          {"hand_angular_speed_cap"});
}

TEST(ConstraintKindTest, TheHandSpeedCapIsOneFileAndOneRegistrationLine) {
  ExpectOneFileAndOneLine("ik/constraints/hand_speed_cap.cc", "HandSpeedCap", {"hand_speed_cap"});
}

TEST(ConstraintKindTest, EveryRegisteredParameterIsNamedByOneFileOfIkConstraints) {
  // Whatever kinds are registered: each parameter key is written in one file, its kind's.
  const auto files = Sources();
  ASSERT_GE(RegisteredParameters().size(), 4u);
  for (const ParameterSchema* p : RegisteredParameters()) {
    const std::vector<std::string> naming = FilesNaming(files, std::string("\"") + p->key + "\"");
    ASSERT_EQ(naming.size(), 1u) << p->key << " is named in " << Joined(naming);
    EXPECT_EQ(naming.front().rfind("ik/constraints/", 0), 0u) << naming.front();
  }
  // And the kinds are as many as the registry's lines X(…).
  const std::vector<std::string> lines =
      LinesNaming(files.at("ik/constraints/registry.cc"), "  X(");
  EXPECT_EQ(lines.size(), ConstraintKinds().size()) << Joined(lines);
}

}  // namespace
}  // namespace reflex::ik::constraints
