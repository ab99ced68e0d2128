// Study `crossover` (SPEC 4.8, where multirate pays): on `quadrotor-rotors`, for each
// rotor time constant tau_m, the work-precision sweep of SPEC 4.5 (comparison/sweep.h,
// the same points, references and errors as the work-precision study) over a list of
// methods; at each accuracy band the cheapest single-rate and the cheapest multirate
// method at equal accuracy, the factor between them and SPEC 3's tie rule; the scale
// separation of each tau_m from the eigen analysis; and the first tau_m (largest first)
// at which a multirate method beats every single-rate one by more than a tie.
//
// Methods ([crossover] methods): a list of entries "NAME key=value ...", NAME an
// integrator, keys partition (default none), m, coupling, inner_table, table, method,
// linear_solver.  An adaptive integrator is swept over rtol = atol, a multirate one over
// H (keeping m), any other over h.  A new method (an implicit inner stepper for
// arkode-mri) is one more entry.  Multirate = a multirate integrator on a partition
// with fast states; everything else is single-rate.
//
// Equal accuracy on both sides (SPEC 3, comparison/crossover_bands.h): a line's cost
// at a band's error target is its cost to reach error <= the target (its lower envelope,
// interpolated log-log between the two envelope runs that bracket the target, or the
// cheapest envelope run's own cost when that run is already as accurate); every sweep
// is extended on its loose side to its limit (coarser fixed steps up to the stability
// limit or output_dt, tolerances up to 0.5; studies/runs/sweep.h); a line none of whose runs is as accurate as
// the band is "not reached" there.  When the winner reaches the band at a run more
// accurate than it, it dominates (bands.csv `dominates`, `dominant_*`: that run), a win
// with its factor like any other (`verdict` = `equal_accuracy_verdict`).  Timed costs are medians of interleaved repetitions (5 by default,
// 3 in --quick) with a 95 % interval; the factor carries its interval and a winner is
// named only when the whole interval lies beyond 1.1 (1.2 for RHS counts).  Both
// metrics (`error` = SPEC 3's global state error, `e_pos`) and both cost measures
// (`time_us`, `rhs_evals` = component evaluations).
//
// Separation per tau_m: at the whole seconds of the scenario (as the eigen study), the
// closed-loop Jacobian's modes; with the fast modes those whose participation in the
// rotor speeds is above 1/2 (eigen study's MeasurePartition on `rotors`), separation =
// slowest fast decay rate / fastest slow decay rate, its median over the times.
//
// Failed points: failures.csv (each with its reason and the step bound it crossed) and
// failure_groups.csv (counted per reason and bound), comparison/crossover_failures.h.
//
// Files: points.csv (tau_m + the columns of work-precision/points.csv, then the cost
// beyond wall time of runs/cost_columns.h and the tau_m's rhs_time_us), separation.csv,
// bands.csv (per tau_m, metric, cost measure and band; appended: the best multirate line
// against the same-code baseline, esdirk / erk-adaptive, and against CVODE, factor with
// interval and verdict), crossover.csv (per metric, cost measure and band: the first tau_m
// where multirate wins), summary.json (the same with the headline's data and sentence,
// rhs_time_us per tau_m, and same_code: how many multirate wins survive against the
// same-code baseline), band_orders.csv (issue 33: at the tight bands 1e-4 .. 1e-6 the
// order each line reaches there, WriteBandOrders).

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

#include "analysis/eigen_analysis.h"
#include "analysis/linearisation.h"
#include "comparison/crossover_bands.h"
#include "comparison/crossover_failures.h"
#include "comparison/run_support.h"
#include "comparison/split.h"
#include "comparison/sweep.h"
#include "evaluation/references.h"
#include "comparison/cost_columns.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

constexpr const char* kStudy = "crossover";
constexpr const char* kModel = "quadrotor-rotors";
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string>& MethodKeys() {
  static const std::vector<std::string> keys = {"coupling", "fast_step", "inner", "inner_table",
                                                "linear_solver", "m", "method", "partition",
                                                "table"};
  return keys;
}

// One entry of the method list, parsed.
struct MethodSpec {
  std::string entry;  // as given
  std::string label;  // name + fixed settings: "mr-euler-forward/m=16", "cvode/BDF"
  IntegratorOptions base;
  std::string partition = "none";
  int m = 1;
  std::string sweep;  // "h", "H" or "rtol"
};

// The default method list, one entry per line family (easy to extend: one push_back).
std::vector<std::string> DefaultMethods(bool quick) {
  std::vector<std::string> v = {"euler", "rk4", "arkode-erk", "cvode"};
  // The same-code single-rate baselines (methods/esdirk.h): mri-adaptive's inner methods
  // alone on the whole state, so that a multirate win is told from SUNDIALS' overhead.
  v.push_back("esdirk");
  v.push_back("erk-adaptive");
  // Single-rate IMEX: the rotor lag implicit, the rest explicit, adaptive (SPEC 2).
  v.push_back("arkode-imex partition=rotors");
  const std::vector<std::string> parts =
      quick ? std::vector<std::string>{"rotors"} : std::vector<std::string>{"rotors", "rotors+rates"};
  const std::vector<int> ms = quick ? std::vector<int>{16} : std::vector<int>{4, 16};
  for (const auto& strategy : StrategyNames())
    for (const auto& p : parts)
      for (int m : ms) v.push_back(fmt::format("mr-euler-{} partition={} m={}", strategy, p, m));
  // Exponential fast substeps (phi1 of the fast Jacobian block): stable at any H/m on
  // the rotor lag, so one small m suffices; --quick: forward on rotors only.
  for (const auto& strategy : StrategyNames())
    for (const auto& p : parts) {
      if (quick && strategy != "forward") continue;
      v.push_back(fmt::format("mr-euler-{} partition={} m=2 fast_step=exponential", strategy, p));
    }
  for (const auto& p : {"rotors", "rotors+rates"}) {
    if (quick && std::string(p) != "rotors") continue;
    v.push_back(fmt::format("arkode-mri partition={} m=16", p));
    // The implicit inner stepper (a DIRK table of order 3 like the default coupling,
    // Newton on the fast rows of the Jacobian): a stiff fast group at fast steps far
    // beyond the explicit stability limit of 1/tau_m.
    for (int m : quick ? std::vector<int>{4} : std::vector<int>{1, 4})
      v.push_back(fmt::format("arkode-mri partition={} m={} inner_table=ARKODE_ESDIRK324L2SA_4_2_3",
                              p, m));
  }
  v.push_back("mri-adaptive partition=rotors");  // adaptive slow and fast steps (issue 21)
  // Its implicit inner method (ESDIRK, Newton on the fast Jacobian block): the inner
  // step follows accuracy, not the explicit bound ~2 tau_m on the rotor lag.
  for (const auto& p : parts) v.push_back(fmt::format("mri-adaptive partition={} inner=dirk", p));
  // The higher-order MERK43 coupling with the implicit inner method (issue 33): at
  // tau_m = 0.5 ms, rtol 1e-4 .. 1e-7, its error falls 5x faster per cost than ERK33a's
  // (work-precision slope 5.0 against 2.9, one measured run; README).  Full runs only.
  if (!quick) v.push_back("mri-adaptive partition=rotors inner=dirk coupling=MERK43");
  return v;
}

