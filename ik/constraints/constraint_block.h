#pragma once

/// @file
/// The named blocks the controller's QP is made of, and the layout that places them.
///
/// Variables (QpVariableLayout), per problem form: q̇ (n joint velocities, bounded by the joint
/// dampers), then δ (6 task slacks, the relaxed forms), then s (1 collision slack, the soft
/// fallback). Rows: one ConstraintBlock per constraint kind that is on, in the order of the
/// registry (ik/constraints/registry.cc): task, collision pairs, manipulability floor, then the
/// optional kinds. Each kind is one .cc file: it builds its rows for the tick, writes them into
/// the QP, checks a command against them and names them. A block has a capacity fixed at set-up
/// and a size that changes from tick to tick (the collision pairs within d_i); the QP has exactly
/// the rows in use, block after block (QpLayout), so nothing is allocated per tick.
///
/// A kind's own parameters (its on/off value, its gains) are declared in its .cc file
/// (ConstraintKind::parameters, ik/constraints/parameters.h) and held by
/// ControllerOptions::parameters: IsValid, the scenario loader and the writer of --dump-config go
/// through the registry, so a new kind touches no other file than its own and one line of the
/// registry. The options several kinds or the controller share (dt, d_s, d_i, gains …) are plain
/// fields of ControllerOptions.
///
/// A row is referred to across ticks (diagnostics, warm start) by its block and a key that the
/// block gives it (QpRowRef): the component for the task, the pair id for a collision row, the
/// joint index for a joint bound. Names are made from the keys, off the real-time path.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ik/collision_row.h"
#include "ik/constraints/parameters.h"
#include "ik/kinematic_chain.h"
#include "ik/qp/qp_problem.h"
#include "ik/qp/qp_solver.h"

// The controller's types the blocks read (ik_controller.h, which includes this header).
namespace reflex::ik {
struct ControllerOptions;
struct TickDiagnostics;
struct TipReference;
}  // namespace reflex::ik

namespace reflex::ik::constraints {

/// The four problems of a tick (ik_controller.h, "Fallbacks").
enum class QpForm : int { kStrict = 0, kRelaxed = 1, kRelaxedFallback = 2, kSoft = 3 };
inline constexpr int kNumQpForms = 4;

/// The variables of one problem form: q̇ at 0 … n−1, δ at `slack` … slack+5 (−1: none), s at
/// `violation` (−1: none).
struct QpVariableLayout {
  int n = 0;
  int slack = -1;
  int violation = -1;
  int num_vars = 0;

  static QpVariableLayout For(QpForm form, int n) {
    QpVariableLayout v;
    v.n = n;
    v.num_vars = n;
    if (form != QpForm::kStrict) {
      v.slack = n;
      v.num_vars += 6;
    }
    if (form == QpForm::kSoft) v.violation = v.num_vars++;
    return v;
  }
};

/// A row or a variable bound of the QP, stable across ticks: its block (≥ 0: the index of a
/// ConstraintBlock in the registry's order; < 0: a variable block), the side at stake and the
/// block's key of the row (see the file comment).
struct QpRowRef {
  static constexpr std::int16_t kJointBounds = -1;      ///< key: joint index.
  static constexpr std::int16_t kTaskSlackBounds = -2;  ///< key: component of δ, 0 … 5.
  static constexpr std::int16_t kViolationBound = -3;   ///< key: 0 (s ≥ 0).

  std::int16_t block = 0;
  qp::QpSide side = qp::QpSide::kInactive;
  std::int32_t key = 0;
};

/// A fixed-capacity list of rows (TickDiagnostics): `count` is exact, the first kCapacity are
/// listed: the inequality sides in QP order (rows, then bounds), then any equalities.
struct QpRowList {
  static constexpr int kCapacity = 8;
  int count = 0;
  std::array<QpRowRef, kCapacity> rows{};

  void Add(const QpRowRef& row) {
    if (count < kCapacity) rows[static_cast<std::size_t>(count)] = row;
    ++count;
  }
  int listed() const { return count < kCapacity ? count : kCapacity; }
};

/// The names the rows are made of, given at set-up: the chain's joint names, and the
/// collision pairs' names by CollisionRow::id (e.g. "left_lower_forearm ↔ intruder").
struct QpRowNames {
  std::vector<std::string> joints;
  std::vector<std::pair<int, std::string>> pairs;  ///< Sorted by id.

