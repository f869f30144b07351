// The constraint kinds of the controller's QP, in row order. A new kind: its .cc file (a
// ConstraintBlock and a Make… function that returns nullptr when the options leave it off), its
// declaration and one call below, and the file in ik/CMakeLists.txt.
#include <algorithm>
#include <string>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {

std::unique_ptr<ConstraintBlock> MakeTaskRows(const ControllerOptions&, const KinematicChain&);
std::unique_ptr<ConstraintBlock> MakeCollisionRows(const ControllerOptions&, const KinematicChain&);
std::unique_ptr<ConstraintBlock> MakeManipulabilityFloor(const ControllerOptions&,
                                                         const KinematicChain&);
std::unique_ptr<ConstraintBlock> MakeHandSpeedCap(const ControllerOptions&, const KinematicChain&);

std::vector<std::unique_ptr<ConstraintBlock>> MakeConstraintBlocks(const ControllerOptions& options,
                                                                   const KinematicChain& chain) {
  using Factory =
      std::unique_ptr<ConstraintBlock> (*)(const ControllerOptions&, const KinematicChain&);
  // The row order of the QP. The first three keep the order the solutions were tuned with.
  const Factory kinds[] = {
      MakeTaskRows,
      MakeCollisionRows,
      MakeManipulabilityFloor,
      MakeHandSpeedCap,
  };
  std::vector<std::unique_ptr<ConstraintBlock>> blocks;
  for (const Factory make : kinds) {
    if (auto block = make(options, chain)) blocks.push_back(std::move(block));
  }
  return blocks;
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
