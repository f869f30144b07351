// Collision avoidance (paper eqs. 5–6, with the smooth activation and moving obstacles of
// ik_controller.h): one row −nᵀJ(q, p₁) q̇ ≤ ξ (d − d_s − μ)/(d_i − d_s) − nᵀv_obs + ξ φ(d) per
// pair with d < d_i, nearest first beyond max_collision_rows. Softened by the shared slack s in
// the soft fallback (−nᵀJ q̇ − s ≤ b).
#include <algorithm>
#include <limits>

#include "ik/constraints/constraint_block.h"
#include "ik/ik_controller.h"

namespace reflex::ik::constraints {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class CollisionRows final : public ConstraintBlock {
 public:
  CollisionRows(int capacity, int n) : ConstraintBlock("collision", capacity) {
    A_.setZero(capacity, n);
    b_.setZero(capacity);
    dist_.setZero(capacity);
    key_.assign(static_cast<std::size_t>(capacity), -1);
  }

  void Build(const ConstraintInputs& in, TickDiagnostics* diagnostics) override {
    const ControllerOptions& o = *in.options;
    const double di = o.influence_distance, ds = o.security_distance;
    const double db = di - o.activation_blend * (di - ds);
    size_ = 0;
    diagnostics->min_distance = kInf;
    for (int r = 0; r < in.num_rows; ++r) {
      const CollisionRow& row = in.rows[r];
      diagnostics->min_distance = std::min(diagnostics->min_distance, row.distance);
      if (!(row.distance < di)) continue;
      int slot = size_;
      if (size_ == capacity()) {
        // Replace the farthest row in use if this one is nearer.
        int far = -1;
        double far_d = row.distance;
        for (int k = 0; k < size_; ++k) {
          if (dist_[k] > far_d) {
            far_d = dist_[k];
            far = k;
          }
        }
        if (far < 0) continue;
        slot = far;
      } else {
        ++size_;
      }
      const double d = row.distance;
      double phi = 0.0;
      if (o.activation_blend > 0.0 && d > db) {
        const double ratio = (d - db) / (di - d);
        phi = ratio * ratio;
      }
      A_.row(slot).noalias() = -(row.normal.transpose() * row.J_p1);
      b_[slot] = o.collision_gain * ((d - ds - o.security_margin) / (di - ds) + phi) -
                 row.normal.dot(row.obstacle_velocity);
      dist_[slot] = d;
      // Keys ≥ 0 are the caller's pair ids; rows without one are keyed by their index, below 0.
      key_[static_cast<std::size_t>(slot)] = row.id >= 0 ? row.id : -1 - r;
    }
    diagnostics->collision_rows = size_;
  }

  void Fill(const QpVariableLayout& v, QpForm, int first_row, qp::QpProblem* p) const override {
    for (int r = 0; r < size_; ++r) {
      const int row = first_row + r;
      p->A.row(row).head(v.n) = A_.row(r);
      if (v.violation >= 0) p->A(row, v.violation) = -1.0;
      p->lbA[row] = -kInf;
      p->ubA[row] = b_[r];
    }
  }

  double Violation(int r, const JointVector& qdot) const override {
    return std::max(0.0, A_.row(r).dot(qdot) - b_[r]);
  }
  qp::QpSide ViolatedSide(int, const JointVector&) const override { return qp::QpSide::kUpper; }
  // The soft fallback lets them be violated (by s, reported as collision_violation).
  RowCheck Check(QpForm form) const override {
    return form == QpForm::kSoft ? RowCheck::kReportedOnly : RowCheck::kChecked;
  }
  int Key(int r) const override { return key_[static_cast<std::size_t>(r)]; }
  std::string RowName(int key, qp::QpSide, const QpRowNames& names) const override {
    if (key < 0) return "collision row " + std::to_string(-1 - key);
    return "collision " + names.Pair(key);
  }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> A_;  // −nᵀJ per row in use
  Eigen::VectorXd b_;
  Eigen::VectorXd dist_;
  std::vector<int> key_;
};

std::unique_ptr<ConstraintBlock> MakeCollisionRows(const ControllerOptions& options,
                                                   const KinematicChain& chain) {
  return std::make_unique<CollisionRows>(options.max_collision_rows, chain.num_joints());
}

}  // namespace

// Always on (no rows when no pair is within d_i); its options (d_i, d_s, ξ, μ, β,
// max_collision_rows) are the controller's, shared with the world's checks.
const ConstraintKind& CollisionRowsKind() {
  static const ConstraintKind kind{"collision", {}, MakeCollisionRows};
  return kind;
}

}  // namespace reflex::ik::constraints
