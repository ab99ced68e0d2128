#pragma once
// The settings of the control application: the base experiment and the list of named
// settings it runs (SPEC 5, 6.3, issue 7), as `quadmr study control` reads them from
// the [control] table (control/control_table.h).
//
// Setting names (runs.csv `setting`):
//   the paper's sweep:        no-model, dt_m=0.05, ..., dt_m=0.30 (the paper's predictor)
//   beyond the paper, "<family>=<value>/<predictor>" with <predictor> one of no-model,
//   dt_m=<s>, predictor=replay:
//     predictor=replay                 the replay predictor on the paper's experiment
//     sweep=wide/dt_m=<s>              the paper's predictor at Delta t_m beyond 0.30 s
//     latency=<s>/...   rate=<Hz>/...  sensor latency and rate sweeps
//     mission=square/... mission=figure-eight/...
//     controller=pd/... controller=pd-filtered/...   PD outer loop (raw / low-passed derivative)
//     derivative=filtered/...          P loop, low-passed velocities into the predictors
//     vehicle=tilt/... vehicle=tilt-pd/...           the AR.Drone tilt-fraction interface
//     eq4=dt_m/dt_m=<s>                eq. (4) inputs held over the whole Delta t_m
//     mismatch=<airframe>/...          the vehicle flies another airframe than the
//                                      predictors' nominal one
//   issue 13, what the multirate model itself contributes:
//     predictors=<mission>:<loop>:<latency>/<variant>  every predictor at a sensor latency
//                                      (0 s: any gain is phase lead), mission and outer
//                                      loop (p or pd); <variant> one of
//       no-model, dt_m=<s> (the paper's, mr-euler-forward), rk4/dt_m=<s>,
//       euler/dt_m=<s> (the same prediction single-rate), kinematic/dt_m=<s> (the
//       measured position moved on with the measured velocity, no model), predictor=replay
//     scatter=step/<variant>           the same variants with the start, the step and the
//                                      vehicle's initial offset drawn from the seed
//   not in runs.csv: the cost runs (predictor_cost.csv): every predictor at H = 0.005 s
//   and each latency, every predictor at cost_latency with the sensor's noise off
//   (cost:noise=0), and the model predictors over a sweep of H at one latency.

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "simulation/config.h"
#include "simulation/registry.h"
#include "control/experiment.h"

namespace quadmr::control {

struct Setting {
  std::string name;
  std::string group;  // "" for the paper's sweep, else "<family>=<value>"
  ExperimentOptions options;
  // What a predictors / scatter cell is (mission, loop, latency); empty elsewhere.
  nlohmann::json tags = nlohmann::json::object();
  int seeds = 0;  // runs of this setting; 0: the study's `seeds`
};

// The predictor of a setting as summary.json and predictor_cost.csv name it: none,
// mr-euler-forward, rk4, euler, kinematic, replay.
std::string PredictorLabel(const ExperimentOptions& o);

struct ControlStudySettings {
  int seeds = 30;
  int first_seed = 0;
  int threads = 2;
  ExperimentOptions base;           // the paper's experiment (no predictor)
  double extras_trace_dt = 0.05;    // s, e_x(t) spacing of the settings beyond the paper
  OuterLoopGains pd_gains;          // the loop used by the PD settings
  std::vector<double> dt_m;         // s
  std::vector<double> wide_dt_m;    // s, the paper's predictor beyond the paper's sweep
  std::vector<std::string> extras;  // families beyond the paper to run
  std::vector<double> latencies, rates;
  std::vector<std::string> missions;
  // The predictors family (issue 13): its Delta t_m grid, latencies, missions, loops.
  std::vector<double> predictor_dt_m, predictor_latencies;
  std::vector<std::string> predictor_missions, predictor_loops;
  // Runs per setting of the predictors family (its 20 cells x 30 settings are most of
  // the study, so fewer than `seeds`; common random numbers keep its intervals narrow).
  // 20 (10 select + 10 test) by default, 6 in --quick; the page states the counts.
  int predictor_seeds = 20;
  // The cost runs: seeds per point, the H sweep, the latency of the sweep.
  int cost_seeds = 6;
  std::vector<double> cost_H;
  double cost_latency = 0.1;
  double reference_H = 0.0005;  // s, rk4 step of the shadow that gives the integration error
  ScatterOptions scatter;       // the ranges of the scatter family (enabled there only)
  // Vehicle airframes (registry names) flown against the nominal predictors.
  std::vector<std::pair<std::string, Airframe>> mismatches;
  nlohmann::json table_values;  // every [control] value read, given or default
  // Why the vehicle is not the config's model (empty when it is): a model the control
  // application has no onboard vehicle for (control/vehicle_model.h) is not flown.
  std::string vehicle_note;

  std::vector<Setting> MainSettings() const;
  std::vector<Setting> ExtraSettings() const;
  std::vector<Setting> CostSettings() const;  // empty unless `cost` is among the extras
  nlohmann::json ToJson() const;              // resolved settings for meta.json
};

// The families beyond the paper (ControlStudySettings::extras), in run order.
const std::vector<std::string>& ExtraFamilies();

// A [control] field's name in messages: "control.<key>".  (Read by the study,
// control/control_table.h; checked here too, where a family resolves a name.)
inline constexpr const char* kControlPrefix = "control.";
std::string ControlField(const std::string& key);

// "dt_m=0.15": at least two decimals (dt_m=0.10), more when needed (dt_m=0.125).
std::string DtmName(double dt_m);
// The shortest exact decimal of a sweep value ("0.2", "15").
std::string ValueName(double v);

}  // namespace quadmr::control
