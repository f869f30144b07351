#pragma once

/// @file
/// The ideal kinematic plant: the joints follow the velocity command exactly.

#include <Eigen/Core>

#include "engine/plant/plant.h"

namespace reflex::engine::plant {

/// q(t + T) = q(t) + q̇_cmd·T, q̇ = q̇_cmd, τ = 0: the idealised plant of the paper. No limits
/// are applied (joint or velocity limits are the controller's job).
class KinematicPlant final : public Plant {
 public:
  /// @throws std::exception (reflex::InputError) if num_joints is not in [1, kMaxJoints] or
  /// num_step_samples not in [1, kMaxStepSamples].
  explicit KinematicPlant(int num_joints, int num_step_samples = 20);

  int num_joints() const override { return static_cast<int>(q_.size()); }
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
             const Eigen::Ref<const Eigen::VectorXd>& qdot0) override;
  PlantStepStatus Step(const Eigen::Ref<const Eigen::VectorXd>& command_qdot, double dt) override;
};

}  // namespace reflex::engine::plant
