// Study `scale` (SPEC 4.9): the swarm of SPEC 1.7 from one vehicle to many, for every
// integrator that applies: rk4, arkode-erk (adaptive), mr-euler-forward, arkode-mri
// and mri-adaptive (adaptive, at rtol) on the `paper` partition of every vehicle, cvode
// with dense, klu and gmres, and arkode-imex (the `paper` fast group of every vehicle
// implicit, selected by its traits) with the same three solvers.  For each (N, method): wall and CPU time of one run, its set-up (problem,
// pattern, integrator), cost per vehicle-step and per vehicle, RHS evaluations per
// vehicle, the Jacobian's non-zeros and the process's peak memory (getrusage).  Dense
// runs to N = dense_max_N (its cost grows as N^3); above it a row says why not, and
// where its matrix would pass limits.max_dense_jacobian the refusal message is the row.
// Files: runs.csv (the columns of kHeader below, one row per (N, method)) and
// precision.csv (the work-precision at one N, studies/scale_precision.h: N, method,
// partition, m, parameter_name, parameter, status, reason, error = SPEC 3's global state
// error and e_pos against the reference, time_us = minimum wall time of the timed runs
// with time_spread, us_per_vehicle_step, rhs_evals = component evaluations,
// rhs_evals_per_vehicle, steps, jacobian_evals, linear_setups, linear_solves).
// rk4 and mr-euler-forward run on the swarm's batched path (issue 24: vehicles in
// blocks of 8, vector sin/cos/tanh, methods/batched_integrators.h), and again on the
// scalar path as "rk4/scalar" and "mr-euler-forward/scalar" for the comparison; the
// runs.csv column `path` says which ran (empty for the methods without a batched form),
// meta.json's `paths` names the batched path's library and instruction set.


#include <chrono>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <optional>

#include "core/errors.h"
#include "methods/sundials/linear_solver.h"
#include "models/swarm.h"
#include "comparison/split.h"
#include "comparison/cost_columns.h"
#include "studies/scale_precision.h"
#include "studies/process_usage.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

struct ScaleMethod {
  std::string label, linear_solver;  // label: integrator name (+ "/" solver or "/scalar")
  IntegratorOptions options;
  std::string partition;             // a vehicle partition, lifted to every vehicle
  std::string path;                  // "batched", "scalar" or "" (no batched form)
};

struct ScaleSettings {
  std::vector<int> N;
  double t_final = 5.0, rtol = 1e-6, h = 1e-3, H = 4e-3;
  int m = 4, dense_max_N = 200, refusal_probe_N = 10000;
  std::vector<ScaleMethod> methods;
};

std::vector<ScaleMethod> ScaleMethods(const ScaleSettings& st) {
  auto opts = [](std::string name) {
    IntegratorOptions o;
    o.name = std::move(name);
    return o;
  };
  std::vector<ScaleMethod> v;
  // The batched path where a method has one, and the scalar one beside it.
  auto both = [&v](const std::string& label, IntegratorOptions o, const std::string& partition) {
    o.path = "batched";
    v.push_back({label, "", o, partition, "batched"});
    o.path = "scalar";
    v.push_back({label + "/scalar", "", o, partition, "scalar"});
  };
  IntegratorOptions rk4 = opts("rk4");
  rk4.h = st.h;
  both("rk4", rk4, "none");
  IntegratorOptions erk = opts("arkode-erk");
  erk.rtol = st.rtol;
  erk.atol = st.rtol;
  v.push_back({"arkode-erk", "", erk, "none", ""});
  IntegratorOptions mr = opts("mr-euler-forward");
  mr.H = st.H;
  mr.m = st.m;
  both("mr-euler-forward", mr, "paper");
  IntegratorOptions mri = opts("arkode-mri");
  mri.H = st.H;
  mri.m = st.m;
  v.push_back({"arkode-mri", "", mri, "paper", ""});
  IntegratorOptions mra = opts("mri-adaptive");
  mra.rtol = mra.atol = st.rtol;
  v.push_back({"mri-adaptive", "", mra, "paper", ""});
  for (const char* ls : {"dense", "klu", "gmres"}) {
    IntegratorOptions cv = opts("cvode");
    cv.rtol = cv.atol = st.rtol;
    cv.linear_solver = ls;
    v.push_back({std::string("cvode/") + ls, ls, cv, "none", ""});
  }
  // The single-rate additive (IMEX) methods, by their traits (arkode-imex): the `paper`
  // fast group of every vehicle implicit, with the same three linear solvers as cvode.
  for (const auto& info : IntegratorCatalog()) {
    if (!(info.traits.additive && info.traits.adaptive && !info.traits.multirate &&
          info.takes("linear_solver")))
      continue;
    for (const char* ls : {"dense", "klu", "gmres"}) {
      IntegratorOptions o = opts(info.name);
      o.rtol = o.atol = st.rtol;
      o.linear_solver = ls;
      v.push_back({info.name + "/" + ls, ls, o, "paper", ""});
    }
  }
  return v;
}

