// Study `work-precision` (beyond the paper, SPEC 4.5): every integrator over a sweep of
// steps or tolerances on the scenarios `step` and `aggressive` (a model without them:
// its own default scenario); error against cost.
//
// Error: SPEC 3's global state error (max over the output grid of the max-norm of the
// error scaled per component by max_t |y_ref,i| + 1e-3) against the exact reference
// (CVODE BDF, rtol = atol = 1e-12) on a common output grid, output_dt = 0.1 by default:
// every swept step divides it, so each fixed-step method is compared on mesh points it
// computed, and adaptive methods reach the grid by their own stop/dense output.
// Cost: wall time of runs without output after an untimed warm-up (min and median), and
// RHS component evaluations (also as full-RHS equivalents, components / 12).
// Adaptive tolerances are swept with atol = rtol.
//
// Lines (method names identify the method): rk4, euler (over h); mr-euler-<strategy>/m=<m>
// on every registered partition (over H); arkode-erk/<table> (over rtol);
// arkode-mri/<coupling> on the partitions of mri_partitions (default: those with fast
// states and the model's additive splits "split:NAME"; over H, fixed m; with
// /<inner table> when mri_inner_table or the entry "COUPLING/INNER_TABLE" of
// mri_couplings chooses one, e.g. a DIRK table for a stiff fast group);
// cvode/<method> (over rtol); the hand-written adaptive multirate methods (traits
// hand_written, adaptive, multirate: mri-adaptive) as <name>/<coupling> for the couplings
// of adaptive_mr_couplings on the partitions of mri_partitions (over rtol = atol,
// adaptive_mr_rtol), with "/dirk" for the implicit inner method (adaptive_mr_inner);
// the single-rate additive methods (traits additive, adaptive, not multirate:
// arkode-imex) as <name>/<table> for the tables of imex_tables (ARK324L2SA, ARK436L2SA;
// --quick: the first) on the partitions of
// imex_partitions (default: mri_partitions'), over rtol = atol (imex_rtol); the
// hand-written adaptive single-rate methods (traits hand_written, adaptive, not
// multirate: the same-code baselines esdirk, erk-adaptive) on the whole state over
// rtol = atol at mri-adaptive's tolerances (adaptive_mr_rtol).  A failed point keeps its
// status and reason.
//
// e_pos: SPEC 3's max position relative error against the same exact reference on the
// same output grid (the method's own output mesh), so that the curves can be drawn in
// the metric of Table 2 and Fig. 4 too.
//
// Files: points.csv `method,partition,parameter,error,e_pos,time_us,rhs_evals,status`
// (SPEC 6.3) then scenario, m, parameter_name, time_us_median, rhs_full_equivalents,
// steps_slow, steps_fast, jacobian_evals (CVODE's Newton iterations use the analytic
// Jacobian, which the RHS count does not include), runs, reason, the timing's interval,
// extended, then the rest of the cost beyond wall time (runs/cost_columns.h: linear_setups,
// linear_solves, steps, rejected_steps, overhead_us_per_step) and the scenario's
// rhs_time_us (also in meta.json).
// pareto.csv, per scenario, metric (`error` = global state error, `e_pos`) and cost
// measure (time_us = minimum of the runs, rhs_evals): the Pareto front (kind = front)
// and, for each decade 1e-1, 1e-2, ... (none above 1e-1) down to lowest_decade, the
// cheapest point with error <= target (kind = cheapest), the cheapest point of another
// family (runner_up: rk4, euler, arkode-erk, cvode, mr-euler, arkode-mri), factor =
// runner-up cost / winner cost and verdict = `win` or `tie` by SPEC 3's rule (factor - 1
// <= tie_band = max(20 %, both points' run-to-run spread (median - min) / min); a count
// of RHS evaluations has no spread); `win` with an empty runner-up: no other family
// reaches the decade.  short_families lists (';'-separated) the families whose sweep
// stops short of the decade; a decade no point reaches is a kind = unreached row.
// The `error` column holds the row's metric.
// kpr_orders.csv (the built-in models only, not a user's) `method,h,error,observed_order`
// then m, status, published_error,
// published_file: convergence on kpr against its analytic solution (comparison/kpr_orders.h;
// error = ark_kpr_mri.c's RMS total error; h = the slow step of a multirate method,
// fast step h / m) for euler, rk4, mr-euler-<strategy>/m=kpr_m and arkode-mri/<coupling>/
// <inner table> (MIS_KW3/rk3, MRI_GARK_ERK33a/rk3, MRI_GARK_ERK45a/rk4 and /rk3), with
// SUNDIALS' published total error of the installed example outputs (kpr_examples_dir)
// where coupling, inner table, hs and hs / hf match.

#include <algorithm>
#include <fmt/format.h>
#include <functional>
#include <limits>
#include <set>

#include "analysis/eigen_analysis.h"
#include "comparison/kpr_orders.h"
#include "comparison/crossover_bands.h"
#include "comparison/pareto.h"
#include "comparison/run_support.h"
#include "comparison/split.h"
#include "comparison/sweep.h"
#include "evaluation/references.h"
#include "comparison/cost_columns.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

// One curve of the plot and one of its points (comparison/sweep.h, shared with the
// crossover study).
using Line = SweepLine;
using Point = SweepMeasurement;

