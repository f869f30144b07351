#include "engine/reference_path.h"

#include <gtest/gtest.h>

#include "ik/errors.h"

namespace reflex::engine {
namespace {

Eigen::Isometry3d StartPose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.6, 0.3, 0.1);
  return X;
}

PathSpec TwoWaypoints(TimeScaling scaling) {
  PathSpec spec;
  spec.scaling = scaling;
  PathWaypoint a;
  a.time = 2.0;
  a.position = Eigen::Vector3d(0.0, 0.0, 0.2);
  a.rotation = Eigen::Vector3d(0.0, 0.0, 0.5);
  PathWaypoint b;
  b.time = 3.5;
  b.relative = false;
  b.position = Eigen::Vector3d(0.5, 0.5, 0.5);
  spec.waypoints = {a, b};
  return spec;
}

TEST(ReferencePathTest, PassesThroughWaypointsAndHolds) {
  const ReferencePath path(StartPose(), TwoWaypoints(TimeScaling::kCubic));
  EXPECT_TRUE(path.Evaluate(-1.0).X_BT.isApprox(StartPose(), 1e-15));
  const ik::TipReference at_a = path.Evaluate(2.0);
  EXPECT_NEAR((at_a.X_BT.translation() - Eigen::Vector3d(0.6, 0.3, 0.3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(at_a.V.norm(), 0.0, 1e-12);  // rest to rest
  // Rotations are relative to the start orientation.
  const Eigen::Matrix3d R_a =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix() * StartPose().linear();
  EXPECT_TRUE(at_a.X_BT.linear().isApprox(R_a, 1e-12));
  const ik::TipReference end = path.Evaluate(10.0);
  EXPECT_NEAR((end.X_BT.translation() - Eigen::Vector3d(0.5, 0.5, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_EQ(end.V.norm(), 0.0);
  EXPECT_TRUE(end.X_BT.linear().isApprox(StartPose().linear(), 1e-12));
  EXPECT_DOUBLE_EQ(path.end_time(), 3.5);
}

// The twist is the derivative of the pose: central differences at random times.
TEST(ReferencePathTest, TwistIsTheDerivativeOfThePose) {
  for (TimeScaling scaling : {TimeScaling::kLinear, TimeScaling::kCubic, TimeScaling::kQuintic}) {
    const ReferencePath path(StartPose(), TwoWaypoints(scaling));
    for (double t : {0.3, 1.1, 1.9, 2.4, 3.0, 3.4}) {
      const double h = 1e-6;
      const ik::TipReference a = path.Evaluate(t - h), b = path.Evaluate(t + h);
      const ik::TipReference r = path.Evaluate(t);
      const Eigen::Vector3d v = (b.X_BT.translation() - a.X_BT.translation()) / (2 * h);
      const Eigen::AngleAxisd dR(b.X_BT.linear() * a.X_BT.linear().transpose());
      const Eigen::Vector3d w = dR.angle() * dR.axis() / (2 * h);
      EXPECT_NEAR((v - r.V.head<3>()).norm(), 0.0, 1e-7) << ToString(scaling) << " t=" << t;
      EXPECT_NEAR((w - r.V.tail<3>()).norm(), 0.0, 1e-7) << ToString(scaling) << " t=" << t;
    }
  }
}

// Quintic: the acceleration at the start is O(h) (here 7.5e-5 m/s²); cubic: 6·0.2 m / (2 s)² =
// 0.3 m/s².
TEST(ReferencePathTest, QuinticStartsWithZeroAcceleration) {
  const double h = 1e-4;
  auto start_acceleration = [&](TimeScaling scaling) {
    const ReferencePath path(StartPose(), TwoWaypoints(scaling));
    return (path.Evaluate(h).V.head<3>() - path.Evaluate(0.0).V.head<3>()).norm() / h;
  };
  EXPECT_LT(start_acceleration(TimeScaling::kQuintic), 1e-3);
  EXPECT_NEAR(start_acceleration(TimeScaling::kCubic), 0.3, 1e-3);
}

TEST(ReferencePathTest, RejectsNonIncreasingTimes) {
  PathSpec spec = TwoWaypoints(TimeScaling::kCubic);
  spec.waypoints[1].time = 2.0;
  EXPECT_THROW(ReferencePath(StartPose(), spec), InputError);
  spec.waypoints[1].time = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ReferencePath(StartPose(), spec), InputError);
}

}  // namespace
}  // namespace reflex::engine
