#pragma once

/// @file
/// The scenario loader's YAML reader (internal to scenarios/scenario_loader.cc and the section
/// readers of scenarios/loader/): a parsed file's mappings with the position of every key and
/// value (yaml-cpp's Mark), typed reads that fail as `FILE:LINE:COL: error: KEY.PATH: found …;
/// expected …`, the bounds on hostile input, and the collection of swept values (a list where a
/// scalar or vector is expected) for scenarios/loader/sweeps.h.

#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "world/robot_model.h"

namespace reflex::scenarios::loader {

// Guards against hostile input (the loader is fuzzed).
inline constexpr std::size_t kMaxTextBytes = std::size_t{4} << 20;
inline constexpr std::size_t kMaxListLength = 10000;
// Values read over all the runs of one file: aliases can make a short file name the same long
// list many times over, so the lists' own caps are not enough.
inline constexpr std::size_t kMaxValuesRead = 1000000;
inline constexpr int kMaxFlowDepth = 100;
inline constexpr std::size_t kMaxBlockColumn = 400;
/// The largest number of runs one scenario file may expand into (scenario_loader.h: kMaxRuns).
inline constexpr int kMaxSweepRuns = 256;

enum class NumberParse { kOk, kNan, kInf, kNotANumber, kOutOfRange };
/// A YAML 1.2 core-schema float ([-+]?(.digits|digits[.digits])([eE][-+]?digits)?, .inf, .nan).
NumberParse ParseNumber(const std::string& s, double* out);
NumberParse ParseInteger(const std::string& s, long long* out);

std::string Printable(const std::string& s);
std::string Format(double v);
std::string Join(const std::vector<std::string>& items, const char* separator = ", ");
/// " (did you mean 'x'?)" for the candidate nearest to `word`, if it is near enough.
std::string Suggestion(const std::string& word, const std::vector<std::string>& candidates);
/// A run-name part made filesystem-safe.
std::string SafeName(const std::string& s);
bool IsValidName(const std::string& s);
std::string DefaultName(const std::string& source_name);
bool IsQuoted(const YAML::Node& n);
std::string Describe(const YAML::Node& n);
YAML::Mark MarkOr(const YAML::Node& node, const YAML::Mark& fallback);

/// The checks on the text before yaml-cpp parses it (nesting depth, hangs of yaml-cpp 0.7): each
/// sets *line, *column (0-based) of the first offence.
bool NestingWithinLimits(const std::string& text, int* line, int* column);
bool RootStartsWithAKey(const std::string& text, int* line, int* column);
bool NoLineStartsWithAComma(const std::string& text, int* line, int* column);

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

class Reader;

/// A mapping of the file, checked for duplicate and (optionally) unknown keys.
class Map {
 public:
  /// @param allowed keys allowed here; empty: any key (CheckAllowed may be called later).
  Map(const Reader& reader, const YAML::Node& node, std::string path, std::string name,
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
  const Reader& reader_;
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

/// Typed reads of one file's values, each failing at the value's position. One Reader reads
/// every run of a file: while `collecting` it records the sweeps it meets; `Select` picks the
/// value of each sweep for the run being built.
class Reader {
 public:
  Reader(std::string source, std::string base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  const std::string& source() const { return source_; }

  [[noreturn]] void Fail(const YAML::Mark& mark, const std::string& path,
                         const std::string& what) const;

  void Require(const Map& map, const std::string& key, const std::string& expected) const {
    if (!map.Has(key)) {
      Fail(map.mark(), map.Path(key), "missing required key; expected " + expected);
    }
  }
  // The value node of `key` (one value of a sweep), or nothing if absent.
  std::optional<YAML::Node> Leaf(const Map& map, const std::string& key, const LeafSpec& spec,
                                 Where* where);

  double ToNumber(const YAML::Node& n, const Where& w, const std::string& expected,
                  bool allow_inf) const;
  long long ToInteger(const YAML::Node& n, const Where& w, long long lo, long long hi) const;
  bool ToBool(const YAML::Node& n, const Where& w) const;
  std::string ToText(const YAML::Node& n, const Where& w, const std::string& expected) const;
  Eigen::VectorXd ToVector(const YAML::Node& n, const Where& w, int size,
                           const std::string& expected, std::vector<YAML::Mark>* marks) const;
  std::vector<Eigen::Vector3d> ToPositions(const YAML::Node& n, const Where& w) const;

  std::optional<Where> Number(const Map& m, const std::string& key, double* out,
                              bool allow_inf = false);
  template <typename Int>
  std::optional<Where> Integer(const Map& m, const std::string& key, long long lo, long long hi,
                               Int* out) {
    Where w;
    const auto n = Leaf(m, key, LeafSpec{Shape::kScalar, false, true, "an integer"}, &w);
    if (!n) return std::nullopt;
    *out = static_cast<Int>(ToInteger(*n, w, lo, hi));
    return w;
  }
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
  void CheckLink(const world::RobotModel& model, const std::string& link, const Where& w) const;

  // Counts one value against kMaxValuesRead.
  void CountValue(const Where& w) const {
    if (++values_read_ > kMaxValuesRead) {
      Fail(w.mark, w.path,
           "the file expands to more than " + std::to_string(kMaxValuesRead) +
               " values (through aliases or sweeps); expected a smaller scenario");
    }
  }

  /// Where each key path of the run being built was read (for engine::ScenarioError's key).
  void NoteMark(const std::string& path, const YAML::Mark& mark) const { marks_[path] = mark; }
  void ClearMarks() { marks_.clear(); }
  /// The mark of `key`, or of its nearest enclosing key that was read, or of the file's start.
  YAML::Mark MarkFor(std::string key) const;

  // Sweeps.
  void set_collecting(bool on) { collecting_ = on; }
  const std::vector<SweepPoint>& sweeps() const { return sweeps_; }
  std::vector<SweepPoint>& mutable_sweeps() { return sweeps_; }
  /// The value of each swept path (by index) for the next Build; empty: the first values.
  void Select(std::map<std::string, int> selection, std::string run_name) {
    selection_ = std::move(selection);
    run_name_ = std::move(run_name);
  }

 private:
  void RecordSweep(const YAML::Node& list, const Map& map, const std::string& key,
                   const LeafSpec& spec, const Where& where);

  std::string source_;
  std::string base_dir_;
  bool collecting_ = false;
  std::vector<SweepPoint> sweeps_;
  std::set<std::string> swept_paths_;
  std::map<std::string, int> selection_;
  mutable std::map<std::string, YAML::Mark> marks_;
  std::string run_name_;
  mutable std::size_t values_read_ = 0;
};

template <typename E>
std::optional<Where> Reader::Enum(const Map& m, const std::string& key,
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

}  // namespace reflex::scenarios::loader
