#include "engine/interval_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

namespace reflex::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Largest τ ≥ 0 with m + s τ − ½ Y τ² ≥ 0 for all of [0, τ] (m ≥ 0, Y ≥ 0); +inf if always.
double QuadraticHorizon(double m, double s, double Y) {
  if (!(m >= 0.0)) return 0.0;
  if (!(Y > 0.0)) return s >= 0.0 ? kInf : m / -s;
  const double root = std::sqrt(s * s + 2.0 * Y * m);
  // The positive root (s + √(s² + 2Ym)) / Y, in the form without cancellation for s < 0.
  return s >= 0.0 ? (s + root) / Y : 2.0 * m / (root - s);
}

// The Hermite segment between two nodes (q0, v0), (q1, v1) a time h apart, on u ∈ [0, 1]:
// dq/du = m0 + b u + c u².
struct HermiteSlope {
  double m0, b, c;
};
inline HermiteSlope SegmentSlope(double q0, double q1, double v0, double v1, double h) {
  const double D = q1 - q0, m0 = h * v0, m1 = h * v1;
  return {m0, 6.0 * D - 4.0 * m0 - 2.0 * m1, -6.0 * D + 3.0 * m0 + 3.0 * m1};
}

}  // namespace

IntervalCheck::IntervalCheck(const ik::KinematicChain& chain,
                             world::collision::CollisionWorld* world, double security_distance,
                             int safety_substeps)
    : chain_(chain),
      world_(world),
      d_s_(security_distance),
      substeps_(safety_substeps),
      n_(chain.num_joints()),
      data_(chain.MakeData()) {
  // |o_{k+1} − o_k| is configuration independent: measured at q = 0.
  ik::KinematicsData zero = chain.MakeData();
  chain.ForwardKinematics(ik::JointVector::Zero(n_), &zero);
  const int links = world->num_arm_links();
  link_frame_.resize(static_cast<std::size_t>(links));
  link_speed_.assign(static_cast<std::size_t>(links), 0.0);
  substep_node_.assign(static_cast<std::size_t>(std::max(0, safety_substeps) + 1), -1);
  reach_.assign(static_cast<std::size_t>(links), ik::JointVector::Zero(n_));
  for (int l = 0; l < links; ++l) {
    const int f = world->arm_link_frame(l);
    link_frame_[static_cast<std::size_t>(l)] = f;
    double r = world->arm_link_extent(l) * (1.0 + 1e-12) + 1e-12;
    ik::JointVector& R = reach_[static_cast<std::size_t>(l)];
    for (int j = f; j >= 0; --j) {
      if (j < f) r += (zero.origin_B.col(j + 1) - zero.origin_B.col(j)).norm() * (1.0 + 1e-12);
      R[j] = r;
    }
  }
  for (Segment& s : segments_) {
    s.v = ik::JointVector::Zero(n_);
    s.a = ik::JointVector::Zero(n_);
  }
  tick_v_ = tick_a_ = q_ = qdot_ = ik::JointVector::Zero(n_);
  for (ik::JointVector& q : nodes_q_) q = ik::JointVector::Zero(n_);
  for (ik::JointVector& v : nodes_v_) v = ik::JointVector::Zero(n_);
  primitives_.resize(static_cast<std::size_t>(std::max(1, world->max_primitive_pairs())));
  listed_.assign(static_cast<std::size_t>(links) *
                     static_cast<std::size_t>(world->num_obstacles() + world->num_body_links()),
                 0);
  for (Point& p : points_) {
    p.d.assign(primitives_.size(), 0.0);
    p.slope.assign(primitives_.size(), 0.0);
  }
}

