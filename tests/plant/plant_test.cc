// The plants: the kinematic plant's exact update, the rigid plant's physics (energy
// conservation, gravity compensation, servo time constants, effort limits), the series-elastic
// plant's steady state, sub-step sampling, and error reporting.

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "engine/plant/kinematic_plant.h"
#include "engine/plant/plant_registry.h"
#include "engine/plant/rigid_plant.h"
#include "engine/plant/series_elastic_plant.h"
#include "ik/errors.h"
#include "tests/plant/plant_test_util.h"

namespace reflex::engine::plant {
namespace {

constexpr double kTick = 0.01;  // The controller's 10 ms tick.

double TotalEnergy(const plant::RigidBodyDynamics& dyn, const ik::JointVector& q,
                   const ik::JointVector& v) {
  return dyn.KineticEnergy(q, v) + dyn.PotentialEnergy(q);
}

// The plant registry: every PlantKind has one entry with a unique name, a doc, its keys and a
// factory that builds a plant of that kind for the chain; the dynamic plants say so.
TEST(PlantRegistryTest, EveryKindIsRegisteredOnceAndBuildsItsPlant) {
  const ik::ChainDescription chain = testing::BaxterLeftArm();
  std::vector<std::string> names;
  for (const PlantKind kind :
       {PlantKind::kKinematic, PlantKind::kRigid, PlantKind::kSeriesElastic}) {
    const PlantEntry& entry = PlantFor(kind);
    EXPECT_EQ(entry.kind, kind);
    EXPECT_EQ(FindPlant(entry.name), &entry);
    EXPECT_EQ(std::string(ToString(kind)), entry.name);
    EXPECT_FALSE(entry.doc.empty()) << entry.name;
    EXPECT_FALSE(entry.keys.empty()) << entry.name;
    ASSERT_NE(entry.make, nullptr) << entry.name;
    DynamicPlantOptions options;
    options.servo = ServoMode::kGravityCompensatedPd;
    const std::unique_ptr<Plant> plant = entry.make(chain, options, SeriesElasticOptions());
    ASSERT_NE(plant, nullptr);
    EXPECT_EQ(plant->num_joints(), 7) << entry.name;
    EXPECT_EQ(dynamic_cast<const DynamicPlant*>(plant.get()) != nullptr, entry.dynamic)
        << entry.name;
    EXPECT_EQ(dynamic_cast<const SeriesElasticPlant*>(plant.get()) != nullptr,
              kind == PlantKind::kSeriesElastic);
    names.push_back(entry.name);
  }
  EXPECT_EQ(Plants().size(), names.size());
  EXPECT_EQ(FindPlant("spring"), nullptr);
  EXPECT_THROW(PlantFor(static_cast<PlantKind>(99)), InputError);
}

TEST(KinematicPlantTest, AdvancesExactlyByQdotTimesT) {
  plant::KinematicPlant plant(7);
  const Eigen::VectorXd q0 = testing::BaxterNeutral();
  plant.Reset(q0, Eigen::VectorXd::Zero(7));
  Eigen::VectorXd v(7);
  v << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  ik::JointVector expected = q0;
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(plant.Step(v, kTick).ok());
    expected = expected + kTick * v;
    for (int i = 0; i < 7; ++i) EXPECT_EQ(plant.q()[i], expected[i]);
    EXPECT_EQ(plant.qdot(), ik::JointVector(v));
    EXPECT_EQ(plant.tau(), ik::JointVector(ik::JointVector::Zero(7)));
  }
  EXPECT_NEAR(plant.time(), 10 * kTick, 1e-15);
  ik::JointVector q_mid;
  ASSERT_TRUE(plant.SampleWithinLastStep(0.25, &q_mid));
  EXPECT_LT((q_mid - (expected - 0.75 * kTick * v)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_FALSE(plant.SampleWithinLastStep(1.5, &q_mid));
  EXPECT_FALSE(plant.Step(Eigen::VectorXd::Constant(7, NAN), kTick).ok());
}

// Passive arm (zero torque, no damping or friction), falling from the neutral pose under
// gravity: total energy T + V is conserved. With rtol 1e-11 / atol 1e-12 the integrator's global
// error over 2 s (a few thousand steps) is ≲ 1e-8 of the state scale, so the energy must stay
// within 1e-6 of the energy exchanged (max T); a modelling error (a wrong Coriolis term, M or
// g inconsistent with the energies) shows up at O(1).
TEST(RigidPlantTest, PassiveArmConservesTotalEnergyOver2s) {
  plant::DynamicPlantOptions options;
  options.servo = plant::ServoMode::kZeroTorque;
  options.joint_losses = false;
  options.clip_to_effort_limits = false;
  options.cvode.relative_tolerance = 1e-11;
  options.cvode.absolute_tolerance = 1e-12;
  options.rate_tolerance_factor = 1.0;  // 1e-12 on the velocities too.
  options.cvode.max_steps = 100000;
  plant::RigidPlant plant(testing::BaxterLeftArm(), options);
  Eigen::VectorXd v0(7);
  v0 << 0.3, 0, -0.5, 0.2, 0.8, 0, -1.0;
  plant.Reset(testing::BaxterNeutral(), v0);
  const double E0 = TotalEnergy(plant.dynamics(), plant.q(), plant.qdot());
  double max_T = 0, worst = 0;
  for (int k = 0; k < 200; ++k) {
    const plant::PlantStepStatus status = plant.Step(Eigen::VectorXd::Zero(7), kTick);
    ASSERT_TRUE(status.ok()) << status.message;
    max_T = std::max(max_T, plant.dynamics().KineticEnergy(plant.q(), plant.qdot()));
    worst = std::max(worst, std::abs(TotalEnergy(plant.dynamics(), plant.q(), plant.qdot()) - E0));
  }
  EXPECT_GT(max_T, 10.0);  // The arm really falls: tens of joules are exchanged.
  EXPECT_LT(worst, 1e-6 * max_T) << "max_T = " << max_T;
}

// Gravity compensation alone (zero command): τ = g(q) − K_v q̇ balances gravity exactly at
// q̇ = 0, so the arm stays; any drift is integration error (~atol) only.
TEST(RigidPlantTest, GravityCompensationHoldsAPoseFor1s) {
  plant::RigidPlant plant(testing::BaxterLeftArm());
  const Eigen::VectorXd q0 = testing::BaxterNeutral();
  plant.Reset(q0, Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(plant.Step(Eigen::VectorXd::Zero(7), kTick).ok());
  EXPECT_LT((plant.q() - q0).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(plant.qdot().cwiseAbs().maxCoeff(), 1e-6);
  ik::JointVector g;
  plant.dynamics().GravityTorques(q0, &g);
  EXPECT_LT((plant.tau() - g).cwiseAbs().maxCoeff(), 1e-6);
}

// Eigen-decomposition of S = W M⁻¹ W, W = (K_v + D)^½, whose eigenvalues are the rates of the
// linearised decentralised servo, A = M⁻¹(K_v + D) (see the decentralised-step test).
Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ServoModes(const plant::DynamicPlant& plant,
                                                          const Eigen::VectorXd& q) {
  ik::JointMatrix M;
  plant.dynamics().MassMatrix(q, &M);
  const Eigen::VectorXd w = (plant.kv() + plant.damping()).cwiseSqrt();
  const Eigen::MatrixXd S = w.asDiagonal() * Eigen::MatrixXd(M).inverse() * w.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S);
}

// The time at which component `joint` of the velocity first reaches 63.2 % (1 − 1/e) of a step
// of size `step`, by linear interpolation between 0.1 ms ticks.
double SixtyThreePercentTime(plant::Plant* plant, const Eigen::VectorXd& command, int joint,
                             double horizon) {
  const double dt = 1e-4;
  const double target = (1 - std::exp(-1.0)) * command[joint];
  double previous = plant->qdot()[joint];
  for (int k = 0; k * dt < horizon; ++k) {
    const plant::PlantStepStatus status = plant->Step(command, dt);
    EXPECT_TRUE(status.ok()) << status.message;
    const double now = plant->qdot()[joint];
    if ((now - target) * (previous - target) <= 0 && now != previous) {
      return (k + (target - previous) / (now - previous)) * dt;
    }
    previous = now;
  }
  return std::numeric_limits<double>::infinity();
}

// Computed torque: τ = b + D q̇ + M(q)(q̇_cmd − q̇)/τ_servo makes every joint an exact first-order
// lag with time constant τ_servo (the step is small enough that no torque saturates), so the
// 63 % time must be τ_servo; 20 % leaves room only for the interpolation between samples.
TEST(RigidPlantTest, ComputedTorqueVelocityStepHasTheServoTimeConstant) {
  plant::DynamicPlantOptions options;
  options.servo = plant::ServoMode::kComputedTorque;
  options.nominal_q = testing::BaxterNeutral();
  for (int joint = 0; joint < 7; ++joint) {
    SCOPED_TRACE(joint);
    plant::RigidPlant plant(testing::BaxterLeftArm(), options);
    plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
    const Eigen::VectorXd command = 0.05 * Eigen::VectorXd::Unit(7, joint);
    const double t63 = SixtyThreePercentTime(&plant, command, joint, 0.05);
    EXPECT_NEAR(t63, options.servo_time_constant, 0.2 * options.servo_time_constant);
  }
}

// Decentralised PD (the default): with the damping fed forward and gravity compensated, the
// velocity error e = q̇ − q̇_cmd obeys M ė = −(K_v + D) e + O(|q̇|²) (Coriolis, quadratic in a
// small step) with M ≈ M(q0) over the few ms of the response. So the predicted response of
// joint i to a unit step on joint i is 1 − [exp(−A t)]_ii, A = M⁻¹(K_v + D). With
// W = (K_v + D)^½ and S = W M⁻¹ W = V Λ Vᵀ, exp(−A t) = W⁻¹ V e^{−Λt} Vᵀ W, so
// [exp(−At)]_ii = Σ_k V_ik² e^{−λ_k t}: decreasing, and its 1/e time is found by bisection.
// (Alone, joint i would have time constant M_ii/(K_v,i + d_i) = τ_servo/(1 + d_i τ_servo/M_ii);
// coupling through M's off-diagonal makes the first moments faster.) Measured and predicted 63 %
// times must agree to 10 %.
TEST(RigidPlantTest, DecentralisedVelocityStepFollowsTheLinearisedServoModel) {
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  const Eigen::VectorXd q0 = testing::BaxterNeutral();
  for (int joint = 0; joint < 7; ++joint) {
    SCOPED_TRACE(joint);
    plant::RigidPlant plant(testing::BaxterLeftArm(), options);
    plant.Reset(q0, Eigen::VectorXd::Zero(7));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig = ServoModes(plant, q0);
    auto remaining = [&](double t) {
      double sum = 0;
      for (int k = 0; k < 7; ++k) {
        sum += eig.eigenvectors()(joint, k) * eig.eigenvectors()(joint, k) *
               std::exp(-eig.eigenvalues()[k] * t);
      }
      return sum;
    };
    double lo = 0, hi = 1;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (remaining(mid) > std::exp(-1.0) ? lo : hi) = mid;
    }
    const double predicted = 0.5 * (lo + hi);
    const Eigen::VectorXd command = 0.02 * Eigen::VectorXd::Unit(7, joint);
    const double measured = SixtyThreePercentTime(&plant, command, joint, 0.05);
    EXPECT_NEAR(measured, predicted, 0.1 * predicted);
    // The design intent: no joint slower than τ_servo (the URDF damping of 0.7 N·m·s/rad and
    // the coupling only make the light wrist joints faster: M_ii(w2) ≈ 6e-4 kg·m²).
    EXPECT_LT(predicted, 1.05 * options.servo_time_constant);
    RecordProperty("t63_joint_" + std::to_string(joint) + "_us",
                   std::to_string(static_cast<int>(1e6 * measured)));
  }
}

TEST(RigidPlantTest, TorquesNeverExceedEffortLimits) {
  const ik::ChainDescription chain = testing::BaxterLeftArm();
  plant::RigidPlant plant(chain);
  plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 1.5, -1.5, 1.5, 1.5, -4, 4, 4;  // The URDF velocity limits: saturates the servo.
  bool saturated = false;
  for (int k = 0; k < 30; ++k) {
    ASSERT_TRUE(plant.Step(k < 15 ? command : Eigen::VectorXd(-command), kTick).ok());
    for (int i = 0; i < 7; ++i) {
      EXPECT_LE(std::abs(plant.tau()[i]), chain.joints[i].limits.effort) << i;
      saturated = saturated || std::abs(plant.tau()[i]) == chain.joints[i].limits.effort;
    }
  }
  EXPECT_TRUE(saturated);  // The test exercised the clipping.
  // The servo law itself at random states.
  std::mt19937_64 rng(1);
  ik::JointVector tau;
  for (int k = 0; k < 200; ++k) {
    ik::JointVector q(7), v(7);
    for (int i = 0; i < 7; ++i) {
      q[i] = testing::Uniform(&rng, chain.joints[i].limits.lower, chain.joints[i].limits.upper);
      v[i] = testing::Uniform(&rng, -5, 5);
    }
    plant.ServoTorque(0.0, q, v, true, &tau);
    for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(tau[i]), chain.joints[i].limits.effort);
  }
}

// SampleWithinLastStep against the state reached by stepping exactly to that time.
TEST(RigidPlantTest, SamplesWithinAStepMatchTheTrajectory) {
  Eigen::VectorXd command(7);
  command << 0.3, -0.2, 0.4, 0.5, -0.6, 0.7, 0.8;
  // This checks the interpolation, so the integration error must stay well below its bound:
  // tolerances tighter than the defaults.
  plant::DynamicPlantOptions options;
  options.cvode.relative_tolerance = 1e-8;
  options.cvode.absolute_tolerance = 1e-10;
  options.rate_tolerance_factor = 1.0;
  plant::RigidPlant a(testing::BaxterLeftArm(), options);
  plant::RigidPlant b(testing::BaxterLeftArm(), options);
  a.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  b.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  ASSERT_TRUE(a.Step(command, kTick).ok());
  const double lambda_max = ServoModes(a, testing::BaxterNeutral()).eigenvalues().maxCoeff();
  const double h = kTick / a.num_step_samples();
  const double hl3 = std::pow(h * lambda_max, 3);
  const double vmax = command.cwiseAbs().maxCoeff();
  for (double s : {0.0, 0.137, 0.5, 0.81, 1.0}) {
    SCOPED_TRACE(s);
    b.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
    ik::JointVector q_s, v_s;
    ASSERT_TRUE(a.SampleWithinLastStep(s, &q_s, &v_s));
    if (s > 0) {
      ASSERT_TRUE(b.Step(command, s * kTick).ok());
    }
    // Both are CVODE solutions at rtol 1e-8 (errors ≈ 1e-9). Cubic Hermite interpolation over
    // h = 0.5 ms has error ≤ h⁴/384·|q⁗| in q and ≤ (√3/216) h³ |q⁗| in q̇. After the step the
    // velocity error decays through the servo modes, q̇ − q̇_cmd = −Σ c_k e^{−λ_k t}, so
    // |q⁗| ≤ λ_max³ |q̇_cmd|: the fastest mode (the light wrist, λ ≈ 1/0.7 ms) sets the bound.
    EXPECT_LT((q_s - b.q()).cwiseAbs().maxCoeff(), h * hl3 * vmax / 384 + 1e-8);
    EXPECT_LT((v_s - b.qdot()).cwiseAbs().maxCoeff(), std::sqrt(3.0) / 216 * hl3 * vmax + 1e-7);
  }
}

// Closed-loop-like command sequences of 1 s (100 ticks, the command changing at every tick):
//  0: the benchmark's slow sinusoid, cos(0.05 k)·c, |q̇_cmd| ≤ 0.4 rad/s;
//  1: the command of a joint-space tracking loop, q̇_ref(t) + 20 s⁻¹ (q_ref(t) − q), on
//     sinusoids of 0.08–0.15 rad at 3–9 rad/s (|q̇_cmd| up to 1.1 rad/s, changes up to
//     0.1 rad/s per tick), recorded from a tight-tolerance closed loop.
// Replayed open loop, so integration errors accumulate instead of being fed back.
template <typename PlantType>
std::vector<Eigen::VectorXd> CommandSequence(int which) {
  std::vector<Eigen::VectorXd> commands;
  Eigen::VectorXd c(7), amplitude(7), omega(7), phase(7);
  c << 0.2, -0.1, 0.3, 0.2, -0.3, 0.3, 0.4;
  amplitude << 0.15, 0.125, 0.15, 0.15, 0.1, 0.1, 0.125;
  omega << 3.1, 4.3, 5.2, 3.7, 6.1, 7.3, 8.9;
  phase << 0.0, 1.0, 2.0, 0.5, 1.5, 2.5, 3.0;
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  options.cvode.relative_tolerance = 1e-10;
  options.cvode.absolute_tolerance = 1e-12;
  options.rate_tolerance_factor = 1.0;
  options.cvode.max_steps = 100000;
  PlantType plant(testing::BaxterLeftArm(), options);
  plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 100; ++k) {
    const double t = k * kTick;
    Eigen::VectorXd command(7);
    if (which == 0) {
      command = std::cos(0.05 * k) * c;
    } else {
      for (int i = 0; i < 7; ++i) {
        const double q_ref =
            testing::BaxterNeutral()[i] +
            amplitude[i] * (std::sin(omega[i] * t + phase[i]) - std::sin(phase[i]));
        command[i] = amplitude[i] * omega[i] * std::cos(omega[i] * t + phase[i]) +
                     20.0 * (q_ref - plant.q()[i]);
      }
    }
    commands.push_back(command);
    EXPECT_TRUE(plant.Step(command, kTick).ok());
  }
  return commands;
}

struct TrajectoryError {
  double q = 0, qdot = 0;
};

std::string Scientific(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2e", x);
  return text;
}

// The largest tick-end differences in q and q̇ between `options` and a tight reference (rtol
// 1e-10, atol 1e-12 on every state, no predictor; its own error is ≈ 1e-11, which the old
// defaults rtol 1e-8 / atol 1e-10 already showed at 3e-10) over the same command sequence.
template <typename PlantType>
TrajectoryError ErrorAgainstReference(const plant::DynamicPlantOptions& options,
                                      const std::vector<Eigen::VectorXd>& commands) {
  plant::DynamicPlantOptions reference_options;
  reference_options.nominal_q = options.nominal_q;
  reference_options.cvode.relative_tolerance = 1e-10;
  reference_options.cvode.absolute_tolerance = 1e-12;
  reference_options.rate_tolerance_factor = 1.0;
  reference_options.cvode.max_steps = 100000;
  reference_options.servo_response_predictor = false;
  PlantType reference(testing::BaxterLeftArm(), reference_options);
  PlantType plant(testing::BaxterLeftArm(), options);
  reference.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  TrajectoryError error;
  for (const Eigen::VectorXd& command : commands) {
    const plant::PlantStepStatus a = reference.Step(command, kTick);
    const plant::PlantStepStatus b = plant.Step(command, kTick);
    EXPECT_TRUE(a.ok() && b.ok()) << a.message << b.message;
    error.q = std::max(error.q, (plant.q() - reference.q()).cwiseAbs().maxCoeff());
    error.qdot = std::max(error.qdot, (plant.qdot() - reference.qdot()).cwiseAbs().maxCoeff());
  }
  return error;
}

// The default tolerances (rtol 1e-6, atol 1e-8 rad on angles, 3e-7 (rigid) or 1e-6 rad/s on
// rates) against the
// reference. CVODE holds each internal step's local error to about the tolerances (WRMS norm);
// with 5–50 steps per tick over 100 ticks and no feedback to correct them, the errors add up to
// O(10²) times the angle tolerance at worst. Bounds: 1e-6 rad in q (1 µm at Baxter's 1 m reach,
// a hundredth of the controller's 1e-4 m drift budget) and 3e-5 rad/s in q̇ (30–100 times the rate
// tolerance; the velocity error of a tick end does not accumulate, the servo damps it within
// the tick). Measured when written: q 1.1e-7 / 1.9e-7 rad, q̇ 1.3e-6 / 1.6e-6 rad/s (rigid,
// continuing through the command changes), q 2.7e-8 / 8.1e-8 rad, q̇ 4.0e-6 / 4.6e-6 rad/s
// (series-elastic).
TEST(RigidPlantTest, DefaultTolerancesStayWithinTheDocumentedBoundOfATightReference) {
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  for (int which : {0, 1}) {
    SCOPED_TRACE(which);
    const TrajectoryError error = ErrorAgainstReference<plant::RigidPlant>(
        options, CommandSequence<plant::RigidPlant>(which));
    EXPECT_LT(error.q, 1e-6);
    EXPECT_LT(error.qdot, 3e-5);
    RecordProperty("q_error_" + std::to_string(which), Scientific(error.q));
    RecordProperty("qdot_error_" + std::to_string(which), Scientific(error.qdot));
  }
}

TEST(SeriesElasticPlantTest, DefaultTolerancesStayWithinTheDocumentedBoundOfATightReference) {
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  for (int which : {0, 1}) {
    SCOPED_TRACE(which);
    const TrajectoryError error = ErrorAgainstReference<plant::SeriesElasticPlant>(
        options, CommandSequence<plant::SeriesElasticPlant>(which));
    EXPECT_LT(error.q, 1e-6);
    EXPECT_LT(error.qdot, 3e-5);
    RecordProperty("q_error_" + std::to_string(which), Scientific(error.q));
    RecordProperty("qdot_error_" + std::to_string(which), Scientific(error.qdot));
  }
}

// Tight tolerances for comparing two formulations of the same rigid plant: they must follow the
// same trajectory to the integration error (≈ 1e-10).
plant::DynamicPlantOptions TightOptions(plant::ServoMode servo) {
  plant::DynamicPlantOptions options;
  options.servo = servo;
  options.cvode.relative_tolerance = 1e-11;
  options.cvode.absolute_tolerance = 1e-13;
  options.rate_tolerance_factor = 1.0;
  options.cvode.max_steps = 100000;
  return options;
}

// Steps plants a and b through the same commands (scale(k) times the effort-limit test's command,
// which clips the torques) and expects the same state after every tick and within it.
template <typename Scale>
void ExpectSameTrajectory(plant::RigidPlant* a, plant::RigidPlant* b, int ticks, Scale scale) {
  a->Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  b->Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 1.5, -1.5, 1.5, 1.5, -4, 4, 4;
  for (int k = 0; k < ticks; ++k) {
    const Eigen::VectorXd c = scale(k) * command;
    ASSERT_TRUE(a->Step(c, kTick).ok());
    ASSERT_TRUE(b->Step(c, kTick).ok());
    EXPECT_LT((a->q() - b->q()).cwiseAbs().maxCoeff(), 1e-8) << k;
    EXPECT_LT((a->qdot() - b->qdot()).cwiseAbs().maxCoeff(), 1e-6) << k;
    ik::JointVector q_a, q_b;
    ASSERT_TRUE(a->SampleWithinLastStep(0.37, &q_a));
    ASSERT_TRUE(b->SampleWithinLastStep(0.37, &q_b));
    EXPECT_LT((q_a - q_b).cwiseAbs().maxCoeff(), 1e-8) << k;
  }
}

// The servo-response predictor is a change of variables, not an approximation: at tight
// tolerances the plant with and without it follows the same trajectory (to the integration
// error, ≈ 1e-10), including under torque clipping (the command of the effort-limit test).
TEST(RigidPlantTest, ServoResponsePredictorIsAnExactChangeOfVariables) {
  for (plant::ServoMode servo :
       {plant::ServoMode::kGravityCompensatedPd, plant::ServoMode::kComputedTorque}) {
    SCOPED_TRACE(static_cast<int>(servo));
    plant::DynamicPlantOptions options = TightOptions(servo);
    plant::RigidPlant with(testing::BaxterLeftArm(), options);
    options.servo_response_predictor = false;
    plant::RigidPlant without(testing::BaxterLeftArm(), options);
    ExpectSameTrajectory(&with, &without, 30, [](int k) {
      return k < 10 ? 0.1 * std::cos(0.3 * k) : (k < 20 ? 1.0 : -1.0);
    });
  }
}

// The analytic Jacobian only feeds the Newton iteration: with it or with difference quotients
// the default plant reaches the same state to well within the integration tolerance.
TEST(RigidPlantTest, AnalyticAndDifferenceQuotientJacobiansGiveTheSameSolution) {
  plant::DynamicPlantOptions options;
  plant::RigidPlant analytic(testing::BaxterLeftArm(), options);
  options.cvode.use_system_jacobian = false;
  plant::RigidPlant quotient(testing::BaxterLeftArm(), options);
  analytic.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  quotient.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 0.2, -0.1, 0.3, 0.2, -0.3, 0.3, 0.4;
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd c = std::cos(0.05 * k) * command;
    ASSERT_TRUE(analytic.Step(c, kTick).ok());
    ASSERT_TRUE(quotient.Step(c, kTick).ok());
  }
  EXPECT_LT((analytic.q() - quotient.q()).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((analytic.qdot() - quotient.qdot()).cwiseAbs().maxCoeff(), 1e-5);
}

// Continuation across command changes re-bases the predictor instead of restarting CVODE; the
// plant's equations are unchanged, so at tight tolerances the trajectory must be the restarted
// one's (to the integration error, ≈ 1e-10), through torque clipping (the effort-limit
// command) and both servo modes. It must actually continue (else the test checks nothing).
TEST(RigidPlantTest, ContinuationAcrossCommandChangesIsAnExactChangeOfVariables) {
  for (plant::ServoMode servo :
       {plant::ServoMode::kGravityCompensatedPd, plant::ServoMode::kComputedTorque}) {
    SCOPED_TRACE(static_cast<int>(servo));
    plant::DynamicPlantOptions options = TightOptions(servo);
    plant::RigidPlant continued(testing::BaxterLeftArm(), options);
    options.continue_across_command_changes = false;
    plant::RigidPlant restarted(testing::BaxterLeftArm(), options);
    ExpectSameTrajectory(&continued, &restarted, 40, [](int k) {
      return k < 20 ? 0.1 * std::cos(0.3 * k) : (k < 30 ? 1.0 : -0.5 - 0.01 * k);
    });
    EXPECT_GT(continued.statistics().continuations, 10);
    EXPECT_EQ(restarted.statistics().continuations, 0);
  }
}

// The default rigid plant on the benchmark's command (changing every tick) continues through
// the command changes: after the first ticks (a restart from rest; then one re-base, since
// the clipped start leaves the predictor's asymptote off by more than rtol·|u| allows), every
// boundary is continued, and CVODE needs fewer internal steps than when it restarts (measured
// when written: 7.3 against 9.1 per tick).
TEST(RigidPlantTest, DefaultPlantContinuesThroughASmoothCommand) {
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  plant::RigidPlant continued(testing::BaxterLeftArm(), options);
  options.continue_across_command_changes = false;
  plant::RigidPlant restarted(testing::BaxterLeftArm(), options);
  continued.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  restarted.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 0.2, -0.1, 0.3, 0.2, -0.3, 0.3, 0.4;
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(continued.Step(std::cos(0.05 * k) * command, kTick).ok());
    ASSERT_TRUE(restarted.Step(std::cos(0.05 * k) * command, kTick).ok());
  }
  const plant::PlantStatistics c = continued.statistics(), r = restarted.statistics();
  EXPECT_LE(c.reinitializations, 3);
  EXPECT_GE(c.continuations, 196);
  EXPECT_LT(c.steps, r.steps);
  RecordProperty("steps_continued", std::to_string(c.steps));
  RecordProperty("steps_restarted", std::to_string(r.steps));
}

