#include "scenarios/scenario_loader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "engine/limits.h"
#include "engine/simulator.h"
#include "ik/errors.h"
#include "scenarios/description.h"
#include "world/manipulability_reference.h"
#include "world/robot_model.h"
#include "world/urdf_loader.h"

namespace reflex::scenario {
namespace {

namespace fs = std::filesystem;
using engine::Scenario;

// Guards against hostile input (the loader is fuzzed).
constexpr std::size_t kMaxTextBytes = std::size_t{4} << 20;
constexpr std::size_t kMaxListLength = 10000;
// Values read over all the runs of one file: aliases can make a short file name the same long
// list many times over, so the lists' own caps are not enough.
constexpr std::size_t kMaxValuesRead = 1000000;

// YAML 1.2 (core schema) spellings of the non-finite floats.
bool IsInfText(const std::string& s) { return s == ".inf" || s == ".Inf" || s == ".INF"; }
bool IsNanText(const std::string& s) { return s == ".nan" || s == ".NaN" || s == ".NAN"; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

enum class NumberParse { kOk, kNan, kInf, kNotANumber, kOutOfRange };

// Parses a YAML 1.2 core-schema float ([-+]?(.digits|digits[.digits])([eE][-+]?digits)?,
// .inf, .nan). Unlike yaml-cpp's as<double>() it rejects hexadecimal, "inf", "nan" and
// trailing garbage, and tells an overflow from a typo.
NumberParse ParseNumber(const std::string& s, double* out) {
  std::size_t i = 0;
  bool negative = false;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    negative = s[0] == '-';
    i = 1;
  }
  if (s.size() - i == 4 && s[i] == '.') {  // .inf, .nan and their capitalised forms.
    const std::string rest = s.substr(i);
    if (IsInfText(rest)) {
      *out = negative ? -std::numeric_limits<double>::infinity()
                      : std::numeric_limits<double>::infinity();
      return NumberParse::kInf;
    }
    if (i == 0 && IsNanText(rest)) {
      *out = std::numeric_limits<double>::quiet_NaN();
      return NumberParse::kNan;
    }
  }
  std::size_t j = i;
  std::size_t digits = 0;
  while (j < s.size() && IsDigit(s[j])) ++j, ++digits;
  if (j < s.size() && s[j] == '.') {
    ++j;
    while (j < s.size() && IsDigit(s[j])) ++j, ++digits;
  }
  if (digits == 0) return NumberParse::kNotANumber;
  if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
    ++j;
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
    std::size_t exponent_digits = 0;
    while (j < s.size() && IsDigit(s[j])) ++j, ++exponent_digits;
    if (exponent_digits == 0) return NumberParse::kNotANumber;
  }
  if (j != s.size()) return NumberParse::kNotANumber;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return NumberParse::kNotANumber;
  if (!std::isfinite(v)) return NumberParse::kOutOfRange;
  *out = v;
  return NumberParse::kOk;
}

// Parses [-+]?digits into a long long.
NumberParse ParseInteger(const std::string& s, long long* out) {
  std::size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return NumberParse::kNotANumber;
  for (std::size_t j = i; j < s.size(); ++j) {
    if (!IsDigit(s[j])) return NumberParse::kNotANumber;
  }
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno == ERANGE) return NumberParse::kOutOfRange;
  if (end != s.c_str() + s.size()) return NumberParse::kNotANumber;
  *out = v;
  return NumberParse::kOk;
}

std::string Printable(const std::string& s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (const char c : s) {
    if (out.size() >= kMax) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  return out;
}

std::string Format(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

bool IsQuoted(const YAML::Node& n) { return n.Tag() == "!"; }

// What a node is, for "found ..." messages.
std::string Describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return (IsQuoted(n) ? "the string '" : "'") + Printable(n.Scalar()) + "'";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string Join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// " (did you mean 'x'?)" for the candidate nearest to `word`, if it is near enough.
std::string Suggestion(const std::string& word, const std::vector<std::string>& candidates) {
  if (word.size() > 64) return "";
  std::size_t best = std::numeric_limits<std::size_t>::max();
  std::string best_word;
  for (const auto& c : candidates) {
    const std::size_t d = EditDistance(word, c);
    if (d < best) {
      best = d;
      best_word = c;
    }
  }
  if (best_word.empty() || best > std::max<std::size_t>(2, word.size() / 2)) return "";
  return " (did you mean '" + best_word + "'?)";
}

// Makes a run-name part filesystem-safe: '-' (the separator of parts) becomes 'm', characters
// outside [A-Za-z0-9._] become '_'.
std::string SafeName(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (out.size() >= 40) break;
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || IsDigit(c) || c == '.' || c == '_') {
      out += c;
    } else if (c == '-') {
      out += 'm';
    } else if (c == '+') {
      out += 'p';
    } else {
      out += '_';
    }
  }
  return out.empty() ? std::string("_") : out;
}

bool IsValidName(const std::string& s) {
  if (s.empty() || s.size() > 100 || s[0] == '.') return false;
  for (const char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || IsDigit(c) || c == '.' || c == '_' ||
          c == '-')) {
      return false;
    }
  }
  return true;
}

std::string DefaultName(const std::string& source_name) {
  std::string stem;
  try {
    stem = fs::path(source_name).stem().string();
  } catch (const std::exception&) {
    stem.clear();
  }
  std::string out;
  for (const char c : stem) {
    if (out.size() >= 100) break;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || IsDigit(c) || c == '_' ||
                    c == '-' || (c == '.' && !out.empty());
    out += ok ? c : '_';
  }
  return out.empty() ? std::string("scenario") : out;
}

// yaml-cpp parses recursively (its own limit, 2000 levels, can exhaust the stack of a sanitizer
// build), so nesting is bounded before parsing, conservatively: at most kMaxFlowDepth brackets or
// braces open at once (counted everywhere, quotes and comments included, so no quoting trick
// hides one) and block content starting at most kMaxBlockColumn columns in (after the
// indentation and any "- ", "? ", ": " indicators). Sets *line, *column (0-based) of the excess.
constexpr int kMaxFlowDepth = 100;
constexpr std::size_t kMaxBlockColumn = 400;

bool NestingWithinLimits(const std::string& text, int* line, int* column) {
  int depth = 0;
  int l = 0;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i == line_start) {
      std::size_t j = i;
      while (j < text.size()) {
        const bool indicator = (text[j] == '-' || text[j] == '?' || text[j] == ':') &&
                               j + 1 < text.size() && (text[j + 1] == ' ' || text[j + 1] == '\n');
        if (text[j] != ' ' && !indicator) break;
        ++j;
      }
      if (j - line_start > kMaxBlockColumn) {
        *line = l;
        *column = static_cast<int>(j - line_start);
        return false;
      }
    }
    const char c = text[i];
    if (c == '\n') {
      ++l;
      line_start = i + 1;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxFlowDepth) {
        *line = l;
        *column = static_cast<int>(i - line_start);
        return false;
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return true;
}

// yaml-cpp 0.7 (Debian 12) never returns from a document whose root is followed by a flow entry
// ',' outside any collection when the root is empty, has an anchor or tag, is quoted or is a
// flow collection (",", "&a, 2", "!t, 2", "\"a\", 2", "[a], 2"; found by the scenario_yaml fuzzer).
// It also hangs when an indented root is followed by a line that dedents to a ','
// ("  a: 1\n, b"). A scenario file's root is a block mapping of plain keys starting at column 0,
// so the first token of every document must start like a plain key (a letter, a digit or '_')
// in the first column; anything else is refused before parsing. (A ',' at column 0 after such a
// root makes yaml-cpp throw, not hang.) Sets *line, *column (0-based) of the offending token.
bool IsKeyStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

