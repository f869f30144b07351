#include "engine/plant/plant.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "ik/errors.h"

namespace reflex::engine::plant {

Plant::Plant(int num_joints, int num_samples) : num_samples_(num_samples) {
  if (num_joints < 1 || num_joints > ik::kMaxJoints) {
    throw InputError("Plant: num_joints is " + std::to_string(num_joints) + "; it must be in [1, " +
                     std::to_string(ik::kMaxJoints) + "].");
  }
  if (num_samples < 1 || num_samples > kMaxStepSamples) {
    throw InputError("Plant: num_step_samples is " + std::to_string(num_samples) +
                     "; it must be in [1, " + std::to_string(kMaxStepSamples) + "].");
  }
  q_.setZero(num_joints);
  qdot_.setZero(num_joints);
  tau_.setZero(num_joints);
  for (int k = 0; k <= kMaxStepSamples; ++k) {
    sample_q_[k].setZero(num_joints);
    sample_qdot_[k].setZero(num_joints);
  }
}

void Plant::BeginSamples(double dt) {
  samples_valid_ = false;
  sample_dt_ = dt / num_samples_;
}

void Plant::RecordSample(int k, const JointVector& q, const JointVector& qdot) {
  sample_q_[k] = q;
  sample_qdot_[k] = qdot;
}

bool Plant::SampleWithinLastStep(double s, JointVector* q, JointVector* qdot) const {
  if (!samples_valid_ || !(s >= 0.0 && s <= 1.0)) return false;
  const double x = s * num_samples_;
  const int k = std::min(static_cast<int>(std::floor(x)), num_samples_ - 1);
  const double u = x - k;  // In [0, 1] inside interval k.
  const double h = sample_dt_;
  // Cubic Hermite basis on [0, 1] and its derivative.
  const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u);
  const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
  const JointVector& q0 = sample_q_[k];
  const JointVector& q1 = sample_q_[k + 1];
  const JointVector& v0 = sample_qdot_[k];
  const JointVector& v1 = sample_qdot_[k + 1];
  if (q != nullptr) *q = h00 * q0 + (h10 * h) * v0 + h01 * q1 + (h11 * h) * v1;
  if (qdot != nullptr) {
    const double d00 = 6 * u * (u - 1), d10 = (1 - u) * (1 - 3 * u);
    const double d01 = -d00, d11 = u * (3 * u - 2);
    *qdot = (d00 / h) * q0 + d10 * v0 + (d01 / h) * q1 + d11 * v1;
  }
  return true;
}

PlantStepStatus Plant::CheckStepInput(const Eigen::Ref<const Eigen::VectorXd>& command_qdot,
                                      double dt) const {
  PlantStepStatus status;
  status.time = time_;
  if (command_qdot.size() != q_.size()) {
    status.code = PlantStepStatus::Code::kInvalidInput;
    status.message = "Plant::Step: command_qdot has " + std::to_string(command_qdot.size()) +
                     " entries; the plant has " + std::to_string(q_.size()) + " joints.";
  } else if (!command_qdot.allFinite()) {
    status.code = PlantStepStatus::Code::kInvalidInput;
    status.message = "Plant::Step: command_qdot is not finite at t = " + std::to_string(time_) +
                     " s; the plant was not stepped.";
  } else if (!std::isfinite(dt) || !(dt > 0.0)) {
    status.code = PlantStepStatus::Code::kInvalidInput;
    status.message = "Plant::Step: dt = " + std::to_string(dt) +
                     " s; it must be finite and positive. The plant was not stepped.";
  }
  return status;
}

void Plant::CheckResetInput(const Eigen::Ref<const Eigen::VectorXd>& q0,
                            const Eigen::Ref<const Eigen::VectorXd>& qdot0) const {
  if (q0.size() != q_.size() || qdot0.size() != q_.size()) {
    throw InputError("Plant::Reset: q0 has " + std::to_string(q0.size()) + " and qdot0 has " +
                     std::to_string(qdot0.size()) + " entries; the plant has " +
                     std::to_string(q_.size()) + " joints.");
  }
  if (!q0.allFinite() || !qdot0.allFinite()) {
    throw InputError("Plant::Reset: q0 and qdot0 must be finite.");
  }
}

}  // namespace reflex::engine::plant