void SetKey(MethodSpec& s, const std::string& field, const std::string& key,
            const std::string& value) {
  if (key == "partition") s.partition = value;
  else if (key == "m") {
    char* end = nullptr;
    const long m = std::strtol(value.c_str(), &end, 10);
    if (*end != '\0' || m < 1 || m > 1000000)
      throw InputError(fmt::format("{}: m must be a whole number >= 1 (got '{}')", field, value));
    s.m = static_cast<int>(m);
  } else if (key == "coupling") s.base.coupling = value;
  else if (key == "inner_table") s.base.inner_table = value;
  else if (key == "inner") s.base.inner = value;
  else if (key == "table") s.base.table = value;
  else if (key == "method") s.base.method = value;
  else if (key == "linear_solver") s.base.linear_solver = value;
  else if (key == "fast_step") s.base.fast_step = value;
  else ThrowUnknownChoice(field + " key", key, MethodKeys());
  if (key != "partition") s.label += "/" + (key == "m" ? "m=" + value : value);
}

MethodSpec ParseMethod(const Registry& registry, const std::string& entry) {
  const std::string field = "crossover.methods";
  std::istringstream in(entry);
  MethodSpec s;
  s.entry = entry;
  if (!(in >> s.base.name)) throw InputError(field + ": empty entry");
  const IntegratorInfo& info = FindIntegrator(s.base.name);
  s.label = s.base.name;
  for (std::string token; in >> token;) {
    const auto eq = token.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == token.size())
      throw InputError(fmt::format("{}: expected key=value after the name in '{}' (got '{}')",
                                   field, entry, token));
    SetKey(s, field, token.substr(0, eq), token.substr(eq + 1));
  }
  registry.partition(kModel, s.partition);  // unknown: lists the valid ones
  // A key the method does not take would be silently ignored (issue 26:
  // "rk4 linear_solver=klu"): refused, with the keys the method takes.
  if (const auto unused = UnusedOptionKeys(s.base); !unused.empty())
    throw InputError(fmt::format("{}: {} does not take {} in '{}' ({}; its parameters: {})",
                                 field, s.base.name, fmt::join(unused, ", "), EchoValue(entry),
                                 WhyUnused(info, unused.front()), fmt::join(info.parameters, ", ")));
  // Adaptive first: an adaptive multirate method (mri-adaptive) is swept over rtol too.
  if (info.traits.adaptive) s.sweep = "rtol";
  else if (info.traits.multirate) s.sweep = "H";
  else s.sweep = "h";
  if (s.sweep != "H" && s.m != 1)
    throw InputError(fmt::format("{}: m is for multirate methods ('{}')", field, entry));
  return s;
}

struct Settings {
  std::vector<double> tau_m, h, H, rtol;
  std::vector<MethodSpec> methods;
  std::string scenario;
  double output_dt = 0.1, lowest_decade = 1e-8;
  int runs = 3, warmup = 1;
};

}  // namespace

const std::vector<std::string>& CrossoverSettingsKeys() {
  static const std::vector<std::string> keys = {"H",       "h",      "lowest_decade", "methods",
                                                "output_dt", "rtol", "runs",          "scenario",
                                                "tau_m",   "warmup"};
  return keys;
}

