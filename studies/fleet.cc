// Study `fleet` (issue 34 item 3): the fleet of SPEC 1.8 (the swarm with a seeded
// fraction `active` of vehicles flying the step scenario from their slots at staggered
// start times, the rest hovering under a small disturbance), N in fleet.N (default
// 10^2 .. 10^5; --quick 10^2, 10^3), active in fleet.active (0.01, 0.1, 1).
//
// Per (N, active) with N <= fleet.sweep_max_N (10^4; --quick 10^2: the quick form must fit the end-to-end test under the sanitizers), a work-precision
// sweep of the lines
//   euler, heun, rk4           batched (the swarm's vector path), over h
//   mr-fleet/bs32              mr-fleet (max_classes = 4), over rtol
//   erk-global/bs32            the adaptive bs32 pair with ONE global step on the batched
//                              path (mr-fleet with max_classes = 1: the same code with
//                              one class, landing on every start time, methods/mr_fleet.h),
//                              over rtol, where (start times) x N <= fleet.erk_global_max_work
//                              (10^7; --quick 10^4): each start time costs it a global step
//                              and the transient after it (measured 25 s CPU a run at N =
//                              10^4, active 1; 2-3 s at active 0.1)
//   cvode/klu, cvode/gmres     scalar, over rtol = atol           } only for N <=
//   mri-adaptive/active-fast   the active vehicles' components     } fleet.solver_max_N
//                              fast (a fixed partition), over rtol } (10^3; --quick 10^2)
// (mri-adaptive is left out at active = 1: every vehicle active leaves no slow group).
// Every sweep is extended on its loose side as SPEC 3 asks (studies/runs/sweep.h).
// Errors against a reference that is none of the competitors: classic rk4 written out
// here on the batched RHS in steps <= fleet.reference_h (5e-4, 10 to 40 times finer than
// the rk4 line) that land on every start time (SegmentedRk4), whose own error is
// estimated against the same at 2 reference_h for N <= 1000 (meta.json `reference_error`).
// Span fleet.t_final = 1 s (--quick 0.5 s): start times in [0, T/2].  Metrics, per vehicle i, e_i = max over the output times of |s_i - s_ref,i|_2 in metres
// (absolute: a slot offset is no scale for a vehicle's error); e_pos_max = max_i e_i,
// e_pos_mean = the mean over the vehicles.  Verdicts at equal accuracy by SPEC 3
// (studies/runs/crossover_bands.h over equal_accuracy.h, the one rule): bands.csv ranks
// every line at each decade 1e-1 .. 1e-6 in both metrics and both costs (median wall
// time with its interval, RHS component evaluations), verdicts.csv the best multirate
// line (mr-fleet, mri-adaptive) against the best single-rate line.
// costs.csv, at every N (also 10^5, where no sweep runs): the batched lines at one
// setting (fleet.cost_h, fleet.cost_rtol; euler, heun and rk4 at the first active
// fraction only, their kernel's cost does not depend on it), wall and CPU time (medians
// of fleet.cost_runs runs after one warm-up, end point only), cost per vehicle-step and
// per vehicle and simulated second,
// the process's peak memory so far (getrusage, monotone) and mr-fleet's class histogram.
// The (N, active) groups split over MPI ranks (SPEC 6.4), each timed on its rank.


#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>

#include "core/errors.h"
#include "models/swarm.h"
#include "output/csv.h"
#include "methods/integrate.h"
#include "comparison/crossover_bands.h"
#include "comparison/run_support.h"
#include "comparison/split.h"
#include "comparison/sweep.h"
#include "studies/process_usage.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

using Row = std::vector<CsvWriter::Cell>;

// The reference's own error (against the same at 2 reference_h) is a per-vehicle
// property: checked up to this N, where it costs seconds, not beyond.
constexpr int kReferenceCheckMaxN = 1000;

struct FleetSettings {
  std::vector<int> N;
  std::vector<double> active;
  int seed = 1, runs = 7, cost_runs = 3, sweep_max_N = 10000, solver_max_N = 1000;
  double erk_global_max_work = 1e7;
  double t_final = 1.0, output_dt = 0.1, reference_h = 5e-4, cost_h = 0.02, cost_rtol = 1e-3;
  std::vector<double> euler_h, heun_h, rk4_h, rtol, solver_rtol;
};

const std::vector<std::string>& Keys() {
  static const std::vector<std::string> k = {
      "N",     "active",       "cost_h",    "cost_rtol", "cost_runs", "erk_global_max_work", "euler_h",     "heun_h",
      "output_dt", "reference_h", "rk4_h", "rtol",      "runs",        "seed",
      "solver_max_N", "solver_rtol", "sweep_max_N", "t_final"};
  return k;
}

