#include "ik/stiffness_profile.h"

#include <cmath>

#include "ik/errors.h"

namespace reflex::ik {

bool StiffnessProfileOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!std::isfinite(q_high) || !std::isfinite(q_low) || !(q_low > 0.0) || q_high < q_low) {
    return fail("relaxation stiffness: need finite q_high >= q_low > 0");
  }
  if (!std::isfinite(t_rho) || !std::isfinite(t_final) || !(t_rho > 0.0) || 2.0 * t_rho > t_final) {
    return fail("relaxation stiffness: need 0 < t_rho and 2 * t_rho <= t_final");
  }
  return true;
}

StiffnessProfile::StiffnessProfile(const StiffnessProfileOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw InputError(error);
}

void StiffnessProfile::Blend(double t, double* s, double* ds, double* dds) const {
  // The quintic smoothstep σ(u) = 10u³ − 15u⁴ + 6u⁵ has σ(0) = 0, σ(1) = 1 and zero first and
  // second derivatives at both ends.
  const double Tr = options_.t_rho;
  const double Tf = options_.t_final;
  double u = 0.0, sign = 0.0;
  if (t <= 0.0 || t >= Tf) {
    *s = *ds = *dds = 0.0;
    return;
  }
  if (t < Tr) {
    u = t / Tr;
    sign = 1.0;
  } else if (t <= Tf - Tr) {
    *s = 1.0;
    *ds = *dds = 0.0;
    return;
  } else {
    u = (Tf - t) / Tr;
    sign = -1.0;
  }
  const double u2 = u * u, u3 = u2 * u;
  *s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  *ds = sign * (30.0 * u2 - 60.0 * u3 + 30.0 * u2 * u2) / Tr;
  *dds = (60.0 * u - 180.0 * u2 + 120.0 * u3) / (Tr * Tr);
}

double StiffnessProfile::Value(double t) const {
  double s, ds, dds;
  Blend(t, &s, &ds, &dds);
  return options_.q_high + (options_.q_low - options_.q_high) * s;
}

double StiffnessProfile::Derivative(double t) const {
  double s, ds, dds;
  Blend(t, &s, &ds, &dds);
  return (options_.q_low - options_.q_high) * ds;
}

double StiffnessProfile::SecondDerivative(double t) const {
  double s, ds, dds;
  Blend(t, &s, &ds, &dds);
  return (options_.q_low - options_.q_high) * dds;
}

}  // namespace reflex::ik
