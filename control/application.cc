#include "control/application.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/errors.h"
#include "output/csv.h"
#include "output/result_file.h"
#include "parallel/ranks.h"
#include "control/predictor_registry.h"
#include "control/runner.h"

namespace quadmr::control {

nlohmann::json ControlRun::Summary() const {
  nlohmann::json means = nlohmann::json::object();
  for (size_t a = 0; a < kErrorAxes.size(); ++a) {
    // (NaN, when every run failed, is written as null.)
    means[std::string("rmse_") + kErrorAxes[a]] = rmse_mean[a];
    means[std::string("iae_") + kErrorAxes[a]] = iae_mean[a];
  }
  nlohmann::json statuses = nlohmann::json::object();
  for (const auto& r : runs) statuses[r.status] = statuses.value(r.status, 0) + 1;
  return {{"setting", setting.name},
          {"model", setting.options.vehicle_model},
          {"predictor", PredictorLabel(setting.options)},
          {"runs", runs.size()},
          {"first_seed", first_seed},
          {"failed", failed},
          {"statuses", statuses},
          {"mean", means},
          {"settings", settings_json}};
}

ControlRun RunControl(const ControlRunOptions& options) {
  if (options.seeds < 1)
    throw InputError(fmt::format("{}seeds: must be >= 1 (got {})", kControlPrefix, options.seeds));
  if (options.first_seed < 0)
    throw InputError(fmt::format("{}first_seed: must be >= 0 (got {})", kControlPrefix,
                                 options.first_seed));
  if (options.threads < 1)
    throw InputError(fmt::format("{}threads: must be >= 1 (got {})", kControlPrefix, options.threads));
  ValidateExperimentOptions(options.setting.options, kControlPrefix);
  ControlRun run;
  run.setting = options.setting;
  run.setting.seeds = options.seeds;
  if (run.setting.name.empty()) run.setting.name = PredictorLabel(run.setting.options);
  run.first_seed = options.first_seed;
  run.settings_json = options.settings_json;
  run.runs = RunSettings({run.setting}, options.seeds, options.first_seed, options.threads).front();
  std::array<double, 4> rmse{}, iae{};
  int used = 0;
  for (const auto& r : run.runs) {
    if (r.status == "failed") {
      ++run.failed;
      continue;
    }
    ++used;
    for (size_t a = 0; a < 4; ++a) {
      rmse[a] += r.rmse[a];
      iae[a] += r.iae[a];
    }
  }
  for (size_t a = 0; a < 4; ++a) {
    run.rmse_mean[a] = used > 0 ? rmse[a] / used : std::numeric_limits<double>::quiet_NaN();
    run.iae_mean[a] = used > 0 ? iae[a] / used : std::numeric_limits<double>::quiet_NaN();
  }
  return run;
}

void WriteControlRun(const ControlRun& run, const std::filesystem::path& dir) {
  if (!parallel::IsRoot()) return;  // (every rank has the gathered results; rank 0 writes)
  std::filesystem::create_directories(dir);
  const std::vector<Setting> settings = {run.setting};
  const std::vector<std::vector<ExperimentResult>> results = {run.runs};
  WriteRunsCsv(dir / "runs.csv", settings, results, run.first_seed);
  WriteErrorTraces(dir / "error_x.csv", settings, results);
  WriteResultFile(dir / "summary.json", run.Summary().dump(2) + "\n");
}

void WriteRunsCsv(const std::filesystem::path& path, const std::vector<Setting>& settings,
                  const std::vector<std::vector<ExperimentResult>>& results, int first_seed) {
  CsvWriter csv(path, {"setting",
                       "seed",
                       "rmse_x",
                       "iae_x",
                       "rmse_y",
                       "iae_y",
                       "rmse_z",
                       "iae_z",
                       "rmse_psi",
                       "iae_psi",
                       "status",
                       "held_s",
                       "measurements",
                       "dropped",
                       "predictor_failures",
                       "reason",
                       "predictor",
                       "tick_us_median",
                       "tick_us_mean",
                       "rhs_per_tick",
                       "prediction_error",
                       "prediction_error_v"});
  for (size_t i = 0; i < settings.size(); ++i)
    for (size_t k = 0; k < results[i].size(); ++k) {
      const ExperimentResult& r = results[i][k];
      csv.Row({settings[i].name,
               static_cast<std::int64_t>(first_seed + static_cast<int>(k)),
               r.rmse[0],
               r.iae[0],
               r.rmse[1],
               r.iae[1],
               r.rmse[2],
               r.iae[2],
               r.rmse[3],
               r.iae[3],
               r.status,
               r.held_s,
               r.measurements,
               r.dropped,
               r.predictor_failures,
               r.reason,
               PredictorLabel(settings[i].options),
               r.tick_us_median,
               r.tick_us_mean,
               r.rhs_per_tick,
               r.prediction_error,
               r.prediction_error_v});
    }
}

void WriteErrorTraces(const std::filesystem::path& path, const std::vector<Setting>& settings,
                      const std::vector<std::vector<ExperimentResult>>& results) {
  CsvWriter csv(path, {"setting", "t", "e_x"});
  for (size_t i = 0; i < settings.size(); ++i) {
    const ExperimentResult& r = results[i].front();
    for (size_t n = 0; n < r.trace_t.size(); ++n)
      csv.Row({settings[i].name, r.trace_t[n], r.trace_e_x[n]});
  }
}

}  // namespace quadmr::control
