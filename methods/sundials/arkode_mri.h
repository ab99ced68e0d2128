#pragma once
// `arkode-mri`: SUNDIALS ARKODE's MRIStep, a multirate infinitesimal method: a slow
// method with fixed step H whose stages are joined by fast ODEs
//   v' = fF(t, v) + (a polynomial in t built from the slow stage RHS values),
// solved by an inner ARKStep explicit Runge-Kutta stepper at fixed step h = H/m.
//
// The component partition becomes an additive split (SPEC 2):
//   fS = f with the fast entries zeroed (CountingRhs::Slow: only slow components),
//   fF = f with the slow entries zeroed (CountingRhs::Fast: only fast components).
// A model's own additive split (partition "split:NAME", core/additive_split.h) goes
// to MRIStep as it is: its fS is MRIStep's fse (explicit coupling) or fsi (implicit:
// Newton on df/dy - dfF/dy), its fF the inner ARKStep's fe (explicit table) or fi
// (DIRK: Newton on dfF/dy); the Newton cases need the split's fast Jacobian, dense or
// sparse (issue 36: a sparse dfF/dy / dfS/dy goes through KLU or gmres on its pattern,
// and is what an implicit coupling on a split of a sparse model takes).  IMEX
// couplings take a three-way split (AdditiveSplit::has_slow_parts: fS = fSE + fSI):
// fse = fSE, fsi = fSI, Newton on the split's dfSI/dy, as ark_brusselator1D_imexmri.c
// (solve types 4-7) runs them; on a two-way split they are refused (its fS has no
// fSE + fSI parts).  This reproduces SUNDIALS' ark_brusselator_mri,
// ark_twowaycouple_mri (tests/additive_split_test.cc) and ark_brusselator1D_imexmri
// types 4-7 (tests/three_way_split_test.cc).
//
// Couplings (`coupling`, default MIS_KW3), spelled as SUNDIALS 6.4.1 spells them with
// or without the ARKODE_ prefix:
//   explicit (the slow method evaluates fS explicitly)
//     MIS_KW3           order 3: the multirate infinitesimal step method on Knoth &
//                       Wolke's 3-stage RK3 (Knoth & Wolke, Appl. Numer. Math. 28
//                       (1998) 327-341; Schlegel, Knoth, Arnold & Wolke, J. Comput.
//                       Appl. Math. 226 (2009) 345-357)
//     MRI_GARK_ERK33a   order 3   Sandu, "A class of multirate infinitesimal GARK
//     MRI_GARK_ERK45a   order 4   methods", SIAM J. Numer. Anal. 57 (2019) 2300-2327
//   implicit, solve-decoupled (fS implicit: one Newton solve per implicit slow stage)
//     MRI_GARK_IRK21a    order 2   Sandu (2019), as above
//     MRI_GARK_ESDIRK34a order 3
//     MRI_GARK_ESDIRK46a order 4
//   IMEX (fS = fSI + fSE, fSI implicit, fSE explicit)
//     IMEX_MRI_GARK3a   order 3   Chinomona & Reynolds, "Implicit-explicit multirate
//     IMEX_MRI_GARK3b   order 3   infinitesimal GARK methods", SIAM J. Sci. Comput. 43
//     IMEX_MRI_GARK4    order 4   (2021) A3082-A3113
// The explicit / implicit / IMEX kind is read from the coupling itself (which of its
// W and G matrices SUNDIALS provides).
//
// Which slow terms are implicit in an IMEX coupling: as ark_kpr_mri.c splits kpr,
// fSI = G a + e b (the stiff part), fSE = r'(t)/(2u).  The other models supply no split
// (the closed-loop quadrotor has no term that is both cheap to isolate and the sole
// source of stiffness: its moderate stiffness, eigenvalues down to about -14, SPEC 1.2,
// comes through the controller, which couples every slow state), so IMEX couplings are
// refused there (below).
// Implicit and IMEX couplings solve I - gamma J with the model's analytic Jacobian
// restricted to the implicit part (the slow rows of df/dy, minus dfSE/dy for kpr) and
// `linear_solver` = dense (default), klu or gmres with block Jacobi (linear_solver.h).
// Their Newton tolerances `rtol` / `atol` default as ark_kpr_mri.c chooses them for an
// order-q coupling: rtol = max(H^q, 1e-10), atol = 1e-11 for q <= 3;
// rtol = max(H^4, 1e-14), atol = 1e-14 for q = 4 (DefaultNewtonTolerances).  An
// explicit coupling with an explicit inner table takes no tolerances (an error, as for
// any fixed-step method) and ignores linear_solver.
//
// IMEX couplings need the model's IMEX split (OdeSystem::imex_explicit_part, kpr's)
// with slow components only; without one they are refused (InputError naming the
// coupling, why, and the explicit and implicit couplings that remain valid), since an
// IMEX coupling with fSE = 0 is only a costlier implicit one.
//
// Steps: H (`H`, required) and m (`m`, default 4; h = H/m).  The inner table
// (`inner_table`) defaults to rk3 (Kutta, as ark_kpr_mri.c pairs with MIS_KW3,
// ESDIRK34a, IMEX3b) for couplings of order <= 3 and rk4 (classic, as it pairs with
// ERK45a and IMEX4) for order 4.  It is any arkode-erk table (explicit inner ARKStep
// on fF) or any SUNDIALS 6.4.1 DIRK table (arkode_mri_implicit.h: ARKODE_SDIRK_2_1_2,
// ARKODE_BILLINGTON_3_3_2, ARKODE_ESDIRK324L2SA_4_2_3 ...), which makes the inner
// ARKStep implicit on fF for a stiff fast group: each implicit stage solves
//   z = v_n + h sum_j a_ij (fF(t_j, z_j) + r_j(t_j)),   r: the MRI forcing,
// by Newton with the matrix I - h a_ii J_F, J_F = dfF/dy = the fast rows of the
// model's analytic df/dy (slow rows zero), through `linear_solver` (dense or klu, as
// for the slow couplings).  The inner Newton tolerances are `rtol` / `atol` when given
// (with an implicit coupling too they set both levels), else ark_kpr_mri.c's choice
// for its DIRK fast stepper (solve type 2) with the inner table's order p in place of
// q (DefaultNewtonTolerances(H, p)).  At most 10 Newton
// iterations per slow stage and 30 per inner stage instead of SUNDIALS' 3, and for the
// inner stages a divergence test that allows a correction to grow 100-fold (SUNDIALS:
// 2.3): a fixed step cannot retry a failed solve with a smaller step.  With 3 the
// closed-loop quadrotor's first stages (the step command's transient) fail at the
// example's tolerances (atol = 1e-11); with 10 and 2.3 the stiff rotor lag with the
// rates (`rotors+rates`, h / tau_m up to 33) failed with ARK_INNERSTEP_FAIL at
// H = 0.05 and 0.02: the iteration matrix is taken at the stage start, the rotor
// speeds move by up to half their value within the stage, the rotor-to-rate entries
// of J_F (2 l kT w / Ixx) with them, and the modified Newton iteration contracts only
// after corrections that first grow.  SUNDIALS' convergence test still decides when a
// stage has converged; where 3 suffice (ark_kpr_mri.c) nothing changes.  The other Newton settings are
// SUNDIALS' defaults, as in the example (trivial predictor, convergence coefficient
// 0.1, divergence when a correction grows by 2.3, Jacobian refreshed every 20 steps
// or when h a_ii changes by 20 %).  A Newton failure at a fixed step is a failed run.
// The inner stepper integrates every stage interval (c_i - c_{i-1}) H with fixed
// steps h, shortening the last one into the stage end, so it takes
// ceil((c_i - c_{i-1}) m) steps per stage.
//
// Output times: MRIStepSetStopTime(tout) + MRIStepEvolve(ARK_NORMAL), so outputs are
// step ends (ark_kpr_mri.c itself interpolates; with its output grid on the step grid
// the two agree to round-off except that it takes one step past t_final).
// macro_step() = H.
//
// Statistics: steps_slow from MRIStepGetNumSteps, steps_fast from the inner
// ARKStepGetNumSteps; rhs_calls_slow equals MRIStepGetNumRhsEvals' nfse (explicit) or
// nfsi (implicit, IMEX: the nfse calls of an IMEX coupling evaluate only fSE, which is
// not the model's RHS), rhs_calls_fast equals the inner ARKStepGetNumRhsEvals' nfe
// (explicit inner table) or nfi (DIRK inner table); Jacobian evaluations, linear
// setups, Newton iterations (= linear solves) and their convergence failures from
// MRIStep and, with a DIRK inner table, the inner ARKStep (RunStats sums the two
// levels).  Reset re-initialises the inner ARKStep (ARKStepReInit) and MRIStep
// (MRIStepReInit); nothing is created per run.

