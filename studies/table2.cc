// Study `table2` (paper Table 2, SPEC 4.2): for each multirate strategy at m = 2 the
// largest H of {0.10, 0.05, 0.04, 0.02, 0.01} with e_pos < 10 %, then the four cases
// (H, m), (H, 2m), (H/2, m), (H/2, 2m) with e_pos against both references, the mean and
// std of the execution time of 10 runs and the RHS component counts.  The same rule on
// a wider set (up to H = 0.5, filled with 0.11, 0.12, ..., 0.19 around the stability
// limit of 0.135 - 0.161 s the stability study finds) shows where the paper's set stops
// short of it.  An H of the fill does not divide t_final = 5: it runs on the last whole
// macro step inside the span, [0, floor(5 / H) H] (SpanProblems; its four cases too),
// and the rows say which t_final they ran to.
//
// Beside each of the 12 paper-set cases, the single-rate methods (euler, rk4) at the
// largest step of the grid h = H / k, k = 1, 2, ..., h >= single_rate_h_min (every step
// dividing the case's macro mesh t_n = n H, on which both errors are taken) whose e_pos
// against the paper reference is <= the case's; each timed right after its case with
// the same runs and warm-up.
//
// Every sweep to its limit (issue 32 item 4): when h = H already meets a case's e_pos,
// the grid goes on above H, h = j H (j dividing the span's macro steps, each on its own
// mesh n h), until a run fails or blows up (ExtendSingleRate); the matched step is then
// the largest ok step meeting the target and the bracket the smallest larger ok step
// missing it (single_rate_extension.csv `case,method,H,target_e_pos,h,e_pos_paper,
// status,meets_target,matched,reason` keeps every such step).
//
// Files: table2.csv (paper set, 12 rows: SPEC 6.3's columns then time_us_median,
// time_us_min, t_final), table2_wide.csv (wide set, same columns), search.csv
// `strategy,set,H,m,e_pos,e_pos_exact,chosen,status,reason` (every H tried in both sets,
// failed runs kept with their reason), single_rate.csv
// `case,strategy,H,m,target_e_pos,method,h,e_pos_paper,e_pos_exact,time_us_median,
// time_us_min,runs,rhs_evals,status` (case = 1-based row of table2.csv, as the paper
// numbers them; status `ok`, `not_reached` when no step of the grid meets the target, or
// `case_failed`), robustness.csv `seed,x0,y0,z0,psi0,x_r,y_r,z_r,psi_r,set,strategy,
// chosen_H,met_threshold,H,m,e_pos_paper,e_pos_exact,time_us_median,time_us_min,runs,
// status,t_final`: the rule (both sets) and its four cases on seeded scenario variants
// (comparison/scenario_variants.h: initial position +- 0.5 m and yaw +- 0.3 rad, reference
// position +- 1 m and yaw +- 0.5 rad, uniform; seeds robustness_seeds; x0 ... psi_r the
// variant's values).  `strategy` is the paper's short name (interp, forward, backward); the
// integrator is mr-euler-<strategy>.
//
// single_rate_bracket.csv `case,method,h,e_pos_paper,time_us_median,time_us_min,runs,status`:
// for each matched step h = H / k with k > 1, the next larger step of the grid,
// H / (k - 1), whose e_pos is above the case's, timed right after the matched one, so
// the report interpolates the single-rate cost at the case's own e_pos between two
// points that bracket it (SPEC 3: equal accuracy on both sides; with k = 1 the grid has
// no coarser step and the case is "not reached" by that method).
//
// [table2] settings: strategies, m, H_paper, H_wide, threshold, runs, warmup, partition,
// single_rate_methods, single_rate_h_min, robustness_seeds.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>

#include "comparison/scenario_variants.h"
#include "comparison/split.h"
#include "comparison/sweep.h"
#include "comparison/table2_rule.h"
#include "comparison/cost_columns.h"
#include "evaluation/references.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

// SPEC 6.3's columns, then the median and minimum of the same runs (the paper's rule
// asks for the mean of 10 runs, which one preempted run on a shared machine can double)
// and the end of the span the case ran on.
// Appended to both (SPEC 6.3): the cost beyond wall time (runs/cost_columns.h, against
// the median) and the RHS time measured in the same run.
std::vector<std::string> WithCostColumns(std::vector<std::string> h) {
  for (auto c : CostColumnNames()) h.push_back(std::move(c));
  h.push_back("rhs_time_us");
  return h;
}