// A step must put every output time on its grid.
void RequireOnGrid(const char* key, const std::vector<double>& steps, double output_dt) {
  for (double s : steps) {
    const double k = output_dt / s;
    if (!(s > 0) || std::abs(k - std::round(k)) > 1e-9 * k)
      throw InputError(fmt::format("fleet.{}: {} does not divide fleet.output_dt = {} (a step "
                                   "> 0 that puts every output time on its grid)",
                                   key, s, output_dt));
  }
}

void RequireTolerances(const char* key, const std::vector<double>& v) {
  for (double t : v)
    if (!(t > 0 && t < 1)) throw InputError(fmt::format("fleet.{}: {} is not in (0, 1)", key, t));
}

FleetSettings ReadSettings(StudyContext& ctx) {
  StudySettings s(ctx.config, "fleet", Keys());
  FleetSettings st;
  st.N = s.Integers("N", ctx.quick ? std::vector<int>{100, 1000}
                                   : std::vector<int>{100, 1000, 10000, 100000},
                    1, kMaxSwarmVehicles);
  st.active = s.Numbers("active", {0.01, 0.1, 1.0});
  st.seed = s.Integer("seed", 1, 0, 1000000000);
  st.t_final = s.Number("t_final", ctx.quick ? 0.5 : 1.0);
  st.output_dt = s.Number("output_dt", 0.1);
  st.runs = s.Integer("runs", ctx.quick ? 3 : 7, 1, 1000);  // SPEC 3: >= 7 (3 in --quick)
  st.cost_runs = s.Integer("cost_runs", 3, 1, 1000);
  st.sweep_max_N = s.Integer("sweep_max_N", ctx.quick ? 100 : 10000, 0, kMaxSwarmVehicles);
  st.solver_max_N = s.Integer("solver_max_N", ctx.quick ? 100 : 1000, 0, kMaxSwarmVehicles);
  st.erk_global_max_work = s.Number("erk_global_max_work", ctx.quick ? 1e4 : 1e7);
  st.reference_h = s.Number("reference_h", 5e-4);
  st.cost_h = s.Number("cost_h", 0.02);
  st.cost_rtol = s.Number("cost_rtol", 1e-3);
  st.euler_h = s.Numbers("euler_h", {0.01, 0.005, 0.0025});
  st.heun_h = s.Numbers("heun_h", {0.01, 0.005, 0.0025});
  st.rk4_h = s.Numbers("rk4_h", {0.02, 0.01, 0.005});
  st.rtol = s.Numbers("rtol", {1e-2, 1e-3, 1e-4, 1e-5});
  st.solver_rtol = s.Numbers("solver_rtol", {1e-3, 1e-5, 1e-7});
  for (int n : st.N) {
    const std::string bad = CheckSwarmParams(n, 2, 0.2, 2.0);
    if (!bad.empty()) throw InputError("fleet.N: " + bad);
  }
  for (double a : st.active)
    if (!(a >= 0 && a <= 1)) throw InputError(fmt::format("fleet.active: {} is not in [0, 1]", a));
  if (!(st.erk_global_max_work >= 0))
    throw InputError(fmt::format("fleet.erk_global_max_work: must be >= 0 (got {})", st.erk_global_max_work));
  if (!(st.t_final > 0)) throw InputError(fmt::format("fleet.t_final: must be > 0 (got {})", st.t_final));
  if (!(st.output_dt > 0 && st.output_dt <= st.t_final))
    throw InputError(fmt::format("fleet.output_dt: must be in (0, fleet.t_final] (got {})", st.output_dt));
  RequireWholeMultiple("fleet.output_dt", st.output_dt, st.t_final, "fleet.t_final");
  RequireOnGrid("euler_h", st.euler_h, st.output_dt);
  RequireOnGrid("heun_h", st.heun_h, st.output_dt);
  RequireOnGrid("rk4_h", st.rk4_h, st.output_dt);
  RequireOnGrid("reference_h", {st.reference_h, 2 * st.reference_h}, st.output_dt);
  RequireOnGrid("cost_h", {st.cost_h}, st.output_dt);
  RequireTolerances("rtol", st.rtol);
  RequireTolerances("solver_rtol", st.solver_rtol);
  RequireTolerances("cost_rtol", {st.cost_rtol});
  // SPEC 6.5: the fixed-step work bounded before any run, vehicle-steps summed over the
  // groups (the sweeps' recorded, warm-up and timed runs; the references; the cost rows).
  double work = 0, largest = 0;
  const double reps = st.runs + 2;  // recorded (or warm-up) + warm-up + timed runs
  for (int n : st.N) {
    largest = std::max(largest, static_cast<double>(n));
    const double groups = static_cast<double>(st.active.size()) * n;
    if (n <= st.sweep_max_N) {
      // The reference: a step per start time beyond t_final / h (with its check at 2 h
      // up to kReferenceCheckMaxN).
      const double check = n <= kReferenceCheckMaxN ? 1.5 : 1.0;
      double steps = check * st.t_final / st.reference_h;
      for (const auto* hs : {&st.euler_h, &st.heun_h, &st.rk4_h})
        for (double h : *hs) steps += reps * st.t_final / h;
      work += groups * steps;
      const double references = n <= kReferenceCheckMaxN ? 2 : 1;
      for (double a : st.active) work += references * n * std::ceil(a * n);
    }
    // The fixed-step cost rows run at the first active fraction only (their kernel does
    // not depend on it); the adaptive ones are not bounded before they run.
    work += static_cast<double>(n) * 3 * (st.cost_runs + 1) * st.t_final / st.cost_h;
  }
  ctx.config.limits.RequireSteps(
      work, "sum over fleet.N (and fleet.active) of N x (fixed-step sweeps x (runs + 2) + the "
            "references + the cost rows x (cost_runs + 1)) x t_final / h");
  // The largest sweep holds a few trajectories of its N on the output grid.
  const double sweep_n = std::min<double>(largest, st.sweep_max_N);
  ctx.config.limits.RequireMemory(4 * sweep_n * 12 * 8 * (st.t_final / st.output_dt + 1),
                                  "4 trajectories x min(max(fleet.N), fleet.sweep_max_N) x 12 "
                                  "states x 8 bytes x output rows");
  ctx.meta["settings"] = s.resolved();
  return st;
}

