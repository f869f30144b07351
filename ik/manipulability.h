#pragma once

/// @file
/// Yoshikawa's manipulability index m(q) = sqrt(det(J Jᵀ)) of the tip Jacobian, its gradient and
/// its Hessian, each computed exactly (from the kinematic Hessian) or by the central finite
/// differences of Dufour and Suleiman, "On Integrating Manipulability Index into Inverse
/// Kinematics Solver" (the paper this project reproduces).
///
/// Exact derivatives. With A = J Jᵀ, S = A⁻¹, P = Jᵀ S and N = P J (the projector onto the row
/// space of J), and J_k = ∂J/∂q_k, J_ik = ∂²J/∂q_i∂q_k:
///   ∂m/∂q_k = m · tr(P J_k) = Σ_s (Π_{r≠s} σ_r) u_sᵀ J_k v_s,
///   ∂²m/∂q_i∂q_k = m · (b_i b_k − tr(C_i C_k) + ⟨J_k, S J_i (I − N)⟩ + tr(P J_ik)),
/// with b_i = tr(C_i) and C_i = J_i P. The gradient uses the singular-value form when J is
/// ill-conditioned, so it stays finite and correct at and near singular configurations. Where a
/// singular value is zero (below kSingularFloor·σ_max) m has a kink (it grows like |t| along a
/// line through the singularity) and no gradient; the routine then returns its one-sided
/// derivatives along +e_k, Π_{r≠s} σ_r · ‖u_sᵀ J_k (I − N)‖, which is what a step q + h·e_k sees.
/// The Hessian of m is not defined where m = 0; near such points it is large, and it is computed
/// with S from the singular values with σ floored at kSingularFloor·σ_max.

#include <memory>

#include "ik/kinematic_chain.h"

namespace reflex::ik {

/// Which rows of the tip Jacobian the index uses.
enum class ManipulabilityRows {
  kAll,          ///< All six rows (the paper's choice and the default).
  kTranslation,  ///< Linear velocity rows only.
  kRotation,     ///< Angular velocity rows only.
};

struct ManipulabilityOptions {
  ManipulabilityRows rows = ManipulabilityRows::kAll;
  /// Step δq of the paper's central-difference gradient.
  double gradient_step = 1e-6;
  /// Step δq of the paper's nested central-difference Hessian (4·n·n evaluations of m). Larger
  /// than the gradient step because its round-off grows like ε/δq².
  double hessian_step = 1e-4;
  /// Use the fixed-size kernels where J is well conditioned (the default). False takes the
  /// general route everywhere (J_k and ∂²J/∂q_i∂q_k formed explicitly): the reference the fast
  /// kernels are tested against, and the route every call takes near singular configurations.
  bool fast_kernels = true;
};

/// m from a 6×n Jacobian, using the selected rows. Never the square root of a negative number:
/// m is the product of the Cholesky pivots of J Jᵀ, or of the singular values of J when the
/// Cholesky factorisation fails or is ill-conditioned. Returns 0 when J has fewer columns than
/// the selected rows.
double ManipulabilityFromJacobian(const Jacobian& J, ManipulabilityRows rows);

/// Evaluates m and its derivatives for one chain. Holds a preallocated workspace, so its methods
/// do not allocate; not thread-safe (use one evaluator per thread).
class ManipulabilityEvaluator {
 public:
  static constexpr double kSingularFloor = 1e-10;

  /// @param chain must outlive the evaluator.
  explicit ManipulabilityEvaluator(const KinematicChain& chain, ManipulabilityOptions options = {});
  ~ManipulabilityEvaluator();
  ManipulabilityEvaluator(ManipulabilityEvaluator&&) noexcept;

  const ManipulabilityOptions& options() const { return options_; }
  const KinematicChain& chain() const { return *chain_; }

  /// m(q).
  double Value(const Eigen::Ref<const Eigen::VectorXd>& q);

  /// m(q) and its exact gradient. @pre grad has room for n entries (it is resized).
  double GradientExact(const Eigen::Ref<const Eigen::VectorXd>& q, JointVector* grad);

  /// m(q) and the paper's central-difference gradient (2·n evaluations of m).
  double GradientFiniteDifference(const Eigen::Ref<const Eigen::VectorXd>& q, JointVector* grad);

  /// m(q), the exact gradient and the exact Hessian.
  double HessianExact(const Eigen::Ref<const Eigen::VectorXd>& q, JointVector* grad,
                      JointMatrix* hessian);

  /// m(q) and the paper's nested central-difference Hessian (4·n·n evaluations of m).
  double HessianFiniteDifference(const Eigen::Ref<const Eigen::VectorXd>& q, JointMatrix* hessian);

  /// Gradient and Hessian from a Jacobian and its derivatives already computed by the caller
  /// (the controller computes J once per tick). `hessian` may be null.
  double DerivativesFromJacobian(const KinematicsData& data, const Jacobian& J, JointVector* grad,
                                 JointMatrix* hessian);

 private:
  // Selected rows of J (r × n) and of a derivative.
  using RowsMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxJoints>;
  void SelectRows(const Jacobian& J, RowsMatrix* out) const;

  struct Workspace;

  const KinematicChain* chain_;
  ManipulabilityOptions options_;
  int row_begin_ = 0;
  int row_count_ = 6;
  // Workspace.
  KinematicsData data_;
  Jacobian J_;
  JacobianDerivative dJ_;
  JointVector q_work_;
  std::unique_ptr<Workspace> workspace_;
};

}  // namespace reflex::ik
