#include "ik/manipulability.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

namespace reflex::ik {
namespace {

using Matrix6 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using RowsMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxJoints>;
using RowsMatrixT = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, 6>;

// Below this ratio of the smallest to the largest Cholesky pivot of J Jᵀ (≈ σ_min/σ_max of J),
// the singular-value formulas replace the Cholesky ones: at the switch the Cholesky route loses
// about (σ_max/σ_min)²·ε ≈ 1e-10 relative accuracy.
constexpr double kCholeskyPivotRatio = 1e-3;

void RowRange(ManipulabilityRows rows, int* begin, int* count) {
  switch (rows) {
    case ManipulabilityRows::kAll:
      *begin = 0;
      *count = 6;
      return;
    case ManipulabilityRows::kTranslation:
      *begin = 0;
      *count = 3;
      return;
    case ManipulabilityRows::kRotation:
      *begin = 3;
      *count = 3;
      return;
  }
  *begin = 0;
  *count = 6;
}

// m from the selected rows Jr (r × n), with the factorisations kept for derivatives.
struct Factorisation {
  double m = 0.0;
  bool use_cholesky = false;
  Eigen::LLT<Matrix6> llt;
  Eigen::JacobiSVD<RowsMatrix, Eigen::ColPivHouseholderQRPreconditioner> svd;
};

void Factorise(const RowsMatrix& Jr, bool need_svd_vectors, Factorisation* f) {
  const int r = static_cast<int>(Jr.rows());
  const int n = static_cast<int>(Jr.cols());
  if (n < r) {
    // Rank-deficient by construction: det(J Jᵀ) = 0.
    f->m = 0.0;
    f->use_cholesky = false;
    f->svd.compute(Jr, Eigen::ComputeThinU | Eigen::ComputeThinV);
    return;
  }
  Matrix6 A(r, r);
  A.noalias() = Jr * Jr.transpose();
  f->llt.compute(A);
  if (f->llt.info() == Eigen::Success) {
    const auto d = f->llt.matrixLLT().diagonal();
    const double lo = d.minCoeff();
    const double hi = d.maxCoeff();
    if (lo > kCholeskyPivotRatio * hi) {
      f->use_cholesky = true;
      f->m = d.prod();
      return;
    }
  }
  f->use_cholesky = false;
  if (need_svd_vectors) {
    f->svd.compute(Jr, Eigen::ComputeThinU | Eigen::ComputeThinV);
  } else {
    f->svd.compute(Jr);
  }
  f->m = f->svd.singularValues().prod();
}

}  // namespace

// The factorisations live in the evaluator so that their (large, fixed-capacity) storage is set
// up once rather than on every call.
struct ManipulabilityEvaluator::Workspace {
  Factorisation f;
  RowsMatrix Jr;
};

ManipulabilityEvaluator::~ManipulabilityEvaluator() = default;
ManipulabilityEvaluator::ManipulabilityEvaluator(ManipulabilityEvaluator&&) noexcept = default;

double ManipulabilityFromJacobian(const Jacobian& J, ManipulabilityRows rows) {
  int begin = 0, count = 6;
  RowRange(rows, &begin, &count);
  const RowsMatrix Jr = J.middleRows(begin, count);
  Factorisation f;
  Factorise(Jr, false, &f);
  return f.m;
}

ManipulabilityEvaluator::ManipulabilityEvaluator(const KinematicChain& chain,
                                                 ManipulabilityOptions options)
    : chain_(&chain),
      options_(options),
      data_(chain.MakeData()),
      workspace_(std::make_unique<Workspace>()) {
  RowRange(options_.rows, &row_begin_, &row_count_);
  const int n = chain_->num_joints();
  J_.setZero(6, n);
  for (auto& D : dJ_) D.setZero(6, n);
  q_work_.setZero(n);
}

void ManipulabilityEvaluator::SelectRows(const Jacobian& J, RowsMatrix* out) const {
  *out = J.middleRows(row_begin_, row_count_);
}

double ManipulabilityEvaluator::Value(const Eigen::Ref<const Eigen::VectorXd>& q) {
  chain_->ForwardKinematics(q, &data_);
  chain_->TipJacobian(data_, &J_);
  SelectRows(J_, &workspace_->Jr);
  Factorise(workspace_->Jr, false, &workspace_->f);
  return workspace_->f.m;
}

double ManipulabilityEvaluator::GradientExact(const Eigen::Ref<const Eigen::VectorXd>& q,
                                              JointVector* grad) {
  chain_->ForwardKinematics(q, &data_);
  chain_->TipJacobian(data_, &J_);
  return DerivativesFromJacobian(data_, J_, grad, nullptr);
}

double ManipulabilityEvaluator::HessianExact(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             JointVector* grad, JointMatrix* hessian) {
  chain_->ForwardKinematics(q, &data_);
  chain_->TipJacobian(data_, &J_);
  return DerivativesFromJacobian(data_, J_, grad, hessian);
}

double ManipulabilityEvaluator::DerivativesFromJacobian(const KinematicsData& data,
                                                        const Jacobian& J, JointVector* grad,
                                                        JointMatrix* hessian) {
  const int n = chain_->num_joints();
  const int r = row_count_;

  RowsMatrix& Jr = workspace_->Jr;
  SelectRows(J, &Jr);
  Factorisation& f = workspace_->f;
  Factorise(Jr, true, &f);
  const double m = f.m;

  // S = (J Jᵀ)⁻¹ (floored in the singular-value route); only needed for the Hessian and the
  // Cholesky gradient.
  Matrix6 S(r, r);
  // W (r × n) with ∂m/∂q_k = ⟨W, J_k⟩.
  RowsMatrix W(r, n);
  // Singular values that are exactly zero (at most r of them) and the null-space projector.
  int one_sided_count = 0;
  std::array<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>, 6> one_sided_u;
  std::array<double, 6> one_sided_weight{};
  JointMatrix null_projector;
  if (f.use_cholesky) {
    W = Jr;
    f.llt.solveInPlace(W);
    W *= m;
    if (hessian != nullptr) {
      S.setIdentity();
      f.llt.solveInPlace(S);
    }
  } else {
    const auto& sigma = f.svd.singularValues();
    const int s_count = static_cast<int>(sigma.size());
    const auto& U = f.svd.matrixU();
    const auto& V = f.svd.matrixV();
    const double floor = kSingularFloor * std::max(sigma.maxCoeff(), 1e-300);
    W.setZero();
    one_sided_count = 0;
    if (n >= r) {
      // Projector onto the null space of J: I − Σ v_t v_tᵀ over the non-zero σ_t.
      null_projector.setIdentity(n, n);
      for (int t = 0; t < s_count; ++t) {
        if (sigma[t] > floor) null_projector.noalias() -= V.col(t) * V.col(t).transpose();
      }
      for (int s = 0; s < s_count; ++s) {
        double prod = 1.0;
        for (int t = 0; t < s_count; ++t) {
          if (t != s) prod *= sigma[t];
        }
        if (sigma[s] > floor) {
          W.noalias() += prod * U.col(s) * V.col(s).transpose();
        } else if (prod > 0.0) {
          // σ_s = 0: m has a kink here. Keep u_s and the weight; the one-sided derivative
          // along +e_k is prod·‖u_sᵀ J_k (I − N)‖ (added below, per joint).
          one_sided_u[one_sided_count] = U.col(s);
          one_sided_weight[one_sided_count] = prod;
          ++one_sided_count;
        }
      }
    }
    S.setZero();
    for (int s = 0; s < s_count; ++s) {
      const double sg = std::max(sigma[s], floor);
      S.noalias() += (1.0 / (sg * sg)) * U.col(s) * U.col(s).transpose();
    }
  }

  // ∂m/∂q_k = ⟨W, ∂J/∂q_k⟩ without forming ∂J/∂q_k: with the column rules of
  // TipJacobianDerivative and a·(b × c) = b·(c × a), the sum telescopes into
  //   z_k · Σ_{a≥k} (v_a × W^v_a + z_a × W^ω_a) + v_k · Σ_{a<k} (W^v_a × z_a),
  // O(n) cross products in all (W padded with zero rows outside the selected ones).
  grad->resize(n);
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxJoints> W6;
  W6.setZero(6, n);
  W6.middleRows(row_begin_, r) = W;
  Eigen::Vector3d suffix = Eigen::Vector3d::Zero();
  for (int k = n - 1; k >= 0; --k) {
    suffix += J.col(k).head<3>().cross(W6.col(k).head<3>()) +
              J.col(k).tail<3>().cross(W6.col(k).tail<3>());
    (*grad)[k] = J.col(k).tail<3>().dot(suffix);
  }
  Eigen::Vector3d prefix = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    (*grad)[k] += J.col(k).head<3>().dot(prefix);
    prefix += W6.col(k).head<3>().cross(J.col(k).tail<3>());
  }
  const bool need_dJ = hessian != nullptr || one_sided_count > 0;
  if (need_dJ) chain_->TipJacobianDerivative(data, J, &dJ_);
  if (one_sided_count > 0) {
    RowsMatrix Jk(r, n);
    for (int k = 0; k < n; ++k) {
      SelectRows(dJ_[k], &Jk);
      for (int s = 0; s < one_sided_count; ++s) {
        (*grad)[k] +=
            one_sided_weight[s] * (one_sided_u[s].transpose() * Jk * null_projector).norm();
      }
    }
  }
  if (hessian == nullptr) return m;