bool RootStartsWithAKey(const std::string& text, int* line, int* column) {
  int l = 0;
  bool at_document_start = true;
  std::size_t i =
      text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // a UTF-8 BOM (yaml-cpp skips it)
  while (i < text.size()) {
    const std::size_t end = std::min(text.find('\n', i), text.size());
    std::size_t j = i;
    const bool marker = text.compare(i, 3, "---") == 0 || text.compare(i, 3, "...") == 0;
    if (marker) {
      at_document_start = true;
      j = i + 3;  // content may follow the marker on the same line
    }
    while (j < end && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r')) ++j;
    const bool blank = j == end || text[j] == '#' || (!marker && text[j] == '%' && j == i);
    if (!blank && at_document_start) {
      if (!IsKeyStart(text[j]) || (!marker && j != i)) {
        *line = l;
        *column = static_cast<int>(j - i);
        return false;
      }
      at_document_start = false;
    }
    i = end + 1;
    ++l;
  }
  return true;
}

// yaml-cpp 0.7 also loops forever on some lines that start with a ',' outside any flow
// collection ("a # c\n,  2", found by the fuzzer). No scenario file needs one, so such a line is
// refused: outside brackets, quoted scalars, comments and block scalars (the lines after a '|'
// or '>' indicator that are indented deeper than its key), no line may start with ','.
// Sets *line, *column (0-based) of the ','.
bool NoLineStartsWithAComma(const std::string& text, int* line, int* column) {
  int depth = 0;               // flow brackets open
  char quote = 0;              // inside a quoted scalar: its quote character
  int block_indent = -1;       // inside a block scalar: the indentation of its key line
  bool block_pending = false;  // the last line ended with a block scalar indicator
  int l = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t end = std::min(text.find('\n', i), text.size());
    std::size_t j = i;
    while (j < end && (text[j] == ' ' || text[j] == '\t')) ++j;
    const int indent = static_cast<int>(j - i);
    const bool blank = j == end;
    if (block_pending && !blank) {
      block_pending = false;
      if (indent <= block_indent) block_indent = -1;  // an empty block scalar
    }
    if (block_indent >= 0 && !blank && indent > block_indent) {  // block scalar content
      i = end + 1;
      ++l;
      continue;
    }
    block_indent = -1;
    if (!blank && depth == 0 && quote == 0 && text[j] == ',') {
      *line = l;
      *column = indent;
      return false;
    }
    for (std::size_t k = j; k < end; ++k) {
      const char c = text[k];
      if (quote != 0) {
        if (c == quote) {
          if (quote == '\'' && k + 1 < end && text[k + 1] == '\'') {
            ++k;  // '' inside a single-quoted scalar
          } else {
            quote = 0;
          }
        } else if (c == '\\' && quote == '"') {
          ++k;
        }
        continue;
      }
      if (c == '#' && (k == j || text[k - 1] == ' ' || text[k - 1] == '\t')) break;
      const bool token_start = k == j || std::strchr(" \t[{,:", text[k - 1]) != nullptr;
      if ((c == '"' || c == '\'') && token_start) {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++depth;
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
      }
    }
    // A block scalar indicator ('|' or '>', maybe with modifiers) ends the line after a key or
    // an item: the deeper-indented lines that follow are its content.
    if (depth == 0 && quote == 0) {
      std::size_t e = end;
      while (e > j && (text[e - 1] == ' ' || text[e - 1] == '\r' || text[e - 1] == '\t')) --e;
      std::size_t b = e;
      while (b > j && (std::isdigit(static_cast<unsigned char>(text[b - 1])) != 0 ||
                       text[b - 1] == '-' || text[b - 1] == '+')) {
        --b;
      }
      if (b > j && (text[b - 1] == '|' || text[b - 1] == '>') &&
          (b - 1 == j || text[b - 2] == ' ')) {
        block_pending = true;
        block_indent = indent;
      }
    }
    i = end + 1;
    ++l;
  }
  return true;
}

YAML::Mark MarkOr(const YAML::Node& node, const YAML::Mark& fallback) {
  const YAML::Mark m = node.Mark();
  return m.is_null() ? fallback : m;
}

/// Where a value sits in the file.
struct Where {
  std::string path;
  YAML::Mark mark;
};

/// The shape of a leaf value: what a sweep of it looks like (a list of such values).
enum class Shape { kScalar, kVector, kMatrix };

struct LeafSpec {
  Shape shape = Shape::kScalar;
  bool boolean = false;
  bool sweepable = true;
  std::string expected;
};

/// One swept field, found while reading the first run.
struct SweepPoint {
  std::string path;
  std::string leaf;    // The last key of the path.
  std::string parent;  // The key holding it (list indices skipped), or "".
  YAML::Mark mark;     // Of the list of values.
  int count = 0;
  std::vector<std::string> values;  // Run-name text of each value.
};

/// One key: value pair of a mapping.
struct Entry {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
  YAML::Mark key_mark;
};

class Loader;

/// A mapping of the file, checked for duplicate and (optionally) unknown keys.
class Map {
 public:
  /// @param allowed keys allowed here; empty: any key (CheckAllowed may be called later).
  Map(const Loader& loader, const YAML::Node& node, std::string path, std::string name,
      const YAML::Mark& mark, const std::vector<std::string>& allowed, const std::string& expected);

  /// Fails on the first key not in `allowed`.
  void CheckAllowed(const std::vector<std::string>& allowed, const std::string& where) const;

  const Entry* Find(const std::string& key) const {
    for (const auto& e : entries_) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }
  const std::string& name() const { return name_; }
  const YAML::Mark& mark() const { return mark_; }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  const Loader& loader_;
  std::string path_;
  std::string name_;
  YAML::Mark mark_;
  std::vector<Entry> entries_;
};

/// One item of a list of mappings.
struct Item {
  YAML::Node node;
  Where where;
};

/// The robot model of one URDF and the chains taken from it.
struct RobotData {
  world::RobotModel model;
  std::map<std::pair<std::string, std::string>, ik::ChainDescription> chains;
};