// "ARKODE_DORMAND_PRINCE_7_4_5" -> "DORMAND_PRINCE_7_4_5" for method labels.
std::string WithoutArkodePrefix(const std::string& name) {
  const std::string prefix = "ARKODE_";
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

std::vector<double> Decades(int from, int to) {  // 1e-from .. 1e-to
  std::vector<double> v;
  for (int k = from; k <= to; ++k) v.push_back(std::pow(10.0, -k));
  return v;
}

struct Settings {
  std::vector<std::string> scenarios;
  double output_dt = 0.1;
  double lowest_decade = 1e-10;  // the cheapest-per-decade summary goes down to it
  KprOrderSettings kpr;
  bool kpr_orders = true;  // RunsKprOrders
  int runs = 7, warmup = 1;
  bool position = true;  // the model has x, y, z (else e_pos is nan: only the global error)
  std::vector<Line> lines;
};

// The hand-written single-rate fixed-step integrators (euler, heun, rk4, ...), chosen
// from the registry by their traits: a new one gets a line without an edit here.
std::vector<const IntegratorInfo*> SingleRateFixedStepMethods() {
  std::vector<const IntegratorInfo*> out;
  for (const auto& info : IntegratorCatalog())
    if (info.traits.hand_written && info.traits.fixed_step && !info.traits.multirate &&
        !info.traits.adaptive)  // (the adaptive ones: AddSameCodeBaselineLines, over rtol)
      out.push_back(&info);
  return out;
}

// The settings key of a single-rate method's step sweep: `rk4_h`, `euler_h`, `heun_h`.
std::string StepSweepKey(const IntegratorInfo& info) {
  std::string key = info.name + "_h";
  std::replace(key.begin(), key.end(), '-', '_');
  return key;
}

// kpr's orders: every swept step divides its output grid (0.1), m = the example's w.
// The published runs are at H = 0.01, 0.005, 0.002; below 0.001 the fourth-order
// couplings reach round-off (errors near 1e-12) and the observed order says nothing.
void ReadKprSettings(StudySettings& s, bool quick, KprOrderSettings& k) {
  k.h = s.Numbers("kpr_h", quick ? std::vector<double>{0.01, 0.005, 0.002}
                                 : std::vector<double>{0.01, 0.005, 0.002, 0.001});
  for (double h : k.h) RequireWholeMultiple("work-precision.kpr_h", h, 0.1, "kpr's output_dt =");
  k.m = s.Integer("kpr_m", 100);
  if (k.m < 1) throw InputError(fmt::format("work-precision.kpr_m: must be >= 1 (got {})", k.m));
  k.mr_strategies = StrategyNames();
  k.mri = {{"MIS_KW3", "rk3"}, {"MRI_GARK_ERK33a", "rk3"}, {"MRI_GARK_ERK45a", "rk4"},
           {"MRI_GARK_ERK45a", "rk3"}};
  k.examples_dir = s.String("kpr_examples_dir",
                            "/usr/share/doc/libsundials-dev/examples/arkode/C_serial");
}

void WriteKprOrders(const std::filesystem::path& path, const std::vector<KprOrderRow>& rows) {
  CsvWriter csv(path, {"method", "h", "error", "observed_order", "m", "status",
                       "published_error", "published_file"});
  for (const auto& r : rows)
    csv.Row({r.method, r.h, r.error, r.observed_order, std::int64_t{r.m}, r.status,
             r.published_error.value_or(std::numeric_limits<double>::quiet_NaN()),
             r.published_file});
}

// The scenarios by default: SPEC 4.5's `step` and `aggressive` where the model has
// them (the quadrotors); on a model with neither (kpr, a user's model) the config's
// scenario, which is the model's default one unless `scenario` was set (issue 36).
std::vector<std::string> DefaultScenarios(const Registry& registry, const Config& config) {
  const std::vector<std::string> names = registry.scenario_names(config.model);
  std::vector<std::string> out;
  for (const char* sc : {"step", "aggressive"})
    if (std::find(names.begin(), names.end(), sc) != names.end()) out.push_back(sc);
  if (out.empty()) out.push_back(config.scenario);
  return out;
}

// kpr's orders (comparison/kpr_orders.h) check the integrators against ark_kpr_mri.c's
// published errors: run on kpr itself and on the other built-in models (the main job's
// work-precision, which runs on the quadrotor, has always carried them), never on a
// model a user registered, about which they say nothing (issue 36).
bool RunsKprOrders(const std::string& model) {
  static const std::vector<std::string> built_in = Registry::BuiltIn().model_names();
  return std::find(built_in.begin(), built_in.end(), model) != built_in.end();
}

// Scenarios, output grid, repetitions, the decade summary's floor and kpr's orders.
void ReadCommonSettings(StudyContext& ctx, StudySettings& s, Settings& st) {
  st.scenarios = s.Strings("scenarios", DefaultScenarios(ctx.registry, ctx.config));
  const std::vector<std::string> valid = ctx.registry.scenario_names(ctx.config.model);
  for (const auto& sc : st.scenarios)
    if (std::find(valid.begin(), valid.end(), sc) == valid.end())
      ThrowUnknownChoice("work-precision.scenarios", sc, valid);
  st.kpr_orders = RunsKprOrders(ctx.config.model);
  st.output_dt = s.Number("output_dt", 0.1);
  st.lowest_decade = s.Number("lowest_decade", 1e-10);
  if (!(st.lowest_decade > 0 && st.lowest_decade <= 0.1))
    throw InputError(fmt::format("work-precision.lowest_decade: must be in (0, 0.1] (got {})",
                                 st.lowest_decade));
  st.runs = s.Integer("runs", ctx.quick ? 3 : 7);  // SPEC 3: >= 7 in full runs (98.4 %)
  st.warmup = s.Integer("warmup", 1);
  if (st.runs < 1 || st.warmup < 0)
    throw InputError("work-precision.runs: must be >= 1 (and work-precision.warmup >= 0)");
  ReadKprSettings(s, ctx.quick, st.kpr);
}

}  // namespace