  // Hessian. P = Jᵀ S (n × r), N = P J (n × n).
  RowsMatrixT P(n, r);
  P.noalias() = Jr.transpose() * S;
  JointMatrix I_minus_N(n, n);
  I_minus_N.setIdentity();
  I_minus_N.noalias() -= P * Jr;
  std::array<Matrix6, kMaxJoints> C;
  std::array<RowsMatrix, kMaxJoints> E;
  std::array<RowsMatrix, kMaxJoints> Jd;
  JointVector b(n);
  RowsMatrix SJ(r, n);
  for (int i = 0; i < n; ++i) {
    SelectRows(dJ_[i], &Jd[i]);
    C[i].resize(r, r);
    C[i].noalias() = Jd[i] * P;
    b[i] = C[i].trace();
    SJ.noalias() = S * Jd[i];
    E[i].resize(r, n);
    E[i].noalias() = SJ * I_minus_N;
  }
  hessian->resize(n, n);
  Jacobian ddJ;
  RowsMatrix ddJr(r, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k <= i; ++k) {
      KinematicChain::TipJacobianSecondDerivative(J, dJ_, i, k, &ddJ);
      SelectRows(ddJ, &ddJr);
      const double tr_CC = C[i].cwiseProduct(C[k].transpose()).sum();
      const double term_null = Jd[k].cwiseProduct(E[i]).sum();
      const double term_second = P.transpose().cwiseProduct(ddJr).sum();
      const double h = m * (b[i] * b[k] - tr_CC + term_null + term_second);
      (*hessian)(i, k) = h;
      (*hessian)(k, i) = h;
    }
  }
  return m;
}

