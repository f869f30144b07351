#pragma once

/// @file
/// Generalised joint-velocity bounds (the paper's equation (3)): the velocity damper of Faverjon
/// and Tournassoud, as used by Kanoun, combined with the velocity limits and an optional
/// acceleration limit. With d⁻ = q − q_min and d⁺ = q_max − q the distances to the limits,
///   q̇ ≥ −ξ (d⁻ − ρ_s)/(ρ_i − ρ_s) when d⁻ < ρ_i,   q̇ ≤ ξ (d⁺ − ρ_s)/(ρ_i − ρ_s) when d⁺ < ρ_i,
/// intersected with |q̇| ≤ q̇_max. ρ_i is the influence distance, ρ_s the security distance
/// (the joint never comes closer than ρ_s to its limit) and ξ the damper's gain. For a sampled
/// loop the damper needs ξ·T ≤ ρ_i − ρ_s, or one tick could overshoot ρ_s; the options check it.

#include <limits>
#include <string>

#include "ik/kinematic_chain.h"

namespace reflex::ik {

struct JointDamperOptions {
  double influence = 0.15;  ///< ρ_i [rad].
  double security = 0.02;   ///< ρ_s [rad], 0 ≤ ρ_s < ρ_i.
  double gain = 1.0;        ///< ξ [rad/s].
  /// |q̈| limit [rad/s²] applied against the previous command; infinity to disable. The default
  /// 10 rad/s² keeps the command within what a torque-limited arm can follow within a tick: in
  /// the closed-loop property campaign, without it, commands above ~2 rad/s that the rigid
  /// plant could not brake from let slow obstacles come within d_s with no fallback reported
  /// (266 ticks of 75,317, up to 18.8 mm); with it, none.
  double max_acceleration = 10.0;

  /// Finite, 0 ≤ security < influence, gain > 0, gain·dt ≤ influence − security,
  /// max_acceleration > 0.
  bool IsValid(double dt, std::string* error) const;
};

/// Outcome of one evaluation of the bounds.
struct JointBoundsReport {
  bool acceleration_limit_yielded = false;  ///< The acceleration limit was dropped for a joint
                                            ///< because it conflicted with position safety.
  bool beyond_security = false;  ///< Some joint was closer than ρ_s to a limit (or past it).
};

/// Computes lo ≤ q̇ ≤ hi for every joint. The interval is never empty: a joint inside its
/// security zone (or past its limit) gets a lower bound that pushes it back out, capped at the
/// velocity limit; if both dampers of a very short range conflict, both bounds become their mean.
/// An acceleration limit is applied only where it leaves a non-empty interval: position safety
/// comes first.
/// @pre q, qdot_previous have n entries and are finite; options.IsValid().
JointBoundsReport ComputeJointVelocityBounds(const KinematicChain& chain,
                                             const JointDamperOptions& options, double dt,
                                             const JointVector& q, const JointVector& qdot_previous,
                                             JointVector* lo, JointVector* hi);

}  // namespace reflex::ik
