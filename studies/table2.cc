// Study `table2` (paper Table 2, SPEC 4.2): for each multirate strategy at m = 2 the
// largest H of {0.10, 0.05, 0.04, 0.02, 0.01} with e_pos < 10 %, then the four cases
// (H, m), (H, 2m), (H/2, m), (H/2, 2m) with e_pos against both references, the mean and
// std of the execution time of 10 runs and the RHS component counts.  The same rule on
// a wider set (up to H = 0.5) shows where the paper's set stops short of a stability
// limit.
//
// Files: table2.csv (paper set, 12 rows), table2_wide.csv (wide set, same columns),
// search.csv (every H tried in both sets).  `strategy` is the paper's short name
// (interp, forward, backward); the integrator is mr-euler-<strategy>.
//
// [table2] settings: strategies, m, H_paper, H_wide, threshold, runs, warmup, partition.

#include <algorithm>
#include <fmt/format.h>
#include <limits>

#include "studies/runs/table2_rule.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

// SPEC 6.3's columns, then the median and minimum of the same runs: the paper's rule
// asks for the mean of 10 runs, which one preempted run on a shared machine can double.
const std::vector<std::string> kTable2Header = {
    "strategy", "H", "m", "e_pos_paper", "e_pos_exact", "time_us_mean", "time_us_std",
    "runs", "rhs_slow", "rhs_fast", "time_us_median", "time_us_min"};

struct Table2Settings {
  std::vector<std::string> strategies;
  int m = 2;
  std::vector<double> H_paper, H_wide;
  double threshold = 0.1;
  int runs = 10, warmup = 1;
  Partition partition;
};

Table2Settings ReadSettings(StudyContext& ctx, const Problem& problem) {
  StudySettings s(ctx.config, "table2",
                  {"H_paper", "H_wide", "m", "partition", "runs", "strategies", "threshold",
                   "warmup"});
  Table2Settings t;
  t.strategies = s.Strings("strategies", StrategyNames());
  for (const auto& name : t.strategies) StrategyIntegrator("table2.strategies", name);
  t.m = s.Integer("m", 2);
  if (t.m < 1) throw InputError(fmt::format("table2.m: must be >= 1 (got {})", t.m));
  // The paper's set, and a wider one whose members (and their halves) are whole
  // multiples of 0.001 dividing t_final = 5, so both references sample onto every mesh.
  t.H_paper = s.Numbers("H_paper", {0.10, 0.05, 0.04, 0.02, 0.01});
  t.H_wide = s.Numbers("H_wide", {0.5, 0.25, 0.2, 0.1, 0.05, 0.04, 0.02, 0.01});
  RequireTable2Set("table2.H_paper", t.H_paper, problem);
  RequireTable2Set("table2.H_wide", t.H_wide, problem);
  t.threshold = s.Number("threshold", 0.1);
  t.runs = s.Integer("runs", ctx.quick ? 2 : 10);
  t.warmup = s.Integer("warmup", 1);
  if (t.runs < 1 || t.warmup < 0)
    throw InputError("table2.runs: must be >= 1 (and table2.warmup >= 0)");
  const double H_min = std::min(*std::min_element(t.H_paper.begin(), t.H_paper.end()),
                                *std::min_element(t.H_wide.begin(), t.H_wide.end()));
  ctx.config.limits.RequireSteps(
      (t.runs + t.warmup) * (problem.t_final() - problem.t0()) / H_min * t.m,
      "(table2.runs + table2.warmup) x (t_final - t0) / min(H) x table2.m");
  t.partition = StudyPartition(ctx.registry, ctx.config,
                               s.Has("partition") ? std::optional(s.String("partition", ""))
                                                  : std::nullopt);
  ctx.meta["settings"] = s.resolved();
  ctx.meta["partition"] = {{"name", t.partition.name},
                           {"fast", FastStateNames(t.partition, problem.state_names())}};
  ctx.meta["scenario"] = ctx.config.scenario;
  return t;
}

struct CaseRow {
  std::string strategy;
  double H;
  int m;
  double e_pos_paper, e_pos_exact;
  TimingStats timing;
  RunStats stats;
  std::string status;
};

CaseRow MeasureCase(const Problem& problem, const Table2Settings& t, const References& refs,
                    const std::string& strategy, double H, int m) {
  const std::string integrator = StrategyIntegrator("table2.strategies", strategy);
  const Measured meas =
      Measure(problem, MultirateOptions(integrator, H, m), t.partition, H, t.runs, t.warmup);
  return {StrategyShortName(integrator),
          H,
          m,
          PositionErrorOrInf(meas.run, refs.Paper(H)),
          PositionErrorOrInf(meas.run, refs.Exact(H)),
          meas.timing,
          meas.run.stats,
          meas.run.status.ok ? "ok" : meas.run.status.Describe(problem.state_names())};
}