#include <memory>
#include <optional>
#include <vector>

#include "methods/integrator_registry.h"
#include "methods/sundials/support.h"

namespace quadmr::sunwrap {

enum class MriCouplingKind { kExplicit, kImplicit, kImex };
const char* MriCouplingKindName(MriCouplingKind kind);

struct ArkodeMriSettings {
  std::string coupling;  // as listed by MriCouplingNames
  MriCouplingKind kind = MriCouplingKind::kExplicit;
  int order = 0;  // the coupling's order q
  double H = 0.0;
  int m = 4;
  std::string inner_table;        // as listed by InnerTableNames
  bool inner_implicit = false;    // a DIRK inner table
  int inner_order = 0;            // the inner table's order p
  double rtol = 0.0, atol = 0.0;  // slow Newton tolerances (implicit and IMEX only)
  double inner_rtol = 0.0, inner_atol = 0.0;  // inner Newton tolerances (DIRK only)
  LinearSolverKind linear_solver = LinearSolverKind::kDense;
  double dense_budget_bytes = kDefaultDenseBudgetBytes;
};

// Validates IntegratorOptions (keys coupling, H, m, inner_table, rtol, atol,
// linear_solver); throws InputError.
ArkodeMriSettings ParseArkodeMri(const IntegratorOptions& options);

// The model's IMEX split (OdeSystem::imex_explicit_part) when every component of its
// explicit term is slow in this partition; otherwise nullptr (fSE = 0).
template <int N>
const ImexExplicitPart<N>* FindImexExplicitPart(const OdeSystem<N>& system,
                                                const Partition& partition) {
  const ImexExplicitPart<N>* part = system.imex_explicit_part();
  if (part == nullptr || (part->components() & partition.fast) != 0) return nullptr;
  return part;
}

// The one-line InputError message refusing an IMEX coupling on a model without a
// usable IMEX split: why, and the couplings valid there.  `reason` e.g. "this model
// supplies no IMEX split".
std::string ImexRefusal(const ArkodeMriSettings& settings, const std::string& reason);

template <int N>
class ArkodeMri final : public SundialsIntegrator<N> {
 public:
  using typename Integrator<N>::State;
  ArkodeMri(const OdeSystem<N>& system, const Partition& partition,
            const ArkodeMriSettings& settings);
  std::optional<double> macro_step() const override { return settings_.H; }
  std::string name() const override { return "arkode-mri"; }
  const ArkodeMriSettings& settings() const { return settings_; }
  bool has_imex_explicit_part() const { return explicit_part_ != nullptr; }
  // The inner ARKStep's Newton linear system (a DIRK inner table), else nullptr.
  const NewtonLinearSystem* inner_linear_system() const { return inner_linear_system_.get(); }

