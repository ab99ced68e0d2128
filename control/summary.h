#pragma once
// summary.json of the control study (SPEC 5, 6.3, issue 13).
//
// Selection and test seeds: the first half of the seeds (selection_seeds) choose every
// "best" setting (lowest mean RMSE of e_x over a sweep of Delta t_m); every comparison
// is then made on the other half (test_seeds) only, so the best setting's gain is not
// the maximum of many noisy means.  The two lists are disjoint and recorded.
//
// Keys: best_setting (the paper's sweep), comparison.rmse / comparison.iae (Welch,
// one-sided, best against no-model, with diff_mean and its 95 % interval), best_at_edge
// and best_edge ("lower", "upper" or "") and, when the family `sweep` ran, wide_sweep (the best
// over the paper's sweep and the wider one); paper_setting_comparison (dt_m=0.15, the paper's best,
// on the test seeds); per setting, mean and standard deviation of every metric over all seeds; per
// group of the settings beyond the paper, the same comparisons against the group's own
// no-model and, per predictor (mr-euler-forward, rk4, euler, kinematic, replay), its
// best Delta t_m and comparison, and `phase_lead` true where the latency is 0 (no
// delay to compensate: a gain there is added damping, not prediction), those cells
// again in the top-level `phase_lead` list.
// `plateau` (main sweep, wide_sweep, each group's paper predictor): the Delta t_m the test
// seeds cannot tell from the best (Plateau in summary.cc).  `attribution` (attribution.h):
// what of the gain is the multirate integrator's.
// Only runs with status `ok` enter the statistics (the others are counted).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/experiment.h"
#include "control/settings.h"
#include "control/statistics.h"

namespace quadmr::control {

// Run indices (seed - first_seed) of the two halves: selection the first floor(n/2),
// test the rest.
struct SeedSplit {
  std::vector<size_t> selection, test;
};
SeedSplit SplitSeeds(int seeds);

// The RMSE (iae = false) or IAE of axis `axis` (0 = x) over the runs with status ok,
// among the runs `subset` (all when null).
std::vector<double> OkValues(const std::vector<ExperimentResult>& runs, bool iae, int axis = 0,
                             const std::vector<size_t>* subset = nullptr);

// The one sign convention of every comparison (summary.json `convention`, and the page's):
// reduction_percent = 100 (without_mean - with_mean) / without_mean, positive = a lower
// error with the `with` side, its 95 % interval reduction_ci95_low .. reduction_ci95_high
// (Welch's interval of diff_mean over the without mean).  diff_mean = with_mean -
// without_mean keeps its own sign (negative = lower), as SPEC 6.3 names it;
// improvement_percent equals reduction_percent.
inline constexpr const char* kReductionConvention =
    "reduction_percent = 100 (without_mean - with_mean) / without_mean: positive = lower "
    "error with the `with` side (the predictor, or the setting named); reduction_ci95_low .. "
    "reduction_ci95_high its 95 % interval (Welch's interval of diff_mean over without_mean); "
    "improvement_percent is the same number; diff_mean = with_mean - without_mean (negative = "
    "lower); p one-sided (H1: with lower), p_two_sided for ties";

// The rmse and iae comparisons (Welch, one-sided, and paired by seed) of `with` against
// `without` on the runs `test`.
nlohmann::json CompareRuns(const std::vector<ExperimentResult>& without,
                           const std::vector<ExperimentResult>& with,
                           const std::vector<size_t>& test);

// The comparison's numbers, p_text (FormatP) and a verdict read from the 95 % interval
// of mean_with - mean_without: "lower" (interval below 0), "higher" (above) or "tie".
nlohmann::json ComparisonJson(const WelchComparison& c);

// settings[i] ran results[i] (seed first_seed + k for results[i][k]); the paper's sweep
// is the settings with an empty group.
nlohmann::json BuildSummary(const std::vector<Setting>& settings,
                            const std::vector<std::vector<ExperimentResult>>& results,
                            int first_seed);

}  // namespace quadmr::control

namespace quadmr::control {

// The settings that extend a sweep whose best (on the selection seeds) is its largest
// Delta t_m: for every group beyond the paper and every predictor with a Delta t_m, the
// best setting again at each value of `wider` above the sweep's largest, named as its
// sweep is (so the summary then reads the wider sweep as one).  `after[i]` is the index
// of the setting the i-th new one belongs after (the last of its group).
struct Widening {
  std::vector<Setting> settings;
  std::vector<size_t> after;
};
Widening WiderSweeps(const std::vector<Setting>& settings,
                     const std::vector<std::vector<ExperimentResult>>& results,
                     const std::vector<double>& wider);

}  // namespace quadmr::control
