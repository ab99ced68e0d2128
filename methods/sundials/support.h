#pragma once
// Everything the SUNDIALS wrappers share, one job per header:
//   flags.h            SundialsError, flag names, Check*, the error log, SUNDIALS' counters
//   holders.h          RAII holders of the C objects, context and vector, N_Vector views
//   tables.h           Butcher tables and MRI couplings by name
//   linear_solver.h    dense / klu / gmres (block-Jacobi) Newton linear systems
//   integrator_base.h  the common base class and its trampolines
// A wrapper may include the one it needs; this header includes them all.

#include "methods/sundials/flags.h"
#include "methods/sundials/holders.h"
#include "methods/sundials/integrator_base.h"
#include "methods/sundials/linear_solver.h"
#include "methods/sundials/tables.h"