 private:
  using Base = SundialsIntegrator<N>;
  void DoReset(double t0, const State& y0) override;
  bool DoAdvanceTo(double tout) override;
  SundialsCounters ReadCounters() const override;
  std::string FlagName(int flag) const override { return ArkodeFlagName(flag); }
  // Implicit part: slow rows of df/dy, minus dfSE/dy for an IMEX split.
  void ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const override;
  Eigen::Matrix<bool, N, N> ImplicitJacobianPattern() const override;
  // A sparse model: its values with the fast rows zeroed (the pattern keeps them).  A
  // split with a sparse dfS/dy: those values; with a sparse dfF/dy only: df/dy - dfF/dy
  // on the union of the model's pattern and dfF/dy's (slow_union_).
  void ImplicitJacobianValues(double t, const State& y, double* values) const override;
  bool ImplicitJacobianIsSparse() const override;
  SparsityPattern ImplicitJacobianSparsity() const override;
  // On a split: dfS/dy comes as values (the split's sparse dfS/dy or dfF/dy).
  // (Not for an IMEX coupling: its slow Newton is on the three-way split's dense
  // dfSI/dy, ImplicitJacobian.)
  bool SlowSplitJacobianSparse() const {
    if (split_ != nullptr && settings_.kind == MriCouplingKind::kImex)  // dfSI/dy
      return split_->has_sparse_slow_implicit_jacobian();
    return split_ != nullptr &&
           (split_->has_sparse_slow_jacobian() || split_->has_sparse_fast_jacobian());
  }

