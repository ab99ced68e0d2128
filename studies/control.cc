// `quadmr study control` (SPEC 4.7, 5, 6.3, issue 13): the paper's control application
// (section 6) run in-process, with and without the multirate predictor, over many
// seeds; then the settings beyond the paper (issues 7 and 13).  Writes
//   runs.csv     setting,seed,rmse_x,iae_x,...,reason, then the predictor's own measures
//                predictor,tick_us_median,tick_us_mean,rhs_per_tick,prediction_error,
//                prediction_error_v (experiment.h says what each is); one row per run,
//                17 significant digits
//   error_x.csv  setting,t,e_x                  e_x(t) of the first seed, every setting
//   summary.json best_setting, comparison.rmse / comparison.iae (Welch, one-sided, with
//                diff_mean and its 95 % interval), selection_seeds / test_seeds, per
//                setting and per group statistics, predictor_cost (summary.h, cost.h),
//                computed from exactly the numbers in runs.csv and predictor_cost.csv
//   predictor_cost.csv  predictor,sweep,latency,H,dt_m,tick_us_median,tick_us_mean,
//                tick_share,rhs_per_tick,prediction_error,prediction_error_v,
//                integration_error,runs,setting  (cost.h; the cost runs, not in runs.csv)
// The application lives in control/, a layer of its own (vehicle, pose sensor, measured
// state, outer loop, predictors, mission, experiment, runner, statistics, summary, cost,
// settings); this study reads its [control] table (control/control_table.h), runs it and
// writes its files.

#include <fmt/format.h>

#include <chrono>

#include "control/application.h"
#include "control/cost.h"
#include "control/runner.h"
#include "control/summary.h"
#include "control/control_table.h"
#include "comparison/run_support.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

using control::ExperimentResult;
using control::Setting;
using Results = std::vector<std::vector<ExperimentResult>>;

void WriteCost(const std::filesystem::path& path, const std::vector<control::CostRow>& rows) {
  CsvWriter csv(path, {"predictor", "sweep", "latency", "H", "dt_m", "tick_us_median",
                       "tick_us_mean", "tick_share", "rhs_per_tick", "prediction_error",
                       "prediction_error_v", "integration_error", "runs", "setting"});
  for (const auto& r : rows)
    csv.Row({r.predictor, r.sweep, r.latency, r.H, r.dt_m, r.tick_us_median, r.tick_us_mean,
             r.tick_share, r.rhs_per_tick, r.prediction_error, r.prediction_error_v,
             r.integration_error, static_cast<std::int64_t>(r.runs), r.setting});
}

// Runs a list of settings as one stage; returns its wall time in seconds.
double RunStage(StudyContext& ctx, const std::string& what, const std::vector<Setting>& list,
                int seeds, int first_seed, int threads, Results& into) {
  std::int64_t runs = 0;
  for (const auto& x : list) runs += x.seeds > 0 ? x.seeds : seeds;
  ctx.progress.Stage("control", fmt::format("{}: {} settings, {} runs on {} thread(s)", what,
                                            list.size(), runs, threads));
  const auto start = std::chrono::steady_clock::now();
  for (auto& r : control::RunSettings(
           list, seeds, first_seed, threads,
           [&ctx](std::int64_t done, std::int64_t n) { ctx.progress.Tick(done, n); }))
    into.push_back(std::move(r));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A best Delta t_m at the top of its sweep may be only the grid's edge (SPEC 5): those
// sweeps run again at the wide values above it, each new setting placed after the last
// of its group so that the summary reads one sweep.  Returns the names added.
nlohmann::json Widen(StudyContext& ctx, const control::ControlStudySettings& s,
                     std::vector<Setting>& settings, Results& results, nlohmann::json& stage_s) {
  const control::Widening w = control::WiderSweeps(settings, results, s.wide_dt_m);
  nlohmann::json names = nlohmann::json::array();
  if (w.settings.empty()) return names;
  Results more;
  stage_s["wider_sweeps"] = RunStage(ctx, "wider sweeps where the best was the largest Delta t_m",
                                     w.settings, s.seeds, s.first_seed, s.threads, more);
  for (size_t i = w.settings.size(); i-- > 0;) {  // from the back: earlier indices stay valid
    const auto at = static_cast<std::ptrdiff_t>(w.after[i] + 1);
    settings.insert(settings.begin() + at, w.settings[i]);
    results.insert(results.begin() + at, std::move(more[i]));
  }
  for (const auto& x : w.settings) names.push_back(x.name);
  return names;
}

nlohmann::json FilesJson() {
  return {{"runs.csv",
           "setting,seed,rmse_x,iae_x,rmse_y,iae_y,rmse_z,iae_z,rmse_psi,iae_psi,status,held_s,"
           "measurements,dropped,predictor_failures,reason,predictor,tick_us_median,tick_us_mean,"
           "rhs_per_tick,prediction_error,prediction_error_v"},
          {"error_x.csv", "setting,t,e_x (first seed of every setting)"},
          {"predictor_cost.csv",
           "predictor,sweep,latency,H,dt_m,tick_us_median,tick_us_mean,tick_share,rhs_per_tick,"
           "prediction_error,prediction_error_v,integration_error,runs,setting (the cost runs, "
           "on one thread, seeds first_seed .. first_seed + cost_seeds - 1)"},
          {"summary.json", "see control/summary.h and cost.h"}};
}

}  // namespace