namespace {

std::vector<double> DecadesFrom(int from, int to) {
  std::vector<double> v;
  for (int k = from; k <= to; ++k) v.push_back(std::pow(10.0, -k));
  return v;
}

Settings ReadSettings(StudyContext& ctx, const Registry& registry) {
  StudySettings s(ctx.config, kStudy, CrossoverSettingsKeys());
  const bool q = ctx.quick;
  Settings st;
  // SPEC 4.8: 0.072 s (RotorPy's Crazyflie), 0.05 s (PX4 SIH), 1e-4 s (Flightmare); the
  // others span the range.
  st.tau_m = s.Numbers("tau_m", q ? std::vector<double>{0.02, 0.002, 0.0005}
                                  : std::vector<double>{0.072, 0.05, 0.02, 0.005, 0.002, 0.001,
                                                        0.0005, 0.0001});
  if (st.tau_m.empty()) throw InputError("crossover.tau_m: give at least one value");
  for (double t : st.tau_m) RequirePositive("crossover.tau_m", t);
  st.h = s.Numbers("h", q ? std::vector<double>{0.001, 0.0005, 0.0002}
                          : std::vector<double>{0.005, 0.002, 0.001, 0.0005, 0.0002, 0.0001,
                                                0.00005});
  st.H = s.Numbers("H", q ? std::vector<double>{0.02, 0.01, 0.005}
                          : std::vector<double>{0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 0.0005});
  st.rtol = s.Numbers("rtol", q ? std::vector<double>{1e-3, 1e-5, 1e-7} : DecadesFrom(3, 10));
  for (double r : st.rtol)
    if (!(r > 0 && r < 1))
      throw InputError(fmt::format("crossover.rtol: must be in (0, 1) (got {})", r));
  st.scenario = s.String("scenario", "step");
  registry.scenario(kModel, st.scenario);
  st.output_dt = s.Number("output_dt", 0.1);
  for (double v : st.h) RequireWholeMultiple("crossover.h", v, st.output_dt, "crossover.output_dt =");
  for (double v : st.H) RequireWholeMultiple("crossover.H", v, st.output_dt, "crossover.output_dt =");
  st.lowest_decade = s.Number("lowest_decade", 1e-8);
  if (!(st.lowest_decade > 0 && st.lowest_decade <= 0.1))
    throw InputError(fmt::format("crossover.lowest_decade: must be in (0, 0.1] (got {})",
                                 st.lowest_decade));
  st.runs = s.Integer("runs", q ? 3 : 7);  // SPEC 3: >= 7 in full runs (98.4 %)
  st.warmup = s.Integer("warmup", 1);
  if (st.runs < 1 || st.warmup < 0)
    throw InputError("crossover.runs: must be >= 1 (and crossover.warmup >= 0)");
  for (const auto& entry : s.Strings("methods", DefaultMethods(q)))
    st.methods.push_back(ParseMethod(registry, entry));
  ctx.meta["settings"] = s.resolved();
  return st;
}

// The base configuration of the sweep: the config itself when it is of the model (its
// params, gains and limits apply), else the model with its defaults and the config's
// limits and [crossover] table.
Config BaseConfig(const StudyContext& ctx) {
  if (ctx.config.model == kModel) return ctx.config;
  toml::table t;
  t.insert("model", kModel);
  for (const char* key : {"limits", kStudy})
    if (const toml::node* n = ctx.config.table.get(key)) t.insert(key, *n);
  return ParseConfig(ctx.registry, t, ctx.config.settings_tables);
}

Config TauConfig(const StudyContext& ctx, const Config& base, const Settings& st, double tau) {
  return WithOverrides(ctx.registry, base,
                       {fmt::format("params.tau_m={:.17g}", tau), "scenario=" + st.scenario});
}

bool IsMultirate(const MethodSpec& m) {
  return FindIntegrator(m.base.name).traits.multirate && m.partition != "none";
}

std::vector<SweepLine> Lines(const Registry& registry, const Settings& st) {
  std::vector<SweepLine> lines;
  for (const MethodSpec& spec : st.methods) {
    SweepLine l;
    l.method = spec.label;
    l.partition = registry.partition(kModel, spec.partition);
    l.m = spec.m;
    l.parameter_name = spec.sweep;
    l.values = spec.sweep == "H" ? st.H : spec.sweep == "rtol" ? st.rtol : st.h;
    l.options = [spec](double v) {
      IntegratorOptions o = spec.base;
      if (spec.sweep == "H") {
        o.H = v;
        o.m = spec.m;
      } else if (spec.sweep == "rtol") {
        o.rtol = o.atol = v;
      } else {
        o.h = v;
      }
      return o;
    };
    lines.push_back(std::move(l));
  }
  return lines;
}

// Every fixed-step point's steps, summed over the sweep and the tau_m values.
void RequireWithinLimits(const Config& base, const Settings& st,
                         const std::vector<SweepLine>& lines, double span) {
  double steps = 0;
  for (const auto& line : lines)
    if (line.parameter_name != "rtol")
      for (double v : line.values) steps += span / v * line.m;
  base.limits.RequireSteps(
      steps * (st.runs + st.warmup + 1) * static_cast<double>(st.tau_m.size()),
      "sum over the fixed-step points of (t_final - t0) / step x m x (runs + warmup + 1) x "
      "tau_m values");
}

// --- separation -----------------------------------------------------------------------

struct Separation {
  double tau = 0;
  std::vector<double> t, fastest, slowest_fast, fastest_slow, ratio, spectrum_gap;
  // The median over the times: t = 0 is off the trajectory's quasi-steady rotor
  // speeds (rotors at hover, commands not), and the median does not let it count.
  double Median() const {
    if (ratio.empty()) return kNan;
    std::vector<double> v = ratio;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
};

// Linearised along the exact reference (SPEC 4.1, analysis/linearisation.h:
// CVODE at 1e-12, as the eigen study), so Flightmare's tau_m = 1e-4 works too.
Separation MeasureSeparation(const Registry& registry, const Problem& problem, double tau) {
  Separation sep;
  sep.tau = tau;
  const Partition rotors = registry.partition(kModel, "rotors");
  const std::vector<LinearisationPoint> points =
      LineariseAlongReference(problem, WholeSecondTimes(problem), "crossover.scenario");
  for (const auto& point : points) {
    const ModalAnalysis modes = AnalyseModes(point.J);
    const PartitionMetrics pm = MeasurePartition(point.J, modes, rotors);
    std::vector<double> rates;
    for (Eigen::Index i = 0; i < modes.eigenvalues.size(); ++i)
      rates.push_back(std::abs(modes.eigenvalues[i]));  // |lambda| (SPEC 4.1)
    sep.t.push_back(point.t);
    sep.fastest.push_back(*std::max_element(rates.begin(), rates.end()));
    sep.slowest_fast.push_back(pm.slowest_fast_rate);
    sep.fastest_slow.push_back(pm.fastest_slow_rate);
    sep.ratio.push_back(pm.slowest_fast_rate / pm.fastest_slow_rate);
    sep.spectrum_gap.push_back(LargestRatioGap(rates).ratio);
  }
  return sep;
}

// --- results ----------------------------------------------------------------------------

struct TauResult {
  double tau = 0;
  Separation separation;
  // One full RHS evaluation on this tau_m's reference states, timed in the same run
  // (runs/cost_columns.h): the overhead per step is wall time beyond RHS equivalents x it.
  double rhs_time_us = kNan;
  int dim = 0;
  std::vector<SweepMeasurement> points;
};

const std::vector<std::string>& Metrics() {
  static const std::vector<std::string> v = {"error", "e_pos"};
  return v;
}
const std::vector<std::string>& Measures() {
  static const std::vector<std::string> v = {"time_us", "rhs_evals"};
  return v;
}

void WritePoints(const std::filesystem::path& path, const std::vector<TauResult>& results,
                 const std::function<bool(const SweepMeasurement&)>& multirate) {
  std::vector<std::string> header = {"tau_m", "method", "partition", "parameter", "error", "e_pos", "time_us",
                       "rhs_evals", "status", "multirate", "m", "parameter_name",
                       "time_us_median", "steps_slow", "steps_fast", "runs", "reason",
                       "time_us_ci95_low", "time_us_ci95_high", "time_us_ci_level", "extended"};
  // Appended (SPEC 6.3): the cost beyond wall time (runs/cost_columns.h), with the
  // overhead per step against the median wall time, and the tau_m's RHS time.
  for (auto name : CostColumnNames()) header.push_back(std::move(name));
  header.push_back("rhs_time_us");
  CsvWriter csv(path, header);
  for (const auto& r : results)
    for (const auto& p : r.points) {
      const bool timed = !p.timing.samples_us.empty();
      std::vector<CsvWriter::Cell> row = {
          r.tau, p.method, p.partition, p.parameter, p.error, p.e_pos,
          timed ? p.timing.min_us : kNan, p.stats.rhs_components(), p.status,
          std::int64_t{multirate(p) ? 1 : 0}, std::int64_t{p.m}, p.parameter_name,
          timed ? p.timing.median_us : kNan, p.stats.steps_slow, p.stats.steps_fast,
          static_cast<std::int64_t>(p.timing.samples_us.size()), p.reason,
          timed ? p.timing.ci95_low_us : kNan, timed ? p.timing.ci95_high_us : kNan,
          timed ? p.timing.ci_level : kNan, std::int64_t{p.extended ? 1 : 0}};
      const std::vector<CsvWriter::Cell> cost = CostCells(
          CostOfRun(p.stats, r.dim, timed ? p.timing.median_us : kNan, r.rhs_time_us));
      row.insert(row.end(), cost.begin(), cost.end());
      row.emplace_back(std::in_place_type<double>, r.rhs_time_us);
      csv.Row(row);
    }
}

void WriteSeparation(const std::filesystem::path& path, const std::vector<TauResult>& results) {
  CsvWriter csv(path, {"tau_m", "t", "fastest_rate", "slowest_fast_rate", "fastest_slow_rate",
                       "separation", "spectrum_gap_ratio"});
  for (const auto& r : results) {
    const Separation& s = r.separation;
    for (size_t i = 0; i < s.t.size(); ++i)
      csv.Row({r.tau, s.t[i], s.fastest[i], s.slowest_fast[i], s.fastest_slow[i], s.ratio[i],
               s.spectrum_gap[i]});
  }
}

// The cheaper of the band's two candidates (`none` when neither reaches it); the
// verdict says whether that is a win or a tie.
const LineAtTarget& CheaperOf(const BandVerdict& b, const LineAtTarget& none) {
  if (!b.single || !b.multirate) return b.single ? *b.single : b.multirate ? *b.multirate : none;
  return b.multirate->cost.value < b.single->cost.value ? *b.multirate : *b.single;
}

// One bands.csv row per (tau_m, metric, measure, band); returns the verdicts by
// (metric, measure), one vector per tau_m, for the crossover.
using Verdicts = std::map<std::pair<std::string, std::string>, std::vector<std::vector<BandVerdict>>>;

// The groups a band's best multirate line is compared with besides the best single-rate
// line: the same-code baselines (esdirk, erk-adaptive) and CVODE.
struct BaselineGroups {
  std::function<bool(const SweepMeasurement&)> same_code, cvode;
};

// The appended cells of one baseline comparison: line, partition, cost with interval,
// factor with interval, verdict ("multirate", "same-code" / "cvode", "tie", "not reached").
void AppendBaseline(std::vector<CsvWriter::Cell>& row, const BaselineVerdict& v,
                    const std::string& name) {
  const LineAtTarget none{};
  const LineAtTarget& l = v.baseline ? *v.baseline : none;
  row.insert(row.end(), {l.method, l.partition, l.cost.value, l.cost.low, l.cost.high,
                         v.factor.value, v.factor.low, v.factor.high,
                         v.verdict == "baseline" ? name : v.verdict});
}

std::vector<std::string> BaselineColumns(const std::string& who) {
  return {who + "_baseline", who + "_baseline_partition", who + "_baseline_cost",
          who + "_baseline_cost_ci95_low", who + "_baseline_cost_ci95_high",
          "factor_over_" + who, "factor_over_" + who + "_ci95_low",
          "factor_over_" + who + "_ci95_high", "verdict_over_" + who};
}

// summary.json's `same_code`: per (metric, measure), of the bands multirate wins over the
// best single-rate line, how many it also wins over the same-code baseline, ties with it,
// loses to it, or where no same-code run is that accurate.
struct Survival {
  std::int64_t wins = 0, survive = 0, tie = 0, lost = 0, unreached = 0;
};
using Survivals = std::map<std::pair<std::string, std::string>, Survival>;

Verdicts WriteBands(const std::filesystem::path& path, const std::vector<TauResult>& results,
                    const std::function<bool(const SweepMeasurement&)>& multirate,
                    const BaselineGroups& baselines, const std::vector<double>& targets,
                    Survivals& survivals) {
  std::vector<std::string> header = {"tau_m", "separation", "metric", "cost_measure", "error_target", "verdict",
                       "cheapest", "cheapest_partition", "best_single", "best_single_partition",
                       "best_single_cost", "best_single_basis", "best_multirate",
                       "best_multirate_partition", "best_multirate_cost", "best_multirate_basis",
                       "factor", "tie_band", "best_single_cost_ci95_low",
                       "best_single_cost_ci95_high", "best_single_parameter",
                       "best_multirate_cost_ci95_low", "best_multirate_cost_ci95_high",
                       "best_multirate_parameter", "factor_ci95_low", "factor_ci95_high", "winner",
                       // Appended (SPEC 6.3: old columns keep their names): the verdict at
                       // equal accuracy (= verdict), the winner when it reaches the band at
                       // a run more accurate than the band (it dominates: that run), and
                       // every line reached at such a run (more_accurate_at_loosest).
                       "equal_accuracy_verdict", "dominates", "dominant", "dominant_partition",
                       "dominant_parameter", "dominant_error", "dominant_cost",
                       "dominant_cost_ci95_low", "dominant_cost_ci95_high", "dominance_factor",
                       "dominance_factor_ci95_low", "dominance_factor_ci95_high",
                       "more_accurate_at_loosest", "dominant_parameter_name",
                       // Appended (issue 32): the coverage of each interval above (SPEC 3's
                       // ci_level, equal_accuracy.h CombinedLevel) and whether the verdict's
                       // deciding bound lies within 5 % of its threshold (NearThreshold).
                       "best_single_cost_ci_level", "best_multirate_cost_ci_level",
                       "factor_ci_level", "dominant_cost_ci_level", "dominance_factor_ci_level",
                       "near_threshold"};
  // Appended: the best multirate line against the same-code baselines (esdirk,
  // erk-adaptive: is a win the method's or SUNDIALS' overhead?) and against CVODE.
  for (const char* who : {"same_code", "cvode"})
    for (auto c : BaselineColumns(who)) header.push_back(std::move(c));
  CsvWriter csv(path, header);
  Verdicts all;
  for (const auto& r : results)
    for (const auto& metric : Metrics())
      for (const auto& measure : Measures()) {
        auto bands = CompareAtBands(r.points, multirate, metric, measure, targets);
        std::map<std::pair<std::string, std::string>, std::vector<const SweepMeasurement*>> lines;
        for (const auto& p : r.points) lines[{p.method, p.partition}].push_back(&p);
        for (const auto& b : bands) {
          // "label on partition (parameter = v, error e, cost c)" per line that reaches the
          // band at a run more accurate than the band (that run's cost is its cost there).
          std::string loose;
          for (const auto& [key, line] : lines) {
            const LineAtTarget l = CostAtTarget(line, metric, measure, b.target);
            if (!l.reached || !l.more_accurate) continue;
            loose += fmt::format("{}{}{} ({} = {:.3g}, {} {:.3g}, cost {:.4g})", loose.empty() ? "" : "; ",
                                 l.method, l.partition == "none" ? "" : " on " + l.partition,
                                 l.parameter_name, l.loosest_parameter, metric, l.loosest_error,
                                 l.loosest_cost.value);
          }
          const LineAtTarget d = b.dominant ? *b.dominant : LineAtTarget{};
          LineAtTarget none{};
          none.basis = "not reached";
          const LineAtTarget& s = b.single ? *b.single : none;
          const LineAtTarget& m = b.multirate ? *b.multirate : none;
          const LineAtTarget& cheapest = CheaperOf(b, none);
          std::vector<CsvWriter::Cell> row = {
              r.tau, r.separation.Median(), metric, measure, b.target, b.verdict,
              cheapest.method, cheapest.partition, s.method, s.partition, s.cost.value,
              s.basis, m.method, m.partition, m.cost.value, m.basis, b.factor.value,
              b.tie_band, s.cost.low, s.cost.high, s.parameter, m.cost.low, m.cost.high,
              m.parameter, b.factor.low, b.factor.high, b.verdict, b.equal_accuracy_verdict,
              b.dominates, d.method, d.partition, d.loosest_parameter, d.loosest_error,
              d.loosest_cost.value, d.loosest_cost.low, d.loosest_cost.high, b.dominance.value,
              b.dominance.low, b.dominance.high, loose, d.parameter_name, s.cost.level,
              m.cost.level, b.factor.level, d.loosest_cost.level, b.dominance.level,
              std::int64_t{NearThreshold(b.factor) ? 1 : 0}};
          const BaselineVerdict same = CompareWithBaseline(r.points, baselines.same_code,
                                                           b.multirate, metric, measure, b.target);
          if (b.verdict == "multirate") {
            Survival& sv = survivals[{metric, measure}];
            ++sv.wins;
            if (!same.baseline) ++sv.unreached;
            else if (same.verdict == "multirate") ++sv.survive;
            else if (same.verdict == "tie") ++sv.tie;
            else ++sv.lost;
          }
          AppendBaseline(row, same, "same-code");
          AppendBaseline(row, CompareWithBaseline(r.points, baselines.cvode, b.multirate, metric,
                                                  measure, b.target),
                         "cvode");
          csv.Row(row);
        }
        all[{metric, measure}].push_back(std::move(bands));
      }
  return all;
}

// band_orders.csv (issue 33 item 4): at each tight band (1e-4, 1e-5, 1e-6) and each line,
// the order the line reaches there, from the two runs of its lower envelope in RHS
// evaluations (runs by increasing cost, each kept when its error is below every cheaper
// one's) that bracket the band (error_a > band >= error_b):
//   order_vs_rhs_evals = -log(error_b / error_a) / log(cost_b / cost_a)
// (a fixed-step method of order q at a fixed cost per step: q; an adaptive one: its
// effective order), and the slope of log error against log parameter over the same runs,
//   order_vs_parameter = log(error_b / error_a) / log(parameter_b / parameter_a)
// (h, H: the convergence order; rtol: the tolerance proportionality, 1 when the error
// follows rtol).  No bracketing pair: the orders are empty and `basis` says why ("not
// reached": no run as accurate; "below": the cheapest envelope run is already below the
// band).  Its own file: bands.csv keeps its columns.
void WriteBandOrders(const std::filesystem::path& path, const std::vector<TauResult>& results,
                     const std::function<bool(const SweepMeasurement&)>& multirate,
                     const std::vector<double>& targets) {
  CsvWriter csv(path, {"tau_m", "metric", "error_target", "method", "partition", "multirate",
                       "basis", "order_vs_rhs_evals", "order_vs_parameter", "parameter_name",
                       "parameter_a", "error_a", "rhs_evals_a", "parameter_b", "error_b",
                       "rhs_evals_b"});
  for (const auto& r : results) {
    std::map<std::pair<std::string, std::string>, std::vector<const SweepMeasurement*>> lines;
    for (const auto& p : r.points) lines[{p.method, p.partition}].push_back(&p);
    for (const auto& metric : Metrics())
      for (double target : targets) {
        if (target > 1e-4 * (1 + 1e-9) || target < 1e-6 * (1 - 1e-9)) continue;
        for (const auto& [key, line] : lines) {
          struct Run {
            double cost, error, parameter;
          };
          std::vector<Run> runs;
          for (const SweepMeasurement* p : line) {
            const CostPoint c = ToCostPoint(*p, metric, "rhs_evals");
            if (p->status == "ok" && std::isfinite(c.error) && c.error > 0 && c.cost > 0)
              runs.push_back({c.cost, c.error, p->parameter});
          }
          std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.cost < b.cost; });
          std::vector<Run> envelope;
          for (const Run& run : runs)
            if (envelope.empty() || run.error < envelope.back().error) envelope.push_back(run);
          std::string basis = "not reached";
          const Run* a = nullptr;
          const Run* b = nullptr;
          if (!envelope.empty() && envelope.front().error <= target) basis = "below";
          for (size_t k = 1; k < envelope.size() && a == nullptr; ++k)
            if (envelope[k - 1].error > target && envelope[k].error <= target) {
              a = &envelope[k - 1];
              b = &envelope[k];
              basis = "bracketed";
            }
          const double de = a ? std::log(b->error / a->error) : kNan;
          const double by_cost = a ? -de / std::log(b->cost / a->cost) : kNan;
          const double by_parameter =
              a && a->parameter != b->parameter ? de / std::log(b->parameter / a->parameter) : kNan;
          csv.Row({r.tau, metric, target, key.first, key.second,
                   std::int64_t{multirate(*line.front()) ? 1 : 0}, basis, by_cost, by_parameter,
                   line.front()->parameter_name, a ? a->parameter : kNan, a ? a->error : kNan,
                   a ? a->cost : kNan, b ? b->parameter : kNan, b ? b->error : kNan,
                   b ? b->cost : kNan});
        }
      }
  }
}