bool IntervalCheck::ReadPlant(const plant::Plant& plant) {
  const int N = plant.num_step_samples();
  num_segments_ = N;
  accelerations_ready_ = false;
  const double h = dt_ / N;
  const double inv_h = 1.0 / h;
  if (!plant.SampleWithinLastStep(0.0, &nodes_q_[0], &nodes_v_[0])) return false;
  const int n = n_;
  double* tick_v = tick_v_.data();
  for (int j = 0; j < n; ++j) tick_v[j] = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    plant.SampleWithinLastStep(static_cast<double>(k + 1) / N, &nodes_q_[u + 1], &nodes_v_[u + 1]);
    // Hermite segment on u ∈ [0, 1]: dq/du = p(u) = m0 + b u + c u², d²q/du² = b + 2 c u. p is
    // its chord m0 + (b + c) u minus c u (1 − u), so |p| ≤ max(|p(0)|, |p(1)|) + |c| / 4
    // (exact when c = 0, as on the kinematic plant); |d²q/du²| is largest at an end
    // (Accelerations(), only when a pair needs them).
    const double* q0 = nodes_q_[u].data();
    const double* q1 = nodes_q_[u + 1].data();
    const double* v0 = nodes_v_[u].data();
    const double* v1 = nodes_v_[u + 1].data();
    double* seg_v = segments_[u].v.data();
    for (int j = 0; j < n; ++j) {
      const auto [m0, b, c] = SegmentSlope(q0[j], q1[j], v0[j], v1[j], h);
      const double v = std::max(std::abs(m0), std::abs(m0 + b + c)) + 0.25 * std::abs(c);
      seg_v[j] = v * inv_h * (1.0 + 1e-9) + 1e-9;
      tick_v[j] = std::max(tick_v[j], seg_v[j]);
    }
  }
  return true;
}

void IntervalCheck::Accelerations() const {
  if (accelerations_ready_) return;
  const int N = num_segments_;
  const double h = dt_ / N;
  const double inv_h = 1.0 / h, inv_h2 = inv_h * inv_h;
  const int n = n_;
  double* tick_a = tick_a_.data();
  for (int j = 0; j < n; ++j) tick_a[j] = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    const double* q0 = nodes_q_[u].data();
    const double* q1 = nodes_q_[u + 1].data();
    const double* v0 = nodes_v_[u].data();
    const double* v1 = nodes_v_[u + 1].data();
    double* seg_a = segments_[u].a.data();
    for (int j = 0; j < n; ++j) {
      const HermiteSlope slope = SegmentSlope(q0[j], q1[j], v0[j], v1[j], h);
      const double a = std::max(std::abs(slope.b), std::abs(slope.b + 2.0 * slope.c));
      seg_a[j] = a * inv_h2 * (1.0 + 1e-9) + 1e-9;
      tick_a[j] = std::max(tick_a[j], seg_a[j]);
    }
  }
  accelerations_ready_ = true;
}

int IntervalCheck::NodeIndex(double s) const {
  // s = j / S is node k = j N / S when that is an integer (the same double: both are the
  // correctly rounded value of the same fraction), so the plant's interpolant gave it already.
  const int N = num_segments_;
  const double x = s * N;
  const double k = std::round(x);
  if (N <= 0 || k < 0 || k > N || static_cast<double>(static_cast<int>(k)) / N != s) {
    return -1;
  }
  return static_cast<int>(k);
}

const ik::JointVector* IntervalCheck::Node(const plant::Plant& plant, double s) const {
  (void)plant;
  const int k = NodeIndex(s);
  return k < 0 ? nullptr : &nodes_q_[static_cast<std::size_t>(k)];
}

const ik::JointVector* IntervalCheck::SubstepNode(int j) const {
  if (j < 0 || j > substeps_) return nullptr;
  if (substep_nodes_for_ != num_segments_) {
    // Node(s = j / S) for every j, once per number of segments.
    for (int i = 0; i <= substeps_; ++i) {
      substep_node_[static_cast<std::size_t>(i)] = NodeIndex(static_cast<double>(i) / substeps_);
    }
    substep_nodes_for_ = num_segments_;
  }
  const int k = substep_node_[static_cast<std::size_t>(j)];
  return k < 0 ? nullptr : &nodes_q_[static_cast<std::size_t>(k)];
}