// The fixed keys, then one step sweep per registered single-rate method (`heun_h`).
const std::vector<std::string>& WorkPrecisionSettingsKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"adaptive_mr_couplings", "adaptive_mr_inner",
                                   "adaptive_mr_rtol", "cvode_methods", "cvode_rtol",
                                   "erk_rtol", "erk_tables", "imex_partitions", "imex_rtol",
                                   "imex_tables",
                                   "kpr_examples_dir", "kpr_h", "kpr_m", "lowest_decade",
                                   "mr_H", "mr_m", "mr_strategies", "mri_H", "mri_couplings",
                                   "mri_inner_table", "mri_m", "mri_partitions", "output_dt",
                                   "runs", "scenarios", "warmup"};
    for (const IntegratorInfo* info : SingleRateFixedStepMethods())
      k.push_back(StepSweepKey(*info));
    std::sort(k.begin(), k.end());
    return k;
  }();
  return keys;
}

namespace {

// The sweeps of [work-precision] with their defaults (--quick: two points each).
struct Sweeps {
  std::vector<std::vector<double>> single_h;  // per SingleRateFixedStepMethods()
  std::vector<double> mr_H, erk_rtol, mri_H, cvode_rtol, adaptive_mr_rtol, imex_rtol;
  std::vector<std::string> adaptive_mr_couplings, adaptive_mr_inner, imex_tables, imex_partitions;
  std::vector<int> mr_m;
  int mri_m = 4;
  std::vector<std::string> strategies, erk_tables, mri_couplings, cvode_methods, mri_partitions;
  std::optional<std::string> mri_inner;
  std::vector<Partition> partitions;
};

// Step sweeps of the single-rate methods: a higher-order method's default is rk4's, a
// first-order one's reaches smaller steps (euler's).
std::vector<std::vector<double>> ReadSingleRateSweeps(StudySettings& s, bool q) {
  const std::vector<double> high_order_h =
      q ? std::vector<double>{0.02, 0.005}
        : std::vector<double>{0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001};
  const std::vector<double> first_order_h =
      q ? std::vector<double>{0.01, 0.001}
        : std::vector<double>{0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 0.0005, 0.0002};
  std::vector<std::vector<double>> out;
  for (const IntegratorInfo* info : SingleRateFixedStepMethods())
    out.push_back(
        s.Numbers(StepSweepKey(*info), info->traits.order <= 1 ? first_order_h : high_order_h));
  return out;
}

Sweeps ReadSweeps(StudyContext& ctx, StudySettings& s) {
  const bool q = ctx.quick;
  Sweeps w;
  w.single_h = ReadSingleRateSweeps(s, q);
  w.mr_H = s.Numbers("mr_H", q ? std::vector<double>{0.05, 0.01}
                               : std::vector<double>{0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001,
                                                     0.0005, 0.0002});
  w.mr_m = s.Integers("mr_m", {2, 4, 8});
  w.strategies = s.Strings("mr_strategies", StrategyNames());
  w.erk_tables = s.Strings("erk_tables",
                           {"ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_BOGACKI_SHAMPINE_4_2_3"});
  w.erk_rtol = s.Numbers("erk_rtol", q ? std::vector<double>{1e-4, 1e-7} : Decades(3, 10));
  w.mri_couplings = s.Strings("mri_couplings", {"MIS_KW3", "MRI_GARK_ERK45a"});
  w.mri_H = s.Numbers("mri_H", q ? std::vector<double>{0.05, 0.01}
                                 : std::vector<double>{0.1, 0.05, 0.02, 0.01, 0.005, 0.002});
  w.mri_m = s.Integer("mri_m", 4);
  w.mri_inner =
      s.Has("mri_inner_table") ? std::optional(s.String("mri_inner_table", "")) : std::nullopt;
  w.adaptive_mr_rtol =
      s.Numbers("adaptive_mr_rtol", q ? std::vector<double>{1e-4, 1e-7} : Decades(3, 10));
  w.adaptive_mr_couplings = s.Strings("adaptive_mr_couplings", {"ERK33a", "ERK45a"});
  // The inner methods of mri-adaptive: the explicit pair, and the implicit one (dirk).
  w.adaptive_mr_inner = s.Strings("adaptive_mr_inner", {"erk", "dirk"});
  w.imex_tables = s.Strings("imex_tables", q ? std::vector<std::string>{"ARK324L2SA"}
                                             : std::vector<std::string>{"ARK324L2SA", "ARK436L2SA"});
  w.imex_rtol = s.Numbers("imex_rtol", q ? std::vector<double>{1e-4, 1e-7} : Decades(3, 10));
  w.cvode_methods = s.Strings("cvode_methods", {"BDF"});
  w.cvode_rtol = s.Numbers("cvode_rtol", q ? std::vector<double>{1e-4, 1e-8} : Decades(3, 10));
  // Partitions: every registered one for the multirate Euler lines; MRIStep on all but
  // `none` (an additive split with an empty fast part is just the slow method).
  w.partitions = StudyPartitions(ctx.registry, ctx.config,
                                 ReadSuggestedPartition(ctx.results_dir, ctx.registry, ctx.config));
  std::vector<std::string> mri_default;
  for (const auto& p : w.partitions)
    if (p.fast != 0) mri_default.push_back(p.name);
  // ... and on the model's additive splits ("split:NAME", core/additive_split.h).
  for (auto& name : SplitPartitionNames(ctx.registry.model(ctx.config.model)))
    mri_default.push_back(std::move(name));
  w.mri_partitions = s.Strings("mri_partitions", mri_default);
  // arkode-imex: the fast group implicit, so the same partitions as MRIStep.
  w.imex_partitions = s.Strings("imex_partitions", mri_default);
  return w;
}

void CheckSweeps(const Sweeps& w, double output_dt) {
  std::vector<std::pair<std::string, std::vector<double>>> steps = {{"mr_H", w.mr_H},
                                                                    {"mri_H", w.mri_H}};
  const auto methods = SingleRateFixedStepMethods();
  for (size_t i = 0; i < methods.size(); ++i)
    steps.emplace_back(StepSweepKey(*methods[i]), w.single_h[i]);
  for (const auto& [field, values] : steps)
    for (double v : values)
      RequireWholeMultiple("work-precision." + field, v, output_dt, "work-precision.output_dt =");
  for (int m : w.mr_m)
    if (m < 1) throw InputError(fmt::format("work-precision.mr_m: must be >= 1 (got {})", m));
  // Tolerances (rtol = atol) of the adaptive lines: in (0, 1) as integrator.rtol.
  for (const auto& [field, values] :
       {std::pair{"cvode_rtol", &w.cvode_rtol}, std::pair{"erk_rtol", &w.erk_rtol},
        std::pair{"adaptive_mr_rtol", &w.adaptive_mr_rtol}})
    for (double v : *values)
      if (!(v > 0 && v < 1))
        throw InputError(fmt::format("work-precision.{}: must be in (0, 1) (got {})", field, v));
}

using AddLine = std::function<void(std::string method, Partition p, int m, std::string pname,
                                   std::vector<double> values,
                                   std::function<IntegratorOptions(double)> make)>;

// The hand-written methods: each single-rate one over h, each multirate strategy over H
// for every m and partition.
void AddHandWrittenLines(const Sweeps& w, const Partition& single, const AddLine& add) {
  const auto methods = SingleRateFixedStepMethods();
  for (size_t i = 0; i < methods.size(); ++i) {
    const std::string name = methods[i]->name;
    add(name, single, 1, "h", w.single_h[i],
        [name](double h) { return SingleStepOptions(name, h); });
  }
  for (const auto& strategy : w.strategies) {
    const std::string integrator = StrategyIntegrator("work-precision.mr_strategies", strategy);
    for (int m : w.mr_m)
      for (const auto& p : w.partitions)
        add(fmt::format("{}/m={}", integrator, m), p, m, "H", w.mr_H,
            [integrator, m](double H) { return MultirateOptions(integrator, H, m); });
  }
}

// The SUNDIALS methods: arkode-erk per table and cvode per method over rtol = atol,
// arkode-mri per coupling and partition over H.
void AddSundialsLines(const StudyContext& ctx, const Sweeps& w, const Partition& single,
                      const AddLine& add) {
  auto tolerance = [](std::string name, std::string key, std::string value) {
    return [name, key, value](double rtol) {
      IntegratorOptions o;
      o.name = name;
      o.rtol = o.atol = rtol;
      (key == "table" ? o.table : o.method) = value;
      return o;
    };
  };
  for (const auto& table : w.erk_tables)
    add("arkode-erk/" + WithoutArkodePrefix(table), single, 1, "rtol", w.erk_rtol,
        tolerance("arkode-erk", "table", table));
  auto partition_named = [&](const std::string& name) {
    for (const auto& p : w.partitions)
      if (p.name == name) return p;
    return ctx.registry.partition(ctx.config.model, name);  // unknown: lists the valid ones
  };
  const int m = w.mri_m;
  for (const auto& entry : w.mri_couplings) {
    // "COUPLING" or "COUPLING/INNER_TABLE" (e.g. MIS_KW3/ARKODE_SDIRK_2_1_2: a DIRK
    // inner stepper); the line's name carries the inner table whenever one is chosen.
    const auto slash = entry.find('/');
    const std::string coupling = entry.substr(0, slash);
    const std::optional<std::string> inner =
        slash != std::string::npos ? std::optional(entry.substr(slash + 1)) : w.mri_inner;
    // (append, not operator+ on a literal and a temporary: GCC 12's false -Wrestrict)
    std::string method = "arkode-mri/";
    method.append(WithoutArkodePrefix(coupling));
    if (inner) method.append("/").append(WithoutArkodePrefix(*inner));
    for (const auto& pname : w.mri_partitions)
      add(method, partition_named(pname), m, "H", w.mri_H, [coupling, m, inner](double H) {
        IntegratorOptions o = MultirateOptions("arkode-mri", H, m);
        o.coupling = coupling;
        o.inner_table = inner;
        return o;
      });
  }
  // CVODE on a model with a sparse Jacobian: Newton through KLU on its pattern (issue 36).
  const bool sparse = ctx.registry.model(ctx.config.model).capabilities.sparse_jacobian;
  for (const auto& method : w.cvode_methods)
    add("cvode/" + method, single, 1, "rtol", w.cvode_rtol,
        [sparse, options = tolerance("cvode", "method", method)](double rtol) {
          IntegratorOptions o = options(rtol);
          if (sparse) o.linear_solver = "klu";
          return o;
        });
}

// The hand-written adaptive multirate methods, chosen by their traits, per coupling
// and partition over rtol = atol.
void AddAdaptiveMultirateLines(const StudyContext& ctx, const Sweeps& w, const AddLine& add) {
  for (const auto& info : IntegratorCatalog()) {
    const IntegratorTraits& t = info.traits;
    if (!(t.hand_written && t.adaptive && t.multirate) || t.batched_items) continue;
    const std::vector<std::string> couplings =
        info.takes("coupling") ? w.adaptive_mr_couplings : std::vector<std::string>{""};
    const std::vector<std::string> inners =
        info.takes("inner") ? w.adaptive_mr_inner : std::vector<std::string>{"erk"};
    for (const auto& coupling : couplings)
      for (const auto& inner : inners)
      for (const auto& pname : w.mri_partitions) {
        std::string method = info.name;
        if (!coupling.empty()) method.append("/").append(coupling);
        // The default inner method keeps the line's name; another is appended.
        if (inner != "erk") method.append("/").append(inner);
        const auto known = std::find_if(w.partitions.begin(), w.partitions.end(),
                                        [&](const Partition& q) { return q.name == pname; });
        add(method,
            known != w.partitions.end() ? *known
                                        : ctx.registry.partition(ctx.config.model, pname),
            0, "rtol",
            w.adaptive_mr_rtol, [name = info.name, coupling, inner](double rtol) {
              IntegratorOptions o;
              o.name = name;
              if (!coupling.empty()) o.coupling = coupling;
              if (inner != "erk") o.inner = inner;
              o.rtol = o.atol = rtol;
              return o;
            });
      }
  }
}

// The same-code single-rate baselines (esdirk, erk-adaptive; methods/esdirk.h), chosen by
// their traits, over mri-adaptive's tolerances so that the two compare point by point.
void AddSameCodeBaselineLines(const Sweeps& w, const Partition& single, const AddLine& add) {
  for (const auto& info : IntegratorCatalog()) {
    const IntegratorTraits& t = info.traits;
    if (!(t.hand_written && t.adaptive && !t.multirate)) continue;
    add(info.name, single, 1, "rtol", w.adaptive_mr_rtol, [name = info.name](double rtol) {
      IntegratorOptions o;
      o.name = name;
      o.rtol = o.atol = rtol;
      return o;
    });
  }
}

// The single-rate additive (IMEX) methods, chosen by their traits (arkode-imex): per
// table and partition (the fast group implicit) over rtol = atol (imex_rtol).
void AddImexLines(const StudyContext& ctx, const Sweeps& w, const AddLine& add) {
  for (const auto& info : IntegratorCatalog()) {
    const IntegratorTraits& t = info.traits;
    if (!(t.additive && t.adaptive && !t.multirate && !t.hand_written)) continue;
    const std::vector<std::string> tables =
        info.takes("table") ? w.imex_tables : std::vector<std::string>{""};
    for (const auto& table : tables)
      for (const auto& pname : w.imex_partitions) {
        std::string method = info.name;
        if (!table.empty()) method.append("/").append(WithoutArkodePrefix(table));
        const auto known = std::find_if(w.partitions.begin(), w.partitions.end(),
                                        [&](const Partition& q) { return q.name == pname; });
        add(method,
            known != w.partitions.end() ? *known
                                        : ctx.registry.partition(ctx.config.model, pname),
            0, "rtol", w.imex_rtol, [name = info.name, table](double rtol) {
              IntegratorOptions o;
              o.name = name;
              if (!table.empty()) o.table = table;
              o.rtol = o.atol = rtol;
              return o;
            });
      }
  }
}

Settings ReadSettings(StudyContext& ctx) {
  StudySettings s(ctx.config, "work-precision", WorkPrecisionSettingsKeys());
  Settings st;
  ReadCommonSettings(ctx, s, st);
  st.position = ctx.registry.model(ctx.config.model).capabilities.position;
  const Sweeps w = ReadSweeps(ctx, s);
  ctx.meta["settings"] = s.resolved();
  CheckSweeps(w, st.output_dt);
  const Partition single{"none", static_cast<int>(ctx.registry.model(ctx.config.model)
                                                      .state_names.size()), 0};
  const AddLine add = [&](std::string method, Partition p, int m, std::string pname,
                          std::vector<double> values,
                          std::function<IntegratorOptions(double)> make) {
    st.lines.push_back({std::move(method), std::move(p), m, std::move(pname), std::move(values),
                        std::move(make)});
  };
  AddHandWrittenLines(w, single, add);
  AddSundialsLines(ctx, w, single, add);
  AddAdaptiveMultirateLines(ctx, w, add);
  AddImexLines(ctx, w, add);
  AddSameCodeBaselineLines(w, single, add);
  return st;
}

// rhs_time_us: per scenario, one full RHS evaluation timed in the same run.
void WritePoints(const std::filesystem::path& path, const std::vector<Point>& points, int dim,
                 const std::map<std::string, double>& rhs_time_us) {
  std::vector<std::string> header = {
      "method", "partition", "parameter", "error", "e_pos", "time_us",
      "rhs_evals", "status", "scenario", "m", "parameter_name", "time_us_median",
      "rhs_full_equivalents", "steps_slow", "steps_fast", "jacobian_evals", "runs",
      "reason", "time_us_ci95_low", "time_us_ci95_high", "time_us_ci_level",
      "extended"};
  // Appended (SPEC 6.3): the rest of the cost beyond wall time (runs/cost_columns.h;
  // the two columns this file had keep their place) and the scenario's RHS time.
  const std::vector<std::string> had = {"rhs_full_equivalents", "jacobian_evals"};
  for (auto name : CostColumnNames(had)) header.push_back(std::move(name));
  header.push_back("rhs_time_us");
  CsvWriter csv(path, header);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& p : points) {
    const bool timed = !p.timing.samples_us.empty();
    std::vector<CsvWriter::Cell> row = {
        p.method, p.partition, p.parameter, p.error, p.e_pos, timed ? p.timing.min_us : nan,
        p.stats.rhs_components(), p.status, p.scenario, std::int64_t{p.m}, p.parameter_name,
        timed ? p.timing.median_us : nan, p.stats.full_rhs_equivalents(dim),
        p.stats.steps_slow, p.stats.steps_fast, p.stats.jacobian_evals,
        static_cast<std::int64_t>(p.timing.samples_us.size()), p.reason,
        timed ? p.timing.ci95_low_us : nan, timed ? p.timing.ci95_high_us : nan,
        timed ? p.timing.ci_level : nan, std::int64_t{p.extended ? 1 : 0}};
    const double rhs_us = rhs_time_us.count(p.scenario) ? rhs_time_us.at(p.scenario) : nan;
    const std::vector<CsvWriter::Cell> cost =
        CostCells(CostOfRun(p.stats, dim, timed ? p.timing.median_us : nan, rhs_us), had);
    row.insert(row.end(), cost.begin(), cost.end());
    row.emplace_back(std::in_place_type<double>, rhs_us);
    csv.Row(row);
  }
}

