#include "engine/plant/cvode_integrator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "ik/errors.h"

namespace reflex::engine::plant {
namespace {

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct CvodeMemDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix A) const { SUNMatDestroy(A); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver LS) const { SUNLinSolFree(LS); }
};

// The pointee types of SUNDIALS' handle typedefs, for unique_ptr.
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using MemPtr = std::unique_ptr<void, CvodeMemDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;

}  // namespace

// The structured linear solver (see CvodeOptions::structured_linear_solver): position states p
// with f_p = y_{j(p)} have Newton rows x_p − γ x_{j(p)} = b_p, so x_p = b_p + γ x_{j(p)}; the
// other rows r become Σ_c (A_rc + γ Σ_{p: j(p) = c} A_rp) x_c = b_r − Σ_p A_rp b_p, an m × m
// system factorised by a partial-pivoting LU in fixed-capacity storage (no heap after set-up).
struct StructuredSolver {
  static constexpr int kMax = 64;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMax, 1>;
  int n = 0, m = 0;
  std::vector<int> positions;   // The eliminated states p.
  std::vector<int> partner;     // j(p) per entry of positions.
  std::vector<int> kept;        // The remaining states, in order.
  std::vector<int> kept_index;  // Per state: its index among kept, or −1.
  double gamma = 0.0;
  Matrix reduced;
  Matrix eliminated;  // m × (number of positions): A(kept r, positions[k]).
  Eigen::PartialPivLU<Matrix> lu;
  Vector rhs, solution;
  long setups = 0;

  static SUNLinearSolver_Type GetType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
  static SUNLinearSolver_ID GetId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
  static int Initialize(SUNLinearSolver) { return SUNLS_SUCCESS; }
  // Forms, from J (column-major n × n) and γ, the reduced matrix and the columns A(kept, p) that
  // Solve needs, by the same operations as CVODE's A = I − γJ (SUNMatScaleAddI: each entry times
  // −γ, then 1 added on the diagonal) followed by the elimination, so the same bits: only the
  // entries in use are formed, and A itself is never written (LinSys below).
  void Form(const double* J, double gamma_in) {
    const double c = -gamma_in;
    // A = I − γJ with J's row p = e_{j(p)}: γ = −A(p, j(p)).
    gamma = -(c * J[static_cast<std::ptrdiff_t>(partner[0]) * n + positions[0]]);
    for (int cc = 0; cc < m; ++cc) {
      const double* col = J + static_cast<std::ptrdiff_t>(kept[cc]) * n;
      for (int r = 0; r < m; ++r) {
        double a = c * col[kept[r]];
        if (r == cc) a += 1.0;
        reduced(r, cc) = a;
      }
    }
    for (size_t k = 0; k < positions.size(); ++k) {
      const double* col = J + static_cast<std::ptrdiff_t>(positions[k]) * n;
      const int cc = kept_index[partner[k]];
      for (int r = 0; r < m; ++r) {
        const double a = c * col[kept[r]];  // kept[r] ≠ positions[k]: off the diagonal
        eliminated(r, static_cast<int>(k)) = a;
        reduced(r, cc) += gamma * a;
      }
    }
  }
  static int Setup(SUNLinearSolver S, SUNMatrix /*A: not formed, see Form*/) {
    auto* self = static_cast<StructuredSolver*>(S->content);
    self->lu.compute(self->reduced);
    ++self->setups;
    // A singular reduced matrix means a singular A: a recoverable failure, as for the dense LU.
    const double pivot = self->lu.matrixLU().diagonal().cwiseAbs().minCoeff();
    return pivot > 0.0 && std::isfinite(pivot) ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  }
  static int Solve(SUNLinearSolver S, SUNMatrix /*A*/, N_Vector x, N_Vector b,
                   sunrealtype /*tol*/) {
    auto* self = static_cast<StructuredSolver*>(S->content);
    const int m = self->m;
    const double* bd = N_VGetArrayPointer(b);
    double* xd = N_VGetArrayPointer(x);
    for (int r = 0; r < m; ++r) self->rhs[r] = bd[self->kept[r]];
    for (size_t k = 0; k < self->positions.size(); ++k) {
      const double bp = bd[self->positions[k]];
      for (int r = 0; r < m; ++r) self->rhs[r] -= self->eliminated(r, static_cast<int>(k)) * bp;
    }
    self->solution = self->lu.solve(self->rhs);
    // x may alias b: read every b_p before writing.
    for (size_t k = 0; k < self->positions.size(); ++k) {
      const int p = self->positions[k];
      const double bp = bd[p];
      xd[p] = bp + self->gamma * self->solution[self->kept_index[self->partner[k]]];
    }
    for (int r = 0; r < m; ++r) xd[self->kept[r]] = self->solution[r];
    return self->solution.allFinite() ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
  }
  static int Free(SUNLinearSolver S) {
    // The content is owned by the Impl; only SUNDIALS' empty shell is freed here.
    S->content = nullptr;
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
  }
};

