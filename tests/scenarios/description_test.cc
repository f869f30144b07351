// Scenario descriptions cannot go stale (issue 12, item 6): the placeholder grammar and its
// expansion (scenarios/description.h), the loader's refusal of a bad placeholder with the file
// and line, and a check of every scenario file in scenarios/: each number its description still
// writes as text must be one of the file's own inputs (or the resolved scenario's: d_s, d_i,
// Q_high, the fault handling constants, the number of runs), up to a unit change (m ↔ cm, mm,
// rad ↔ °), or the paper's figures and figure numbers. A measured result can only be written as
// a placeholder, which the report fills from the runs.

#include "scenarios/description.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenarios/scenario_loader.h"

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

TEST(DescriptionTest, ParsesPlaceholders) {
  std::vector<Placeholder> p;
  std::size_t offset = 0;
  EXPECT_EQ(ParseDescription("m falls to {{min_m@alpha_0}} in {{task_time}} s", &p, &offset), "");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].key, "min_m");
  EXPECT_EQ(p[0].run, "alpha_0");
  EXPECT_EQ(p[1].key, "task_time");
  EXPECT_EQ(p[1].run, "");
  EXPECT_EQ(ParseDescription("{{max_m@other/run_a}}", &p, &offset), "");
  EXPECT_EQ(p[0].run, "other/run_a");
}

TEST(DescriptionTest, RefusesBadPlaceholders) {
  std::vector<Placeholder> p;
  std::size_t offset = 0;
  EXPECT_NE(ParseDescription("text {{max_m@a", &p, &offset).find("not closed"), std::string::npos);
  EXPECT_EQ(offset, 5u);
  EXPECT_NE(ParseDescription("{{peak@a}}", &p, &offset).find("unknown placeholder key 'peak'"),
            std::string::npos);
  EXPECT_NE(ParseDescription("{{max_m}}", &p, &offset).find("name the run"), std::string::npos);
  EXPECT_NE(ParseDescription("{{task_time@a}}", &p, &offset).find("without @RUN"),
            std::string::npos);
}

TEST(DescriptionTest, ExpandsWithTheKeysFormatAndMarksWhatIsMissing) {
  const DescriptionResolver resolve = [](const Placeholder& p,
                                         std::string* why) -> std::optional<double> {
    if (p.run == "gone") {
      *why = "no completed run 'gone'";
      return std::nullopt;
    }
    return p.key == "max_m" ? 0.88849 : 4.0;
  };
  std::vector<std::string> unresolved;
  EXPECT_EQ(ExpandDescription("peak {{max_m@a}} after {{task_time}} s", resolve, &unresolved),
            "peak 0.888 after 4 s");
  EXPECT_TRUE(unresolved.empty());
  EXPECT_EQ(ExpandDescription("peak {{max_m@gone}}", resolve, &unresolved),
            "peak [not measured: max_m@gone: no completed run 'gone']");
  ASSERT_EQ(unresolved.size(), 1u);
}

TEST(DescriptionTest, LoaderRefusesAnUnknownKeyWithTheFileAndLine) {
  const std::string text =
      "robot:\n"
      "  urdf: baxter.urdf\n"
      "  manipulability_reference: left_arm_manipulability.yaml\n"
      "initial:\n"
      "  q: [0.3, -0.55, -0.4, 0.9, 0.3, 1.0, 0.2]\n"
      "duration: 1.0\n"
      "description: >\n"
      "  m peaks at {{peak@default}}.\n";
  try {
    LoadScenarioFromString(text, "bad.yaml", std::string(REFLEX_ASSET_DIR) + "/baxter");
    FAIL() << "accepted an unknown placeholder key";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:7:"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown placeholder key 'peak'"), std::string::npos) << what;
    EXPECT_NE(what.find("max_m"), std::string::npos) << what;  // the keys are listed
  }
}

// The numbers written as text in a description, with a little context.
struct Literal {
  double value;
  std::string before;   ///< Up to 60 bytes before the number.
  std::string context;  ///< Those, the number and 8 bytes after it.
};