// One (scenario, metric, cost measure) block of pareto.csv.
class ParetoBlock {
 public:
  ParetoBlock(CsvWriter& csv, std::vector<const Point*> points, std::string scenario,
              std::string metric, std::string measure)
      : csv_(csv), points_(std::move(points)), scenario_(std::move(scenario)),
        metric_(std::move(metric)), measure_(std::move(measure)) {
    for (const Point* p : points_) cost_points_.push_back(quadmr::ToCostPoint(*p, metric_, measure_));
  }

  void WriteFront() {
    for (size_t i : ParetoFront(cost_points_)) {
      const Point& p = *points_[i];
      const Cost c = PointCost(p, measure_);
      csv_.Row({scenario_, measure_, "front", kNan, p.method, p.partition, p.parameter,
                cost_points_[i].error, cost_points_[i].cost,
                p.timing.samples_us.empty() ? kNan : p.timing.median_us, p.stats.rhs_components(),
                "", "", kNan, kNan, kNan, kNan, metric_, "", kNan, "", c.low, c.high, "swept",
                kNan, kNan, kNan, kNan, c.level, kNan, kNan, std::int64_t{0}});
    }
  }

  // The decade rows (SPEC 3: every line's cost interpolated at the decade from two of
  // its own bracketing points); returns them for meta.json.
  nlohmann::json WriteCheapest(double lowest_decade) {
    nlohmann::json meta = nlohmann::json::array();
    double min_error = std::numeric_limits<double>::infinity();
    for (const auto& c : cost_points_)
      if (std::isfinite(c.cost) && c.error > 0) min_error = std::min(min_error, c.error);
    if (!std::isfinite(min_error)) return meta;
    const int k_low = std::min(static_cast<int>(std::ceil(std::log10(min_error) - 1e-12)),
                               static_cast<int>(std::round(std::log10(lowest_decade))));
    for (int k = -1; k >= k_low; --k) {
      const double target = std::pow(10.0, k);
      const std::vector<LineAtTarget> ranked = RankAtTarget(points_, metric_, measure_, target);
      std::set<std::string> present, reaching;
      for (const auto& l : ranked) {
        present.insert(MethodFamily(l.method, l.partition));
        if (l.reached) reaching.insert(MethodFamily(l.method, l.partition));
      }
      std::vector<std::string> short_families;
      std::set_difference(present.begin(), present.end(), reaching.begin(), reaching.end(),
                          std::back_inserter(short_families));
      if (ranked.empty() || !ranked.front().reached) {
        csv_.Row({scenario_, measure_, "unreached", target, "", "", kNan, kNan, kNan, kNan, kNan,
                  "", "", kNan, kNan, kNan, kNan, metric_, "", kNan, Join(short_families), kNan,
                  kNan, "not reached", kNan, kNan, kNan, kNan, kNan, kNan, kNan, std::int64_t{0}});
        meta.push_back({{"error_target", target}, {"reached", false}});
        continue;
      }
      const LineAtTarget& best = ranked.front();
      const std::string family = MethodFamily(best.method, best.partition);
      const LineAtTarget* runner = nullptr;
      for (const auto& l : ranked)
        if (l.reached && MethodFamily(l.method, l.partition) != family) {
          runner = &l;
          break;
        }
      Factor f;
      std::string verdict = "win";
      if (runner) {
        f = CostFactor(runner->cost, best.cost);
        if (!Wins(f)) verdict = "tie";
      }
      const double band = (runner ? WinThreshold(f) : measure_ == "time_us" ? kWinFactor
                                                                             : kWinFactorWithoutInterval) - 1;
      csv_.Row({scenario_, measure_, "cheapest", target, best.method, best.partition,
                best.parameter, target, best.cost.value, OtherMeasure(best, "time_us", target),
                OtherMeasure(best, "rhs_evals", target), runner ? runner->method : "",
                runner ? runner->partition : "", runner ? runner->parameter : kNan,
                runner ? target : kNan, runner ? runner->cost.value : kNan, f.value, metric_,
                verdict, band, Join(short_families), best.cost.low, best.cost.high, best.basis,
                runner ? runner->cost.low : kNan, runner ? runner->cost.high : kNan, f.low,
                f.high, best.cost.level, runner ? runner->cost.level : kNan, f.level,
                std::int64_t{runner && NearThreshold(f) ? 1 : 0}});
      meta.push_back({{"error_target", target}, {"reached", true}, {"method", best.method},
                      {"partition", best.partition}, {"parameter", best.parameter},
                      {"error", target}, {"cost", best.cost.value},
                      {"cost_ci95", {best.cost.low, best.cost.high}}, {"verdict", verdict},
                      {"factor_over_runner_up", runner ? f.value : kNan},
                      {"factor_ci95", {runner ? f.low : kNan, runner ? f.high : kNan}},
                      {"factor_ci_level", runner ? f.level : kNan},
                      {"near_threshold", runner && NearThreshold(f)}});
    }
    return meta;
  }