// Each value named with what it must be (issue 26: one message for five fields).
void CheckScaleValues(const ScaleSettings& st) {
  const auto positive = [](const char* field, double v) {
    if (!(v > 0)) throw InputError(fmt::format("scale.{}: must be > 0 (got {})", field, v));
  };
  positive("t_final", st.t_final);
  positive("h", st.h);
  positive("H", st.H);
  if (!(st.rtol > 0 && st.rtol < 1))
    throw InputError(fmt::format("scale.rtol: must be in (0, 1) (got {})", st.rtol));
  if (st.m < 1) throw InputError(fmt::format("scale.m: must be >= 1 (got {})", st.m));
  for (size_t i = 0; i < st.N.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (st.N[i] == st.N[j])
        throw InputError(fmt::format("scale.N: {} listed twice", st.N[i]));
}

// SPEC 6.5: the sweep's fixed-step work bounded before it starts, in doubles (no
// overflow): every vehicle of every N steps t_final / h (x m for a multirate method);
// the adaptive methods' steps are not known before they run.
void RequireScaleWithinLimits(const Limits& limits, const ScaleSettings& st) {
  double vehicle_steps = 0, largest = 0;
  for (int n : st.N) {
    largest = std::max(largest, static_cast<double>(n));
    for (const auto& m : st.methods) {
      if (m.options.h) vehicle_steps += st.t_final / *m.options.h * n;
      else if (m.options.H) vehicle_steps += st.t_final / *m.options.H * m.options.m.value_or(1) * n;
    }
  }
  limits.RequireSteps(vehicle_steps,
                      "sum over scale.N and the fixed-step methods of scale.t_final / h (or / H "
                      "x m) x N");
  // One run holds the state and a few work vectors of the largest N (12 states each).
  limits.RequireMemory(largest * 12 * 8 * 16, "max(scale.N) x 12 states x 8 bytes x 16 vectors");
}

ScaleSettings ReadSettings(StudyContext& ctx) {
  StudySettings s(ctx.config, "scale", ScaleSettingsKeys());
  ScaleSettings st;
  st.N = s.Integers("N", ctx.quick ? std::vector<int>{1, 10, 100, 1000}
                                   : std::vector<int>{1, 10, 100, 1000, 10000},
                    1, kMaxSwarmVehicles);
  st.t_final = s.Number("t_final", ctx.quick ? 1.0 : 5.0);
  st.rtol = s.Number("rtol", 1e-6);
  st.h = s.Number("h", 1e-3);
  st.H = s.Number("H", 4e-3);
  st.m = s.Integer("m", 4);
  st.dense_max_N = s.Integer("dense_max_N", ctx.quick ? 100 : 200);
  for (int n : st.N) {
    const std::string bad = CheckSwarmParams(n, 2, 0.2, 2.0);
    if (!bad.empty()) throw InputError("scale.N: " + bad);
  }
  CheckScaleValues(st);
  st.methods = ScaleMethods(st);
  RequireScaleWithinLimits(ctx.config.limits, st);
  ctx.meta["settings"] = s.resolved();
  return st;
}

// The swarm config of one N: the scenario `step` with the base config's limits.
Config SwarmConfig(const StudyContext& ctx, const ScaleSettings& st, int n,
                   const ScaleMethod& method) {
  toml::table t;
  if (const toml::node* limits = ctx.config.table.get("limits")) t.insert("limits", *limits);
  t.insert("model", "swarm");
  t.insert("t_final", st.t_final);
  t.insert("output_dt", st.t_final);  // only the end point: the study measures cost
  t.insert("partition", method.partition);
  toml::table params;
  params.insert("N", n);
  t.insert("params", params);
  return ParseConfig(ctx.registry, t);
}


using Row = std::vector<CsvWriter::Cell>;
// runs.csv's `steps` counts fast steps and stays; the rest of the cost beyond wall time
// (runs/cost_columns.h, overhead per accepted macro step) and the RHS time are appended.
const std::vector<std::string> kCostColumnsHad = {"steps"};
const std::vector<std::string> kHeader = [] {
  std::vector<std::string> h = {
      "N", "method", "linear_solver", "status", "reason", "wall_s", "cpu_s", "setup_s", "steps",
      "us_per_vehicle_step", "ms_per_vehicle", "cpu_us_per_vehicle_step", "rhs_evals_per_vehicle",
      "jacobian_nnz", "nnz_per_vehicle", "peak_rss_mb", "path"};
  for (auto c : CostColumnNames(kCostColumnsHad)) h.push_back(std::move(c));
  h.push_back("rhs_time_us");
  return h;
}();

void AppendCost(Row& row, const CostBeyondWallTime& c, double rhs_time_us) {
  const Row cost = CostCells(c, kCostColumnsHad);
  row.insert(row.end(), cost.begin(), cost.end());
  row.emplace_back(std::in_place_type<double>, rhs_time_us);
}

Row NotRunRow(int n, const ScaleMethod& m, const std::string& status, const std::string& reason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Row row = {std::int64_t{n}, m.label, m.linear_solver, status, reason, nan, nan, nan,
             std::int64_t{0}, nan, nan, nan, nan, std::int64_t{0}, nan, ProcessPeakRssMb(), m.path};
  CostBeyondWallTime none;
  none.rhs_full_equivalents = none.overhead_us_per_step = nan;
  AppendCost(row, none, nan);
  return row;
}

// Dense only to dense_max_N; past the budget it is refused before any allocation.
std::optional<Row> DenseGate(const ScaleSettings& st, const Config& config, int n,
                             const ScaleMethod& m) {
  if (m.linear_solver != "dense") return std::nullopt;
  try {
    sunwrap::RequireDenseWithinBudget(12 * n, config.limits.max_dense_jacobian);
  } catch (const InputError& e) {
    return NotRunRow(n, m, "refused", e.what());
  }
  if (n > st.dense_max_N)
    return NotRunRow(n, m, "skipped",
                     fmt::format("dense LU costs N^3: the study runs it to scale.dense_max_N = {}",
                                 st.dense_max_N));
  return std::nullopt;
}

Row MeasureOne(StudyContext& ctx, const ScaleSettings& st, int n, const ScaleMethod& m) {
  const Config config = SwarmConfig(ctx, st, n, m);
  if (auto gate = DenseGate(st, config, n, m)) return *gate;
  // A large swarm's case takes seconds to minutes: a line before each (issue 26: no
  // progress for 60 s at N = 1e6).
  if (n >= 1000) ctx.progress.Stage("scale", fmt::format("N = {}: {}", n, m.label));
  const auto start = std::chrono::steady_clock::now();
  const auto problem = BuildProblem(ctx.registry, config);
  const Partition partition = ResolvePartition(ctx.registry, config);
  const double span = problem->t_final() - problem->t0();
  auto run = problem->Prepare(m.options, partition);
  RequireRunSteps(config.limits, span, run->macro_step(), m.options, n);
  const OutputGrid grid = problem->Grid(problem->output_dt(), run->macro_step());
  const double setup =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu0 = ProcessCpuSeconds();
  const RunResult r = run->Run(grid, /*record=*/false);
  const double cpu = ProcessCpuSeconds() - cpu0, wall = r.stats.wall_time_s;
  const auto steps = std::max<std::int64_t>(r.stats.steps_fast, 1);
  const double vehicle_steps = static_cast<double>(n) * static_cast<double>(steps);
  const auto* typed = AsTyped<kDynamic>(*problem);
  const std::int64_t nnz = typed ? typed->system().JacobianSparsity().nnz() : 0;
  Row row = {std::int64_t{n}, m.label, m.linear_solver, r.status.ok ? "ok" : "failed",
             r.status.ok ? "" : r.status.reason, wall, cpu, setup, steps,
             1e6 * wall / vehicle_steps, 1e3 * wall / n, 1e6 * cpu / vehicle_steps,
             r.stats.full_rhs_equivalents(problem->dim()), nnz, static_cast<double>(nnz) / n,
             ProcessPeakRssMb(), m.path};
  // One full RHS of this swarm at its initial state, timed beside the run (the scalar
  // model's RHS: a run on the batched path evaluates another, so it gets no overhead).
  const Eigen::VectorXd y0 = problem->initial_state();
  const double rhs_us = MeasureRhsTimeUs(*problem, {problem->t0()}, y0.transpose());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  AppendCost(row,
             CostOfRun(r.stats, problem->dim(), r.status.ok ? 1e6 * wall : nan,
                       m.path == "batched" ? nan : rhs_us),
             rhs_us);
  return row;
}

}  // namespace