struct CvodeIntegrator::Impl {
  OdeSystem* system = nullptr;
  int n = 0;
  // Declaration order is destruction order reversed: the solver objects go before the context.
  ContextPtr context;
  VectorPtr y;
  MatrixPtr A;
  LinearSolverPtr linear_solver;
  MemPtr mem;
  char last_message[512] = {0};
  // The last Jacobian computed, column-major, and whether the next request may reuse it.
  std::vector<double> jacobian_cache;
  bool have_cache = false;
  bool reuse_next = false;
  bool use_jacobian = false;  // The system's Jacobian() instead of difference quotients.
  StructuredSolver structured;

  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    return self->system->Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
  }

  // J = ∂f/∂y into CVODE's dense matrix: the system's own (use_jacobian) or a forward
  // difference quotient, column by column. Either way it is kept for the reuse after a restart.
  static int Jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data,
                      N_Vector tmp1, N_Vector tmp2, N_Vector /*tmp3*/) {
    auto* self = static_cast<Impl*>(user_data);
    const int n = self->n;
    double* cache = self->jacobian_cache.data();
    if (self->reuse_next && self->have_cache) {
      self->reuse_next = false;
      for (int j = 0; j < n; ++j) {
        double* col = SM_COLUMN_D(J, j);
        for (int i = 0; i < n; ++i) col[i] = cache[j * n + i];
      }
      return 0;
    }
    self->reuse_next = false;
    const double* y_data = N_VGetArrayPointer(y);
    const double* f_data = N_VGetArrayPointer(fy);
    if (self->use_jacobian) {
      if (!self->system->Jacobian(t, y_data, f_data, cache)) return 1;
      for (int j = 0; j < n; ++j) {
        double* col = SM_COLUMN_D(J, j);
        for (int i = 0; i < n; ++i) col[i] = cache[j * n + i];
      }
      self->have_cache = true;
      return 0;
    }
    double* y_pert = N_VGetArrayPointer(tmp1);
    double* f_pert = N_VGetArrayPointer(tmp2);
    const double sqrt_eps = std::sqrt(std::numeric_limits<double>::epsilon());
    for (int i = 0; i < n; ++i) y_pert[i] = y_data[i];
    for (int j = 0; j < n; ++j) {
      const double inc = sqrt_eps * std::max(std::abs(y_data[j]), 1.0);
      y_pert[j] = y_data[j] + inc;
      const double actual_inc = y_pert[j] - y_data[j];
      if (!self->system->Rhs(t, y_pert, f_pert)) return 1;
      double* col = SM_COLUMN_D(J, j);
      for (int i = 0; i < n; ++i) {
        col[i] = (f_pert[i] - f_data[i]) / actual_inc;
        cache[j * n + i] = col[i];
      }
      y_pert[j] = y_data[j];
    }
    self->have_cache = true;
    return 0;
  }

  // CVODE's linear system function for the structured solver (CVodeSetLinSysFn): what CVODE's
  // own does (J from Jacobian() unless CVODE says the last one will do; jcur says which), but
  // instead of copying J into A and forming A = I − γJ in full, the solver forms the entries it
  // uses from the kept J (StructuredSolver::Form). A is not written.
  static int LinSys(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix A, sunbooleantype jok,
                    sunbooleantype* jcur, sunrealtype gamma, void* user_data, N_Vector tmp1,
                    N_Vector tmp2, N_Vector tmp3) {
    auto* self = static_cast<Impl*>(user_data);
    if (jok && self->have_cache) {
      *jcur = SUNFALSE;
    } else {
      *jcur = SUNTRUE;
      const int flag = Jacobian(t, y, fy, A, user_data, tmp1, tmp2, tmp3);
      if (flag != 0) return flag;
    }
    self->structured.Form(self->jacobian_cache.data(), gamma);
    return 0;
  }

  static void ErrorHandler(int error_code, const char* module, const char* function, char* msg,
                           void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    std::snprintf(self->last_message, sizeof(self->last_message), "%s (%d) in %s/%s: %s",
                  CvodeIntegrator::FlagName(error_code).c_str(), error_code,
                  module != nullptr ? module : "?", function != nullptr ? function : "?",
                  msg != nullptr ? msg : "");
  }
};