// The structured Newton solver (position states eliminated) solves the same linear systems as
// SUNDIALS' dense LU, so both integrate to the same trajectory: at tight tolerances (errors
// ≈ 1e-10) the two plants agree to 1e-8 rad and 1e-6 rad/s, for both plants.
template <typename PlantType>
void ExpectStructuredSolverMatchesDenseLu() {
  plant::DynamicPlantOptions options;
  options.cvode.relative_tolerance = 1e-10;
  options.cvode.absolute_tolerance = 1e-12;
  options.rate_tolerance_factor = 1.0;
  options.cvode.max_steps = 100000;
  PlantType structured(testing::BaxterLeftArm(), options);
  options.cvode.structured_linear_solver = false;
  PlantType dense(testing::BaxterLeftArm(), options);
  structured.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  dense.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 0.3, -0.2, 0.4, 0.5, -0.6, 0.7, 0.8;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd c = std::cos(0.2 * k) * command;
    ASSERT_TRUE(structured.Step(c, kTick).ok());
    ASSERT_TRUE(dense.Step(c, kTick).ok());
    EXPECT_LT((structured.q() - dense.q()).cwiseAbs().maxCoeff(), 1e-8) << k;
    EXPECT_LT((structured.qdot() - dense.qdot()).cwiseAbs().maxCoeff(), 1e-6) << k;
  }
}

