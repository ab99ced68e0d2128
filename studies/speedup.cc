// Study `speedup` (paper Fig. 4, SPEC 4.4): RK4 at h = 0.001 against mr-euler-forward
// with fast step h = 0.001 and m = 4 (H = 0.004), 20 timed runs each after an untimed
// warm-up, without output.  The two methods' runs alternate (A B A B ...) so that a
// drift of the machine (frequency, other load) hits both alike.
//
// SPEC 3 asks for the saving at equal accuracy beside the paper's equal-step figure:
// in the same study run, rk4 and euler are swept over their step (rk4_h, euler_h; each
// point timed with the same runs and warm-up) and the multirate run's error is located
// on each work-precision curve as the cost to reach error <= it (comparison/equal_accuracy.h:
// the lower envelope, interpolated log-log between the two swept steps that bracket it,
// or a cheaper run's own cost when that run is already as accurate), never extrapolated.  Errors are against the
// exact reference (CVODE, 1e-12; the paper reference is RK4 at h = 0.001 itself), each
// run on its own macro mesh (SPEC 3), in both metrics: e_pos and the global state error.
// Times at equal accuracy are medians (the multirate one of its interleaved runs).
//
// Files: runs.csv `method,run,time_us`; sweep.csv
// `method,h,e_pos,global_error,time_us_median,time_us_min,runs,rhs_evals,status`;
// summary.json with mean, std, min, median per method, saving_percent = 100 (1 - mean_mr
// / mean_rk4) (equal step), the same by medians and by RHS component counts, e_pos of
// the multirate run (own macro mesh) against both references, saving_percent_equal_
// accuracy (e_pos) and saving_percent_equal_accuracy_global, and the objects
// equal_accuracy / equal_accuracy_global {metric, mr_error, mr_time_us_median,
// extrapolated (always false), rk4_h_interpolated, rk4_time_us_interpolated,
// euler_h_interpolated, euler_time_us_interpolated, saving_percent_vs_rk4_equal_accuracy,
// saving_percent_vs_euler_equal_accuracy, note (null values when the error lies outside
// a sweep), rk4_points, euler_points (each {h, e_pos, global_error, time_us_median,
// time_us_min, rhs_evals, status})}.
//
// robustness.csv `seed,x0,y0,z0,psi0,x_r,y_r,z_r,psi_r,saving_percent,
// saving_percent_median,saving_percent_equal_accuracy,saving_percent_equal_accuracy_global,
// saving_percent_vs_euler_equal_accuracy,saving_percent_vs_euler_equal_accuracy_global,
// e_pos_exact,global_error_exact,rk4_h_interpolated,rk4_h_interpolated_global,note`: the
// whole comparison on seeded scenario variants (comparison/scenario_variants.h: initial
// position +- 0.5 m and yaw +- 0.3 rad, reference position +- 1 m and yaw +- 0.5 rad,
// uniform; seeds robustness_seeds), NaN where summary.json has null (note says why).
//
// [speedup] settings: h, m, strategy, runs, warmup, partition, rk4_h, euler_h,
// robustness_seeds.

#include <chrono>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <numeric>

#include "comparison/equal_accuracy.h"
#include "comparison/run_support.h"
#include "comparison/scenario_variants.h"
#include "comparison/split.h"
#include "evaluation/metrics.h"
#include "evaluation/references.h"
#include "comparison/cost_columns.h"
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

struct SpeedupSettings {
  double h = kPaperReferenceStep;
  int m = 4;
  std::string integrator;
  int runs = 20, warmup = 1;
  Partition partition;
  std::vector<double> rk4_h, euler_h;
  std::vector<int> robustness_seeds;
  double sweep_fine_dt = 0;  // every swept step is a whole multiple of it
};