const std::vector<std::string> kTable2Header = WithCostColumns({
    "strategy", "H", "m", "e_pos_paper", "e_pos_exact", "time_us_mean", "time_us_std",
    "runs", "rhs_slow", "rhs_fast", "time_us_median", "time_us_min", "t_final"});

const std::vector<std::string> kSingleRateHeader = WithCostColumns({
    "case", "strategy", "H", "m", "target_e_pos", "method", "h", "e_pos_paper", "e_pos_exact",
    "time_us_median", "time_us_min", "runs", "rhs_evals", "status"});

void AppendCost(std::vector<CsvWriter::Cell>& row, const RunStats& stats, int dim, double wall_us,
                double rhs_time_us) {
  const std::vector<CsvWriter::Cell> cost = CostCells(CostOfRun(stats, dim, wall_us, rhs_time_us));
  row.insert(row.end(), cost.begin(), cost.end());
  row.emplace_back(std::in_place_type<double>, rhs_time_us);
}

const std::vector<std::string> kSingleRateBracketHeader = {
    "case", "method", "h", "e_pos_paper", "time_us_median", "time_us_min", "runs", "status"};

// The loose side of the single-rate grid (ExtendSingleRate): every step tried above a
// case's H, its e_pos on its own mesh, ok or failed (with the reason), whether it meets
// the case's e_pos, and whether it is the matched step of single_rate.csv.
const std::vector<std::string> kSingleRateExtensionHeader = {
    "case", "method", "H", "target_e_pos", "h", "e_pos_paper", "status", "meets_target",
    "matched", "reason"};

const std::vector<std::string> kRobustnessHeader = {
    "seed", "x0", "y0", "z0", "psi0", "x_r", "y_r", "z_r", "psi_r", "set", "strategy",
    "chosen_H", "met_threshold", "H", "m", "e_pos_paper", "e_pos_exact", "time_us_median",
    "time_us_min", "runs", "status", "t_final"};

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::vector<double> DefaultWideSet() {
  std::vector<double> H = {0.5, 0.25, 0.2};
  for (int i = 19; i >= 11; --i) H.push_back(i / 100.0);  // the fill 0.19 ... 0.11
  H.insert(H.end(), {0.1, 0.05, 0.04, 0.02, 0.01});
  return H;
}

struct Table2Settings {
  std::vector<std::string> strategies;
  int m = 2;
  std::vector<double> H_paper, H_wide;
  double threshold = 0.1;
  int runs = 10, warmup = 1;
  Partition partition;
  std::vector<std::string> single_rate_methods;
  double single_rate_h_min = 1e-4;
  std::vector<int> robustness_seeds;
};

void ReadSingleRateSettings(StudySettings& s, Table2Settings& t) {
  t.single_rate_methods = s.Strings("single_rate_methods", {"euler", "rk4"});
  for (const auto& name : t.single_rate_methods)
    if (name != "euler" && name != "rk4")
      ThrowUnknownChoice("table2.single_rate_methods", name, {"euler", "rk4"});
  t.single_rate_h_min = s.Number("single_rate_h_min", 1e-4);
  if (!(t.single_rate_h_min > 0))
    throw InputError(fmt::format("table2.single_rate_h_min: must be > 0 (got {})",
                                 t.single_rate_h_min));
}