TEST(RigidPlantTest, StructuredLinearSolverMatchesTheDenseLu) {
  ExpectStructuredSolverMatchesDenseLu<plant::RigidPlant>();
}

TEST(SeriesElasticPlantTest, StructuredLinearSolverMatchesTheDenseLu) {
  ExpectStructuredSolverMatchesDenseLu<plant::SeriesElasticPlant>();
}

// The structured solver on its own, on a system with a known solution: two damped oscillators
// x_i'' = −k_i x_i − c_i x_i' (states x_0, x_1, v_0, v_1, position i paired with rate i + 2),
// with and without the elimination, against the exact solution at tight tolerances.
class Oscillators final : public plant::OdeSystem {
 public:
  int size() const override { return 4; }
  bool Rhs(double /*t*/, const double* y, double* ydot) override {
    for (int i = 0; i < 2; ++i) {
      ydot[i] = y[i + 2];
      ydot[i + 2] = -k[i] * y[i] - c[i] * y[i + 2];
    }
    return true;
  }
  int RateStateOf(int i) const override { return i < 2 ? i + 2 : -1; }
  // x(t) for x(0) = 1, x'(0) = 0 (underdamped).
  double Exact(int i, double t) const {
    const double s = c[i] / 2, w = std::sqrt(k[i] - s * s);
    return std::exp(-s * t) * (std::cos(w * t) + s / w * std::sin(w * t));
  }
  double k[2] = {400.0, 90000.0};  // 20 and 300 rad/s.
  double c[2] = {4.0, 60.0};       // ζ = 0.1.
};

