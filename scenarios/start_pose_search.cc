#include "scenarios/start_pose_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <sstream>

#include "engine/recording.h"
#include "engine/simulator.h"
#include "ik/errors.h"
#include "ik/manipulability.h"
#include "ik/max_manipulability.h"
#include "world/manipulability_reference.h"
#include "world/urdf_loader.h"

namespace reflex::scenarios {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Shortest round-trip text of a double.
std::string Num(double v) {
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string List(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Num(v[i]);
  return out + "]";
}

struct RunFigures {
  engine::RunSummary summary;
  Eigen::VectorXd lower_margin, upper_margin;  // Minima over the ticks.
};

RunFigures RunOnce(const StartPoseSearchOptions& o, const Eigen::VectorXd& q0, double m_max,
                   double alpha) {
  engine::Simulator sim(StartPoseScenario(o, q0, m_max, alpha));
  sim.Run();
  RunFigures f;
  f.summary = engine::Summarise(sim);
  const auto& lo = sim.chain().lower_limits();
  const auto& hi = sim.chain().upper_limits();
  const Eigen::Index n = q0.size();
  f.lower_margin = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  f.upper_margin = f.lower_margin;
  for (const engine::TickRecord& k : sim.result().ticks) {
    for (Eigen::Index i = 0; i < n; ++i) {
      f.lower_margin[i] = std::min(f.lower_margin[i], k.q[i] - lo[i]);
      f.upper_margin[i] = std::min(f.upper_margin[i], hi[i] - k.q[i]);
    }
  }
  return f;
}

}  // namespace

engine::Scenario StartPoseScenario(const StartPoseSearchOptions& o, const Eigen::VectorXd& q0,
                                   double m_max, double alpha) {
  engine::Scenario s;
  s.name = "start_pose_search";
  s.run = "alpha_" + Num(alpha);
  s.urdf = o.urdf;
  const world::ManipulabilityReference ref = world::ReadManipulabilityReference(o.reference);
  s.base_link = ref.base_link;  // The chain the stored estimate was computed for.
  s.tip_link = ref.tip_link;
  s.m_max = m_max;
  s.q0 = q0;
  s.path.scaling = engine::TimeScaling::kCubic;
  engine::PathWaypoint w;
  w.time = o.rise_time;
  w.position = Eigen::Vector3d(0, 0, o.lift);
  s.path.waypoints.push_back(w);
  s.duration = o.duration;
  s.preset = "paper";
  s.controller = ik::ControllerOptions::Paper();
  s.controller.alpha = alpha;
  s.controller.m_max = m_max;
  s.controller.relaxation.stiffness.t_final = o.rise_time;
  s.plant = engine::plant::PlantKind::kKinematic;
  s.output.key_frames = false;
  return s;
}

StartPoseSearchResult FindStartPose(const StartPoseSearchOptions& o) {
  if (o.alphas.size() < 3 ||
      std::find(o.alphas.begin(), o.alphas.end(), o.follow_alpha) == o.alphas.end() ||
      !std::is_sorted(o.alphas.begin(), o.alphas.end())) {
    throw InputError(
        "start pose search: expected at least three increasing alphas that include the follow "
        "alpha");
  }
  if (o.max_candidates < 1) throw InputError("start pose search: expected candidates >= 1");
  if (!o.box_lower.allFinite() || !o.box_upper.allFinite() ||
      !(o.box_lower.array() < o.box_upper.array()).all()) {
    throw InputError(
        "start pose search: expected a hand box with finite lower < upper on x, y and z (the "
        "chain base frame), e.g. --box 0.55,0.15,-0.15,0.85,0.75,0.15");
  }
  const world::ManipulabilityReference ref = world::ReadManipulabilityReference(o.reference);
  const ik::KinematicChain chain(world::LoadChainFromUrdf(o.urdf, ref.base_link, ref.tip_link));
  const double m_max = ref.Find("all").m_max;
  ik::ManipulabilityEvaluator eval(chain);
  ik::KinematicsData data = chain.MakeData();
  const int n = chain.num_joints();
  const Eigen::VectorXd lo = chain.lower_limits(), hi = chain.upper_limits();

  StartPoseSearchResult r;
  r.lower = lo;
  r.upper = hi;
  for (const auto& j : chain.description().joints) r.joint_names.push_back(j.name);
  std::mt19937_64 rng(o.seed);
  Eigen::VectorXd q(n);
  for (int c = 0; c < o.max_candidates; ++c) {
    ++r.draws;
    for (int i = 0; i < n; ++i) {
      const double a = lo[i] + o.start_margin, b = hi[i] - o.start_margin;
      q[i] = a + (b - a) * ik::UnitInterval(rng());
    }
    chain.ForwardKinematics(q, &data);
    const Eigen::Vector3d p = data.X_BT.translation();
    if (!((p.array() >= o.box_lower.array()).all() && (p.array() <= o.box_upper.array()).all())) {
      continue;
    }
    const double m0 = eval.Value(q) / m_max;
    if (m0 < o.min_start_m || m0 > o.max_start_m) continue;
    ++r.in_box;
    // Step 3: the follow run.
    const RunFigures follow = RunOnce(o, q, m_max, o.follow_alpha);
    const engine::RunSummary& fs = follow.summary;
    if (!fs.completed || fs.fallback_ticks > 0 || !fs.goal_reached ||
        std::min(follow.lower_margin.minCoeff(), follow.upper_margin.minCoeff()) <= o.limit_zone) {
      continue;
    }
    ++r.followed;
    // Step 4: the sweep.
    std::vector<AlphaPeak> sweep;
    double margin = kInf;
    for (double alpha : o.alphas) {
      const RunFigures f = alpha == o.follow_alpha ? follow : RunOnce(o, q, m_max, alpha);
      AlphaPeak a;
      a.alpha = alpha;
      a.peak_m = f.summary.max_m_normalised;
      a.min_margin = std::min(f.lower_margin.minCoeff(), f.upper_margin.minCoeff());
      a.infeasible_ticks = f.summary.infeasible_ticks;
      margin = std::min(margin, a.min_margin);
      sweep.push_back(a);
    }
    std::size_t best = 0;
    for (std::size_t i = 1; i < sweep.size(); ++i) {
      if (sweep[i].peak_m > sweep[best].peak_m + 1e-9) best = i;
    }
    const bool interior = best != 0 && best + 1 != sweep.size() &&
                          sweep.back().peak_m < sweep[best].peak_m - o.min_fall;
    r.interior_optimum += interior;
    const bool pass =
        margin >= o.min_sweep_margin && sweep[best].peak_m >= sweep.front().peak_m + o.min_gain;
    r.passed += pass;
    if (o.verbose) {
      std::printf("draw %d (m0 %.3f)%s%s:", c, m0, pass ? " [passes]" : "",
                  interior ? " [interior optimum]" : "");
      for (const AlphaPeak& a : sweep) {
        std::printf(" %g:%.4f/%.2f/%d", a.alpha, a.peak_m, a.min_margin, a.infeasible_ticks);
      }
      std::printf("\n");
    }
    if (!pass || r.found) continue;
    r.found = true;
    r.candidate = c;
    r.q = q;
    r.hand = p;
    r.start_m = m0;
    r.start_lower_margin = q - lo;
    r.start_upper_margin = hi - q;
    r.follow_lower_margin = follow.lower_margin;
    r.follow_upper_margin = follow.upper_margin;
    r.sweep = sweep;
    r.best_alpha = sweep[best].alpha;
  }
  return r;
}

std::string StartPoseYaml(const StartPoseSearchOptions& o, const StartPoseSearchResult& r) {
  std::ostringstream y;
  y << "# Written by reflex_find_start_pose; regenerate rather than edit (README.md, \"Scenario "
       "1's start pose\").\n"
    << "# A start pose for the paper's scenario 1 where the maximum of m over the self-motion\n"
    << "# manifold along the path lies strictly inside the joint limits (no joint within\n"
    << "# limit_zone of a limit while following it at follow_alpha, none within\n"
    << "# min_sweep_margin at any alpha of the sweep).\n"
    << "method: >-\n"
    << "  Seeded uniform draws within the joint limits shrunk by start_margin; kept if the hand\n"
    << "  is in the box (base frame) and m/m_max at the start is within start_m; then the\n"
    << "  scenario-1 path (the hand rises lift along z in rise_time, cubic, held until\n"
    << "  duration), paper preset, strict, first order, kinematic plant, at follow_alpha; kept\n"
    << "  if no fallback, the goal reached and no joint within limit_zone of a limit; then the\n"
    << "  alpha sweep: kept if every alpha keeps every joint min_sweep_margin from its limits\n"
    << "  and the best peak of m/m_max beats alpha = 0's by min_gain. The first such draw is\n"
    << "  the result. draws_with_interior_optimum counts the swept draws whose peak against\n"
    << "  alpha is highest strictly inside the sweep and lower by min_fall at its largest\n"
    << "  alpha (the paper's Fig. 3).\n"
    << "settings:\n"
    << "  seed: " << o.seed << "\n"
    << "  max_candidates: " << o.max_candidates << "\n"
    << "  start_margin: " << Num(o.start_margin) << "\n"
    << "  box_lower: " << List(o.box_lower) << "\n"
    << "  box_upper: " << List(o.box_upper) << "\n"
    << "  start_m: [" << Num(o.min_start_m) << ", " << Num(o.max_start_m) << "]\n"
    << "  lift: " << Num(o.lift) << "\n"
    << "  rise_time: " << Num(o.rise_time) << "\n"
    << "  duration: " << Num(o.duration) << "\n"
    << "  follow_alpha: " << Num(o.follow_alpha) << "\n"
    << "  alphas: "
    << List(Eigen::Map<const Eigen::VectorXd>(o.alphas.data(),
                                              static_cast<Eigen::Index>(o.alphas.size())))
    << "\n"
    << "  limit_zone: " << Num(o.limit_zone) << "\n"
    << "  min_sweep_margin: " << Num(o.min_sweep_margin) << "\n"
    << "  min_gain: " << Num(o.min_gain) << "\n"
    << "  min_fall: " << Num(o.min_fall) << "\n"
    << "found: " << (r.found ? "true" : "false") << "\n"
    << "draws: " << r.draws << "\n"
    << "draws_in_box: " << r.in_box << "\n"
    << "draws_followed_inside: " << r.followed << "\n"
    << "draws_passed: " << r.passed << "\n"
    << "draws_with_interior_optimum: " << r.interior_optimum << "\n";
  if (!r.found) return y.str();
  y << "candidate: " << r.candidate << "\n"
    << "q: " << List(r.q) << "\n"
    << "hand_position: " << List(r.hand) << "\n"
    << "start_m_normalised: " << Num(r.start_m) << "\n"
    << "best_alpha: " << Num(r.best_alpha) << "\n"
    << "# Margins [rad]: at the start, and the smallest over the follow run.\n"
    << "joints:\n";
  for (std::size_t i = 0; i < r.joint_names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    y << "  - {name: " << r.joint_names[i] << ", lower: " << Num(r.lower[k])
      << ", upper: " << Num(r.upper[k]) << ", start_lower_margin: " << Num(r.start_lower_margin[k])
      << ", start_upper_margin: " << Num(r.start_upper_margin[k])
      << ", follow_lower_margin: " << Num(r.follow_lower_margin[k])
      << ", follow_upper_margin: " << Num(r.follow_upper_margin[k]) << "}\n";
  }
  y << "sweep:\n";
  for (const AlphaPeak& a : r.sweep) {
    y << "  - {alpha: " << Num(a.alpha) << ", peak_m_normalised: " << Num(a.peak_m)
      << ", min_joint_margin: " << Num(a.min_margin) << ", infeasible_ticks: " << a.infeasible_ticks
      << "}\n";
  }
  return y.str();
}

}  // namespace reflex::scenarios
