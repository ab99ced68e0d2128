// `quadmr study control` (SPEC 4.7, 5, 6.3): the paper's control application (section
// 6) run in-process, with and without the multirate predictor, over many seeds; then
// the settings beyond the paper (issue 7).  Writes
//   runs.csv     setting,seed,rmse_x,iae_x,...  one row per run (17 significant digits)
//   error_x.csv  setting,t,e_x                  e_x(t) of the first seed, every setting
//   summary.json best_setting, comparison.rmse / comparison.iae (Welch, one-sided),
//                per setting and per group statistics, computed from exactly the
//                numbers in runs.csv.
// The units live in studies/control/ (vehicle, pose sensor, measured state, outer loop,
// predictors, mission, experiment, runner, statistics, summary, settings).

#include <fmt/format.h>

#include "studies/control/runner.h"
#include "studies/control/settings.h"
#include "studies/control/summary.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

using control::ExperimentResult;
using control::Setting;

void WriteRuns(const std::filesystem::path& path, const std::vector<Setting>& settings,
               const std::vector<std::vector<ExperimentResult>>& results, int first_seed) {
  CsvWriter csv(path, {"setting", "seed", "rmse_x", "iae_x", "rmse_y", "iae_y", "rmse_z", "iae_z",
                       "rmse_psi", "iae_psi", "status", "held_s", "measurements", "dropped",
                       "predictor_failures", "reason"});
  for (size_t i = 0; i < settings.size(); ++i)
    for (size_t k = 0; k < results[i].size(); ++k) {
      const ExperimentResult& r = results[i][k];
      csv.Row({settings[i].name, static_cast<std::int64_t>(first_seed + static_cast<int>(k)),
               r.rmse[0], r.iae[0], r.rmse[1], r.iae[1], r.rmse[2], r.iae[2], r.rmse[3], r.iae[3],
               r.status, r.held_s, r.measurements, r.dropped, r.predictor_failures, r.reason});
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

}  // namespace

void RunControlStudy(StudyContext& ctx) {
  const control::ControlStudySettings s =
      control::ParseControlSettings(ctx.registry, ctx.config, ctx.quick);
  ctx.meta["resolved"] = s.ToJson();
  if (ctx.check_only) return;

  std::vector<Setting> settings = s.MainSettings();
  const size_t n_main = settings.size();
  ctx.progress.Stage("control",
                     fmt::format("the paper's sweep: {} settings x {} seeds on {} threads", n_main,
                                 s.seeds, s.threads));
  auto results = control::RunSettings(settings, s.seeds, s.first_seed, s.threads, ctx.progress);

  const std::vector<Setting> extra = s.ExtraSettings();
  if (!extra.empty()) {
    ctx.progress.Stage(
        "control", fmt::format("beyond the paper: {} settings x {} seeds", extra.size(), s.seeds));
    auto more = control::RunSettings(extra, s.seeds, s.first_seed, s.threads, ctx.progress);
    settings.insert(settings.end(), extra.begin(), extra.end());
    for (auto& r : more) results.push_back(std::move(r));
  }

  ctx.progress.Stage("control", "writing runs.csv, error_x.csv, summary.json");
  WriteRuns(ctx.out_dir / "runs.csv", settings, results, s.first_seed);
  WriteErrorTraces(ctx.out_dir / "error_x.csv", settings, results);
  nlohmann::json summary = control::BuildSummary(settings, results);
  summary["runs_per_setting"] = s.seeds;
  WriteResultFile(ctx.out_dir / "summary.json", summary.dump(2) + "\n");

  nlohmann::json names = nlohmann::json::array();
  nlohmann::json timeouts = nlohmann::json::object();
  for (const auto& setting : settings) {
    names.push_back(setting.name);
    if (setting.options.hold_timeout != s.base.hold_timeout)
      timeouts[setting.name] = setting.options.hold_timeout;
  }
  ctx.meta["setting_names"] = names;
  ctx.meta["hold_timeout_raised"] = timeouts;
  ctx.meta["runs"] = static_cast<std::int64_t>(settings.size()) * s.seeds;
  ctx.meta["best_setting"] = summary["best_setting"];
}

}  // namespace quadmr
