#include "scenarios/description.h"

#include <cstdio>

#include "scenarios/format.h"

namespace reflex::scenarios {

const std::vector<DescriptionKey>& DescriptionKeys() {
  static const std::vector<DescriptionKey> keys = {
      {"task_time", "%g", false, "time of the path's last waypoint [s]"},
      {"reach_cm", "%.0f", false, "largest distance of the reference from its start [cm]"},
      {"start_m", "%.2f", true, "m/m_max at t = 0"},
      {"max_m", "%.3f", true, "largest m/m_max"},
      {"min_m", "%.2f", true, "smallest m/m_max"},
      {"final_m", "%.3f", true, "m/m_max at the last tick"},
      {"t_min_m", "%.1f", true, "time of the smallest m/m_max [s]"},
      {"deviation_cm", "%.1f", true, "largest position deviation from the reference [cm]"},
      {"orientation_deg", "%.1f", true, "largest orientation error [°]"},
      {"final_error_mm", "%.1f", true, "hand's distance to its goal at the end [mm]"},
      {"min_distance_cm", "%.1f", true, "smallest distance to an obstacle [cm]"},
      {"start_distance_cm", "%.0f", true, "distance to the nearest obstacle at t = 0 [cm]"},
      {"min_self_distance_cm", "%.1f", true,
       "smallest distance from the arm to the robot's other bodies [cm]"},
      {"self_penetration_cm", "%.1f", true,
       "deepest penetration of the arm into the robot's other bodies (−min_self_distance) [cm]"},
      {"fallback_ticks", "%.0f", true, "ticks solved by a fallback"},
      {"infeasible_ticks", "%.0f", true, "ticks whose configured QP was infeasible"},
  };
  return keys;
}

namespace {

const DescriptionKey* FindKey(const std::string& name) {
  for (const DescriptionKey& k : DescriptionKeys()) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

std::string KeyList() {
  std::string list;
  for (const DescriptionKey& k : DescriptionKeys())
    list += (list.empty() ? "" : ", ") + std::string(k.name);
  return list;
}

}  // namespace

std::string ParseDescription(const std::string& text, std::vector<Placeholder>* out,
                             std::size_t* offset) {
  out->clear();
  std::size_t at = 0;
  while ((at = text.find("{{", at)) != std::string::npos) {
    *offset = at;
    const std::size_t close = text.find("}}", at + 2);
    const std::size_t next_open = text.find("{{", at + 2);
    if (close == std::string::npos || (next_open != std::string::npos && next_open < close)) {
      return "the placeholder '{{' is not closed by '}}'; write {{KEY@RUN}} or {{KEY}}";
    }
    Placeholder p;
    p.begin = at;
    p.end = close + 2;
    const std::string inner = text.substr(at + 2, close - at - 2);
    const std::size_t sep = inner.find('@');
    p.key = inner.substr(0, sep);
    if (sep != std::string::npos) p.run = inner.substr(sep + 1);
    const DescriptionKey* key = FindKey(p.key);
    if (key == nullptr) {
      return "unknown placeholder key '" + p.key + "'; the keys are: " + KeyList();
    }
    if (key->per_run && p.run.empty()) {
      return "the placeholder '" + p.key + "' is a run's figure: name the run, {{" + p.key +
             "@RUN}} or {{" + p.key + "@SCENARIO/RUN}}";
    }
    if (!key->per_run && sep != std::string::npos) {
      return "the placeholder '" + p.key + "' is a figure of the path: write {{" + p.key +
             "}} without @RUN";
    }
    if (p.run.find_first_of("{} \t\n") != std::string::npos) {
      return "the run name '" + p.run + "' in a placeholder holds a space or brace";
    }
    out->push_back(p);
    at = close + 2;
  }
  return "";
}

std::string ExpandDescription(const std::string& text, const DescriptionResolver& resolve,
                              std::vector<std::string>* unresolved) {
  std::vector<Placeholder> placeholders;
  std::size_t offset = 0;
  const std::string error = ParseDescription(text, &placeholders, &offset);
  if (!error.empty()) {
    if (unresolved != nullptr) unresolved->push_back(error);
    return text;
  }
  std::string out;
  std::size_t from = 0;
  for (const Placeholder& p : placeholders) {
    out += text.substr(from, p.begin - from);
    std::string why;
    const std::optional<double> value = resolve(p, &why);
    const std::string written = p.key + (p.run.empty() ? "" : "@" + p.run);
    if (value) {
      const DescriptionKey* key = FindKey(p.key);  // parsed: known
      out += FormatNumber(key != nullptr ? key->format : "%g", *value);
    } else {
      out += "[not measured: " + written + ": " + why + "]";
      if (unresolved != nullptr) unresolved->push_back(written + ": " + why);
    }
    from = p.end;
  }
  return out + text.substr(from);
}

}  // namespace reflex::scenarios
