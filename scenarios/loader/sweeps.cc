#include "scenarios/loader/sweeps.h"

#include <algorithm>
#include <set>
#include <utility>

namespace reflex::scenarios::loader {
namespace {

std::vector<std::string> Labels(const std::vector<SweepPoint>& sweeps_) {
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

}  // namespace

std::vector<SweepRun> ExpandSweeps(const Reader& reader, std::vector<SweepPoint> sweeps_,
                                   bool zip_) {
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
        reader.Fail(shorter.mark, shorter.path,
                    "this sweep has " + std::to_string(shorter.count) + " values but " +
                        longer.path + " (line " + std::to_string(longer.mark.line + 1) + ") has " +
                        std::to_string(longer.count) +
                        "; expected lists of the same length with sweep: zip");
      }
    }
    for (int i = 0; i < lead.count; ++i) runs.emplace_back(sweeps_.size(), i);
  } else {
    long long total = 1;
    for (const auto& p : sweeps_) {
      total *= p.count;
      if (total > kMaxSweepRuns) {
        reader.Fail(p.mark, p.path,
                    "this sweep of " + std::to_string(p.count) +
                        " values brings the product to more " + "than " +
                        std::to_string(kMaxSweepRuns) + " runs; expected at most " +
                        std::to_string(kMaxSweepRuns) + " (or use sweep: zip)");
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

  const std::vector<std::string> labels = Labels(sweeps_);
  std::vector<SweepRun> named;
  std::set<std::string> used;
  for (const auto& indices : runs) {
    SweepRun run;
    std::string name;
    for (std::size_t k = 0; k < sweeps_.size(); ++k) {
      const SweepPoint& p = sweeps_[k];
      const std::string& value = p.values[static_cast<std::size_t>(indices[k])];
      if (!name.empty()) name += '-';
      name += labels[k] + "_" + value;
      run.selection[p.path] = indices[k];
    }
    // Sanitising could map two values to one name: keep names unique.
    std::string unique = name;
    for (int suffix = 2; !used.insert(unique).second; ++suffix) {
      unique = name + "_" + std::to_string(suffix);
    }
    run.name = unique;
    named.push_back(std::move(run));
  }
  return named;
}

}  // namespace reflex::scenarios::loader
