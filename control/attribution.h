#pragma once
// summary.json `attribution` (issue 22 item 4): is the control gain the multirate
// integrator's?  Three questions, each answered from the runs on the test seeds with
// SPEC 3's tie rule (a difference whose 95 % interval contains 0 is a tie, not a win):
//   integrators  in every cell that ran every predictor (the predictors and scatter
//                families): the RMSE reduction against no-model of rk4 and euler in
//                place of mr-euler-forward (same model, inputs, step), the gap in
//                percentage points, and rk4 / euler against mr-euler-forward directly
//                (Welch on the two best settings): lower, tie or higher;
//   kinematic    the share of mr-euler-forward's reduction that the model-free
//                extrapolation keeps, over the cells where mr-euler-forward lowers the
//                RMSE (verdict `lower`), and kinematic against mr-euler-forward directly;
//   pd           a PD outer loop without any model against the P loop with the paper's
//                predictor at its best Delta t_m: the paper's experiment (controller=pd
//                against the paper's sweep, 30 seeds by default) and every predictors
//                cell that ran both loops.
// Every comparison keeps the one sign convention (summary.h kReductionConvention):
// `reduction_percent` > 0 means the second-named side has the lower error.

#include <nlohmann/json.hpp>
#include <vector>

#include "control/experiment.h"
#include "control/settings.h"

namespace quadmr::control {

// `summary`: BuildSummary's result without `attribution` (its groups and best setting).
nlohmann::json Attribution(const std::vector<Setting>& settings,
                           const std::vector<std::vector<ExperimentResult>>& results,
                           const nlohmann::json& summary, int first_seed);

}  // namespace quadmr::control
