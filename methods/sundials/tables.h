#pragma once
// Butcher tables and MRI couplings by name: SUNDIALS 6.4.1's explicit tables, spelled
// as SUNDIALS spells them (ARKODE_ prefix), then the two built by hand as
// ark_kpr_mri.c builds them:
//   rk3  Kutta's third-order method, c = (0, 1/2, 1), a21 = 1/2, a31 = -1, a32 = 2,
//        b = (1/6, 2/3, 1/6), embedding d = (0, 1, 0) of order 2 (the example's "ERK-3-3");
//   rk4  the classic fourth-order method, c = (0, 1/2, 1/2, 1), b = (1/6, 1/3, 1/3, 1/6),
//        no embedding (the example's "ERK-4-4").

#include <string>
#include <vector>

#include "methods/sundials/holders.h"

namespace quadmr::sunwrap {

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

}  // namespace quadmr::sunwrap
