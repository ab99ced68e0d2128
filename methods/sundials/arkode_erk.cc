#include "methods/sundials/arkode_erk.h"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr::sunwrap {

namespace {
constexpr const char* kDefaultAdaptiveTable = "ARKODE_DORMAND_PRINCE_7_4_5";
constexpr const char* kDefaultFixedTable = "rk4";
constexpr long kMaxAdaptiveStepsPerOutput = 1000000;
}  // namespace

ArkodeErkSettings ParseArkodeErk(const IntegratorOptions& o) {
  ArkodeErkSettings s;
  if (o.h) {
    s.h = RequirePositive("integrator.h", o.h);
    if (o.rtol || o.atol)
      throw InputError(fmt::format(
          "integrator.{}: tolerances on a fixed-step method (integrator.h = {} is set); give "
          "h for a fixed step or rtol/atol for adaptive steps, not both",
          o.rtol ? "rtol" : "atol", *s.h));
  }
  s.rtol = RequirePositive("integrator.rtol", o.rtol, s.rtol);
  s.atol = RequirePositive("integrator.atol", o.atol, s.atol);
  s.table =
      CanonicalErkTableName(o.table.value_or(s.h ? kDefaultFixedTable : kDefaultAdaptiveTable));
  const ButcherTablePtr table = LoadErkTable("integrator.table", s.table);
  if (!s.h && (table->d == nullptr || table->p <= 0))
    throw InputError(fmt::format(
        "integrator.table: {} has no embedded error estimate, so it cannot adapt its step; "
        "give integrator.h for a fixed step or choose a table with an embedding (e.g. {})",
        s.table, kDefaultAdaptiveTable));
  return s;
}

bool ErkStepMistakesForFsal(const ARKodeButcherTableMem& table) {
  // c_s = 1 but not first-same-as-last (see the header).
  const int s = table.stages;
  if (table.c[s - 1] != 1.0) return false;
  for (int j = 0; j < s; ++j)
    if (table.A[s - 1][j] != table.b[j]) return true;
  return false;
}

template <int N>
ArkodeErk<N>::ArkodeErk(const OdeSystem<N>& system, const Partition& partition,
                        const ArkodeErkSettings& settings)
    : SundialsIntegrator<N>(system, partition), settings_(settings) {
  const ButcherTablePtr table = LoadErkTable("integrator.table", settings_.table);
  arkstep_ = ErkStepMistakesForFsal(*table);
  ARKRhsFn f = &Base::template RhsCallback<Base::Group::kFull>;
  void* mem = nullptr;
  if (arkstep_) {
    mem = CheckCreated(ARKStepCreate(f, nullptr, 0.0, this->y_vector(), this->ctx()),
                       "ARKStepCreate");
    mem_ = StepperPtr(mem, &FreeArkStep);
    CheckArkode(ARKStepSetTables(mem, table->q, table->p, nullptr, table.get()),
                "ARKStepSetTables");
  } else {
    mem = CheckCreated(ERKStepCreate(f, 0.0, this->y_vector(), this->ctx()), "ERKStepCreate");
    mem_ = StepperPtr(mem, &FreeErkStep);
    CheckArkode(ERKStepSetTable(mem, table.get()), "ERKStepSetTable");
  }
  Check(arkstep_ ? ARKStepSetErrHandlerFn(mem, &ErrorLog::Handler, &this->error_log_)
                 : ERKStepSetErrHandlerFn(mem, &ErrorLog::Handler, &this->error_log_),
        "SetErrHandlerFn");
  Check(arkstep_ ? ARKStepSetUserData(mem, this->user_data())
                 : ERKStepSetUserData(mem, this->user_data()),
        "SetUserData");
  // Fixed step: the output grid bounds the work.  Adaptive: a bound on the steps of
  // one AdvanceTo, so that a run that cannot make progress fails instead of hanging.
  const long max_steps = settings_.h ? -1 : kMaxAdaptiveStepsPerOutput;
  Check(arkstep_ ? ARKStepSetMaxNumSteps(mem, max_steps) : ERKStepSetMaxNumSteps(mem, max_steps),
        "SetMaxNumSteps");
  if (settings_.h) {
    Check(
        arkstep_ ? ARKStepSetFixedStep(mem, *settings_.h) : ERKStepSetFixedStep(mem, *settings_.h),
        "SetFixedStep");
  } else {
    Check(arkstep_ ? ARKStepSStolerances(mem, settings_.rtol, settings_.atol)
                   : ERKStepSStolerances(mem, settings_.rtol, settings_.atol),
          "SStolerances");
  }
}

template <int N>
void ArkodeErk<N>::Check(int flag, const char* what) const {
  CheckArkode(flag, ((arkstep_ ? "ARKStep" : "ERKStep") + std::string(what)).c_str());
}

template <int N>
void ArkodeErk<N>::DoReset(double t0, const State& y0) {
  this->BeginRun(t0, y0);
  ARKRhsFn f = &Base::template RhsCallback<Base::Group::kFull>;
  Check(arkstep_ ? ARKStepReInit(mem_.get(), f, nullptr, t0, this->y_vector())
                 : ERKStepReInit(mem_.get(), f, t0, this->y_vector()),
        "ReInit");
}

template <int N>
bool ArkodeErk<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  if (!this->OnStepGrid(tout)) return false;
  void* mem = mem_.get();
  realtype t_reached = this->t();
  int flag = arkstep_ ? ARKStepSetStopTime(mem, tout) : ERKStepSetStopTime(mem, tout);
  if (flag < 0)
    return this->Finish(flag, arkstep_ ? "ARKStepSetStopTime" : "ERKStepSetStopTime", t_reached,
                        tout);
  flag = arkstep_ ? ARKStepEvolve(mem, tout, this->y_vector(), &t_reached, ARK_NORMAL)
                  : ERKStepEvolve(mem, tout, this->y_vector(), &t_reached, ARK_NORMAL);
  return this->Finish(flag, arkstep_ ? "ARKStepEvolve" : "ERKStepEvolve", t_reached, tout);
}

template <int N>
SundialsCounters ArkodeErk<N>::ReadCounters() const {
  SundialsCounters c;
  void* mem = mem_.get();
  long implicit_evals = 0;
  Check(arkstep_ ? ARKStepGetNumSteps(mem, &c.steps) : ERKStepGetNumSteps(mem, &c.steps),
        "GetNumSteps");
  Check(arkstep_ ? ARKStepGetNumRhsEvals(mem, &c.rhs_explicit, &implicit_evals)
                 : ERKStepGetNumRhsEvals(mem, &c.rhs_explicit),
        "GetNumRhsEvals");
  Check(arkstep_ ? ARKStepGetNumErrTestFails(mem, &c.error_test_fails)
                 : ERKStepGetNumErrTestFails(mem, &c.error_test_fails),
        "GetNumErrTestFails");
  return c;
}

template class ArkodeErk<2>;
template class ArkodeErk<12>;
template class ArkodeErk<16>;
template class ArkodeErk<kDynamic>;

}  // namespace quadmr::sunwrap
