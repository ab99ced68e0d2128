// Study `speedup` (paper Fig. 4, SPEC 4.4): RK4 at h = 0.001 against mr-euler-forward
// with fast step h = 0.001 and m = 4 (H = 0.004), 20 timed runs each after an untimed
// warm-up, without output.  The two methods' runs alternate (A B A B ...) so that a
// drift of the machine (frequency, other load) hits both alike.
//
// Files: runs.csv `method,run,time_us`; summary.json with mean, std, min, median per
// method, saving_percent = 100 (1 - mean_mr / mean_rk4), the same saving by medians and
// by RHS component counts, and e_pos of the multirate run (own macro mesh) against both
// references.
//
// [speedup] settings: h, m, strategy, runs, warmup, partition.

#include <chrono>
#include <fmt/format.h>
#include <fstream>

#include "studies/runs/run_support.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

nlohmann::json TimingJson(const TimingStats& t, const RunStats& stats) {
  return {{"runs", t.samples_us.size()}, {"mean_us", t.mean_us},  {"std_us", t.std_us},
          {"min_us", t.min_us},           {"median_us", t.median_us},
          {"rhs_components", stats.rhs_components()},
          {"rhs_components_slow", stats.rhs_components_slow},
          {"rhs_components_fast", stats.rhs_components_fast}};
}

double Saving(double mr, double rk4) { return 100.0 * (1.0 - mr / rk4); }

}  // namespace

void RunSpeedupStudy(StudyContext& ctx) {
  RequirePosition(ctx.registry, ctx.config, "speedup");
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  StudySettings s(ctx.config, "speedup", {"h", "m", "partition", "runs", "strategy", "warmup"});
  const double h = s.Number("h", kPaperReferenceStep);
  const int m = s.Integer("m", 4);
  const std::string integrator =
      StrategyIntegrator("speedup.strategy", s.String("strategy", "forward"));
  const int runs = s.Integer("runs", ctx.quick ? 3 : 20);
  const int warmup = s.Integer("warmup", 1);
  if (m < 1 || runs < 1 || warmup < 0)
    throw InputError("speedup.m and speedup.runs: must be >= 1 (and speedup.warmup >= 0)");
  const double H = m * h;
  RequireSampleable("speedup.h", h, *problem);
  RequireSampleable("speedup.h * speedup.m", H, *problem);
  const Partition partition = StudyPartition(
      ctx.registry, ctx.config,
      s.Has("partition") ? std::optional(s.String("partition", "")) : std::nullopt);
  ctx.meta["settings"] = s.resolved();
  ctx.meta["partition"] = partition.name;
  ctx.meta["scenario"] = ctx.config.scenario;
  ctx.config.limits.RequireSteps((runs + warmup + 1) * (problem->t_final() - problem->t0()) / h,
                                 "(speedup.runs + speedup.warmup + 1) x (t_final - t0) / speedup.h");
  if (ctx.check_only) return;

  ctx.progress.Stage("speedup", "references and recorded runs");
  const References refs(*problem, /*with_exact=*/true);
  const Partition single{"none", problem->dim(), 0};
  struct Method {
    std::string label;
    std::unique_ptr<PreparedRun> prepared;
    RunResult recorded;
    std::vector<double> samples;
  };
  std::vector<Method> methods;
  methods.push_back({"rk4", problem->Prepare(SingleStepOptions("rk4", h), single), {}, {}});
  methods.push_back({fmt::format("{}/m={}", integrator, m),
                     problem->Prepare(MultirateOptions(integrator, H, m), partition), {}, {}});
  for (auto& meth : methods) {
    meth.recorded = meth.prepared->Run(problem->Grid(H, meth.prepared->macro_step()), true);
    if (!meth.recorded.status.ok)
      throw std::runtime_error(fmt::format("{} failed: {}", meth.label,
                                           meth.recorded.status.Describe(problem->state_names())));
  }

  ctx.progress.Stage("speedup", fmt::format("{} timed runs each, interleaved", runs));
  std::vector<OutputGrid> grids;
  for (auto& meth : methods) {
    grids.push_back(problem->Grid(0.0, meth.prepared->macro_step()));
    for (int i = 0; i < warmup; ++i) meth.prepared->Run(grids.back(), false);
  }
  CsvWriter csv(ctx.out_dir / "runs.csv", {"method", "run", "time_us"});
  for (int r = 0; r < runs; ++r) {
    for (size_t k = 0; k < methods.size(); ++k) {
      const auto start = std::chrono::steady_clock::now();
      methods[k].prepared->Run(grids[k], false);
      const double us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count();
      methods[k].samples.push_back(us);
      csv.Row({methods[k].label, std::int64_t{r}, us});
    }
    ctx.progress.Tick(r + 1, runs);
  }

  const TimingStats rk4 = Summarise(methods[0].samples), mr = Summarise(methods[1].samples);
  const RunStats& rk4_stats = methods[0].recorded.stats;
  const RunStats& mr_stats = methods[1].recorded.stats;
  nlohmann::json summary;
  summary["methods"] = {{methods[0].label, TimingJson(rk4, rk4_stats)},
                        {methods[1].label, TimingJson(mr, mr_stats)}};
  summary["baseline"] = methods[0].label;
  summary["multirate"] = methods[1].label;
  summary["configuration"] = {{"h", h}, {"H", H}, {"m", m}, {"partition", partition.name},
                              {"scenario", ctx.config.scenario}, {"runs", runs},
                              {"warmup", warmup}, {"order", "interleaved ABAB"}};
  summary["saving_percent"] = Saving(mr.mean_us, rk4.mean_us);
  summary["saving_percent_median"] = Saving(mr.median_us, rk4.median_us);
  summary["saving_percent_rhs"] =
      Saving(static_cast<double>(mr_stats.rhs_components()),
             static_cast<double>(rk4_stats.rhs_components()));
  const Eigen::MatrixXd& y = methods[1].recorded.y;
  summary["e_pos_paper"] = MaxPositionRelativeError(y, refs.Paper(H));
  summary["e_pos_exact"] = MaxPositionRelativeError(y, refs.Exact(H));
  summary["e_pos_rk4_exact"] = MaxPositionRelativeError(methods[0].recorded.y, refs.Exact(H));
  WriteResultFile(ctx.out_dir / "summary.json", summary.dump(2) + "\n");
  ctx.meta["summary"] = summary;
}

}  // namespace quadmr