TEST(CvodeIntegratorTest, StructuredLinearSolverSolvesAKnownSystem) {
  for (bool structured : {true, false}) {
    SCOPED_TRACE(structured);
    Oscillators system;
    plant::CvodeOptions options;
    options.relative_tolerance = 1e-10;
    options.absolute_tolerance = 1e-12;
    options.max_steps = 100000;
    options.structured_linear_solver = structured;
    plant::CvodeIntegrator integrator(&system, options);
    const double y0[4] = {1.0, 1.0, 0.0, 0.0};
    ASSERT_EQ(integrator.Reinitialize(0.0, y0), 0);
    double y[4], t = 0.0;
    for (double tout : {0.05, 0.1, 0.3}) {
      ASSERT_GE(integrator.Advance(tout, tout, options.max_steps, y, &t), 0);
      // Global error at these tolerances over ≤ 100 periods: ≲ 1e-8.
      EXPECT_NEAR(y[0], system.Exact(0, t), 1e-8) << tout;
      EXPECT_NEAR(y[1], system.Exact(1, t), 1e-8) << tout;
    }
  }
}

// A pairing that is not one-to-one is refused when the integrator is set up.
TEST(CvodeIntegratorTest, RejectsAnInvalidRatePairing) {
  class BadPairs final : public plant::OdeSystem {
   public:
    int size() const override { return 3; }
    bool Rhs(double, const double* y, double* ydot) override {
      ydot[0] = y[2];
      ydot[1] = y[2];
      ydot[2] = -y[0];
      return true;
    }
    int RateStateOf(int i) const override { return i < 2 ? 2 : -1; }  // Two positions, one rate.
  } system;
  EXPECT_THROW(plant::CvodeIntegrator(&system, plant::CvodeOptions()), InputError);
}