// Per (metric, measure, band): the first tau_m (in the order given, largest first by
// default) where multirate wins with both kinds reaching the band, and whether it keeps
// winning at every smaller tau_m.
nlohmann::json Crossovers(const std::filesystem::path& path, const std::vector<TauResult>& results,
                          const Verdicts& verdicts, const std::vector<double>& targets) {
  CsvWriter csv(path, {"metric", "cost_measure", "error_target", "tau_m", "separation", "factor",
                       "wins_at_every_smaller_tau_m", "best_factor", "best_factor_tau_m",
                       "factor_ci95_low", "factor_ci95_high",
                       // appended: the tau_m where multirate wins the band at a run more
                       // accurate than the band (it dominates; a win, counted above too),
                       // space-separated
                       "multirate_dominates_tau_m",
                       // appended (issue 32): the factor interval's coverage (SPEC 3's
                       // ci_level, by the union bound) and whether its bound lies within 5 %
                       // of the threshold
                       "factor_ci_level", "near_threshold"});
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [key, per_tau] : verdicts)
    for (size_t b = 0; b < targets.size(); ++b) {
      std::optional<size_t> first;
      bool holds = true;
      double best = kNan, best_tau = kNan;
      std::vector<double> dominates;
      std::string dominates_text;
      for (size_t k = 0; k < per_tau.size(); ++k) {
        const BandVerdict& v = per_tau[k][b];
        if (v.dominates == "multirate") {
          dominates.push_back(results[k].tau);
          dominates_text += fmt::format("{}{}", dominates_text.empty() ? "" : " ", results[k].tau);
        }
        // A win at equal accuracy (SPEC 3), a dominating line's included.
        const bool win = v.equal_accuracy_verdict == "multirate" && std::isfinite(v.factor.value);
        if (win && !first) first = k;
        if (first && !win) holds = false;
        // (best starts as nan, which every finite factor replaces)
        if (std::isfinite(v.factor.value) && !(v.factor.value <= best)) {
          best = v.factor.value;
          best_tau = results[k].tau;
        }
      }
      const double tau = first ? results[*first].tau : kNan;
      const double sep = first ? results[*first].separation.Median() : kNan;
      const double factor = first ? per_tau[*first][b].factor.value : kNan;
      const double f_low = first ? per_tau[*first][b].factor.low : kNan;
      const double f_high = first ? per_tau[*first][b].factor.high : kNan;
      const double f_level = first ? per_tau[*first][b].factor.level : kNan;
      const bool near = first && NearThreshold(per_tau[*first][b].factor);
      csv.Row({key.first, key.second, targets[b], tau, sep, factor,
               std::int64_t{first && holds ? 1 : 0}, best, best_tau, f_low, f_high, dominates_text,
               f_level, std::int64_t{near ? 1 : 0}});
      out.push_back({{"metric", key.first}, {"cost_measure", key.second},
                     {"error_target", targets[b]}, {"tau_m", first ? nlohmann::json(tau) : nullptr},
                     {"separation", first ? nlohmann::json(sep) : nullptr},
                     {"factor", first ? nlohmann::json(factor) : nullptr},
                     {"factor_ci95_low", first ? nlohmann::json(f_low) : nullptr},
                     {"factor_ci95_high", first ? nlohmann::json(f_high) : nullptr},
                     {"factor_ci_level", first && std::isfinite(f_level) ? nlohmann::json(f_level) : nullptr},
                     {"near_threshold", near},
                     {"wins_at_every_smaller_tau_m", first && holds},
                     {"best_factor", std::isfinite(best) ? nlohmann::json(best) : nullptr},
                     {"best_factor_tau_m", std::isfinite(best) ? nlohmann::json(best_tau) : nullptr},
                     {"multirate_dominates_tau_m", dominates}});
    }
  return out;
}

