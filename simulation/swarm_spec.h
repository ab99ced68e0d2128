#pragma once
// The swarm's configuration without its Problem, for a swarm built in parts: the
// distributed swarm (SPEC 6.4, distributed/), where each rank holds only its block and
// nothing builds the whole problem, its state names or its whole initial state.

#include <string>
#include <vector>

#include "models/swarm.h"
#include "simulation/config.h"
#include "simulation/registry.h"

namespace quadmr {

// BuildProblem's spec before the model's state names and initial state (both left
// empty).
ProblemSpec ResolveProblemSpec(const Registry& registry, const Config& config);
// The swarm's parameters (SPEC 1.7, 1.8) of a resolved spec of model swarm (InputError
// on bad ones), as the model's factory builds the Swarm from.
SwarmParams SwarmParamsFromSpec(const ProblemSpec& spec);
// The swarm's summary of SPEC 1.7: its columns, and whether simulate writes it by
// default (above 16 vehicles).
std::vector<std::string> SwarmSummaryColumns();
bool SwarmSummaryByDefault(int vehicles);

}  // namespace quadmr
