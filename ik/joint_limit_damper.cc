#include "ik/joint_limit_damper.h"

#include <algorithm>
#include <cmath>

namespace reflex::ik {

bool JointDamperOptions::IsValid(double dt, std::string* error) const {
  auto fail = [error](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!std::isfinite(influence) || !std::isfinite(security) || !std::isfinite(gain)) {
    return fail("joint damper: influence, security and gain must be finite");
  }
  if (!(security >= 0.0) || !(influence > security)) {
    return fail("joint damper: need 0 <= security < influence");
  }
  if (!(gain > 0.0)) return fail("joint damper: gain must be positive");
  if (gain * dt > influence - security) {
    return fail(
        "joint damper: gain * dt must not exceed influence - security (one tick would "
        "overshoot the security distance); lower the gain or widen the zone");
  }
  if (!(max_acceleration > 0.0)) return fail("joint damper: max_acceleration must be positive");
  return true;
}

JointBoundsReport ComputeJointVelocityBounds(const KinematicChain& chain,
                                             const JointDamperOptions& options, double dt,
                                             const JointVector& q, const JointVector& qdot_previous,
                                             JointVector* lo, JointVector* hi) {
  JointBoundsReport report;
  const int n = chain.num_joints();
  lo->resize(n);
  hi->resize(n);
  const double zone = options.influence - options.security;
  for (int i = 0; i < n; ++i) {
    const double vmax = chain.velocity_limits()[i];
    double l = -vmax;
    double h = vmax;
    const double d_lo = q[i] - chain.lower_limits()[i];
    const double d_hi = chain.upper_limits()[i] - q[i];
    if (d_lo < options.influence) l = std::max(l, -options.gain * (d_lo - options.security) / zone);
    if (d_hi < options.influence) h = std::min(h, options.gain * (d_hi - options.security) / zone);
    if (d_lo < options.security || d_hi < options.security) report.beyond_security = true;
    l = std::min(l, vmax);
    h = std::max(h, -vmax);
    if (l > h) l = h = 0.5 * (l + h);
    if (std::isfinite(options.max_acceleration)) {
      const double dv = options.max_acceleration * dt;
      const double la = std::max(l, qdot_previous[i] - dv);
      const double ha = std::min(h, qdot_previous[i] + dv);
      if (la <= ha) {
        l = la;
        h = ha;
      } else {
        report.acceleration_limit_yielded = true;
      }
    }
    (*lo)[i] = l;
    (*hi)[i] = h;
  }
  return report;
}

}  // namespace reflex::ik