// The headline in wall time and the global error: from which separation on and at which
// bands multirate wins, by how much; or that it does not.
std::string Headline(const nlohmann::json& crossovers) {
  std::vector<std::string> wins;
  for (const auto& c : crossovers) {
    if (c["metric"] != "error" || c["cost_measure"] != "time_us" || c["tau_m"].is_null()) continue;
    const bool holds = c["wins_at_every_smaller_tau_m"].get<bool>();
    wins.push_back(fmt::format("at error {:.0e} {} tau_m = {} s (separation {:.0f}){}, "
                               "{:.2f}x there (interval {:.2f} to {:.2f}), best {:.2f}x",
                               c["error_target"].get<double>(), holds ? "from" : "first at",
                               c["tau_m"].get<double>(), c["separation"].get<double>(),
                               holds ? " on" : " but not at every smaller tau_m",
                               c["factor"].get<double>(), c["factor_ci95_low"].get<double>(),
                               c["factor_ci95_high"].get<double>(), c["best_factor"].get<double>()));
  }
  // Bands where multirate wins at a run more accurate than the band (it dominates).
  std::string dominated;
  for (const auto& c : crossovers) {
    if (c["metric"] != "error" || c["cost_measure"] != "time_us" ||
        c["multirate_dominates_tau_m"].empty())
      continue;
    std::vector<std::string> taus;
    for (const auto& t : c["multirate_dominates_tau_m"]) taus.push_back(fmt::format("{}", t.get<double>()));
    dominated += fmt::format("{}at error {:.0e} at tau_m = {} s", dominated.empty() ? "" : "; ",
                             c["error_target"].get<double>(), fmt::join(taus, ", "));
  }
  if (!dominated.empty())
    dominated = " There multirate wins at a run already more accurate than the band, cheaper "
                "(by SPEC 3's rule) than the best single-rate method's cost to reach it, " +
                dominated + " (bands.csv `dominates`).";
  if (wins.empty())
    return "At equal accuracy (global state error, wall time) no multirate method beats the best "
           "single-rate method by more than a tie at any tau_m swept." + dominated;
  std::string s = "At equal accuracy (global state error, wall time) multirate beats every "
                  "single-rate method by more than a tie ";
  for (size_t i = 0; i < wins.size(); ++i) s += (i ? "; " : "") + wins[i];
  return s + "." + dominated;
}

