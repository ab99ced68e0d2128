#pragma once
// SUNDIALS' return flags and error messages as the project's errors: a failed set-up
// call becomes an exception naming the function and the flag (SundialsError), the
// error handler keeps SUNDIALS' last message for a failed run's reason (and prints
// nothing), and SUNDIALS' own counters are read into one struct.
//
// Written against the SUNDIALS 6.4.1 C API.

#include <cstdio>  // FILE: the SUNDIALS headers use it without including it
#include <stdexcept>
#include <string>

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

// SUNDIALS reports errors through a handler; this one keeps the last message (for
// the failure reason of a run) and prints nothing.  Install with
// *SetErrHandlerFn(mem, ErrorLog::Handler, &log).
struct ErrorLog {
  std::string last;
  static void Handler(int error_code, const char* module, const char* function, char* msg,
                      void* self);
};

// SUNDIALS' own counters, read back after every AdvanceTo; tests compare them with
// the CountingRhs counts.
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
  // Iterative linear solver (gmres): Krylov iterations, their convergence failures,
  // preconditioner set-ups and solves, Jacobian-vector products.
  long linear_iterations = 0;
  long linear_conv_fails = 0;
  long prec_evals = 0;
  long prec_solves = 0;
  long jtimes_evals = 0;
  // MRIStep with an implicit (DIRK) inner table: the inner ARKStep's Newton counters.
  long inner_jacobian_evals = 0;
  long inner_linear_setups = 0;
  long inner_nonlinear_iterations = 0;
  long inner_nonlinear_conv_fails = 0;
};

}  // namespace quadmr::sunwrap
