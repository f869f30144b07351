#pragma once

/// @file
/// The certified between-tick safety check: proves, for every monitored pair, that its distance
/// stays ≥ d_s over the whole tick [t, t + T] (not at a few samples), running the narrowphase
/// only where a rigorous bound on how fast the distance can shrink cannot prove it (conservative
/// advancement). Simulator::CheckDensely() uses it (engine/simulator.h).
///
/// What the plant's motion over the tick is. The plant's dense output (Plant::
/// SampleWithinLastStep, engine/plant/plant.h) is, by its contract, the piecewise cubic Hermite
/// interpolant of (q, q̇) recorded at the num_step_samples() + 1 equally spaced nodes of the
/// tick. The check reads the nodes back (the interpolant at s = k/N is the node, to rounding) and
/// bounds, per Hermite segment and joint j, |q̇_j| by its quadratic derivative's larger end plus a
/// quarter of its u² coefficient (the quadratic is its chord minus c·u(1 − u); exact for a linear
/// segment) and |q̈_j| by the larger end of its linear second derivative, each enlarged by 1e-9
/// relative + 1e-9 absolute for the rounding of the read-back.
/// Over a sub-interval the bounds V_j, A_j are the maxima over the segments it meets. (A test,
/// IntervalCheckTest.JointBoundsHoldOnEveryPlant, checks them against the sampled interpolant of
/// each plant, so a plant whose dense output stops being this interpolant fails it.)
///
/// Chain geometry. The links are on a chain of revolute joints; joint j turns about the axis z_j
/// through o_j (KinematicsData::axis_B, origin_B), and a link on frame f moves with joints 0…f.
/// |o_{k+1} − o_k| is a constant of the chain (both points are fixed in frame k), so any point x
/// of link ℓ satisfies |x − o_j| ≤ R_ℓj = Σ_{k=j}^{f−1} |o_{k+1} − o_k| + E_ℓ, where E_ℓ bounds
/// the distance of the link's primitives from o_f (CollisionWorld::arm_link_extent), in every
/// configuration, hence in every configuration reachable within the tick. Then
///   |ẋ| ≤ U_ℓ = Σ_j V_j R_ℓj,
///   |ẍ| ≤ Σ_j A_j ρ_j + Σ_j V_j (2 W_{<j} ρ_j + Σ_{k=j}^{f} V_k ρ_k),  W_{<j} = Σ_{k<j} V_k,
/// for a link-fixed point x with |x − o_j| ≤ ρ_j (differentiate ẋ = Σ q̇_j z_j × (x − o_j):
/// ż_j = ω_{j−1} × z_j and ẋ − ȯ_j = ω_{j−1} × (x − o_j) + Σ_{k≥j} q̇_k z_k × (x − o_k)).
///
/// Obstacles: MotionLaw::BoundOver() gives |v_o| ≤ V_o, |a_o| ≤ A_o and the sum J_o of the
/// velocity jumps over an interval (world/collision/obstacles.h).
///
/// Two lower bounds of a pair's distance d over [a, a + τ], from the evaluation at a:
///  1. first order (Lipschitz): the unsigned distance between two moving sets changes no faster
///     than the sum of their points' speeds, so d(a + τ) ≥ d(a) − (U_ℓ + V_o) τ (self pairs: the
///     body is static, V_o = 0). Where this bound is > 0 the signed and unsigned distances agree.
///  2. second order, per primitive i of the link (the link distance is the minimum over its
///     primitives, so a bound per primitive bounds it):
///     - obstacle pairs (a sphere of centre c and radius r): in the link's frame the centre is at
///       y(t) and d_i = φ_i(y) − r with φ_i the distance to the primitive, a convex function, so
///       φ_i(y(t)) ≥ φ_i(y(a)) − n_i·R(a)(y(t) − y(a)) (n_i the unit normal towards the link).
///       R(a)ẏ(a) = w = v_o − v_ℓ(c), the centre's velocity relative to the link point at c, so
///       −n_i·w = ḋ_i(a) exactly, and ÿ = Rᵀ(a_o − a_ℓ(c) − 2 ω × w) gives
///       |ÿ| ≤ Y = A_o + |ẍ|(ρ_j = R_ℓj + d_max + r) + 2 Ω (V_o + Σ_j V_j ρ_j), Ω = Σ_{j≤f} V_j,
///       d_max = d(a) + (U_ℓ + V_o)·(interval) bounding d; velocity jumps add J_o τ. Hence
///       d_i(a + τ) ≥ d_i(a) + ḋ_i(a) τ − J_o τ − ½ Y τ².
///     - self pairs (a static body primitive): the separating plane of normal n_i at a stays a
///       lower bound, d_ij(t) ≥ min_{x ∈ P_i(t)} n_i·x − max_{y ∈ Q_j} n_i·y, and every point of
///       the arm primitive P_i moves along n_i at ≥ n_i·v(c_i) − ρ_i |n_i × ω| at a (c_i, ρ_i its
///       bounding sphere), so d_ij(a + τ) ≥ d_ij(a) + (n_i·v(c_i) − ρ_i |n_i × ω|) τ − ½ |ẍ|_max
///       τ².
///     Each is concave in τ, so its minimum over [a, a + τ] is at an end, and the set of τ where
///     it stays ≥ d_s + ε is an interval [0, h]. Time reversed, the same bounds hold backwards.
///
/// Algorithm, per pair: a pair whose tick-start distance already proves the whole tick by bound 1
/// costs nothing. Otherwise, from s = 0: evaluate (FK at q(s), the narrowphase of each primitive,
/// the velocities), take the certified horizon h = max(h₁, h₂), jump to s + h and evaluate again,
/// until the end of the tick is certified. An evaluation below d_s is a dip (reported); inside a
/// dip the check steps by T / safety_substeps, as the sampled check does. A step is at least
/// kMinStep·T: if the horizon is shorter (a pair within ~1e-8 m of d_s), the backward bound from
/// the next evaluation must cover the gap, else the gap is reported as a possible dip with its
/// lower bound as distance, unless the pair has an evaluated dip in the tick (a gap is nearly
/// always the instant before a crossing; never reported in the tests). The tick owns
/// (t, t + T]: a distance below d_s at s = 0 is the previous tick's (whose check evaluated that
/// same state at its end), and the dip continues into this tick when the evaluation at
/// s = kMinStep is below d_s too. Pairs farther than d_i at the tick (not in
/// the proximity list) are certified at once when d_i − (max_ℓ U_ℓ + V_o) T ≥ d_s + ε, else
/// checked like the others (after a sensor fault, when the plant did not start from the
/// measured q that the list is for, the obstacle's distance to the arm's reach sphere,
/// CollisionWorld::reach_gap, replaces d_i). An obstacle whose law cannot bound itself (infinite
/// bounds, a teleport such as the obstacle_jump fault within the tick) is sampled at the
/// safety_substeps instants, as the sampled check does.
///
/// Guarantee: every instant t of the tick where a monitored pair has d(t) < d_s lies in an
/// interval the check did not certify, so the tick is reported (an evaluated dip or a possible
/// one); a 100-sample or 10-sample brute force therefore finds no dip on a tick the check clears
/// (ε = 1e-9 m covers the narrowphase's rounding). Allocation: none after construction.

