#include "methods/sundials/cvode.h"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>

#include "core/errors.h"

namespace quadmr::sunwrap {

namespace {
// A bound on the steps of one AdvanceTo, so that a run that cannot make progress
// fails instead of hanging (CVODE's default, 500, is too small for one long output
// interval at 1e-12).
constexpr long kMaxStepsPerOutput = 1000000;
}  // namespace

CvodeSettings ParseCvode(const IntegratorOptions& o) {
  CvodeSettings s;
  if (o.method) {
    if (*o.method == "BDF" || *o.method == "bdf")
      s.method = CvodeMethod::kBdf;
    else if (*o.method == "Adams" || *o.method == "adams")
      s.method = CvodeMethod::kAdams;
    else
      ThrowUnknownChoice("integrator.method", *o.method, {"BDF", "Adams"});
  }
  s.rtol = RequirePositive("integrator.rtol", o.rtol, s.rtol);
  s.atol = RequirePositive("integrator.atol", o.atol, s.atol);
  s.linear_solver = ParseLinearSolver("integrator.linear_solver", o.linear_solver);
  s.dense_budget_bytes = o.dense_budget_bytes;
  return s;
}

template <int N>
Cvode<N>::Cvode(const OdeSystem<N>& system, const Partition& partition,
                const CvodeSettings& settings)
    : SundialsIntegrator<N>(system, partition), settings_(settings) {
  mem_.reset(CheckCreated(
      CVodeCreate(settings_.method == CvodeMethod::kBdf ? CV_BDF : CV_ADAMS, this->ctx()),
      "CVodeCreate"));
  void* mem = mem_.get();
  CheckCvode(CVodeSetErrHandlerFn(mem, &ErrorLog::Handler, &this->error_log_),
             "CVodeSetErrHandlerFn");
  CheckCvode(CVodeInit(mem, &Base::template RhsCallback<Base::Group::kFull>, 0.0, this->y_vector()),
             "CVodeInit");
  CheckCvode(CVodeSetUserData(mem, this->user_data()), "CVodeSetUserData");
  CheckCvode(CVodeSStolerances(mem, settings_.rtol, settings_.atol), "CVodeSStolerances");
  CheckCvode(CVodeSetMaxNumSteps(mem, kMaxStepsPerOutput), "CVodeSetMaxNumSteps");
  this->SetLinearSystem(settings_.linear_solver, settings_.dense_budget_bytes);
  const NewtonLinearSystem& ls = *this->linear_system();
  CheckCvode(CVodeSetLinearSolver(mem, ls.solver(), ls.matrix()), "CVodeSetLinearSolver");
  if (ls.matrix_free())
    CheckCvode(CVodeSetPreconditioner(mem, &Base::PrecSetupCallback, &Base::PrecSolveCallback),
               "CVodeSetPreconditioner");
  else
    CheckCvode(CVodeSetJacFn(mem, &Base::JacobianCallback), "CVodeSetJacFn");
}

template <int N>
void Cvode<N>::DoReset(double t0, const State& y0) {
  this->BeginRun(t0, y0);
  CheckCvode(CVodeReInit(mem_.get(), t0, this->y_vector()), "CVodeReInit");
}

template <int N>
bool Cvode<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  realtype t_reached = this->t();
  const int flag = CVode(mem_.get(), tout, this->y_vector(), &t_reached, CV_NORMAL);
  return this->Finish(flag, "CVode", t_reached, tout);
}

template <int N>
SundialsCounters Cvode<N>::ReadCounters() const {
  SundialsCounters c;
  void* mem = mem_.get();
  CheckCvode(CVodeGetNumSteps(mem, &c.steps), "CVodeGetNumSteps");
  CheckCvode(CVodeGetNumRhsEvals(mem, &c.rhs_explicit), "CVodeGetNumRhsEvals");
  CheckCvode(CVodeGetNumLinRhsEvals(mem, &c.rhs_linear_solver), "CVodeGetNumLinRhsEvals");
  CheckCvode(CVodeGetNumJacEvals(mem, &c.jacobian_evals), "CVodeGetNumJacEvals");
  CheckCvode(CVodeGetNumLinSolvSetups(mem, &c.linear_setups), "CVodeGetNumLinSolvSetups");
  CheckCvode(CVodeGetNonlinSolvStats(mem, &c.nonlinear_iterations, &c.nonlinear_conv_fails),
             "CVodeGetNonlinSolvStats");
  CheckCvode(CVodeGetNumErrTestFails(mem, &c.error_test_fails), "CVodeGetNumErrTestFails");
  CheckCvode(CVodeGetNumLinIters(mem, &c.linear_iterations), "CVodeGetNumLinIters");
  CheckCvode(CVodeGetNumLinConvFails(mem, &c.linear_conv_fails), "CVodeGetNumLinConvFails");
  CheckCvode(CVodeGetNumPrecEvals(mem, &c.prec_evals), "CVodeGetNumPrecEvals");
  CheckCvode(CVodeGetNumPrecSolves(mem, &c.prec_solves), "CVodeGetNumPrecSolves");
  CheckCvode(CVodeGetNumJtimesEvals(mem, &c.jtimes_evals), "CVodeGetNumJtimesEvals");
  return c;
}

template class Cvode<2>;
template class Cvode<12>;
template class Cvode<16>;
template class Cvode<kDynamic>;

}  // namespace quadmr::sunwrap