Table2Settings ReadSettings(StudyContext& ctx, const Problem& problem) {
  StudySettings s(ctx.config, "table2", Table2SettingsKeys());
  Table2Settings t;
  t.strategies = s.Strings("strategies", StrategyNames());
  for (const auto& name : t.strategies) StrategyIntegrator("table2.strategies", name);
  t.m = s.Integer("m", 2);
  if (t.m < 1) throw InputError(fmt::format("table2.m: must be >= 1 (got {})", t.m));
  // The paper's set, whose members (and their halves) are whole multiples of 0.001
  // dividing t_final = 5; the wide one's need only be multiples of 0.001 (SpanProblems).
  t.H_paper = s.Numbers("H_paper", {0.10, 0.05, 0.04, 0.02, 0.01});
  t.H_wide = s.Numbers("H_wide", DefaultWideSet());
  RequireTable2Set("table2.H_paper", t.H_paper, problem);
  RequireTable2Set("table2.H_wide", t.H_wide, problem, /*whole_span_only=*/false);
  t.threshold = s.Number("threshold", 0.1);
  // An e_pos bound (a fraction, 0.1 = 10 %): <= 0 is met by no H (issue 26).
  if (!(t.threshold > 0 && t.threshold <= 1))
    throw InputError(fmt::format("table2.threshold: must be in (0, 1], a relative position "
                                 "error (got {})", t.threshold));
  t.runs = s.Integer("runs", ctx.quick ? 2 : 10);
  t.warmup = s.Integer("warmup", 1);
  if (t.runs < 1 || t.warmup < 0)
    throw InputError("table2.runs: must be >= 1 (and table2.warmup >= 0)");
  ReadSingleRateSettings(s, t);
  t.robustness_seeds = s.Integers("robustness_seeds", ctx.quick ? std::vector<int>{1, 2}
                                                                 : std::vector<int>{1, 2, 3, 4, 5,
                                                                                    6, 7, 8});
  for (int seed : t.robustness_seeds)
    if (seed < 0)
      throw InputError(fmt::format("table2.robustness_seeds: must be >= 0 (got {})", seed));
  const double H_min = std::min(*std::min_element(t.H_paper.begin(), t.H_paper.end()),
                                *std::min_element(t.H_wide.begin(), t.H_wide.end()));
  ctx.config.limits.RequireSteps(
      (t.runs + t.warmup) * (problem.t_final() - problem.t0()) / H_min * t.m,
      "(table2.runs + table2.warmup) x (t_final - t0) / min(H) x table2.m");
  t.partition = StudyPartition(ctx, s.Has("partition") ? std::optional(s.String("partition", ""))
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
  double t_final;
};

CaseRow MeasureCase(const Problem& problem, const Table2Settings& t, const References& refs,
                    const std::string& strategy, double H, int m) {
  const std::string integrator = StrategyIntegrator("table2.strategies", strategy);
  const Measured meas =
      Measure(problem, MultirateOptions(integrator, H, m), t.partition, H, t.runs, t.warmup);
  return {StrategyShortName(integrator),
          H,
          m,
          PositionErrorOrInf(meas.run, refs.Paper(H, problem.t_final())),
          PositionErrorOrInf(meas.run, refs.Exact(H, problem.t_final())),
          meas.timing,
          meas.run.stats,
          meas.run.status.ok ? "ok" : meas.run.status.Describe(problem.state_names()),
          problem.t_final()};
}

void WriteCases(const std::filesystem::path& path, const std::vector<CaseRow>& rows, int dim,
                double rhs_time_us) {
  CsvWriter csv(path, kTable2Header);
  for (const auto& r : rows) {
    const bool timed = !r.timing.samples_us.empty();
    std::vector<CsvWriter::Cell> row = {
        r.strategy, r.H, std::int64_t{r.m}, r.e_pos_paper, r.e_pos_exact,
        timed ? r.timing.mean_us : kNan, timed ? r.timing.std_us : kNan,
        static_cast<std::int64_t>(r.timing.samples_us.size()), r.stats.rhs_components_slow,
        r.stats.rhs_components_fast, timed ? r.timing.median_us : kNan,
        timed ? r.timing.min_us : kNan, r.t_final};
    AppendCost(row, r.stats, dim, timed ? r.timing.median_us : kNan, rhs_time_us);
    csv.Row(row);
  }
}

// Every sweep to its limit (issue 32 item 4, comparison/sweep.h NextLooserValue): when
// h = H already meets the case's e_pos, the single-rate method's grid goes on above the
// case's step, h = j H with j dividing the span's N macro steps (0.2, 0.5, 1, ... for
// H = 0.1 over 5 s), each run on its own mesh n h (output_dt = h, its e_pos against the
// paper reference there: the only points a step h can be compared on), until a run
// fails (beyond the stability limit) or blows up (e_pos >= 1).  Always the full number
// of rounds (ExtensionRounds(false)): each looser run costs less than the h = H run
// already made.  Untimed; single_rate_extension.csv keeps every point with its status.
struct ExtensionPoint {
  double h = 0, e_pos = 0;
  std::string status, reason;  // "ok" or "failed" (with the run's reason)
};

std::vector<ExtensionPoint> ExtendSingleRate(const Problem& problem, const std::string& method,
                                             double H, double e_pos_at_H,
                                             const References& refs) {
  const Partition single{"none", problem.dim(), 0};
  std::vector<SweepMeasurement> line(1);
  line[0].parameter = H;
  line[0].status = "ok";
  line[0].e_pos = line[0].error = e_pos_at_H;
  std::vector<ExtensionPoint> out;
  for (int round = 0; round < ExtensionRounds(false); ++round) {
    std::vector<const SweepMeasurement*> points;
    for (const auto& p : line) points.push_back(&p);
    const std::optional<double> next =
        NextLooserValue("h", points, H, problem.t_final() - problem.t0());
    if (!next) break;
    const RunResult run = problem.Simulate(SingleStepOptions(method, *next), single, *next);
    ExtensionPoint e{*next, PositionErrorOrInf(run, refs.Paper(*next, problem.t_final())),
                     run.status.ok ? "ok" : "failed",
                     run.status.ok ? "" : run.status.Describe(problem.state_names())};
    SweepMeasurement p;
    p.parameter = e.h;
    p.status = e.status;
    p.e_pos = p.error = e.e_pos;
    line.push_back(p);
    out.push_back(std::move(e));
  }
  return out;
}

// The single-rate rows of one case (issue 12), measured right after it.
void MeasureSingleRate(const Problem& problem, const Table2Settings& t, const References& refs,
                       std::int64_t case_number, const CaseRow& c, CsvWriter& csv,
                       CsvWriter& bracket, CsvWriter& extension, double rhs_time_us) {
  for (const auto& method : t.single_rate_methods) {
    std::vector<CsvWriter::Cell> row = {case_number, c.strategy, c.H, std::int64_t{c.m},
                                        c.e_pos_paper, method};
    auto finish = [&](std::vector<CsvWriter::Cell> rest, const RunStats& stats, double wall_us) {
      row.insert(row.end(), rest.begin(), rest.end());
      AppendCost(row, stats, problem.dim(), wall_us, rhs_time_us);
      csv.Row(row);
    };
    if (c.status != "ok") {
      finish({kNan, kNan, kNan, kNan, kNan, std::int64_t{0}, std::int64_t{0}, "case_failed"}, {}, kNan);
      continue;
    }
    const MatchedStep step =
        LargestStepWithin(problem, method, c.H, c.e_pos_paper, t.single_rate_h_min, refs);
    if (!step.found) {
      finish({kNan, kNan, kNan, kNan, kNan, std::int64_t{0}, std::int64_t{0}, "not_reached"}, {}, kNan);
      continue;
    }
    // h = H meets the target: the grid goes on above H to the method's limit.  The
    // matched step is then the largest ok step meeting the target (the cheapest run at
    // least as accurate as the case, SPEC 3), and the bracket the smallest larger ok step
    // that misses it; when none misses (the next looser ones fail), the matched run's own
    // cost is the method's cost at the case's e_pos.
    double h = step.h, e_pos_h = step.e_pos_paper;
    double coarser = step.k > 1 ? c.H / (step.k - 1) : kNan;
    if (step.k == 1) {
      const std::vector<ExtensionPoint> ext = ExtendSingleRate(problem, method, c.H, step.e_pos_paper, refs);
      for (const auto& e : ext)
        if (e.status == "ok" && e.e_pos <= c.e_pos_paper && e.h > h) h = e.h, e_pos_h = e.e_pos;
      for (const auto& e : ext)
        if (e.status == "ok" && e.h > h && e.e_pos > c.e_pos_paper && !(e.h >= coarser)) coarser = e.h;
      for (const auto& e : ext)
        extension.Row({case_number, method, c.H, c.e_pos_paper, e.h, e.e_pos, e.status,
                       std::int64_t{e.status == "ok" && e.e_pos <= c.e_pos_paper ? 1 : 0},
                       std::int64_t{e.h == h ? 1 : 0}, e.reason});
    }
    // A step above H runs on its own mesh n h (its errors there), as in the extension.
    const auto mesh = [&](double step_h) { return std::max(step_h, c.H); };
    const Partition single{"none", problem.dim(), 0};
    const Measured meas =
        Measure(problem, SingleStepOptions(method, h), single, mesh(h), t.runs, t.warmup);
    finish({h, e_pos_h,
            PositionErrorOrInf(meas.run, refs.Exact(mesh(h), problem.t_final())),
            meas.timing.median_us, meas.timing.min_us,
            static_cast<std::int64_t>(meas.timing.samples_us.size()),
            meas.run.stats.rhs_components(), "ok"},
           meas.run.stats, meas.timing.samples_us.empty() ? kNan : meas.timing.median_us);
    // No looser ok step misses the target (h = H, or every looser one meets it or fails).
    if (!std::isfinite(coarser)) continue;
    // The step just above the target: LargestStepWithin (or the extension) tried it and
    // it missed.
    const Measured above =
        Measure(problem, SingleStepOptions(method, coarser), single, mesh(coarser), t.runs, t.warmup);
    const bool ran = above.run.status.ok && !above.timing.samples_us.empty();
    bracket.Row({case_number, method, coarser,
                 PositionErrorOrInf(above.run, refs.Paper(mesh(coarser), problem.t_final())),
                 ran ? above.timing.median_us : kNan, ran ? above.timing.min_us : kNan,
                 static_cast<std::int64_t>(above.timing.samples_us.size()),
                 ran ? std::string("ok") : above.run.status.Describe(problem.state_names())});
  }
}

// Where the study writes what it found, beside the files.
struct Table2Output {
  CsvWriter search, single_rate, single_rate_bracket, single_rate_extension;
  nlohmann::json chosen = nlohmann::json::object();
  nlohmann::json fastest = nullptr;  // fastest paper-set row within the threshold
  std::int64_t cases = 0;            // paper-set cases so far (single_rate.csv's `case`)
  double rhs_time_us = kNan;         // one full RHS, timed in this run (runs/cost_columns.h)
};

// One set: the rule per strategy, then its four cases (and, for the paper set, the
// single-rate rows beside each case).
std::vector<CaseRow> RunSet(StudyContext& ctx, const Table2Settings& t, SpanProblems& problems,
                            const References& refs, const std::string& set_name,
                            const std::vector<double>& H_set, Table2Output& out) {
  std::vector<CaseRow> rows;
  for (const auto& strategy : t.strategies) {
    ctx.progress.Stage("table2", fmt::format("{} set, {}: search H at m = {}", set_name,
                                             strategy, t.m));
    const SearchResult sr =
        SearchLargestH([&problems](double H) -> const Problem& { return problems.ForStep(H); },
                       t.partition, strategy, set_name, H_set, t.m, t.threshold, refs);
    for (const auto& p : sr.points)
      out.search.Row({p.strategy, p.set, p.H, std::int64_t{p.m}, p.e_pos, p.e_pos_exact,
                      std::int64_t{p.chosen ? 1 : 0}, p.status, p.reason});
    const std::string name = StrategyShortName(StrategyIntegrator("strategy", strategy));
    const double H = sr.chosen_H;
    const Problem& problem = problems.ForStep(H);
    out.chosen[set_name][name] = {
        {"H", H}, {"met_threshold", sr.met_threshold}, {"t_final", problem.t_final()}};

    ctx.progress.Stage("table2", fmt::format("{} set, {}: four cases at H = {}", set_name,
                                             strategy, H));
    const std::vector<std::pair<double, int>> cases = {
        {H, t.m}, {H, 2 * t.m}, {0.5 * H, t.m}, {0.5 * H, 2 * t.m}};
    for (size_t i = 0; i < cases.size(); ++i) {
      rows.push_back(MeasureCase(problem, t, refs, strategy, cases[i].first, cases[i].second));
      if (set_name == "paper")
        MeasureSingleRate(problem, t, refs, ++out.cases, rows.back(), out.single_rate,
                          out.single_rate_bracket, out.single_rate_extension, out.rhs_time_us);
      ctx.progress.Tick(static_cast<std::int64_t>(i + 1), static_cast<std::int64_t>(cases.size()));
    }
  }
  return rows;
}

void RecordCases(StudyContext& ctx, const Table2Settings& t, const std::string& set_name,
                 const std::vector<CaseRow>& rows, Table2Output& out) {
  for (const auto& r : rows) {
    if (r.status != "ok")
      ctx.meta["failed_cases"].push_back(
          {{"set", set_name}, {"strategy", r.strategy}, {"H", r.H}, {"m", r.m},
           {"reason", r.status}});
    if (set_name == "paper" && r.e_pos_paper < t.threshold && !r.timing.samples_us.empty() &&
        (out.fastest.is_null() || r.timing.mean_us < out.fastest["time_us_mean"].get<double>()))
      out.fastest = {{"strategy", r.strategy}, {"H", r.H}, {"m", r.m},
                     {"e_pos_paper", r.e_pos_paper}, {"time_us_mean", r.timing.mean_us}};
  }
}

// One seed's rows of robustness.csv: the rule and its four cases (both sets) on the
// seeded scenario variant.
std::vector<std::vector<CsvWriter::Cell>> RobustnessRows(StudyContext& ctx, const Table2Settings& t,
                                                          int seed) {
  std::vector<std::vector<CsvWriter::Cell>> rows;
  ctx.progress.Stage("table2", fmt::format("robustness: scenario variant seed {}", seed));
  const ScenarioVariant v =
      MakeVariant(ctx.registry, ctx.config, static_cast<std::uint64_t>(seed), VariantScales{});
  SpanProblems problems(ctx.registry, v.config);
  const References refs(problems.full(), /*with_exact=*/true);
  for (const auto& [set_name, H_set] : {std::pair{"paper", &t.H_paper},
                                        std::pair{"wide", &t.H_wide}})
    for (const auto& strategy : t.strategies) {
      const SearchResult sr = SearchLargestH(
          [&problems](double H) -> const Problem& { return problems.ForStep(H); }, t.partition,
          strategy, set_name, *H_set, t.m, t.threshold, refs);
      const double H = sr.chosen_H;
      const Problem& problem = problems.ForStep(H);
      for (const auto& [h, m] : {std::pair{H, t.m}, std::pair{H, 2 * t.m},
                                 std::pair{0.5 * H, t.m}, std::pair{0.5 * H, 2 * t.m}}) {
        const CaseRow r = MeasureCase(problem, t, refs, strategy, h, m);
        const bool timed = !r.timing.samples_us.empty();
        rows.push_back({std::int64_t{seed}, v.x0, v.y0, v.z0, v.psi0, v.x_r, v.y_r, v.z_r, v.psi_r,
                        std::string(set_name), r.strategy, H,
                        std::int64_t{sr.met_threshold ? 1 : 0}, r.H, std::int64_t{r.m},
                        r.e_pos_paper, r.e_pos_exact, timed ? r.timing.median_us : kNan,
                        timed ? r.timing.min_us : kNan,
                        static_cast<std::int64_t>(r.timing.samples_us.size()), r.status,
                        r.t_final});
      }
    }
  return rows;
}

// robustness.csv: the seeds split over the ranks.
void RunRobustness(StudyContext& ctx, const Table2Settings& t) {
  CsvWriter csv(ctx.out_dir / "robustness.csv", kRobustnessHeader);
  // One seed's block of rows is one run of the split over the ranks (SPEC 6.4).
  using Rows = std::vector<std::vector<CsvWriter::Cell>>;
  const auto blocks = parallel::SplitRuns<Rows>(
      static_cast<std::int64_t>(t.robustness_seeds.size()),
      [&](std::int64_t j) { return RobustnessRows(ctx, t, t.robustness_seeds[static_cast<size_t>(j)]); },
      EncodeRows, DecodeRows, SplitFor("table2", ctx.progress));
  for (const auto& block : blocks)
    for (const auto& row : block) csv.Row(row);
  ctx.meta["robustness"] = {
      {"seeds", t.robustness_seeds},
      {"variant", "initial x, y, z += U(-0.5, 0.5) m, psi += U(-0.3, 0.3) rad; constant reference "
                  "x_r, y_r, z_r += U(-1, 1) m, psi_r += U(-0.5, 0.5) rad around the scenario's; "
                  "mt19937_64(seed), top 53 bits per draw (comparison/scenario_variants.h)"},
      {"rows", "per seed, set and strategy: the rule's H (chosen_H, met_threshold) and its four "
               "cases with e_pos and the median and minimum time of the same runs as table2.csv"}};
}

}  // namespace