Config FleetConfig(const StudyContext& ctx, const FleetSettings& st, int n, double active,
                   double output_dt) {
  toml::table t;
  if (const toml::node* limits = ctx.config.table.get("limits")) t.insert("limits", *limits);
  t.insert("model", "swarm");
  t.insert("t_final", st.t_final);
  t.insert("output_dt", output_dt);
  t.insert("partition", "none");
  toml::table params;
  params.insert("N", n);
  params.insert("active", active);
  params.insert("seed", st.seed);
  t.insert("params", params);
  return ParseConfig(ctx.registry, t);
}

const Swarm& SwarmOf(const Problem& problem) {
  const auto* typed = AsTyped<kDynamic>(problem);
  const auto* swarm = typed ? dynamic_cast<const Swarm*>(&typed->system()) : nullptr;
  if (!swarm) throw std::logic_error("fleet: the problem is not a swarm");
  return *swarm;
}

IntegratorOptions Fixed(const char* name, double h) {
  IntegratorOptions o;
  o.name = name;
  o.h = h;
  o.path = "batched";
  return o;
}
IntegratorOptions Fleet(double rtol, int max_classes) {
  IntegratorOptions o;
  o.name = "mr-fleet";
  o.table = "bs32";
  o.rtol = rtol;
  o.atol = 1e-3 * rtol;  // positions are metres to hundreds of metres: rtol binds
  o.max_classes = max_classes;
  return o;
}

// erk-global lands on every start time (methods/mr_fleet.h): a global step to each and the
// transient after it, for every vehicle, so its cost grows as (start times) x N
// (measured at N = 10^4, CPU a run over 1 s: 0.3 s at active 0.01, 2-3 s at 0.1, 21-25 s
// at 1).  It runs where that product is at most fleet.erk_global_max_work.
bool ErkGlobalRuns(const FleetSettings& st, const Swarm& swarm) {
  return static_cast<double>(swarm.active_vehicles().size()) * swarm.vehicles() <= st.erk_global_max_work;
}