void IntervalCheck::JointBounds(double s0, double s1, ik::JointVector* v,
                                ik::JointVector* a) const {
  if (s0 > s1) std::swap(s0, s1);
  Accelerations();
  if (s0 <= 0.0 && s1 >= 1.0) {
    *v = tick_v_;
    *a = tick_a_;
    return;
  }
  const int N = num_segments_;
  // Segments meeting [s0, s1]; one more on each side absorbs the rounding of s·N.
  const int k0 = std::max(0, static_cast<int>(std::floor(s0 * N)) - 1);
  const int k1 = std::min(N - 1, static_cast<int>(std::ceil(s1 * N)));
  *v = segments_[static_cast<std::size_t>(k0)].v;
  *a = segments_[static_cast<std::size_t>(k0)].a;
  for (int k = k0 + 1; k <= k1; ++k) {
    *v = v->cwiseMax(segments_[static_cast<std::size_t>(k)].v);
    *a = a->cwiseMax(segments_[static_cast<std::size_t>(k)].a);
  }
}

double IntervalCheck::FirstOrderSpeed(int link, const ik::JointVector& v) const {
  const int f = link_frame_[static_cast<std::size_t>(link)];
  const ik::JointVector& R = reach_[static_cast<std::size_t>(link)];
  double u = 0.0;
  for (int j = 0; j <= f; ++j) u += v[j] * R[j];
  return u;
}

bool IntervalCheck::Evaluate(const plant::Plant& plant, const world::collision::ProximityPair& pair,
                             double s, Point* point) {
  ++stats_.evaluations;
  const double t = t0_ + s * dt_;
  if (s != cached_s_) {
    if (!plant.SampleWithinLastStep(s, &q_, &qdot_)) return false;
    chain_.ForwardKinematics(q_, &data_);
    cached_s_ = s;
  }
  world_->SetLinkQueryPose(pair.link, data_);
  if (pair.kind == world::collision::ProximityPair::kObstacle)
    world_->SetObstacleQueryTime(pair.other, t);
  const int capacity = static_cast<int>(primitives_.size());
  const int count = world_->PrimitiveDistances(pair, primitives_.data(), capacity);
  point->s = s;
  point->count = std::min(count, capacity);
  point->distance = kInf;
  point->ok = count > 0 && count <= capacity;
  const int f = pair.frame;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  for (int j = 0; j <= f; ++j) omega += qdot_[j] * data_.axis_B.col(j);
  auto link_velocity = [&](const Eigen::Vector3d& x) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int j = 0; j <= f; ++j) {
      v += qdot_[j] * data_.axis_B.col(j).cross(x - data_.origin_B.col(j));
    }
    return v;
  };
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  if (pair.kind == world::collision::ProximityPair::kObstacle) {
    const world::collision::MotionState& o = world_->obstacle_state(pair.other);
    w = o.v_BSo - link_velocity(o.p_BSo);
  }
  for (int i = 0; i < point->count; ++i) {
    const world::collision::PrimitiveDistance& p = primitives_[static_cast<std::size_t>(i)];
    const std::size_t u = static_cast<std::size_t>(i);
    if (!std::isfinite(p.distance)) point->ok = false;
    point->distance = std::min(point->distance, p.distance);
    point->d[u] = p.distance;
    if (pair.kind == world::collision::ProximityPair::kObstacle) {
      point->slope[u] = -p.n_B.dot(w);  // ḋ_i exactly (the header's bound 2).
    } else {
      point->slope[u] = p.n_B.dot(link_velocity(p.p_BC)) - p.radius * p.n_B.cross(omega).norm();
    }
  }
  if (!point->ok) point->distance = -kInf;
  return true;
}

