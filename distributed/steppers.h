#pragma once
// The integrators that run on a rank's block of the distributed swarm (SPEC 6.4):
//   rk4         hand-written on the local block (Eigen vectors, sized once): the
//               serial Rk4's arithmetic, t_n = t0 + n h, the state checked after
//               every step;
//   arkode-erk  ERKStep (ARKStep for a table ERKStep mistakes for FSAL, as the serial
//               wrapper), stop time at each output time, fixed h or rtol/atol;
//   cvode       CVODE (BDF or Adams) + SPGMR, left-preconditioned by block Jacobi on
//               the local vehicles' own n x n blocks (methods' BlockJacobi).
// All on N_Vector_Parallel (the SUNDIALS ones) with the global norms and dot products
// it reduces over the ranks.  Every rank takes the same branches: the RHS never
// returns an error (a failure there fills NaN and is remembered, and the global norm
// sees it on every rank), a singular preconditioner block is agreed over the ranks,
// and a rank whose state fails the check keeps stepping to the output time, so that
// no rank waits for ever in a halo exchange.

#include <mpi.h>

#include <memory>
#include <string>

#include "distributed/local_swarm.h"
#include "methods/integrator_registry.h"

namespace quadmr::distributed {

struct StepperCounts {
  long steps = 0;
  long error_test_fails = 0;
  long prec_setups = 0;   // preconditioner set-ups that evaluated the blocks
  long linear_iterations = 0;
  long nonlinear_iterations = 0;
};

class Stepper {
 public:
  virtual ~Stepper() = default;
  // Starts at (t0, y0), y0 the local block.
  virtual void Reset(double t0, const double* y0) = 0;
  // Advances to tout on every rank.  False when this rank saw a failure; *t_fail and
  // *why then say when and what (the driver agrees on the earliest over the ranks).
  virtual bool AdvanceTo(double tout, double* t_fail, std::string* why) = 0;
  virtual const double* y() const = 0;
  virtual StepperCounts counts() const = 0;
  virtual std::string name() const = 0;
};

// For an integrator CheckDistributable accepted.  Collective (every rank).
std::unique_ptr<Stepper> MakeStepper(const IntegratorOptions& options, LocalSwarm& local,
                                     MPI_Comm comm);

}  // namespace quadmr::distributed