void ReadSweeps(StudySettings& s, const Problem& problem, SpeedupSettings& st) {
  // From about each method's stability limit on the fastest mode (lambda near -14: RK4
  // 2.79 / 14 = 0.2 s, Euler 2 / 14 = 0.14 s; a step past it is a failed point, kept)
  // down to the paper's 0.001 s, and for Euler a decade below it, where its error is
  // that of the multirate run.
  st.rk4_h = s.Numbers("rk4_h", {0.25, 0.2, 0.125, 0.1, 0.05, 0.04, 0.025, 0.02, 0.01, 0.005,
                                 0.002, 0.001});
  st.euler_h = s.Numbers("euler_h", {0.2, 0.125, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001,
                                     0.0005, 0.0002});
  // One exact reference on a grid every swept mesh lies on: the greatest common divisor
  // of the steps, in whole microseconds.
  std::int64_t gcd_us = 0;
  for (const auto& [field, values] : {std::pair{"speedup.rk4_h", &st.rk4_h},
                                      std::pair{"speedup.euler_h", &st.euler_h}})
    for (double v : *values) {
      RequireWholeMultiple(field, v, problem.t_final() - problem.t0(), "the time span");
      const std::int64_t us = WholeNumber(v / 1e-6);
      if (us < 0)
        throw InputError(fmt::format("{}: {} is not a whole number of microseconds", field, v));
      gcd_us = std::gcd(gcd_us, us);
    }
  st.sweep_fine_dt = static_cast<double>(gcd_us) * 1e-6;
}

SpeedupSettings ReadSettings(StudyContext& ctx, const Problem& problem) {
  StudySettings s(ctx.config, "speedup", SpeedupSettingsKeys());
  SpeedupSettings st;
  st.h = s.Number("h", kPaperReferenceStep);
  st.m = s.Integer("m", 4);
  st.integrator = StrategyIntegrator("speedup.strategy", s.String("strategy", "forward"));
  st.runs = s.Integer("runs", ctx.quick ? 3 : 20);
  st.warmup = s.Integer("warmup", 1);
  if (st.m < 1 || st.runs < 1 || st.warmup < 0)
    throw InputError("speedup.m and speedup.runs: must be >= 1 (and speedup.warmup >= 0)");
  RequireSampleable("speedup.h", st.h, problem);
  RequireSampleable("speedup.h * speedup.m", st.m * st.h, problem);
  ReadSweeps(s, problem, st);
  st.robustness_seeds = s.Integers("robustness_seeds", ctx.quick ? std::vector<int>{1, 2}
                                                                  : std::vector<int>{1, 2, 3, 4,
                                                                                     5, 6, 7, 8});
  for (int seed : st.robustness_seeds)
    if (seed < 0)
      throw InputError(fmt::format("speedup.robustness_seeds: must be >= 0 (got {})", seed));
  st.partition = StudyPartition(
      ctx, s.Has("partition") ? std::optional(s.String("partition", "")) : std::nullopt);
  ctx.meta["settings"] = s.resolved();
  ctx.meta["partition"] = st.partition.name;
  ctx.meta["scenario"] = ctx.config.scenario;
  return st;
}

struct Method {
  std::string label;
  std::unique_ptr<PreparedRun> prepared;
  RunResult recorded;
  std::vector<double> samples;
};

// The paper's comparison: recorded runs, then `runs` timed runs of each, interleaved.
void TimeInterleaved(StudyContext& ctx, const Problem& problem, const SpeedupSettings& st,
                     std::vector<Method>& methods, CsvWriter* csv) {
  const double H = st.m * st.h;
  for (auto& meth : methods) {
    meth.recorded = meth.prepared->Run(problem.Grid(H, meth.prepared->macro_step()), true);
    if (!meth.recorded.status.ok)
      throw std::runtime_error(fmt::format("{} failed: {}", meth.label,
                                           meth.recorded.status.Describe(problem.state_names())));
  }
  ctx.progress.Stage("speedup", fmt::format("{} timed runs each, interleaved", st.runs));
  std::vector<OutputGrid> grids;
  for (auto& meth : methods) {
    grids.push_back(problem.Grid(0.0, meth.prepared->macro_step()));
    for (int i = 0; i < st.warmup; ++i) meth.prepared->Run(grids.back(), false);
  }
  for (int r = 0; r < st.runs; ++r) {
    for (size_t k = 0; k < methods.size(); ++k) {
      const auto start = std::chrono::steady_clock::now();
      methods[k].prepared->Run(grids[k], false);
      const double us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count();
      methods[k].samples.push_back(us);
      if (csv) csv->Row({methods[k].label, std::int64_t{r}, us});
    }
    ctx.progress.Tick(r + 1, st.runs);
  }
}