std::vector<SweepLine> Lines(const FleetSettings& st, const Swarm& swarm, int n, double active) {
  const Partition none{"none", swarm.dim(), ComponentSet{}};
  std::vector<SweepLine> v;
  v.push_back({"euler", none, 1, "h", st.euler_h, [](double h) { return Fixed("euler", h); }});
  v.push_back({"heun", none, 1, "h", st.heun_h, [](double h) { return Fixed("heun", h); }});
  v.push_back({"rk4", none, 1, "h", st.rk4_h, [](double h) { return Fixed("rk4", h); }});
  v.push_back({"mr-fleet/bs32", none, 1, "rtol", st.rtol, [](double r) { return Fleet(r, 4); }});
  if (ErkGlobalRuns(st, swarm))
    v.push_back({"erk-global/bs32", none, 1, "rtol", st.rtol, [](double r) { return Fleet(r, 1); }});
  if (n > st.solver_max_N) return v;
  for (const char* ls : {"klu", "gmres"})
    v.push_back({std::string("cvode/") + ls, none, 1, "rtol", st.solver_rtol, [ls](double r) {
                   IntegratorOptions o;
                   o.name = "cvode";
                   o.rtol = o.atol = r;
                   o.linear_solver = ls;
                   return o;
                 }});
  if (active < 1.0 && !swarm.active_vehicles().empty()) {
    Partition fast{"active-fast", swarm.dim(), ComponentSet{}};
    const int nv = swarm.vehicle_dim();
    for (int i : swarm.active_vehicles())
      for (int c = 0; c < nv; ++c) fast.fast.insert(nv * i + c);
    v.push_back({"mri-adaptive/active-fast", fast, 1, "rtol", st.solver_rtol, [](double r) {
                   IntegratorOptions o;
                   o.name = "mri-adaptive";
                   o.rtol = o.atol = r;
                   return o;
                 }});
  }
  return v;
}

// The reference: classic rk4 written here on the swarm's batched RHS (block layout), in
// steps <= h that land on every output time and on every start time t_i, where an active
// vehicle's set point jumps (a step across a jump loses the method's order: fixed-step rk4
// at 1e-3 and 5e-4 differ by 1.5e-4 m on 8 vehicles).  A segment ending at a jump ends
// one ulp before it, so its last stage sees the set point before the jump; the next
// starts at the jump.  Rows at `times` (a run's output times), columns in state order.
Eigen::MatrixXd SegmentedRk4(const Swarm& s, const std::vector<double>& times, double h) {
  const int n = s.vehicle_dim();
  const std::size_t size = s.batch_size();
  auto eval = s.MakeBatchedEvaluator(0);
  std::vector<double> y(size), z(size), acc(size), k(size);
  const Eigen::VectorXd y0 = s.InitialState();
  s.ToBlocks(y0.data(), y.data());
  std::vector<std::pair<double, double>> breaks;  // (segment end, next segment start)
  for (double t : times) breaks.push_back({t, t});
  const double t0 = times.front(), t_end = times.back();
  for (int i : s.active_vehicles()) {
    const double ti = s.StartTime(i);
    if (ti > t0 && ti < t_end) breaks.push_back({std::nextafter(ti, -INFINITY), ti});
  }
  std::sort(breaks.begin(), breaks.end());
  Eigen::MatrixXd out(static_cast<Eigen::Index>(times.size()), s.dim());
  Eigen::VectorXd flat(s.dim());
  const auto f = [&](double t, const std::vector<double>& at) {
    eval->Evaluate(t, at.data(), AllComponents(n), k.data());
  };
  double t = t0;
  Eigen::Index row = 0;
  for (const auto& [end, next] : breaks) {
    if (end > t) {
      const double steps = std::ceil((end - t) / h * (1 - 1e-12));
      const double dt = (end - t) / steps;
      for (double j = 0; j < steps; ++j) {
        const double tj = t + j * dt;
        // The last stage at the segment's end exactly: t + steps dt can round up to the
        // jump itself, and a last stage there sees the set point after it (an O(dt)
        // error: the reference was first order at 2 of the 100 active vehicles at N =
        // 10^4, 6e-5 m at 5e-4, the adaptive lines' floor of issue 34 item 3).
        const double t_end_stage = j + 1 == steps ? end : std::min(tj + dt, end);
        // k1 .. k4 of rk4.h: acc accumulates y + dt/6 (k1 + 2 k2 + 2 k3 + k4).
        f(tj, y);
        for (std::size_t q = 0; q < size; ++q) acc[q] = y[q] + dt / 6 * k[q], z[q] = y[q] + dt / 2 * k[q];
        f(tj + dt / 2, z);
        for (std::size_t q = 0; q < size; ++q) acc[q] += dt / 3 * k[q], z[q] = y[q] + dt / 2 * k[q];
        f(tj + dt / 2, z);
        for (std::size_t q = 0; q < size; ++q) acc[q] += dt / 3 * k[q], z[q] = y[q] + dt * k[q];
        f(t_end_stage, z);
        for (std::size_t q = 0; q < size; ++q) y[q] = acc[q] + dt / 6 * k[q];
      }
    }
    t = next;
    while (row < out.rows() && times[static_cast<size_t>(row)] <= t) {
      s.FromBlocks(y.data(), flat.data());
      out.row(row++) = flat.transpose();
    }
  }
  if (!out.allFinite()) throw std::runtime_error("fleet: the reference (segmented rk4) is not finite");
  return out;
}

