#include "methods/sundials/arkode_mri.h"

#include <algorithm>
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_mristep.h>
#include <cmath>
#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr::sunwrap {

namespace {
constexpr int kDefaultFactor = 4;
constexpr const char* kDefaultCoupling = "ARKODE_MIS_KW3";

MriCouplingKind KindOf(const MRIStepCouplingMem& c) {
  if (c.W != nullptr && c.G != nullptr) return MriCouplingKind::kImex;
  return c.G != nullptr ? MriCouplingKind::kImplicit : MriCouplingKind::kExplicit;
}

}  // namespace

const char* MriCouplingKindName(MriCouplingKind kind) {
  switch (kind) {
    case MriCouplingKind::kExplicit:
      return "explicit";
    case MriCouplingKind::kImplicit:
      return "implicit";
    case MriCouplingKind::kImex:
      return "IMEX";
  }
  return "?";
}

ArkodeMriSettings ParseArkodeMri(const IntegratorOptions& o) {
  ArkodeMriSettings s;
  s.coupling = CanonicalMriCouplingName(o.coupling.value_or(kDefaultCoupling));
  const CouplingPtr coupling = LoadMriCoupling("integrator.coupling", s.coupling);
  s.kind = KindOf(*coupling);
  s.order = coupling->q;
  if (!o.H)
    throw InputError("integrator.H: required (the slow step of arkode-mri; the fast step is H/m)");
  s.H = RequirePositive("integrator.H", o.H);
  s.m = RequireFactor("integrator.m", o.m, kDefaultFactor);
  s.inner_table = CanonicalErkTableName(o.inner_table.value_or(s.order <= 3 ? "rk3" : "rk4"));
  LoadErkTable("integrator.inner_table", s.inner_table);  // validates the name
  s.linear_solver = ParseLinearSolver("integrator.linear_solver", o.linear_solver);
  s.dense_budget_bytes = o.dense_budget_bytes;
  if (s.kind == MriCouplingKind::kExplicit) {
    if (o.rtol || o.atol)
      throw InputError(fmt::format(
          "integrator.{}: tolerances on a fixed-step method ({} is explicit with fixed step "
          "H; rtol/atol only set the Newton tolerances of implicit and IMEX couplings)",
          o.rtol ? "rtol" : "atol", s.coupling));
    return s;
  }
  // ark_kpr_mri.c's choice: the Newton tolerance follows the local error H^q.
  const bool fourth = s.order >= 4;
  s.rtol = RequirePositive("integrator.rtol", o.rtol,
                           std::max(std::pow(s.H, s.order), fourth ? 1e-14 : 1e-10));
  s.atol = RequirePositive("integrator.atol", o.atol, fourth ? 1e-14 : 1e-11);
  return s;
}