class Loader {
 public:
  Loader(std::string source, std::string base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  std::vector<Scenario> Load(const std::string& text);

  [[noreturn]] void Fail(const YAML::Mark& mark, const std::string& path,
                         const std::string& what) const;

 private:
  Scenario Build(const YAML::Node& root);

  void Require(const Map& map, const std::string& key, const std::string& expected) const {
    if (!map.Has(key)) {
      Fail(map.mark(), map.Path(key), "missing required key; expected " + expected);
    }
  }
  // The value node of `key` (one value of a sweep), or nothing if absent.
  std::optional<YAML::Node> Leaf(const Map& map, const std::string& key, const LeafSpec& spec,
                                 Where* where);
  void RecordSweep(const YAML::Node& list, const Map& map, const std::string& key,
                   const LeafSpec& spec, const Where& where);

  double ToNumber(const YAML::Node& n, const Where& w, const std::string& expected,
                  bool allow_inf) const;
  long long ToInteger(const YAML::Node& n, const Where& w, long long lo, long long hi) const;
  bool ToBool(const YAML::Node& n, const Where& w) const;
  std::string ToText(const YAML::Node& n, const Where& w, const std::string& expected) const;
  Eigen::VectorXd ToVector(const YAML::Node& n, const Where& w, int size,
                           const std::string& expected, std::vector<YAML::Mark>* marks) const;
  std::vector<Eigen::Vector3d> ToPositions(const YAML::Node& n, const Where& w) const;

  // Counts one value against kMaxValuesRead.
  void CountValue(const Where& w) const {
    if (++values_read_ > kMaxValuesRead) {
      Fail(w.mark, w.path,
           "the file expands to more than " + std::to_string(kMaxValuesRead) +
               " values (through aliases or sweeps); expected a smaller scenario");
    }
  }

  std::optional<Where> Number(const Map& m, const std::string& key, double* out,
                              bool allow_inf = false);
  template <typename Int>
  std::optional<Where> Integer(const Map& m, const std::string& key, long long lo, long long hi,
                               Int* out);
  std::optional<Where> Bool(const Map& m, const std::string& key, bool* out);
  std::optional<Where> Text(const Map& m, const std::string& key, std::string* out,
                            bool sweepable = true);
  template <typename E>
  std::optional<Where> Enum(const Map& m, const std::string& key,
                            const std::vector<std::pair<std::string, E>>& options, E* out,
                            bool sweepable = true);
  std::optional<Where> Vector(const Map& m, const std::string& key, int size, Eigen::VectorXd* out,
                              std::vector<YAML::Mark>* marks = nullptr);
  std::optional<Where> Vec3(const Map& m, const std::string& key, Eigen::Vector3d* out);
  std::vector<Item> List(const Map& m, const std::string& key, const std::string& expected) const;
  Map Sub(const Map& m, const std::string& key, const std::vector<std::string>& allowed) const;

  // Range checks at a value's position.
  void Check(bool ok, double v, const std::optional<Where>& w, const std::string& expected) const {
    if (w && !ok) Fail(w->mark, w->path, "found " + Format(v) + "; expected " + expected);
  }
  void Positive(double v, const std::optional<Where>& w) const {
    Check(v > 0.0, v, w, "a number > 0");
  }
  void NonNegative(double v, const std::optional<Where>& w) const {
    Check(v >= 0.0, v, w, "a number >= 0");
  }

  std::string ResolveFile(const std::string& file, const Where& w, const std::string& what) const;
  RobotData& LoadRobot(const std::string& urdf, const Where& w);
  const ik::ChainDescription& LoadChain(RobotData* robot, const std::string& base,
                                        const std::string& tip, const Where& w) const;
  const world::ManipulabilityReference& LoadReference(const std::string& path, const Where& w);
  void CheckLink(const world::RobotModel& model, const std::string& link, const Where& w) const;

  std::vector<std::string> RunNames() const;

  std::string source_;
  std::string base_dir_;
  bool collecting_ = false;
  bool zip_ = false;
  std::vector<SweepPoint> sweeps_;
  std::set<std::string> swept_paths_;
  std::map<std::string, int> selection_;
  // Where each key path of the run being built was read (for engine::ScenarioError's key).
  mutable std::map<std::string, YAML::Mark> marks_;
  // The mark of `key`, or of its nearest enclosing key that was read, or of the file's start.
  YAML::Mark MarkFor(std::string key) const {
    while (!key.empty()) {
      const auto it = marks_.find(key);
      if (it != marks_.end()) return it->second;
      const std::size_t cut = key.find_last_of(".[");
      key = cut == std::string::npos ? std::string() : key.substr(0, cut);
    }
    return YAML::Mark();
  }
  std::string run_name_;
  mutable std::size_t values_read_ = 0;
  std::map<std::string, std::unique_ptr<RobotData>> robots_;
  std::map<std::string, world::ManipulabilityReference> references_;
};

Map::Map(const Loader& loader, const YAML::Node& node, std::string path, std::string name,
         const YAML::Mark& mark, const std::vector<std::string>& allowed,
         const std::string& expected)
    : loader_(loader), path_(std::move(path)), name_(std::move(name)), mark_(MarkOr(node, mark)) {
  if (!node.IsDefined() || node.IsNull()) return;  // An empty section.
  if (!node.IsMap()) {
    loader_.Fail(mark_, path_, "found " + Describe(node) + "; expected " + expected);
  }
  if (node.size() > kMaxListLength) {
    loader_.Fail(mark_, path_,
                 "found a mapping of " + std::to_string(node.size()) + " keys; expected at most " +
                     std::to_string(kMaxListLength));
  }
  std::map<std::string, YAML::Mark> seen;
  for (const auto& kv : node) {
    const YAML::Node key_node(kv.first);
    const YAML::Mark key_mark = MarkOr(key_node, mark_);
    if (!key_node.IsScalar()) {
      loader_.Fail(key_mark, path_,
                   "found a key that is " + Describe(key_node) + "; expected a plain key name");
    }
    const std::string key = key_node.Scalar();
    const auto [it, inserted] = seen.emplace(key, key_mark);
    if (!inserted) {
      loader_.Fail(key_mark, Path(key),
                   "duplicate key (first given at line " + std::to_string(it->second.line + 1) +
                       "); expected each key at most once");
    }
    entries_.push_back(Entry{key, key_node, YAML::Node(kv.second), key_mark});
  }
  if (!allowed.empty()) CheckAllowed(allowed, "here");
}

void Map::CheckAllowed(const std::vector<std::string>& allowed, const std::string& where) const {
  for (const auto& e : entries_) {
    if (std::find(allowed.begin(), allowed.end(), e.key) == allowed.end()) {
      loader_.Fail(e.key_mark, Path(e.key),
                   "unknown key '" + Printable(e.key) + "'" + Suggestion(e.key, allowed) +
                       "; expected one of " + Join(allowed) + " " + where);
    }
  }
}

void Loader::Fail(const YAML::Mark& mark, const std::string& path, const std::string& what) const {
  const int line = mark.is_null() ? 1 : mark.line + 1;
  const int column = mark.is_null() ? 1 : mark.column + 1;
  std::string message = source_ + ":" + std::to_string(line) + ":" + std::to_string(column) +
                        ": error: " + (path.empty() ? std::string() : path + ": ") + what;
  if (!run_name_.empty()) message += " [run " + run_name_ + "]";
  throw InputError(message);
}

bool IsSweep(const YAML::Node& v, Shape shape) {
  if (!v.IsSequence()) return false;
  if (shape == Shape::kScalar) return true;
  if (v.size() == 0) return false;
  const YAML::Node first(*v.begin());
  if (!first.IsSequence()) return false;
  if (shape == Shape::kVector) return true;
  if (first.size() == 0) return false;
  const YAML::Node inner(*first.begin());
  return inner.IsSequence();
}

YAML::Node Element(const YAML::Node& list, int index) {
  int i = 0;
  for (const auto& e : list) {
    if (i++ == index) return YAML::Node(e);
  }
  return YAML::Node(*list.begin());  // Not reached: index < size.
}

// The text of a list of scalars, for names and duplicate checks; empty if not all scalars.
std::string ScalarsText(const YAML::Node& list, const char* separator) {
  std::string out;
  bool first = true;
  for (const auto& e : list) {
    const YAML::Node n(e);
    if (!n.IsScalar()) return "";
    if (!first) out += separator;
    out += n.Scalar();
    first = false;
  }
  return out;
}

void Loader::RecordSweep(const YAML::Node& list, const Map& map, const std::string& key,
                         const LeafSpec& spec, const Where& where) {
  if (!swept_paths_.insert(where.path).second) return;
  SweepPoint p;
  p.path = where.path;
  p.leaf = key;
  p.parent = map.name();
  p.mark = where.mark;
  p.count = static_cast<int>(list.size());
  std::map<std::string, int> seen;
  int index = 0;
  for (const auto& e : list) {
    const YAML::Node n(e);
    std::string name;
    std::string identity;
    if (spec.shape == Shape::kScalar) {
      identity = n.IsScalar() ? n.Scalar() : "#" + std::to_string(index);
      if (spec.boolean) {
        const std::string& s = n.Scalar();
        name = (s == "true" || s == "True" || s == "TRUE") ? "on" : "off";
      } else {
        name = SafeName(identity);
      }
    } else {
      const std::string text = n.IsSequence() ? ScalarsText(n, ",") : std::string();
      identity = text.empty() ? "#" + std::to_string(index) : text;
      if (spec.shape == Shape::kVector && !text.empty() && n.size() <= 4) {
        name = SafeName(ScalarsText(n, "_"));
      } else {
        name = std::to_string(index + 1);
      }
    }
    const auto [it, inserted] = seen.emplace(identity, index);
    if (!inserted) {
      Fail(MarkOr(n, where.mark), where.path + "[" + std::to_string(index) + "]",
           "repeats value " + std::to_string(it->second + 1) +
               " of this sweep; expected distinct values");
    }
    p.values.push_back(name);
    ++index;
  }
  sweeps_.push_back(std::move(p));
}

std::optional<YAML::Node> Loader::Leaf(const Map& map, const std::string& key, const LeafSpec& spec,
                                       Where* where) {
  const Entry* e = map.Find(key);
  if (e == nullptr) return std::nullopt;
  where->path = map.Path(key);
  where->mark = MarkOr(e->value, e->key_mark);
  marks_[where->path] = where->mark;
  if (!IsSweep(e->value, spec.shape)) return e->value;
  if (!spec.sweepable) {
    Fail(where->mark, where->path,
         "found a list, but this key cannot be swept; expected " + spec.expected);
  }
  const std::size_t size = e->value.size();
  if (size == 0) {
    Fail(where->mark, where->path,
         "found an empty list; expected " + spec.expected +
             ", or a non-empty list of them to sweep");
  }
  if (size > static_cast<std::size_t>(kMaxRuns)) {
    Fail(where->mark, where->path,
         "found a sweep of " + std::to_string(size) + " values; expected at most " +
             std::to_string(kMaxRuns) + " runs per file");
  }
  if (collecting_) RecordSweep(e->value, map, key, spec, *where);
  int index = 0;
  const auto it = selection_.find(where->path);
  if (it != selection_.end() && it->second >= 0 && static_cast<std::size_t>(it->second) < size) {
    index = it->second;
  }
  const YAML::Node element = Element(e->value, index);
  where->path += "[" + std::to_string(index) + "]";
  where->mark = MarkOr(element, where->mark);
  marks_[map.Path(key)] = where->mark;
  return element;
}

double Loader::ToNumber(const YAML::Node& n, const Where& w, const std::string& expected,
                        bool allow_inf) const {
  CountValue(w);
  if (!n.IsScalar() || IsQuoted(n)) {
    Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  }
  double v = 0.0;
  switch (ParseNumber(n.Scalar(), &v)) {
    case NumberParse::kOk:
      return v;
    case NumberParse::kInf:
      if (allow_inf && v > 0.0) return v;
      Fail(w.mark, w.path, "found " + Printable(n.Scalar()) + "; expected a finite number");
    case NumberParse::kNan:
      Fail(w.mark, w.path, "found .nan; expected a finite number");
    case NumberParse::kOutOfRange:
      Fail(w.mark, w.path,
           "found " + Printable(n.Scalar()) + ", too large for a double; expected a finite number");
    case NumberParse::kNotANumber:
      break;
  }
  Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
}

long long Loader::ToInteger(const YAML::Node& n, const Where& w, long long lo, long long hi) const {
  CountValue(w);
  const std::string expected =
      "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!n.IsScalar() || IsQuoted(n)) {
    Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  }
  long long v = 0;
  const NumberParse r = ParseInteger(n.Scalar(), &v);
  if (r == NumberParse::kNotANumber) {
    Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  }
  if (r == NumberParse::kOutOfRange || v < lo || v > hi) {
    Fail(w.mark, w.path, "found " + Printable(n.Scalar()) + "; expected " + expected);
  }
  return v;
}

bool Loader::ToBool(const YAML::Node& n, const Where& w) const {
  CountValue(w);
  if (n.IsScalar() && !IsQuoted(n)) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  Fail(w.mark, w.path, "found " + Describe(n) + "; expected true or false");
}

std::string Loader::ToText(const YAML::Node& n, const Where& w, const std::string& expected) const {
  CountValue(w);
  if (!n.IsScalar()) Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  return n.Scalar();
}

Eigen::VectorXd Loader::ToVector(const YAML::Node& n, const Where& w, int size,
                                 const std::string& expected,
                                 std::vector<YAML::Mark>* marks) const {
  if (!n.IsSequence()) Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  const std::size_t count = n.size();
  if (count > kMaxListLength || (size >= 0 && count != static_cast<std::size_t>(size))) {
    Fail(w.mark, w.path,
         "found a list of " + std::to_string(count) + " values; expected " + expected);
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(count));
  Eigen::Index i = 0;
  for (const auto& e : n) {
    const YAML::Node item(e);
    double value = 0.0;
    if (item.IsScalar() && !IsQuoted(item) &&
        ParseNumber(item.Scalar(), &value) == NumberParse::kOk) {
      CountValue(w);  // The fast path: no element path unless there is an error.
      v(i) = value;
      if (marks != nullptr) marks->push_back(MarkOr(item, w.mark));
    } else {
      const Where iw{w.path + "[" + std::to_string(i) + "]", MarkOr(item, w.mark)};
      v(i) = ToNumber(item, iw, "a number", false);
      if (marks != nullptr) marks->push_back(iw.mark);
    }
    ++i;
  }
  return v;
}