  // The inner ARKStep's fe and fi: fF on the explicit or the implicit side.
  ARKRhsFn InnerFe() const {
    return settings_.inner_implicit ? nullptr : &Base::template RhsCallback<Base::Group::kFast>;
  }
  ARKRhsFn InnerFi() const {
    return settings_.inner_implicit ? &Base::template RhsCallback<Base::Group::kFast> : nullptr;
  }
  void RequireSplitSupports(const OdeSystem<N>& system, const Partition& partition);
  void CreateInnerStepper();
  void CreateSlowStepper();
  // Implicit inner table: Newton on J_F = the fast rows of df/dy.
  void SetUpInnerNewton(void* inner);
  static int InnerJacobianCallback(realtype t, N_Vector y, N_Vector fy, SUNMatrix jac,
                                   void* self, N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);

  // IMEX: fSE = g, fSI = fS - g.
  static int ImexExplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self);
  static int ImexImplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self);
  // A three-way additive split under an IMEX coupling: fse = fSE, fsi = fSI.
  template <bool kExplicitPart>
  static int SplitSlowPartCallback(realtype t, N_Vector y, N_Vector ydot, void* self);

  ArkodeMriSettings settings_;
  ErrorLog inner_error_log_;  // the inner ARKStep's last error, joined to MRIStep's
  const ImexExplicitPart<N>* explicit_part_ = nullptr;  // owned by the model
  const AdditiveSplit<N>* split_ = nullptr;             // partition "split:NAME"
  ARKRhsFn fse_ = nullptr, fsi_ = nullptr;
  mutable State g_work_;
  State split_y_;  // the state a three-way split's slow part is evaluated at
  mutable Matrix<N> g_jac_;
  // dfS/dy = df/dy - dfF/dy on a split with a sparse dfF/dy and no dfS/dy of its own:
  // the union pattern, each pattern's slots in it, and the two value arrays.
  struct SlowFromUnion {
    SparsityPattern pattern;
    std::vector<int> model_slot, fast_slot;
    mutable std::vector<double> model_values, fast_values;
  };
  std::optional<SlowFromUnion> slow_union_;
  // Where the inner Newton's J_F comes from: dense (a small model, a dense dfF/dy), the
  // split's sparse dfF/dy, or a sparse model's values gathered into its fast rows
  // (inner_from_model_: the model's slot of each slot of J_F's pattern).
  enum class InnerJacobianSource { kDense, kSplitValues, kModelFastRows };
  InnerJacobianSource inner_source_ = InnerJacobianSource::kDense;
  std::vector<int> inner_from_model_;
  std::vector<double> inner_model_values_;
  // DIRK inner table: its linear system and the work space of J_F (sized once).
  std::unique_ptr<NewtonLinearSystem> inner_linear_system_;
  State inner_y_;
  Matrix<N> fast_jac_;
  // Declared in creation order, destroyed in reverse: MRIStep before the inner
  // stepper wrapper before the inner ARKStep.
  ArkStepPtr inner_mem_;
  InnerStepperPtr inner_stepper_;
  MriStepPtr mem_;
};

// The registry's factory (integrator_registry.cc).
template <int N>
std::unique_ptr<Integrator<N>> MakeArkodeMri(const IntegratorOptions& options,
                                             const OdeSystem<N>& system,
                                             const Partition& partition) {
  return std::make_unique<ArkodeMri<N>>(system, partition, ParseArkodeMri(options));
}

}  // namespace quadmr::sunwrap