// Per vehicle the max over the output rows of |s_i - s_ref,i|_2; +inf past a failure.
std::vector<double> VehicleErrors(const Eigen::MatrixXd& y, const Eigen::MatrixXd& ref, int n,
                                  int nv) {
  std::vector<double> e(static_cast<size_t>(n), 0.0);
  if (y.rows() != ref.rows() || y.cols() != ref.cols())
    return std::vector<double>(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  for (Eigen::Index r = 0; r < y.rows(); ++r)
    for (int i = 0; i < n; ++i) {
      const auto d = (y.row(r).segment<3>(nv * i) - ref.row(r).segment<3>(nv * i)).norm();
      e[static_cast<size_t>(i)] = std::max(e[static_cast<size_t>(i)], d);
    }
  return e;
}

struct Errors {
  double max = std::numeric_limits<double>::infinity(), mean = max;
};
Errors Summarise(const std::vector<double>& e) {
  Errors s;
  if (e.empty()) return s;
  s.max = *std::max_element(e.begin(), e.end());
  double sum = 0;
  for (double x : e) sum += x;
  s.mean = sum / static_cast<double>(e.size());
  return s;
}

// A recorded run of one point: SweepMeasurement with e_pos = e_pos_max and error =
// e_pos_mean (the two metrics the shared ranking reads as "e_pos" and "error").
SweepMeasurement MeasurePoint(const Problem& problem, const SweepLine& line, double value,
                              const Eigen::MatrixXd& ref, int n, int nv, double output_dt) {
  SweepMeasurement p;
  p.method = line.method;
  p.partition = line.partition.name;
  p.m = line.m;
  p.parameter_name = line.parameter_name;
  p.parameter = value;
  try {
    const RunResult run = problem.Simulate(line.options(value), line.partition, output_dt);
    p.stats = run.stats;
    p.status = run.status.ok ? "ok" : "failed";
    if (!run.status.ok) p.reason = run.status.Describe(problem.state_names());
    const Errors e = run.status.ok ? Summarise(VehicleErrors(run.y, ref, n, nv)) : Errors{};
    p.e_pos = e.max;
    p.error = e.mean;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    p.error = p.e_pos = std::numeric_limits<double>::infinity();
    p.status = "failed";
    p.reason = std::string("set-up: ") + e.what();
  }
  return p;
}

const std::vector<std::string> kPointsHeader = {
    "N", "active", "method", "partition", "parameter_name", "parameter", "status", "reason",
    "e_pos_max", "e_pos_mean", "time_us", "time_us_median", "time_us_ci95_low",
    "time_us_ci95_high", "time_us_ci_level", "rhs_evals", "rhs_evals_per_vehicle", "steps",
    "steps_rejected", "vehicle_steps", "us_per_vehicle_step", "extended", "multirate"};

double VehicleSteps(const RunStats& s, int n) {
  if (!s.item_steps.empty()) {
    double sum = 0;
    for (auto c : s.item_steps) sum += static_cast<double>(c);
    return sum;
  }
  return static_cast<double>(n) * static_cast<double>(std::max<std::int64_t>(s.steps_fast, 1));
}

bool IsMultirate(const SweepMeasurement& p) {
  const std::string family = MethodFamily(p.method, p.partition);
  return family == "mr-fleet" || family == "mri-adaptive";
}

Row PointRow(int n, double active, int dim, const SweepMeasurement& p) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool timed = !p.timing.samples_us.empty();
  const double vs = VehicleSteps(p.stats, n);
  return {std::int64_t{n}, active, p.method, p.partition, p.parameter_name, p.parameter,
          p.status, p.reason, p.e_pos, p.error, timed ? p.timing.min_us : nan,
          timed ? p.timing.median_us : nan, timed ? p.timing.ci95_low_us : nan,
          timed ? p.timing.ci95_high_us : nan, timed ? p.timing.ci_level : nan,
          static_cast<double>(p.stats.rhs_components()), p.stats.full_rhs_equivalents(dim),
          std::int64_t{p.stats.steps_slow > 0 ? p.stats.steps_slow : p.stats.steps_fast},
          std::int64_t{p.stats.steps_slow_rejected}, vs,
          timed ? p.timing.median_us / vs : nan, std::int64_t{p.extended ? 1 : 0},
          std::int64_t{IsMultirate(p) ? 1 : 0}};
}

