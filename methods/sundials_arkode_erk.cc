#include "methods/sundials_arkode_erk.h"

#include <arkode/arkode_erkstep.h>
#include <fmt/format.h>

#include "models/errors.h"

namespace quadmr::sunwrap {

namespace {
constexpr const char* kDefaultAdaptiveTable = "ARKODE_DORMAND_PRINCE_7_4_5";
constexpr const char* kDefaultFixedTable = "rk4";
// Adaptive runs: a bound on the steps of one AdvanceTo, so that a run that cannot
// make progress fails instead of hanging.  Fixed steps: the grid bounds the work.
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

template <int N>
ArkodeErk<N>::ArkodeErk(const OdeSystem<N>& system, const Partition& partition,
                        const ArkodeErkSettings& settings)
    : SundialsIntegrator<N>(system, partition), settings_(settings) {
  using Base = SundialsIntegrator<N>;
  const ButcherTablePtr table = LoadErkTable("integrator.table", settings_.table);
  mem_.reset(CheckCreated(ERKStepCreate(&Base::template RhsCallback<Base::Group::kFull>, 0.0,
                                        this->y_vector(), this->ctx()),
                          "ERKStepCreate"));
  void* mem = mem_.get();
  CheckArkode(ERKStepSetErrHandlerFn(mem, &ErrorLog::Handler, &this->error_log_),
              "ERKStepSetErrHandlerFn");
  CheckArkode(ERKStepSetUserData(mem, this->user_data()), "ERKStepSetUserData");
  CheckArkode(ERKStepSetTable(mem, table.get()), "ERKStepSetTable");
  if (settings_.h) {
    CheckArkode(ERKStepSetFixedStep(mem, *settings_.h), "ERKStepSetFixedStep");
    CheckArkode(ERKStepSetMaxNumSteps(mem, -1), "ERKStepSetMaxNumSteps");
  } else {
    CheckArkode(ERKStepSStolerances(mem, settings_.rtol, settings_.atol), "ERKStepSStolerances");
    CheckArkode(ERKStepSetMaxNumSteps(mem, kMaxAdaptiveStepsPerOutput), "ERKStepSetMaxNumSteps");
  }
}

template <int N>
void ArkodeErk<N>::DoReset(double t0, const State& y0) {
  using Base = SundialsIntegrator<N>;
  this->BeginRun(y0);
  CheckArkode(ERKStepReInit(mem_.get(), &Base::template RhsCallback<Base::Group::kFull>, t0,
                            this->y_vector()),
              "ERKStepReInit");
}

template <int N>
bool ArkodeErk<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  realtype t_reached = this->t();
  int flag = ERKStepSetStopTime(mem_.get(), tout);
  if (flag < 0) return this->Finish(flag, "ERKStepSetStopTime", t_reached, tout);
  flag = ERKStepEvolve(mem_.get(), tout, this->y_vector(), &t_reached, ARK_NORMAL);
  return this->Finish(flag, "ERKStepEvolve", t_reached, tout);
}

template <int N>
SundialsCounters ArkodeErk<N>::ReadCounters() const {
  SundialsCounters c;
  void* mem = mem_.get();
  CheckArkode(ERKStepGetNumSteps(mem, &c.steps), "ERKStepGetNumSteps");
  CheckArkode(ERKStepGetNumRhsEvals(mem, &c.rhs_explicit), "ERKStepGetNumRhsEvals");
  CheckArkode(ERKStepGetNumErrTestFails(mem, &c.error_test_fails), "ERKStepGetNumErrTestFails");
  return c;
}

template <int N>
std::unique_ptr<Integrator<N>> MakeArkodeErk(const IntegratorOptions& options,
                                             const OdeSystem<N>& system,
                                             const Partition& partition) {
  return std::make_unique<ArkodeErk<N>>(system, partition, ParseArkodeErk(options));
}

template class ArkodeErk<2>;
template class ArkodeErk<12>;
template std::unique_ptr<Integrator<2>> MakeArkodeErk<2>(const IntegratorOptions&,
                                                         const OdeSystem<2>&, const Partition&);
template std::unique_ptr<Integrator<12>> MakeArkodeErk<12>(const IntegratorOptions&,
                                                           const OdeSystem<12>&, const Partition&);

}  // namespace quadmr::sunwrap
