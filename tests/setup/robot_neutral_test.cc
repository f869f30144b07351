// No Baxter assumption in the code (issue #14): no line of code (comments excepted) under ik/
// world/ engine/ render/ scenarios/ names Baxter (any case, also inside a word such as an
// identifier) or one of Baxter's arm joints or links (every `left_*`/`right_*` name of
// assets/baxter/baxter.urdf, as a whole word, in code or in a string). Robots are data: their
// URDFs, poses (assets/<robot>/poses.yaml) and scenario files. Comments may name Baxter as an
// example. A failure lists FILE:LINE and the line.
//
// The scanner blanks // and /* */ comments and keeps string literals (raw strings over several
// lines too: usage texts are what a user reads); its own test runs it on a small text with every
// case.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace {

namespace fs = std::filesystem;

struct ScanState {
  bool in_block = false;  ///< Inside /* ... */.
  bool in_raw = false;    ///< Inside R"delim( ... )delim".
  std::string raw_end;    ///< ")delim\"" of the open raw string.
};

// The line with its comments replaced by spaces; strings and code kept.
std::string CodeOf(const std::string& line, ScanState* s) {
  std::string out = line;
  std::size_t i = 0;
  auto blank = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to && k < out.size(); ++k) out[k] = ' ';
  };
  while (i < line.size()) {
    if (s->in_block) {
      const std::size_t end = line.find("*/", i);
      blank(i, end == std::string::npos ? line.size() : end + 2);
      if (end == std::string::npos) return out;
      s->in_block = false;
      i = end + 2;
    } else if (s->in_raw) {
      const std::size_t end = line.find(s->raw_end, i);
      if (end == std::string::npos) return out;
      s->in_raw = false;
      i = end + s->raw_end.size();
    } else if (line.compare(i, 2, "//") == 0) {
      blank(i, line.size());
      return out;
    } else if (line.compare(i, 2, "/*") == 0) {
      s->in_block = true;
    } else if (line[i] == 'R' && i + 1 < line.size() && line[i + 1] == '"' &&
               (i == 0 ||
                !(std::isalnum(static_cast<unsigned char>(line[i - 1])) || line[i - 1] == '_'))) {
      const std::size_t open = line.find('(', i + 2);
      if (open == std::string::npos) return out;
      s->raw_end = ")" + line.substr(i + 2, open - i - 2) + "\"";
      s->in_raw = true;
      i = open + 1;
    } else if (line[i] == '"' || line[i] == '\'') {
      const char quote = line[i];
      ++i;
      while (i < line.size() && line[i] != quote) i += line[i] == '\\' ? 2 : 1;
      ++i;
    } else {
      ++i;
    }
  }
  return out;
}

bool IsWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// What a code line names: "Baxter" (any case, anywhere) or a name of `names` as a whole word.
std::string Named(const std::string& code, const std::set<std::string>& names) {
  std::string lower = code;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower.find("baxter") != std::string::npos) return "Baxter";
  for (std::size_t i = 0; i < code.size(); ++i) {
    if (!IsWordChar(code[i]) || (i > 0 && IsWordChar(code[i - 1]))) continue;
    std::size_t end = i;
    while (end < code.size() && IsWordChar(code[end])) ++end;
    const std::string word = code.substr(i, end - i);
    if (names.count(word)) return word;
    i = end;
  }
  return "";
}

// "FILE:LINE: names X: <line>" for every code line of `text` that names Baxter or a name.
std::vector<std::string> Scan(const std::string& file, const std::string& text,
                              const std::set<std::string>& names) {
  std::vector<std::string> hits;
  std::istringstream in(text);
  std::string line;
  ScanState state;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string what = Named(CodeOf(line, &state), names);
    if (!what.empty()) {
      hits.push_back(file + ":" + std::to_string(number) + ": names " + what + ": " + line);
    }
  }
  return hits;
}

// Every `left_*`/`right_*` joint and link name of Baxter's URDF.
std::set<std::string> BaxterArmNames() {
  const reflex::world::RobotModel model =
      reflex::world::LoadRobotModel(std::string(REFLEX_ASSET_DIR) + "/baxter/baxter.urdf");
  std::set<std::string> names;
  auto add = [&](const std::string& name) {
    if (name.rfind("left_", 0) == 0 || name.rfind("right_", 0) == 0) names.insert(name);
  };
  for (const auto& j : model.joints) add(j.name);
  for (const auto& l : model.links) add(l.name);
  return names;
}

TEST(RobotNeutralTest, TheScannerFindsCodeAndSkipsComments) {
  const std::set<std::string> names = {"left_e1", "left_hand"};
  const std::string text =
      "// Baxter in a comment is fine\n"                          // 1
      "int baxter_arms = 2;\n"                                    // 2: identifier
      "double q = 0;  // left_e1 in a trailing comment\n"         // 3
      "/* a block comment on Baxter\n"                            // 4
      "   still left_e1 */ const char* s = \"left_e1=0.75\";\n"   // 5: after the block
      "const char* u = R\"(usage:\n"                              // 6
      "  --tip left_hand for the arm\n"                           // 7: inside a raw string
      ")\";\n"                                                    // 8
      "int frozen_stop_left_ = 0; int left_e10 = 1;\n"            // 9: not whole words
      "const char* url = \"http://a/b\"; auto t = \"BAXTER\";\n"  // 10: '//' in a string
      "char c = '\"'; const char* v = \"left_hand\";\n";          // 11: a quote char before
  const std::vector<std::string> hits = Scan("x.cc", text, names);
  std::vector<std::string> at;
  for (const std::string& h : hits) at.push_back(h.substr(0, h.find(": names")));
  EXPECT_EQ(at, (std::vector<std::string>{"x.cc:2", "x.cc:5", "x.cc:7", "x.cc:10", "x.cc:11"}))
      << ::testing::PrintToString(hits);
  ASSERT_FALSE(hits.empty());
  EXPECT_EQ(hits[0], "x.cc:2: names Baxter: int baxter_arms = 2;");
  EXPECT_NE(hits[1].find("names left_e1"), std::string::npos) << hits[1];
}

TEST(RobotNeutralTest, NoCodeLineNamesBaxterOrItsArmJoints) {
  const std::set<std::string> names = BaxterArmNames();
  ASSERT_GT(names.size(), 20u);  // both arms' joints and links
  ASSERT_TRUE(names.count("left_e1"));
  const fs::path root = REFLEX_SOURCE_DIR;
  std::vector<std::string> hits;
  int files = 0;
  for (const char* top : {"ik", "world", "engine", "render", "scenarios"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".cc" && ext != ".h")) continue;
      ++files;
      std::ifstream in(entry.path());
      std::stringstream text;
      text << in.rdbuf();
      for (const std::string& h :
           Scan(fs::relative(entry.path(), root).string(), text.str(), names)) {
        hits.push_back(h);
      }
    }
  }
  EXPECT_GT(files, 50);
  std::sort(hits.begin(), hits.end());
  std::string all;
  for (const std::string& h : hits) all += "\n  " + h;
  EXPECT_TRUE(hits.empty()) << "code that assumes Baxter (move robot data to assets/<robot>/ or "
                               "scenario files; comments may name it as an example):"
                            << all;
}

}  // namespace
