#pragma once
// The ark_kpr_mri problem as the SUNDIALS tests set it up: the example's defaults, the
// split fast = {v}, an arkode-mri options builder and the InputError a set-up throws.

#include <string>

#include "core/errors.h"
#include "methods/integrator_registry.h"
#include "models/verification.h"

namespace quadmr::kpr_setup {

// kpr with the example's defaults; fast = {v}.
inline const KprSystem& Kpr() {
  static const KprSystem kpr{KprParams{}};
  return kpr;
}
inline Partition KprSplit() { return Partition{"split", 2, Bit(1)}; }

// arkode-mri with a coupling, macro step H and m inner steps (and, when given, an
// inner table by name).
inline IntegratorOptions Mri(const std::string& coupling, double H, int m,
                             const std::string& inner_table = "") {
  IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = coupling;
  o.H = H;
  o.m = m;
  if (!inner_table.empty()) o.inner_table = inner_table;
  return o;
}

// The message of the InputError that setting the integrator up on kpr throws, or
// "(no error)".
inline std::string InputErrorOf(const IntegratorOptions& o) {
  try {
    MakeIntegrator<2>(o, Kpr(), KprSplit());
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace quadmr::kpr_setup
