#include "ik/manipulability.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

// ---------------------------------------------------------------------------------------------
// The fast route: fixed-size kernels for the Cholesky case (J well conditioned), templated on the
// selected rows and on n (7, Baxter's arm, at compile time; any n ≤ kMaxJoints at run time).
// One root-free Cholesky factorisation J Jᵀ = L D Lᵀ serves m, Y = S J and S = (J Jᵀ)⁻¹.
//
// With Y = S J (the gradient's weights divided by m), z_a and v_a the angular and linear parts of
// column a of the full tip Jacobian, and J_k = ∂J/∂q_k, whose column a is
//   [z_k × v_a; z_k × z_a] for a ≥ k and [z_a × v_k; 0] for a < k (TipJacobianDerivative),
// every term of the Hessian is assembled from prefix and suffix sums over the chain, so that
// neither J_k nor ∂²J/∂q_i∂q_k is formed:
//  * b_k = tr(P J_k) = ⟨Y, J_k⟩ by the telescoped sums of the gradient (O(n) cross products);
//  * C_k = J_k Jᵀ S = Z_k B_k − [v_k]× F_k, with Z_k = blockdiag([z_k]×) on the selected rows,
//    B_k = Σ_{a≥k} J_a y_aᵀ and F_k = Σ_{a<k} z_a y_aᵀ (y_a = S J_a); the second part lives in
//    the translation rows only;
//  * ⟨J_k, S J_i (I − N)⟩ = ⟨J_i Z, S J_k Z⟩ with I − N = Z Zᵀ (Z: n × (n − r), a pivoted
//    Cholesky factor of the projector onto the null space), and J_i ζ for one column ζ of Z is
//    [z_i × Σ_{a≥i} ζ_a v_a + (Σ_{a<i} ζ_a z_a) × v_i; z_i × Σ_{a≥i} ζ_a z_a];
//  * ⟨Y, ∂²J/∂q_s∂q_t⟩ for s ≤ t (only ∂z_a/∂q_t with t < a and ∂v_a/∂q_t survive) is
//      u_s · (z_s × v_t) + (z_s · v_t) tr M − v_tᵀ M z_s + z_tᵀ T_t z_s − (z_s · z_t) tr T_t,
//    with u_s = Σ_{a<s} Y^v_a × z_a, M = Σ_{s≤a<t} Y^v_a z_aᵀ and
//    T_t = Σ_{a≥t} Y^v_a v_aᵀ + Σ_{a>t} Y^ω_a z_aᵀ (Y^v, Y^ω: the linear and angular rows of Y,
//    zero when not selected).
// Only the n(n+1)/2 entries s ≤ t are computed; the Hessian is symmetric.
// ---------------------------------------------------------------------------------------------

template <ManipulabilityRows Rows>
struct RowTraits {
  static constexpr int kCount = Rows == ManipulabilityRows::kAll ? 6 : 3;
  static constexpr int kBegin = Rows == ManipulabilityRows::kRotation ? 3 : 0;
  static constexpr bool kHasLinear = Rows != ManipulabilityRows::kRotation;
  static constexpr bool kHasAngular = Rows != ManipulabilityRows::kTranslation;
};

// A = L D Lᵀ (L unit lower triangular; the root-free Cholesky factorisation, so that the chain
// of dependent operations holds one division per column and no square root) and m = sqrt(Π d_j)
// (the product of the Cholesky pivots sqrt(d_j)). False when a pivot is not positive or the
// pivots' ratio sqrt(d_min/d_max) is below kCholeskyPivotRatio (the singular-value route then
// takes over), as in Factorise.
template <int R>
struct FixedLdlt {
  Eigen::Matrix<double, R, R> L;
  Eigen::Matrix<double, R, 1> d_inv;

  bool Compute(const Eigen::Matrix<double, R, R>& A, double* m) {
    Eigen::Matrix<double, R, R> E;  // E(i, j) = L(i, j)·d_j
    double lo = std::numeric_limits<double>::infinity();
    double hi = 0.0;
    double prod = 1.0;
    for (int j = 0; j < R; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L(j, k) * E(j, k);
      if (!(d > 0.0)) return false;
      lo = std::min(lo, d);
      hi = std::max(hi, d);
      prod *= d;
      const double inv = 1.0 / d;
      d_inv[j] = inv;
      L(j, j) = 1.0;
      for (int i = j + 1; i < R; ++i) {
        double e = A(i, j);
        for (int k = 0; k < j; ++k) e -= L(i, k) * E(j, k);
        E(i, j) = e;
        L(i, j) = e * inv;
      }
    }
    if (!(lo > kCholeskyPivotRatio * kCholeskyPivotRatio * hi)) return false;
    *m = std::sqrt(prod);
    return true;
  }

