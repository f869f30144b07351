#pragma once

/// @file
/// A box on three components of the hand's twist J q̇ (rows 0–2 of the tip Jacobian: the linear
/// velocity [m/s]; rows 3–5: the angular velocity [rad/s]; base frame): −c ≤ (J_r q̇)_k ≤ c for
/// each axis k, three rows, hard in every form (a reference faster than the cap makes the strict
/// problem infeasible; the relaxed fallback slows the hand, δ taking up the difference). The box
/// contains the norm ball, so the speed itself is at most √3 · c. The rows of the kinds
/// hand_speed (linear) and hand_angular_speed (angular), each declared in its own .cc file.

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "ik/constraints/constraint_block.h"

namespace reflex::ik::constraints {

class HandTwistBox final : public ConstraintBlock {
 public:
  /// @param kind the block's name (a string literal), @p first_twist_row 0 (linear) or 3
  /// (angular), @p row_name e.g. "hand speed" (rows are named "<row_name> x lower"), @p cap > 0.
  HandTwistBox(const char* kind, int first_twist_row, const char* row_name, int n, double cap)
      : ConstraintBlock(kind, 3), first_(first_twist_row), row_name_(row_name), cap_(cap) {
    J_.setZero(3, n);
    size_ = 3;
  }

  void Build(const ConstraintInputs& in, TickDiagnostics*) override {
    J_ = in.J->middleRows<3>(first_);
  }

  void Fill(const QpVariableLayout& v, QpForm, int first_row, qp::QpProblem* p) const override {
    p->A.block(first_row, 0, 3, v.n) = J_;
    p->lbA.segment(first_row, 3).setConstant(-cap_);
    p->ubA.segment(first_row, 3).setConstant(cap_);
  }

  double Violation(int r, const JointVector& qdot) const override {
    return std::max(0.0, std::abs(J_.row(r).dot(qdot)) - cap_);
  }
  qp::QpSide ViolatedSide(int r, const JointVector& qdot) const override {
    return J_.row(r).dot(qdot) < 0.0 ? qp::QpSide::kLower : qp::QpSide::kUpper;
  }
  RowCheck Check(QpForm) const override { return RowCheck::kChecked; }
  std::string RowName(int key, qp::QpSide side, const QpRowNames&) const override {
    const char* axis[3] = {"x", "y", "z"};
    std::string name = std::string(row_name_) + " " + (key >= 0 && key < 3 ? axis[key] : "?");
    if (side == qp::QpSide::kLower) name += " lower";
    if (side == qp::QpSide::kUpper) name += " upper";
    return name;
  }

 private:
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> J_;
  int first_;
  const char* row_name_;
  double cap_;
};

}  // namespace reflex::ik::constraints
