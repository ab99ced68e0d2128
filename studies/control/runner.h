#pragma once
// Runs every (setting, seed) of a list of settings on a few threads.  Each run owns its
// vehicle, sensor, generator and predictor, so the results do not depend on the number
// of threads or the order in which the runs are picked up.

#include <string>
#include <vector>

#include "studies/control/experiment.h"
#include "studies/control/settings.h"
#include "studies/study_common.h"

namespace quadmr::control {

// results[i][k]: setting i, seed first_seed + k, k < settings[i].seeds (or `seeds` where
// that is 0); the first seed also records e_x(t).
std::vector<std::vector<ExperimentResult>> RunSettings(const std::vector<Setting>& settings,
                                                       int seeds, int first_seed, int threads,
                                                       Progress& progress);

}  // namespace quadmr::control
