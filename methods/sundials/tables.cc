#include "methods/sundials/tables.h"

#include <algorithm>
#include <arkode/arkode_butcher_erk.h>

#include "core/errors.h"
#include "methods/sundials/flags.h"

namespace quadmr::sunwrap {

namespace {

constexpr const char* kPrefix = "ARKODE_";

// `name` as listed in `valid`, accepting it with or without the ARKODE_ prefix;
// empty when unknown.
std::string Canonical(const std::string& name, const std::vector<std::string>& valid) {
  for (const auto& candidate : {name, kPrefix + name})
    if (std::find(valid.begin(), valid.end(), candidate) != valid.end()) return candidate;
  return {};
}

// Canonical, or InputError naming `field` and listing the valid names.
std::string RequireKnown(const std::string& field, const std::string& name,
                         const std::vector<std::string>& valid) {
  std::string canonical = Canonical(name, valid);
  if (canonical.empty())
    throw InputError(UnknownChoiceMessage(field, name, valid) + "; the ARKODE_ prefix is optional");
  return canonical;
}

// Kutta's third-order method with its order-2 embedding, and the classic RK4, as
// ark_kpr_mri.c builds them (its "ERK-3-3" and "ERK-4-4").
ButcherTablePtr MakeKutta3() {
  realtype c[3] = {0.0, 0.5, 1.0};
  realtype A[9] = {0.0,  0.0, 0.0,  //
                   0.5,  0.0, 0.0,  //
                   -1.0, 2.0, 0.0};
  realtype b[3] = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  realtype d[3] = {0.0, 1.0, 0.0};
  return ButcherTablePtr(
      CheckCreated(ARKodeButcherTable_Create(3, 3, 2, c, A, b, d), "ARKodeButcherTable_Create"));
}
ButcherTablePtr MakeClassicRk4() {
  realtype c[4] = {0.0, 0.5, 0.5, 1.0};
  realtype A[16] = {0.0, 0.0, 0.0, 0.0,  //
                    0.5, 0.0, 0.0, 0.0,  //
                    0.0, 0.5, 0.0, 0.0,  //
                    0.0, 0.0, 1.0, 0.0};
  realtype b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  return ButcherTablePtr(CheckCreated(ARKodeButcherTable_Create(4, 4, 0, c, A, b, nullptr),
                                      "ARKodeButcherTable_Create"));
}

}  // namespace

std::vector<std::string> ErkTableNames() {
  return {"rk3",
          "rk4",
          "ARKODE_HEUN_EULER_2_1_2",
          "ARKODE_BOGACKI_SHAMPINE_4_2_3",
          "ARKODE_ARK324L2SA_ERK_4_2_3",
          "ARKODE_ZONNEVELD_5_3_4",
          "ARKODE_ARK436L2SA_ERK_6_3_4",
          "ARKODE_SAYFY_ABURUB_6_3_4",
          "ARKODE_CASH_KARP_6_4_5",
          "ARKODE_FEHLBERG_6_4_5",
          "ARKODE_DORMAND_PRINCE_7_4_5",
          "ARKODE_ARK548L2SA_ERK_8_4_5",
          "ARKODE_VERNER_8_5_6",
          "ARKODE_FEHLBERG_13_7_8",
          "ARKODE_KNOTH_WOLKE_3_3",
          "ARKODE_ARK437L2SA_ERK_7_3_4",
          "ARKODE_ARK548L2SAb_ERK_8_4_5"};
}

std::string CanonicalErkTableName(const std::string& name) {
  const std::string c = Canonical(name, ErkTableNames());
  return c.empty() ? name : c;
}

ButcherTablePtr LoadErkTable(const std::string& field, const std::string& name) {
  const std::string canonical = RequireKnown(field, name, ErkTableNames());
  if (canonical == "rk3") return MakeKutta3();
  if (canonical == "rk4") return MakeClassicRk4();
  return ButcherTablePtr(CheckCreated(ARKodeButcherTable_LoadERKByName(canonical.c_str()),
                                      "ARKodeButcherTable_LoadERKByName"));
}

std::vector<std::string> MriCouplingNames() {
  return {"ARKODE_MIS_KW3",         "ARKODE_MRI_GARK_ERK33a",    "ARKODE_MRI_GARK_ERK45a",
          "ARKODE_MRI_GARK_IRK21a", "ARKODE_MRI_GARK_ESDIRK34a", "ARKODE_MRI_GARK_ESDIRK46a",
          "ARKODE_IMEX_MRI_GARK3a", "ARKODE_IMEX_MRI_GARK3b",    "ARKODE_IMEX_MRI_GARK4"};
}

std::string CanonicalMriCouplingName(const std::string& name) {
  const std::string c = Canonical(name, MriCouplingNames());
  return c.empty() ? name : c;
}

CouplingPtr LoadMriCoupling(const std::string& field, const std::string& name) {
  const std::string canonical = RequireKnown(field, name, MriCouplingNames());
  return CouplingPtr(CheckCreated(MRIStepCoupling_LoadTableByName(canonical.c_str()),
                                  "MRIStepCoupling_LoadTableByName"));
}

}  // namespace quadmr::sunwrap