const std::vector<std::string> kBandsHeader = {
    "N", "active", "metric", "cost_measure", "error_target", "method", "partition", "parameter",
    "basis", "cost", "cost_ci95_low", "cost_ci95_high", "rank", "factor", "factor_ci95_low",
    "factor_ci95_high", "verdict", "not_reached_kind"};
const std::vector<std::string> kVerdictsHeader = {
    "N", "active", "metric", "cost_measure", "error_target", "best_single_rate",
    "single_rate_cost", "best_multirate", "multirate_cost", "factor", "factor_ci95_low",
    "factor_ci95_high", "tie_band", "verdict"};

struct Metric {
  const char* name;    // the CSV's
  const char* shared;  // the field the shared ranking reads
};
constexpr Metric kMetrics[] = {{"e_pos_max", "e_pos"}, {"e_pos_mean", "error"}};
constexpr int kBandDecades = 6;  // 1e-1 .. 1e-6 m

void BandRows(int n, double active, const std::vector<SweepMeasurement>& points,
              std::vector<Row>& out) {
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : points) all.push_back(&p);
  std::vector<double> targets;
  for (int k = 1; k <= kBandDecades; ++k) targets.push_back(std::pow(10.0, -k));
  for (const Metric& metric : kMetrics)
    for (const std::string measure : {"time_us", "rhs_evals"}) {
      for (double target : targets)
        for (const RankedLine& r : WithVerdicts(RankAtTarget(all, metric.shared, measure, target))) {
          const LineAtTarget& l = r.line;
          out.push_back({std::string("bands"), std::int64_t{n}, active, metric.name, measure,
                         target, l.method, l.partition, l.parameter, l.basis, l.cost.value,
                         l.cost.low, l.cost.high,
                         r.rank ? CsvWriter::Cell(std::int64_t{r.rank}) : CsvWriter::Cell(std::string()),
                         r.factor.value, r.factor.low, r.factor.high, r.verdict, l.miss});
        }
      for (const BandVerdict& b : CompareAtBands(points, IsMultirate, metric.shared, measure, targets)) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        out.push_back({std::string("verdicts"), std::int64_t{n}, active, metric.name, measure,
                       b.target, b.single ? b.single->method : std::string(),
                       b.single ? b.single->cost.value : nan,
                       b.multirate ? b.multirate->method : std::string(),
                       b.multirate ? b.multirate->cost.value : nan, b.factor.value, b.factor.low,
                       b.factor.high, b.tie_band, b.verdict});
      }
    }
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

const std::vector<std::string> kCostsHeader = {
    "N", "active", "method", "parameter_name", "parameter", "status", "wall_s", "cpu_s",
    "runs", "steps", "vehicle_steps", "ns_per_vehicle_step", "cpu_ns_per_vehicle_step",
    "us_per_vehicle_simulated_s", "rhs_evals_per_vehicle", "peak_rss_mb", "class_histogram"};