std::vector<Literal> Literals(const std::string& text) {
  static const std::regex number(R"((^|[^\w.])(\d+(?:\.\d+)?(?:e-?\d+)?))");
  std::vector<Literal> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
       it != std::sregex_iterator(); ++it) {
    const std::size_t at = static_cast<std::size_t>(it->position(2));
    const std::size_t from = at >= 60 ? at - 60 : 0;
    out.push_back({std::stod((*it)[2]), text.substr(from, at - from),
                   text.substr(from, at - from + it->length(2) + 8)});
  }
  return out;
}

// The numbers a scenario file gives as inputs: every number outside its description, and those
// of the resolved scenario that the file leaves to defaults.
std::set<double> Inputs(const std::string& file_text, const std::string& description,
                        const std::vector<engine::Scenario>& runs) {
  std::string rest = file_text;
  std::set<double> inputs;
  static const std::regex number(R"(-?\d+(?:\.\d+)?(?:e-?\d+)?)");
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), number);
       it != std::sregex_iterator(); ++it) {
    const std::string token = it->str();
    if (description.find(token) != std::string::npos &&
        file_text.find(token) == file_text.rfind(token)) {
      continue;  // a number that is only in the description is not an input
    }
    inputs.insert(std::abs(std::stod(token)));
  }
  const engine::Scenario& s = runs.front();
  const ik::ControllerOptions& c = s.controller;
  for (double v : {c.security_distance, c.influence_distance, c.relaxation.stiffness.q_high,
                   c.relaxation.stiffness.q_low, c.relaxation.stiffness.t_rho, s.duration,
                   static_cast<double>(s.safety_substeps), static_cast<double>(runs.size()),
                   s.output.video_fps}) {
    inputs.insert(std::abs(v));
  }
  for (int i = 0; i < s.q0.size(); ++i) inputs.insert(std::abs(s.q0[i]));
  for (const engine::PathWaypoint& w : s.path.waypoints) {
    inputs.insert(w.time);
    for (int i = 0; i < 3; ++i) inputs.insert(std::abs(w.position[i]));
  }
  return inputs;
}

bool IsInput(double v, const std::set<double>& inputs) {
  for (double scale : {1.0, 0.01, 0.001, M_PI / 180.0}) {
    for (double n : inputs) {
      if (std::abs(v * scale - n) <= 1e-9 + 1e-6 * n) return true;
    }
  }
  return false;
}

// Numbers that are not data: the paper's figure numbers and reported values, quoted as the
// paper's ("Fig. 9, 10", "the paper's α = 5000") — the context says so.
bool IsPaperReference(const Literal& l) {
  static const std::regex paper(R"((Figs?\.\s*[\d,–\- ]*$)|(paper\S*\s([^.]|\d\.\d)*$))");
  return std::regex_search(l.before, paper) || l.context.find("10⁶") != std::string::npos;
}

TEST(DescriptionTest, EveryScenarioFileWritesOnlyInputsOrPlaceholders) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(REFLEX_SCENARIO_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const std::string path = entry.path().string();
    std::ifstream in(path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::vector<engine::Scenario> runs = LoadScenarioFile(path);
    ASSERT_FALSE(runs.empty()) << path;
    const std::string& description = runs.front().description;
    std::vector<Placeholder> placeholders;
    std::size_t offset = 0;
    ASSERT_EQ(ParseDescription(description, &placeholders, &offset), "") << path;
    // The text without its placeholders: what it states as literal numbers.
    std::string literal_text;
    std::size_t from = 0;
    for (const Placeholder& p : placeholders) {
      literal_text += description.substr(from, p.begin - from) + " ";
      from = p.end;
    }
    literal_text += description.substr(from);
    const std::set<double> inputs = Inputs(buffer.str(), description, runs);
    for (const Literal& l : Literals(literal_text)) {
      EXPECT_TRUE(IsInput(l.value, inputs) || IsPaperReference(l))
          << path << ": the description writes " << l.value << " (\"…" << l.context
          << "…\"), which is none of the file's inputs: if it is measured, write it as a "
             "placeholder (scenarios/description.h); if it is an input, give it in the file";
    }
  }
  EXPECT_GE(files, 10);  // the suite's files were found
}

}  // namespace
}  // namespace reflex::scenarios