  // X ← A⁻¹ X, column by column (forward substitution, D⁻¹, back substitution), the columns
  // interleaved so that they proceed in parallel.
  template <typename Derived>
  void SolveInPlace(Eigen::MatrixBase<Derived>& X) const {
    for (int i = 1; i < R; ++i) {
      for (int k = 0; k < i; ++k) X.row(i) -= L(i, k) * X.row(k);
    }
    for (int i = 0; i < R; ++i) X.row(i) *= d_inv[i];
    for (int i = R - 2; i >= 0; --i) {
      for (int k = i + 1; k < R; ++k) X.row(i) -= L(k, i) * X.row(k);
    }
  }

  // Xᵀ ← Xᵀ A⁻¹, i.e. the same solve on X = Xtᵀ, with Xt stored as it is (n × R): SolveInPlace
  // on a transposed view (its row operations are column operations on Xt, no copy).
  template <typename Derived>
  void SolveInPlaceTransposed(Eigen::MatrixBase<Derived>& Xt) const {
    Eigen::Transpose<Derived> X(Xt.derived());
    SolveInPlace(X);
  }
};

template <ManipulabilityRows Rows, int N>
struct FastKernel {
  static constexpr int R = RowTraits<Rows>::kCount;
  static constexpr int kBegin = RowTraits<Rows>::kBegin;
  static constexpr bool kHasLinear = RowTraits<Rows>::kHasLinear;
  static constexpr bool kHasAngular = RowTraits<Rows>::kHasAngular;
  static constexpr int kMaxN = N == Eigen::Dynamic ? kMaxJoints : N;
  // Dimension of the null space of the selected rows, n − R.
  static constexpr int D = N == Eigen::Dynamic ? Eigen::Dynamic : (N > R ? N - R : 0);
  static constexpr int kMaxD = N == Eigen::Dynamic ? kMaxJoints : (N > R ? N - R : 0);

  using MatR = Eigen::Matrix<double, R, R>;
  using RowsN = Eigen::Matrix<double, R, N, 0, R, kMaxN>;
  using RowsNT = Eigen::Matrix<double, N, R, 0, kMaxN, R>;
  using VecN = Eigen::Matrix<double, N, 1, 0, kMaxN, 1>;
  using Mat3N = Eigen::Matrix<double, 3, N, 0, 3, kMaxN>;
  using Vec3 = Eigen::Vector3d;

  // m of the selected rows of J; false if the Cholesky route does not apply.
  static bool Value(const Jacobian& J, double* m) {
    const int n = static_cast<int>(J.cols());
    if (n < R) return false;
    const auto Jr = J.template block<R, N>(kBegin, 0, R, n);
    MatR A;
    A.noalias() = Jr.lazyProduct(Jr.transpose());
    FixedLdlt<R> f;
    return f.Compute(A, m);
  }

