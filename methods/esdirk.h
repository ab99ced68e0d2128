#pragma once
// `esdirk` and `erk-adaptive` (SPEC 2): lean single-rate baselines in the same code as
// `mri-adaptive` (methods/mri_adaptive.h), so that a multirate win in wall time can be
// told from SUNDIALS' per-step overhead (issue 32).
//
// Both are mri-adaptive's inner (fast) method run alone on the whole state: an
// MriAdaptive bound to the partition whose fast group is every state, with
// settings.single_rate (no slow level, no forcing: y' = f(t, y) over [t, tout]).  So the
// tables, the step controller, the error norm, the Newton iteration, the Jacobian reuse
// and the LU are mri-adaptive's own code, not a copy:
//   esdirk        the implicit inner method (inner = dirk): Kennedy & Carpenter's ESDIRK
//                 3(2) of ARK3(2)4L[2]SA (`table` esdirk32, the default) or the ESDIRK
//                 4(3) of ARK4(3)6L[2]SA (esdirk43), L-stable and stiffly accurate;
//                 modified Newton on the model's analytic Jacobian, dense LU of
//                 I - h gamma J (refreshed every 20 accepted steps and after a failed
//                 solve, refactored when h gamma moves by more than 20 %), at most 3
//                 iterations, ARKODE's convergence test (mri_adaptive.h, "inner = dirk").
//   erk-adaptive  the explicit inner pairs: Bogacki-Shampine 3(2) (`table` bs32, the
//                 default) or Dormand-Prince 5(4) (dp54), FSAL.
// Adaptive (no h): mri-adaptive's inner I controller on the weighted RMS norm of the
// embedded estimate over all states, e <= 1 accepted, with rtol / atol (default 1e-6 /
// 1e-10; rtol is also the inner level's fast_rtol).  esdirk: its DIRK control
// h' = h min(5, max(0.2, 0.9 e^(-1/(p+1)))), the first step 0.1 (tout - t0);
// erk-adaptive: ERKStep's defaults (safety 0.99, growth 25, first-step growth 1e4, cut
// at least to 0.1, 7 error test failures end the run) with ARKODE's first-step estimate
// (arkHin) once at the start.  The last step of each output interval is shortened (or
// stretched by up to 1 %) into tout, and the proposal carries over to the next.  Fixed (`h` given): steps h from each output time (on the h grid),
// Newton to rtol 1e-10, atol 1e-12 with at most 10 iterations, so that the result
// equals ARKStep with the same table to rounding (tests/single_rate_baselines_test.cc);
// erk-adaptive also takes rk3 and rk4 there.
// Linear solver: dense only (mri-adaptive's DIRK inner has no sparse or iterative one),
// so esdirk takes at most kMaxDirkFastStates states.
//
// Counters, as a single-rate method: steps_slow = steps_fast = accepted steps; rejected
// ones in steps_fast_rejected and error_test_failures; every RHS call is a full one
// (rhs_calls_full; components split by the run's partition as CountingRhs::Full does);
// esdirk also jacobian_evals, linear_setups (LU factorisations), linear_solves (Newton
// iterations) and convergence_failures.  RHS calls per step: erk-adaptive S - 1 per
// accepted step (FSAL; one more after each output time, and the first step estimate's
// calls at the start), S per rejected or fixed step;
// esdirk one for the explicit first stage (FSAL alike) and one per Newton iteration.

#include <memory>
#include <optional>
#include <string>

#include "methods/integrator.h"
#include "methods/integrator_registry.h"
#include "methods/mri_adaptive.h"

namespace quadmr {

// Validate IntegratorOptions (table, h, rtol, atol; esdirk also linear_solver) into the
// inner settings (single_rate set; fixed mode: controller off, H = h, m = 1); InputError
// naming the field and the valid choices.
MriAdaptiveSettings ParseEsdirk(const IntegratorOptions& options);
MriAdaptiveSettings ParseErkAdaptive(const IntegratorOptions& options);

// mri-adaptive's inner method on the whole state (see above); `name` is the
// integrator's (esdirk, erk-adaptive).
template <int N>
class SameCodeSingleRate final : public Integrator<N> {
 public:
  using typename Integrator<N>::State;
  SameCodeSingleRate(std::string name, const OdeSystem<N>& system, const Partition& partition,
                     const MriAdaptiveSettings& settings);
  std::optional<double> macro_step() const override {
    if (settings_.m > 0) return settings_.H;
    return std::nullopt;
  }
  std::string name() const override { return name_; }
  const MriAdaptiveSettings& settings() const { return settings_; }

 private:
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  void CopyStats();

  std::string name_;
  MriAdaptiveSettings settings_;
  MriAdaptive<N> inner_;  // bound to the whole-state fast partition
  double t0_ = 0.0;
  std::int64_t calls_per_full_slow_ = 0, calls_per_full_fast_ = 0;
};

// The registry's factories (integrator_registry.cc).
template <int N>
std::unique_ptr<Integrator<N>> MakeEsdirk(const IntegratorOptions& options,
                                          const OdeSystem<N>& system, const Partition& partition) {
  return std::make_unique<SameCodeSingleRate<N>>("esdirk", system, partition, ParseEsdirk(options));
}
template <int N>
std::unique_ptr<Integrator<N>> MakeErkAdaptive(const IntegratorOptions& options,
                                               const OdeSystem<N>& system,
                                               const Partition& partition) {
  return std::make_unique<SameCodeSingleRate<N>>("erk-adaptive", system, partition,
                                                 ParseErkAdaptive(options));
}

}  // namespace quadmr