 private:
  static constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

  // The same line's cost in `measure` at the target (time and count of one row).
  double OtherMeasure(const LineAtTarget& l, const std::string& measure, double target) const {
    std::vector<const Point*> line;
    for (const Point* p : points_)
      if (p->method == l.method && p->partition == l.partition) line.push_back(p);
    return CostAtTarget(line, metric_, measure, target).cost.value;
  }
  static std::string Join(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ";") + s;
    return out;
  }

  CsvWriter& csv_;
  std::vector<const Point*> points_;
  std::vector<CostPoint> cost_points_;
  std::string scenario_, metric_, measure_;
};

void WritePareto(const std::filesystem::path& path, const std::vector<Point>& points,
                 const Settings& st, nlohmann::json& meta) {
  CsvWriter csv(path, {"scenario", "cost_measure", "kind", "error_target", "method", "partition",
                       "parameter", "error", "cost", "time_us", "rhs_evals", "runner_up",
                       "runner_up_partition", "runner_up_parameter", "runner_up_error",
                       "runner_up_cost", "factor", "metric", "verdict", "tie_band",
                       "short_families", "cost_ci95_low", "cost_ci95_high", "basis",
                       "runner_up_cost_ci95_low", "runner_up_cost_ci95_high", "factor_ci95_low",
                       "factor_ci95_high",
                       // Appended (issue 32): the intervals' coverage (SPEC 3's ci_level) and
                       // whether the verdict's bound lies within 5 % of its threshold.
                       "cost_ci_level", "runner_up_cost_ci_level", "factor_ci_level",
                       "near_threshold"});
  for (const auto& scenario : st.scenarios) {
    std::vector<const Point*> sub;
    for (const auto& p : points)
      if (p.scenario == scenario && p.status == "ok") sub.push_back(&p);
    for (const std::string metric : {"error", "e_pos"})
      for (const std::string measure : {"time_us", "rhs_evals"}) {
        ParetoBlock block(csv, sub, scenario, metric, measure);
        block.WriteFront();
        meta["cheapest"][metric][scenario][measure] = block.WriteCheapest(st.lowest_decade);
      }
  }
  meta["tie_rule"] =
      "costs to reach error <= the decade on each line's lower envelope: interpolated log-log "
      "between the two runs that bracket it, or the cheapest run's own cost when it is already "
      "as accurate (not reached only when no run is); time = median of "
      "interleaved repetitions with a distribution-free interval (coverage: cost_ci_level, "
      "1 - 2^(1-n) for the min-max of n runs); factor = runner-up / cheapest with interval "
      "[low / high, high / low] (coverage factor_ci_level, by the union bound; near_threshold "
      "where its bound lies within 5 % of 1.1); 'win' only when the whole interval lies "
      "above 1.1 (RHS counts: the factor above 1.2), else 'tie'; the runner-up is of another "
      "family (rk4, euler, heun, arkode-erk, cvode, mr-euler, arkode-mri; mr-euler on a "
      "partition without fast states counts as euler)";
}

}  // namespace