double ManipulabilityEvaluator::GradientFiniteDifference(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                         JointVector* grad) {
  const int n = chain_->num_joints();
  const double h = options_.gradient_step;
  grad->resize(n);
  q_work_ = q;
  for (int i = 0; i < n; ++i) {
    q_work_[i] = q[i] + h;
    const double plus = Value(q_work_);
    q_work_[i] = q[i] - h;
    const double minus = Value(q_work_);
    q_work_[i] = q[i];
    (*grad)[i] = (plus - minus) / (2.0 * h);
  }
  return Value(q);
}

double ManipulabilityEvaluator::HessianFiniteDifference(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                        JointMatrix* hessian) {
  // The paper's formula: (H)_ij = [(∇m)_j(q + δ E_i) − (∇m)_j(q − δ E_i)] / 2δ, each (∇m)_j a
  // central difference itself: 4 evaluations of m per entry, 4·n·n in all.
  const int n = chain_->num_joints();
  const double h = options_.hessian_step;
  hessian->resize(n, n);
  q_work_ = q;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double g[2];
      for (int side = 0; side < 2; ++side) {
        const double qi = q[i] + (side == 0 ? h : -h);
        q_work_[i] = qi;
        const double base_j = q_work_[j];
        q_work_[j] = base_j + h;
        const double plus = Value(q_work_);
        q_work_[j] = base_j - h;
        const double minus = Value(q_work_);
        q_work_[j] = base_j;
        g[side] = (plus - minus) / (2.0 * h);
        q_work_[i] = q[i];
      }
      (*hessian)(i, j) = (g[0] - g[1]) / (2.0 * h);
    }
  }
  return Value(q);
}

}  // namespace reflex::ik
