#include "methods/sundials/arkode_imex.h"

#include <algorithm>
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>
#include <arkode/arkode_butcher_erk.h>
#include <fmt/format.h>

#include "core/errors.h"
#include "methods/sundials/arkode_mri_implicit.h"

namespace quadmr::sunwrap {

namespace {
constexpr const char* kDefaultTable = "ARKODE_ARK324L2SA";
constexpr long kMaxAdaptiveStepsPerOutput = 1000000;
// Newton iterations per implicit stage at a fixed step (SUNDIALS' default, 3, is sized
// for adaptive stepping, which retries a failed solve with a smaller step).
constexpr int kMaxFixedStepNewtonIterations = 10;

// Pair name -> the ERK and DIRK halves' names, stages, order.
struct Pair {
  const char* name;
  const char* erk;
  const char* dirk;
};
constexpr Pair kPairs[] = {
    {"ARKODE_ARK324L2SA", "ARKODE_ARK324L2SA_ERK_4_2_3", "ARKODE_ARK324L2SA_DIRK_4_2_3"},
    {"ARKODE_ARK436L2SA", "ARKODE_ARK436L2SA_ERK_6_3_4", "ARKODE_ARK436L2SA_DIRK_6_3_4"},
    {"ARKODE_ARK437L2SA", "ARKODE_ARK437L2SA_ERK_7_3_4", "ARKODE_ARK437L2SA_DIRK_7_3_4"},
    {"ARKODE_ARK548L2SA", "ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_ARK548L2SA_DIRK_8_4_5"},
    {"ARKODE_ARK548L2SAb", "ARKODE_ARK548L2SAb_ERK_8_4_5", "ARKODE_ARK548L2SAb_DIRK_8_4_5"},
};

const Pair& FindPair(const std::string& name) {
  for (const Pair& p : kPairs)
    if (name == p.name || "ARKODE_" + name == p.name) return p;
  throw InputError(UnknownChoiceMessage("integrator.table", name, ImexTableNames()) +
                   "; the ARKODE_ prefix is optional");
}
}  // namespace

std::vector<std::string> ImexTableNames() {
  std::vector<std::string> v;
  for (const Pair& p : kPairs) v.emplace_back(p.name);
  return v;
}

ArkodeImexSettings ParseArkodeImex(const IntegratorOptions& o) {
  ArkodeImexSettings s;
  const Pair& pair = FindPair(o.table.value_or(kDefaultTable));
  s.table = pair.name;
  s.erk_table = pair.erk;
  s.dirk_table = pair.dirk;
  const ButcherTablePtr erk(CheckCreated(ARKodeButcherTable_LoadERKByName(pair.erk),
                                         "ARKodeButcherTable_LoadERKByName"));
  s.order = erk->q;
  if (o.h) {
    s.h = RequirePositive("integrator.h", o.h);
    // At a fixed step rtol / atol are the Newton tolerances (arkode-mri's default).
    const NewtonTolerances d = DefaultNewtonTolerances(*s.h, s.order);
    s.rtol = RequirePositive("integrator.rtol", o.rtol, d.rtol);
    s.atol = RequirePositive("integrator.atol", o.atol, d.atol);
  } else {
    s.rtol = RequirePositive("integrator.rtol", o.rtol, s.rtol);
    s.atol = RequirePositive("integrator.atol", o.atol, s.atol);
  }
  s.linear_solver = ParseLinearSolver("integrator.linear_solver", o.linear_solver);
  s.dense_budget_bytes = o.dense_budget_bytes;
  return s;
}

template <int N>
ArkodeImex<N>::ArkodeImex(const OdeSystem<N>& system, const Partition& partition,
                          const ArkodeImexSettings& settings)
    : SundialsIntegrator<N>(system, partition), settings_(settings) {
  g_work_.setZero(this->dim());
  y_in_.setZero(this->dim());
  explicit_part_ = partition.is_additive_split() ? nullptr : system.imex_explicit_part();
  if (partition.is_additive_split()) {
    // An additive split (core/additive_split.h): fE = fS, fI = fF over the whole state,
    // Newton on the split's dfF/dy: its sparse values through any linear_solver, or its
    // dense matrix through dense only.
    const AdditiveSplit<N>* split = this->rhs().additive_split();
    if (!split->has_fast_jacobian() && !split->has_sparse_fast_jacobian())
      throw InputError("partition: arkode-imex on '" + partition.name +
                       "' needs the split's fast Jacobian dfF/dy, which the model does not supply");
    if (!split->has_sparse_fast_jacobian() && settings_.linear_solver != LinearSolverKind::kDense)
      throw InputError("integrator.linear_solver: arkode-imex on an additive split with a dense "
                       "dfF/dy takes only dense (give the split a sparse dfF/dy for klu or gmres)");
    fe_ = &Base::template RhsCallback<Base::Group::kSlow>;
    fi_ = &Base::template RhsCallback<Base::Group::kFast>;
    implicit_ = true;
  } else if (explicit_part_ != nullptr) {
    if (system.has_sparse_jacobian())
      throw InputError("integrator.name: arkode-imex on a model's IMEX split needs a dense "
                       "Jacobian (this model's is sparse)");
    fe_ = &SplitExplicitCallback;
    fi_ = &SplitImplicitCallback;
    implicit_ = true;
  } else {
    fe_ = &Base::template RhsCallback<Base::Group::kSlow>;
    implicit_ = partition.fast_count() > 0;
    if (implicit_) fi_ = &Base::template RhsCallback<Base::Group::kFast>;
  }
  mem_.reset(CheckCreated(ARKStepCreate(fe_, fi_, 0.0, this->y_vector(), this->ctx()),
                          "ARKStepCreate"));
  void* mem = mem_.get();
  CheckArkode(ARKStepSetErrHandlerFn(mem, &ErrorLog::Handler, &this->error_log_),
              "ARKStepSetErrHandlerFn");
  CheckArkode(ARKStepSetUserData(mem, this->user_data()), "ARKStepSetUserData");
  if (implicit_) {
    CheckArkode(ARKStepSetTableName(mem, settings_.dirk_table.c_str(), settings_.erk_table.c_str()),
                "ARKStepSetTableName");
  } else {
    const ButcherTablePtr erk(CheckCreated(
        ARKodeButcherTable_LoadERKByName(settings_.erk_table.c_str()), "LoadERKByName"));
    CheckArkode(ARKStepSetTables(mem, erk->q, erk->p, nullptr, erk.get()), "ARKStepSetTables");
  }
  CheckArkode(ARKStepSStolerances(mem, settings_.rtol, settings_.atol), "ARKStepSStolerances");
  if (settings_.h) {
    CheckArkode(ARKStepSetFixedStep(mem, *settings_.h), "ARKStepSetFixedStep");
    CheckArkode(ARKStepSetMaxNumSteps(mem, -1), "ARKStepSetMaxNumSteps");
  } else {
    CheckArkode(ARKStepSetMaxNumSteps(mem, kMaxAdaptiveStepsPerOutput), "ARKStepSetMaxNumSteps");
  }
  if (!implicit_) return;
  this->SetLinearSystem(settings_.linear_solver, settings_.dense_budget_bytes);
  const NewtonLinearSystem& ls = *this->linear_system();
  CheckArkode(ARKStepSetLinearSolver(mem, ls.solver(), ls.matrix()), "ARKStepSetLinearSolver");
  if (ls.matrix_free())
    CheckArkode(ARKStepSetPreconditioner(mem, &Base::PrecSetupCallback, &Base::PrecSolveCallback),
                "ARKStepSetPreconditioner");
  else
    CheckArkode(ARKStepSetJacFn(mem, &Base::JacobianCallback), "ARKStepSetJacFn");
  if (settings_.h)
    CheckArkode(ARKStepSetMaxNonlinIters(mem, kMaxFixedStepNewtonIterations),
                "ARKStepSetMaxNonlinIters");
}

// fE = g, the model's explicit term (not its RHS: uncounted, as arkode-mri's IMEX).
template <int N>
int ArkodeImex<N>::SplitExplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self_data) {
  auto* self = static_cast<ArkodeImex*>(static_cast<Base*>(self_data));
  try {
    self->y_in_ = AsEigen<N>(y);
    self->explicit_part_->Evaluate(t, self->y_in_, self->g_work_);
    if (!self->g_work_.allFinite())
      return self->RecordFailure(t, self->y_in_,
                                 fmt::format("non-finite explicit term at t = {}", t));
    AsEigen<N>(ydot) = self->g_work_;
    return 0;
  } catch (const std::exception& e) {  // never unwind through SUNDIALS' C frames
    return self->RecordFailure(t, self->y_in_,
                               fmt::format("explicit term threw at t = {}: {}", t, e.what()));
  }
}

