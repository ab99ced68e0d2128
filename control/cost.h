#pragma once
// What each predictor costs the onboard computer, and the multirate predictor's saving
// against rk4 at equal prediction error (issue 13, SPEC 3's rule applied to the
// predictor): control/predictor_cost.csv and summary.json `predictor_cost`.
//
// One row per cost setting (ControlStudySettings::CostSettings), over its seeds; `sweep`
// is "latency" (every predictor at each latency), "noise-free" (every predictor at the
// cost latency with the sensor's noise off) or "H" (the step sweep):
//   tick_us_median  median over the runs of each run's median predictor call per tick
//   tick_us_mean    the least disturbed run's mean call (measurement ticks included,
//                   the slowest 1 % of ticks left out): the minimum over the runs, as
//                   the benchmarks take the minimum of repetitions on a shared machine
//   tick_share      tick_us_mean / (dt_c in us): the share of the control period it takes
//   rhs_per_tick    RHS component evaluations per tick (machine independent)
//   prediction_error   RMS |estimate - true state| in position at the ticks (m), mean
//   prediction_error_v the same in velocity (m/s)
//   integration_error  RMS |estimate - rk4 shadow at reference_H| (m): the integrator's
//                      own error, which the H sweep is about
//
// Equal error (SPEC 3): at mr-euler-forward's point H = predictor_H, its error e* and
// cost c*; rk4's cost at e* is interpolated on rk4's H sweep (log cost linear in log
// error between consecutive steps H whose errors bracket e*, the cheapest crossing if
// the curve crosses e* more than once);
// saving = 1 - c* / c_rk4(e*).  When no segment brackets e*, rk4 is more (or less)
// accurate at every H tried and the saving is a bound: `kind` says which.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/experiment.h"
#include "control/settings.h"

namespace quadmr::control {

struct CostRow {
  std::string setting, predictor, sweep;  // sweep: "latency", "noise-free" or "H"
  double H = 0, latency = 0, dt_m = 0;
  int runs = 0;
  double tick_us_median = 0, tick_us_mean = 0, tick_share = 0, rhs_per_tick = 0;
  double prediction_error = 0, prediction_error_v = 0, integration_error = 0;
};

std::vector<CostRow> CostRows(const std::vector<Setting>& settings,
                              const std::vector<std::vector<ExperimentResult>>& results);

// One point of a cost-against-error curve.
struct CostPoint {
  double error = 0, cost = 0;
};
// The cost of `curve` at `error` as described above, with `kind` one of "interpolated",
// "at_most" (every point more accurate: the cheapest point's cost, an upper bound) or
// "at_least" (every point less accurate: the dearest point's cost, a lower bound).
struct EqualError {
  double cost = 0;
  std::string kind;
};
// `curve` in the order of its parameter (the step H).
EqualError CostAtError(const std::vector<CostPoint>& curve, double error);

// summary.json `predictor_cost`: the equal-step and equal-error savings of
// mr-euler-forward against rk4 (and euler) in both errors and both costs.
nlohmann::json CostSummary(const std::vector<CostRow>& rows, double predictor_H, double dt_c);

}  // namespace quadmr::control
