#pragma once
// What the SUNDIALS wrappers (arkode-erk, arkode-mri, cvode) share: RAII holders for
// the C objects, a checked-flag helper that turns a failed set-up call into an
// exception naming the function and the flag, a capture of SUNDIALS' own error
// messages (so that nothing is printed and a failed run can say why), the Butcher
// tables and MRI couplings by name, the dense / KLU linear solvers with the model's
// analytic Jacobian, and the common base class that routes every RHS call SUNDIALS
// makes through the project's CountingRhs.
//
// Written against the SUNDIALS 6.4.1 C API (SUNContext_Create(NULL, &ctx), the
// *StepCreate functions taking the context, realtype / sunindextype).

#include <Eigen/Core>
#include <cstdio>  // FILE: the SUNDIALS headers below use it without including it
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <arkode/arkode_butcher.h>
#include <arkode/arkode_mristep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "methods/integrator.h"

namespace quadmr::sunwrap {

// A SUNDIALS call failed while setting an integrator up (not a numerical failure of
// a run, which is a failed RunStatus).
class SundialsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "ARK_ILL_INPUT", "CV_TOO_MUCH_WORK" ...; the strings SUNDIALS allocates are freed.
std::string ArkodeFlagName(long flag);
std::string CvodeFlagName(long flag);
// "MRIStepSetCoupling failed with flag -22 (ARK_ILL_INPUT)"
std::string ArkodeFailure(const char* function, int flag);
std::string CvodeFailure(const char* function, int flag);
// Throw SundialsError when flag < 0 (SUNDIALS' convention: negative = error).
void CheckArkode(int flag, const char* function);
void CheckCvode(int flag, const char* function);
// Throw SundialsError when a constructor returned NULL.
template <class P>
P CheckCreated(P pointer, const char* function) {
  if (pointer == nullptr) throw SundialsError(std::string(function) + " returned NULL");
  return pointer;
}

// --- RAII holders -------------------------------------------------------------
// Deleters for the two shapes of SUNDIALS free functions: Free(p) and Free(&p).
template <auto Free>
struct FreeValue {
  template <class P>
  void operator()(P p) const {
    Free(p);
  }
};
template <auto Free>
struct FreeAddress {
  template <class P>
  void operator()(P p) const {
    Free(&p);
  }
};
template <class Handle, class Deleter>
using Holder = std::unique_ptr<std::remove_pointer_t<Handle>, Deleter>;

using ContextPtr = Holder<SUNContext, FreeAddress<SUNContext_Free>>;
using VectorPtr = Holder<N_Vector, FreeValue<N_VDestroy>>;
using MatrixPtr = Holder<SUNMatrix, FreeValue<SUNMatDestroy>>;
using LinearSolverPtr = Holder<SUNLinearSolver, FreeValue<SUNLinSolFree>>;
using ButcherTablePtr = Holder<ARKodeButcherTable, FreeValue<ARKodeButcherTable_Free>>;
using CouplingPtr = Holder<MRIStepCoupling, FreeValue<MRIStepCoupling_Free>>;
using InnerStepperPtr = Holder<MRIStepInnerStepper, FreeAddress<MRIStepInnerStepper_Free>>;
// Stepper memories are void*; each module has its own Free(void**).
void FreeErkStep(void* mem);
void FreeArkStep(void* mem);
void FreeMriStep(void* mem);
void FreeCvode(void* mem);
using ArkStepPtr = std::unique_ptr<void, FreeValue<FreeArkStep>>;
using MriStepPtr = std::unique_ptr<void, FreeValue<FreeMriStep>>;
using CvodePtr = std::unique_ptr<void, FreeValue<FreeCvode>>;

ContextPtr MakeContext();
VectorPtr MakeVector(int n, SUNContext ctx);

// Views of a serial N_Vector as an Eigen vector (fixed-size for N, sized by the
// vector's length for kDynamic).
template <int N>
Eigen::Map<Vector<N>> AsEigen(N_Vector v) {
  return Eigen::Map<Vector<N>>(N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v)));
}

// SUNDIALS reports errors through a handler; this one keeps the last message (for
// the failure reason of a run) and prints nothing.  Install with
// *SetErrHandlerFn(mem, ErrorLog::Handler, &log).
struct ErrorLog {
  std::string last;
  static void Handler(int error_code, const char* module, const char* function, char* msg,
                      void* self);
};

// --- Butcher tables and MRI couplings by name --------------------------------------
// SUNDIALS 6.4.1's explicit tables, spelled as SUNDIALS spells them (ARKODE_ prefix),
// then the two built by hand as ark_kpr_mri.c builds them:
//   rk3  Kutta's third-order method, c = (0, 1/2, 1), a21 = 1/2, a31 = -1, a32 = 2,
//        b = (1/6, 2/3, 1/6), embedding d = (0, 1, 0) of order 2 (the example's "ERK-3-3");
//   rk4  the classic fourth-order method, c = (0, 1/2, 1/2, 1), b = (1/6, 1/3, 1/3, 1/6),
//        no embedding (the example's "ERK-4-4").
std::vector<std::string> ErkTableNames();
// Accepts every name of ErkTableNames with or without the ARKODE_ prefix; an unknown
// name throws InputError naming `field` and listing the valid ones.
ButcherTablePtr LoadErkTable(const std::string& field, const std::string& name);
// The table's name as listed (prefix restored), for messages.
std::string CanonicalErkTableName(const std::string& name);