  // m, ∇m and (if hessian is not null) H_m; false if the Cholesky route does not apply.
  static bool Derivatives(const Jacobian& J, JointVector* grad, JointMatrix* hessian,
                          double* m_out) {
    const int n = static_cast<int>(J.cols());
    if (n < R) return false;
    const auto Jr = J.template block<R, N>(kBegin, 0, R, n);
    MatR A;
    A.noalias() = Jr.lazyProduct(Jr.transpose());
    FixedLdlt<R> f;
    double m = 0.0;
    if (!f.Compute(A, &m)) return false;
    // Yᵀ = Jᵀ S (S = A⁻¹) solved in the transposed layout, where each step of the substitutions
    // is a contiguous column operation of length n.
    RowsNT Yt = Jr.transpose();
    f.SolveInPlaceTransposed(Yt);

    // Gradient: b_k = ⟨Y, J_k⟩ = z_k · Σ_{a≥k} (v_a × Y^v_a + z_a × Y^ω_a) + v_k · u_k, with
    // u_k = Σ_{a<k} Y^v_a × z_a.
    Mat3N u(3, n);
    VecN b(n);
    {
      // Scalar code: Eigen's partly vectorised 3-vector cross products store two lanes and load
      // them back as one packet, a store-forwarding stall in this loop-carried sum.
      constexpr int kW = kHasLinear ? 3 : 0;  // column of Yᵀ where the angular rows start
      double sx = 0.0, sy = 0.0, sz = 0.0;
      for (int k = n - 1; k >= 0; --k) {
        const double* c = J.col(k).data();  // v = c[0..2], z = c[3..5]
        // One addition per component on the loop-carried chain.
        double tx = 0.0, ty = 0.0, tz = 0.0;
        if constexpr (kHasLinear) {
          const double wx = Yt(k, 0), wy = Yt(k, 1), wz = Yt(k, 2);
          tx = c[1] * wz - c[2] * wy;
          ty = c[2] * wx - c[0] * wz;
          tz = c[0] * wy - c[1] * wx;
        }
        if constexpr (kHasAngular) {
          const double wx = Yt(k, kW), wy = Yt(k, kW + 1), wz = Yt(k, kW + 2);
          tx += c[4] * wz - c[5] * wy;
          ty += c[5] * wx - c[3] * wz;
          tz += c[3] * wy - c[4] * wx;
        }
        sx += tx;
        sy += ty;
        sz += tz;
        b[k] = c[3] * sx + c[4] * sy + c[5] * sz;
      }
      double px = 0.0, py = 0.0, pz = 0.0;
      for (int k = 0; k < n; ++k) {
        u(0, k) = px;
        u(1, k) = py;
        u(2, k) = pz;
        if constexpr (kHasLinear) {
          const double* c = J.col(k).data();
          b[k] += c[0] * px + c[1] * py + c[2] * pz;
          const double wx = Yt(k, 0), wy = Yt(k, 1), wz = Yt(k, 2);
          px += wy * c[5] - wz * c[4];
          py += wz * c[3] - wx * c[5];
          pz += wx * c[4] - wy * c[3];
        }
      }
    }
    grad->resize(n);
    *grad = m * b;
    *m_out = m;
    if (hessian != nullptr) Hessian(J, f, Yt, b, u, m, hessian);
    return true;
  }

