#pragma once

/// @file
/// Measured values in scenario descriptions. A description (the `description:` key of a scenario
/// file, shown in the report) must not state a result that the runs could contradict, so a
/// figure measured on the runs is written as a placeholder that the report fills from the
/// records:
///
///     {{KEY@RUN}}             a figure of run RUN of the same scenario file ("alpha_0")
///     {{KEY@SCENARIO/RUN}}    a figure of a run of another scenario file
///     {{KEY}}                 a figure of the scenario's path (KEY is path-level, see below)
///
/// e.g. "m/m_max falls from {{start_m@preset_paper-alpha_0}} to {{min_m@preset_paper-alpha_0}}
/// at t = {{t_min_m@preset_paper-alpha_0}} s". The keys and their units are DescriptionKeys();
/// the loader refuses an unknown key or a malformed placeholder (FILE:LINE:COL), and the report
/// shows a placeholder it cannot fill (a run missing or failed) as "[not measured: …]" and lists
/// it (tests assert that the suite's report has none).

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace reflex::scenarios {

/// One placeholder key.
struct DescriptionKey {
  const char* name;    ///< e.g. "max_m".
  const char* format;  ///< printf format of the value, e.g. "%.3f".
  bool per_run;        ///< Needs @RUN (a run's figure); false: a figure of the path.
  const char* doc;     ///< What it is, with its unit.
};

/// Every key, in documentation order.
const std::vector<DescriptionKey>& DescriptionKeys();

/// A placeholder as written: key and the run it names ("" for path-level keys; "SCENARIO/RUN"
/// kept whole).
struct Placeholder {
  std::string key, run;
  std::size_t begin = 0, end = 0;  ///< Byte range of "{{…}}" in the text.
};

/// The placeholders of `text`, in order.
/// @throws reflex::InputError-free: returns an error message (and sets *offset to the byte where
/// it was found) for an unclosed "{{", an unknown key (the message lists the keys), a per-run key
/// without @RUN, a path-level key with one, or an empty run name; "" when the text is valid.
std::string ParseDescription(const std::string& text, std::vector<Placeholder>* out,
                             std::size_t* offset);

/// The value of a placeholder, or nullopt with *why set when it cannot be measured.
using DescriptionResolver =
    std::function<std::optional<double>(const Placeholder&, std::string* why)>;

/// `text` with every placeholder replaced by its value in the key's format; one that cannot be
/// filled becomes "[not measured: KEY@RUN: why]" and is appended to *unresolved (if not null).
/// A text that does not parse is returned as it is, with the parse error in *unresolved.
std::string ExpandDescription(const std::string& text, const DescriptionResolver& resolve,
                              std::vector<std::string>* unresolved);

}  // namespace reflex::scenarios