// One swept point of rk4 or euler, errors on its own mesh.
struct SweepRow {
  std::string method;
  double h = 0, e_pos = 0, global_error = 0;
  TimingStats timing;
  RunStats stats;
  std::string status;
};

std::vector<SweepRow> MeasureSweep(const Problem& problem, const std::string& method,
                                   const std::vector<double>& hs, const Eigen::MatrixXd& exact,
                                   double fine_dt, const SpeedupSettings& st) {
  std::vector<SweepRow> rows;
  const Partition single{"none", problem.dim(), 0};
  for (double h : hs) {
    const Measured meas =
        Measure(problem, SingleStepOptions(method, h), single, h, st.runs, st.warmup);
    const Eigen::MatrixXd ref =
        SampleRows(exact, fine_dt, h, static_cast<Eigen::Index>(WholeNumber(
                                          (problem.t_final() - problem.t0()) / h)) + 1);
    rows.push_back({method, h, PositionErrorOrInf(meas.run, ref), StateErrorOrInf(meas.run, ref),
                    meas.timing, meas.run.stats,
                    meas.run.status.ok ? "ok" : meas.run.status.Describe(problem.state_names())});
  }
  return rows;
}

// NaN for a point that was not timed (its run failed).
double Median(const SweepRow& r) {
  return r.timing.samples_us.empty() ? std::numeric_limits<double>::quiet_NaN()
                                     : r.timing.median_us;
}
double Min(const SweepRow& r) {
  return r.timing.samples_us.empty() ? std::numeric_limits<double>::quiet_NaN() : r.timing.min_us;
}

// null for a missing or non-finite value (JSON has no NaN).
nlohmann::json OrNull(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nullptr;
}

// Appended (SPEC 6.3): the cost beyond wall time (runs/cost_columns.h, against the
// median) and the RHS time measured in the same run.
void WriteSweep(const std::filesystem::path& path, const std::vector<SweepRow>& rows, int dim,
                double rhs_time_us) {
  std::vector<std::string> header = {"method", "h", "e_pos", "global_error", "time_us_median",
                                     "time_us_min", "runs", "rhs_evals", "status"};
  for (auto c : CostColumnNames()) header.push_back(std::move(c));
  header.push_back("rhs_time_us");
  CsvWriter csv(path, header);
  for (const auto& r : rows) {
    std::vector<CsvWriter::Cell> row = {
        r.method, r.h, r.e_pos, r.global_error, Median(r), Min(r),
        static_cast<std::int64_t>(r.timing.samples_us.size()), r.stats.rhs_components(), r.status};
    const std::vector<CsvWriter::Cell> cost =
        CostCells(CostOfRun(r.stats, dim, Median(r), rhs_time_us));
    row.insert(row.end(), cost.begin(), cost.end());
    row.emplace_back(std::in_place_type<double>, rhs_time_us);
    csv.Row(row);
  }
}

nlohmann::json PointsJson(const std::vector<SweepRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows)
    out.push_back({{"h", r.h}, {"e_pos", OrNull(r.e_pos)}, {"global_error", OrNull(r.global_error)},
                   {"time_us_median", OrNull(Median(r))}, {"time_us_min", OrNull(Min(r))},
                   {"rhs_evals", r.stats.rhs_components()}, {"status", r.status}});
  return out;
}

std::vector<SweepPoint> Curve(const std::vector<SweepRow>& rows, bool global) {
  std::vector<SweepPoint> curve;
  for (const auto& r : rows)
    if (r.status == "ok" && !r.timing.samples_us.empty())
      curve.push_back({r.h, global ? r.global_error : r.e_pos, r.timing.median_us,
                       r.timing.ci95_low_us, r.timing.ci95_high_us, r.timing.ci_level});
  return curve;
}

