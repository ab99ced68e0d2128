#pragma once
// The registry-level check of a model's additive splits (SPEC 1.4, issue 28;
// core/additive_split.h): what the contract tests and CheckModel run on every model.

#include <string>
#include <vector>

#include "simulation/registry.h"

namespace quadmr {

// Checks the additive splits of registered model `model`, at every scenario:
//   - the built system's splits (OdeSystem::additive_splits) are those the entry
//     lists (ModelInfo::splits), by name;
//   - fS + fF = f (CheckAdditiveSplitAt: to round-off) at the scenario's initial state
//     at t0 and at a state off it (entry i moved by 0.05 sin(1.7 i + 0.3)) at t0 and
//     at the middle of the span; and dfF/dy against central differences of fF where
//     the split supplies it.
// Returns one line per failure; empty when every check holds (and for a model
// without splits).  Throws InputError for an unknown model.
std::vector<std::string> CheckAdditiveSplits(const Registry& registry, const std::string& model);

}  // namespace quadmr