  // The Hessian from the gradient's intermediate results (b = ∇m / m, u the prefix sums). Kept
  // out of line: its workspace is large, and the gradient-only call should not set up its frame.
  [[gnu::noinline]] static void Hessian(const Jacobian& J, const FixedLdlt<R>& f, const RowsNT& Yt,
                                        const VecN& b, const Mat3N& u, double m,
                                        JointMatrix* hessian) {
    const int n = static_cast<int>(J.cols());
    const auto Jr = J.template block<R, N>(kBegin, 0, R, n);
    const RowsN Y = Yt.transpose();

    MatR S = MatR::Identity();
    f.SolveInPlace(S);
    S = 0.5 * (S + S.transpose()).eval();

    // C_k = Z_k B_k − [v_k]× F_k (translation rows).
    std::array<MatR, kMaxN> C;
    {
      Eigen::Matrix<double, 3, R> F = Eigen::Matrix<double, 3, R>::Zero();
      for (int k = 0; k < n; ++k) {
        if constexpr (kHasLinear) {
          const Vec3 v = J.col(k).template head<3>();
          for (int c = 0; c < R; ++c) C[k].col(c).template head<3>() = F.col(c).cross(v);
          F.noalias() += J.col(k).template tail<3>() * Y.col(k).transpose();
        }
      }
      MatR B = MatR::Zero();
      for (int k = n - 1; k >= 0; --k) {
        B.noalias() += Jr.col(k) * Y.col(k).transpose();
        const Vec3 z = J.col(k).template tail<3>();
        for (int c = 0; c < R; ++c) {
          if constexpr (R == 6) {
            C[k].col(c).template head<3>() += z.cross(B.col(c).template head<3>());
            C[k].col(c).template tail<3>() = z.cross(B.col(c).template tail<3>());
          } else if constexpr (kHasLinear) {
            C[k].col(c) += z.cross(B.col(c));
          } else {
            C[k].col(c) = z.cross(B.col(c));
          }
        }
      }
    }

    // Null-space term: Z with Z Zᵀ = I − N by a pivoted Cholesky of rank n − R, then
    // X_i = J_i Z and SX_i = S X_i.
    const int d = n - R;
    using RowsD = Eigen::Matrix<double, R, D, 0, R, kMaxD>;
    std::array<RowsD, kMaxN> X;
    std::array<RowsD, kMaxN> SX;
    if (d > 0) {
      Eigen::Matrix<double, N, D, 0, kMaxN, kMaxD> Z(n, d);
      if (d == 1) {
        // I − N = ζ ζᵀ: the column with the largest diagonal entry, scaled.
        int p = 0;
        double best = -1.0;
        for (int a = 0; a < n; ++a) {
          const double diag = 1.0 - Jr.col(a).dot(Y.col(a));
          if (diag > best) {
            best = diag;
            p = a;
          }
        }
        Z.col(0).noalias() = -(Jr.transpose().lazyProduct(Y.col(p)));
        Z(p, 0) += 1.0;
        Z.col(0) /= std::sqrt(std::max(Z(p, 0), std::numeric_limits<double>::min()));
      } else {
        Eigen::Matrix<double, N, N, 0, kMaxN, kMaxN> G(n, n);
        G.noalias() = -(Jr.transpose().lazyProduct(Y));
        G.diagonal().array() += 1.0;
        for (int j = 0; j < d; ++j) {
          int p = 0;
          G.diagonal().maxCoeff(&p);
          const double pivot = std::sqrt(std::max(G(p, p), std::numeric_limits<double>::min()));
          Z.col(j) = G.col(p) / pivot;
          G.noalias() -= Z.col(j) * Z.col(j).transpose();
        }
      }
      for (int i = 0; i < n; ++i) X[i].resize(R, d);
      for (int j = 0; j < d; ++j) {
        // Suffix sums Σ_{a≥i} ζ_a v_a, Σ_{a≥i} ζ_a z_a, then the prefix Σ_{a<i} ζ_a z_a.
        Vec3 sv = Vec3::Zero(), sz = Vec3::Zero();
        for (int i = n - 1; i >= 0; --i) {
          const double zeta = Z(i, j);
          sv += zeta * J.col(i).template head<3>();
          sz += zeta * J.col(i).template tail<3>();
          const Vec3 z = J.col(i).template tail<3>();
          if constexpr (kHasLinear) X[i].col(j).template head<3>() = z.cross(sv);
          if constexpr (kHasAngular) X[i].col(j).template tail<3>() = z.cross(sz);
        }
        if constexpr (kHasLinear) {
          Vec3 pz = Vec3::Zero();
          for (int i = 0; i < n; ++i) {
            X[i].col(j).template head<3>() += pz.cross(J.col(i).template head<3>());
            pz += Z(i, j) * J.col(i).template tail<3>();
          }
        }
      }
      for (int i = 0; i < n; ++i) {
        SX[i].resize(R, d);
        SX[i].noalias() = S.lazyProduct(X[i]);
      }
    }

    // Second-derivative term: u_s (above), the prefix sums Mp_a = Σ_{b<a} Y^v_b z_bᵀ, and the
    // suffix sums T_t.
    std::array<Eigen::Matrix3d, kMaxN + 1> Mp;
    std::array<Eigen::Matrix3d, kMaxN> T;
    if constexpr (kHasLinear) {
      Mp[0].setZero();
      for (int a = 0; a < n; ++a) {
        Mp[a + 1].noalias() = Mp[a] + Lin(Y, a) * J.col(a).template tail<3>().transpose();
      }
    }
    {
      Eigen::Matrix3d angular_suffix = Eigen::Matrix3d::Zero();  // Σ_{a>t} Y^ω_a z_aᵀ
      Eigen::Matrix3d linear_suffix = Eigen::Matrix3d::Zero();   // Σ_{a≥t} Y^v_a v_aᵀ
      for (int t = n - 1; t >= 0; --t) {
        if constexpr (kHasLinear) {
          linear_suffix.noalias() += Lin(Y, t) * J.col(t).template head<3>().transpose();
        }
        T[t] = linear_suffix + angular_suffix;
        if constexpr (kHasAngular) {
          angular_suffix.noalias() += Ang(Y, t) * J.col(t).template tail<3>().transpose();
        }
      }
    }

    hessian->resize(n, n);
    for (int t = 0; t < n; ++t) {
      const Vec3 z_t = J.col(t).template tail<3>();
      const Vec3 v_t = J.col(t).template head<3>();
      const double trace_T = T[t].trace();
      const Vec3 Tz = T[t].transpose() * z_t;  // T_tᵀ z_t
      for (int s = 0; s <= t; ++s) {
        const Vec3 z_s = J.col(s).template tail<3>();
        double second = Tz.dot(z_s) - z_s.dot(z_t) * trace_T;
        if constexpr (kHasLinear) {
          const Eigen::Matrix3d M = Mp[t] - Mp[s];
          second += u.col(s).dot(z_s.cross(v_t)) + z_s.dot(v_t) * M.trace() - v_t.dot(M * z_s);
        }
        const double tr_CC = C[s].cwiseProduct(C[t].transpose()).sum();
        double null_term = 0.0;
        if (d > 0) null_term = X[s].cwiseProduct(SX[t]).sum();
        const double h = m * (b[s] * b[t] - tr_CC + null_term + second);
        (*hessian)(s, t) = h;
        (*hessian)(t, s) = h;
      }
    }
  }