template <int N>
ArkodeMri<N>::ArkodeMri(const OdeSystem<N>& system, const Partition& partition,
                        const ArkodeMriSettings& settings)
    : SundialsIntegrator<N>(system, partition), settings_(settings) {
  this->has_inner_stepper_ = true;
  g_work_.setZero(this->dim());  // g_jac_: sized by the first Jacobian call
  constexpr auto kSlow = Base::Group::kSlow;
  switch (settings_.kind) {
    case MriCouplingKind::kExplicit:
      fse_ = &Base::template RhsCallback<kSlow>;
      break;
    case MriCouplingKind::kImplicit:
      fsi_ = &Base::template RhsCallback<kSlow>;
      break;
    case MriCouplingKind::kImex:
      explicit_part_ = FindImexExplicitPart<N>(system, partition);
      fse_ = &ImexExplicitCallback;
      fsi_ = &ImexImplicitCallback;
      break;
  }

  // Inner stepper: ARKStep, explicit, fixed step h = H/m, on fF.
  const ButcherTablePtr inner_table = LoadErkTable("integrator.inner_table", settings_.inner_table);
  inner_mem_.reset(CheckCreated(ARKStepCreate(&Base::template RhsCallback<Base::Group::kFast>,
                                              nullptr, 0.0, this->y_vector(), this->ctx()),
                                "ARKStepCreate"));
  void* inner = inner_mem_.get();
  CheckArkode(ARKStepSetErrHandlerFn(inner, &ErrorLog::Handler, &this->error_log_),
              "ARKStepSetErrHandlerFn");
  CheckArkode(ARKStepSetUserData(inner, this->user_data()), "ARKStepSetUserData");
  CheckArkode(ARKStepSetTables(inner, inner_table->q, inner_table->p, nullptr, inner_table.get()),
              "ARKStepSetTables");
  CheckArkode(ARKStepSetFixedStep(inner, settings_.H / settings_.m), "ARKStepSetFixedStep");
  CheckArkode(ARKStepSetMaxNumSteps(inner, -1), "ARKStepSetMaxNumSteps");
  MRIStepInnerStepper stepper = nullptr;
  CheckArkode(ARKStepCreateMRIStepInnerStepper(inner, &stepper),
              "ARKStepCreateMRIStepInnerStepper");
  inner_stepper_.reset(stepper);

  // Slow stepper: MRIStep with the coupling at fixed step H.
  const CouplingPtr coupling = LoadMriCoupling("integrator.coupling", settings_.coupling);
  mem_.reset(CheckCreated(
      MRIStepCreate(fse_, fsi_, 0.0, this->y_vector(), inner_stepper_.get(), this->ctx()),
      "MRIStepCreate"));
  void* mem = mem_.get();
  CheckArkode(MRIStepSetErrHandlerFn(mem, &ErrorLog::Handler, &this->error_log_),
              "MRIStepSetErrHandlerFn");
  CheckArkode(MRIStepSetUserData(mem, this->user_data()), "MRIStepSetUserData");
  CheckArkode(MRIStepSetCoupling(mem, coupling.get()), "MRIStepSetCoupling");
  CheckArkode(MRIStepSetFixedStep(mem, settings_.H), "MRIStepSetFixedStep");
  CheckArkode(MRIStepSetMaxNumSteps(mem, -1), "MRIStepSetMaxNumSteps");
  if (settings_.kind != MriCouplingKind::kExplicit) {
    this->SetLinearSystem(settings_.linear_solver, settings_.dense_budget_bytes);
    const NewtonLinearSystem& ls = *this->linear_system();
    CheckArkode(MRIStepSetLinearSolver(mem, ls.solver(), ls.matrix()), "MRIStepSetLinearSolver");
    if (ls.matrix_free())
      CheckArkode(MRIStepSetPreconditioner(mem, &Base::PrecSetupCallback, &Base::PrecSolveCallback),
                  "MRIStepSetPreconditioner");
    else
      CheckArkode(MRIStepSetJacFn(mem, &Base::JacobianCallback), "MRIStepSetJacFn");
    CheckArkode(MRIStepSStolerances(mem, settings_.rtol, settings_.atol), "MRIStepSStolerances");
  }
}

template <int N>
int ArkodeMri<N>::ImexExplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self_data) {
  auto* self = static_cast<ArkodeMri*>(static_cast<Base*>(self_data));
  if (self->explicit_part_ == nullptr) {
    N_VConst(0.0, ydot);
    return 0;
  }
  const State y_state = AsEigen<N>(y);
  self->explicit_part_->Evaluate(t, y_state, self->g_work_);
  if (!self->g_work_.allFinite())
    return self->RecordFailure(t, y_state,
                               fmt::format("non-finite explicit slow term at t = {}", t));
  AsEigen<N>(ydot) = self->g_work_;
  return 0;
}

template <int N>
int ArkodeMri<N>::ImexImplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self_data) {
  auto* self = static_cast<ArkodeMri*>(static_cast<Base*>(self_data));
  const int flag = self->Rhs(Base::Group::kSlow, t, y, ydot);
  if (flag != 0 || self->explicit_part_ == nullptr) return flag;
  self->explicit_part_->Evaluate(t, AsEigen<N>(y), self->g_work_);
  AsEigen<N>(ydot) -= self->g_work_;
  return 0;
}

