#pragma once
// Scenario `step`'s constant reference (SPEC 1.3): s_r = (1, 1, 1), psi_r = 0.5 rad,
// for tests that build a model directly rather than through the registry.

#include "models/quadrotor.h"

namespace quadmr::testing {

inline Reference StepReference() {
  Reference ref;
  ref.x = 1;
  ref.y = 1;
  ref.z = 1;
  ref.psi = 0.5;
  return ref;
}

}  // namespace quadmr::testing
