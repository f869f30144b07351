#pragma once

/// @file
/// Helpers shared by the readers of a scenario file's `report:` section (claims.cc: claims and
/// the Pareto plot; paper_figures.cc: the paper's figures): where a node is, a required text, a
/// mapping's allowed keys and a list of mappings.

#include <initializer_list>
#include <string>

#include <yaml-cpp/yaml.h>

#include "ik/errors.h"

namespace reflex::scenarios {

/// "FILE:LINE:COL" of a node (yaml-cpp counts from 0), or FILE alone when the node has no mark.
inline std::string ReportPlace(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line < 0 ? file
                    : file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

/// The non-empty text at map[key]; `path` names the map in the message ("report.claims[0]").
/// @throws reflex::InputError at the value's place (or the map's when the key is missing).
inline std::string ReportText(const std::string& file, const YAML::Node& map, const char* key,
                              const std::string& path) {
  const YAML::Node v = map[key];
  if (!v || !v.IsScalar() || v.Scalar().empty()) {
    throw InputError(ReportPlace(file, v ? v : map) + ": error: " + path + "." + key +
                     ": expected a text, e.g. " + key + ": \"...\"");
  }
  return v.Scalar();
}

/// "a, b, c" from `keys`.
inline std::string ReportKeyList(std::initializer_list<const char*> keys) {
  std::string out;
  for (const char* k : keys) out += (out.empty() ? "" : ", ") + std::string(k);
  return out;
}

/// "a, b, c" from the `name` of each entry of a registry (claim computations, figure drawings).
template <typename Registry>
std::string ReportNamesOf(const Registry& registry) {
  std::string out;
  for (const auto& entry : registry) out += (out.empty() ? "" : ", ") + std::string(entry.name);
  return out;
}

/// Checks that every key of the mapping `map` (named `path`) is one of `keys`.
/// @throws reflex::InputError at the first other key, listing the allowed ones.
inline void CheckReportKeys(const std::string& file, const YAML::Node& map, const std::string& path,
                            std::initializer_list<const char*> keys) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    bool known = false;
    for (const char* k : keys) known = known || key == k;
    if (!known) {
      throw InputError(ReportPlace(file, kv.first) + ": error: " + path + "." + key +
                       ": unknown key (expected " + ReportKeyList(keys) + ")");
    }
  }
}

/// Calls visit(entry, "PATH[i]") for each entry of the list `list` (named `path`), each checked
/// to be a mapping whose keys are among `keys`. `list_expected` and `entry_expected` say, in the
/// messages, what the list and an entry should be ("a list of claims", "{value, label}").
/// @throws reflex::InputError at the list, the entry or the key that is not as expected.
template <typename Visit>
void ForEachReportEntry(const std::string& file, const YAML::Node& list, const std::string& path,
                        const std::string& list_expected, const std::string& entry_expected,
                        std::initializer_list<const char*> keys, Visit visit) {
  if (!list.IsSequence()) {
    throw InputError(ReportPlace(file, list) + ": error: " + path + ": expected " + list_expected);
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node entry = list[i];
    const std::string where = path + "[" + std::to_string(i) + "]";
    if (!entry.IsMap()) {
      throw InputError(ReportPlace(file, entry) + ": error: " + where + ": expected " +
                       entry_expected);
    }
    CheckReportKeys(file, entry, where, keys);
    visit(entry, where);
  }
}

}  // namespace reflex::scenarios