// equal_accuracy / equal_accuracy_global of summary.json.
nlohmann::json EqualAccuracyJson(bool global, double mr_error, const TimingStats& mr,
                                 const std::vector<SweepRow>& rk4,
                                 const std::vector<SweepRow>& euler) {
  const double mr_time_us = mr.median_us;
  const Cost mr_cost{mr.median_us, mr.ci95_low_us, mr.ci95_high_us, mr.samples_us.size() >= 2,
                     mr.ci_level};
  nlohmann::json j = {{"metric", global ? "global_error" : "e_pos"},
                      {"reference", "exact (CVODE BDF, rtol = atol = 1e-12), own macro mesh"},
                      {"mr_error", mr_error}, {"mr_time_us_median", mr_time_us},
                      {"time_statistic", "median"}, {"extrapolated", false}};
  std::string note;
  for (const auto& [name, rows] : {std::pair{"rk4", &rk4}, std::pair{"euler", &euler}}) {
    const EqualAccuracy ea = InterpolateAtError(Curve(*rows, global), mr_error);
    const std::string n(name);
    j[n + "_h_interpolated"] = OrNull(ea.h);
    j[n + "_time_us_interpolated"] = OrNull(ea.cost);
    j["saving_percent_vs_" + n + "_equal_accuracy"] =
        ea.cost ? nlohmann::json(SavingPercent(mr_time_us, *ea.cost)) : nullptr;
    // SPEC 3: the factor baseline / multirate with its interval, the saving's interval
    // from it (saving = 100 (1 - 1 / factor)), and the verdict by the tie rule.
    if (ea.cost) {
      const Cost base{*ea.cost, *ea.cost_low, *ea.cost_high, mr_cost.has_interval, ea.cost_level};
      const Factor f = CostFactor(base, mr_cost);
      // (keys named "time" so that comparisons of results know them as measured)
      j[n + "_time_factor"] = f.value;
      j[n + "_time_factor_ci95"] = {f.low, f.high};
      j[n + "_time_factor_ci_level"] = f.level;  // its coverage (SPEC 3, CombinedLevel)
      j[n + "_time_near_threshold"] = NearThreshold(f);
      j["saving_percent_vs_" + n + "_equal_accuracy_ci95"] = {100 * (1 - 1 / f.low),
                                                              100 * (1 - 1 / f.high)};
      const std::string v = Verdict(mr_cost, base);
      j[n + "_time_verdict"] = v == "a" ? "multirate" : v == "b" ? n : "tie";
    } else {
      j[n + "_time_factor"] = j[n + "_time_factor_ci95"] = nullptr;
      j["saving_percent_vs_" + n + "_equal_accuracy_ci95"] = nullptr;
      j[n + "_time_verdict"] = "not reached";
    }
    j[n + "_points"] = PointsJson(*rows);
    if (!ea.note.empty()) note += (note.empty() ? "" : "; ") + n + ": " + ea.note;
  }
  j["note"] = note.empty() ? nlohmann::json(nullptr) : nlohmann::json(note);
  return j;
}

nlohmann::json Summary(const SpeedupSettings& st, const std::string& scenario,
                       const std::vector<Method>& methods, const References& refs) {
  const double H = st.m * st.h;
  const TimingStats rk4 = Summarise(methods[0].samples), mr = Summarise(methods[1].samples);
  const RunStats& rk4_stats = methods[0].recorded.stats;
  const RunStats& mr_stats = methods[1].recorded.stats;
  nlohmann::json summary;
  summary["methods"] = {{methods[0].label, TimingJson(rk4, rk4_stats)},
                        {methods[1].label, TimingJson(mr, mr_stats)}};
  summary["baseline"] = methods[0].label;
  summary["multirate"] = methods[1].label;
  summary["configuration"] = {{"h", st.h}, {"H", H}, {"m", st.m},
                              {"partition", st.partition.name}, {"scenario", scenario},
                              {"runs", st.runs}, {"warmup", st.warmup},
                              {"order", "interleaved ABAB"}};
  summary["saving_percent"] = SavingPercent(mr.mean_us, rk4.mean_us);
  summary["saving_percent_median"] = SavingPercent(mr.median_us, rk4.median_us);
  summary["saving_percent_rhs"] =
      SavingPercent(static_cast<double>(mr_stats.rhs_components()),
                    static_cast<double>(rk4_stats.rhs_components()));
  const Eigen::MatrixXd& y = methods[1].recorded.y;
  summary["e_pos_paper"] = MaxPositionRelativeError(y, refs.Paper(H));
  summary["e_pos_exact"] = MaxPositionRelativeError(y, refs.Exact(H));
  summary["global_error_exact"] = GlobalStateError(y, refs.Exact(H));
  summary["e_pos_rk4_exact"] = MaxPositionRelativeError(methods[0].recorded.y, refs.Exact(H));
  return summary;
}

}  // namespace

