#pragma once

/// @file
/// The time-varying stiffness f_e(t) of the relaxed path constraint (the weight of the slack δ):
/// Q_high at the start and the end of the task so that δ ≈ 0 there, Q_low in the middle, joined
/// over T_ρ by degree-5 polynomials whose first and second derivatives vanish at both ends
/// (Dufour and Suleiman, §II-B, Fig. 2).

#include <string>

namespace reflex::ik {

struct StiffnessProfileOptions {
  double q_high = 1e6;   ///< Weight at the ends of the task.
  double q_low = 10.0;   ///< Weight in the middle.
  double t_rho = 1.0;    ///< Duration T_ρ of each transition [s].
  double t_final = 4.0;  ///< Task duration T_f [s].

  /// q_high ≥ q_low > 0, all finite; 0 < t_rho and 2·t_rho ≤ t_final.
  bool IsValid(std::string* error) const;
};

class StiffnessProfile {
 public:
  /// @throws std::exception (reflex::InputError) if !options.IsValid().
  explicit StiffnessProfile(const StiffnessProfileOptions& options);

  /// f_e(t): Q_high for t ≤ 0 and t ≥ T_f.
  double Value(double t) const;
  /// df_e/dt, for tests and plots.
  double Derivative(double t) const;
  /// d²f_e/dt².
  double SecondDerivative(double t) const;

  const StiffnessProfileOptions& options() const { return options_; }

 private:
  // Blend s ∈ [0, 1] from Q_high (s = 0) to Q_low (s = 1) and its time derivatives.
  void Blend(double t, double* s, double* ds, double* dds) const;

  StiffnessProfileOptions options_;
};

}  // namespace reflex::ik
