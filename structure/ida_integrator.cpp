#include "ida_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fmt/format.h>
#include <idas/idas.h>

#include "piezoflag/errors.hpp"

namespace piezoflag {

namespace {

IdaIntegrator* self(void* user_data) { return static_cast<IdaIntegrator*>(user_data); }

int residual_tramp(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* ud) {
  return self(ud)->residual_cb(t, y, yp, r);
}
int jacobian_tramp(realtype t, realtype cj, N_Vector y, N_Vector, N_Vector, SUNMatrix J, void* ud,
                   N_Vector, N_Vector, N_Vector) {
  return self(ud)->jacobian_cb(t, cj, y, J);
}
int quadrature_tramp(realtype t, N_Vector y, N_Vector yp, N_Vector q, void* ud) {
  return self(ud)->quadrature_cb(t, y, yp, q);
}
int root_tramp(realtype t, N_Vector y, N_Vector yp, realtype* g, void* ud) {
  return self(ud)->root_cb(t, y, yp, g);
}
void error_tramp(int code, const char*, const char* function, char* msg, void* ud) {
  self(ud)->error_cb(code, function, msg);
}

bool all_finite(const double* v, long n) {
  for (long i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

} // namespace

IdaIntegrator::IdaIntegrator(const Beam& beam, const SolverParams& p, double t_stop)
    : beam_(beam), p_(p), t_stop_(t_stop), pattern_(beam.layout().size) {}

void IdaIntegrator::MemDeleter::operator()(void* m) const { IDAFree(&m); }

namespace {

/// What an IDA failure flag means, in the user's terms (the flag's name alone says little).
const char* ida_flag_meaning(int flag) {
  switch (flag) {
  case IDA_TOO_MUCH_ACC: return "the tolerances cannot be met (raise solver.rtol or solver.atol)";
  case IDA_ERR_FAIL:
    return "the error test failed repeatedly or with the smallest step (a stiff or singular "
           "system, a discontinuous forcing)";
  case IDA_CONV_FAIL:
    return "the Newton iteration did not converge repeatedly or with the smallest step";
  case IDA_LSETUP_FAIL: return "the KLU factorization of the Jacobian failed (a singular matrix)";
  case IDA_LSOLVE_FAIL: return "the KLU solve failed";
  case IDA_RES_FAIL: return "the residual function failed unrecoverably";
  case IDA_REP_RES_ERR: return "the residual was not finite repeatedly";
  case IDA_CONSTR_FAIL: return "the inequality constraints could not be met";
  case IDA_RTFUNC_FAIL: return "the event (root) function failed";
  case IDA_FIRST_RES_FAIL: return "the first residual evaluation failed";
  default: return "";
  }
}

} // namespace

void IdaIntegrator::check(int flag, const char* call) const {
  if (flag >= 0) return;
  // The step IDA was attempting when it gave up: a tiny h says the system, not the
  // budget, is the problem.
  realtype h = 0;
  if (mem_) IDAGetCurrentStep(mem_.get(), &h);
  const std::string meaning = ida_flag_meaning(flag);
  throw SolverError(fmt::format("{} failed at t = {:.6g} (step h = {:.3g}): {}{} (flag {}){}",
                                call, t_, h, IDAGetReturnFlagName(flag),
                                meaning.empty() ? "" : ", " + meaning, flag,
                                last_error_.empty() ? "" : "; SUNDIALS says: " + last_error_),
                    t_);
}

void IdaIntegrator::initialize(double t0, const std::vector<double>& y0,
                               const std::vector<double>& yp0) {
  const BeamLayout& L = beam_.layout();
  const long n = L.size;
  t_ = t0;
  y_out_ = y0;
  y_ = sun::make_vector(n, ctx_);
  yp_ = sun::make_vector(n, ctx_);
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(y_.get()));
  std::copy(yp0.begin(), yp0.end(), N_VGetArrayPointer(yp_.get()));

  mem_.reset(sun::not_null(IDACreate(ctx_), "IDACreate"));
  check(IDASetErrHandlerFn(mem_.get(), error_tramp, this), "IDASetErrHandlerFn");
  check(IDAInit(mem_.get(), residual_tramp, t0, y_.get(), yp_.get()), "IDAInit");
  check(IDASetUserData(mem_.get(), this), "IDASetUserData");

  // Algebraic variables (tension, GGL multiplier) stay out of the error test: the index-2
  // system's algebraic components converge one order lower and would force tiny steps.
  id_ = sun::make_vector(n, ctx_);
  const std::vector<double> mask = beam_.differential_mask();
  std::copy(mask.begin(), mask.end(), N_VGetArrayPointer(id_.get()));
  check(IDASetId(mem_.get(), id_.get()), "IDASetId");
  check(IDASetSuppressAlg(mem_.get(), SUNTRUE), "IDASetSuppressAlg");
  // The algebraic variables enter the Newton convergence test only: an index-2 multiplier
  // converges like 1/h, so a tight absolute tolerance on it stalls the corrector at small h.
  atol_ = sun::make_vector(n, ctx_);
  double* at = N_VGetArrayPointer(atol_.get());
  for (long i = 0; i < n; ++i)
    at[i] = mask[i] > 0 ? p_.atol : kAlgebraicAtol;
  // A segment electrode's voltage is algebraic of index 1 (a linear function of its charge
  // and the curvature): converged like the states it follows.
  for (int k = 0; k < L.n_segment; ++k)
    at[L.volt + k] = p_.atol;
  check(IDASVtolerances(mem_.get(), p_.rtol, atol_.get()), "IDASVtolerances");

  beam_.jacobian(t0, 1.0, y0.data(), pattern_, kin_); // records the sparsity pattern
  A_ = sun::make_csc(pattern_, ctx_);
  ls_ = sun::LinearSolver(sun::not_null(SUNLinSol_KLU(y_.get(), A_.get(), ctx_), "SUNLinSol_KLU"));
  check(IDASetLinearSolver(mem_.get(), ls_.get(), A_.get()), "IDASetLinearSolver");
  check(IDASetJacFn(mem_.get(), jacobian_tramp), "IDASetJacFn");

  check(IDASetMaxOrd(mem_.get(), p_.max_order), "IDASetMaxOrd");
  if (p_.max_step > 0) check(IDASetMaxStep(mem_.get(), p_.max_step), "IDASetMaxStep");
  check(IDASetStopTime(mem_.get(), t_stop_), "IDASetStopTime");

  q_ = sun::make_vector(3, ctx_);
  N_VConst(0.0, q_.get());
  check(IDAQuadInit(mem_.get(), quadrature_tramp, q_.get()), "IDAQuadInit");
  check(IDAQuadSStolerances(mem_.get(), p_.rtol, p_.atol), "IDAQuadSStolerances");
  check(IDASetQuadErrCon(mem_.get(), SUNTRUE), "IDASetQuadErrCon");
  // Diode bridges switch where IDA's root-finding puts their events (docs/circuits.md).
  if (beam_.n_roots() > 0) {
    check(IDARootInit(mem_.get(), beam_.n_roots(), root_tramp), "IDARootInit");
    set_root_directions();
  }
  w_in_ = w_r_ = w_d_ = 0.0;
  beam_.evaluate(t0, y0.data(), kin_);
  held_momentum0_ = beam_.held_momentum(kin_);
}

void IdaIntegrator::set_root_directions() {
  std::vector<int> d = beam_.bridge_root_directions();
  check(IDASetRootDirection(mem_.get(), d.data()), "IDASetRootDirection");
  // The constant root of a conducting bridge is never zero; no warning for it.
  check(IDASetNoInactiveRootWarn(mem_.get()), "IDASetNoInactiveRootWarn");
}

void IdaIntegrator::handle_event(double t) {
  const BeamLayout& L = beam_.layout();
  std::vector<int> found(beam_.n_roots(), 0);
  check(IDAGetRootInfo(mem_.get(), found.data()), "IDAGetRootInfo");
  std::vector<double> y(N_VGetArrayPointer(y_.get()), N_VGetArrayPointer(y_.get()) + L.size);
  std::vector<double> yp(N_VGetArrayPointer(yp_.get()),
                         N_VGetArrayPointer(yp_.get()) + L.size);
  double lost = 0.0; // an SSHI inversion's loss in its switching loop
  // A root that switches nothing (series SSHI's extremum inside its rails) still restarts
  // IDA there: the root function sits at zero and IDA refuses to step off a root it has
  // returned if it is still zero a hair later (a flat extremum).
  const int switched = beam_.switch_bridges(t, found.data(), y, yp, kin_, &lost);
  if (switched == 0 && std::none_of(found.begin(), found.end(), [](int f) { return f != 0; })) return;
  if (switched > 0) ++events_;
  // IDAReInit restarts the BDF history (order 1) at the consistent state and zeroes the
  // counters: keep them, and the quadratures' values, across it.
  const SolverStats now = stats();
  // Restart with the step IDA was taking, not its cautious initial guess: the solution is
  // as smooth on both sides of a switching as before it (only the circuit's slope jumps).
  realtype h_last = 0;
  IDAGetLastStep(mem_.get(), &h_last);
  check(IDAGetQuad(mem_.get(), &t, q_.get()), "IDAGetQuad");
  // The loss is dissipated in the circuit: w_r holds it with the loads' and the diodes'.
  NV_Ith_S(q_.get(), 1) += lost;
  std::copy(y.begin(), y.end(), N_VGetArrayPointer(y_.get()));
  std::copy(yp.begin(), yp.end(), N_VGetArrayPointer(yp_.get()));
  check(IDAReInit(mem_.get(), t, y_.get(), yp_.get()), "IDAReInit");
  check(IDAQuadReInit(mem_.get(), q_.get()), "IDAQuadReInit");
  if (h_last > 0) check(IDASetInitStep(mem_.get(), h_last), "IDASetInitStep");
  stats0_ = now;
  stats0_.cpu_seconds = stats0_.wall_seconds = 0;
  set_root_directions();
  check(IDASetStopTime(mem_.get(), t_stop_), "IDASetStopTime");
}

int IdaIntegrator::solve_to(double target, realtype& tret) {
  int flag = 0;
  for (;;) {
    if (stop_at_targets_) check(IDASetStopTime(mem_.get(), target), "IDASetStopTime");
    flag = IDASolve(mem_.get(), target, &tret, y_.get(), yp_.get(), IDA_NORMAL);
    rethrow_callback_error();
    if (flag != IDA_ROOT_RETURN) break;
    handle_event(tret);
    if (tret >= target) break; // the event fell on the target itself
    if (p_.max_steps - stats().steps <= 0) {
      flag = IDA_TOO_MUCH_WORK;
      break;
    }
    check(IDASetMaxNumSteps(mem_.get(), p_.max_steps - stats().steps), "IDASetMaxNumSteps");
  }
  return flag;
}

void IdaIntegrator::advance_to(double t) {
  if (t <= t_) return;
  // solver.max_steps is a budget for the whole run; IDA's own limit is per call.
  long done = 0;
  IDAGetNumSteps(mem_.get(), &done);
  const long remaining = p_.max_steps - done - stats0_.steps;
  if (remaining <= 0)
    throw SolverError(fmt::format("the step budget solver.max_steps = {} is exhausted at "
                                  "t = {:.6g}",
                                  p_.max_steps, t_),
                      t_);
  check(IDASetMaxNumSteps(mem_.get(), remaining), "IDASetMaxNumSteps");
  // The state this call starts from, for a fresh start if IDA gives up on the way.
  const double t_start = t_, w_in_start = w_in_, w_r_start = w_r_, w_d_start = w_d_;
  const std::vector<double> y_start = y_out_, yp_start = state_derivative();
  // The bridges' modes belong to that state: switchings made on the failed way are undone.
  const std::vector<int> modes_start = beam_.bridge_modes();
  realtype tret = t_;
  const double target = std::min(t, t_stop_);
  int flag = solve_to(target, tret);
  if (flag == IDA_CONV_FAIL || flag == IDA_ERR_FAIL) {
    // A coupled run changes the loads at every fluid step, and IDA carries its BDF
    // history, its step and KLU's pivot order across them. Measured: the paper-grid flag
    // at t = 45.28 (tip curled to x = 0.67) failed its corrector down to h = 7e-12 with
    // the history it had; a fresh start at the step's consistent initial state (new
    // history at order 1, a new factorization) is the cheap recovery, tried once.
    const SolverStats before = stats();
    ++recoveries_;
    beam_.set_bridge_modes(modes_start); // before the restart: it sets the roots' directions
    restart(t_start, y_start, yp_start, w_in_start, w_r_start, w_d_start, before);
    check(IDASetMaxNumSteps(mem_.get(), std::max(1L, p_.max_steps - stats().steps)),
          "IDASetMaxNumSteps");
    tret = t_;
    flag = solve_to(target, tret);
  }
  if (flag < 0) {
    IDAGetCurrentTime(mem_.get(), &tret);
    t_ = tret;
    if (flag == IDA_TOO_MUCH_WORK)
      throw SolverError(fmt::format("the step budget solver.max_steps = {} is exhausted at "
                                    "t = {:.6g}",
                                    p_.max_steps, t_),
                        t_);
    check(flag, "IDASolve");
  }
  t_ = tret;
  const double* y = N_VGetArrayPointer(y_.get());
  y_out_.assign(y, y + beam_.layout().size);
  if (!all_finite(y, beam_.layout().size))
    throw SolverError(fmt::format("the solution is not finite at t = {:.6g}", t_), t_);
  check(IDAGetQuad(mem_.get(), &tret, q_.get()), "IDAGetQuad");
  beam_.evaluate(t_, y, kin_);
  w_in_ = w_in0_ + beam_.held_momentum(kin_) - held_momentum0_ + NV_Ith_S(q_.get(), 0);
  w_r_ = w_r0_ + NV_Ith_S(q_.get(), 1);
  w_d_ = w_d0_ + NV_Ith_S(q_.get(), 2);
}

std::vector<double> IdaIntegrator::state_derivative() const {
  const double* yp = N_VGetArrayPointer(yp_.get());
  return std::vector<double>(yp, yp + beam_.layout().size);
}

void IdaIntegrator::restart(double t, const std::vector<double>& y, const std::vector<double>& yp,
                            double w_in, double w_r, double w_damp, const SolverStats& before) {
  initialize(t, y, yp);
  w_in0_ = w_in_ = w_in, w_r0_ = w_r_ = w_r, w_d0_ = w_d_ = w_damp;
  stats0_ = before;
  stats0_.cpu_seconds = stats0_.wall_seconds = 0;
  events_ = before.events;
}

void IdaIntegrator::rethrow_callback_error() {
  if (callback_error_) {
    auto e = callback_error_;
    callback_error_ = nullptr;
    std::rethrow_exception(e);
  }
}

int IdaIntegrator::residual_cb(double t, N_Vector y, N_Vector yp, N_Vector r) {
  try {
    const double* yy = N_VGetArrayPointer(y);
    beam_.residual(t, yy, N_VGetArrayPointer(yp), N_VGetArrayPointer(r), kin_);
    // A non-finite residual is recoverable: IDA retries with a smaller step.
    return all_finite(N_VGetArrayPointer(r), beam_.layout().size) ? 0 : 1;
  } catch (...) {
    callback_error_ = std::current_exception();
    return -1;
  }
}

int IdaIntegrator::root_cb(double t, N_Vector y, N_Vector, double* g) {
  try {
    beam_.evaluate(t, N_VGetArrayPointer(y), kin_);
    beam_.bridge_roots(kin_, g);
    return 0;
  } catch (...) {
    callback_error_ = std::current_exception();
    return -1;
  }
}

int IdaIntegrator::jacobian_cb(double t, double cj, N_Vector y, SUNMatrix J) {
  try {
    beam_.jacobian(t, cj, N_VGetArrayPointer(y), pattern_, kin_);
    sun::copy_into(pattern_, J);
    return 0;
  } catch (...) {
    callback_error_ = std::current_exception();
    return -1;
  }
}

int IdaIntegrator::quadrature_cb(double t, N_Vector y, N_Vector, N_Vector q) {
  try {
    const double* yy = N_VGetArrayPointer(y);
    beam_.evaluate(t, yy, kin_);
    // The clamp's work from the momentum balance of the free nodes, not from the reaction
    // force: that holds the tension, which stays out of IDA's error test (Beam::input_power).
    NV_Ith_S(q, 0) = beam_.input_work_rate(kin_);
    NV_Ith_S(q, 1) = beam_.resistor_power(kin_);
    NV_Ith_S(q, 2) = beam_.damping_power(kin_);
    return 0;
  } catch (...) {
    callback_error_ = std::current_exception();
    return -1;
  }
}

void IdaIntegrator::error_cb(int code, const char* function, const char* msg) {
  // Keep IDA's message for the exception instead of printing it to stderr.
  if (code < 0) last_error_ = fmt::format("{}: {}", function, msg);
}

SolverStats IdaIntegrator::stats() const {
  SolverStats s = stats0_;
  if (!mem_) return s;
  long v = 0;
  IDAGetNumSteps(mem_.get(), &v);
  s.steps += v;
  IDAGetNumResEvals(mem_.get(), &v);
  s.residual_evals += v;
  IDAGetNumJacEvals(mem_.get(), &v);
  s.jacobian_evals += v;
  IDAGetNumNonlinSolvIters(mem_.get(), &v);
  s.nonlinear_iters += v;
  IDAGetNumNonlinSolvConvFails(mem_.get(), &v);
  s.nonlinear_conv_fails += v;
  IDAGetNumErrTestFails(mem_.get(), &v);
  s.error_test_fails += v;
  s.events = events_;
  s.recoveries = recoveries_;
  return s;
}

} // namespace piezoflag