void WriteCases(const std::filesystem::path& path, const std::vector<CaseRow>& rows) {
  CsvWriter csv(path, kTable2Header);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& r : rows) {
    const bool timed = !r.timing.samples_us.empty();
    csv.Row({r.strategy, r.H, std::int64_t{r.m}, r.e_pos_paper, r.e_pos_exact,
             timed ? r.timing.mean_us : nan, timed ? r.timing.std_us : nan,
             static_cast<std::int64_t>(r.timing.samples_us.size()), r.stats.rhs_components_slow,
             r.stats.rhs_components_fast, timed ? r.timing.median_us : nan,
             timed ? r.timing.min_us : nan});
  }
}

}  // namespace

void RunTable2Study(StudyContext& ctx) {
  RequirePosition(ctx.registry, ctx.config, "table2");
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  const Table2Settings t = ReadSettings(ctx, *problem);
  if (ctx.check_only) return;

  ctx.progress.Stage("table2", "references: RK4 h = 0.001 and CVODE 1e-12");
  const References refs(*problem, /*with_exact=*/true);

  CsvWriter search(ctx.out_dir / "search.csv",
                   {"strategy", "set", "H", "m", "e_pos", "e_pos_exact", "chosen", "status",
                    "reason"});
  nlohmann::json chosen = nlohmann::json::object();
  nlohmann::json fastest = nullptr;  // fastest paper-set row within the threshold
  const std::vector<std::pair<std::string, const std::vector<double>*>> sets = {
      {"paper", &t.H_paper}, {"wide", &t.H_wide}};
  for (const auto& [set_name, H_set] : sets) {
    std::vector<CaseRow> rows;
    for (const auto& strategy : t.strategies) {
      ctx.progress.Stage("table2", fmt::format("{} set, {}: search H at m = {}", set_name,
                                               strategy, t.m));
      const SearchResult sr = SearchLargestH(*problem, t.partition, strategy, set_name, *H_set,
                                             t.m, t.threshold, refs);
      for (const auto& p : sr.points)
        search.Row({p.strategy, p.set, p.H, std::int64_t{p.m}, p.e_pos, p.e_pos_exact,
                    std::int64_t{p.chosen ? 1 : 0}, p.status, p.reason});
      const std::string name = StrategyShortName(StrategyIntegrator("strategy", strategy));
      chosen[set_name][name] = {{"H", sr.chosen_H}, {"met_threshold", sr.met_threshold}};

      ctx.progress.Stage("table2", fmt::format("{} set, {}: four cases at H = {}", set_name,
                                               strategy, sr.chosen_H));
      const double H = sr.chosen_H;
      const std::vector<std::pair<double, int>> cases = {
          {H, t.m}, {H, 2 * t.m}, {0.5 * H, t.m}, {0.5 * H, 2 * t.m}};
      for (size_t i = 0; i < cases.size(); ++i) {
        rows.push_back(MeasureCase(*problem, t, refs, strategy, cases[i].first, cases[i].second));
        ctx.progress.Tick(static_cast<std::int64_t>(i + 1), static_cast<std::int64_t>(cases.size()));
      }
    }
    WriteCases(ctx.out_dir / (set_name == "paper" ? "table2.csv" : "table2_" + set_name + ".csv"),
               rows);
    for (const auto& r : rows) {
      if (r.status != "ok")
        ctx.meta["failed_cases"].push_back(
            {{"set", set_name}, {"strategy", r.strategy}, {"H", r.H}, {"m", r.m},
             {"reason", r.status}});
      if (set_name == "paper" && r.e_pos_paper < t.threshold && !r.timing.samples_us.empty() &&
          (fastest.is_null() || r.timing.mean_us < fastest["time_us_mean"].get<double>()))
        fastest = {{"strategy", r.strategy}, {"H", r.H}, {"m", r.m},
                   {"e_pos_paper", r.e_pos_paper}, {"time_us_mean", r.timing.mean_us}};
    }
  }
  ctx.meta["chosen_H"] = chosen;
  ctx.meta["fastest_within_threshold"] = fastest;
  ctx.meta["notes"] =
      "e_pos on each run's own macro mesh (output_dt = H); times are of runs without output "
      "to t_final after an untimed warm-up; the paper's numbers are in the report only.";
}

}  // namespace quadmr