TEST(RigidPlantTest, CvodeTooMuchWorkIsReportedByName) {
  plant::DynamicPlantOptions options;
  options.cvode.max_steps = 1;
  plant::RigidPlant plant(testing::BaxterLeftArm(), options);
  plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  const plant::PlantStepStatus status = plant.Step(Eigen::VectorXd::Constant(7, 0.5), kTick);
  EXPECT_EQ(status.code, plant::PlantStepStatus::Code::kIntegratorFailure);
  EXPECT_EQ(status.cvode_flag_name, "CV_TOO_MUCH_WORK");
  EXPECT_NE(status.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << status.message;
  EXPECT_GE(status.time, 0.0);
  EXPECT_LT(status.time, kTick);
  EXPECT_TRUE(plant.q().allFinite());
}

TEST(RigidPlantTest, NonFiniteOrMissizedInputsGiveAStatusNotACrash) {
  plant::RigidPlant plant(testing::BaxterLeftArm());
  plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command = Eigen::VectorXd::Zero(7);
  command[3] = std::numeric_limits<double>::quiet_NaN();
  plant::PlantStepStatus status = plant.Step(command, kTick);
  EXPECT_EQ(status.code, plant::PlantStepStatus::Code::kInvalidInput);
  EXPECT_NE(status.message.find("not finite"), std::string::npos) << status.message;
  status = plant.Step(Eigen::VectorXd::Zero(6), kTick);
  EXPECT_EQ(status.code, plant::PlantStepStatus::Code::kInvalidInput);
  status = plant.Step(Eigen::VectorXd::Zero(7), -1.0);
  EXPECT_EQ(status.code, plant::PlantStepStatus::Code::kInvalidInput);
  EXPECT_TRUE(plant.Step(Eigen::VectorXd::Zero(7), kTick).ok());  // Still usable.
  EXPECT_THROW(plant.Reset(Eigen::VectorXd::Constant(7, INFINITY), Eigen::VectorXd::Zero(7)),
               InputError);
}

// A chain without mass has a singular M: the right-hand side reports failure, CVODE gives up
// with a named flag, and the status says so.
TEST(RigidPlantTest, RightHandSideFailureIsReportedByName) {
  ik::ChainDescription chain = testing::RandomChain(3, 4);
  for (auto& j : chain.joints) j.body = ik::BodyInertia{};
  plant::RigidPlant plant(chain);
  plant.Reset(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3));
  const plant::PlantStepStatus status = plant.Step(Eigen::VectorXd::Constant(3, 0.1), kTick);
  EXPECT_EQ(status.code, plant::PlantStepStatus::Code::kIntegratorFailure);
  EXPECT_NE(status.cvode_flag_name.find("RHSFUNC"), std::string::npos) << status.cvode_flag_name;
  EXPECT_NE(status.message.find(status.cvode_flag_name), std::string::npos);
}

