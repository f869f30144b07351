#pragma once

/// @file
/// The collision-avoidance input of ik::IkController: one link–obstacle (or link–body) pair from
/// the world's distance query. A header of its own, so that the world (world/collision) can fill
/// these rows without including the controller.

#include <Eigen/Core>

#include "ik/kinematic_chain.h"

namespace reflex::ik {

/// The linear rows of a point Jacobian, 3 × n (n ≤ kMaxJoints), fixed capacity.
using PointJacobianRows = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;

/// One link–obstacle pair from the world's distance query.
struct CollisionRow {
  double distance = 0.0;                              ///< Signed d (negative when penetrating).
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< Unit n, from p₂ (obstacle) to p₁.
  PointJacobianRows J_p1;                             ///< Linear rows of J(q, p₁), 3 × n, in B.
  Eigen::Vector3d obstacle_velocity = Eigen::Vector3d::Zero();  ///< Velocity of p₂ in B.
  /// Caller's identifier of the pair (≥ 0), echoed in diagnostics and used to carry the warm
  /// start; names are given once, at set-up (IkController::SetCollisionPairNames). −1: none.
  int id = -1;
};

}  // namespace reflex::ik