  /// The pair's name, or "pair <id>" if it was not given.
  std::string Pair(int id) const;
};

/// What a block reads to build its rows at a tick (all at the measured q).
struct ConstraintInputs {
  const ControllerOptions* options = nullptr;
  const KinematicChain* chain = nullptr;
  const KinematicsData* data = nullptr;   ///< Forward kinematics at q.
  const Jacobian* J = nullptr;            ///< Tip Jacobian, 6 × n, [linear; angular] in B.
  const JointVector* gradient = nullptr;  ///< ∇m.
  double m = 0.0;                         ///< Manipulability.
  double task_feedback = 1.0;             ///< Scale of the pose feedback (stiffness blend).
  const TipReference* reference = nullptr;
  const CollisionRow* rows = nullptr;  ///< The world's pairs (any distance).
  int num_rows = 0;
};

/// How the post-solve check treats a block's rows in a problem form.
enum class RowCheck {
  kIgnored,       ///< Not checked (the task rows of the relaxed forms: δ is free).
  kReportedOnly,  ///< A violation is listed (TickDiagnostics::qp_violated), not a check failure.
  kChecked,       ///< A violation beyond check_tolerance is a check failure, and listed.
};

/// One constraint kind: its rows of the tick. Build, Fill and Violation do not allocate.
class ConstraintBlock {
 public:
  ConstraintBlock(const char* kind, int capacity) : kind_(kind), capacity_(capacity) {}
  virtual ~ConstraintBlock() = default;
  ConstraintBlock(const ConstraintBlock&) = delete;
  ConstraintBlock& operator=(const ConstraintBlock&) = delete;

  /// The kind's name, e.g. "collision".
  const char* kind() const { return kind_; }
  /// The most rows it ever has (set-up).
  int capacity() const { return capacity_; }
  /// The rows of this tick (≤ capacity()).
  int size() const { return size_; }

  /// Builds this tick's rows; may fill its own figures of @p diagnostics.
  virtual void Build(const ConstraintInputs& in, TickDiagnostics* diagnostics) = 0;
  /// Writes its rows into rows first_row … first_row + size() − 1 of @p p (whose A rows are
  /// zero), for the variables @p v of @p form.
  virtual void Fill(const QpVariableLayout& v, QpForm form, int first_row,
                    qp::QpProblem* p) const = 0;
  /// How far the command q̇ breaks row r (≥ 0; 0: met), on the q̇ columns only.
  virtual double Violation(int r, const JointVector& qdot) const = 0;
  /// How the post-solve check treats the block in @p form.
  virtual RowCheck Check(QpForm form) const = 0;
  /// The side a violation of row r breaks (kUpper or kLower; the task rows: kEquality).
  virtual qp::QpSide ViolatedSide(int r, const JointVector& qdot) const = 0;
  /// The stable key of row r (file comment).
  virtual int Key(int r) const { return r; }
  /// The row's name from its key and side, e.g. "collision left_w1 ↔ ball", "task vx".
  /// Allocates: not for the control tick.
  virtual std::string RowName(int key, qp::QpSide side, const QpRowNames& names) const = 0;

 protected:
  int size_ = 0;

 private:
  const char* kind_;
  int capacity_;
};

/// A constraint kind as registered (ik/constraints/registry.cc): its name, its own parameters
/// and the function that makes its block from the options (nullptr when the options leave it
/// off). Each kind's .cc file defines one `const ConstraintKind& <Name>Kind()`.
struct ConstraintKind {
  const char* name = "";
  std::vector<ParameterSchema> parameters;
  std::unique_ptr<ConstraintBlock> (*make)(const ControllerOptions& options,
                                           const KinematicChain& chain) = nullptr;
};

/// Every kind, in QP row order.
const std::vector<const ConstraintKind*>& ConstraintKinds();

/// The blocks of a controller, in QP row order: each registered kind's block, if on.
std::vector<std::unique_ptr<ConstraintBlock>> MakeConstraintBlocks(const ControllerOptions& options,
                                                                   const KinematicChain& chain);

/// Where each block's rows are in this tick's QP: block b at offset(b) … offset(b) + size(b) − 1.
/// Set-up allocates for the blocks; Place() (per tick) does not allocate.
class QpLayout {
 public:
  explicit QpLayout(const std::vector<std::unique_ptr<ConstraintBlock>>* blocks);

  /// Offsets from the blocks' current sizes.
  void Place();
  int num_blocks() const { return static_cast<int>(offset_.size()) - 1; }
  int offset(int b) const { return offset_[static_cast<std::size_t>(b)]; }
  int size(int b) const { return offset(b + 1) - offset(b); }
  int num_rows() const { return offset_.back(); }
  /// The most rows (the blocks' capacities).
  int max_rows() const { return max_rows_; }
  /// The block of QP row @p row (0 ≤ row < num_rows()), and the row within it in @p r.
  int Locate(int row, int* r) const;
  const ConstraintBlock& block(int b) const { return *(*blocks_)[static_cast<std::size_t>(b)]; }

 private:
  const std::vector<std::unique_ptr<ConstraintBlock>>* blocks_;
  std::vector<int> offset_;
  int max_rows_ = 0;
};

}  // namespace reflex::ik::constraints
