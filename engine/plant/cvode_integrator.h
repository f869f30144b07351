#pragma once

/// @file
/// A RAII wrapper of SUNDIALS CVODE (BDF, Newton iteration, dense direct linear solver) for the
/// plants. SUNDIALS headers are included only in cvode_integrator.cc; this header exposes none
/// of its types.
///
/// Jacobian: the system's own (OdeSystem::Jacobian, if it has one and use_system_jacobian; the
/// plants give an analytic approximation that costs about two right-hand sides), else a
/// difference quotient computed by this wrapper (one extra right-hand side per state column,
/// increment σ_j = √ε·max(|y_j|, 1)), written straight into CVODE's dense matrix. CVODE's
/// built-in difference quotient would do the same but allocates an N_Vector header on every
/// Jacobian evaluation; ours uses preallocated storage, so CVode() does not allocate after
/// set-up. Either only feeds the modified Newton iteration, never the error test, so an
/// approximate Jacobian costs iterations, not accuracy. CVODE re-evaluates the Jacobian only when
/// Newton converges slowly or every 50 steps (its default), so its cost is amortised. CVODE always
/// asks for a fresh Jacobian after CVodeReInit; Reinitialize() lets that first request return the
/// last Jacobian computed instead (the plants re-initialise at tick boundaries, where the state is
/// continuous and only the held command changes, which enters f but not ∂f/∂y except through torque
/// clipping); CVODE's own rules (slow Newton convergence, 50 steps) then refresh it.
///
/// Linear solver: SUNDIALS' dense LU of the whole N × N Newton matrix I − γJ, or (default, if
/// the system names its position/rate pairs, OdeSystem::RateStateOf) a custom SUNLinearSolver
/// that eliminates the position states from it and factorises the remaining N/2 × N/2 system
/// with a partial-pivoting LU (Eigen, fixed-capacity storage): exact, an 8 times smaller LU.
///
/// Tolerances: rtol is scalar; the absolute tolerance is per state (CVodeSVtolerances), from
/// OdeSystem::AbsoluteTolerances (by default the scalar absolute_tolerance for every state).
///
/// Errors: CVODE's own error printing is replaced by a handler that keeps the last message in a
/// fixed buffer; failures come back as CVODE flags, and FlagName() gives their names.

#include <memory>
#include <string>

namespace reflex::engine::plant {

/// The ODE ẏ = f(t, y) the integrator solves.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// The number of states.
  virtual int size() const = 0;
  /// Writes f(t, y) to ydot. Must not allocate.
  /// @returns false if f cannot be evaluated at y (non-finite input or output); CVODE then
  /// retries with a smaller step (a recoverable RHS failure) and eventually fails.
  virtual bool Rhs(double t, const double* y, double* ydot) = 0;
  /// Whether Jacobian() is implemented (else the integrator uses difference quotients).
  virtual bool HasJacobian() const { return false; }
  /// Writes an approximation of ∂f/∂y at (t, y), where f(t, y) = fy, to J (column-major,
  /// size() × size(), every entry). It only feeds CVODE's modified Newton iteration: an error
  /// costs iterations, not accuracy. Must not allocate.
  /// @returns false if it cannot be evaluated (a recoverable failure, as for Rhs).
  virtual bool Jacobian(double /*t*/, const double* /*y*/, const double* /*fy*/, double* /*J*/) {
    return false;
  }
  /// For a position state i whose right-hand side is exactly another state (f_i(t, y) = y_j,
  /// e.g. q̇ = v), j; else −1 (the default). If the system names such pairs, the structured
  /// linear solver (CvodeOptions::structured_linear_solver) eliminates the position states from
  /// every Newton system. The Jacobian's rows i must then be the unit rows e_j (the plants'
  /// analytic ones are; a difference quotient of f_i = y_j is exact too).
  virtual int RateStateOf(int /*i*/) const { return -1; }
  /// Writes per-state absolute tolerances to atol (size() entries) given the scalar one of
  /// CvodeOptions. The default uses the scalar for every state.
  virtual void AbsoluteTolerances(double scalar_atol, double* atol) const {
    for (int i = 0; i < size(); ++i) atol[i] = scalar_atol;
  }
};

/// Integrator settings. The defaults are the plants' (see dynamic_plant.h for why).
struct CvodeOptions {
  double relative_tolerance = 1e-6;  ///< rtol, scalar.
  /// atol: the scalar the system's AbsoluteTolerances() starts from (the plants: angles, rad).
  double absolute_tolerance = 1e-8;
  long max_steps = 5000;  ///< Internal steps allowed per Advance() call (mxstep).
  int max_order = 5;      ///< BDF order limit (1…5).
  double max_step = 0.0;  ///< hmax, s; 0 means no limit.
  /// h0 of the first internal step after each (re)initialisation, s; 0: CVODE's estimate (which
  /// costs two or more extra right-hand sides per restart).
  double initial_step = 1e-4;
  /// Use the system's Jacobian() if it has one (else difference quotients).
  bool use_system_jacobian = true;
  /// Solve CVODE's Newton systems (I − γJ) x = b with the position states eliminated (see
  /// OdeSystem::RateStateOf): x_i = b_i + γ x_j for each pair, and a dense LU of the remaining
  /// m × m system (m = 7 for the rigid arm, 14 for the series-elastic one, instead of 14 and
  /// 28). Exact: the same solution as SUNDIALS' dense LU up to rounding. Its entries of I − γJ
  /// are formed from the last J directly (CVODE's linear-system function), so CVODE neither
  /// copies J nor forms the whole of I − γJ at each Newton set-up. False, or a system without
  /// pairs: SUNDIALS' dense LU of the whole matrix.
  bool structured_linear_solver = true;
};

/// CVODE (BDF + Newton + dense LU) on an OdeSystem.
class CvodeIntegrator {
 public:
  /// Allocates CVODE's context, memory, vector, matrix and linear solver.
  /// @param system Must outlive the integrator.
  /// @throws std::exception (reflex::InputError) if an option is out of range, or
  /// std::runtime_error if CVODE cannot be set up (the message has the flag name).
  CvodeIntegrator(OdeSystem* system, const CvodeOptions& options);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Restarts the integration at (t0, y0) (CVodeReInit: order 1, new initial step).
  /// @returns CVODE's flag (0 on success).
  int Reinitialize(double t0, const double* y0);

  /// Integrates to tout (CV_NORMAL), not stepping past t_stop (CVodeSetStopTime), allowing at
  /// most max_steps internal steps in this call (≤ 0: return CV_TOO_MUCH_WORK at once).
  /// Writes the solution at the returned time to y and that time to *t.
  /// @returns CVODE's flag: CV_SUCCESS or CV_TSTOP_RETURN on success, negative on failure.
  int Advance(double tout, double t_stop, long max_steps, double* y, double* t);

  /// The current solution time of CVODE (tn) and the number of internal steps taken so far.
  long num_steps() const;
  long num_rhs_evaluations() const;
  long num_jacobian_evaluations() const;
  /// The default max_steps of the options.
  long max_steps() const { return options_.max_steps; }

  /// The name of a CVODE return flag, e.g. "CV_TOO_MUCH_WORK" (allocates).
  static std::string FlagName(int flag);
  /// The last message CVODE reported to the error handler ("" if none since Reinitialize).
  std::string LastMessage() const;
  /// The flag value CVODE uses for "too much work" (for callers that enforce their own limit).
  static int TooMuchWorkFlag();

  struct Impl;

 private:
  CvodeOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reflex::engine::plant
