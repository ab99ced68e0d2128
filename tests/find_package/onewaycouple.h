#pragma once
// The onewaycouple part of the consumer (onewaycouple.cc): registers the model in
// `registry` and checks it; false (with a message on stderr) on the first failure.
#include "simulation/registry.h"

bool CheckOneWayCouple(quadmr::Registry& registry);
