#pragma once
// `arkode-erk`: SUNDIALS ARKODE's ERKStep, an explicit Runge-Kutta method given by its
// Butcher table, run single-rate on the full RHS (the partition only splits the
// component counts).
//
// Tables (`table`): every explicit table of SUNDIALS 6.4.1, spelled as SUNDIALS spells
// it with or without the ARKODE_ prefix (ARKODE_DORMAND_PRINCE_7_4_5 or
// DORMAND_PRINCE_7_4_5; the names give stages_embedding-order_order), plus
//   rk3  Kutta's third-order method (c = 0, 1/2, 1; a21 = 1/2, a31 = -1, a32 = 2;
//        b = 1/6, 2/3, 1/6) with the order-2 embedding d = (0, 1, 0);
//   rk4  the classic fourth-order method, no embedding,
// built with ARKodeButcherTable_Create as SUNDIALS' example ark_kpr_mri.c builds them.
// ARKODE_DORMAND_PRINCE_7_4_5 is Dormand & Prince, J. Comput. Appl. Math. 6 (1980),
// 19-26: order 5 with an order-4 embedding, 7 stages (first same as last).  The other
// tables and their references are listed in the ARKODE documentation, "Butcher tables".
//
// Two modes:
//   fixed step  `h` given: ERKStepSetFixedStep(h); macro_step() = h, so the output grid
//               must be a whole multiple of h.  Default table rk4.  Tolerances with a
//               fixed step are an error (they would be silently ignored).
//   adaptive    no `h`: ARKODE's error control with `rtol` (default 1e-6) and `atol`
//               (default 1e-10, scalar); macro_step() = nullopt.  Default table
//               ARKODE_DORMAND_PRINCE_7_4_5; a table without an embedding (rk4,
//               ARKODE_KNOTH_WOLKE_3_3) is an error.
// Output times: each AdvanceTo(tout) sets ERKStepSetStopTime(tout) and calls
// ERKStepEvolve(ARK_NORMAL), so the solution at every output is a step end, never an
// interpolated value (ARKODE shortens the last step into tout; with a fixed step whose
// grid contains tout only by round-off).
//
// Statistics: steps (slow = fast) from ERKStepGetNumSteps, error-test failures from
// ERKStepGetNumErrTestFails; every RHS call goes through CountingRhs::Full, so
// rhs_calls_full equals ERKStepGetNumRhsEvals (ARKStep*: the same for the tables that
// run with ARKStep, below).  Reset uses ERKStepReInit / ARKStepReInit: no SUNDIALS
// object is created per run.

#include <memory>
#include <optional>

#include "methods/integrator_registry.h"
#include "methods/sundials/support.h"

namespace quadmr::sunwrap {

struct ArkodeErkSettings {
  std::string table;        // as listed by ErkTableNames
  std::optional<double> h;  // fixed step; nullopt = adaptive
  double rtol = 1e-6, atol = 1e-10;
};

// Validates IntegratorOptions (keys table, h, rtol, atol) into settings; throws
// InputError.
ArkodeErkSettings ParseArkodeErk(const IntegratorOptions& options);

// SUNDIALS 6.4.1's ERKStep takes a table with c_s = 1 for first-same-as-last
// without checking that the last row of A equals b (llnl/sundials#311, fixed
// upstream after 6.4.1): it reuses the last stage as the next step's first, which
// breaks rk3, rk4, HEUN_EULER_2_1_2, SAYFY_ABURUB_6_3_4, VERNER_8_5_6,
// FEHLBERG_13_7_8 and the ARK*_ERK tables (rk4 drops to order 3).  For those tables
// arkode-erk runs the same explicit method with ARKStep (ARKStepCreate(f, NULL, ...)
// + ARKStepSetTables), which evaluates every stage; every other table (Dormand-Prince,
// a true FSAL pair, among them) runs with ERKStep.
bool ErkStepMistakesForFsal(const ARKodeButcherTableMem& table);

template <int N>
class ArkodeErk final : public SundialsIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  ArkodeErk(const OdeSystem<N>& system, const Partition& partition,
            const ArkodeErkSettings& settings);
  std::optional<double> macro_step() const override { return settings_.h; }
  std::string name() const override { return "arkode-erk"; }
  const ArkodeErkSettings& settings() const { return settings_; }
  // True when the table runs with ARKStep (see ErkStepMistakesForFsal).
  bool uses_arkstep() const { return arkstep_; }

 private:
  using Base = SundialsIntegrator<N>;
  using StepperPtr = std::unique_ptr<void, void (*)(void*)>;
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  SundialsCounters ReadCounters() const override;
  std::string FlagName(int flag) const override { return ArkodeFlagName(flag); }

  // CheckArkode naming "ERKStep<what>" or "ARKStep<what>".
  void Check(int flag, const char* what) const;

  ArkodeErkSettings settings_;
  bool arkstep_ = false;
  StepperPtr mem_{nullptr, &FreeErkStep};
};

// The registry's factory (integrator_registry.cc).
template <int N>
std::unique_ptr<Integrator<N>> MakeArkodeErk(const IntegratorOptions& options,
                                             const OdeSystem<N>& system,
                                             const Partition& partition) {
  return std::make_unique<ArkodeErk<N>>(system, partition, ParseArkodeErk(options));
}

}  // namespace quadmr::sunwrap