// SUNDIALS 6.4.1's MRI couplings (all of ARKODE_MRITableID), same rules.
std::vector<std::string> MriCouplingNames();
CouplingPtr LoadMriCoupling(const std::string& field, const std::string& name);
std::string CanonicalMriCouplingName(const std::string& name);

// --- Linear solvers with the analytic Jacobian -------------------------------------
enum class LinearSolverKind { kDense, kKlu };
// "dense" (default) or "klu"; anything else throws InputError naming `field`.
LinearSolverKind ParseLinearSolver(const std::string& field,
                                   const std::optional<std::string>& value);
const char* LinearSolverName(LinearSolverKind kind);

// The matrix and linear solver of a Newton iteration, and the copy of an analytic
// Jacobian (column-major, n x n) into the SUNMatrix that SUNDIALS hands to the
// Jacobian function.
//   dense: SUNDenseMatrix + SUNLinSol_Dense (LU with partial pivoting).
//   klu:   SUNSparseMatrix in CSC form whose sparsity is the given pattern plus the
//          diagonal (the iteration matrix is I - gamma J), + SUNLinSol_KLU.
// SUNDIALS zeroes the matrix, structure included, before each Jacobian call, so Fill
// writes the structure every time.  Fill returns false when the Jacobian has an entry
// outside the pattern larger than round-off (a wrong JacobianPattern would otherwise
// make KLU solve with a silently truncated matrix).
class NewtonLinearSystem {
 public:
  NewtonLinearSystem(LinearSolverKind kind,
                     const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& pattern, N_Vector y,
                     SUNContext ctx);
  SUNMatrix matrix() const { return matrix_.get(); }
  SUNLinearSolver solver() const { return solver_.get(); }
  LinearSolverKind kind() const { return kind_; }
  [[nodiscard]] bool Fill(const double* jacobian_col_major, SUNMatrix out) const;

 private:
  LinearSolverKind kind_;
  int n_;
  std::vector<sunindextype> col_start_, row_index_;  // CSC structure (klu)
  std::vector<bool> in_pattern_;                     // column-major n x n (klu)
  MatrixPtr matrix_;
  LinearSolverPtr solver_;
};

// --- SUNDIALS' own counters --------------------------------------------------------
// Read back after every AdvanceTo; tests compare them with the CountingRhs counts.
struct SundialsCounters {
  long steps = 0;              // ERKStep / MRIStep (slow) / CVODE steps
  long inner_steps = 0;        // MRIStep: the inner ARKStep's steps
  long rhs_explicit = 0;       // ERKStep nfe, MRIStep nfse, CVODE nfe
  long rhs_implicit = 0;       // MRIStep nfsi
  long rhs_inner = 0;          // MRIStep: the inner ARKStep's nfe
  long rhs_linear_solver = 0;  // CVODE: RHS calls of the linear solver (difference quotients)
  long jacobian_evals = 0;
  long linear_setups = 0;
  long nonlinear_iterations = 0;
  long nonlinear_conv_fails = 0;
  long error_test_fails = 0;
  // MRIStep with an implicit (DIRK) inner table: the inner ARKStep's Newton counters.
  long inner_jacobian_evals = 0;
  long inner_linear_setups = 0;
  long inner_nonlinear_iterations = 0;
  long inner_nonlinear_conv_fails = 0;
};

// --- The common base ---------------------------------------------------------------
// Owns the context, the state vector and the RHS / Jacobian trampolines.  Every call
// SUNDIALS makes lands in Rhs or Jacobian below and goes through the base class's
// CountingRhs, into work vectors whose entries outside the evaluated group stay zero:
//   full  f(t, y)
//   slow  fS = f with the fast entries zeroed
//   fast  fF = f with the slow entries zeroed          (SPEC 2's additive split)
// A non-finite RHS value makes the callback return -1 (unrecoverable: ERKStep and
// MRIStep cannot recover from a failed RHS, and CVODE would only creep); the run then
// fails with the time and state where it happened.  The state is also checked with
// the model's CheckState at every output time.
template <int N>
class SundialsIntegrator : public Integrator<N> {
 public:
  using typename Integrator<N>::State;
  // SUNDIALS' counters of the last run, as read after the last AdvanceTo.
  const SundialsCounters& sundials_counters() const { return counters_; }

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

  // The Jacobian of the implicitly treated function (default: df/dy).
  virtual void ImplicitJacobian(double t, const State& y, Matrix<N>& jac) const {
    this->rhs().Jacobian(t, y, jac);
  }
  // The sparsity of ImplicitJacobian (default: the model's pattern).
  virtual Eigen::Matrix<bool, N, N> ImplicitJacobianPattern() const {
    return this->system().JacobianPattern();
  }
  void SetLinearSystem(LinearSolverKind kind);
  const NewtonLinearSystem* linear_system() const { return linear_system_.get(); }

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
  ContextPtr ctx_;
  VectorPtr y_;
  std::unique_ptr<NewtonLinearSystem> linear_system_;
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
