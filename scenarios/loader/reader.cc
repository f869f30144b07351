#include "scenarios/loader/reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>

#include "ik/errors.h"

namespace reflex::scenarios::loader {

namespace fs = std::filesystem;

namespace {

// YAML 1.2 (core schema) spellings of the non-finite floats.
bool IsInfText(const std::string& s) { return s == ".inf" || s == ".Inf" || s == ".INF"; }
bool IsNanText(const std::string& s) { return s == ".nan" || s == ".NaN" || s == ".NAN"; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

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

std::string Join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

namespace {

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

}  // namespace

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
namespace {

bool IsKeyStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace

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

Map::Map(const Reader& reader, const YAML::Node& node, std::string path, std::string name,
         const YAML::Mark& mark, const std::vector<std::string>& allowed,
         const std::string& expected)
    : reader_(reader), path_(std::move(path)), name_(std::move(name)), mark_(MarkOr(node, mark)) {
  if (!node.IsDefined() || node.IsNull()) return;  // An empty section.
  if (!node.IsMap()) {
    reader_.Fail(mark_, path_, "found " + Describe(node) + "; expected " + expected);
  }
  if (node.size() > kMaxListLength) {
    reader_.Fail(mark_, path_,
                 "found a mapping of " + std::to_string(node.size()) + " keys; expected at most " +
                     std::to_string(kMaxListLength));
  }
  std::map<std::string, YAML::Mark> seen;
  for (const auto& kv : node) {
    const YAML::Node key_node(kv.first);
    const YAML::Mark key_mark = MarkOr(key_node, mark_);
    if (!key_node.IsScalar()) {
      reader_.Fail(key_mark, path_,
                   "found a key that is " + Describe(key_node) + "; expected a plain key name");
    }
    const std::string key = key_node.Scalar();
    const auto [it, inserted] = seen.emplace(key, key_mark);
    if (!inserted) {
      reader_.Fail(key_mark, Path(key),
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
      reader_.Fail(e.key_mark, Path(e.key),
                   "unknown key '" + Printable(e.key) + "'" + Suggestion(e.key, allowed) +
                       "; expected one of " + Join(allowed) + " " + where);
    }
  }
}

void Reader::Fail(const YAML::Mark& mark, const std::string& path, const std::string& what) const {
  const int line = mark.is_null() ? 1 : mark.line + 1;
  const int column = mark.is_null() ? 1 : mark.column + 1;
  std::string message = source_ + ":" + std::to_string(line) + ":" + std::to_string(column) +
                        ": error: " + (path.empty() ? std::string() : path + ": ") + what;
  if (!run_name_.empty()) message += " [run " + run_name_ + "]";
  throw InputError(message);
}

namespace {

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

}  // namespace

void Reader::RecordSweep(const YAML::Node& list, const Map& map, const std::string& key,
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

std::optional<YAML::Node> Reader::Leaf(const Map& map, const std::string& key, const LeafSpec& spec,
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
  if (size > static_cast<std::size_t>(kMaxSweepRuns)) {
    Fail(where->mark, where->path,
         "found a sweep of " + std::to_string(size) + " values; expected at most " +
             std::to_string(kMaxSweepRuns) + " runs per file");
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

double Reader::ToNumber(const YAML::Node& n, const Where& w, const std::string& expected,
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

long long Reader::ToInteger(const YAML::Node& n, const Where& w, long long lo, long long hi) const {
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

bool Reader::ToBool(const YAML::Node& n, const Where& w) const {
  CountValue(w);
  if (n.IsScalar() && !IsQuoted(n)) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  Fail(w.mark, w.path, "found " + Describe(n) + "; expected true or false");
}

std::string Reader::ToText(const YAML::Node& n, const Where& w, const std::string& expected) const {
  CountValue(w);
  if (!n.IsScalar()) Fail(w.mark, w.path, "found " + Describe(n) + "; expected " + expected);
  return n.Scalar();
}

Eigen::VectorXd Reader::ToVector(const YAML::Node& n, const Where& w, int size,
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

std::vector<Eigen::Vector3d> Reader::ToPositions(const YAML::Node& n, const Where& w) const {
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

std::optional<Where> Reader::Number(const Map& m, const std::string& key, double* out,
                                    bool allow_inf) {
  Where w;
  const std::string expected = allow_inf ? "a number (or .inf)" : "a number";
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, true, expected}, &w);
  if (!n) return std::nullopt;
  *out = ToNumber(*n, w, expected, allow_inf);
  return w;
}

std::optional<Where> Reader::Bool(const Map& m, const std::string& key, bool* out) {
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, true, true, "true or false"}, &w);
  if (!n) return std::nullopt;
  *out = ToBool(*n, w);
  return w;
}

std::optional<Where> Reader::Text(const Map& m, const std::string& key, std::string* out,
                                  bool sweepable) {
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, sweepable, "a string"}, &w);
  if (!n) return std::nullopt;
  *out = ToText(*n, w, "a string");
  return w;
}

std::optional<Where> Reader::Vector(const Map& m, const std::string& key, int size,
                                    Eigen::VectorXd* out, std::vector<YAML::Mark>* marks) {
  const std::string expected =
      size >= 0 ? "a list of " + std::to_string(size) + " numbers" : "a list of numbers";
  Where w;
  const auto n = Leaf(m, key, LeafSpec{Shape::kVector, false, true, expected}, &w);
  if (!n) return std::nullopt;
  *out = ToVector(*n, w, size, expected, marks);
  return w;
}

std::optional<Where> Reader::Vec3(const Map& m, const std::string& key, Eigen::Vector3d* out) {
  Eigen::VectorXd v;
  const auto w = Vector(m, key, 3, &v);
  if (w) *out = v;
  return w;
}

std::vector<Item> Reader::List(const Map& m, const std::string& key,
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

Map Reader::Sub(const Map& m, const std::string& key,
                const std::vector<std::string>& allowed) const {
  const Entry* e = m.Find(key);
  const std::string expected =
      allowed.empty() ? std::string("a mapping") : "a mapping with keys " + Join(allowed);
  if (e == nullptr) return Map(*this, YAML::Node(), m.Path(key), key, m.mark(), allowed, expected);
  marks_[m.Path(key)] = MarkOr(e->value, e->key_mark);
  return Map(*this, e->value, m.Path(key), key, MarkOr(e->value, e->key_mark), allowed, expected);
}

std::string Reader::ResolveFile(const std::string& file, const Where& w,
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

void Reader::CheckLink(const world::RobotModel& model, const std::string& link,
                       const Where& w) const {
  if (model.FindLink(link) >= 0) return;
  std::vector<std::string> names;
  for (const auto& l : model.links) names.push_back(l.name);
  Fail(w.mark, w.path,
       "found '" + Printable(link) + "', which is not a link of the URDF" +
           Suggestion(link, names) + "; expected a link name of " + Printable(model.source));
}

YAML::Mark Reader::MarkFor(std::string key) const {
  while (!key.empty()) {
    const auto it = marks_.find(key);
    if (it != marks_.end()) return it->second;
    const std::size_t cut = key.find_last_of(".[");
    key = cut == std::string::npos ? std::string() : key.substr(0, cut);
  }
  return YAML::Mark();
}

}  // namespace reflex::scenarios::loader