// failures.csv: every failed point with its reason and the bound it crossed
// (comparison/crossover_failures.h); failure_groups.csv: the points counted per (reason,
// bound), with the tau_m values and the range of step / bound.  Returns the groups.
nlohmann::json WriteFailures(const std::filesystem::path& dir, const std::vector<TauResult>& results,
                             const std::vector<MethodSpec>& methods) {
  CsvWriter csv(dir / "failures.csv",
                {"tau_m", "method", "partition", "parameter_name", "parameter", "m", "reason",
                 "bound", "bound_value", "step", "step_over_bound", "status_reason"});
  struct Group {
    std::int64_t points = 0;
    std::vector<double> taus;
    std::vector<std::string> methods;
    double min_ratio = kNan, max_ratio = kNan;
  };
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (const auto& r : results) {
    const double slow_rate = [&] {
      std::vector<double> v = r.separation.fastest_slow;
      if (v.empty()) return kNan;
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    }();
    for (const auto& p : r.points) {
      if (p.status == "ok") continue;
      const MethodSpec* spec = nullptr;
      for (const auto& m : methods)
        if (m.label == p.method && m.partition == p.partition) spec = &m;
      FailureContext c;
      if (spec) {
        c.integrator = spec->base.name;
        c.inner_table = spec->base.inner_table.value_or("");
        c.table = spec->base.table.value_or("");
        c.fast_step = spec->base.fast_step.value_or("");
      }
      c.parameter_name = p.parameter_name;
      c.parameter = p.parameter;
      c.m = p.m;
      c.tau_m = r.tau;
      c.fastest_slow_rate = slow_rate;
      c.status_reason = p.reason;
      const FailureExplanation e = ExplainFailure(c);
      const double ratio = e.step / e.bound_value;
      csv.Row({r.tau, p.method, p.partition, p.parameter_name, p.parameter, std::int64_t{p.m},
               e.reason, e.bound, e.bound_value, e.step, ratio, p.reason});
      Group& g = groups[{e.reason, e.bound}];
      ++g.points;
      if (std::find(g.taus.begin(), g.taus.end(), r.tau) == g.taus.end()) g.taus.push_back(r.tau);
      const std::string who = p.method + " on " + p.partition;
      if (std::find(g.methods.begin(), g.methods.end(), who) == g.methods.end())
        g.methods.push_back(who);
      if (std::isfinite(ratio)) {
        if (!(ratio >= g.min_ratio)) g.min_ratio = ratio;
        if (!(ratio <= g.max_ratio)) g.max_ratio = ratio;
      }
    }
  }
  CsvWriter grouped(dir / "failure_groups.csv",
                    {"reason", "bound", "points", "tau_m_values", "methods",
                     "min_step_over_bound", "max_step_over_bound"});
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [key, g] : groups) {
    std::string taus, who;
    for (double t : g.taus) taus += (taus.empty() ? "" : " ") + fmt::format("{}", t);
    for (const auto& m : g.methods) who += (who.empty() ? "" : "; ") + m;
    grouped.Row({key.first, key.second, g.points, taus, who, g.min_ratio, g.max_ratio});
    out.push_back({{"reason", key.first}, {"bound", key.second}, {"points", g.points},
                   {"tau_m", g.taus}, {"methods", g.methods},
                   {"min_step_over_bound", std::isfinite(g.min_ratio) ? nlohmann::json(g.min_ratio) : nullptr},
                   {"max_step_over_bound", std::isfinite(g.max_ratio) ? nlohmann::json(g.max_ratio) : nullptr}});
  }
  return out;
}

