#include "methods/sundials/integrator_base.h"

#include <fmt/format.h>

#include "methods/integrate.h"

namespace quadmr::sunwrap {

// --- SundialsIntegrator --------------------------------------------------------------

template <int N>
SundialsIntegrator<N>::SundialsIntegrator(const OdeSystem<N>& system, const Partition& partition)
    : Integrator<N>(system, partition),
      ctx_(MakeContext()),
      y_(MakeVector(system.dim(), ctx_.get())) {
  for (State* v : {&y_work_, &f_full_, &f_slow_, &f_fast_, &rhs_failure_y_})
    v->setZero(this->dim());
  // jac_work_ is sized by the first Jacobian call: explicit methods never need the
  // dim x dim matrix (a swarm's would not fit in memory).
}

template <int N>
void SundialsIntegrator<N>::SetLinearSystem(LinearSolverKind kind, double dense_budget_bytes) {
  if (kind == LinearSolverKind::kDense) RequireDenseWithinBudget(this->dim(), dense_budget_bytes);
  // A model without a sparse Jacobian is evaluated into a dense n x n matrix whatever the
  // solver (EvaluateJacobianInto): the dense limit holds for klu and gmres too (issue 37:
  // a Python model of 40000 states with klu ended in MemoryError after 14 s).
  const double n = this->dim();
  if (kind != LinearSolverKind::kDense && !ImplicitJacobianIsSparse() &&
      8.0 * n * n > dense_budget_bytes)
    throw InputError(fmt::format(
        "integrator.linear_solver = {}: the model has no sparse Jacobian, so its {} x {} "
        "Jacobian is evaluated dense, {:.3g} bytes > limits.max_dense_jacobian = {:.3g}; give "
        "the model a sparse Jacobian or use an explicit integrator",
        LinearSolverName(kind), this->dim(), this->dim(), 8.0 * n * n, dense_budget_bytes));
  linear_system_ = std::make_unique<NewtonLinearSystem>(
      kind, ImplicitJacobianSparsity(), this->system().jacobian_block_size(), y_.get(), ctx_.get(),
      dense_budget_bytes);
}

template <int N>
void SundialsIntegrator<N>::BeginRun(double t0, const State& y0) {
  run_t0_ = t0;
  AsEigen<N>(y_.get()) = y0;
  rhs_failure_.clear();
  error_log_.last.clear();
  counters_ = SundialsCounters{};
}

template <int N>
bool SundialsIntegrator<N>::OnStepGrid(double tout) {
  const std::optional<double> step = this->macro_step();
  if (!step || WholeNumber((tout - run_t0_) / *step) >= 1) return true;
  return this->Fail(this->t(), this->y(),
                    fmt::format("output time {} is not on the step grid t0 + n H (t0 = {}, H = {})",
                                tout, run_t0_, *step));
}

template <int N>
int SundialsIntegrator<N>::RecordFailure(double t, const State& y, std::string reason) {
  if (rhs_failure_.empty()) {  // the first failure is the cause; keep it
    rhs_failure_ = std::move(reason);
    rhs_failure_t_ = t;
    rhs_failure_y_ = y;
  }
  return -1;
}

template <int N>
int SundialsIntegrator<N>::Rhs(Group group, double t, N_Vector y, N_Vector ydot) {
  try {
    y_work_ = AsEigen<N>(y);
    const auto& f = this->rhs();
    State* out = &f_full_;
    switch (group) {
      case Group::kFull:
        f.Full(t, y_work_, f_full_);
        break;
      case Group::kSlow:
        f.Slow(t, y_work_, f_slow_);
        out = &f_slow_;
        break;
      case Group::kFast:
        f.Fast(t, y_work_, f_fast_);
        out = &f_fast_;
        break;
    }
    if (!out->allFinite())
      return RecordFailure(t, y_work_, fmt::format("non-finite right-hand side at t = {}", t));
    AsEigen<N>(ydot) = *out;
    return 0;
  } catch (const std::exception& e) {  // never unwind through SUNDIALS' C frames
    return RecordFailure(t, y_work_,
                         fmt::format("right-hand side threw at t = {}: {}", t, e.what()));
  }
}

template <int N>
std::string SundialsIntegrator<N>::EvaluateJacobianInto(double t, SUNMatrix out) {
  NewtonLinearSystem& ls = *linear_system_;
  if (ImplicitJacobianIsSparse()) {
    ImplicitJacobianValues(t, y_work_, ls.values());
    const Eigen::Map<const Eigen::VectorXd> v(ls.values(), ls.pattern().nnz());
    if (!v.allFinite()) return fmt::format("non-finite Jacobian at t = {}", t);
    ls.Commit();
    if (out != nullptr) ls.FillFromValues(out);
    return {};
  }
  const int n = this->dim();
  if (jac_work_.rows() != n) jac_work_.setZero(n, n);
  ImplicitJacobian(t, y_work_, jac_work_);
  if (!jac_work_.allFinite()) return fmt::format("non-finite Jacobian at t = {}", t);
  if (!ls.Fill(jac_work_.data(), out))
    return fmt::format("the Jacobian at t = {} has a non-zero outside the model's JacobianPattern", t);
  return {};
}

template <int N>
int SundialsIntegrator<N>::JacobianCallback(realtype t, N_Vector y, N_Vector, SUNMatrix jac,
                                            void* self_data, N_Vector, N_Vector, N_Vector) {
  auto* self = static_cast<SundialsIntegrator*>(self_data);
  try {
    self->y_work_ = AsEigen<N>(y);
    std::string bad = self->EvaluateJacobianInto(t, jac);
    return bad.empty() ? 0 : self->RecordFailure(t, self->y_work_, std::move(bad));
  } catch (const std::exception& e) {
    return self->RecordFailure(t, self->y_work_,
                               fmt::format("Jacobian threw at t = {}: {}", t, e.what()));
  }
}

// jok: SUNDIALS says the last Jacobian may be reused; otherwise evaluate it (jcur then
// tells SUNDIALS it is current).  A singular block is recoverable (return 1: SUNDIALS
// retries with a fresh Jacobian or a smaller step).
template <int N>
int SundialsIntegrator<N>::PrecSetupCallback(realtype t, N_Vector y, N_Vector, booleantype jok,
                                             booleantype* jcur, realtype gamma, void* self_data) {
  auto* self = static_cast<SundialsIntegrator*>(self_data);
  try {
    NewtonLinearSystem& ls = *self->linear_system_;
    if (!jok) {
      self->y_work_ = AsEigen<N>(y);
      std::string bad = self->EvaluateJacobianInto(t, nullptr);
      if (!bad.empty()) return self->RecordFailure(t, self->y_work_, std::move(bad));
      self->preconditioner_ = &ls.LoadPreconditioner();
    }
    *jcur = jok ? SUNFALSE : SUNTRUE;
    return self->preconditioner_->Factor(gamma) ? 0 : 1;
  } catch (const std::exception& e) {
    return self->RecordFailure(t, self->y_work_,
                               fmt::format("preconditioner set-up threw at t = {}: {}", t, e.what()));
  }
}

template <int N>
int SundialsIntegrator<N>::PrecSolveCallback(realtype, N_Vector, N_Vector, N_Vector r, N_Vector z,
                                             realtype, realtype, int, void* self_data) {
  auto* self = static_cast<SundialsIntegrator*>(self_data);
  self->preconditioner_->Solve(N_VGetArrayPointer(r), N_VGetArrayPointer(z));
  return 0;
}

template <int N>
bool SundialsIntegrator<N>::Finish(int flag, const char* function, double t_reached, double tout) {
  counters_ = ReadCounters();
  RunStats& s = this->mutable_stats();
  s.steps_slow = counters_.steps;
  s.steps_fast = has_inner_stepper_ ? counters_.inner_steps : counters_.steps;
  // Both Newton levels (MRIStep's slow one and a DIRK inner stepper's) count.
  s.linear_setups = counters_.linear_setups + counters_.inner_linear_setups;
  // A direct solver does one linear solve per Newton iteration.
  s.linear_solves = counters_.nonlinear_iterations + counters_.inner_nonlinear_iterations;
  s.error_test_failures = counters_.error_test_fails;
  s.convergence_failures = counters_.nonlinear_conv_fails + counters_.inner_nonlinear_conv_fails;

  const State y = AsEigen<N>(y_.get());
  if (flag < 0) {
    std::string reason = fmt::format("{} failed with flag {} ({})", function, flag, FlagName(flag));
    if (!error_log_.last.empty()) reason += ": " + error_log_.last;
    if (!rhs_failure_.empty())
      return this->Fail(rhs_failure_t_, rhs_failure_y_, rhs_failure_ + "; " + reason);
    return this->Fail(t_reached, y, reason);
  }
  std::string bad = this->system().CheckState(tout, y);
  if (!bad.empty()) return this->Fail(tout, y, std::move(bad));
  this->set_point(tout, y);
  return true;
}

template class SundialsIntegrator<2>;
template class SundialsIntegrator<12>;
template class SundialsIntegrator<16>;
template class SundialsIntegrator<kDynamic>;

}  // namespace quadmr::sunwrap
