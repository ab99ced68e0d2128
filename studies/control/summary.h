#pragma once
// summary.json of the control study (SPEC 6.3): the best Delta t_m of the paper's sweep
// (lowest mean RMSE of e_x) and Welch's one-sided test of it against no-model, for RMSE
// and IAE; per setting, mean and standard deviation of every metric; per group of the
// settings beyond the paper, the same comparison against the group's own no-model.
// Only runs with status `ok` enter the statistics (the others are counted).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "studies/control/experiment.h"
#include "studies/control/settings.h"
#include "studies/control/statistics.h"

namespace quadmr::control {

// The RMSE (iae = false) or IAE of axis `axis` (0 = x) over the runs with status ok.
std::vector<double> OkValues(const std::vector<ExperimentResult>& runs, bool iae, int axis = 0);

nlohmann::json ComparisonJson(const WelchComparison& c);

// settings[i] ran results[i]; the paper's sweep is the settings with an empty group.
nlohmann::json BuildSummary(const std::vector<Setting>& settings,
                            const std::vector<std::vector<ExperimentResult>>& results);

}  // namespace quadmr::control