void IntervalCheck::Bounds(const world::collision::ProximityPair& pair, const Point& p,
                           double s_other, double* L, double* Y, double* J) const {
  ik::JointVector V, A;
  JointBounds(p.s, s_other, &V, &A);
  const double span = std::abs(s_other - p.s) * dt_;
  const double ta = t0_ + std::min(p.s, s_other) * dt_, tb = t0_ + std::max(p.s, s_other) * dt_;
  const bool obstacle = pair.kind == world::collision::ProximityPair::kObstacle;
  double vo = 0.0, ao = 0.0, jo = 0.0, radius = 0.0;
  if (obstacle) {
    const world::collision::MotionBound b = world_->obstacle(pair.other).motion().BoundOver(ta, tb);
    if (!b.finite()) {
      *L = *Y = *J = kInf;
      return;
    }
    vo = b.speed;
    ao = b.acceleration;
    jo = b.velocity_jumps;
    radius = world_->obstacle(pair.other).radius();
  }
  *L = FirstOrderSpeed(pair.link, V) + vo;
  const int f = link_frame_[static_cast<std::size_t>(pair.link)];
  const ik::JointVector& R = reach_[static_cast<std::size_t>(pair.link)];
  // ρ_j = R_ℓj + d_max + r for the link point at the sphere's centre; R_ℓj for self pairs.
  const double extra = obstacle ? std::max(0.0, p.distance) + *L * span + radius : 0.0;
  std::array<double, ik::kMaxJoints> tail{};  // Σ_{k=j}^{f} V_k ρ_k
  double sum = 0.0;
  for (int j = f; j >= 0; --j) {
    sum += V[j] * (R[j] + extra);
    tail[static_cast<std::size_t>(j)] = sum;
  }
  double omega = 0.0, w = vo, acc = 0.0;
  for (int j = 0; j <= f; ++j) {
    const double rho = R[j] + extra;
    acc += A[j] * rho + V[j] * (2.0 * omega * rho + tail[static_cast<std::size_t>(j)]);
    omega += V[j];
    w += V[j] * rho;
  }
  *Y = (ao + acc + (obstacle ? 2.0 * omega * w : 0.0)) * (1.0 + 1e-9);
  *J = jo;
}

double IntervalCheck::Horizon(const world::collision::ProximityPair& pair, const Point& p,
                              double s_other) const {
  const double margin = p.distance - d_s_ - kEpsilon;
  if (!(margin >= 0.0)) return 0.0;
  double L, Y, J;
  Bounds(pair, p, s_other, &L, &Y, &J);
  const double h1 = L > 0.0 ? margin / L : kInf;
  double h2 = 0.0;
  if (std::isfinite(Y) && std::isfinite(J)) {
    const double sign = s_other >= p.s ? 1.0 : -1.0;  // Backwards, the slopes change sign.
    h2 = kInf;
    for (int i = 0; i < p.count; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      h2 = std::min(h2, QuadraticHorizon(p.d[u] - d_s_ - kEpsilon, sign * p.slope[u] - J, Y));
    }
  }
  return std::max(h1, h2) / dt_;
}

double IntervalCheck::LowerBound(const world::collision::ProximityPair& pair, const Point& p,
                                 double s_other) const {
  double L, Y, J;
  Bounds(pair, p, s_other, &L, &Y, &J);
  const double tau = std::abs(s_other - p.s) * dt_;
  const double lb1 = p.distance - L * tau;
  if (!(std::isfinite(Y) && std::isfinite(J))) return lb1;
  const double sign = s_other >= p.s ? 1.0 : -1.0;
  double lb2 = kInf;
  for (int i = 0; i < p.count; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    const double end = p.d[u] + (sign * p.slope[u] - J) * tau - 0.5 * Y * tau * tau;
    lb2 = std::min(lb2, std::min(p.d[u], end));
  }
  return std::max(lb1, lb2);
}

void IntervalCheck::SamplePair(const plant::Plant& plant,
                               const world::collision::ProximityPair& pair, double from_s,
                               Observer* observer) {
  Point& p = points_[0];
  for (int j = 0; j <= substeps_; ++j) {
    const double s = static_cast<double>(j) / substeps_;
    if (!(s > from_s)) continue;
    if (!Evaluate(plant, pair, s, &p)) return;
    observer->Evaluated(pair, t0_ + s * dt_, p.distance, false);
  }
}