// fI = f - g (f counted as a full evaluation).
template <int N>
int ArkodeImex<N>::SplitImplicitCallback(realtype t, N_Vector y, N_Vector ydot, void* self_data) {
  auto* self = static_cast<ArkodeImex*>(static_cast<Base*>(self_data));
  const int flag = self->Rhs(Base::Group::kFull, t, y, ydot);
  if (flag != 0) return flag;
  try {
    self->y_in_ = AsEigen<N>(y);
    self->explicit_part_->Evaluate(t, self->y_in_, self->g_work_);
    AsEigen<N>(ydot) -= self->g_work_;
    return 0;
  } catch (const std::exception& e) {
    return self->RecordFailure(t, self->y_in_,
                               fmt::format("explicit term threw at t = {}: {}", t, e.what()));
  }
}

template <int N>
void ArkodeImex<N>::ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const {
  if (this->partition().is_additive_split()) {
    this->rhs().FastJacobian(t, y, jac);
    return;
  }
  this->rhs().Jacobian(t, y, jac);
  if (explicit_part_ != nullptr) {
    if (g_jac_.rows() != this->dim()) g_jac_.setZero(this->dim(), this->dim());
    explicit_part_->Jacobian(t, y, g_jac_);
    jac -= g_jac_;
    return;
  }
  for (int i = 0; i < this->dim(); ++i)
    if (!this->partition().is_fast(i)) jac.row(i).setZero();
}