std::vector<Eigen::Vector3d> Loader::ToPositions(const YAML::Node& n, const Where& w) const {
  const std::string expected = "a list of positions [x, y, z]";
  if (!n.IsSequence()) Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  if (n.size() > kMaxListLength) {
    Fail(w.mark, w.path,
         "found a list of " + std::to_string(n.size()) + " positions; expected " + "at most " +
             std::to_string(kMaxListLength));
  }
  std::vector<Eigen::Vector3d> out;
  std::size_t i = 0;
  for (const auto& e : n) {
    const YAML::Node item(e);
    const Where iw{w.path + "[" + std::to_string(i++) + "]", MarkOr(item, w.mark)};
    out.push_back(ToVector(item, iw, 3, "a position [x, y, z] in metres", nullptr));
  }
  return out;
}

std::optional<Where> Loader::Number(const Map& m, const std::string& key, double* out,
                                    bool allow_inf) {
  Where w;
  const std::string expected = allow_inf ? "a number (or .inf)" : "a number";
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, true, expected}, &w);
  if (!n) return std::nullopt;
  *out = ToNumber(*n, w, expected, allow_inf);
  return w;
}

template <typename Int>
std::optional<Where> Loader::Integer(const Map& m, const std::string& key, long long lo,
                                     long long hi, Int* out) {
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, true, "an integer"}, &w);
  if (!n) return std::nullopt;
  *out = static_cast<Int>(ToInteger(*n, w, lo, hi));
  return w;
}

std::optional<Where> Loader::Bool(const Map& m, const std::string& key, bool* out) {
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, true, true, "true or false"}, &w);
  if (!n) return std::nullopt;
  *out = ToBool(*n, w);
  return w;
}

std::optional<Where> Loader::Text(const Map& m, const std::string& key, std::string* out,
                                  bool sweepable) {
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, sweepable, "a string"}, &w);
  if (!n) return std::nullopt;
  *out = ToText(*n, w, "a string");
  return w;
}

template <typename E>
std::optional<Where> Loader::Enum(const Map& m, const std::string& key,
                                  const std::vector<std::pair<std::string, E>>& options, E* out,
                                  bool sweepable) {
  std::vector<std::string> names;
  for (const auto& o : options) names.push_back(o.first);
  const std::string expected = "one of " + Join(names, " | ");
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, sweepable, expected}, &w);
  if (!n) return std::nullopt;
  if (n->IsScalar()) {
    for (const auto& o : options) {
      if (o.first == n->Scalar()) {
        *out = o.second;
        return w;
      }
    }
  }
  Fail(w.mark, w.path,
       "found " + Describe(*n) + (n->IsScalar() ? Suggestion(n->Scalar(), names) : "") +
           "; expected " + expected);
}

std::optional<Where> Loader::Vector(const Map& m, const std::string& key, int size,
                                    Eigen::VectorXd* out, std::vector<YAML::Mark>* marks) {
  const std::string expected =
      size >= 0 ? "a list of " + std::to_string(size) + " numbers" : "a list of numbers";
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kVector, false, true, expected}, &w);
  if (!n) return std::nullopt;
  *out = ToVector(*n, w, size, expected, marks);
  return w;
}

std::optional<Where> Loader::Vec3(const Map& m, const std::string& key, Eigen::Vector3d* out) {
  Eigen::VectorXd v;
  const auto w = Vector(m, key, 3, &v);
  if (w) *out = v;
  return w;
}

std::vector<Item> Loader::List(const Map& m, const std::string& key,
                               const std::string& expected) const {
  std::vector<Item> items;
  const Entry* e = m.Find(key);
  if (e == nullptr || e->value.IsNull()) return items;
  const std::string path = m.Path(key);
  const YAML::Mark mark = MarkOr(e->value, e->key_mark);
  marks_[path] = mark;
  if (!e->value.IsSequence())
    Fail(mark, path, "found " + Describe(e->value) + "; expected " + expected);
  if (e->value.size() > kMaxListLength) {
    Fail(mark, path,
         "found a list of " + std::to_string(e->value.size()) + " items; expected at most " +
             std::to_string(kMaxListLength));
  }
  std::size_t i = 0;
  for (const auto& it : e->value) {
    const YAML::Node n(it);
    items.push_back(Item{n, Where{path + "[" + std::to_string(i++) + "]", MarkOr(n, mark)}});
    marks_[items.back().where.path] = items.back().where.mark;
    CountValue(items.back().where);
  }
  return items;
}

Map Loader::Sub(const Map& m, const std::string& key,
                const std::vector<std::string>& allowed) const {
  const Entry* e = m.Find(key);
  const std::string expected =
      allowed.empty() ? std::string("a mapping") : "a mapping with keys " + Join(allowed);
  if (e == nullptr) return Map(*this, YAML::Node(), m.Path(key), key, m.mark(), allowed, expected);
  marks_[m.Path(key)] = MarkOr(e->value, e->key_mark);
  return Map(*this, e->value, m.Path(key), key, MarkOr(e->value, e->key_mark), allowed, expected);
}

std::string Loader::ResolveFile(const std::string& file, const Where& w,
                                const std::string& what) const {
  if (file.empty() || file.find('\0') != std::string::npos) {
    Fail(w.mark, w.path, "found an empty or invalid file name; expected the path of the " + what);
  }
  fs::path p(file);
  if (p.is_relative() && !base_dir_.empty()) p = fs::path(base_dir_) / p;
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    Fail(w.mark, w.path,
         "'" + Printable(p.string()) + "' is a folder, not a file; expected the path of the " +
             what + " itself (a file in that folder?)");
  }
  if (!fs::is_regular_file(p, ec)) {
    Fail(w.mark, w.path,
         "the file '" + Printable(p.string()) + "' does not exist; expected the path of the " +
             what + " relative to the scenario file's folder" +
             (base_dir_.empty() ? std::string() : " (" + Printable(base_dir_) + ")"));
  }
  return p.lexically_normal().string();
}

RobotData& Loader::LoadRobot(const std::string& urdf, const Where& w) {
  auto it = robots_.find(urdf);
  if (it != robots_.end()) return *it->second;
  auto robot = std::make_unique<RobotData>();
  const std::string prefix = source_ + ":" + std::to_string(w.mark.line + 1) + ":" +
                             std::to_string(w.mark.column + 1) + ": error: " + w.path + ": ";
  try {
    robot->model = world::LoadRobotModel(urdf);
  } catch (const ModelError& e) {
    throw ModelError(prefix + e.what());
  } catch (const std::exception& e) {
    throw InputError(prefix + e.what());
  }
  return *robots_.emplace(urdf, std::move(robot)).first->second;
}

const ik::ChainDescription& Loader::LoadChain(RobotData* robot, const std::string& base,
                                              const std::string& tip, const Where& w) const {
  const auto key = std::make_pair(base, tip);
  auto it = robot->chains.find(key);
  if (it != robot->chains.end()) return it->second;
  try {
    return robot->chains.emplace(key, world::ExtractChain(robot->model, base, tip)).first->second;
  } catch (const ModelError& e) {
    Fail(w.mark, w.path, e.what());
  } catch (const std::exception& e) {
    Fail(w.mark, w.path, e.what());
  }
}

const world::ManipulabilityReference& Loader::LoadReference(const std::string& path,
                                                            const Where& w) {
  auto it = references_.find(path);
  if (it != references_.end()) return it->second;
  try {
    return references_.emplace(path, world::ReadManipulabilityReference(path)).first->second;
  } catch (const std::exception& e) {
    Fail(w.mark, w.path, e.what());
  }
}

void Loader::CheckLink(const world::RobotModel& model, const std::string& link,
                       const Where& w) const {
  if (model.FindLink(link) >= 0) return;
  std::vector<std::string> names;
  for (const auto& l : model.links) names.push_back(l.name);
  Fail(w.mark, w.path,
       "found '" + Printable(link) + "', which is not a link of the URDF" +
           Suggestion(link, names) + "; expected a link name of " + Printable(model.source));
}