const std::vector<std::string>& Table2SettingsKeys() {
  static const std::vector<std::string> keys = {"H_paper", "H_wide", "m", "partition", "robustness_seeds", "runs",
                                                "single_rate_h_min", "single_rate_methods",
                                                "strategies", "threshold", "warmup"};
  return keys;
}

void RunTable2Study(StudyContext& ctx) {
  RequirePosition(ctx.registry, ctx.config, "table2");
  SpanProblems problems(ctx.registry, ctx.config);
  const Table2Settings t = ReadSettings(ctx, problems.full());
  if (ctx.check_only) return;

  ctx.progress.Stage("table2", "references: RK4 h = 0.001 and CVODE 1e-12");
  const References refs(problems.full(), /*with_exact=*/true);

  Table2Output out{
      CsvWriter(ctx.out_dir / "search.csv", {"strategy", "set", "H", "m", "e_pos", "e_pos_exact",
                                              "chosen", "status", "reason"}),
      CsvWriter(ctx.out_dir / "single_rate.csv", kSingleRateHeader),
      CsvWriter(ctx.out_dir / "single_rate_bracket.csv", kSingleRateBracketHeader),
      CsvWriter(ctx.out_dir / "single_rate_extension.csv", kSingleRateExtensionHeader)};
  // One full RHS on the scenario's states (CVODE 1e-12 at output_dt 0.1), timed here.
  {
    const RunResult exact = ExactReference(problems.full(), 0.1);
    if (exact.status.ok) out.rhs_time_us = MeasureRhsTimeUs(problems.full(), exact.t, exact.y);
    ctx.meta["rhs_time_us"] = out.rhs_time_us;
  }
  const std::vector<std::pair<std::string, const std::vector<double>*>> sets = {
      {"paper", &t.H_paper}, {"wide", &t.H_wide}};
  for (const auto& [set_name, H_set] : sets) {
    const std::vector<CaseRow> rows = RunSet(ctx, t, problems, refs, set_name, *H_set, out);
    WriteCases(ctx.out_dir / (set_name == "paper" ? "table2.csv" : "table2_" + set_name + ".csv"),
               rows, problems.full().dim(), out.rhs_time_us);
    RecordCases(ctx, t, set_name, rows, out);
  }
  RunRobustness(ctx, t);
  ctx.meta["chosen_H"] = out.chosen;
  ctx.meta["fastest_within_threshold"] = out.fastest;
  ctx.meta["single_rate"] = {
      {"methods", t.single_rate_methods},
      {"step_grid", fmt::format("h = H / k, k = 1, 2, ..., h >= {} (every step dividing the "
                                "case's macro mesh n H); the largest h with e_pos_paper <= the "
                                "case's e_pos_paper, both on the mesh n H", t.single_rate_h_min)},
      {"h_min", t.single_rate_h_min},
      {"timing", "right after the case, same runs and warm-up"},
      {"extension",
       "where h = H meets the case's e_pos: steps h = j H (j dividing the span's macro steps) "
       "on their own mesh n h, to the first failure or blow-up (single_rate_extension.csv); "
       "the matched step is the largest ok one meeting the target, the bracket the smallest "
       "larger ok one missing it"}};
  ctx.meta["span_rule"] =
      "an H that does not divide the span runs on [t0, t0 + floor(span / H) H] (its four cases "
      "too); e_pos on that macro mesh; t_final in table2*.csv and chosen_H says which";
  ctx.meta["notes"] =
      "e_pos on each run's own macro mesh (output_dt = H); times are of runs without output "
      "to t_final after an untimed warm-up; the paper's numbers are in the report only.";
}

}  // namespace quadmr
