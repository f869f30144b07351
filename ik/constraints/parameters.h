#pragma once

/// @file
/// The parameters of the optional constraint kinds, declared by each kind in its own .cc file
/// (ConstraintKind::parameters, ik/constraints/constraint_block.h) and held by
/// ik::ControllerOptions::parameters. A parameter has a key (the scenario file's key under
/// `controller:`), a default, a range, a unit and a doc string; ControllerOptions::IsValid checks
/// every registered parameter against its range, the scenario loader reads and the writer writes
/// every registered key. Read at set-up only (the kind's Make… function copies its values into
/// its block), never on the control tick.

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace reflex::ik::constraints {

/// One parameter of a constraint kind. Values are finite numbers in [min, max] (or the open ends
/// when !min_inclusive / !max_inclusive; ±infinity: no bound on that side).
struct ParameterSchema {
  const char* key = "";   ///< The scenario key under `controller:` (and SetParameter's name).
  double fallback = 0.0;  ///< The default.
  double min = -std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  double max = std::numeric_limits<double>::infinity();
  bool max_inclusive = true;
  const char* unit = "";  ///< E.g. "m/s"; "" for a pure number.
  const char* off = "";   ///< What 0 means, e.g. "no cap" ("": 0 is an ordinary value).
  const char* doc = "";   ///< One sentence: what it is.

  /// Whether v is a finite number within the range.
  bool Accepts(double v) const;
  /// The range as a message's "expected …" text, e.g. "a number >= 0 m/s (0: no cap)",
  /// "a number in (0, 1]".
  std::string Expected() const;
};

/// The values set for kind parameters, by key (sorted). A key not set has its schema's default.
/// Copying or reading it does not allocate when nothing was set; set-up only otherwise.
class ConstraintParameters {
 public:
  /// Sets `key` to `value` (a key not registered is kept, and refused by
  /// ControllerOptions::IsValid naming it).
  void Set(const std::string& key, double value);
  /// The value set for `key`, or nullptr.
  const double* Find(const std::string& key) const;
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }

 private:
  std::vector<std::pair<std::string, double>> values_;
};

/// Every registered parameter, kind after kind in the registry's order
/// (ik/constraints/registry.cc).
const std::vector<const ParameterSchema*>& RegisteredParameters();
/// The registered parameter `key`, or nullptr.
const ParameterSchema* FindParameter(const std::string& key);

}  // namespace reflex::ik::constraints