template <int N>
Eigen::Matrix<bool, N, N> ArkodeImex<N>::ImplicitJacobianPattern() const {
  Eigen::Matrix<bool, N, N> pattern = this->system().JacobianPattern();
  if (explicit_part_ != nullptr) return pattern;
  if (this->partition().is_additive_split()) return pattern.setConstant(true);
  for (int i = 0; i < this->dim(); ++i)
    if (!this->partition().is_fast(i)) pattern.row(i).setConstant(false);
  return pattern;
}

// A sparse model (the swarm): its values with the slow rows zeroed (the pattern keeps
// them, so the structure KLU analyses is the model's).
template <int N>
bool ArkodeImex<N>::ImplicitJacobianIsSparse() const {
  if (this->partition().is_additive_split())
    return this->rhs().additive_split()->has_sparse_fast_jacobian();
  return this->system().has_sparse_jacobian();
}

template <int N>
SparsityPattern ArkodeImex<N>::ImplicitJacobianSparsity() const {
  if (this->partition().is_additive_split() && ImplicitJacobianIsSparse())
    return this->rhs().additive_split()->FastJacobianSparsity();
  return Base::ImplicitJacobianSparsity();
}

template <int N>
void ArkodeImex<N>::ImplicitJacobianValues(double t, const State& y, double* values) const {
  if (this->partition().is_additive_split()) return this->rhs().FastJacobianValues(t, y, values);
  this->rhs().JacobianValues(t, y, values);
  const SparsityPattern& p = this->linear_system()->pattern();
  for (int k = 0; k < p.nnz(); ++k)
    if (!this->partition().is_fast(p.row_index[static_cast<size_t>(k)])) values[k] = 0.0;
}

template <int N>
void ArkodeImex<N>::DoReset(double t0, const State& y0) {
  this->BeginRun(t0, y0);
  CheckArkode(ARKStepReInit(mem_.get(), fe_, fi_, t0, this->y_vector()), "ARKStepReInit");
}

template <int N>
bool ArkodeImex<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  if (!this->OnStepGrid(tout)) return false;
  realtype t_reached = this->t();
  int flag = ARKStepSetStopTime(mem_.get(), tout);
  if (flag < 0) return this->Finish(flag, "ARKStepSetStopTime", t_reached, tout);
  flag = ARKStepEvolve(mem_.get(), tout, this->y_vector(), &t_reached, ARK_NORMAL);
  return this->Finish(flag, "ARKStepEvolve", t_reached, tout);
}

template <int N>
SundialsCounters ArkodeImex<N>::ReadCounters() const {
  SundialsCounters c;
  void* mem = mem_.get();
  CheckArkode(ARKStepGetNumSteps(mem, &c.steps), "ARKStepGetNumSteps");
  CheckArkode(ARKStepGetNumRhsEvals(mem, &c.rhs_explicit, &c.rhs_implicit),
              "ARKStepGetNumRhsEvals");
  CheckArkode(ARKStepGetNumErrTestFails(mem, &c.error_test_fails), "ARKStepGetNumErrTestFails");
  if (!implicit_) return c;
  CheckArkode(ARKStepGetNumLinRhsEvals(mem, &c.rhs_linear_solver), "ARKStepGetNumLinRhsEvals");
  CheckArkode(ARKStepGetNumJacEvals(mem, &c.jacobian_evals), "ARKStepGetNumJacEvals");
  CheckArkode(ARKStepGetNumLinSolvSetups(mem, &c.linear_setups), "ARKStepGetNumLinSolvSetups");
  CheckArkode(ARKStepGetNonlinSolvStats(mem, &c.nonlinear_iterations, &c.nonlinear_conv_fails),
              "ARKStepGetNonlinSolvStats");
  CheckArkode(ARKStepGetNumLinIters(mem, &c.linear_iterations), "ARKStepGetNumLinIters");
  CheckArkode(ARKStepGetNumLinConvFails(mem, &c.linear_conv_fails), "ARKStepGetNumLinConvFails");
  CheckArkode(ARKStepGetNumPrecEvals(mem, &c.prec_evals), "ARKStepGetNumPrecEvals");
  CheckArkode(ARKStepGetNumPrecSolves(mem, &c.prec_solves), "ARKStepGetNumPrecSolves");
  CheckArkode(ARKStepGetNumJtimesEvals(mem, &c.jtimes_evals), "ARKStepGetNumJtimesEvals");
  return c;
}

template class ArkodeImex<2>;
template class ArkodeImex<12>;
template class ArkodeImex<16>;
template class ArkodeImex<kDynamic>;

}  // namespace quadmr::sunwrap