// Per tau_m, on every rank: its problem, separation and exact reference (each rank's
// points need every reference).
struct TauSetup {
  std::vector<TauResult> results;  // points still empty
  std::vector<std::unique_ptr<Problem>> problems;
  std::vector<Eigen::MatrixXd> refs;
};

TauSetup PrepareTaus(StudyContext& ctx, const Config& base, const Settings& st) {
  TauSetup out;
  for (double tau : st.tau_m) {
    out.problems.push_back(BuildProblem(ctx.registry, TauConfig(ctx, base, st, tau)));
    const Problem& problem = *out.problems.back();
    TauResult r;
    r.tau = tau;
    ctx.progress.Stage(kStudy, fmt::format("tau_m = {} s: exact reference (CVODE 1e-12)", tau));
    const RunResult ref = ExactReference(problem, st.output_dt);
    if (!ref.status.ok)
      throw std::runtime_error("the exact reference failed: " +
                               ref.status.Describe(problem.state_names()));
    ctx.progress.Stage(kStudy, fmt::format("tau_m = {} s: eigen-analysis (separation)", tau));
    r.separation = MeasureSeparation(ctx.registry, problem, tau);
    r.dim = problem.dim();
    r.rhs_time_us = MeasureRhsTimeUs(problem, ref.t, ref.y);
    out.refs.push_back(ref.y);
    out.results.push_back(std::move(r));
  }
  return out;
}

