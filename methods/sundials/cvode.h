#pragma once
// `cvode`: SUNDIALS CVODE, variable-order variable-step linear multistep methods,
// single-rate on the full RHS; SPEC 3's high-accuracy `exact` reference
// (rtol = atol = 1e-12, partition `none`).
//
// Methods (`method`):
//   BDF    (default) backward differentiation formulas, orders 1-5, for stiff problems
//          (the closed-loop quadrotor is moderately stiff, kpr's slow scale is);
//   Adams  Adams-Moulton, orders 1-12, for non-stiff problems.
// Both solve their implicit corrector by Newton's method with the model's analytic
// Jacobian (CVODE's default nonlinear solver, for Adams too: it converges where a
// fixed-point iteration would force tiny steps on kpr's G = -100) and `linear_solver`
// = dense (SUNDenseMatrix + SUNLinSol_Dense, default; refused past
// limits.max_dense_jacobian), klu (SUNSparseMatrix in CSC form built from the model's
// sparsity pattern + SUNLinSol_KLU) or gmres (SPGMR, matrix-free, block-Jacobi
// preconditioner from the model's diagonal blocks): linear_solver.h.
// Reference: Hindmarsh et al., "SUNDIALS: Suite of nonlinear and differential/algebraic
// equation solvers", ACM TOMS 31 (2005) 363-396; Byrne & Hindmarsh, ACM TOMS 1 (1975)
// 71-96 (the VODE / CVODE lineage).
//
// Tolerances: scalar `rtol`, `atol`, both defaulting to 1e-12, so that `cvode` without
// options is the reference of SPEC 2 and 3.
// Output times: CVode(tout, CV_NORMAL) without a stop time, i.e. CVODE's dense output
// (the Nordsieck interpolant, of the order of the current method): the steps do not
// depend on the output grid, which is what a reference trajectory should be; CVODE
// may take its last step past the final output.  macro_step() = nullopt.
//
// Statistics: steps (slow = fast) from CVodeGetNumSteps; rhs_calls_full equals
// CVodeGetNumRhsEvals plus CVodeGetNumLinRhsEvals (zero with dense and klu: the
// Jacobian is analytic; with gmres one per Krylov iteration, the difference-quotient
// J v); Jacobian evaluations (CountingRhs: equal to CVodeGetNumJacEvals with dense and
// klu; with gmres the preconditioner set-ups that re-evaluate it), linear setups, Newton
// iterations (= linear solves), their convergence failures and error-test failures
// from CVODE, and gmres' Krylov iterations and preconditioner counts
// (SundialsCounters).  Reset uses CVodeReInit.

#include <memory>
#include <optional>

#include "methods/integrator_registry.h"
#include "methods/sundials/integrator_base.h"

namespace quadmr::sunwrap {

enum class CvodeMethod { kBdf, kAdams };

struct CvodeSettings {
  CvodeMethod method = CvodeMethod::kBdf;
  double rtol = 1e-12, atol = 1e-12;
  LinearSolverKind linear_solver = LinearSolverKind::kDense;
  double dense_budget_bytes = kDefaultDenseBudgetBytes;
};

// Validates IntegratorOptions (keys method, rtol, atol, linear_solver); throws
// InputError.
CvodeSettings ParseCvode(const IntegratorOptions& options);

template <int N>
class Cvode final : public SundialsIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  Cvode(const OdeSystem<N>& system, const Partition& partition, const CvodeSettings& settings);
  std::optional<double> macro_step() const override { return std::nullopt; }
  std::string name() const override { return "cvode"; }
  const CvodeSettings& settings() const { return settings_; }

 private:
  using Base = SundialsIntegrator<N>;
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  SundialsCounters ReadCounters() const override;
  std::string FlagName(int flag) const override { return CvodeFlagName(flag); }

  CvodeSettings settings_;
  CvodePtr mem_;
};

// The registry's factory (integrator_registry.cc).
template <int N>
std::unique_ptr<Integrator<N>> MakeCvode(const IntegratorOptions& options,
                                         const OdeSystem<N>& system, const Partition& partition) {
  return std::make_unique<Cvode<N>>(system, partition, ParseCvode(options));
}

}  // namespace quadmr::sunwrap
