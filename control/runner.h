#pragma once
// Runs every (setting, seed) of a list of settings on a few threads, and under mpirun
// over the ranks (SPEC 6.4).  Each run owns its vehicle, sensor, generator and
// predictor, so the results do not depend on the number of threads, of ranks, or the
// order in which the runs are picked up.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "control/experiment.h"
#include "control/settings.h"

namespace quadmr::control {

// results[i][k]: setting i, seed first_seed + k, k < settings[i].seeds (or `seeds` where
// that is 0); the first seed also records e_x(t).  `threads`: the application's thread
// count, shared by the ranks of one machine.  `tick(done, total)` after each run of
// this rank (from one thread at a time); may be empty.
std::vector<std::vector<ExperimentResult>> RunSettings(
    const std::vector<Setting>& settings, int seeds, int first_seed, int threads,
    const std::function<void(std::int64_t, std::int64_t)>& tick = {});

}  // namespace quadmr::control