Scenario Loader::Build(const YAML::Node& root) {
  Scenario s;
  s.source = source_;
  marks_.clear();
  const Map top(
      *this, root, "", "", YAML::Mark(),
      {"name", "title", "description", "family", "robot", "initial", "path", "duration",
       "obstacles", "controller", "plant", "safety_substeps", "faults", "output", "sweep"},
      "a mapping (the scenario)");

  // Identity.
  s.name = DefaultName(source_);
  if (const auto w = Text(top, "name", &s.name, false)) {
    if (!IsValidName(s.name)) {
      Fail(w->mark, w->path,
           "found '" + Printable(s.name) +
               "'; expected a file-name-safe identifier ([A-Za-z0-9_.-], not starting with '.')");
    }
  }
  Text(top, "title", &s.title, false);
  if (const auto w = Text(top, "description", &s.description, false)) {
    std::vector<Placeholder> placeholders;
    std::size_t offset = 0;
    const std::string error = ParseDescription(s.description, &placeholders, &offset);
    if (!error.empty()) {  // the mark is the value's start (folded text has no exact column)
      Fail(w->mark, w->path,
           error + " (at '" + Printable(s.description.substr(offset, 40)) +
               "'; see scenarios/description.h)");
    }
  }
  Text(top, "family", &s.family, false);
  Enum<bool>(top, "sweep", {{"product", false}, {"zip", true}}, &zip_, false);

  // Duration.
  Require(top, "duration", "the simulated time in seconds (a number > 0)");
  const auto duration_where = Number(top, "duration", &s.duration);
  Positive(s.duration, duration_where);

  // Robot.
  Require(top, "robot", "a mapping with urdf and manipulability_reference");
  const Map robot =
      Sub(top, "robot",
          {"urdf", "base", "tip", "manipulability_reference", "fixed_joints", "self_collision"});
  Require(robot, "urdf", "the path of the robot's URDF file");
  Require(robot, "manipulability_reference",
          "the path of the stored maximum-manipulability estimate (YAML)");
  std::string urdf_file;
  const Where urdf_where = *Text(robot, "urdf", &urdf_file);
  const auto base_where = Text(robot, "base", &s.base_link);
  const auto tip_where = Text(robot, "tip", &s.tip_link);
  std::string reference_file;
  const Where reference_where = *Text(robot, "manipulability_reference", &reference_file);
  Bool(robot, "self_collision", &s.self_collision);

  s.urdf = ResolveFile(urdf_file, urdf_where, "robot's URDF file");
  RobotData& robot_data = LoadRobot(s.urdf, urdf_where);
  const world::RobotModel& model = robot_data.model;
  CheckLink(model, s.base_link, base_where ? *base_where : Where{robot.Path("base"), robot.mark()});
  const Where tip_at = tip_where ? *tip_where : Where{robot.Path("tip"), robot.mark()};
  CheckLink(model, s.tip_link, tip_at);
  const ik::ChainDescription& chain = LoadChain(&robot_data, s.base_link, s.tip_link, tip_at);
  const int n = static_cast<int>(chain.joints.size());

  {
    const Map fixed = Sub(robot, "fixed_joints", {});
    std::vector<std::string> joint_names;
    for (const auto& j : model.joints) joint_names.push_back(j.name);
    for (const auto& e : fixed.entries()) {
      const Where kw{fixed.Path(e.key), e.key_mark};
      const int index = model.FindJoint(e.key);
      if (index < 0) {
        Fail(kw.mark, kw.path,
             "'" + Printable(e.key) + "' is not a joint of the URDF" +
                 Suggestion(e.key, joint_names) + "; expected joints off the chain");
      }
      for (const auto& cj : chain.joints) {
        if (cj.name == e.key) {
          Fail(kw.mark, kw.path,
               "joint '" + e.key + "' is on the chain " + s.base_link + " -> " + s.tip_link +
                   "; expected joints off the chain (set chain joints in initial.q)");
        }
      }
      const world::JointModel& joint = model.joints[static_cast<std::size_t>(index)];
      if (joint.type == world::JointModel::kFixed || joint.type == world::JointModel::kFloating ||
          joint.type == world::JointModel::kPlanar) {
        Fail(kw.mark, kw.path,
             "joint '" + e.key + "' is not a revolute, continuous or prismatic joint; expected " +
                 "a joint that has a position");
      }
      double value = 0.0;
      const auto w = Number(fixed, e.key, &value);
      if (joint.has_limits && joint.type != world::JointModel::kContinuous &&
          (value < joint.lower || value > joint.upper)) {
        Fail(w->mark, w->path,
             "found " + Format(value) + ", outside the limits of " + e.key + " [" +
                 Format(joint.lower) + ", " + Format(joint.upper) +
                 "]; expected a value within them");
      }
      s.fixed_joints[e.key] = value;
    }
  }

  // Controller.
  ik::ControllerOptions& c = s.controller;
  const Entry* controller_entry = top.Find("controller");
  const Where controller_where{
      "controller", controller_entry != nullptr ? controller_entry->key_mark : top.mark()};
  const Map ctl = Sub(top, "controller",
                      {"preset",
                       "period",
                       "alpha",
                       "epsilon",
                       "derivatives",
                       "manipulability_rows",
                       "joint_weight",
                       "position_gain",
                       "orientation_gain",
                       "influence_distance",
                       "security_distance",
                       "security_margin",
                       "max_feedback_speed",
                       "max_feedback_rate",
                       "collision_gain",
                       "activation_blend",
                       "max_collision_rows",
                       "manipulability_floor",
                       "floor_gain",
                       "hand_speed_cap",
                       "min_hessian_eigenvalue",
                       "violation_weight",
                       "obstacle_avoidance",
                       "joint_damper",
                       "relaxation",
                       "qp"});
  // The preset first (ik::ControllerOptions::Paper / Reflex); every key below overrides it.
  Enum<std::string>(ctl, "preset", {{"reflex", "reflex"}, {"paper", "paper"}}, &s.preset);
  c = s.preset == "paper" ? ik::ControllerOptions::Paper() : ik::ControllerOptions::Reflex();
  Positive(c.dt, Number(ctl, "period", &c.dt));
  NonNegative(c.alpha, Number(ctl, "alpha", &c.alpha));
  {
    const auto w = Number(ctl, "epsilon", &c.epsilon);
    Check(c.epsilon >= 0.0 && c.epsilon <= 1.0, c.epsilon, w,
          "a number in [0, 1] (0: first order, 1: second order)");
  }
  Enum<ik::DerivativeMethod>(ctl, "derivatives",
                             {{"exact", ik::DerivativeMethod::kExact},
                              {"finite_difference", ik::DerivativeMethod::kFiniteDifference}},
                             &c.derivatives);
  std::string rows_name = "all";
  {
    const std::vector<std::pair<std::string, ik::ManipulabilityRows>> rows = {
        {"all", ik::ManipulabilityRows::kAll},
        {"translation", ik::ManipulabilityRows::kTranslation},
        {"rotation", ik::ManipulabilityRows::kRotation}};
    Enum<ik::ManipulabilityRows>(ctl, "manipulability_rows", rows, &c.manipulability.rows);
    for (const auto& r : rows) {
      if (r.second == c.manipulability.rows) rows_name = r.first;
    }
  }
  Positive(c.joint_weight, Number(ctl, "joint_weight", &c.joint_weight));
  NonNegative(c.position_gain, Number(ctl, "position_gain", &c.position_gain));
  NonNegative(c.orientation_gain, Number(ctl, "orientation_gain", &c.orientation_gain));
  const auto influence_where = Number(ctl, "influence_distance", &c.influence_distance);
  const auto security_where = Number(ctl, "security_distance", &c.security_distance);
  NonNegative(c.security_distance, security_where);
  if (!(c.influence_distance > c.security_distance)) {
    const auto& w = influence_where ? influence_where : security_where;
    if (w) {
      Fail(w->mark, w->path,
           "influence_distance " + Format(c.influence_distance) +
               " is not greater than security_distance " + Format(c.security_distance) +
               "; expected d_i > d_s");
    }
  }
  NonNegative(c.security_margin, Number(ctl, "security_margin", &c.security_margin));
  NonNegative(c.max_feedback_speed, Number(ctl, "max_feedback_speed", &c.max_feedback_speed));
  NonNegative(c.max_feedback_rate, Number(ctl, "max_feedback_rate", &c.max_feedback_rate));
  Positive(c.collision_gain, Number(ctl, "collision_gain", &c.collision_gain));
  {
    const auto w = Number(ctl, "activation_blend", &c.activation_blend);
    Check(c.activation_blend >= 0.0 && c.activation_blend < 1.0, c.activation_blend, w,
          "a number in [0, 1)");
  }
  Integer(ctl, "max_collision_rows", 0, 200, &c.max_collision_rows);
  NonNegative(c.manipulability_floor, Number(ctl, "manipulability_floor", &c.manipulability_floor));
  {
    const auto w = Number(ctl, "floor_gain", &c.floor_gain);
    Check(c.floor_gain > 0.0 && c.floor_gain <= 1.0, c.floor_gain, w, "a number in (0, 1]");
  }
  NonNegative(c.hand_speed_cap, Number(ctl, "hand_speed_cap", &c.hand_speed_cap));
  Positive(c.min_hessian_eigenvalue,
           Number(ctl, "min_hessian_eigenvalue", &c.min_hessian_eigenvalue));
  Positive(c.violation_weight, Number(ctl, "violation_weight", &c.violation_weight));
  Bool(ctl, "obstacle_avoidance", &s.obstacle_avoidance);
  {
    const Map damper =
        Sub(ctl, "joint_damper", {"influence", "security", "gain", "max_acceleration"});
    ik::JointDamperOptions& d = c.joint_damper;
    Positive(d.influence, Number(damper, "influence", &d.influence));
    NonNegative(d.security, Number(damper, "security", &d.security));
    Positive(d.gain, Number(damper, "gain", &d.gain));
    Positive(d.max_acceleration, Number(damper, "max_acceleration", &d.max_acceleration, true));
  }
  bool t_final_given = false;
  {
    const Map relax =
        Sub(ctl, "relaxation",
            {"enabled", "q_high", "q_low", "t_rho", "t_final", "delta_lower", "delta_upper"});
    ik::RelaxationOptions& r = c.relaxation;
    Bool(relax, "enabled", &r.enabled);
    Positive(r.stiffness.q_high, Number(relax, "q_high", &r.stiffness.q_high));
    Positive(r.stiffness.q_low, Number(relax, "q_low", &r.stiffness.q_low));
    Positive(r.stiffness.t_rho, Number(relax, "t_rho", &r.stiffness.t_rho));
    const auto t_final_where = Number(relax, "t_final", &r.stiffness.t_final);
    Positive(r.stiffness.t_final, t_final_where);
    t_final_given = t_final_where.has_value();
    Eigen::VectorXd v;
    bool lower_given = false;
    if (const auto w = Vector(relax, "delta_lower", 6, &v)) {
      lower_given = true;
      if (!(v.array() <= 0.0).all()) {
        Fail(w->mark, w->path, "found a positive bound; expected 6 numbers <= 0");
      }
      r.delta_lower = v;
    }
    if (const auto w = Vector(relax, "delta_upper", 6, &v)) {
      if (!(v.array() >= 0.0).all()) {
        Fail(w->mark, w->path, "found a negative bound; expected 6 numbers >= 0");
      }
      r.delta_upper = v;
      // Symmetric bounds by default: delta_upper alone also sets delta_lower = −delta_upper (so a
      // sweep of the bounds is a sweep of one key).
      if (!lower_given) r.delta_lower = -v;
    }
  }
  {
    const Map qp = Sub(ctl, "qp", {"max_iterations"});
    Integer(qp, "max_iterations", 1, 1000000, &c.qp.max_iterations);
  }

  // Manipulability reference.
  {
    const std::string path =
        ResolveFile(reference_file, reference_where, "stored manipulability reference (YAML)");
    const world::ManipulabilityReference& ref = LoadReference(path, reference_where);
    if (ref.base_link != s.base_link || ref.tip_link != s.tip_link) {
      Fail(reference_where.mark, reference_where.path,
           "the reference is for the chain " + Printable(ref.base_link) + " -> " +
               Printable(ref.tip_link) + " but the robot's chain is " + Printable(s.base_link) +
               " -> " + Printable(s.tip_link) + "; expected a reference for the same chain");
    }
    try {
      s.m_max = ref.Find(rows_name).m_max;
    } catch (const std::exception& e) {
      Fail(reference_where.mark, reference_where.path, e.what());
    }
    c.m_max = s.m_max;
  }

  // Initial state.
  {
    Require(top, "initial", "a mapping with q (the initial joint angles)");
    const Map initial = Sub(top, "initial", {"q", "qdot"});
    Require(initial, "q",
            "a list of " + std::to_string(n) + " joint angles [rad] for " + s.base_link + " -> " +
                s.tip_link);
    std::vector<YAML::Mark> marks;
    const Where qw = *Vector(initial, "q", n, &s.q0, &marks);
    for (int i = 0; i < n; ++i) {
      const ik::JointDescription& j = chain.joints[static_cast<std::size_t>(i)];
      if (s.q0(i) < j.limits.lower || s.q0(i) > j.limits.upper) {
        Fail(marks[static_cast<std::size_t>(i)], qw.path + "[" + std::to_string(i) + "]",
             "found " + Format(s.q0(i)) + ", outside the limits of joint " + j.name + " [" +
                 Format(j.limits.lower) + ", " + Format(j.limits.upper) +
                 "]; expected a value within them");
      }
    }
    marks.clear();
    if (const auto w = Vector(initial, "qdot", n, &s.qdot0, &marks)) {
      for (int i = 0; i < n; ++i) {
        const ik::JointDescription& j = chain.joints[static_cast<std::size_t>(i)];
        if (std::abs(s.qdot0(i)) > j.limits.velocity) {
          Fail(marks[static_cast<std::size_t>(i)], w->path + "[" + std::to_string(i) + "]",
               "found " + Format(s.qdot0(i)) + ", beyond the velocity limit of joint " + j.name +
                   " (" + Format(j.limits.velocity) + " rad/s); expected |qdot| within it");
        }
      }
    }
  }

  // Path.
  {
    const Map path = Sub(top, "path", {"scaling", "waypoints"});
    Enum<engine::TimeScaling>(path, "scaling",
                              {{"linear", engine::TimeScaling::kLinear},
                               {"cubic", engine::TimeScaling::kCubic},
                               {"quintic", engine::TimeScaling::kQuintic}},
                              &s.path.scaling);
    double previous = 0.0;
    for (const Item& item : List(path, "waypoints", "a list of waypoints {time, offset}")) {
      const std::vector<std::string> keys = {"time", "offset", "position", "rotation"};
      const Map wp(*this, item.node, item.where.path, "waypoints", item.where.mark, keys,
                   "a mapping with keys " + Join(keys));
      engine::PathWaypoint waypoint;
      Require(wp, "time", "the arrival time in seconds (a number > 0)");
      const auto tw = Number(wp, "time", &waypoint.time);
      Positive(waypoint.time, tw);
      if (!(waypoint.time > previous)) {
        Fail(tw->mark, tw->path,
             "found " + Format(waypoint.time) + ", not after the previous waypoint's time " +
                 Format(previous) + "; expected strictly increasing times");
      }
      previous = waypoint.time;
      if (wp.Has("offset") && wp.Has("position")) {
        Fail(wp.Find("position")->key_mark, wp.Path("position"),
             "both offset and position are given; expected exactly one of them");
      }
      if (!wp.Has("offset") && !wp.Has("position")) {
        Fail(wp.mark(), wp.Path("offset"),
             "missing; expected exactly one of offset (relative, m) or position (absolute, m)");
      }
      if (wp.Has("offset")) {
        Vec3(wp, "offset", &waypoint.position);
        waypoint.relative = true;
      } else {
        Vec3(wp, "position", &waypoint.position);
        waypoint.relative = false;
      }
      Vec3(wp, "rotation", &waypoint.rotation);
      s.path.waypoints.push_back(waypoint);
    }
  }

  // Relaxation horizon: by default the task ends at the last waypoint.
  if (!t_final_given) {
    c.relaxation.stiffness.t_final =
        s.path.waypoints.empty() ? s.duration : s.path.waypoints.back().time;
  }

  // Obstacles.
  std::vector<std::string> obstacle_names;
  for (const Item& item : List(top, "obstacles", "a list of obstacles {name, radius, motion}")) {
    const std::vector<std::string> keys = {"name", "radius", "color", "motion"};
    const Map ob(*this, item.node, item.where.path, "obstacles", item.where.mark, keys,
                 "a mapping with keys " + Join(keys));
    Require(ob, "name", "a unique obstacle name");
    Require(ob, "radius", "the sphere radius in metres (a number > 0)");
    Require(ob, "motion", "a mapping with type and the parameters of that motion law");
    std::string name;
    const Where name_where = *Text(ob, "name", &name, false);
    if (name.empty()) Fail(name_where.mark, name_where.path, "found ''; expected a non-empty name");
    if (std::find(obstacle_names.begin(), obstacle_names.end(), name) != obstacle_names.end()) {
      Fail(name_where.mark, name_where.path,
           "obstacle '" + Printable(name) + "' is defined twice; expected unique names");
    }
    double radius = 0.0;
    Positive(radius, Number(ob, "radius", &radius));
    Eigen::Vector4d rgba(0.9, 0.2, 0.2, 1.0);
    Eigen::VectorXd color;
    if (const auto w = Vector(ob, "color", -1, &color)) {
      if (color.size() != 3 && color.size() != 4) {
        Fail(w->mark, w->path,
             "found " + std::to_string(color.size()) +
                 " values; expected [r, g, b] or [r, g, b, a] in [0, 1]");
      }
      if (!((color.array() >= 0.0).all() && (color.array() <= 1.0).all())) {
        Fail(w->mark, w->path, "found a component outside [0, 1]; expected values in [0, 1]");
      }
      rgba.head<3>() = color.head<3>();
      rgba(3) = color.size() == 4 ? color(3) : 1.0;
    }

    const Map motion = Sub(ob, "motion", {});
    Require(motion, "type",
            "one of static | constant_velocity | oscillation | circle | waypoints | intruder");
    enum MotionType { kStatic, kConstantVelocity, kOscillation, kCircle, kWaypoints, kIntruder };
    MotionType type = kStatic;
    Enum<MotionType>(motion, "type",
                     {{"static", kStatic},
                      {"constant_velocity", kConstantVelocity},
                      {"oscillation", kOscillation},
                      {"circle", kCircle},
                      {"waypoints", kWaypoints},
                      {"intruder", kIntruder}},
                     &type, false);
    std::unique_ptr<world::MotionLaw> law;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    double a = 0.0, f = 0.0, phase = 0.0, t0 = 0.0;
    const auto allow = [&](const std::vector<std::string>& law_keys, const char* for_type) {
      std::vector<std::string> all = {"type"};
      all.insert(all.end(), law_keys.begin(), law_keys.end());
      motion.CheckAllowed(all, std::string("for motion type ") + for_type);
    };
    const auto need = [&](const std::string& key, const std::string& expected) {
      Require(motion, key, expected);
    };
    switch (type) {
      case kStatic:
        allow({"position"}, "static");
        need("position", "the sphere centre [x, y, z] in metres");
        Vec3(motion, "position", &p);
        law = world::MakeStaticMotion(p);
        break;
      case kConstantVelocity:
        allow({"position", "velocity", "t0"}, "constant_velocity");
        need("position", "the centre at t0 [x, y, z] in metres");
        need("velocity", "the velocity [vx, vy, vz] in m/s");
        Vec3(motion, "position", &p);
        Vec3(motion, "velocity", &v);
        Number(motion, "t0", &t0);
        law = world::MakeConstantVelocityMotion(p, v, t0);
        break;
      case kOscillation:
        allow({"centre", "axis", "amplitude", "frequency", "phase"}, "oscillation");
        need("centre", "the centre [x, y, z] in metres");
        need("axis", "the direction [x, y, z] of the oscillation");
        need("amplitude", "the amplitude in metres");
        need("frequency", "the frequency in Hz (>= 0)");
        Vec3(motion, "centre", &p);
        Vec3(motion, "axis", &v);
        Number(motion, "amplitude", &a);
        NonNegative(f, Number(motion, "frequency", &f));
        Number(motion, "phase", &phase);
        law = world::MakeLinearOscillation(p, v, a, f, phase);
        break;
      case kCircle:
        allow({"centre", "normal", "radius", "frequency", "phase"}, "circle");
        need("centre", "the circle centre [x, y, z] in metres");
        need("normal", "the normal [x, y, z] of the circle's plane");
        need("radius", "the circle radius in metres (>= 0)");
        need("frequency", "the frequency in Hz (>= 0)");
        Vec3(motion, "centre", &p);
        Vec3(motion, "normal", &v);
        NonNegative(a, Number(motion, "radius", &a));
        NonNegative(f, Number(motion, "frequency", &f));
        Number(motion, "phase", &phase);
        law = world::MakeCircularMotion(p, v, a, f, phase);
        break;
      case kWaypoints: {
        allow({"interpolation", "times", "positions"}, "waypoints");
        need("times", "a list of strictly increasing times in seconds");
        need("positions", "a list of positions [x, y, z] in metres, one per time");
        world::WaypointInterpolation interpolation = world::WaypointInterpolation::kPiecewiseLinear;
        Enum<world::WaypointInterpolation>(
            motion, "interpolation",
            {{"linear", world::WaypointInterpolation::kPiecewiseLinear},
             {"catmull_rom", world::WaypointInterpolation::kCatmullRom}},
            &interpolation);
        Eigen::VectorXd times;
        const Where times_where = *Vector(motion, "times", -1, &times);
        Where pw;
        const auto positions_node =
            Leaf(motion, "positions",
                 LeafSpec{Shape::kMatrix, false, true, "a list of positions [x, y, z]"}, &pw);
        std::vector<Eigen::Vector3d> positions = ToPositions(*positions_node, pw);
        if (positions.size() != static_cast<std::size_t>(times.size())) {
          Fail(pw.mark, pw.path,
               "found " + std::to_string(positions.size()) + " positions for " +
                   std::to_string(times.size()) + " times (" + times_where.path +
                   "); expected one position per time");
        }
        law = world::MakeWaypointMotion(
            std::vector<double>(times.data(), times.data() + times.size()), std::move(positions),
            interpolation);
        break;
      }
      case kIntruder: {
        allow({"position", "target", "speed", "t0"}, "intruder");
        need("position", "the centre at t0 [x, y, z] in metres");
        need("target", "the name of the robot link it heads for");
        need("speed", "the speed in m/s (>= 0)");
        Vec3(motion, "position", &p);
        std::string target;
        const Where target_where = *Text(motion, "target", &target);
        CheckLink(model, target, target_where);
        NonNegative(a, Number(motion, "speed", &a));
        Number(motion, "t0", &t0);
        law = world::MakeIntruderMotion(p, target, a, t0);
        break;
      }
    }
    try {
      s.obstacles.emplace_back(name, radius, std::move(law), rgba);
    } catch (const std::exception& e) {
      Fail(item.where.mark, item.where.path,
           std::string(e.what()) + "; expected valid parameters for this motion law");
    }
    obstacle_names.push_back(name);
  }

  // Faults.
  for (const Item& item : List(top, "faults", "a list of faults {type, time, ...}")) {
    const std::vector<std::string> keys = {"type", "time", "ticks", "obstacle", "offset"};
    const Map fm(*this, item.node, item.where.path, "faults", item.where.mark, keys,
                 "a mapping with keys " + Join(keys));
    using Kind = engine::FaultSpec::Kind;
    engine::FaultSpec fault;
    Require(fm, "type",
            "one of nan_measurement | frozen_sensor | qp_iteration_limit | obstacle_jump");
    Enum<Kind>(fm, "type",
               {{"nan_measurement", Kind::kNonFiniteMeasurement},
                {"frozen_sensor", Kind::kFrozenSensor},
                {"qp_iteration_limit", Kind::kQpIterationLimit},
                {"obstacle_jump", Kind::kObstacleJump}},
               &fault.kind, false);
    NonNegative(fault.time, Number(fm, "time", &fault.time));
    const bool jump = fault.kind == Kind::kObstacleJump;
    if (jump) {
      if (fm.Has("ticks")) {
        Fail(fm.Find("ticks")->key_mark, fm.Path("ticks"),
             "not used by obstacle_jump; expected only type, time, obstacle and offset");
      }
      Require(fm, "obstacle", "the name of the obstacle that jumps");
      Require(fm, "offset", "the displacement [x, y, z] in metres");
      std::string obstacle;
      const Where ow = *Text(fm, "obstacle", &obstacle, false);
      const auto found = std::find(obstacle_names.begin(), obstacle_names.end(), obstacle);
      if (found == obstacle_names.end()) {
        Fail(ow.mark, ow.path,
             "found '" + Printable(obstacle) + "', which is not an obstacle of this scenario" +
                 Suggestion(obstacle, obstacle_names) + "; expected one of the obstacles' names");
      }
      fault.obstacle = static_cast<int>(found - obstacle_names.begin());
      Vec3(fm, "offset", &fault.offset);
    } else {
      for (const char* key : {"obstacle", "offset"}) {
        if (fm.Has(key)) {
          Fail(fm.Find(key)->key_mark, fm.Path(key),
               "only used by obstacle_jump; expected type, time and ticks here");
        }
      }
      Integer(fm, "ticks", 1, 1000000, &fault.ticks);
    }
    s.faults.push_back(fault);
  }

  // Plant.
  {
    const Map plant = Sub(top, "plant",
                          {"type", "servo", "servo_time_constant", "relative_tolerance",
                           "absolute_tolerance", "max_steps", "samples_per_step", "joint_losses",
                           "clip_to_effort_limits", "spring_damping_ratio"});
    const auto type_where =
        Enum<engine::PlantKind>(plant, "type",
                                {{"kinematic", engine::PlantKind::kKinematic},
                                 {"rigid", engine::PlantKind::kRigid},
                                 {"series_elastic", engine::PlantKind::kSeriesElastic}},
                                &s.plant);
    engine::DynamicPlantOptions& o = s.plant_options;
    const auto servo_where = Enum<engine::ServoMode>(
        plant, "servo",
        {{"gravity_compensated_pd", engine::ServoMode::kGravityCompensatedPd},
         {"computed_torque", engine::ServoMode::kComputedTorque},
         {"zero_torque", engine::ServoMode::kZeroTorque}},
        &o.servo);
    if (s.plant == engine::PlantKind::kSeriesElastic &&
        o.servo == engine::ServoMode::kComputedTorque) {
      const Where w = servo_where ? *servo_where : *type_where;
      Fail(w.mark, w.path,
           "computed_torque is not supported by the series_elastic plant; expected "
           "gravity_compensated_pd or zero_torque");
    }
    Positive(o.servo_time_constant, Number(plant, "servo_time_constant", &o.servo_time_constant));
    Positive(o.cvode.relative_tolerance,
             Number(plant, "relative_tolerance", &o.cvode.relative_tolerance));
    Positive(o.cvode.absolute_tolerance,
             Number(plant, "absolute_tolerance", &o.cvode.absolute_tolerance));
    Integer(plant, "max_steps", 1, 100000000, &o.cvode.max_steps);
    Integer(plant, "samples_per_step", 1, engine::kMaxStepSamples, &o.num_step_samples);
    Bool(plant, "joint_losses", &o.joint_losses);
    Bool(plant, "clip_to_effort_limits", &o.clip_to_effort_limits);
    Positive(s.series_elastic.spring_damping_ratio,
             Number(plant, "spring_damping_ratio", &s.series_elastic.spring_damping_ratio));
  }

  Integer(top, "safety_substeps", engine::kMinSafetySubsteps, engine::kMaxSafetySubsteps,
          &s.safety_substeps);

  // Output.
  {
    const Map out = Sub(top, "output",
                        {"key_frames", "frame_times", "film_strip", "video", "video_fps", "camera",
                         "width", "height", "shells"});
    engine::OutputSpec& o = s.output;
    Bool(out, "key_frames", &o.key_frames);
    Eigen::VectorXd times;
    std::vector<YAML::Mark> marks;
    if (const auto w = Vector(out, "frame_times", -1, &times, &marks)) {
      for (Eigen::Index i = 0; i < times.size(); ++i) {
        if (times(i) < 0.0 || times(i) > s.duration) {
          Fail(marks[static_cast<std::size_t>(i)], w->path + "[" + std::to_string(i) + "]",
               "found " + Format(times(i)) +
                   "; expected a time in [0, duration = " + Format(s.duration) + "]");
        }
      }
      o.frame_times.assign(times.data(), times.data() + times.size());
    }
    Integer(out, "film_strip", 0, 1000, &o.film_strip);
    {
      std::string video;
      if (const auto w = Text(out, "video", &video, false)) {
        if (video == "auto") {
          o.video = engine::OutputSpec::Video::kAuto;
        } else if (video == "true" || video == "True" || video == "TRUE") {
          o.video = engine::OutputSpec::Video::kOn;
        } else if (video == "false" || video == "False" || video == "FALSE") {
          o.video = engine::OutputSpec::Video::kOff;
        } else {
          Fail(w->mark, w->path,
               "found '" + Printable(video) + "'" + Suggestion(video, {"auto", "true", "false"}) +
                   "; expected auto (a video when an obstacle moves), true or false");
        }
      }
    }
    {
      const auto w = Number(out, "video_fps", &o.video_fps);
      Check(o.video_fps > 0.0 && o.video_fps <= 1000.0, o.video_fps, w,
            "a frame rate in (0, 1000] frames/s (to switch the video off, write video: false)");
    }
    const auto camera_where = Text(out, "camera", &o.camera);
    if (camera_where && o.camera != "front" && o.camera != "side" && o.camera != "top" &&
        o.camera != "three_quarter") {
      Fail(camera_where->mark, camera_where->path,
           "found '" + Printable(o.camera) + "'" +
               Suggestion(o.camera, {"front", "side", "top", "three_quarter"}) +
               "; expected one of front | side | top | three_quarter");
    }
    Integer(out, "width", 1, 4096, &o.width);
    Integer(out, "height", 1, 4096, &o.height);
    Bool(out, "shells", &o.show_shells);
  }

  // The controller as a whole.
  std::string error;
  if (!c.IsValid(n, &error)) {
    const std::string from = "controller.dt";
    const auto at = error.find(from);
    if (at != std::string::npos) error.replace(at, from.size(), "controller.period");
    Fail(controller_where.mark, controller_where.path,
         error + "; expected controller options that satisfy this");
  }

  // Every limit the Simulator will check (engine/limits.h), by the Simulator's own code: a
  // scenario that loads, runs.
  try {
    engine::Simulator::Check(s);
  } catch (const engine::ScenarioError& e) {
    Fail(MarkFor(e.key()), e.key(), e.message());
  }
  return s;
}