void RunScaleStudy(StudyContext& ctx) {
  const ScaleSettings st = ReadSettings(ctx);
  const ScalePrecisionSettings precision = ReadScalePrecisionSettings(ctx);
  if (ctx.check_only) return;
  CsvWriter csv(ctx.out_dir / "runs.csv", kHeader);
  std::vector<int> ns = st.N;
  // The dense refusal is a row even when the sweep stops below the size it happens at.
  const bool probe = std::none_of(ns.begin(), ns.end(), [&](int n) { return n >= st.refusal_probe_N; });
  // Case j: N = ns[j / methods], then the methods in order; split over the ranks
  // (SPEC 6.4), each timed on the rank that ran it, one run per core.
  const auto per_n = static_cast<std::int64_t>(st.methods.size());
  const auto total = static_cast<std::int64_t>(ns.size()) * per_n;
  ctx.progress.Stage("scale", fmt::format("N in {{{}}}: {} cases ({} on this rank)",
                                          fmt::join(ns, ", "), total,
                                          parallel::LocalRuns(total).size()));
  const auto rows = parallel::SplitRuns<Row>(
      total,
      [&](std::int64_t j) {
        return MeasureOne(ctx, st, ns[static_cast<size_t>(j / per_n)],
                          st.methods[static_cast<size_t>(j % per_n)]);
      },
      EncodeRow, DecodeRow, SplitFor("scale", ctx.progress));
  for (const auto& row : rows) csv.Row(row);
  if (probe)
    for (const auto& m : st.methods)
      if (m.linear_solver == "dense")
        csv.Row(*DenseGate(st, SwarmConfig(ctx, st, st.refusal_probe_N, m), st.refusal_probe_N, m));
  csv.Close();
  RunScalePrecision(ctx, precision);  // precision.csv: the work-precision at one N
  // Which path each method ran on; the batched one's library and instruction set are
  // chosen at run time, so they are recorded as this machine ran them.
  nlohmann::json paths = nlohmann::json::object();
  for (const auto& m : st.methods) paths[m.label] = m.path.empty() ? "scalar (no batched form)" : m.path;
  ctx.meta["paths"] = paths;
  {
    const Config one = SwarmConfig(ctx, st, 1, st.methods.front());
    const auto problem = BuildProblem(ctx.registry, one);
    const auto* typed = AsTyped<kDynamic>(*problem);
    const auto* batch = typed ? dynamic_cast<const BatchedSystem*>(&typed->system()) : nullptr;
    ctx.meta["batched_path"] = batch ? batch->batched_path() : "none";
  }
  ctx.meta["precision_path"] = "rk4 and mr-euler-forward batched, rk4/scalar and the others scalar";
  ctx.meta["vehicle_states"] = 12;
  ctx.meta["scenario"] = "step";
  ctx.meta["dense_budget_bytes"] = ctx.config.limits.max_dense_jacobian;
}

const std::vector<std::string>& ScaleSettingsKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"H", "N", "dense_max_N", "h", "m", "rtol", "t_final"};
    for (const auto& p : ScalePrecisionKeys()) k.push_back(p);
    return k;
  }();
  return keys;
}

}  // namespace quadmr