namespace {
// The fixed-step points' steps, summed over the sweep (adaptive points: not known
// before they run).
void RequireSweepWithinLimits(const StudyContext& ctx, const Settings& st) {
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  const double span = problem->t_final() - problem->t0();
  double steps = 0;
  for (const auto& line : st.lines)
    if (line.parameter_name == "h" || line.parameter_name == "H")
      for (double v : line.values) steps += span / v * line.m;
  ctx.config.limits.RequireSteps(
      steps * (st.runs + st.warmup + 1) * static_cast<double>(st.scenarios.size()),
      "sum over the fixed-step points of (t_final - t0) / step x m x (runs + warmup + 1) x "
      "scenarios");
}
}  // namespace

// The [work-precision] key a line comes from, for a message naming what the user wrote
// (issue 26: "integrator.method" for cvode_methods).
std::string LineKey(const std::string& method) {
  const auto starts = [&](const char* p) { return method.rfind(p, 0) == 0; };
  if (starts("cvode/")) return "cvode_methods";
  if (starts("arkode-erk/")) return "erk_tables";
  if (starts("arkode-mri/")) return "mri_couplings";
  if (starts("mr-euler")) return "mr_strategies";
  if (method.find('/') != std::string::npos) return "adaptive_mr_couplings";
  std::string key = method + "_h";
  std::replace(key.begin(), key.end(), '-', '_');
  return key;
}