template <int N>
void ArkodeMri<N>::ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const {
  this->rhs().Jacobian(t, y, jac);
  for (int i = 0; i < this->dim(); ++i)
    if (this->partition().is_fast(i)) jac.row(i).setZero();
  if (settings_.kind == MriCouplingKind::kImex && explicit_part_ != nullptr) {
    if (g_jac_.rows() != this->dim()) g_jac_.setZero(this->dim(), this->dim());
    explicit_part_->Jacobian(t, y, g_jac_);
    jac -= g_jac_;
  }
}

template <int N>
void ArkodeMri<N>::ImplicitJacobianValues(double t, const State& y, double* values) const {
  if (settings_.kind == MriCouplingKind::kImex && explicit_part_ != nullptr)
    throw SundialsError("arkode-mri: an IMEX split of a model with a sparse Jacobian is not supported");
  this->rhs().JacobianValues(t, y, values);
  const SparsityPattern& p = this->linear_system()->pattern();
  for (int k = 0; k < p.nnz(); ++k)
    if (this->partition().is_fast(p.row_index[static_cast<size_t>(k)])) values[k] = 0.0;
}

template <int N>
Eigen::Matrix<bool, N, N> ArkodeMri<N>::ImplicitJacobianPattern() const {
  Eigen::Matrix<bool, N, N> pattern = this->system().JacobianPattern();
  for (int i = 0; i < this->dim(); ++i)
    if (this->partition().is_fast(i)) pattern.row(i).setConstant(false);
  return pattern;
}

template <int N>
void ArkodeMri<N>::DoReset(double t0, const State& y0) {
  this->BeginRun(t0, y0);
  CheckArkode(ARKStepReInit(inner_mem_.get(), &Base::template RhsCallback<Base::Group::kFast>,
                            nullptr, t0, this->y_vector()),
              "ARKStepReInit");
  CheckArkode(MRIStepReInit(mem_.get(), fse_, fsi_, t0, this->y_vector()), "MRIStepReInit");
}

template <int N>
bool ArkodeMri<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  if (!this->OnStepGrid(tout)) return false;
  realtype t_reached = this->t();
  int flag = MRIStepSetStopTime(mem_.get(), tout);
  if (flag < 0) return this->Finish(flag, "MRIStepSetStopTime", t_reached, tout);
  flag = MRIStepEvolve(mem_.get(), tout, this->y_vector(), &t_reached, ARK_NORMAL);
  return this->Finish(flag, "MRIStepEvolve", t_reached, tout);
}

template <int N>
SundialsCounters ArkodeMri<N>::ReadCounters() const {
  SundialsCounters c;
  void* mem = mem_.get();
  void* inner = inner_mem_.get();
  long inner_implicit = 0;
  CheckArkode(MRIStepGetNumSteps(mem, &c.steps), "MRIStepGetNumSteps");
  CheckArkode(MRIStepGetNumRhsEvals(mem, &c.rhs_explicit, &c.rhs_implicit),
              "MRIStepGetNumRhsEvals");
  CheckArkode(ARKStepGetNumSteps(inner, &c.inner_steps), "ARKStepGetNumSteps");
  CheckArkode(ARKStepGetNumRhsEvals(inner, &c.rhs_inner, &inner_implicit), "ARKStepGetNumRhsEvals");
  if (settings_.kind != MriCouplingKind::kExplicit) {
    CheckArkode(MRIStepGetNumJacEvals(mem, &c.jacobian_evals), "MRIStepGetNumJacEvals");
    CheckArkode(MRIStepGetNumLinSolvSetups(mem, &c.linear_setups), "MRIStepGetNumLinSolvSetups");
    CheckArkode(MRIStepGetNonlinSolvStats(mem, &c.nonlinear_iterations, &c.nonlinear_conv_fails),
                "MRIStepGetNonlinSolvStats");
  }
  return c;
}

template class ArkodeMri<2>;
template class ArkodeMri<12>;
template class ArkodeMri<kDynamic>;

}  // namespace quadmr::sunwrap
