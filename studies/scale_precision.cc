// Study `scale`, part two (scale_precision.h): the swarm's work-precision at one N, how
// cheaply each integrator reaches each accuracy decade; writes precision.csv and
// precision_bands.csv.
#include "studies/scale_precision.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/errors.h"
#include "evaluation/metrics.h"
#include "models/swarm.h"
#include "output/csv.h"
#include "simulation/config.h"
#include "simulation/limits.h"
#include "comparison/crossover_bands.h"
#include "comparison/sweep.h"
#include "comparison/cost_columns.h"
#include "studies/studies.h"
#include "output/study_common.h"

namespace quadmr {

namespace {

// The swarm of N vehicles on scenario `step`, outputs every output_dt (the error's mesh),
// with the base config's limits.
Config PrecisionConfig(const StudyContext& ctx, const ScalePrecisionSettings& st) {
  toml::table t;
  if (const toml::node* limits = ctx.config.table.get("limits")) t.insert("limits", *limits);
  t.insert("model", "swarm");
  t.insert("t_final", st.t_final);
  t.insert("output_dt", st.output_dt);
  t.insert("partition", "none");
  toml::table params;
  params.insert("N", st.N);
  t.insert("params", params);
  return ParseConfig(ctx.registry, t);
}

IntegratorOptions Named(const char* name) {
  IntegratorOptions o;
  o.name = name;
  return o;
}

// mr-euler-forward at macro step H with m substeps on one evaluation path.
std::function<IntegratorOptions(double)> MrEulerForwardAt(int m, const std::string& path) {
  return [m, path](double H) {
    IntegratorOptions o = Named("mr-euler-forward");
    o.H = H;
    o.m = m;
    o.path = path;
    return o;
  };
}

// rk4 over h; mr-euler-forward on every vehicle's `paper` over H (m fixed); arkode-erk,
// mri-adaptive (on `paper`) and cvode (klu, gmres) over rtol = atol; arkode-imex (klu,
// gmres; on `paper`) over precision_imex_rtol.  Dense is left out: at N = 1000 its LU is
// what the cost study already shows does not scale.
std::vector<SweepLine> PrecisionLines(const ScalePrecisionSettings& st, const Partition& none,
                                      const Partition& paper) {
  std::vector<SweepLine> lines;
  lines.push_back({"rk4", none, 1, "h", st.h, [](double h) {
                     IntegratorOptions o = Named("rk4");
                     o.h = h;
                     o.path = "batched";  // the swarm's vector path (issue 24)
                     return o;
                   }});
  lines.push_back({fmt::format("mr-euler-forward/m={}", st.m), paper, st.m, "H", st.H,
                   MrEulerForwardAt(st.m, "batched")});
  // rk4 on the scalar path too (issue 32: like with like), so that the scalar competitors
  // (SUNDIALS, mri-adaptive) meet a fixed-step explicit line of their own path.
  lines.push_back({"rk4/scalar", none, 1, "h", st.h, [](double h) {
                     IntegratorOptions o = Named("rk4");
                     o.h = h;
                     o.path = "scalar";
                     return o;
                   }});
  // mr-euler-forward on the scalar path too (issue 32 item 8): the scalar path's only
  // multirate line was mri-adaptive, and the batched path's only single-rate one rk4, so
  // that mr-euler-forward met no scalar single-rate competitor (rk4/scalar, SUNDIALS) on
  // its own path.  The same H and m as its batched line, each vehicle's RHS one at a time.
  lines.push_back({fmt::format("mr-euler-forward/m={}/scalar", st.m), paper, st.m, "H", st.H,
                   MrEulerForwardAt(st.m, "scalar")});
  lines.push_back({"arkode-erk", none, 1, "rtol", st.rtol, [](double tol) {
                     IntegratorOptions o = Named("arkode-erk");
                     o.rtol = o.atol = tol;
                     return o;
                   }});
  lines.push_back({"mri-adaptive", paper, 1, "rtol", st.rtol, [](double tol) {
                     IntegratorOptions o = Named("mri-adaptive");
                     o.rtol = o.atol = tol;
                     return o;
                   }});
  for (const char* ls : {"klu", "gmres"})
    lines.push_back({std::string("cvode/") + ls, none, 1, "rtol", st.rtol, [ls](double tol) {
                       IntegratorOptions o = Named("cvode");
                       o.rtol = o.atol = tol;
                       o.linear_solver = ls;
                       return o;
                     }});
  // The single-rate additive (IMEX) methods by their traits (arkode-imex), `paper` fast
  // group implicit, klu and gmres as cvode, over their own tolerances (precision_imex_rtol).
  for (const auto& info : IntegratorCatalog()) {
    if (!(info.traits.additive && info.traits.adaptive && !info.traits.multirate &&
          info.takes("linear_solver")))
      continue;
    for (const char* ls : {"klu", "gmres"})
      lines.push_back({info.name + "/" + ls, paper, 1, "rtol", st.imex_rtol,
                       [name = info.name, ls](double tol) {
                         IntegratorOptions o;
                         o.name = name;
                         o.rtol = o.atol = tol;
                         o.linear_solver = ls;
                         return o;
                       }});
  }
  return lines;
}

// Every fixed-step point's work within the limits (steps x N), before any run.
void RequirePrecisionWork(const Config& config, const ScalePrecisionSettings& st) {
  const double span = st.t_final;
  // rk4's sweep (rk4/scalar runs the same steps) and the reference check: rk4 at the
  // smallest h / 8.
  for (double h : st.h) RequireRunSteps(config.limits, span, h, Named("rk4"), st.N);
  if (!st.h.empty())
    RequireRunSteps(config.limits, span, *std::min_element(st.h.begin(), st.h.end()) / 8,
                    Named("rk4"), st.N);
  IntegratorOptions mr = Named("mr-euler-forward");
  mr.m = st.m;
  for (double H : st.H) RequireRunSteps(config.limits, span, H, mr, st.N);
  RequireGridRows(config.limits, span, st.output_dt, 12 * st.N);
}

// A step must put every output time on its grid (output_dt / step whole).
void RequireOnGrid(const char* key, const std::vector<double>& steps, double output_dt) {
  for (double s : steps) {
    const double k = output_dt / s;
    if (!(s > 0) || std::abs(k - std::round(k)) > 1e-9 * k)
      throw InputError(fmt::format("scale.{}: {} does not divide scale.precision_output_dt = {}",
                                   key, s, output_dt));
  }
}

// Columns precision.csv had before the cost beyond wall time (runs/cost_columns.h) was
// appended: those are not repeated (its `steps` counts fast steps; the appended overhead
// is per accepted macro step, steps_slow, as in every study).
const std::vector<std::string> kCostColumnsHad = {"steps", "jacobian_evals", "linear_setups",
                                                  "linear_solves"};

// A line's path: its options' (IntegratorOptions::path), "scalar" when it has none.
std::string LinePath(const SweepLine& line) {
  const std::string path =
      line.values.empty() ? "" : line.options(line.values.front()).path.value_or("");
  return path.empty() ? "scalar" : path;
}

const std::vector<std::string> kHeader = [] {
  std::vector<std::string> h = {
      "N", "method", "partition", "m", "parameter_name", "parameter", "status", "reason", "error",
      "e_pos", "time_us", "time_spread", "us_per_vehicle_step", "rhs_evals", "rhs_evals_per_vehicle",
      "steps", "jacobian_evals", "linear_setups", "linear_solves", "time_us_median",
      "time_us_ci95_low", "time_us_ci95_high", "time_us_ci_level"};
  for (auto c : CostColumnNames(kCostColumnsHad)) h.push_back(std::move(c));
  h.push_back("rhs_time_us");
  // appended (issue 32): the evaluation path, "batched" (vehicles in SIMD blocks) or
  // "scalar"; verdicts compare lines of one path only
  h.push_back("path");
  return h;
}();

// batched: the run evaluates the swarm's batched RHS, which rhs_time_us (the scalar
// model's) does not time: no overhead is computed for it (nan).
std::vector<CsvWriter::Cell> PrecisionRow(const ScalePrecisionSettings& st, int dim,
                                          const SweepMeasurement& p, double rhs_time_us,
                                          const std::string& path) {
  const bool batched = path == "batched";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool timed = !p.timing.samples_us.empty();
  const double time_us = timed ? p.timing.min_us : nan;
  const auto steps = std::max<std::int64_t>(p.stats.steps_fast, 1);
  std::vector<CsvWriter::Cell> row = {
      std::int64_t{st.N}, p.method, p.partition, std::int64_t{p.m}, p.parameter_name,
      p.parameter, p.status, p.reason, p.error, p.e_pos, time_us,
      timed ? RelativeSpread(p.timing.min_us, p.timing.median_us) : nan,
      time_us / (static_cast<double>(st.N) * static_cast<double>(steps)),
      static_cast<double>(p.stats.rhs_components()),
      p.stats.full_rhs_equivalents(dim), std::int64_t{p.stats.steps_fast},
      std::int64_t{p.stats.jacobian_evals}, std::int64_t{p.stats.linear_setups},
      std::int64_t{p.stats.linear_solves}, timed ? p.timing.median_us : nan,
      timed ? p.timing.ci95_low_us : nan, timed ? p.timing.ci95_high_us : nan,
      timed ? p.timing.ci_level : nan};
  const std::vector<CsvWriter::Cell> cost = CostCells(
      CostOfRun(p.stats, dim, timed ? p.timing.median_us : nan, batched ? nan : rhs_time_us),
      kCostColumnsHad);
  row.insert(row.end(), cost.begin(), cost.end());
  row.emplace_back(std::in_place_type<double>, rhs_time_us);
  row.emplace_back(path);
  return row;
}

// precision_bands.csv: per metric, cost measure and decade 1e-1 .. 1e-8, every line's
// cost at equal accuracy (SPEC 3, crossover_bands.h) ranked with its verdict.
void WritePrecisionBands(const std::filesystem::path& path, const ScalePrecisionSettings& st,
                         const std::vector<SweepMeasurement>& points,
                         const std::map<std::string, std::string>& path_of) {
  CsvWriter csv(path, {"N", "metric", "cost_measure", "error_target", "method", "partition",
                       "parameter_name", "parameter", "basis", "cost", "cost_ci95_low",
                       "cost_ci95_high", "rank", "factor", "factor_ci95_low", "factor_ci95_high",
                       "verdict",
                       // appended: the kind of "not reached", the run at which the line
                       // reaches the band when it is more accurate than the band (its cost
                       // is the line's), rank 1's factor when rank 1 is such a run and wins
                       "not_reached_kind", "loosest_parameter", "loosest_error", "loosest_cost",
                       "dominance_factor", "dominance_factor_ci95_low", "dominance_factor_ci95_high",
                       // appended (issue 32): the intervals' coverage (SPEC 3's ci_level),
                       // the verdict's bound within 5 % of its threshold
                       "cost_ci_level", "factor_ci_level", "dominance_factor_ci_level",
                       "near_threshold",
                       // appended (issue 32): the path; lines are ranked within their path
                       // (batched against batched, scalar against scalar), never across
                       "path"});
  for (const std::string lane : {"batched", "scalar"}) {
    std::vector<const SweepMeasurement*> all;
    for (const auto& p : points)
      if (path_of.at(p.method) == lane) all.push_back(&p);
    if (all.empty()) continue;
    for (const std::string metric : {"error", "e_pos"})
      for (const std::string measure : {"time_us", "rhs_evals"})
        for (int k = 1; k <= 8; ++k) {
          const double target = std::pow(10.0, -k);
          for (const RankedLine& r : WithVerdicts(RankAtTarget(all, metric, measure, target))) {
            const LineAtTarget& l = r.line;
            csv.Row({std::int64_t{st.N}, metric, measure, target, l.method, l.partition,
                     l.parameter_name, l.parameter, l.basis, l.cost.value, l.cost.low, l.cost.high,
                     r.rank ? CsvWriter::Cell(std::int64_t{r.rank}) : CsvWriter::Cell(std::string()),
                     r.factor.value, r.factor.low, r.factor.high, r.verdict, l.miss,
                     l.loosest_parameter, l.loosest_error, l.loosest_cost.value, r.dominance.value,
                     r.dominance.low, r.dominance.high, l.cost.level, r.factor.level,
                     r.dominance.level, std::int64_t{NearThreshold(r.factor) ? 1 : 0}, lane});
          }
        }
  }
}

// precision_verdicts.csv (issue 32 item 8): per path, metric, cost measure and decade,
// the multirate-vs-single-rate verdict at equal accuracy within the path (CompareAtBands:
// the cheapest multirate line against the cheapest single-rate line of the same path,
// never a line of the other path), so that every multirate line meets single-rate
// competitors evaluated the same way: on the batched path mr-euler-forward against rk4,
// on the scalar path mr-euler-forward/scalar and mri-adaptive against rk4/scalar,
// arkode-erk, cvode and arkode-imex.
void WritePrecisionVerdicts(const std::filesystem::path& path, const ScalePrecisionSettings& st,
                            const std::vector<SweepMeasurement>& points,
                            const std::map<std::string, std::string>& path_of,
                            const std::map<std::string, bool>& multirate_of) {
  CsvWriter csv(path, {"N", "path", "metric", "cost_measure", "error_target", "single_rate",
                       "single_rate_cost", "multirate", "multirate_cost", "factor",
                       "factor_ci95_low", "factor_ci95_high", "factor_ci_level", "verdict",
                       "dominates", "near_threshold"});
  std::vector<double> targets;
  for (int k = 1; k <= 8; ++k) targets.push_back(std::pow(10.0, -k));
  for (const std::string lane : {"batched", "scalar"}) {
    std::vector<SweepMeasurement> of_lane;
    for (const auto& p : points)
      if (path_of.at(p.method) == lane) of_lane.push_back(p);
    if (of_lane.empty()) continue;
    for (const std::string metric : {"error", "e_pos"})
      for (const std::string measure : {"time_us", "rhs_evals"})
        for (const BandVerdict& v : CompareAtBands(
                 of_lane, [&](const SweepMeasurement& p) { return multirate_of.at(p.method); },
                 metric, measure, targets)) {
          const auto name = [](const std::optional<LineAtTarget>& l) {
            return l ? l->method : std::string();
          };
          const auto cost = [](const std::optional<LineAtTarget>& l) {
            return l ? l->cost.value : std::numeric_limits<double>::quiet_NaN();
          };
          csv.Row({std::int64_t{st.N}, lane, metric, measure, v.target, name(v.single),
                   cost(v.single), name(v.multirate), cost(v.multirate), v.factor.value,
                   v.factor.low, v.factor.high, v.factor.level, v.verdict, v.dominates,
                   std::int64_t{NearThreshold(v.factor) ? 1 : 0}});
        }
  }
}

}  // namespace

ScalePrecisionSettings ReadScalePrecisionSettings(StudyContext& ctx) {
  StudySettings s(ctx.config, "scale", ScaleSettingsKeys());
  ScalePrecisionSettings st;
  st.N = s.Integer("precision_N", ctx.quick ? 100 : 1000);
  st.t_final = s.Number("precision_t_final", ctx.quick ? 1.0 : 5.0);
  st.output_dt = s.Number("precision_output_dt", ctx.quick ? 0.1 : 0.5);
  st.reference_rtol = s.Number("precision_reference_rtol", 1e-12);
  st.runs = s.Integer("precision_runs", ctx.quick ? 3 : 7);  // SPEC 3: >= 7 in full runs
  st.m = s.Integer("precision_m", 4);
  st.h = s.Numbers("precision_h", {0.01, 0.005, 0.0025});
  st.H = s.Numbers("precision_H", {0.02, 0.01, 0.005});
  st.rtol = s.Numbers("precision_rtol", ctx.quick ? std::vector<double>{1e-4, 1e-6}
                                                  : std::vector<double>{1e-4, 1e-6, 1e-8});
  st.imex_rtol = s.Numbers("precision_imex_rtol", st.rtol);
  const std::string bad = CheckSwarmParams(st.N, 2, 0.2, 2.0);
  if (!bad.empty()) throw InputError("scale.precision_N: " + bad);
  if (!(st.t_final > 0) || !(st.output_dt > 0) || st.output_dt > st.t_final || st.runs < 1 ||
      st.m < 1 || !(st.reference_rtol > 0 && st.reference_rtol < 1))
    throw InputError("scale: precision_t_final >= precision_output_dt > 0, precision_runs >= 1, "
                     "precision_m >= 1 and precision_reference_rtol in (0, 1)");
  for (double tol : st.rtol)
    if (!(tol > 0 && tol < 1)) throw InputError(fmt::format("scale.precision_rtol: {} is not in (0, 1)", tol));
  for (double tol : st.imex_rtol)
    if (!(tol > 0 && tol < 1))
      throw InputError(fmt::format("scale.precision_imex_rtol: {} is not in (0, 1)", tol));
  RequireOnGrid("precision_h", st.h, st.output_dt);
  RequireOnGrid("precision_H", st.H, st.output_dt);
  RequirePrecisionWork(PrecisionConfig(ctx, st), st);
  ctx.meta["precision_settings"] = s.resolved();
  return st;
}

void RunScalePrecision(StudyContext& ctx, const ScalePrecisionSettings& st) {
  const Config config = PrecisionConfig(ctx, st);
  const auto problem = BuildProblem(ctx.registry, config);
  const Partition none = ResolvePartition(ctx.registry, config);
  const Partition paper = ctx.registry.partition("swarm", "paper", config.params, config.choices);
  ctx.progress.Stage("scale", fmt::format("work-precision at N = {}: reference (cvode/klu, rtol {})",
                                          st.N, st.reference_rtol));
  IntegratorOptions ref = Named("cvode");
  ref.rtol = ref.atol = st.reference_rtol;
  ref.linear_solver = "klu";
  const RunResult reference = problem->Simulate(ref, none, st.output_dt);
  if (!reference.status.ok)
    throw std::runtime_error("scale: the work-precision reference failed: " +
                             reference.status.Describe(problem->state_names()));
  // One full RHS of the swarm on the reference's states, timed in the same run.
  const double rhs_time_us = MeasureRhsTimeUs(*problem, reference.t, reference.y);
  ctx.meta["precision_rhs_time_us"] = rhs_time_us;
  SweepRunSettings run;
  run.output_dt = st.output_dt;
  run.runs = st.runs;
  run.warmup = 1;
  CsvWriter csv(ctx.out_dir / "precision.csv", kHeader);
  const std::vector<SweepLine> lines = PrecisionLines(st, none, paper);
  // Recorded runs (with SPEC 3's extension of every sweep to its limit on its loose side),
  // then every ok point timed in interleaved rounds.
  std::vector<SweepCase> cases;
  for (const auto& line : lines)
    for (double v : line.values) cases.push_back({0, &line, v, false});
  SweepRunSettings record = run;
  record.runs = record.warmup = 0;
  std::int64_t done = 0;
  const auto measure = [&](const std::vector<SweepCase>& batch) {
    ctx.progress.Stage("scale", fmt::format("work-precision at N = {}: {} points{}", st.N,
                                            batch.size(),
                                            batch.front().extended ? " (sweep extension)" : ""));
    std::vector<SweepMeasurement> out;
    for (const SweepCase& c : batch) {
      out.push_back(MeasureSweepPoint(*problem, record, *c.line, c.value, reference.y));
      ctx.progress.Tick(++done, static_cast<std::int64_t>(batch.size()));
    }
    done = 0;
    return out;
  };
  std::vector<SweepCase> all;
  std::vector<SweepMeasurement> points = ExtendSweeps(
      cases, st.output_dt, measure, ExtensionRounds(ctx.quick), &all,
      [&](size_t) { return problem->t_final() - problem->t0(); });
  ctx.progress.Stage("scale", fmt::format("work-precision at N = {}: timing, {} interleaved rounds",
                                          st.N, st.runs));
  std::vector<TimingStats> timing = TimeSweepPoints(*problem, run, all, points);
  std::map<std::string, std::string> path_of;
  std::map<std::string, bool> multirate_of;
  for (const auto& line : lines) {
    path_of[line.method] = LinePath(line);
    multirate_of[line.method] =
        !line.values.empty() &&
        FindIntegrator(line.options(line.values.front()).name).traits.multirate;
  }
  for (size_t i = 0; i < points.size(); ++i) {
    points[i].timing = std::move(timing[i]);
    csv.Row(PrecisionRow(st, problem->dim(), points[i], rhs_time_us, path_of.at(points[i].method)));
  }
  WritePrecisionBands(ctx.out_dir / "precision_bands.csv", st, points, path_of);
  WritePrecisionVerdicts(ctx.out_dir / "precision_verdicts.csv", st, points, path_of, multirate_of);
  ctx.meta["precision_reference"] = fmt::format("cvode, linear_solver = klu, rtol = atol = {}",
                                                st.reference_rtol);
  // The reference checked by an independent one (issue 32: a reference none of the
  // competitors): rk4 on the batched path at the smallest swept h / 8, its global state
  // error and e_pos against CVODE's; both far below the tightest band they judge means
  // the two agree, and neither's own error decides a verdict.
  if (!st.h.empty()) {
    const double h_check = *std::min_element(st.h.begin(), st.h.end()) / 8;
    ctx.progress.Stage("scale", fmt::format("work-precision at N = {}: reference check (rk4 "
                                            "batched, h = {})", st.N, h_check));
    const SweepLine check{"rk4", none, 1, "h", {h_check}, [](double h) {
                            IntegratorOptions o = Named("rk4");
                            o.h = h;
                            o.path = "batched";
                            return o;
                          }};
    const SweepMeasurement c = MeasureSweepPoint(*problem, record, check, h_check, reference.y);
    ctx.meta["precision_reference_check"] = {
        {"method", "rk4, path batched"}, {"h", h_check}, {"status", c.status},
        {"error_against_reference", c.error}, {"e_pos_against_reference", c.e_pos},
        {"note", "the difference between the two references in SPEC 3's global state error and "
                 "in e_pos: a verdict at a band far above it does not depend on the reference"}};
  }
  ctx.meta["precision_paths"] = "verdicts (precision_bands.csv, precision_verdicts.csv) rank "
                                "lines within one path: rk4 and mr-euler-forward batched; "
                                "rk4/scalar, mr-euler-forward/scalar, arkode-erk, mri-adaptive, "
                                "cvode and arkode-imex scalar; precision_verdicts.csv: the "
                                "cheapest multirate line against the cheapest single-rate line "
                                "of the same path";
  ctx.meta["precision_N"] = st.N;
  if (ctx.quick)
    ctx.meta["precision_note"] = fmt::format(
        "--quick: the work-precision runs at N = {} over t in [0, {}] with {} rtol values and "
        "3 interleaved timed runs per point (7 in full runs), not at N = 1000 over [0, 5]", st.N, st.t_final, st.rtol.size());
}

const std::vector<std::string>& ScalePrecisionKeys() {
  static const std::vector<std::string> keys = {
      "precision_H",    "precision_N",    "precision_h",       "precision_imex_rtol", "precision_m",
      "precision_output_dt", "precision_reference_rtol", "precision_rtol", "precision_runs",
      "precision_t_final"};
  return keys;
}

}  // namespace quadmr