  // The linear and angular parts of column a of Y (only when selected).
  static Vec3 Lin(const RowsN& Y, int a) { return Y.col(a).template head<3>(); }
  static Vec3 Ang(const RowsN& Y, int a) { return Y.col(a).template tail<3>(); }
  static Vec3 LinT(const RowsNT& Yt, int a) { return Yt.row(a).template head<3>().transpose(); }
  static Vec3 AngT(const RowsNT& Yt, int a) { return Yt.row(a).template tail<3>().transpose(); }
};

template <ManipulabilityRows Rows>
bool FastValueRows(const Jacobian& J, double* m) {
  if (J.cols() == 7) return FastKernel<Rows, 7>::Value(J, m);
  return FastKernel<Rows, Eigen::Dynamic>::Value(J, m);
}

bool FastValue(ManipulabilityRows rows, const Jacobian& J, double* m) {
  switch (rows) {
    case ManipulabilityRows::kAll:
      return FastValueRows<ManipulabilityRows::kAll>(J, m);
    case ManipulabilityRows::kTranslation:
      return FastValueRows<ManipulabilityRows::kTranslation>(J, m);
    case ManipulabilityRows::kRotation:
      return FastValueRows<ManipulabilityRows::kRotation>(J, m);
  }
  return false;
}

template <ManipulabilityRows Rows>
bool FastDerivativesRows(const Jacobian& J, JointVector* grad, JointMatrix* hessian, double* m) {
  if (J.cols() == 7) return FastKernel<Rows, 7>::Derivatives(J, grad, hessian, m);
  return FastKernel<Rows, Eigen::Dynamic>::Derivatives(J, grad, hessian, m);
}

bool FastDerivatives(ManipulabilityRows rows, const Jacobian& J, JointVector* grad,
                     JointMatrix* hessian, double* m) {
  switch (rows) {
    case ManipulabilityRows::kAll:
      return FastDerivativesRows<ManipulabilityRows::kAll>(J, grad, hessian, m);
    case ManipulabilityRows::kTranslation:
      return FastDerivativesRows<ManipulabilityRows::kTranslation>(J, grad, hessian, m);
    case ManipulabilityRows::kRotation:
      return FastDerivativesRows<ManipulabilityRows::kRotation>(J, grad, hessian, m);
  }
  return false;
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
  double m = 0.0;
  if (FastValue(rows, J, &m)) return m;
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
  double m = 0.0;
  if (options_.fast_kernels && FastValue(options_.rows, J_, &m)) return m;
  // The singular-value route (J ill-conditioned or rank-deficient).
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
  {
    double m = 0.0;
    if (options_.fast_kernels && FastDerivatives(options_.rows, J, grad, hessian, &m)) {
      return m;
    }
  }
  // The general route, taken when J is ill-conditioned or rank-deficient (and the reference
  // the fast kernels were checked against): J_k and ∂²J/∂q_i∂q_k formed explicitly.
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
