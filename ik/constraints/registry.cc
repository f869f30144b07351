// The constraint kinds of the controller's QP, in row order: the one list of them.
//
// A new kind: one .cc file in ik/constraints/ (picked up by the glob of ik/CMakeLists.txt) with
// its ConstraintBlock, its parameters (key, default, range, unit, doc: ik/constraints/parameters.h)
// and `const ConstraintKind& <Name>Kind()`, whose make returns nullptr when the options leave it
// off; and one line X(<Name>) below. ControllerOptions::IsValid, the scenario loader (its keys
// under `controller:`, with FILE:LINE:COL errors), the writer of --dump-config and the QP layout
// all go through this list.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

// The row order of the QP. The first three keep the order the solutions were tuned with; a new
// kind goes last, so that the rows of the others keep their places.
#define REFLEX_CONSTRAINT_KINDS(X) \
  X(TaskRows)                      \
  X(CollisionRows)                 \
  X(ManipulabilityFloor)           \
  X(HandSpeedCap)                  \
  X(HandAngularSpeedCap)           \
  /* a new kind: one line X(<Name>) above this one */

namespace reflex::ik::constraints {

#define REFLEX_DECLARE_KIND(Name) const ConstraintKind& Name##Kind();
REFLEX_CONSTRAINT_KINDS(REFLEX_DECLARE_KIND)
#undef REFLEX_DECLARE_KIND

const std::vector<const ConstraintKind*>& ConstraintKinds() {
#define REFLEX_LIST_KIND(Name) &Name##Kind(),
  static const std::vector<const ConstraintKind*> kinds = {
      REFLEX_CONSTRAINT_KINDS(REFLEX_LIST_KIND)};
#undef REFLEX_LIST_KIND
  return kinds;
}

std::vector<std::unique_ptr<ConstraintBlock>> MakeConstraintBlocks(const ControllerOptions& options,
                                                                   const KinematicChain& chain) {
  std::vector<std::unique_ptr<ConstraintBlock>> blocks;
  for (const ConstraintKind* kind : ConstraintKinds()) {
    if (auto block = kind->make(options, chain)) blocks.push_back(std::move(block));
  }
  return blocks;
}

const std::vector<const ParameterSchema*>& RegisteredParameters() {
  static const std::vector<const ParameterSchema*> parameters = [] {
    std::vector<const ParameterSchema*> all;
    for (const ConstraintKind* kind : ConstraintKinds()) {
      for (const ParameterSchema& p : kind->parameters) all.push_back(&p);
    }
    return all;
  }();
  return parameters;
}

const ParameterSchema* FindParameter(const std::string& key) {
  for (const ParameterSchema* p : RegisteredParameters()) {
    if (key == p->key) return p;
  }
  return nullptr;
}

bool ParameterSchema::Accepts(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_inclusive ? v < min : !(v > min)) return false;
  if (max_inclusive ? v > max : !(v < max)) return false;
  return true;
}

std::string ParameterSchema::Expected() const {
  auto text = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.6g", v);
    return std::string(buffer);
  };
  const bool low = std::isfinite(min), high = std::isfinite(max);
  std::string e = "a finite number";
  if (low && high) {
    e = std::string("a number in ") + (min_inclusive ? "[" : "(") + text(min) + ", " + text(max) +
        (max_inclusive ? "]" : ")");
  } else if (low) {
    e = std::string("a number ") + (min_inclusive ? ">= " : "> ") + text(min);
  } else if (high) {
    e = std::string("a number ") + (max_inclusive ? "<= " : "< ") + text(max);
  }
  if (*unit != '\0') e += std::string(" ") + unit;
  if (*off != '\0') e += std::string(" (0: ") + off + ")";
  return e;
}

void ConstraintParameters::Set(const std::string& key, double value) {
  const auto it = std::lower_bound(values_.begin(), values_.end(), key,
                                   [](const auto& p, const std::string& k) { return p.first < k; });
  if (it != values_.end() && it->first == key) {
    it->second = value;
  } else {
    values_.insert(it, {key, value});
  }
}

const double* ConstraintParameters::Find(const std::string& key) const {
  const auto it = std::lower_bound(values_.begin(), values_.end(), key,
                                   [](const auto& p, const std::string& k) { return p.first < k; });
  return it != values_.end() && it->first == key ? &it->second : nullptr;
}

std::string QpRowNames::Pair(int id) const {
  const auto it = std::lower_bound(pairs.begin(), pairs.end(), id,
                                   [](const auto& p, int key) { return p.first < key; });
  if (it != pairs.end() && it->first == id) return it->second;
  return "pair " + std::to_string(id);
}

QpLayout::QpLayout(const std::vector<std::unique_ptr<ConstraintBlock>>* blocks)
    : blocks_(blocks), offset_(blocks->size() + 1, 0) {
  for (const auto& b : *blocks) max_rows_ += b->capacity();
}

void QpLayout::Place() {
  for (std::size_t b = 0; b < blocks_->size(); ++b) {
    offset_[b + 1] = offset_[b] + (*blocks_)[b]->size();
  }
}

int QpLayout::Locate(int row, int* r) const {
  int b = 0;
  while (b + 1 < num_blocks() && row >= offset(b + 1)) ++b;
  *r = row - offset(b);
  return b;
}

}  // namespace reflex::ik::constraints