// Every point of every tau_m, split over the ranks (SPEC 6.4), in two phases.  First
// the recorded runs (errors, counts): the lines' values, then the sweep extension's
// rounds (ExtendSweeps: every line gets coarser steps up to its stability limit or
// output_dt, or tolerances up to 0.5), each round split
// over the ranks by point.  Then the timing, split by tau_m: on one rank every ok point
// of a tau_m is timed in interleaved rounds (SPEC 3), so that the factors between its
// lines see the same machine.  Returns the number of failed points.
std::int64_t MeasurePoints(StudyContext& ctx, const Settings& st,
                           const std::vector<SweepLine>& lines, TauSetup& taus,
                           double loosest_target) {
  std::vector<SweepCase> cases;
  for (size_t k = 0; k < st.tau_m.size(); ++k)
    for (const auto& line : lines)
      for (double v : line.values) cases.push_back({k, &line, v, false});
  std::vector<const Problem*> problems;
  std::vector<const Eigen::MatrixXd*> exact;
  for (size_t k = 0; k < st.tau_m.size(); ++k)
    problems.push_back(taus.problems[k].get()), exact.push_back(&taus.refs[k]);
  std::vector<SweepCase> all;
  std::vector<SweepMeasurement> points =
      MeasureSweepsOverRanks(kStudy, ctx.progress, problems, exact, cases,
                             {st.output_dt, st.runs, st.warmup, true, ExtensionRounds(ctx.quick)},
                             /*extend=*/loosest_target > 0, &all);
  std::int64_t failed = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    const size_t k = all[i].group;
    points[i].scenario = st.scenario;
    failed += points[i].status != "ok";
    taus.results[k].points.push_back(std::move(points[i]));
  }
  return failed;
}

}  // namespace

void RunCrossoverStudy(StudyContext& ctx) {
  const Config base = BaseConfig(ctx);
  const Settings st = ReadSettings(ctx, ctx.registry);
  const std::vector<SweepLine> lines = Lines(ctx.registry, st);
  // Every tau_m builds, and every line's integrator takes its options (a bad coupling or
  // table is refused here, before any work).
  for (double tau : st.tau_m) BuildProblem(ctx.registry, TauConfig(ctx, base, st, tau));
  const auto first = BuildProblem(ctx.registry, TauConfig(ctx, base, st, st.tau_m.front()));
  RequireWithinLimits(base, st, lines, first->t_final() - first->t0());
  for (const auto& line : lines)
    for (double v : line.values) first->Prepare(line.options(v), line.partition);
  if (ctx.check_only) return;

  std::map<std::pair<std::string, std::string>, bool> multirate_of;
  for (const MethodSpec& m : st.methods) multirate_of[{m.label, m.partition}] = IsMultirate(m);
  const auto multirate = [&](const SweepMeasurement& p) {
    return multirate_of.at({p.method, p.partition});
  };
  // The same-code baselines: the hand-written adaptive single-rate integrators (traits,
  // so a new one counts without an edit here); CVODE by name.
  std::map<std::string, std::string> integrator_of;
  for (const MethodSpec& m : st.methods) integrator_of[m.label] = m.base.name;
  const BaselineGroups baselines{
      [&](const SweepMeasurement& p) {
        const IntegratorTraits& t = FindIntegrator(integrator_of.at(p.method)).traits;
        return t.hand_written && t.adaptive && !t.multirate;
      },
      [&](const SweepMeasurement& p) { return integrator_of.at(p.method) == "cvode"; }};
  std::vector<double> targets;
  for (double t = 0.1; t >= st.lowest_decade * (1 - 1e-9); t /= 10) targets.push_back(t);
  TauSetup taus = PrepareTaus(ctx, base, st);
  const std::int64_t failed = MeasurePoints(ctx, st, lines, taus, targets.front());
  std::vector<TauResult>& results = taus.results;
  std::int64_t total = 0, extended = 0;
  for (const auto& r : results)
    for (const auto& p : r.points) ++total, extended += p.extended;
  WritePoints(ctx.out_dir / "points.csv", results, multirate);
  WriteSeparation(ctx.out_dir / "separation.csv", results);
  Survivals survivals;
  const Verdicts verdicts =
      WriteBands(ctx.out_dir / "bands.csv", results, multirate, baselines, targets, survivals);
  const nlohmann::json crossovers = Crossovers(ctx.out_dir / "crossover.csv", results, verdicts, targets);
  WriteBandOrders(ctx.out_dir / "band_orders.csv", results, multirate, targets);
  nlohmann::json summary;
  summary["model"] = kModel;
  summary["scenario"] = st.scenario;
  for (const auto& r : results) {
    summary["separation"].push_back(
        {{"tau_m", r.tau}, {"separation_median", r.separation.Median()}});
    summary["rhs_time_us"].push_back({{"tau_m", r.tau}, {"rhs_time_us", r.rhs_time_us}});
  }
  summary["crossovers"] = crossovers;
  // Does a multirate win survive against the same-code baseline (bands.csv
  // verdict_over_same_code), in both metrics and both cost measures?
  summary["same_code"] = nlohmann::json::array();
  for (const auto& metric : Metrics())
    for (const auto& measure : Measures()) {
      const Survival sv = survivals.count({metric, measure}) ? survivals.at({metric, measure}) : Survival{};
      summary["same_code"].push_back(
          {{"metric", metric}, {"cost_measure", measure}, {"multirate_wins", sv.wins},
           {"also_over_same_code", sv.survive}, {"tie_with_same_code", sv.tie},
           {"lost_to_same_code", sv.lost}, {"same_code_not_reached", sv.unreached}});
    }
  summary["headline"] = Headline(crossovers);
  summary["failures"] = WriteFailures(ctx.out_dir, results, st.methods);
  summary["tie_rule"] =
      "costs at equal accuracy, the cost to reach error <= the band on both sides: each line's "
      "lower envelope, interpolated log-log between the two envelope runs that bracket the "
      "band, or the cheapest envelope run's own cost when it is already as accurate ('not "
      "reached' only when no run is; a winner at a run more accurate than the band: column "
      "dominates); time = median of interleaved repetitions with a "
      "distribution-free interval of the median (coverage in the *_ci_level columns: "
      "1 - 2^(1-n) for the min-max of n runs, 98.4 % at 7), factor interval = [low / high, "
      "high / low] (coverage by the union bound); near_threshold = 1 where the deciding bound "
      "lies within 5 % of 1.1 (1.2 without an interval); a winner only when the whole factor interval lies above 1.1 (RHS counts: the "
      "factor above 1.2), else tie";
  WriteResultFile(ctx.out_dir / "summary.json", summary.dump(2) + "\n");
  ctx.meta["points"] = total;
  ctx.meta["extended_points"] = extended;
  ctx.meta["failed_points"] = failed;
  ctx.meta["headline"] = summary["headline"];
  ctx.meta["rhs_time_us"] = summary["rhs_time_us"];
  if (ctx.config.model != kModel) ctx.meta["note"] = "run on quadrotor-rotors with its defaults";
}

}  // namespace quadmr
