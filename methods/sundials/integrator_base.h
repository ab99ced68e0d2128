#pragma once
// The common base of the SUNDIALS wrappers (arkode-erk, arkode-mri, cvode): owns the
// context, the state vector, the linear system of an implicit method, and the RHS /
// Jacobian / preconditioner trampolines.  Every call SUNDIALS makes lands in Rhs,
// Jacobian or the preconditioner below and goes through the base class's CountingRhs,
// into work vectors whose entries outside the evaluated group stay zero:
//   full  f(t, y)
//   slow  fS = f with the fast entries zeroed
//   fast  fF = f with the slow entries zeroed          (SPEC 2's additive split)
// A non-finite RHS value makes the callback return -1 (unrecoverable: ERKStep and
// MRIStep cannot recover from a failed RHS, and CVODE would only creep); the run then
// fails with the time and state where it happened.  The state is also checked with
// the model's CheckState at every output time.

#include <memory>
#include <string>

#include "methods/integrator.h"
#include "methods/sundials/flags.h"
#include "methods/sundials/holders.h"
#include "methods/sundials/linear_solver.h"

namespace quadmr::sunwrap {

template <int N>
class SundialsIntegrator : public Integrator<N> {
 public:
  using typename Integrator<N>::State;
  // SUNDIALS' counters of the last run, as read after the last AdvanceTo.
  const SundialsCounters& sundials_counters() const { return counters_; }
  // The linear system of an implicit method (nullptr for an explicit one).
  const NewtonLinearSystem* linear_system() const { return linear_system_.get(); }

 protected:
  enum class Group { kFull, kSlow, kFast };
  SundialsIntegrator(const OdeSystem<N>& system, const Partition& partition);

  SUNContext ctx() const { return ctx_.get(); }
  N_Vector y_vector() const { return y_.get(); }
  void* user_data() { return static_cast<SundialsIntegrator*>(this); }

  template <Group G>
  static int RhsCallback(realtype t, N_Vector y, N_Vector ydot, void* self) {
    return static_cast<SundialsIntegrator*>(self)->Rhs(G, t, y, ydot);
  }
  static int JacobianCallback(realtype t, N_Vector y, N_Vector fy, SUNMatrix jac, void* self,
                              N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
  // CVLsPrecSetupFn / ARKLsPrecSetupFn and the solve (the same signatures): block
  // Jacobi of I - gamma J (linear_solver = gmres).
  static int PrecSetupCallback(realtype t, N_Vector y, N_Vector fy, booleantype jok,
                               booleantype* jcur, realtype gamma, void* self);
  static int PrecSolveCallback(realtype t, N_Vector y, N_Vector fy, N_Vector r, N_Vector z,
                               realtype gamma, realtype delta, int lr, void* self);

  // The Jacobian of the implicitly treated function (default: df/dy), dense (small
  // models) or as values in the slots of ImplicitJacobianSparsity (sparse models).
  virtual void ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const {
    this->rhs().Jacobian(t, y, jac);
  }
  virtual void ImplicitJacobianValues(double t, const State& y, double* values) const {
    this->rhs().JacobianValues(t, y, values);
  }
  // The sparsity of ImplicitJacobian (default: the model's pattern).
  virtual Eigen::Matrix<bool, N, N> ImplicitJacobianPattern() const {
    return this->system().JacobianPattern();
  }
  // True when the implicit Jacobian comes as values in the slots of
  // ImplicitJacobianSparsity (ImplicitJacobianValues), never as a dense n x n matrix:
  // a sparse model's (the default: the model's flag), or a sparse split's dfF/dy or
  // dfS/dy (arkode-mri, arkode-imex on "split:NAME", issue 36).
  virtual bool ImplicitJacobianIsSparse() const { return this->system().has_sparse_jacobian(); }
  // The sparse structure: the model's own for a sparse model, else ImplicitJacobianPattern.
  virtual SparsityPattern ImplicitJacobianSparsity() const {
    if (this->system().has_sparse_jacobian()) return this->system().JacobianSparsity();
    return SparsityPattern::FromDense(ImplicitJacobianPattern().template cast<bool>());
  }
  // Builds the linear system (dense refused past `dense_budget_bytes`, InputError).
  void SetLinearSystem(LinearSolverKind kind, double dense_budget_bytes = kDefaultDenseBudgetBytes);

  // Starts a run: copies y0 into the state vector (before a *ReInit) and forgets the
  // last run's counters and failure.
  void BeginRun(double t0, const State& y0);
  // Fixed-step wrappers: false, with a failed status, when tout is not on the step
  // grid t0 + n H (as FixedStepIntegrator), where a stop time would silently shorten
  // a step.
  bool OnStepGrid(double tout);

  // After an evolve call: read the counters (ReadCounters), then either fail with the
  // flag and SUNDIALS' message, or check the state at tout and move there.
  bool Finish(int flag, const char* function, double t_reached, double tout);
  virtual SundialsCounters ReadCounters() const = 0;
  virtual std::string FlagName(int flag) const = 0;

  ErrorLog error_log_;
  // MRIStep: steps_fast counts the inner stepper's steps, not the slow ones.
  bool has_inner_stepper_ = false;

  // The trampolines' body: group of f at (t, y) into ydot; 0, or -1 on failure.
  int Rhs(Group group, double t, N_Vector y, N_Vector ydot);
  // Keeps the first failure of a callback (time, reason, the state being evaluated)
  // for the run's status; returns -1, SUNDIALS' "unrecoverable".
  int RecordFailure(double t, const State& y, std::string reason);

 private:
  // The implicit Jacobian at y_work_ into the linear system's values (a sparse model)
  // or, dense, into jac_work_ and then `out` / the values; "" or why it failed.
  std::string EvaluateJacobianInto(double t, SUNMatrix out);

  ContextPtr ctx_;
  VectorPtr y_;
  std::unique_ptr<NewtonLinearSystem> linear_system_;
  BlockJacobi* preconditioner_ = nullptr;  // gmres: loaded at the first set-up
  SundialsCounters counters_;
  // Work vectors; f_slow_ keeps zero fast entries and f_fast_ zero slow entries.
  State y_work_, f_full_, f_slow_, f_fast_;
  double run_t0_ = 0.0;
  Matrix<N> jac_work_;
  // Set when an RHS value was not finite: where and why.
  std::string rhs_failure_;
  double rhs_failure_t_ = 0.0;
  State rhs_failure_y_;
};

}  // namespace quadmr::sunwrap