TEST(RigidPlantTest, RejectsBadOptions) {
  plant::DynamicPlantOptions options;
  options.servo_time_constant = 0;
  EXPECT_THROW(plant::RigidPlant(testing::BaxterLeftArm(), options), InputError);
  options = plant::DynamicPlantOptions();
  options.kv = ik::JointVector::Ones(3);
  EXPECT_THROW(plant::RigidPlant(testing::BaxterLeftArm(), options), InputError);
  options = plant::DynamicPlantOptions();
  options.cvode.relative_tolerance = -1;
  EXPECT_THROW(plant::RigidPlant(testing::BaxterLeftArm(), options), InputError);
}

// Series-elastic plant, zero command from the neutral pose: the spring starts preloaded with
// g(q0) so the arm holds; the deflection is g(q)/K and the motor torque equals g(q).
TEST(SeriesElasticPlantTest, HoldsAPoseWithTheSpringCarryingGravity) {
  plant::SeriesElasticPlant plant(testing::BaxterLeftArm());
  const Eigen::VectorXd q0 = testing::BaxterNeutral();
  plant.Reset(q0, Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(plant.Step(Eigen::VectorXd::Zero(7), kTick).ok());
  EXPECT_LT((plant.q() - q0).cwiseAbs().maxCoeff(), 1e-6);
  ik::JointVector g;
  plant.dynamics().GravityTorques(q0, &g);
  EXPECT_LT((plant.spring_deflection() - g.cwiseQuotient(plant.stiffness())).cwiseAbs().maxCoeff(),
            1e-9);
}

// A velocity step then a stop: the link follows the motor, the spring modes die out, and at
// rest the deflection is τ/K with τ the motor torque (= g(q) at the new pose). The slowest
// spring mode is s0's link on the spring, ω = √(K/M_00) ≈ 30 rad/s with ζ = 0.5, so it decays
// as e^{−15 t}: from 0.1 rad/s to below 1e-6 rad/s takes ln(1e5)/15 ≈ 0.8 s; we wait 2 s.
TEST(SeriesElasticPlantTest, StepResponseSettlesAndDeflectionEqualsTorqueOverStiffness) {
  const ik::ChainDescription chain = testing::BaxterLeftArm();
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  plant::SeriesElasticPlant plant(chain, options);
  plant.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd command(7);
  command << 0.1, -0.1, 0.1, 0.1, -0.2, 0.2, 0.2;
  for (int k = 0; k < 50; ++k) {
    const plant::PlantStepStatus status = plant.Step(command, kTick);
    ASSERT_TRUE(status.ok()) << status.message;
    for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(plant.tau()[i]), chain.joints[i].limits.effort);
  }
  // Moving: the motor servo holds θ̇ at the command (its error is the damping mismatch over
  // K_v, ≪ 1 %), while the link moves slower by the rate of change of the deflection,
  // q̇ = θ̇ − d/dt(θ − q) ≈ θ̇ − K⁻¹ (∂g/∂q) q̇: the spring winds up as g(q) changes.
  EXPECT_LT((plant.motor_velocities() - command).cwiseAbs().maxCoeff(),
            0.01 * command.cwiseAbs().maxCoeff());
  Eigen::MatrixXd dg_dq(7, 7);
  for (int j = 0; j < 7; ++j) {
    ik::JointVector g_plus, g_minus;
    const double e = 1e-6;
    plant.dynamics().GravityTorques(plant.q() + e * Eigen::VectorXd::Unit(7, j), &g_plus);
    plant.dynamics().GravityTorques(plant.q() - e * Eigen::VectorXd::Unit(7, j), &g_minus);
    dg_dq.col(j) = (g_plus - g_minus) / (2 * e);
  }
  const Eigen::VectorXd predicted_link_velocity =
      command - (dg_dq * command).cwiseQuotient(plant.stiffness());
  EXPECT_LT((plant.qdot() - predicted_link_velocity).cwiseAbs().maxCoeff(),
            0.01 * command.cwiseAbs().maxCoeff());
  EXPECT_GT((plant.qdot() - command).cwiseAbs().maxCoeff(), 1e-4);  // The wind-up is there.
  const ik::JointVector q_moved = plant.q();
  EXPECT_GT((q_moved - testing::BaxterNeutral()).cwiseAbs().minCoeff(), 0.04);
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(plant.Step(Eigen::VectorXd::Zero(7), kTick).ok());
  EXPECT_LT(plant.qdot().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(plant.motor_velocities().cwiseAbs().maxCoeff(), 1e-6);
  const ik::JointVector expected = plant.tau().cwiseQuotient(plant.stiffness());
  EXPECT_LT((plant.spring_deflection() - expected).cwiseAbs().maxCoeff(),
            1e-6 * expected.cwiseAbs().maxCoeff());
  ik::JointVector g;
  plant.dynamics().GravityTorques(plant.q(), &g);
  EXPECT_LT((plant.tau() - g).cwiseAbs().maxCoeff(), 1e-4 * g.cwiseAbs().maxCoeff());
}

// The series-elastic predictor is a change of variables too: at tight tolerances the plant
// with and without it follows the same trajectory (to the integration error, ≈ 1e-10), with
// the modes recomputed at every restart and with stale ones (refreshed only after 0.05 rad),
// through torque clipping (the effort-limit test's command) and the passive arm.
TEST(SeriesElasticPlantTest, SeriesElasticPredictorIsAnExactChangeOfVariables) {
  for (plant::ServoMode servo :
       {plant::ServoMode::kGravityCompensatedPd, plant::ServoMode::kZeroTorque}) {
    for (double refresh : {0.0, 0.05}) {
      SCOPED_TRACE(static_cast<int>(servo));
      SCOPED_TRACE(refresh);
      plant::DynamicPlantOptions options = TightOptions(servo);
      plant::SeriesElasticOptions sea;
      sea.modes_refresh_angle = refresh;
      plant::SeriesElasticPlant with(testing::BaxterLeftArm(), options, sea);
      options.servo_response_predictor = false;
      plant::SeriesElasticPlant without(testing::BaxterLeftArm(), options, sea);
      with.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
      without.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
      Eigen::VectorXd command(7);
      command << 1.5, -1.5, 1.5, 1.5, -4, 4, 4;
      bool clipped = false;
      for (int k = 0; k < 30; ++k) {
        const double scale = k < 10 ? 0.1 * std::cos(0.3 * k) : (k < 20 ? 1.0 : -1.0);
        ASSERT_TRUE(with.Step(scale * command, kTick).ok());
        ASSERT_TRUE(without.Step(scale * command, kTick).ok());
        EXPECT_LT((with.q() - without.q()).cwiseAbs().maxCoeff(), 1e-8) << k;
        EXPECT_LT((with.qdot() - without.qdot()).cwiseAbs().maxCoeff(), 1e-6) << k;
        EXPECT_LT((with.motor_angles() - without.motor_angles()).cwiseAbs().maxCoeff(), 1e-8) << k;
        ik::JointVector q_a, q_b;
        ASSERT_TRUE(with.SampleWithinLastStep(0.37, &q_a));
        ASSERT_TRUE(without.SampleWithinLastStep(0.37, &q_b));
        EXPECT_LT((q_a - q_b).cwiseAbs().maxCoeff(), 1e-8) << k;
        for (int i = 0; i < 7; ++i) {
          clipped = clipped || std::abs(with.tau()[i]) >= with.effort_limits()[i];
        }
      }
      if (servo == plant::ServoMode::kGravityCompensatedPd) {
        EXPECT_TRUE(clipped);
      }
    }
  }
}

// On the benchmark's command (changing every tick) the default series-elastic plant, which
// restarts CVODE at every change, needs far fewer internal steps with the predictor than
// without (measured when written: 10.4 against 41.0 per tick), and a second run after Reset
// repeats the first bit for bit (the cached modes are dropped at Reset).
TEST(SeriesElasticPlantTest, PredictorCutsTheStepsAndRunsAreReproducible) {
  plant::DynamicPlantOptions options;
  options.nominal_q = testing::BaxterNeutral();
  plant::SeriesElasticPlant predicted(testing::BaxterLeftArm(), options);
  options.servo_response_predictor = false;
  plant::SeriesElasticPlant plain(testing::BaxterLeftArm(), options);
  Eigen::VectorXd command(7);
  command << 0.2, -0.1, 0.3, 0.2, -0.3, 0.3, 0.4;
  std::vector<Eigen::VectorXd> first_run;
  for (int run = 0; run < 2; ++run) {
    predicted.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
    plain.Reset(testing::BaxterNeutral(), Eigen::VectorXd::Zero(7));
    for (int k = 0; k < 100; ++k) {
      ASSERT_TRUE(predicted.Step(std::cos(0.05 * k) * command, kTick).ok());
      if (run == 0) {
        ASSERT_TRUE(plain.Step(std::cos(0.05 * k) * command, kTick).ok());
        first_run.push_back(predicted.q());
      } else {
        ASSERT_EQ(predicted.q(), first_run[k]) << k;
      }
    }
    if (run == 0) {
      const plant::PlantStatistics p = predicted.statistics(), r = plain.statistics();
      EXPECT_LT(2 * p.steps, r.steps);
      RecordProperty("steps_predicted", std::to_string(p.steps));
      RecordProperty("steps_plain", std::to_string(r.steps));
    }
  }
}

TEST(SeriesElasticPlantTest, RejectsABadModesRefreshAngle) {
  for (double bad : {-0.01, std::numeric_limits<double>::quiet_NaN()}) {
    plant::SeriesElasticOptions sea;
    sea.modes_refresh_angle = bad;
    EXPECT_THROW(
        plant::SeriesElasticPlant(testing::BaxterLeftArm(), plant::DynamicPlantOptions(), sea),
        InputError);
  }
}

TEST(SeriesElasticPlantTest, RejectsComputedTorqueAndBadParameters) {
  plant::DynamicPlantOptions options;
  options.servo = plant::ServoMode::kComputedTorque;
  EXPECT_THROW(plant::SeriesElasticPlant(testing::BaxterLeftArm(), options), InputError);
  plant::SeriesElasticOptions sea;
  sea.stiffness = ik::JointVector::Zero(7);
  EXPECT_THROW(
      plant::SeriesElasticPlant(testing::BaxterLeftArm(), plant::DynamicPlantOptions(), sea),
      InputError);
}

}  // namespace
}  // namespace reflex::engine::plant
