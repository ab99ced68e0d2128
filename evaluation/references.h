#pragma once
// The references of SPEC 3.

#include "simulation/problem.h"

namespace quadmr {

// References of SPEC 3 on an output grid: `paper` = RK4 at h = 0.001 on the grid
// (grid dt must be a multiple of 0.001), `exact` = CVODE BDF at rtol = atol = 1e-12
// (its Newton systems through KLU when the model writes a sparse Jacobian).
RunResult PaperReference(const Problem& problem, double output_dt);
RunResult ExactReference(const Problem& problem, double output_dt);

}  // namespace quadmr
