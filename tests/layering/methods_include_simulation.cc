// Deliberately wrong: an integrator reaches up into the layer that joins models and
// methods.  Must not compile.
#include "methods/integrator.h"
#include "simulation/problem.h"
