#pragma once
// The implicit inner stepper of `arkode-mri`: SUNDIALS 6.4.1's DIRK tables by name
// (arkode_butcher_dirk.h, all of ARKODE_DIRKTableID) and the Newton defaults of an
// implicit fast group.  An inner table from this list makes the inner ARKStep
// implicit on fF (ARKStepCreate(NULL, fF, ...)), Newton on the fast Jacobian dfF/dy
// (the fast rows of the model's analytic df/dy, slow rows zero), dense (default) or
// KLU linear solver; see arkode_mri.h.

#include <string>
#include <vector>

#include "methods/sundials/support.h"

namespace quadmr::sunwrap {

// The DIRK tables: first the one ark_kpr_mri.c builds by hand for its DIRK fast
// stepper (solve type 2; as rk3 / rk4 are its explicit ones),
//   esdirk3  beta = 1/2 + sqrt(3)/6, gamma = -(1 + sqrt(3))/8,
//            c = (0, 1, 1/2), b = (1/6, 1/6, 2/3), no embedding, order 3,
//            A = [0 0 0; 4 gamma + 2 beta, 1 - 4 gamma - 2 beta, 0; 1/2 - beta - gamma,
//                 gamma, beta]  (explicit first stage, a22 = a33 = beta),
// then SUNDIALS 6.4.1's, spelled as SUNDIALS spells them (ARKODE_ prefix), in the
// order of ARKODE_DIRKTableID: ARKODE_SDIRK_2_1_2 ... ARKODE_ESDIRK547L2SA2_7_4_5
// (NAME_stages_embeddingorder_order).
std::vector<std::string> DirkTableNames();
// Every inner table arkode-mri accepts: ErkTableNames(), then DirkTableNames().
std::vector<std::string> InnerTableNames();
// True when `name` (with or without the ARKODE_ prefix) is one of DirkTableNames.
bool IsDirkTableName(const std::string& name);
// The table's name as listed in InnerTableNames (prefix restored); an unknown name
// throws InputError naming `field` and listing InnerTableNames.
std::string CanonicalInnerTableName(const std::string& field, const std::string& name);
// An inner table by name (ERK or DIRK), as CanonicalInnerTableName accepts it.
ButcherTablePtr LoadInnerTable(const std::string& field, const std::string& name);

// Newton tolerances for a fixed step H of a method of order q, as ark_kpr_mri.c
// chooses them (its solve types 2, 4, 7-9): the Newton error is kept below the local
// error H^q, but not below what round-off allows:
//   q <= 3: rtol = max(H^q, 1e-10), atol = 1e-11
//   q >= 4: rtol = max(H^q, 1e-14), atol = 1e-14
struct NewtonTolerances {
  double rtol = 0.0, atol = 0.0;
};
NewtonTolerances DefaultNewtonTolerances(double H, int order);

}  // namespace quadmr::sunwrap
