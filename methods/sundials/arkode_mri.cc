#include "methods/sundials/arkode_mri.h"

#include <algorithm>
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_mristep.h>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <vector>

#include "core/errors.h"
#include "methods/sundials/arkode_mri_implicit.h"

namespace quadmr::sunwrap {

namespace {
constexpr int kDefaultFactor = 4;
constexpr const char* kDefaultCoupling = "ARKODE_MIS_KW3";
// Newton iterations per implicit stage, slow and inner (SUNDIALS' default: 3).
constexpr int kMaxNewtonIterations = 10;
// A DIRK inner stepper on a stiff fast group (SetUpInnerNewton): 30 iterations, and a
// correction may grow 100-fold before the iteration counts as diverging (SUNDIALS: 2.3).
constexpr int kMaxInnerNewtonIterations = 30;
constexpr double kInnerNewtonRDiv = 100.0;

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

namespace {

// Tolerances: the Newton tolerances of whichever level is implicit; with neither,
// a fixed-step method has none to take.
void ParseNewtonTolerances(const IntegratorOptions& o, ArkodeMriSettings& s) {
  const bool slow_implicit = s.kind != MriCouplingKind::kExplicit;
  if (!slow_implicit && !s.inner_implicit) {
    if (o.rtol || o.atol)
      throw InputError(fmt::format(
          "integrator.{}: tolerances on a fixed-step method ({} is explicit with fixed step "
          "H and {} is explicit; rtol/atol only set the Newton tolerances of implicit and "
          "IMEX couplings and of DIRK inner tables)",
          o.rtol ? "rtol" : "atol", s.coupling, s.inner_table));
    return;
  }
  // ark_kpr_mri.c's choice: the Newton tolerance follows the local error H^q.
  auto level = [&](int order, double& rtol, double& atol) {
    const NewtonTolerances d = DefaultNewtonTolerances(s.H, order);
    rtol = RequirePositive("integrator.rtol", o.rtol, d.rtol);
    atol = RequirePositive("integrator.atol", o.atol, d.atol);
  };
  if (slow_implicit) level(s.order, s.rtol, s.atol);
  if (s.inner_implicit) level(s.inner_order, s.inner_rtol, s.inner_atol);
}

}  // namespace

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
  s.inner_table = CanonicalInnerTableName("integrator.inner_table",
                                          o.inner_table.value_or(s.order <= 3 ? "rk3" : "rk4"));
  s.inner_implicit = IsDirkTableName(s.inner_table);
  s.inner_order = LoadInnerTable("integrator.inner_table", s.inner_table)->q;
  s.linear_solver = ParseLinearSolver("integrator.linear_solver", o.linear_solver);
  // An explicit coupling with an explicit inner table solves no Newton system: a
  // linear_solver given there would be silently ignored (issue 26), so it is refused.
  if (o.linear_solver && s.kind == MriCouplingKind::kExplicit && !s.inner_implicit)
    throw InputError(fmt::format(
        "integrator.linear_solver: coupling {} and inner table {} are explicit, so there is "
        "no Newton system to solve (remove linear_solver, or choose an implicit coupling or a "
        "DIRK inner table)",
        s.coupling, s.inner_table));
  s.dense_budget_bytes = o.dense_budget_bytes;
  ParseNewtonTolerances(o, s);
  return s;
}

std::string ImexRefusal(const ArkodeMriSettings& s, const std::string& reason) {
  std::vector<std::string> valid;
  for (const auto& name : MriCouplingNames())
    if (KindOf(*LoadMriCoupling("integrator.coupling", name)) != MriCouplingKind::kImex)
      valid.push_back(name);
  return fmt::format(
      "integrator.coupling: {} is an IMEX coupling (fS = fSE + fSI) and {}; valid here: {} "
      "(the explicit and implicit couplings)",
      s.coupling, reason, fmt::join(valid, ", "));
}

template <int N>
ArkodeMri<N>::ArkodeMri(const OdeSystem<N>& system, const Partition& partition,
                        const ArkodeMriSettings& settings)
    : SundialsIntegrator<N>(system, partition), settings_(settings) {
  this->has_inner_stepper_ = true;
  g_work_.setZero(this->dim());  // g_jac_: sized by the first Jacobian call
  constexpr auto kSlow = Base::Group::kSlow;
  split_ = this->rhs().additive_split();
  if (split_ != nullptr) RequireSplitSupports(system, partition);
  if (split_ != nullptr && settings_.kind == MriCouplingKind::kImplicit &&
      !split_->has_sparse_slow_jacobian() && split_->has_sparse_fast_jacobian()) {
    // dfS/dy = df/dy - dfF/dy in the slots of the union of the two patterns (the
    // model's: its own sparse one, or its JacobianPattern's non-zeros).
    SlowFromUnion& u = slow_union_.emplace();
    const SparsityPattern model = system.JacobianSparsity(), fast = split_->FastJacobianSparsity();
    u.pattern = UnionPattern(model, fast, u.model_slot, u.fast_slot);
    u.model_values.assign(static_cast<size_t>(model.nnz()), 0.0);
    u.fast_values.assign(static_cast<size_t>(fast.nnz()), 0.0);
  }
  switch (settings_.kind) {
    case MriCouplingKind::kExplicit:
      fse_ = &Base::template RhsCallback<kSlow>;
      break;
    case MriCouplingKind::kImplicit:
      fsi_ = &Base::template RhsCallback<kSlow>;
      break;
    case MriCouplingKind::kImex:
      if (split_ != nullptr) {  // a three-way split (RequireSplitSupports): fSE, fSI
        split_y_.setZero(this->dim());
        fse_ = &SplitSlowPartCallback<true>;
        fsi_ = &SplitSlowPartCallback<false>;
        break;
      }
      explicit_part_ = FindImexExplicitPart<N>(system, partition);
      if (explicit_part_ == nullptr)
        throw InputError(ImexRefusal(
            settings_, system.imex_explicit_part() == nullptr
                           ? "this model supplies no IMEX split"
                           : fmt::format("the model's explicit term fSE has fast components in "
                                         "partition '{}'",
                                         partition.name)));
      fse_ = &ImexExplicitCallback;
      fsi_ = &ImexImplicitCallback;
      break;
  }
  CreateInnerStepper();
  CreateSlowStepper();
}

// An additive split (partition "split:NAME"): fS and fF go to MRIStep as they are, or
// for an IMEX coupling on a three-way split fSE and fSI (fse, fsi) with fF.  What
// needs more than the split declares is refused in one line: an IMEX coupling on a
// two-way split (its fS has no fSE + fSI parts) or on a three-way split without a
// dfSI/dy (a sparse one, or a dense one on a model without a sparse Jacobian); a DIRK
// inner table without the split's dfF/dy (dense or sparse); an implicit coupling
// without dfS/dy, which is the split's sparse dfS/dy, or df/dy - dfF/dy from its
// sparse dfF/dy (any model) or from its dense dfF/dy (a model without a sparse
// Jacobian: df/dy is then dense too).
template <int N>
void ArkodeMri<N>::RequireSplitSupports(const OdeSystem<N>& system, const Partition& partition) {
  if (settings_.kind == MriCouplingKind::kImex) {
    if (!split_->has_slow_parts())
      throw InputError(ImexRefusal(
          settings_, fmt::format("partition '{}' is a two-way additive split, whose fS has no "
                                 "explicit and implicit parts (a three-way split declares fSE "
                                 "and fSI)",
                                 partition.name)));
    // A sparse dfSI/dy serves any model; a dense one only a model without a sparse
    // Jacobian (the Newton matrix is then n x n).
    if (!split_->has_sparse_slow_implicit_jacobian() &&
        (!split_->has_slow_implicit_jacobian() || system.has_sparse_jacobian()))
      throw InputError(fmt::format(
          "integrator.coupling: {} is an IMEX coupling and needs the Jacobian dfSI/dy of the "
          "split's implicit slow part; partition '{}' {} (take an explicit coupling)",
          settings_.coupling, partition.name,
          system.has_sparse_jacobian()
              ? "belongs to a model with a sparse Jacobian and supplies no sparse dfSI/dy"
              : "supplies no dfSI/dy (dense or sparse)"));
  }
  auto refuse = [&](const char* what, const std::string& value, const char* function,
                    const std::string& why) {
    throw InputError(fmt::format(
        "{}: {} is implicit and needs the Jacobian of the split's {} function; partition "
        "'{}' {} (take an explicit coupling and inner table)",
        what, value, function, partition.name, why));
  };
  if (settings_.inner_implicit && !split_->has_fast_jacobian() && !split_->has_sparse_fast_jacobian())
    refuse("integrator.inner_table", settings_.inner_table, "fast",
           "supplies no fast Jacobian dfF/dy (dense or sparse)");
  if (settings_.kind == MriCouplingKind::kImplicit && !SlowSplitJacobianSparse() &&
      (!split_->has_fast_jacobian() || system.has_sparse_jacobian()))
    refuse("integrator.coupling", settings_.coupling, "slow",
           system.has_sparse_jacobian()
               ? "belongs to a model with a sparse Jacobian and supplies no sparse dfF/dy or dfS/dy"
               : "supplies no fast Jacobian dfF/dy");
}

template <int N>
void ArkodeMri<N>::CreateInnerStepper() {
  // ARKStep at fixed step h = H/m on fF: explicit (fe = fF) or DIRK (fi = fF).
  const ButcherTablePtr table = LoadInnerTable("integrator.inner_table", settings_.inner_table);
  const bool dirk = settings_.inner_implicit;
  inner_mem_.reset(
      CheckCreated(ARKStepCreate(InnerFe(), InnerFi(), 0.0, this->y_vector(), this->ctx()),
                   "ARKStepCreate"));
  void* inner = inner_mem_.get();
  CheckArkode(ARKStepSetErrHandlerFn(inner, &ErrorLog::Handler, &inner_error_log_),
              "ARKStepSetErrHandlerFn");
  CheckArkode(ARKStepSetUserData(inner, this->user_data()), "ARKStepSetUserData");
  CheckArkode(ARKStepSetTables(inner, table->q, table->p, dirk ? table.get() : nullptr,
                               dirk ? nullptr : table.get()),
              "ARKStepSetTables");
  CheckArkode(ARKStepSetFixedStep(inner, settings_.H / settings_.m), "ARKStepSetFixedStep");
  CheckArkode(ARKStepSetMaxNumSteps(inner, -1), "ARKStepSetMaxNumSteps");
  if (dirk) SetUpInnerNewton(inner);
  MRIStepInnerStepper stepper = nullptr;
  CheckArkode(ARKStepCreateMRIStepInnerStepper(inner, &stepper),
              "ARKStepCreateMRIStepInnerStepper");
  inner_stepper_.reset(stepper);
}

template <int N>
void ArkodeMri<N>::SetUpInnerNewton(void* inner) {
  const int n = this->dim();
  // The inner Newton matrix I - h a_ii J_F is assembled from J_F's values or its dense
  // matrix (InnerJacobianCallback), so dense or klu; gmres would need its own
  // preconditioner set-up on the inner ARKStep.
  if (settings_.linear_solver == LinearSolverKind::kGmres)
    throw InputError(
        "integrator.linear_solver: gmres serves the slow Newton of implicit couplings; a DIRK "
        "inner table takes dense or klu");
  if (settings_.linear_solver == LinearSolverKind::kDense)
    RequireDenseWithinBudget(n, settings_.dense_budget_bytes);
  // J_F's structure: a split's sparse dfF/dy, its dense one (every entry), or the
  // model's pattern, fast rows only (a sparse model's values are gathered from its
  // slots, inner_from_model_; a small model's dense df/dy is gathered by Fill).
  SparsityPattern fast;
  if (split_ != nullptr && split_->has_sparse_fast_jacobian()) {
    inner_source_ = InnerJacobianSource::kSplitValues;
    fast = split_->FastJacobianSparsity();
  } else if (split_ != nullptr) {
    fast = SparsityPattern::Dense(n);
  } else {
    const bool sparse = this->system().has_sparse_jacobian();
    if (sparse) inner_source_ = InnerJacobianSource::kModelFastRows;
    const SparsityPattern full = this->system().JacobianSparsity();
    fast.n = n;
    for (int j = 0; j < n; ++j) {
      for (int k = full.col_start[static_cast<size_t>(j)]; k < full.col_start[static_cast<size_t>(j) + 1]; ++k)
        if (this->partition().is_fast(full.row_index[static_cast<size_t>(k)])) {
          fast.row_index.push_back(full.row_index[static_cast<size_t>(k)]);
          if (sparse) inner_from_model_.push_back(k);
        }
      fast.col_start.push_back(fast.nnz());
    }
    if (sparse) inner_model_values_.assign(static_cast<size_t>(full.nnz()), 0.0);
  }
  // The dense J_F work matrix (n x n) only where the Jacobian comes dense.
  if (inner_source_ == InnerJacobianSource::kDense) RequireDenseWithinBudget(n, settings_.dense_budget_bytes);
  inner_linear_system_ = std::make_unique<NewtonLinearSystem>(
      settings_.linear_solver, std::move(fast), this->system().jacobian_block_size(),
      this->y_vector(), this->ctx(), settings_.dense_budget_bytes);
  inner_y_.setZero(n);
  if (inner_source_ == InnerJacobianSource::kDense) fast_jac_.setZero(n, n);
  CheckArkode(ARKStepSetLinearSolver(inner, inner_linear_system_->solver(),
                                     inner_linear_system_->matrix()),
              "ARKStepSetLinearSolver");
  CheckArkode(ARKStepSetJacFn(inner, &InnerJacobianCallback), "ARKStepSetJacFn");
  CheckArkode(ARKStepSStolerances(inner, settings_.inner_rtol, settings_.inner_atol),
              "ARKStepSStolerances");
  // At a fixed step a Newton failure cannot be retried with a smaller step, so the
  // iteration budget is the only thing between a slowly converging stage and a failed
  // run.  SUNDIALS' 3 iterations (sized for adaptive stepping, which retries) end the
  // closed-loop quadrotor's first stages (the step command's transient).  And the inner stages of a stiff fast group at a large h (the rotor lag with the rates,
  // `rotors+rates`, h / tau_m up to 33 in the crossover study): the iteration matrix
  // is I - h a_ii J_F at the stage's predictor (the stage start), and across one stage
  // the rotor speeds jump by up to half their value, so the rotor-to-rate coupling
  // d p'/d w = 2 l kT w / Ixx in J_F changes by O(1).  The modified Newton iteration then
  // contracts only after a few corrections that grow: SUNDIALS' divergence test (a
  // correction 2.3 times the last) or 10 iterations end it, and with a fixed step
  // that is a failed run (ARK_INNERSTEP_FAIL at H = 0.05, 0.02 on `rotors+rates`).  A
  // larger budget lets the iteration reach SUNDIALS' own convergence test, which alone
  // decides that a stage has converged, so accuracy is as before.
  CheckArkode(ARKStepSetMaxNonlinIters(inner, kMaxInnerNewtonIterations),
              "ARKStepSetMaxNonlinIters");
  CheckArkode(ARKStepSetNonlinRDiv(inner, kInnerNewtonRDiv), "ARKStepSetNonlinRDiv");
}

template <int N>
void ArkodeMri<N>::CreateSlowStepper() {
  // MRIStep with the coupling at fixed step H.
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
  if (settings_.kind == MriCouplingKind::kExplicit) return;
  this->SetLinearSystem(settings_.linear_solver, settings_.dense_budget_bytes);
  const NewtonLinearSystem& ls = *this->linear_system();
  CheckArkode(MRIStepSetLinearSolver(mem, ls.solver(), ls.matrix()), "MRIStepSetLinearSolver");
  if (ls.matrix_free())
    CheckArkode(MRIStepSetPreconditioner(mem, &Base::PrecSetupCallback, &Base::PrecSolveCallback),
                "MRIStepSetPreconditioner");
  else
    CheckArkode(MRIStepSetJacFn(mem, &Base::JacobianCallback), "MRIStepSetJacFn");
  CheckArkode(MRIStepSStolerances(mem, settings_.rtol, settings_.atol), "MRIStepSStolerances");
  // As for the inner stepper (SetUpInnerNewton): no retry at a fixed step.
  CheckArkode(MRIStepSetMaxNonlinIters(mem, kMaxNewtonIterations), "MRIStepSetMaxNonlinIters");
}

// J_F = dfF/dy: the fast rows of the model's df/dy; fF has zero slow entries, so its
// slow rows are zero and the inner Newton matrix I - h a_ii J_F is the identity there.
template <int N>
int ArkodeMri<N>::InnerJacobianCallback(realtype t, N_Vector y, N_Vector, SUNMatrix jac,
                                        void* self_data, N_Vector, N_Vector, N_Vector) {
  auto* self = static_cast<ArkodeMri*>(static_cast<Base*>(self_data));
  try {
    self->inner_y_ = AsEigen<N>(y);
    NewtonLinearSystem& ls = *self->inner_linear_system_;
    if (self->inner_source_ != InnerJacobianSource::kDense) {
      // Values in the slots of J_F's pattern (the split's own, or the model's fast rows).
      if (self->inner_source_ == InnerJacobianSource::kSplitValues) {
        self->rhs().FastJacobianValues(t, self->inner_y_, ls.values());
      } else {
        self->rhs().JacobianValues(t, self->inner_y_, self->inner_model_values_.data());
        for (size_t k = 0; k < self->inner_from_model_.size(); ++k)
          ls.values()[k] = self->inner_model_values_[static_cast<size_t>(self->inner_from_model_[k])];
      }
      if (!Eigen::Map<const Eigen::VectorXd>(ls.values(), ls.pattern().nnz()).allFinite())
        return self->RecordFailure(t, self->inner_y_,
                                   fmt::format("non-finite fast Jacobian at t = {}", t));
      ls.Commit();
      ls.FillFromValues(jac);
      return 0;
    }
    if (self->split_ != nullptr) {
      self->rhs().FastJacobian(t, self->inner_y_, self->fast_jac_);
    } else {
      self->rhs().Jacobian(t, self->inner_y_, self->fast_jac_);
      for (int i = 0; i < self->dim(); ++i)
        if (!self->partition().is_fast(i)) self->fast_jac_.row(i).setZero();
    }
    if (!self->fast_jac_.allFinite())
      return self->RecordFailure(t, self->inner_y_,
                                 fmt::format("non-finite fast Jacobian at t = {}", t));
    if (!self->inner_linear_system_->Fill(self->fast_jac_.data(), jac))
      return self->RecordFailure(
          t, self->inner_y_,
          fmt::format("the fast Jacobian at t = {} has a non-zero outside the model's "
                      "JacobianPattern",
                      t));
    return 0;
  } catch (const std::exception& e) {  // never unwind through SUNDIALS' C frames
    return self->RecordFailure(t, self->inner_y_,
                               fmt::format("fast Jacobian threw at t = {}: {}", t, e.what()));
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

// A three-way split's slow part: fSE (kExplicitPart, MRIStep's fse) or fSI (fsi).
template <int N>
template <bool kExplicitPart>
int ArkodeMri<N>::SplitSlowPartCallback(realtype t, N_Vector y, N_Vector ydot, void* self_data) {
  auto* self = static_cast<ArkodeMri*>(static_cast<Base*>(self_data));
  const char* part = kExplicitPart ? "explicit slow part fSE" : "implicit slow part fSI";
  try {
    self->split_y_ = AsEigen<N>(y);
    if constexpr (kExplicitPart) self->rhs().SlowExplicit(t, self->split_y_, self->g_work_);
    else self->rhs().SlowImplicit(t, self->split_y_, self->g_work_);
    if (!self->g_work_.allFinite())
      return self->RecordFailure(t, self->split_y_,
                                 fmt::format("non-finite {} at t = {}", part, t));
    AsEigen<N>(ydot) = self->g_work_;
    return 0;
  } catch (const std::exception& e) {  // never unwind through SUNDIALS' C frames
    return self->RecordFailure(t, self->split_y_,
                               fmt::format("the {} threw at t = {}: {}", part, t, e.what()));
  }
}

template <int N>
void ArkodeMri<N>::ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const {
  if (split_ != nullptr && settings_.kind == MriCouplingKind::kImex) {  // dfSI/dy
    this->rhs().SlowImplicitJacobian(t, y, jac);
    return;
  }
  this->rhs().Jacobian(t, y, jac);
  if (split_ != nullptr) {  // dfS/dy = df/dy - dfF/dy
    if (g_jac_.rows() != this->dim()) g_jac_.setZero(this->dim(), this->dim());
    split_->FastJacobian(t, y, g_jac_);
    jac -= g_jac_;
    return;
  }
  for (int i = 0; i < this->dim(); ++i)
    if (this->partition().is_fast(i)) jac.row(i).setZero();
  if (settings_.kind == MriCouplingKind::kImex && explicit_part_ != nullptr) {
    if (g_jac_.rows() != this->dim()) g_jac_.setZero(this->dim(), this->dim());
    explicit_part_->Jacobian(t, y, g_jac_);
    jac -= g_jac_;
  }
}

template <int N>
bool ArkodeMri<N>::ImplicitJacobianIsSparse() const {
  return split_ != nullptr ? SlowSplitJacobianSparse() : this->system().has_sparse_jacobian();
}

template <int N>
SparsityPattern ArkodeMri<N>::ImplicitJacobianSparsity() const {
  if (split_ == nullptr || !SlowSplitJacobianSparse()) return Base::ImplicitJacobianSparsity();
  if (settings_.kind == MriCouplingKind::kImex) return split_->SlowImplicitJacobianSparsity();
  if (split_->has_sparse_slow_jacobian()) return split_->SlowJacobianSparsity();
  return slow_union_->pattern;
}

template <int N>
void ArkodeMri<N>::ImplicitJacobianValues(double t, const State& y, double* values) const {
  if (split_ != nullptr) {  // dfSI/dy (IMEX); dfS/dy: the split's own, or df/dy - dfF/dy on the union
    if (settings_.kind == MriCouplingKind::kImex)
      return this->rhs().SlowImplicitJacobianValues(t, y, values);
    if (split_->has_sparse_slow_jacobian()) return this->rhs().SlowJacobianValues(t, y, values);
    const SlowFromUnion& u = *slow_union_;
    this->rhs().JacobianValues(t, y, u.model_values.data());
    this->rhs().FastJacobianValues(t, y, u.fast_values.data());
    std::fill(values, values + u.pattern.nnz(), 0.0);
    for (size_t k = 0; k < u.model_slot.size(); ++k) values[u.model_slot[k]] += u.model_values[k];
    for (size_t k = 0; k < u.fast_slot.size(); ++k) values[u.fast_slot[k]] -= u.fast_values[k];
    return;
  }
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
  if (split_ != nullptr) pattern.setConstant(true);  // fS's and fF's may differ from f's
  for (int i = 0; i < this->dim(); ++i)
    if (this->partition().is_fast(i)) pattern.row(i).setConstant(false);
  return pattern;
}

template <int N>
void ArkodeMri<N>::DoReset(double t0, const State& y0) {
  this->BeginRun(t0, y0);
  CheckArkode(ARKStepReInit(inner_mem_.get(), InnerFe(), InnerFi(), t0, this->y_vector()),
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
  inner_error_log_.last.clear();
  flag = MRIStepEvolve(mem_.get(), tout, this->y_vector(), &t_reached, ARK_NORMAL);
  // MRIStep only says that the inner stepper failed; the inner ARKStep says why.
  if (flag < 0 && !inner_error_log_.last.empty())
    this->error_log_.last = inner_error_log_.last + "; " + this->error_log_.last;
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
  long inner_explicit = 0;
  CheckArkode(ARKStepGetNumRhsEvals(inner, &inner_explicit, &inner_implicit),
              "ARKStepGetNumRhsEvals");
  c.rhs_inner = inner_explicit + inner_implicit;  // one of them is zero
  if (settings_.inner_implicit) {
    CheckArkode(ARKStepGetNumJacEvals(inner, &c.inner_jacobian_evals), "ARKStepGetNumJacEvals");
    CheckArkode(ARKStepGetNumLinSolvSetups(inner, &c.inner_linear_setups),
                "ARKStepGetNumLinSolvSetups");
    CheckArkode(ARKStepGetNonlinSolvStats(inner, &c.inner_nonlinear_iterations,
                                          &c.inner_nonlinear_conv_fails),
                "ARKStepGetNonlinSolvStats");
  }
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
template class ArkodeMri<16>;
template class ArkodeMri<kDynamic>;

}  // namespace quadmr::sunwrap