std::vector<std::string> Loader::RunNames() const {
  std::vector<std::string> labels;
  for (const auto& p : sweeps_) {
    int same = 0;
    for (const auto& q : sweeps_) same += q.leaf == p.leaf ? 1 : 0;
    std::string label = p.leaf;
    if (same > 1) {
      label.clear();
      for (const char ch : p.path) {
        if (ch == '[') {
          label += '.';
        } else if (ch != ']') {
          label += ch;
        }
      }
      label = SafeName(label);
    } else if (p.leaf == "enabled" && !p.parent.empty()) {
      label = p.parent;
    }
    labels.push_back(label);
  }
  return labels;
}

std::vector<Scenario> Loader::Load(const std::string& text) {
  if (text.size() > kMaxTextBytes) {
    Fail(YAML::Mark(), "",
         "the file has " + std::to_string(text.size()) + " bytes; expected at most " +
             std::to_string(kMaxTextBytes));
  }
  int line = 0;
  int column = 0;
  if (!NestingWithinLimits(text, &line, &column)) {
    throw InputError(source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
                     ": error: the YAML nests too deeply; expected at most " +
                     std::to_string(kMaxFlowDepth) + " nested brackets and block content within " +
                     std::to_string(kMaxBlockColumn) + " columns");
  }
  if (!RootStartsWithAKey(text, &line, &column)) {
    throw InputError(source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
                     ": error: the document does not start with a key in the first column; "
                     "expected a block mapping of scenario keys (name:, robot:, ...) at the top "
                     "level, not indented");
  }
  if (!NoLineStartsWithAComma(text, &line, &column)) {
    throw InputError(source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
                     ": error: a line starts with ',' outside brackets; expected a key, a list "
                     "item or a value (write lists as [a, b] on one line or with '- ' items)");
  }
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    Fail(e.mark, "", "YAML syntax error: " + e.msg + "; expected valid YAML");
  }
  if (documents.empty() || documents.front().IsNull()) {
    Fail(YAML::Mark(), "",
         "the file is empty; expected a mapping with at least robot, initial and duration");
  }
  if (documents.size() > 1) {
    Fail(MarkOr(documents[1], YAML::Mark()), "",
         "found a second YAML document; expected one scenario per file");
  }
  const YAML::Node root(documents.front());
  if (!root.IsMap()) {
    Fail(MarkOr(root, YAML::Mark()), "",
         "found " + Describe(root) +
             " at the top level; expected a mapping with at least robot, initial and duration");
  }

  collecting_ = true;
  Scenario first = Build(root);
  collecting_ = false;
  if (sweeps_.empty()) {
    first.run = "default";
    std::vector<Scenario> single;
    single.push_back(std::move(first));
    return single;
  }
  std::stable_sort(sweeps_.begin(), sweeps_.end(), [](const SweepPoint& a, const SweepPoint& b) {
    return a.mark.pos < b.mark.pos;
  });

  // The index of every sweep in every run.
  std::vector<std::vector<int>> runs;
  if (zip_) {
    const SweepPoint& lead = sweeps_.front();
    for (const auto& p : sweeps_) {
      if (p.count != lead.count) {
        const SweepPoint& shorter = p.count < lead.count ? p : lead;
        const SweepPoint& longer = p.count < lead.count ? lead : p;
        Fail(shorter.mark, shorter.path,
             "this sweep has " + std::to_string(shorter.count) + " values but " + longer.path +
                 " (line " + std::to_string(longer.mark.line + 1) + ") has " +
                 std::to_string(longer.count) +
                 "; expected lists of the same length with sweep: zip");
      }
    }
    for (int i = 0; i < lead.count; ++i) runs.emplace_back(sweeps_.size(), i);
  } else {
    long long total = 1;
    for (const auto& p : sweeps_) {
      total *= p.count;
      if (total > kMaxRuns) {
        Fail(p.mark, p.path,
             "this sweep of " + std::to_string(p.count) + " values brings the product to more " +
                 "than " + std::to_string(kMaxRuns) + " runs; expected at most " +
                 std::to_string(kMaxRuns) + " (or use sweep: zip)");
      }
    }
    std::vector<int> index(sweeps_.size(), 0);
    for (long long r = 0; r < total; ++r) {
      runs.push_back(index);
      for (std::size_t k = sweeps_.size(); k-- > 0;) {
        if (++index[k] < sweeps_[k].count) break;
        index[k] = 0;
      }
    }
  }

  const std::vector<std::string> labels = RunNames();
  std::vector<Scenario> scenarios;
  std::set<std::string> used;
  for (const auto& indices : runs) {
    std::string name;
    selection_.clear();
    for (std::size_t k = 0; k < sweeps_.size(); ++k) {
      const SweepPoint& p = sweeps_[k];
      const std::string& value = p.values[static_cast<std::size_t>(indices[k])];
      if (!name.empty()) name += '-';
      name += labels[k] + "_" + value;
      selection_[p.path] = indices[k];
    }
    // Sanitising could map two values to one name: keep names unique.
    std::string unique = name;
    for (int suffix = 2; !used.insert(unique).second; ++suffix) {
      unique = name + "_" + std::to_string(suffix);
    }
    run_name_ = unique;
    Scenario s = Build(root);
    s.run = unique;
    scenarios.push_back(std::move(s));
  }
  run_name_.clear();
  return scenarios;
}

std::vector<Scenario> Guarded(Loader* loader, const std::string& source, const std::string& text) {
  try {
    return loader->Load(text);
  } catch (const InputError&) {
    throw;
  } catch (const ModelError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    const int column = e.mark.is_null() ? 1 : e.mark.column + 1;
    throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                     ": error: " + e.msg);
  } catch (const std::exception& e) {
    throw InputError(source + ": error: " + e.what());
  }
}

}  // namespace

std::vector<engine::Scenario> LoadScenarioFromString(const std::string& text,
                                                     const std::string& source_name,
                                                     const std::string& base_dir) {
  Loader loader(source_name, base_dir);
  return Guarded(&loader, source_name, text);
}

std::vector<engine::Scenario> LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path + ": error: cannot read the scenario file (it does not exist or is " +
                     "not a regular file); expected the path of a scenario YAML file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": error: cannot open the scenario file for reading");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxTextBytes) break;  // Load() reports the size.
  }
  std::string base_dir = fs::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  return LoadScenarioFromString(text, path, base_dir);
}

}  // namespace reflex::scenario
