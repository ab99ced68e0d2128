#pragma once
// `arkode-imex`: SUNDIALS ARKODE's ARKStep with an additive Runge-Kutta pair
// (Kennedy & Carpenter, "Additive Runge-Kutta schemes for convection-diffusion-reaction
// equations", Appl. Numer. Math. 44 (2003) 139-181): single rate, one step h for
// both parts of f = fE + fI,
//   z_i = y_n + h sum_{j<i} aE_ij fE(t_j, z_j) + h sum_{j<=i} aI_ij fI(t_j, z_j),
//   y_{n+1} = y_n + h sum_i b_i (fE(t_i, z_i) + fI(t_i, z_i))     (shared b and c),
// fE explicit (the ERK table), fI implicit (the ESDIRK table, one Newton solve per
// implicit stage), and an embedded solution of order p for error control.
//
// Tables (`table`): the pairs of SUNDIALS 6.4.1 (arkode_butcher_erk.h / _dirk.h), by
// the pair's name, with or without the ARKODE_ prefix:
//   ARK324L2SA   order 3, embedding 2, 4 stages (ARKODE_ARK324L2SA_ERK_4_2_3 +
//                ARKODE_ARK324L2SA_DIRK_4_2_3; the default)
//   ARK436L2SA   order 4, embedding 3, 6 stages
//   ARK437L2SA   order 4, embedding 3, 7 stages (Kennedy & Carpenter 2019)
//   ARK548L2SA   order 5, embedding 4, 8 stages
//   ARK548L2SAb  order 5, embedding 4, 8 stages (Kennedy & Carpenter 2019)
//
// The split (SPEC 2):
//   - a model with an IMEX split (OdeSystem::imex_explicit_part: kpr, as ark_kpr_mri.c
//     splits it): fE = g = its explicit term, fI = f - g (the stiff part); the partition
//     does not change it;
//   - otherwise the partition's additive split: fI = fF = f with the slow entries
//     zeroed (the fast group, e.g. the rotor lag of quadrotor-rotors on `rotors`), and
//     fE = fS = f with the fast entries zeroed.  With partition `none` the fast group is
//     empty and the method is the pair's explicit ERK method (no Newton).
// Newton on the Jacobian of fI: the fast rows of the model's analytic df/dy (slow rows
// zero, so I - gamma J_I is the identity there), or df/dy - dg/dy with an IMEX split,
// through `linear_solver` = dense (default), klu or gmres with block Jacobi
// (linear_solver.h), as cvode solves its Newton systems.
//
// Steps: fixed (`h` given: ARKStepSetFixedStep; `rtol` / `atol` are then the Newton
// tolerances, defaulting as arkode-mri's to DefaultNewtonTolerances(h, q), and at most
// 10 Newton iterations per stage, since a fixed step cannot retry a failed solve), or
// adaptive (no h: `rtol` / `atol`, default 1e-6 / 1e-10, SUNDIALS' default PID
// controller on the embedding; Newton with SUNDIALS' defaults).
// Output times: ARKStepSetStopTime(tout) + ARKStepEvolve(ARK_NORMAL), as arkode-erk.
//
// Statistics: steps from ARKStepGetNumSteps (slow = fast); rhs_calls_slow equals
// ARKStepGetNumRhsEvals' nfe and rhs_calls_fast its nfi plus ARKStepGetNumLinRhsEvals
// (gmres' difference-quotient J v) for the partition's split; with a model's IMEX split
// fI is the full f minus g (rhs_calls_full = nfi + nfeLS) and fE = g is not the model's
// RHS (uncounted, as for arkode-mri's IMEX couplings).  Jacobian evaluations, linear
// set-ups, Newton iterations and their failures, error-test failures and gmres'
// counters from ARKStep.  Reset uses ARKStepReInit.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "methods/integrator_registry.h"
#include "methods/sundials/support.h"

namespace quadmr::sunwrap {

// The pair names, as listed (ARKODE_ prefix).
std::vector<std::string> ImexTableNames();

struct ArkodeImexSettings {
  std::string table;      // as listed by ImexTableNames
  std::string erk_table;  // SUNDIALS' names of the two halves
  std::string dirk_table;
  int order = 0;
  std::optional<double> h;  // fixed step; nullopt = adaptive
  double rtol = 1e-6, atol = 1e-10;
  LinearSolverKind linear_solver = LinearSolverKind::kDense;
  double dense_budget_bytes = kDefaultDenseBudgetBytes;
};

// Validates IntegratorOptions (keys table, h, rtol, atol, linear_solver); throws
// InputError.
ArkodeImexSettings ParseArkodeImex(const IntegratorOptions& options);

template <int N>
class ArkodeImex final : public SundialsIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  ArkodeImex(const OdeSystem<N>& system, const Partition& partition,
             const ArkodeImexSettings& settings);
  std::optional<double> macro_step() const override { return settings_.h; }
  std::string name() const override { return "arkode-imex"; }
  const ArkodeImexSettings& settings() const { return settings_; }
  // Which split is in use: the model's IMEX split, or the partition's fast group
  // implicit (false with an empty fast group: explicit only).
  bool uses_model_split() const { return explicit_part_ != nullptr; }
  bool has_implicit_part() const { return implicit_; }

 private:
  using Base = SundialsIntegrator<N>;
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  SundialsCounters ReadCounters() const override;
  std::string FlagName(int flag) const override { return ArkodeFlagName(flag); }
  void ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const override;
  Eigen::Matrix<bool, N, N> ImplicitJacobianPattern() const override;
  void ImplicitJacobianValues(double t, const State& y, double* values) const override;
  // On a split with a sparse dfF/dy: Newton through its pattern (issue 36).
  bool ImplicitJacobianIsSparse() const override;
  SparsityPattern ImplicitJacobianSparsity() const override;

  // The model's IMEX split: fE = g, fI = f - g.
  static int SplitExplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self);
  static int SplitImplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self);

  ArkodeImexSettings settings_;
  const ImexExplicitPart<N>* explicit_part_ = nullptr;  // owned by the model
  bool implicit_ = false;
  ARKRhsFn fe_ = nullptr, fi_ = nullptr;
  mutable State g_work_, y_in_;
  mutable Matrix<N> g_jac_;
  ArkStepPtr mem_;
};

// The registry's factory (integrator_registry.cc).
template <int N>
std::unique_ptr<Integrator<N>> MakeArkodeImex(const IntegratorOptions& options,
                                              const OdeSystem<N>& system,
                                              const Partition& partition) {
  return std::make_unique<ArkodeImex<N>>(system, partition, ParseArkodeImex(options));
}

}  // namespace quadmr::sunwrap