namespace {

void Check(int flag, const char* call) {
  if (flag < 0) {
    throw std::runtime_error(std::string("CvodeIntegrator: ") + call + " failed with " +
                             CvodeIntegrator::FlagName(flag) + ".");
  }
}

}  // namespace

CvodeIntegrator::CvodeIntegrator(OdeSystem* system, const CvodeOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  if (system == nullptr || system->size() < 1) {
    throw InputError("CvodeIntegrator: the system must have at least one state.");
  }
  if (!(options.relative_tolerance > 0.0) || !(options.absolute_tolerance > 0.0) ||
      !std::isfinite(options.relative_tolerance) || !std::isfinite(options.absolute_tolerance)) {
    throw InputError("CvodeIntegrator: tolerances must be finite and positive.");
  }
  if (options.max_steps < 1 || options.max_order < 1 || options.max_order > 5 ||
      !(options.max_step >= 0.0) || !(options.initial_step >= 0.0) ||
      !std::isfinite(options.max_step) || !std::isfinite(options.initial_step)) {
    throw InputError(
        "CvodeIntegrator: max_steps must be >= 1, max_order in [1, 5], max_step and "
        "initial_step finite and >= 0.");
  }
  Impl& d = *impl_;
  d.system = system;
  d.n = system->size();
  d.jacobian_cache.assign(static_cast<size_t>(d.n) * d.n, 0.0);
  d.use_jacobian = options.use_system_jacobian && system->HasJacobian();
  SUNContext ctx = nullptr;
  Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  d.context.reset(ctx);
  d.y.reset(N_VNew_Serial(d.n, ctx));
  if (!d.y) throw std::runtime_error("CvodeIntegrator: N_VNew_Serial failed.");
  N_VConst(0.0, d.y.get());
  d.mem.reset(CVodeCreate(CV_BDF, ctx));
  if (!d.mem) throw std::runtime_error("CvodeIntegrator: CVodeCreate failed.");
  void* mem = d.mem.get();
  Check(CVodeSetErrHandlerFn(mem, &Impl::ErrorHandler, &d), "CVodeSetErrHandlerFn");
  Check(CVodeInit(mem, &Impl::Rhs, 0.0, d.y.get()), "CVodeInit");
  Check(CVodeSetUserData(mem, &d), "CVodeSetUserData");
  VectorPtr atol(N_VNew_Serial(d.n, ctx));  // CVODE keeps its own copy.
  if (!atol) throw std::runtime_error("CvodeIntegrator: N_VNew_Serial failed.");
  double* atol_data = N_VGetArrayPointer(atol.get());
  system->AbsoluteTolerances(options.absolute_tolerance, atol_data);
  for (int i = 0; i < d.n; ++i) {
    if (!(atol_data[i] > 0.0) || !std::isfinite(atol_data[i])) {
      throw InputError("CvodeIntegrator: tolerances must be finite and positive.");
    }
  }
  Check(CVodeSVtolerances(mem, options.relative_tolerance, atol.get()), "CVodeSVtolerances");
  d.A.reset(SUNDenseMatrix(d.n, d.n, ctx));
  if (!d.A) throw std::runtime_error("CvodeIntegrator: SUNDenseMatrix failed.");
  StructuredSolver& ss = d.structured;
  ss.n = d.n;
  ss.kept_index.assign(d.n, -1);
  std::vector<bool> is_rate(d.n, false);
  for (int i = 0; i < d.n; ++i) {
    const int j = system->RateStateOf(i);
    if (j < 0) continue;
    if (j >= d.n || j == i || system->RateStateOf(j) >= 0 || is_rate[j]) {
      throw InputError(
          "CvodeIntegrator: RateStateOf must pair each position state with a "
          "distinct non-position state.");
    }
    is_rate[j] = true;
    ss.positions.push_back(i);
    ss.partner.push_back(j);
  }
  for (int i = 0; i < d.n; ++i) {
    if (system->RateStateOf(i) >= 0) continue;
    ss.kept_index[i] = static_cast<int>(ss.kept.size());
    ss.kept.push_back(i);
  }
  ss.m = static_cast<int>(ss.kept.size());
  if (options.structured_linear_solver && !ss.positions.empty() && ss.m <= StructuredSolver::kMax) {
    ss.reduced.setZero(ss.m, ss.m);
    ss.eliminated.setZero(ss.m, static_cast<int>(ss.positions.size()));
    ss.rhs.setZero(ss.m);
    ss.solution.setZero(ss.m);
    ss.lu = Eigen::PartialPivLU<StructuredSolver::Matrix>(ss.m);
    SUNLinearSolver LS = SUNLinSolNewEmpty(ctx);
    if (LS == nullptr) throw std::runtime_error("CvodeIntegrator: SUNLinSolNewEmpty failed.");
    LS->content = &ss;
    LS->ops->gettype = &StructuredSolver::GetType;
    LS->ops->getid = &StructuredSolver::GetId;
    LS->ops->initialize = &StructuredSolver::Initialize;
    LS->ops->setup = &StructuredSolver::Setup;
    LS->ops->solve = &StructuredSolver::Solve;
    LS->ops->free = &StructuredSolver::Free;
    d.linear_solver.reset(LS);
  } else {
    d.linear_solver.reset(SUNLinSol_Dense(d.y.get(), d.A.get(), ctx));
  }
  if (!d.linear_solver) throw std::runtime_error("CvodeIntegrator: SUNLinSol_Dense failed.");
  Check(CVodeSetLinearSolver(mem, d.linear_solver.get(), d.A.get()), "CVodeSetLinearSolver");
  if (d.linear_solver->content == &ss) {
    Check(CVodeSetLinSysFn(mem, &Impl::LinSys), "CVodeSetLinSysFn");
  } else {
    Check(CVodeSetJacFn(mem, &Impl::Jacobian), "CVodeSetJacFn");
  }
  Check(CVodeSetMaxOrd(mem, options.max_order), "CVodeSetMaxOrd");
  Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
  Check(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep");
  Check(CVodeSetInitStep(mem, options.initial_step), "CVodeSetInitStep");
  Check(CVodeSetMaxHnilWarns(mem, -1), "CVodeSetMaxHnilWarns");
}

CvodeIntegrator::~CvodeIntegrator() {
  // Free in dependency order: CVODE memory, then solver, matrix, vector, and the context last.
  impl_->mem.reset();
  impl_->linear_solver.reset();
  impl_->A.reset();
  impl_->y.reset();
  impl_->context.reset();
}

int CvodeIntegrator::Reinitialize(double t0, const double* y0) {
  Impl& d = *impl_;
  double* y = N_VGetArrayPointer(d.y.get());
  for (int i = 0; i < d.n; ++i) y[i] = y0[i];
  d.last_message[0] = '\0';
  d.reuse_next = true;
  const int flag = CVodeReInit(d.mem.get(), t0, d.y.get());
  if (flag < 0) return flag;
  return CVodeSetInitStep(d.mem.get(), options_.initial_step);
}

int CvodeIntegrator::Advance(double tout, double t_stop, long max_steps, double* y_out, double* t) {
  Impl& d = *impl_;
  void* mem = d.mem.get();
  if (max_steps <= 0) {
    std::snprintf(d.last_message, sizeof(d.last_message),
                  "CV_TOO_MUCH_WORK: the per-step limit of internal steps was used up");
    CVodeGetCurrentTime(mem, t);
    // The solution where CVODE stands (tn), consistent with *t.
    if (CVodeGetDky(mem, *t, 0, d.y.get()) < 0)
      N_VConst(std::numeric_limits<double>::quiet_NaN(), d.y.get());
    const double* y = N_VGetArrayPointer(d.y.get());
    for (int i = 0; i < d.n; ++i) y_out[i] = y[i];
    return CV_TOO_MUCH_WORK;
  }
  int flag = CVodeSetMaxNumSteps(mem, max_steps);
  if (flag < 0) return flag;
  flag = CVodeSetStopTime(mem, t_stop);
  if (flag < 0) return flag;
  double t_reached = 0.0;
  flag = CVode(mem, tout, d.y.get(), &t_reached, CV_NORMAL);
  *t = t_reached;
  const double* y = N_VGetArrayPointer(d.y.get());
  for (int i = 0; i < d.n; ++i) y_out[i] = y[i];
  return flag;
}

long CvodeIntegrator::num_steps() const {
  long n = 0;
  CVodeGetNumSteps(impl_->mem.get(), &n);
  return n;
}

long CvodeIntegrator::num_rhs_evaluations() const {
  long n = 0;
  CVodeGetNumRhsEvals(impl_->mem.get(), &n);
  return n;
}

long CvodeIntegrator::num_jacobian_evaluations() const {
  long n = 0;
  CVodeGetNumJacEvals(impl_->mem.get(), &n);
  return n;
}

std::string CvodeIntegrator::FlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS.
  std::string result = name != nullptr ? name : "CV_UNKNOWN_FLAG";
  std::free(name);
  return result;
}

std::string CvodeIntegrator::LastMessage() const { return impl_->last_message; }

int CvodeIntegrator::TooMuchWorkFlag() { return CV_TOO_MUCH_WORK; }

}  // namespace reflex::engine::plant