// Names (a cvode method, an ERK table, an MRI coupling and inner table) and whether the
// model takes an IMEX coupling are known only to the integrator: build each line's
// first point once, before any work, so a bad name is an error naming the setting
// ("work-precision.cvode_methods: unknown value 'RK' ...", not "integrator.method").
void RequireValidLines(const StudyContext& ctx, const Settings& st) {
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  for (const auto& line : st.lines) {
    if (line.values.empty()) continue;
    try {
      problem->Prepare(line.options(line.values.front()), line.partition);
    } catch (const InputError& e) {
      std::string why = e.what();
      const std::string key = LineKey(line.method);
      // "integrator.method: unknown value ..." -> "unknown value ...": the field is ours
      // (an MRI entry names two, coupling and inner table, so it keeps which one).
      if (key != "mri_couplings" && why.rfind("integrator.", 0) == 0 &&
          why.find(": ") != std::string::npos)
        why = why.substr(why.find(": ") + 2);
      throw InputError(fmt::format("work-precision.{} ({} on partition {}): {}",
                                   key, line.method, line.partition.name, why));
    }
  }
}

void RunWorkPrecisionStudy(StudyContext& ctx) {
  const Settings st = ReadSettings(ctx);
  RequireSweepWithinLimits(ctx, st);
  RequireValidLines(ctx, st);
  if (ctx.check_only) return;
  // The exact reference of every scenario, on every rank: each rank's points need them.
  std::vector<std::unique_ptr<Problem>> problems;
  std::vector<Eigen::MatrixXd> refs;
  std::map<std::string, double> rhs_time_us;  // per scenario (runs/cost_columns.h)
  for (const auto& scenario : st.scenarios) {
    problems.push_back(
        BuildProblem(ctx.registry, WithOverrides(ctx.registry, ctx.config, {"scenario=" + scenario})));
    ctx.progress.Stage("work-precision", fmt::format("{}: exact reference (CVODE 1e-12)", scenario));
    const RunResult ref = ExactReference(*problems.back(), st.output_dt);
    if (!ref.status.ok)
      throw std::runtime_error("the exact reference failed: " +
                               ref.status.Describe(problems.back()->state_names()));
    refs.push_back(ref.y);
    rhs_time_us[scenario] = MeasureRhsTimeUs(*problems.back(), ref.t, ref.y);
  }
  const int dim = problems.front()->dim();
  // Points: per scenario the lines' values in order, then the sweep extension's (the
  // files' order, whatever the number of ranks); timed per scenario in interleaved rounds.
  std::vector<SweepCase> cases;
  std::vector<const Problem*> groups;
  std::vector<const Eigen::MatrixXd*> exact;
  for (size_t s = 0; s < st.scenarios.size(); ++s) {
    groups.push_back(problems[s].get());
    exact.push_back(&refs[s]);
    for (const auto& line : st.lines)
      for (double v : line.values) cases.push_back({s, &line, v, false});
  }
  std::vector<SweepCase> all;
  std::vector<Point> points = MeasureSweepsOverRanks(
      "work-precision", ctx.progress, groups, exact, cases,
      {st.output_dt, st.runs, st.warmup, st.position, ExtensionRounds(ctx.quick)},
      /*extend=*/true, &all);
  for (size_t i = 0; i < points.size(); ++i) points[i].scenario = st.scenarios[all[i].group];
  std::int64_t failed = 0;
  for (const auto& p : points) failed += p.status != "ok";
  WritePoints(ctx.out_dir / "points.csv", points, dim, rhs_time_us);
  ctx.meta["rhs_time_us"] = rhs_time_us;
  WritePareto(ctx.out_dir / "pareto.csv", points, st, ctx.meta);
  if (st.kpr_orders) {
    ctx.progress.Stage("work-precision", "kpr: convergence orders against the analytic solution");
    const std::vector<KprOrderRow> kpr = KprOrders(ctx.registry, st.kpr);
    WriteKprOrders(ctx.out_dir / "kpr_orders.csv", kpr);
    std::int64_t matched = 0;
    for (const auto& r : kpr) matched += r.published_error.has_value();
    ctx.meta["kpr_orders"] = {{"h", st.kpr.h}, {"m", st.kpr.m},
                              {"examples_dir", st.kpr.examples_dir.string()},
                              {"published_matches", matched},
                              {"error", "RMS over t = 0.1 ... 5 of both components (ark_kpr_mri.c's "
                                        "total error)"}};
  } else {
    ctx.meta["kpr_orders"] = "not run: a model registered by the user (kpr's orders say nothing "
                             "about it)";
  }
  ctx.meta["points"] = points.size();
  ctx.meta["failed_points"] = failed;
  ctx.meta["output_dt"] = st.output_dt;
}

}  // namespace quadmr
