#pragma once

/// @file
/// Helpers shared by the readers of a scenario file's `report:` section (claims.cc: claims and
/// the Pareto plot; paper_figures.cc: the paper's figures): where a node is, and a required text.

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

}  // namespace reflex::scenarios
