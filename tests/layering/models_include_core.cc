// The control for Layering.UpwardIncludeFailsTheBuild: the same library, the same
// model header, and only a header of a layer below; this one compiles.
#include "core/errors.h"
#include "models/quadrotor.h"
