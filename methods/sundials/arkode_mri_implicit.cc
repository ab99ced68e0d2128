#include "methods/sundials/arkode_mri_implicit.h"

#include <algorithm>
#include <arkode/arkode_butcher_dirk.h>
#include <cmath>

#include "core/errors.h"

namespace quadmr::sunwrap {

std::vector<std::string> DirkTableNames() {
  return {"esdirk3",
          "ARKODE_SDIRK_2_1_2",           "ARKODE_BILLINGTON_3_3_2",
          "ARKODE_TRBDF2_3_3_2",          "ARKODE_KVAERNO_4_2_3",
          "ARKODE_ARK324L2SA_DIRK_4_2_3", "ARKODE_CASH_5_2_4",
          "ARKODE_CASH_5_3_4",            "ARKODE_SDIRK_5_3_4",
          "ARKODE_KVAERNO_5_3_4",         "ARKODE_ARK436L2SA_DIRK_6_3_4",
          "ARKODE_KVAERNO_7_4_5",         "ARKODE_ARK548L2SA_DIRK_8_4_5",
          "ARKODE_ARK437L2SA_DIRK_7_3_4", "ARKODE_ARK548L2SAb_DIRK_8_4_5",
          "ARKODE_ESDIRK324L2SA_4_2_3",   "ARKODE_ESDIRK325L2SA_5_2_3",
          "ARKODE_ESDIRK32I5L2SA_5_2_3",  "ARKODE_ESDIRK436L2SA_6_3_4",
          "ARKODE_ESDIRK43I6L2SA_6_3_4",  "ARKODE_QESDIRK436L2SA_6_3_4",
          "ARKODE_ESDIRK437L2SA_7_3_4",   "ARKODE_ESDIRK547L2SA_7_4_5",
          "ARKODE_ESDIRK547L2SA2_7_4_5"};
}

std::vector<std::string> InnerTableNames() {
  std::vector<std::string> names = ErkTableNames();
  for (auto& name : DirkTableNames()) names.push_back(std::move(name));
  return names;
}

namespace {
// `name` as listed in `valid`, with or without the ARKODE_ prefix; empty when unknown.
std::string Listed(const std::string& name, const std::vector<std::string>& valid) {
  for (const auto& candidate : {name, "ARKODE_" + name})
    if (std::find(valid.begin(), valid.end(), candidate) != valid.end()) return candidate;
  return {};
}

// ark_kpr_mri.c's ESDIRK-3-3 (solve type 2), entry by entry as the example sets it.
ButcherTablePtr MakeExampleEsdirk3() {
  const realtype beta = std::sqrt(3.0) / 6.0 + 0.5;
  const realtype gamma = -(std::sqrt(3.0) + 1.0) / 8.0;
  realtype c[3] = {0.0, 1.0, 0.5};
  realtype A[9] = {0.0, 0.0, 0.0,  //
                   4.0 * gamma + 2.0 * beta, 1.0 - 4.0 * gamma - 2.0 * beta, 0.0,  //
                   0.5 - beta - gamma, gamma, beta};
  realtype b[3] = {1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0};
  return ButcherTablePtr(CheckCreated(ARKodeButcherTable_Create(3, 3, 0, c, A, b, nullptr),
                                      "ARKodeButcherTable_Create"));
}
}  // namespace

bool IsDirkTableName(const std::string& name) { return !Listed(name, DirkTableNames()).empty(); }

std::string CanonicalInnerTableName(const std::string& field, const std::string& name) {
  const std::vector<std::string> valid = InnerTableNames();
  std::string canonical = Listed(name, valid);
  if (canonical.empty())
    throw InputError(UnknownChoiceMessage(field, name, valid) + "; the ARKODE_ prefix is optional");
  return canonical;
}

ButcherTablePtr LoadInnerTable(const std::string& field, const std::string& name) {
  const std::string canonical = CanonicalInnerTableName(field, name);
  if (!IsDirkTableName(canonical)) return LoadErkTable(field, canonical);
  if (canonical == "esdirk3") return MakeExampleEsdirk3();
  return ButcherTablePtr(CheckCreated(ARKodeButcherTable_LoadDIRKByName(canonical.c_str()),
                                      "ARKodeButcherTable_LoadDIRKByName"));
}

NewtonTolerances DefaultNewtonTolerances(double H, int order) {
  const bool fourth = order >= 4;
  return {std::max(std::pow(H, order), fourth ? 1e-14 : 1e-10), fourth ? 1e-14 : 1e-11};
}

}  // namespace quadmr::sunwrap