void IntervalCheck::CheckPair(const plant::Plant& plant,
                              const world::collision::ProximityPair& pair, Observer* observer) {
  Point* P = &points_[0];
  Point* Q = &points_[1];
  if (!Evaluate(plant, pair, 0.0, P)) return;
  observer->Evaluated(pair, t0_, P->distance, false);
  // A dip at s = 0 is the previous tick's (its check evaluated its end, the same state): it
  // continues into this tick if the evaluation just after t0 is below d_s too.
  bool dipped = false;
  // A gap the bounds could not close (see the header): reported only if the pair has no
  // evaluated dip in the tick (a gap is nearly always the instant before a crossing, whose dip
  // the next evaluation finds).
  double gap_bound = kInf, gap_t = 0.0;
  for (int steps = 0;; ++steps) {
    if (!P->ok || steps > kMaxSteps) {
      // No usable narrowphase result, or far too many steps: sample the rest.
      SamplePair(plant, pair, P->s, observer);
      return;
    }
    if (P->s >= 1.0) break;
    if (P->distance < d_s_) {
      // Inside a dip: on to the next sampling instant j / safety_substeps (from the start of
      // the tick: to just after it, see above).
      int j = static_cast<int>(std::floor(P->s * substeps_)) + 1;
      while (j < substeps_ && !(static_cast<double>(j) / substeps_ > P->s)) ++j;
      const double next =
          P->s == 0.0 ? kMinStep : std::min(1.0, static_cast<double>(j) / substeps_);
      if (!Evaluate(plant, pair, next, Q)) return;
      observer->Evaluated(pair, t0_ + next * dt_, Q->distance, false);
      dipped |= Q->distance < d_s_;
      std::swap(P, Q);
      continue;
    }
    const double h = Horizon(pair, *P, 1.0);
    if (P->s + h >= 1.0) break;  // Certified to the end of the tick.
    const double certified_to = P->s + h;
    const double next = std::min(1.0, P->s + std::max(h, kMinStep));
    if (!Evaluate(plant, pair, next, Q)) return;
    observer->Evaluated(pair, t0_ + next * dt_, Q->distance, false);
    dipped |= Q->distance < d_s_;
    if (next > certified_to && Q->ok && Q->distance >= d_s_) {
      // A step longer than the horizon: the backward bound from Q must cover the gap.
      const double hb = Horizon(pair, *Q, P->s);
      if (next - hb > certified_to) {
        const double lb = std::max(LowerBound(pair, *P, next), LowerBound(pair, *Q, P->s));
        if (lb < d_s_ + kEpsilon && lb < gap_bound) {
          gap_bound = lb;
          gap_t = t0_ + certified_to * dt_;
        }
      }
    }
    std::swap(P, Q);
  }
  if (!dipped && gap_bound < kInf) {
    ++stats_.possible_dips;
    observer->Evaluated(pair, gap_t, gap_bound, true);
  }
}