// The batched lines at one setting, end point only (no output stored): wall and CPU
// time per run, medians of `runs` after one warm-up.
void CostRows(const StudyContext& ctx, const FleetSettings& st, int n, double active,
              std::vector<Row>& out) {
  const Config config = FleetConfig(ctx, st, n, active, st.t_final);
  const auto problem = BuildProblem(ctx.registry, config);
  const Partition none{"none", problem->dim(), ComponentSet{}};
  struct Case {
    std::string method, parameter_name;
    double parameter;
    IntegratorOptions options;
  };
  std::vector<Case> cases;
  if (active == st.active.front())  // the fixed-step kernels' cost does not depend on it
    for (const char* name : {"euler", "heun", "rk4"})
      cases.push_back({name, "h", st.cost_h, Fixed(name, st.cost_h)});
  if (ErkGlobalRuns(st, SwarmOf(*problem)))  // as in the sweep (Lines)
    cases.push_back({"erk-global/bs32", "rtol", st.cost_rtol, Fleet(st.cost_rtol, 1)});
  cases.push_back({"mr-fleet/bs32", "rtol", st.cost_rtol, Fleet(st.cost_rtol, 4)});
  for (const Case& c : cases) {
    auto run = problem->Prepare(c.options, none);
    const OutputGrid grid = problem->Grid(problem->output_dt(), run->macro_step());
    RunResult r = run->Run(grid, /*record=*/false);  // warm-up
    std::vector<double> wall, cpu;
    for (int k = 0; k < st.cost_runs && r.status.ok; ++k) {
      const double c0 = ProcessCpuSeconds();
      const auto t0 = std::chrono::steady_clock::now();
      r = run->Run(grid, /*record=*/false);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      cpu.push_back(ProcessCpuSeconds() - c0);
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double w = wall.empty() ? nan : Median(wall), u = cpu.empty() ? nan : Median(cpu);
    const double vs = VehicleSteps(r.stats, n);
    std::string hist;
    for (auto h : r.stats.class_histogram) {
      if (!hist.empty()) hist.push_back(' ');
      hist.append(std::to_string(h));
    }
    out.push_back({std::string("costs"), std::int64_t{n}, active, c.method, c.parameter_name,
                   c.parameter, r.status.ok ? "ok" : "failed", w, u,
                   std::int64_t{static_cast<std::int64_t>(wall.size())},
                   std::int64_t{r.stats.steps_slow > 0 ? r.stats.steps_slow : r.stats.steps_fast},
                   vs, 1e9 * w / vs, 1e9 * u / vs, 1e6 * w / (n * st.t_final),
                   r.stats.full_rhs_equivalents(problem->dim()), ProcessPeakRssMb(), hist});
  }
}

// One (N, active) group: every row it writes, each tagged with its file.
std::vector<Row> RunGroup(StudyContext& ctx, const FleetSettings& st, int n, double active) {
  std::vector<Row> out;
  const std::string label = fmt::format("N = {}, active = {}", n, active);
  if (n <= st.sweep_max_N) {
    const Config config = FleetConfig(ctx, st, n, active, st.output_dt);
    const auto problem = BuildProblem(ctx.registry, config);
    const Swarm& swarm = SwarmOf(*problem);
    const int nv = swarm.vehicle_dim();
    ctx.progress.Stage("fleet", label + ": reference (rk4 on the batched RHS, steps <= " +
                                    fmt::format("{}", st.reference_h) + " landing on every start time)");
    // The output times of a run (the rows of its y: t0, t0 + output_dt, ..., t_final).
    const OutputGrid grid = problem->Grid(st.output_dt, st.reference_h);
    std::vector<double> times;
    for (std::int64_t k = 0; k < grid.size(); ++k) times.push_back(grid.time(k));
    const Eigen::MatrixXd ref = SegmentedRk4(swarm, times, st.reference_h);
    if (n <= kReferenceCheckMaxN) {
      const Eigen::MatrixXd ref2 = SegmentedRk4(swarm, times, 2 * st.reference_h);
      const Errors ref_err = Summarise(VehicleErrors(ref2, ref, n, nv));
      out.push_back({std::string("meta"), std::int64_t{n}, active, ref_err.max, ref_err.mean,
                     static_cast<double>(swarm.active_vehicles().size())});
    }
    const std::vector<SweepLine> lines = Lines(st, swarm, n, active);
    std::vector<SweepCase> cases;
    for (const auto& line : lines)
      for (double v : line.values) cases.push_back({0, &line, v, false});
    const auto measure = [&](const std::vector<SweepCase>& batch) {
      ctx.progress.Stage("fleet", fmt::format("{}: {} points{}", label, batch.size(),
                                              batch.front().extended ? " (sweep extension)" : ""));
      std::vector<SweepMeasurement> v;
      for (const SweepCase& c : batch) {
        v.push_back(MeasurePoint(*problem, *c.line, c.value, ref, n, nv, st.output_dt));
        v.back().extended = c.extended;
      }
      return v;
    };
    std::vector<SweepCase> all;
    // Every line to its loose limit (SPEC 3), in at most 4 rounds (3 in --quick): a round
    // at N = 10^4 costs as much as a line's sweep.
    std::vector<SweepMeasurement> points =
        ExtendSweeps(cases, st.output_dt, measure, ctx.quick ? ExtensionRounds(true) : 4, &all);
    ctx.progress.Stage("fleet", fmt::format("{}: timing, {} interleaved rounds", label, st.runs));
    SweepRunSettings timing;
    timing.output_dt = st.output_dt;
    timing.runs = st.runs;
    timing.warmup = 1;
    std::vector<TimingStats> t = TimeSweepPoints(*problem, timing, all, points);
    for (size_t i = 0; i < points.size(); ++i) {
      points[i].timing = std::move(t[i]);
      Row row = PointRow(n, active, problem->dim(), points[i]);
      row.insert(row.begin(), std::string("points"));
      out.push_back(std::move(row));
    }
    BandRows(n, active, points, out);
  }
  ctx.progress.Stage("fleet", label + ": cost rows");
  CostRows(ctx, st, n, active, out);
  return out;
}

}  // namespace

