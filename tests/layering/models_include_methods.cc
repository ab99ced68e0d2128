// Deliberately wrong: a model includes an integrator header.  models/ sits beside
// methods/, not above it, so this must not compile (tests/CMakeLists.txt, Layering.*).
#include "methods/integrator.h"
#include "models/quadrotor.h"
