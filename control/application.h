#pragma once
// The control application's entry point from C++ (SPEC 5, issue 35): one experiment -
// one setting (a vehicle model, a predictor, the sensor, the mission, the loops) over
// a number of seeds - run and written.  `quadmr control` (cli/) and Python's
// quadmr.control() read their settings into a ControlRunOptions
// (control/control_table.h ParseControlRun) and call these; `quadmr study control`
// runs many settings through the same RunSettings and writes the same runs.csv.
//
//   ControlRunOptions o;                       // the paper's experiment, no predictor
//   SelectPredictor(o.setting.options, "replay");     // control/predictor_registry.h
//   o.setting.options.vehicle_model = "quadrotor-rotors";  // control/vehicle_model.h
//   o.seeds = 4;
//   const ControlRun run = RunControl(o);       // validates first (InputError)
//   WriteControlRun(run, "results/control-run");  // runs.csv, error_x.csv, summary.json

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/experiment.h"
#include "control/settings.h"

namespace quadmr::control {

struct ControlRunOptions {
  // The experiment; setting.name names it in runs.csv (default: the predictor's name).
  Setting setting;
  int seeds = 6;       // runs, on seeds first_seed, first_seed + 1, ...
  int first_seed = 0;
  int threads = 1;     // shared by the ranks of one machine under mpirun (SPEC 6.4)
  // What summary.json records of the settings (the CLI and Python put every value read).
  nlohmann::json settings_json = nlohmann::json::object();
};

struct ControlRun {
  Setting setting;
  int first_seed = 0;
  std::vector<ExperimentResult> runs;  // seed first_seed + k; the first records e_x(t)
  nlohmann::json settings_json;
  // Over the runs that did not fail (status ok or held): the mean RMSE and IAE per axis
  // (x, y, z, psi; NaN when every run failed), and how many failed.
  std::array<double, 4> rmse_mean{}, iae_mean{};
  int failed = 0;
  nlohmann::json Summary() const;  // what summary.json holds
};

// Validates the options (InputError naming the field, prefix "control."), then runs
// every seed (RunSettings: threads, and MPI ranks under mpirun).
ControlRun RunControl(const ControlRunOptions& options);
// DIR/runs.csv (the study's columns), DIR/error_x.csv (e_x(t) of the first seed) and
// DIR/summary.json (ControlRun::Summary), each written whole or not at all.
void WriteControlRun(const ControlRun& run, const std::filesystem::path& dir);

// The study's files, shared with it: runs.csv (setting, seed, rmse_x, iae_x, ..., the
// predictor's measures) and error_x.csv (setting, t, e_x of each setting's first seed).
void WriteRunsCsv(const std::filesystem::path& path, const std::vector<Setting>& settings,
                  const std::vector<std::vector<ExperimentResult>>& results, int first_seed);
void WriteErrorTraces(const std::filesystem::path& path, const std::vector<Setting>& settings,
                      const std::vector<std::vector<ExperimentResult>>& results);

}  // namespace quadmr::control
