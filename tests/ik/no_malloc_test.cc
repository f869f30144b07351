// Kinematics, manipulability derivatives and the controller tick run without touching the heap
// once set up: Eigen's runtime malloc guard aborts on any Eigen allocation inside the guarded
// region, and a replaced global operator new counts every other one (std::vector, std::string).

#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "ik/ik_controller.h"
#include "tests/ik/baxter.h"
#include "tests/ik/test_chains.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<int> g_allocations{0};
}  // namespace

// Not inlined: gcc 12 inlines the replaced operators into the tests' std::vector and shared_ptr
// code, sees malloc/free behind new/delete and warns (-Wmismatched-new-delete), depending on what
// else a test function inlines.
[[gnu::noinline]] void* operator new(std::size_t size) {
  if (g_counting.load()) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace reflex::ik {
namespace {

class NoMalloc {
 public:
  NoMalloc() {
    g_allocations = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~NoMalloc() {
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
  }
};

// Baxter's neutral pose with s0 = 0.2 and e0 = −0.3 (off the joint limits' zones), its
// kinematics in *data, and a reference at the hand's pose moving with the twist V.
Eigen::VectorXd StartPose(const KinematicChain& chain, const Vector6d& V, KinematicsData* data,
                          TipReference* reference) {
  Eigen::VectorXd q = testing::BaxterNeutral();
  q[0] = 0.2;
  q[2] = -0.3;
  chain.ForwardKinematics(q, data);
  reference->X_BT = data->X_BT;
  reference->V = V;
  return q;
}

TEST(IkNoMallocTest, GuardIsLive) {
  // Without this, a guard compiled out by NDEBUG would make every test below pass vacuously.
  EXPECT_DEATH(
      {
        NoMalloc guard;
        Eigen::VectorXd v(100);
        v.setZero();
      },
      "");
}

TEST(IkNoMallocTest, KinematicsAndDerivativesDoNotAllocate) {
  const KinematicChain chain(testing::BaxterLeftArm());
  ManipulabilityEvaluator eval(chain);
  KinematicsData data = chain.MakeData();
  Jacobian J;
  JointVector g(7);
  JointMatrix H(7, 7);
  const Eigen::VectorXd q = testing::BaxterNeutral();
  // Also a near-singular configuration, which takes the singular-value route.
  Eigen::VectorXd q_singular = Eigen::VectorXd::Zero(7);
  q_singular[3] = 1e-9;
  double sum = 0.0;
  {
    NoMalloc guard;
    for (int i = 0; i < 3; ++i) {
      chain.ForwardKinematics(q, &data);
      chain.TipJacobian(data, &J);
      sum += eval.DerivativesFromJacobian(data, J, &g, &H);
      sum += eval.GradientFiniteDifference(q, &g);
      sum += eval.HessianExact(q_singular, &g, &H);
      sum += eval.HessianFiniteDifference(q, &H);
    }
  }
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(sum, 0.0);
}

TEST(IkNoMallocTest, RunTimeSizedKernelsDoNotAllocate) {
  // Chains of other lengths than Baxter's 7 joints take the kernels sized at run time (and a
  // null space of dimension n − r > 1): 9 and 16 joints, every row selection.
  double sum = 0.0;
  for (int n : {9, 16}) {
    const KinematicChain chain(testing::RandomChain(n, 900 + n));
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.3);
    for (ManipulabilityRows rows : {ManipulabilityRows::kAll, ManipulabilityRows::kTranslation,
                                    ManipulabilityRows::kRotation}) {
      ManipulabilityEvaluator eval(chain, {rows});
      JointVector g(n);
      JointMatrix H(n, n);
      {
        NoMalloc guard;
        sum += eval.Value(q);
        sum += eval.GradientExact(q, &g);
        sum += eval.HessianExact(q, &g, &H);
      }
      EXPECT_EQ(g_allocations.load(), 0) << "n " << n << " rows " << static_cast<int>(rows);
    }
  }
  EXPECT_GT(sum, 0.0);
}

TEST(IkNoMallocTest, ControllerTickDoesNotAllocate) {
  const KinematicChain chain(testing::BaxterLeftArm());
  ControllerOptions options;
  options.alpha = 5000;
  options.epsilon = 1.0;  // exercises the Hessian and the eigenvalue clipping
  options.relaxation.enabled = true;
  IkController controller(chain, options);
  ControllerOptions fd_options = options;
  fd_options.derivatives = DerivativeMethod::kFiniteDifference;
  fd_options.relaxation.enabled = false;
  IkController fd_controller(chain, fd_options);
  KinematicsData data = chain.MakeData();
  TipReference reference;
  const Eigen::VectorXd q =
      StartPose(chain, (Vector6d() << 0.0, 0.0, 0.05, 0.0, 0.0, 0.0).finished(), &data, &reference);
  std::vector<CollisionRow> rows(4);
  for (int r = 0; r < 4; ++r) {
    Jacobian Jp;
    const Eigen::Vector3d p = data.X_BJ[2 + r].translation();
    chain.PointJacobian(data, 2 + r, p, &Jp);
    rows[r].J_p1 = Jp.topRows<3>();
    rows[r].distance = 0.05 + 0.02 * r;
    rows[r].normal = Eigen::Vector3d(0, 1, 0);
    rows[r].obstacle_velocity = Eigen::Vector3d(0, -0.05, 0);
  }
  for (int r = 0; r < 4; ++r) rows[r].id = 10 + r;
  double sum = 0.0;
  {
    NoMalloc guard;
    for (int k = 0; k < 20; ++k) {
      // The QP's row count changes from tick to tick (0 to 4 pairs given, one of them crossing
      // d_i): its rows are resized within the storage reserved at construction.
      const int given = k % 5;
      rows[0].distance = 0.12 + 0.01 * (k % 7);
      sum += controller.Tick(0.01 * k, q, reference, rows.data(), given).sum();
      sum += fd_controller.Tick(0.01 * k, q, reference, rows.data(), given).sum();
    }
  }
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(IkNoMallocTest, NamedRowsAndTheHandSpeedCapDoNotAllocate) {
  // Every constraint kind on (task, collision pairs, manipulability floor, hand speed cap) and a
  // reference faster than the cap: the strict problem is infeasible every tick, so the solver's
  // conflict, the relaxed fallback, the binding and violated lists all run in the guard.
  const KinematicChain chain(testing::BaxterLeftArm());
  ControllerOptions options;
  options.alpha = 100;
  options.SetParameter("manipulability_floor", 1e-6).SetParameter("hand_speed_cap", 0.05);
  IkController controller(chain, options);
  controller.SetCollisionPairNames({{10, "left_lower_elbow \u2194 ball"}});
  KinematicsData data = chain.MakeData();
  TipReference reference;
  const Eigen::VectorXd q =
      StartPose(chain, (Vector6d() << 0.0, 0.0, 0.2, 0.0, 0.0, 0.0).finished(), &data, &reference);
  std::vector<CollisionRow> rows(2);
  for (int r = 0; r < 2; ++r) {
    Jacobian Jp;
    chain.PointJacobian(data, 3 + r, data.X_BJ[3 + r].translation(), &Jp);
    rows[r].J_p1 = Jp.topRows<3>();
    rows[r].distance = 0.06 + 0.03 * r;
    rows[r].normal = Eigen::Vector3d(0, 1, 0);
    rows[r].id = 10 + r;
  }
  int conflicts = 0, binding = 0;
  double sum = 0.0;
  {
    NoMalloc guard;
    for (int k = 0; k < 20; ++k) {
      sum += controller.Tick(0.01 * k, q, reference, rows.data(), 1 + k % 2).sum();
      conflicts += controller.diagnostics().qp_conflict.count > 0;
      binding += controller.diagnostics().qp_binding.count > 0;
    }
  }
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(conflicts, 20);
  EXPECT_EQ(binding, 20);
}

TEST(IkNoMallocTest, TheHandAngularSpeedCapDoesNotAllocate) {
  // Every kind on and a reference that turns the hand faster than the angular cap: the strict
  // problem is infeasible every tick; the cap's rows are built, filled, checked and listed in
  // the guard.
  const KinematicChain chain(testing::BaxterLeftArm());
  ControllerOptions options;
  options.alpha = 100;
  options.SetParameter("manipulability_floor", 1e-6)
      .SetParameter("hand_speed_cap", 0.5)
      .SetParameter("hand_angular_speed_cap", 0.05);
  IkController controller(chain, options);
  ASSERT_EQ(controller.layout().num_blocks(), 5);
  KinematicsData data = chain.MakeData();
  TipReference reference;
  const Eigen::VectorXd q =
      StartPose(chain, (Vector6d() << 0.0, 0.0, 0.0, 0.0, 0.0, 0.4).finished(), &data, &reference);
  int conflicts = 0;
  double sum = 0.0;
  {
    NoMalloc guard;
    for (int k = 0; k < 20; ++k) {
      sum += controller.Tick(0.01 * k, q, reference, nullptr, 0).sum();
      conflicts += controller.diagnostics().qp_conflict.count > 0;
    }
  }
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(conflicts, 20);
}

}  // namespace
}  // namespace reflex::ik