void RunControlStudy(StudyContext& ctx) {
  RequireAirframe(ctx.registry, ctx.config, "control");
  const control::ControlStudySettings s =
      control::ParseControlSettings(ctx.registry, ctx.config, ctx.quick);
  ctx.meta["resolved"] = s.ToJson();
  if (ctx.check_only) return;

  std::vector<Setting> settings = s.MainSettings();
  Results results;
  nlohmann::json stage_s = nlohmann::json::object();
  stage_s["paper"] =
      RunStage(ctx, "the paper's sweep", settings, s.seeds, s.first_seed, s.threads, results);
  const std::vector<Setting> extra = s.ExtraSettings();
  if (!extra.empty()) {
    stage_s["beyond_the_paper"] =
        RunStage(ctx, "beyond the paper", extra, s.seeds, s.first_seed, s.threads, results);
    settings.insert(settings.end(), extra.begin(), extra.end());
    ctx.meta["widened_sweeps"] = Widen(ctx, s, settings, results, stage_s);
  }
  // One thread: the timed predictor calls then share the core with nothing of ours.
  const std::vector<Setting> cost = s.CostSettings();
  Results cost_results;
  if (!cost.empty())
    stage_s["cost"] =
        RunStage(ctx, "predictor cost", cost, s.cost_seeds, s.first_seed, 1, cost_results);

  ctx.progress.Stage("control", "writing runs.csv, error_x.csv, predictor_cost.csv, summary.json");
  control::WriteRunsCsv(ctx.out_dir / "runs.csv", settings, results, s.first_seed);
  control::WriteErrorTraces(ctx.out_dir / "error_x.csv", settings, results);
  nlohmann::json summary = control::BuildSummary(settings, results, s.first_seed);
  summary["runs_per_setting"] = s.seeds;
  summary["predictors_runs_per_setting"] = s.predictor_seeds;  // the predictors family's own
  summary["cost_runs_per_setting"] = s.cost_seeds;
  if (!cost.empty()) {
    const auto rows = control::CostRows(cost, cost_results);
    WriteCost(ctx.out_dir / "predictor_cost.csv", rows);
    summary["predictor_cost"] = control::CostSummary(rows, s.base.paper.H, s.base.dt_c);
  }
  WriteResultFile(ctx.out_dir / "summary.json", summary.dump(2) + "\n");

  nlohmann::json names = nlohmann::json::array();
  nlohmann::json timeouts = nlohmann::json::object();
  for (const auto& setting : settings) {
    names.push_back(setting.name);
    if (setting.options.hold_timeout != s.base.hold_timeout)
      timeouts[setting.name] = setting.options.hold_timeout;
  }
  ctx.meta["files"] = FilesJson();
  ctx.meta["setting_names"] = names;
  ctx.meta["hold_timeout_raised"] = timeouts;
  std::int64_t runs = 0;
  for (const auto& r : results) runs += static_cast<std::int64_t>(r.size());
  ctx.meta["runs"] = runs;
  ctx.meta["cost_runs"] = static_cast<std::int64_t>(cost.size()) * s.cost_seeds;
  ctx.meta["stage_wall_time_s"] = stage_s;
  ctx.meta["best_setting"] = summary["best_setting"];
  ctx.meta["selection_seeds"] = summary["selection_seeds"];
  ctx.meta["test_seeds"] = summary["test_seeds"];
}

}  // namespace quadmr
