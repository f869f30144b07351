// A Reflex controller on a URDF of your choice: tracks a 2 cm Cartesian step of the tip from the
// middle of the joint ranges on the ideal kinematic plant (q += T * qdot) and prints the final
// position error. Exit status 0 when it is below 1 mm after 3 s.
//   track_step <urdf> <base link> <tip link>
#include <cmath>
#include <cstdio>
#include <exception>

#include "ik/ik_controller.h"
#include "world/urdf_loader.h"

int main(int argc, char** argv) try {
  if (argc != 4) return std::fprintf(stderr, "usage: %s URDF BASE_LINK TIP_LINK\n", argv[0]), 2;
  const reflex::ik::KinematicChain chain(
      reflex::world::LoadChainFromUrdf(argv[1], argv[2], argv[3]));
  reflex::ik::IkController controller(chain, reflex::ik::ControllerOptions());
  Eigen::VectorXd q = 0.5 * (chain.lower_limits() + chain.upper_limits());
  q = q.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });  // continuous joints: 0
  reflex::ik::KinematicsData data = chain.MakeData();
  chain.ForwardKinematics(q, &data);
  reflex::ik::TipReference goal;  // the start pose moved 2 cm along x of the base, at rest
  goal.X_BT = data.X_BT;
  goal.X_BT.translation().x() += 0.02;
  const double T = 0.01;
  for (int k = 0; k <= 300; ++k) q += T * controller.Tick(k * T, q, goal, nullptr, 0);
  chain.ForwardKinematics(q, &data);
  const double error = (data.X_BT.translation() - goal.X_BT.translation()).norm();
  std::printf("final position error: %.3e m\n", error);
  return error < 1e-3 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