namespace {

// The study on one problem: the paper's interleaved comparison (its runs written to
// runs_csv when given), the rk4 and euler sweeps, and the savings at equal accuracy.
struct SpeedupResult {
  nlohmann::json summary;
  std::vector<SweepRow> sweep;
};

SpeedupResult MeasureSpeedup(StudyContext& ctx, const Problem& problem, const SpeedupSettings& st,
                             CsvWriter* runs_csv) {
  const double H = st.m * st.h;
  const References refs(problem, /*with_exact=*/true);
  const Partition single{"none", problem.dim(), 0};
  std::vector<Method> methods;
  methods.push_back({"rk4", problem.Prepare(SingleStepOptions("rk4", st.h), single), {}, {}});
  methods.push_back({fmt::format("{}/m={}", st.integrator, st.m),
                     problem.Prepare(MultirateOptions(st.integrator, H, st.m), st.partition),
                     {},
                     {}});
  TimeInterleaved(ctx, problem, st, methods, runs_csv);
  nlohmann::json summary = Summary(st, ctx.config.scenario, methods, refs);

  const RunResult exact = ExactReference(problem, st.sweep_fine_dt);
  if (!exact.status.ok)
    throw std::runtime_error("the exact reference failed: " +
                             exact.status.Describe(problem.state_names()));
  const auto rk4 = MeasureSweep(problem, "rk4", st.rk4_h, exact.y, st.sweep_fine_dt, st);
  const auto euler = MeasureSweep(problem, "euler", st.euler_h, exact.y, st.sweep_fine_dt, st);

  const TimingStats mr_timing = Summarise(methods[1].samples);
  summary["equal_accuracy"] =
      EqualAccuracyJson(false, summary["e_pos_exact"].get<double>(), mr_timing, rk4, euler);
  summary["equal_accuracy_global"] =
      EqualAccuracyJson(true, summary["global_error_exact"].get<double>(), mr_timing, rk4, euler);
  summary["saving_percent_equal_accuracy"] =
      summary["equal_accuracy"]["saving_percent_vs_rk4_equal_accuracy"];
  summary["saving_percent_equal_accuracy_global"] =
      summary["equal_accuracy_global"]["saving_percent_vs_rk4_equal_accuracy"];
  for (const char* key : {"equal_accuracy", "equal_accuracy_global"}) {
    const std::string k(key);
    summary["saving_percent_" + k + "_ci95"] = summary[k]["saving_percent_vs_rk4_equal_accuracy_ci95"];
    summary["time_verdict_" + k] = summary[k]["rk4_time_verdict"];
  }
  std::vector<SweepRow> all = rk4;
  all.insert(all.end(), euler.begin(), euler.end());
  // One full RHS on the exact reference's states, timed in the same run.
  summary["rhs_time_us"] = MeasureRhsTimeUs(problem, exact.t, exact.y);
  return {summary, all};
}

double NumberOrNan(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// One seed's row of robustness.csv: the whole comparison on its scenario variant.
std::vector<CsvWriter::Cell> RobustnessRow(StudyContext& ctx, const SpeedupSettings& st, int seed) {
  ctx.progress.Stage("speedup", fmt::format("robustness: scenario variant seed {}", seed));
  const ScenarioVariant v =
      MakeVariant(ctx.registry, ctx.config, static_cast<std::uint64_t>(seed), VariantScales{});
  const auto problem = BuildProblem(ctx.registry, v.config);
  const nlohmann::json s = MeasureSpeedup(ctx, *problem, st, nullptr).summary;
  const auto &ea = s["equal_accuracy"], &eg = s["equal_accuracy_global"];
  std::string note;
  for (const auto* j : {&ea, &eg})
    if ((*j)["note"].is_string())
      note += (note.empty() ? "" : "; ") + (*j)["note"].get<std::string>();
  return {std::int64_t{seed}, v.x0, v.y0, v.z0, v.psi0, v.x_r, v.y_r, v.z_r, v.psi_r,
          NumberOrNan(s["saving_percent"]), NumberOrNan(s["saving_percent_median"]),
          NumberOrNan(s["saving_percent_equal_accuracy"]),
          NumberOrNan(s["saving_percent_equal_accuracy_global"]),
          NumberOrNan(ea["saving_percent_vs_euler_equal_accuracy"]),
          NumberOrNan(eg["saving_percent_vs_euler_equal_accuracy"]),
          NumberOrNan(s["e_pos_exact"]), NumberOrNan(s["global_error_exact"]),
          NumberOrNan(ea["rk4_h_interpolated"]), NumberOrNan(eg["rk4_h_interpolated"]), note};
}

// robustness.csv: the same comparison on seeded scenario variants, split over the ranks.
void RunRobustness(StudyContext& ctx, const SpeedupSettings& st) {
  CsvWriter csv(ctx.out_dir / "robustness.csv",
                {"seed", "x0", "y0", "z0", "psi0", "x_r", "y_r", "z_r", "psi_r", "saving_percent",
                 "saving_percent_median", "saving_percent_equal_accuracy",
                 "saving_percent_equal_accuracy_global", "saving_percent_vs_euler_equal_accuracy",
                 "saving_percent_vs_euler_equal_accuracy_global", "e_pos_exact",
                 "global_error_exact", "rk4_h_interpolated", "rk4_h_interpolated_global",
                 "note"});
  // One seed is one run of the split over the ranks (SPEC 6.4).
  const auto rows = parallel::SplitRuns<std::vector<CsvWriter::Cell>>(
      static_cast<std::int64_t>(st.robustness_seeds.size()),
      [&](std::int64_t j) {
        return RobustnessRow(ctx, st, st.robustness_seeds[static_cast<size_t>(j)]);
      },
      EncodeRow, DecodeRow, SplitFor("speedup", ctx.progress));
  for (const auto& row : rows) csv.Row(row);
  ctx.meta["robustness"] = {
      {"seeds", st.robustness_seeds},
      {"variant", "initial x, y, z += U(-0.5, 0.5) m, psi += U(-0.3, 0.3) rad; constant reference "
                  "x_r, y_r, z_r += U(-1, 1) m, psi_r += U(-0.5, 0.5) rad around the scenario's; "
                  "mt19937_64(seed), top 53 bits per draw (comparison/scenario_variants.h)"},
      {"rows", "per seed the whole comparison of summary.json (same runs, sweeps, rules)"}};
}

}  // namespace

const std::vector<std::string>& SpeedupSettingsKeys() {
  static const std::vector<std::string> keys = {"euler_h", "h", "m", "partition", "rk4_h",
                                                "robustness_seeds", "runs", "strategy", "warmup"};
  return keys;
}

void RunSpeedupStudy(StudyContext& ctx) {
  RequirePosition(ctx.registry, ctx.config, "speedup");
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  const SpeedupSettings st = ReadSettings(ctx, *problem);
  ctx.config.limits.RequireSteps(
      (st.runs + st.warmup + 1) * (problem->t_final() - problem->t0()) / st.h,
      "(speedup.runs + speedup.warmup + 1) x (t_final - t0) / speedup.h");
  if (ctx.check_only) return;
  ctx.progress.Stage("speedup", "references, interleaved runs, rk4 and euler sweeps");
  CsvWriter runs_csv(ctx.out_dir / "runs.csv", {"method", "run", "time_us"});
  const SpeedupResult r = MeasureSpeedup(ctx, *problem, st, &runs_csv);
  WriteSweep(ctx.out_dir / "sweep.csv", r.sweep, problem->dim(), r.summary["rhs_time_us"].get<double>());
  WriteResultFile(ctx.out_dir / "summary.json", r.summary.dump(2) + "\n");
  ctx.meta["summary"] = r.summary;
  ctx.meta["sweep_note"] =
      "rk4 and euler points timed after the interleaved runs, one block per point, same runs "
      "and warm-up; errors against one exact reference on the grid of the swept steps' common "
      "divisor";
  RunRobustness(ctx, st);
}

}  // namespace quadmr