#include <array>
#include <vector>

#include "engine/plant/plant.h"
#include "ik/kinematic_chain.h"
#include "world/collision/collision_world.h"

namespace reflex::engine {

class IntervalCheck {
 public:
  /// What the check reports: every evaluated distance, and possible dips (bound_only: `distance`
  /// is a lower bound of the distance there).
  class Observer {
   public:
    virtual ~Observer() = default;
    virtual void Evaluated(const world::collision::ProximityPair& pair, double t, double distance,
                           bool bound_only) = 0;
  };

  /// Counts of the last Run() (for benchmarks and tests).
  struct Stats {
    int pairs = 0;          ///< Monitored pairs.
    int free_pairs = 0;     ///< Certified from the tick-start distance alone.
    int evaluations = 0;    ///< Narrowphase evaluations (one per pair and instant).
    int sampled_pairs = 0;  ///< Pairs sampled because an obstacle's law gave no bound.
    int possible_dips = 0;  ///< Gaps reported as possible dips.
  };

  static constexpr double kEpsilon = 1e-9;  ///< [m] Allowance for the narrowphase's rounding.
  static constexpr double kMinStep = 1e-6;  ///< Smallest step, as a fraction of the tick.
  static constexpr int kMaxSteps = 512;     ///< Steps per pair before it is sampled instead.

  IntervalCheck(const ik::KinematicChain& chain, world::collision::CollisionWorld* world,
                double security_distance, int safety_substeps);

