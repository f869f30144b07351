#include "engine/plant/kinematic_plant.h"

namespace reflex::engine::plant {

KinematicPlant::KinematicPlant(int num_joints, int num_step_samples)
    : Plant(num_joints, num_step_samples) {}

void KinematicPlant::Reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                           const Eigen::Ref<const Eigen::VectorXd>& qdot0) {
  CheckResetInput(q0, qdot0);
  q_ = q0;
  qdot_ = qdot0;
  tau_.setZero();
  time_ = 0.0;
  EndSamples(false);
}

PlantStepStatus KinematicPlant::Step(const Eigen::Ref<const Eigen::VectorXd>& command_qdot,
                                     double dt) {
  PlantStepStatus status = CheckStepInput(command_qdot, dt);
  if (!status.ok()) return status;
  BeginSamples(dt);
  const JointVector q_start = q_;
  qdot_ = command_qdot;
  const int samples = num_step_samples();
  for (int k = 0; k <= samples; ++k) {
    const JointVector q_k = q_start + (dt * k / samples) * qdot_;
    RecordSample(k, q_k, qdot_);
  }
  q_ = q_start + dt * qdot_;
  time_ += dt;
  EndSamples(true);
  status.time = time_;
  return status;
}

}  // namespace reflex::engine::plant