bool IntervalCheck::Run(const plant::Plant& plant, double t0, double dt,
                        const ik::JointVector& q_t0,
                        const std::vector<world::collision::ProximityPair>& pairs, bool self_pairs,
                        Observer* observer) {
  stats_ = Stats();
  t0_ = t0;
  dt_ = dt;
  cached_s_ = -1.0;
  if (!ReadPlant(plant)) return false;
  // The proximity list's distances are those at s = 0 when the plant started from q_t0 (the
  // node at s = 0 is SampleWithinLastStep(0)).
  const bool start_measured = nodes_q_[0] == q_t0;
  const int links = world_->num_arm_links();
  double u_max = 0.0;
  for (int l = 0; l < links; ++l) {
    const double u = FirstOrderSpeed(l, tick_v_);
    link_speed_[static_cast<std::size_t>(l)] = u;
    u_max = std::max(u_max, u);
  }
  const double t1 = t0 + dt;
  const int num_obstacles = world_->num_obstacles();
  const int bodies = world_->num_body_links();
  if (listed_.size() <
      static_cast<std::size_t>(links) * static_cast<std::size_t>(num_obstacles + bodies)) {
    return false;  // The world grew after construction (not done by the Simulator).
  }
  auto listed = [&](const world::collision::ProximityPair& p) -> char& {
    const int other =
        p.kind == world::collision::ProximityPair::kObstacle ? p.other : num_obstacles + p.other;
    return listed_[static_cast<std::size_t>(other) * static_cast<std::size_t>(links) +
                   static_cast<std::size_t>(p.link)];
  };
  auto check = [&](const world::collision::ProximityPair& pair, double start_distance) {
    ++stats_.pairs;
    double speed = link_speed_[static_cast<std::size_t>(pair.link)];  // FirstOrderSpeed
    if (pair.kind == world::collision::ProximityPair::kObstacle) {
      const world::collision::MotionBound b =
          world_->obstacle(pair.other).motion().BoundOver(t0, t1);
      if (!b.finite()) {
        ++stats_.sampled_pairs;
        SamplePair(plant, pair, -1.0, observer);
        return;
      }
      speed += b.speed;
    }
    if (start_distance - speed * dt >= d_s_ + kEpsilon) {
      ++stats_.free_pairs;
      if (start_measured && start_distance == pair.distance) {
        observer->Evaluated(pair, t0, start_distance, false);
      }
      return;
    }
    CheckPair(plant, pair, observer);
  };
  for (const world::collision::ProximityPair& pair : pairs) {
    listed(pair) = 1;
    check(pair, start_measured ? pair.distance : -kInf);
  }
  // The pairs not in the list were at least d_i apart at t0 (ComputeProximity keeps every pair
  // closer than d_i), which proves them at once unless something is fast.
  const double d_i = world_->influence_distance();
  // Without that (the plant did not start from the measured q: a sensor fault), every pair is
  // checked from its own evaluation at s = 0.
  const double start = start_measured ? d_i : -kInf;
  // The pair (kind, link l, other) not in the proximity list, at the influence distance.
  auto set_extra = [&](world::collision::ProximityPair::Kind kind, int l, int other,
                       std::string_view other_name) {
    extra_pair_.kind = kind;
    extra_pair_.link = l;
    extra_pair_.frame = link_frame_[static_cast<std::size_t>(l)];
    extra_pair_.other = other;
    extra_pair_.distance = d_i;
    extra_pair_.link_name = world_->arm_link_name(l);
    extra_pair_.other_name = other_name;
  };
  if (num_obstacles > 0 &&
      !(start - (u_max + world_->max_obstacle_speed()) * dt >= d_s_ + kEpsilon)) {
    for (int o = 0; o < num_obstacles; ++o) {
      // Without the proximity list, the distance to the arm's reach sphere bounds the start.
      const double start_o = start_measured ? start : world_->reach_gap(o);
      if (start_o - (u_max + world_->obstacle_speed_bound(o)) * dt >= d_s_ + kEpsilon) continue;
      const world::collision::MotionBound b = world_->obstacle(o).motion().BoundOver(t0, t1);
      if (b.finite() && start_o - (u_max + b.speed) * dt >= d_s_ + kEpsilon) continue;
      for (int l = 0; l < links; ++l) {
        set_extra(world::collision::ProximityPair::kObstacle, l, o, world_->obstacle(o).name());
        if (listed(extra_pair_)) continue;
        check(extra_pair_, start_measured ? start : -kInf);
      }
    }
  }
  if (self_pairs && !(start - u_max * dt >= d_s_ + kEpsilon)) {
    for (int l = 0; l < links; ++l) {
      for (int b = 0; b < bodies; ++b) {
        if (!world_->self_pair_checked(l, b)) continue;
        set_extra(world::collision::ProximityPair::kSelf, l, b, world_->body_link_name(b));
        if (listed(extra_pair_)) continue;
        check(extra_pair_, start);
      }
    }
  }
  for (const world::collision::ProximityPair& pair : pairs) listed(pair) = 0;
  return true;
}

}  // namespace reflex::engine