  /// Checks [t0, t0 + dt] after plant.Step(…, dt): every pair of `pairs` (the proximity list at
  /// t0, at the measured q_t0), and every other arm–obstacle pair (and arm–body pair with
  /// self-collision on) not proven by its distance ≥ d_i at t0. Leaves the world's arm and the
  /// checked obstacles at query poses (as SetQueryPose() does).
  /// @returns false if the plant has no last step.
  bool Run(const plant::Plant& plant, double t0, double dt, const ik::JointVector& q_t0,
           const std::vector<world::collision::ProximityPair>& pairs, bool self_pairs,
           Observer* observer);

  const Stats& stats() const { return stats_; }

  /// After Run(): the plant's q at fraction s of the step if s is one of the nodes the check read
  /// (Plant::SampleWithinLastStep(s) exactly), else nullptr.
  const ik::JointVector* Node(const plant::Plant& plant, double s) const;
  /// After Run(): Node(plant, j / safety_substeps) (the same pointer), from a table made once
  /// per number of plant samples; nullptr if j is not in [0, safety_substeps].
  const ik::JointVector* SubstepNode(int j) const;
  /// After Run(): the bounds V_j ≥ |q̇_j| and A_j ≥ |q̈_j| of the dense output over the fractions
  /// [s0, s1] of the step (see the file comment).
  void JointBounds(double s0, double s1, ik::JointVector* v, ik::JointVector* a) const;

 private:
  struct Point {  // One evaluation of one pair.
    double s = 0.0;
    double distance = 0.0;  // Minimum over the primitives.
    int count = 0;          // Primitives.
    bool ok = false;
    std::vector<double> d, slope;  // Per primitive: distance, and its rate bound at s.
  };
  struct Segment {  // Joint bounds of one Hermite segment of the dense output.
    ik::JointVector v, a;
  };

  int NodeIndex(double s) const;              // Node()'s index, or -1.
  bool ReadPlant(const plant::Plant& plant);  // False if the plant has no last step.
  // The segments' and the tick's acceleration bounds, computed from the nodes when first needed.
  void Accelerations() const;
  bool Evaluate(const plant::Plant& plant, const world::collision::ProximityPair& pair, double s,
                Point* point);
  // The bounds over [p.s, s_other] (either order): L the first-order rate, Y the second-order
  // coefficient, J the obstacle's velocity jumps (all +inf if the obstacle gives no bound).
  void Bounds(const world::collision::ProximityPair& pair, const Point& p, double s_other,
              double* L, double* Y, double* J) const;
  // Certified horizon [s] from p towards s_other (later or earlier).
  double Horizon(const world::collision::ProximityPair& pair, const Point& p, double s_other) const;
  // A lower bound of the distance over [p.s, s_other] from p alone.
  double LowerBound(const world::collision::ProximityPair& pair, const Point& p,
                    double s_other) const;
  void CheckPair(const plant::Plant& plant, const world::collision::ProximityPair& pair,
                 Observer* observer);
  void SamplePair(const plant::Plant& plant, const world::collision::ProximityPair& pair,
                  double from_s, Observer* observer);
  double FirstOrderSpeed(int link, const ik::JointVector& v) const;

  const ik::KinematicChain& chain_;
  world::collision::CollisionWorld* world_;
  double d_s_;
  int substeps_;
  double t0_ = 0.0, dt_ = 0.0;
  int n_ = 0;
  // Per arm link: its chain frame, and R_ℓj (row link, column j).
  std::vector<int> link_frame_;
  mutable std::vector<int> substep_node_;  // SubstepNode's table (node index or -1),
  mutable int substep_nodes_for_ = -1;     // made for this number of segments.
  std::vector<double> link_speed_;  // Per arm link: FirstOrderSpeed(link, tick_v_) of this Run.
  std::vector<ik::JointVector> reach_;
  // The dense output of the last step.
  int num_segments_ = 0;
  mutable std::array<Segment, plant::kMaxStepSamples> segments_;
  std::array<ik::JointVector, plant::kMaxStepSamples + 1> nodes_q_, nodes_v_;
  ik::JointVector tick_v_;
  mutable ik::JointVector tick_a_;
  mutable bool accelerations_ready_ = false;
  // Evaluation scratch: the configuration at cached_s_.
  double cached_s_ = -1.0;
  ik::KinematicsData data_;
  ik::JointVector q_, qdot_;
  std::vector<world::collision::PrimitiveDistance> primitives_;
  std::array<Point, 2> points_;
  world::collision::ProximityPair extra_pair_;
  std::vector<char> listed_;  // Per (link, obstacle): in the proximity list.
  Stats stats_;
};

}  // namespace reflex::engine