void RunFleetStudy(StudyContext& ctx) {
  const FleetSettings st = ReadSettings(ctx);
  if (ctx.check_only) return;
  std::vector<std::pair<int, double>> groups;
  for (int n : st.N)
    for (double a : st.active) groups.push_back({n, a});
  const auto total = static_cast<std::int64_t>(groups.size());
  const auto results = parallel::SplitRuns<std::vector<Row>>(
      total, [&](std::int64_t j) { return RunGroup(ctx, st, groups[static_cast<size_t>(j)].first,
                                                   groups[static_cast<size_t>(j)].second); },
      EncodeRows, DecodeRows, SplitFor("fleet", ctx.progress));
  CsvWriter points(ctx.out_dir / "points.csv", kPointsHeader);
  CsvWriter bands(ctx.out_dir / "bands.csv", kBandsHeader);
  CsvWriter verdicts(ctx.out_dir / "verdicts.csv", kVerdictsHeader);
  CsvWriter costs(ctx.out_dir / "costs.csv", kCostsHeader);
  nlohmann::json reference = nlohmann::json::array();
  for (const auto& rows : results)
    for (const Row& tagged : rows) {
      const std::string tag = std::get<std::string>(tagged.front());
      const Row row(tagged.begin() + 1, tagged.end());
      if (tag == "points") points.Row(row);
      else if (tag == "bands") bands.Row(row);
      else if (tag == "verdicts") verdicts.Row(row);
      else if (tag == "costs") costs.Row(row);
      else
        reference.push_back({{"N", std::get<std::int64_t>(row[0])}, {"active", std::get<double>(row[1])},
                             {"e_pos_max", std::get<double>(row[2])}, {"e_pos_mean", std::get<double>(row[3])},
                             {"active_vehicles", std::get<double>(row[4])}});
    }
  points.Close();
  bands.Close();
  verdicts.Close();
  costs.Close();
  ctx.meta["scenario"] = "step (the swarm's default), SPEC 1.8 with params.active and params.seed";
  ctx.meta["metric"] = "per vehicle e_i = max over the output times of |s_i - s_ref,i|_2 in metres; "
                       "e_pos_max = max_i e_i, e_pos_mean = mean_i e_i";
  ctx.meta["reference"] = fmt::format("classic rk4 on the batched RHS in steps <= {} landing on every "
                                      "output and start time (studies/fleet.cc SegmentedRk4)",
                                      st.reference_h);
  ctx.meta["reference_error"] = reference;  // rk4 at 2 reference_h against the reference
  ctx.meta["reference_error_note"] = "rk4 at 2 reference_h against the reference: an upper "
                                     "estimate of the reference's own error";
  ctx.meta["erk-global"] = "mr-fleet with max_classes = 1: the adaptive bs32 pair with one global "
                           "step on the batched path, landing on every start time as on a stop "
                           "time (methods/mr_fleet.h)";
  ctx.meta["skipped"] = fmt::format(
      "sweeps (points, bands, verdicts) only for N <= fleet.sweep_max_N = {}; cvode/klu, "
      "cvode/gmres and mri-adaptive/active-fast only for N <= fleet.solver_max_N = {} (scalar "
      "path: minutes at larger N); erk-global/bs32 only where (start times) x N <= "
      "fleet.erk_global_max_work = {:g} (it lands on every start time with one global step: "
      "its cost grows as that product; 21-25 s CPU a run at N = 10^4, active 1), in the sweeps "
      "and in costs.csv; mri-adaptive not at active = 1 (no slow group); costs.csv's other "
      "lines at every N",
      st.sweep_max_N, st.solver_max_N, st.erk_global_max_work);
  ctx.meta["peak_rss_note"] = "peak_rss_mb is the process's peak so far (getrusage), monotone "
                              "over the rows in run order";
  ctx.meta["batched_path"] = [&] {
    const auto problem = BuildProblem(ctx.registry, FleetConfig(ctx, st, 1, 0.0, st.t_final));
    const auto* typed = AsTyped<kDynamic>(*problem);
    const auto* batch = typed ? dynamic_cast<const BatchedSystem*>(&typed->system()) : nullptr;
    return batch ? batch->batched_path() : std::string("none");
  }();
}

const std::vector<std::string>& FleetSettingsKeys() { return Keys(); }

}  // namespace quadmr
