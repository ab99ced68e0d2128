// Study `stability` (SPEC 4.6, beyond the paper, which claims that the forward
// strategy has the largest stability region): the spectral radius rho(H) of the
// one-macro-step amplification matrix of the multirate explicit Euler (SPEC 2) on
// the linearised closed loop y' = J y, J = df/dy at trajectory times, for each
// strategy, partition and m; hmax as SPEC 6.3 defines it; and on `linear2` the
// stability region of each strategy.  The matrices come from running
// quadmr::MultirateEuler itself on the frozen linear system (analysis/amplification.h,
// where the closed form checked against it in tests/stability_test.cc also lives).
//
// Beside the multirate Euler, every single-rate method whose stability function is
// built here (analysis/stability_function.h: euler, heun, rk4, erk-adaptive bs32 and
// dp54, esdirk esdirk32 and esdirk43) from J's eigenvalues alone, so it runs on a
// 1000-state model; meta "covered" lists what is analysed and what is not.  A
// linearisation with Re lambda > 0 is noted (linearisation.csv, meta "notes"): its
// exact solution grows, so every explicit method has rho > 1 at small H and the hmax
// of 0 there is no step-size limit.  The multirate part builds n x n matrices by
// running the scheme (n^3 m work per H); past limits.max_steps it is skipped with a
// note (meta "multirate_skipped") instead of refusing the whole study.
//
// Files: rho.csv `strategy,partition,m,H,t,rho`; hmax.csv `strategy,partition,m,hmax`
// (quadrotor rows: minimum over the linearisation times; linear2 rows under the
// partition names `linear2:<name>`); hmax_by_time.csv (the per-time values behind
// the minimum); region.csv `strategy,m,H,a,b,c,d,rho` (stable where rho <= 1):
// linear2 over the (H, a) plane with b, c, d fixed; region_boundary.csv
// `strategy,m,a,b,c,d,hmax`: the edge of that region, hmax as a function of a;
// single_rate.csv `method,integrator,table,t,hmax,linearisation` (hmax per time,
// searched as hmax.csv's) and single_rate_rho.csv `method,H,t,rho`; linearisation.csv
// `t,max_re_lambda,max_abs_lambda,stable,note`.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/errors.h"
#include "analysis/amplification.h"
#include "analysis/eigen_analysis.h"
#include "analysis/linearisation.h"
#include "analysis/stability_function.h"
#include "comparison/split.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

constexpr const char* kStudy = "stability";

struct StabilitySettings {
  std::vector<int> m;
  std::vector<double> times;              // linearisation times (empty: whole seconds)
  std::map<std::string, double> linear2;  // a, b, c, d
  int rho_points = 0;                     // H grid of rho.csv, log-spaced over [rho_h_min, 2]
  double rho_h_min = 1e-3;
  StabilityScan scan;
  int region_h_points = 0, region_a_points = 0;
  double region_a_min = 0, region_a_max = 0;
};

// linear2's parameters: registry defaults, then the config's [params] when the model
// is linear2, then [stability] a, b, c, d.
StabilitySettings ReadSettings(StudyContext& ctx) {
  StudySettings s(ctx.config, kStudy, StabilitySettingsKeys());
  StabilitySettings out;
  out.m = s.Integers("m", {1, 2, 4, 8});
  for (int m : out.m)
    if (m < 1)
      throw InputError(fmt::format("stability.m: multirate factor must be >= 1 (got {})", m));
  if (s.Has("times")) out.times = s.Numbers("times", {});
  for (const auto& [k, v] : ctx.registry.model("linear2").params) out.linear2[k] = v;
  if (ctx.config.model == "linear2")
    for (const auto& [k, v] : ctx.config.params) out.linear2[k] = v;
  for (auto& [k, v] : out.linear2) v = s.Number(k, v);
  out.rho_points = s.Integer("rho_points", ctx.quick ? 24 : 120);
  out.rho_h_min = s.Number("rho_h_min", 1e-3);
  // Grid spacing of the hmax scan: 0.5 % (5 % with --quick); the bisection then pins
  // the crossing to 1e-9 either way, the spacing only bounds the unstable windows
  // that could slip between two grid points.
  out.scan.ratio = s.Number("scan_ratio", ctx.quick ? 1.05 : 1.005);
  out.scan.h_first = s.Number("scan_h_first", out.scan.h_first);
  out.region_h_points = s.Integer("region_h_points", ctx.quick ? 24 : 120);
  out.region_a_points = s.Integer("region_a_points", ctx.quick ? 17 : 81);
  // Default a-range: from four times the configured fast rate up to 0, so that the
  // fast-step limit 2m/|a| of every m in {1, ..., 8} falls inside (0, 2].
  const double a_span = 4.0 * std::max(std::abs(out.linear2["a"]), 1.0);
  const std::vector<double> a_range = s.Numbers("region_a", {-a_span, 0.0});
  if (a_range.size() != 2 || !(a_range[0] < a_range[1]))
    throw InputError("stability.region_a: expected [lo, hi] with lo < hi");
  out.region_a_min = a_range[0];
  out.region_a_max = a_range[1];
  if (out.rho_points < 2 || out.region_h_points < 2 || out.region_a_points < 2)
    throw InputError("stability.rho_points, region_h_points, region_a_points: must be >= 2");
  if (!(out.rho_h_min > 0 && out.rho_h_min < out.scan.h_last))
    throw InputError("stability.rho_h_min: must be in (0, 2)");
  if (!(out.scan.ratio > 1.0) || !(out.scan.h_first > 0 && out.scan.h_first < out.scan.h_last))
    throw InputError("stability.scan_ratio: must be > 1; stability.scan_h_first: in (0, 2)");
  // Each amplification matrix is m fast steps; the region grid is one row each.
  const double m_max = *std::max_element(out.m.begin(), out.m.end());
  const double region = static_cast<double>(out.region_h_points) * out.region_a_points;
  ctx.config.limits.RequireSteps(
      m_max * (out.rho_points + region),
      "max(stability.m) x (rho_points + region_h_points x region_a_points)");
  ctx.config.limits.RequireRows(3.0 * region, "3 strategies x region_h_points x region_a_points");
  ctx.meta["settings"] = s.resolved();
  return out;
}

// n points log-spaced over [lo, hi], both included.
std::vector<double> LogGrid(double lo, double hi, int n) {
  std::vector<double> g;
  for (int i = 0; i < n; ++i) g.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  g.back() = hi;
  return g;
}

std::function<double(double)> RhoOf(const Eigen::MatrixXd& J, const Partition& p,
                                    SlowCoupling coupling, int m) {
  return [&J, p, coupling, m](double H) {
    return SpectralRadius(AmplificationByScheme(J, p, coupling, H, m));
  };
}

struct Writers {
  CsvWriter rho, hmax, hmax_by_time;
  explicit Writers(const std::filesystem::path& dir)
      : rho(dir / "rho.csv", {"strategy", "partition", "m", "H", "t", "rho"}),
        hmax(dir / "hmax.csv", {"strategy", "partition", "m", "hmax"}),
        hmax_by_time(dir / "hmax_by_time.csv", {"strategy", "partition", "m", "t", "hmax"}) {}
};

// One independent run of the study (SPEC 6.4 splits them over the ranks): rho on an H
// grid and hmax, at each of the linearisation points (quadrotor cells) or of the a
// values (region cells); rho[point * grid + k].
struct RhoCell {
  std::vector<double> rho, hmax;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(RhoCell, rho, hmax)

// The cells' results in cell order, over the ranks; `jacobian(j, i)` is cell j's i-th
// of `count` matrices, `scheme(j)` its strategy, partition and m.
struct CellScheme {
  const MultirateStrategy* strategy;
  const Partition* partition;
  int m;
  size_t a_index = 0;  // region cells: which a
};
std::vector<RhoCell> ComputeCells(StudyContext& ctx, const StabilitySettings& st,
                                  const std::vector<double>& grid, const std::vector<CellScheme>& cells,
                                  size_t count,
                                  const std::function<Eigen::MatrixXd(size_t, size_t)>& jacobian) {
  return parallel::SplitRuns<RhoCell>(
      static_cast<std::int64_t>(cells.size()),
      [&](std::int64_t j) {
        const CellScheme& c = cells[static_cast<size_t>(j)];
        RhoCell r;
        for (size_t i = 0; i < count; ++i) {
          const Eigen::MatrixXd J = jacobian(static_cast<size_t>(j), i);
          const auto rho = RhoOf(J, *c.partition, c.strategy->coupling, c.m);
          for (double H : grid) r.rho.push_back(rho(H));
          r.hmax.push_back(FindHmax(rho, st.scan).hmax);
        }
        return r;
      },
      ToCbor<RhoCell>, FromCbor<RhoCell>, SplitFor(kStudy, ctx.progress));
}

// rho on the H grid and hmax at every linearisation point, for every strategy,
// partition and m; hmax.csv gets the minimum over the points.  `label` names the
// partition in the files.  Returns hmax[partition label][m][strategy].
using HmaxTable = std::map<std::string, std::map<int, std::map<std::string, double>>>;
HmaxTable AnalysePoints(StudyContext& ctx, Writers& out, const StabilitySettings& st,
                        const std::vector<LinearisationPoint>& points,
                        const std::vector<Partition>& partitions, const std::string& prefix) {
  const std::vector<double> grid = LogGrid(st.rho_h_min, st.scan.h_last, st.rho_points);
  std::vector<CellScheme> cells;
  for (const auto& strategy : MultirateStrategies())
    for (const Partition& p : partitions)
      for (int m : st.m) cells.push_back({&strategy, &p, m});
  const auto computed = ComputeCells(ctx, st, grid, cells, points.size(),
                                     [&](size_t, size_t i) { return points[i].J; });
  HmaxTable table;
  for (size_t j = 0; j < cells.size(); ++j) {
    const CellScheme& c = cells[j];
    const std::string& name = c.strategy->name;
    const std::string label = prefix + c.partition->name;
    double hmax = st.scan.h_last;
    for (size_t i = 0; i < points.size(); ++i) {
      for (size_t k = 0; k < grid.size(); ++k)
        out.rho.Row({name, label, std::int64_t{c.m}, grid[k], points[i].t,
                     computed[j].rho[i * grid.size() + k]});
      const double h = computed[j].hmax[i];
      out.hmax_by_time.Row({name, label, std::int64_t{c.m}, points[i].t, h});
      hmax = std::min(hmax, h);
    }
    out.hmax.Row({name, label, std::int64_t{c.m}, hmax});
    table[label][c.m][name] = hmax;
  }
  return table;
}

// linear2 over the (H, a) plane with b, c, d fixed: rho at every grid point, and the
// region's edge hmax(a) by the same search as hmax.csv; one cell per (strategy, m, a).
void WriteRegion(StudyContext& ctx, const StabilitySettings& st, const Partition& split) {
  CsvWriter region(ctx.out_dir / "region.csv", {"strategy", "m", "H", "a", "b", "c", "d", "rho"});
  CsvWriter edge(ctx.out_dir / "region_boundary.csv",
                 {"strategy", "m", "a", "b", "c", "d", "hmax"});
  const double b = st.linear2.at("b"), c = st.linear2.at("c"), d = st.linear2.at("d");
  const std::vector<double> hs = LogGrid(st.rho_h_min, st.scan.h_last, st.region_h_points);
  auto a_of = [&](size_t i) {
    return st.region_a_min +
           (st.region_a_max - st.region_a_min) * static_cast<double>(i) / (st.region_a_points - 1);
  };
  const auto na = static_cast<size_t>(st.region_a_points);
  std::vector<CellScheme> cells;
  for (const auto& strategy : MultirateStrategies())
    for (int m : st.m)
      for (size_t i = 0; i < na; ++i) cells.push_back({&strategy, &split, m, i});
  const auto computed = ComputeCells(ctx, st, hs, cells, 1, [&](size_t j, size_t) {
    Eigen::MatrixXd J(2, 2);
    J << a_of(cells[j].a_index), b, c, d;
    return J;
  });
  for (size_t j = 0; j < cells.size(); ++j) {
    const std::string& name = cells[j].strategy->name;
    const std::int64_t m = cells[j].m;
    const double a = a_of(cells[j].a_index);
    for (size_t k = 0; k < hs.size(); ++k)
      region.Row({name, m, hs[k], a, b, c, d, computed[j].rho[k]});
    edge.Row({name, m, a, b, c, d, computed[j].hmax[0]});
  }
}

// Per partition and m: every strategy's hmax and which strategies have the largest
// (all of them when they tie to 1e-5 relative).
nlohmann::json LargestRegion(const HmaxTable& table) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [partition, by_m] : table)
    for (const auto& [m, by_strategy] : by_m) {
      double best = 0;
      for (const auto& [name, h] : by_strategy) best = std::max(best, h);
      std::vector<std::string> largest;
      for (const auto& [name, h] : by_strategy)
        if (h >= best * (1 - 1e-5)) largest.push_back(name);
      j[partition][std::to_string(m)] = {{"hmax", by_strategy}, {"largest", largest}};
    }
  return j;
}

}  // namespace

const std::vector<std::string>& StabilitySettingsKeys() {
  static const std::vector<std::string> keys = {"a", "b", "c", "d", "m", "times", "rho_points",
                                                "rho_h_min", "scan_ratio", "scan_h_first",
                                                "region_h_points", "region_a", "region_a_points"};
  return keys;
}

// The model's multirate part costs, per amplification matrix, n columns of m fast steps
// of n components each (n^2 m), for every grid point and hmax search (about 64 more)
// of every strategy, partition and time: skipped with a note past limits.max_steps
// (MultirateWork; the swarm, made of blocks, is refused before this by
// RequireSingleBlockModel).
// The study linearises one vehicle's closed loop and lifts its partitions' strategies
// onto it; a model of identical blocks (the swarm) ended in an internal error (issue 26:
// std::bad_alloc at N = 2, eigen.dt named at N = 16), so it is bad input, up front.
void RequireSingleBlockModel(const StudyContext& ctx) {
  if (ctx.registry.model(ctx.config.model).block_state_names.empty()) return;
  std::vector<std::string> valid;
  for (const auto& name : ctx.registry.model_names())
    if (ctx.registry.model(name).block_state_names.empty()) valid.push_back(name);
  throw InputError(fmt::format("stability: needs a model with one block of states (valid: {}); "
                               "model '{}' is made of identical blocks",
                               fmt::join(valid, ", "), ctx.config.model));
}

// "" when the multirate part fits limits.max_steps, else why it is skipped (the
// single-rate part, from eigenvalues, runs at any size).
std::string MultirateWork(StudyContext& ctx, const StabilitySettings& st) {
  if (ctx.config.model == "linear2") return "";
  RequireSingleBlockModel(ctx);
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  const double n = problem->dim();
  RequireTimesInSpan(st.times, *problem, "stability.times");
  const double times = st.times.empty() ? WholeSecondTimes(*problem).size() : st.times.size();
  const double partitions = StudyPartitions(ctx.registry, ctx.config).size() + 1.0;  // + suggested
  const double m_max = *std::max_element(st.m.begin(), st.m.end());
  const double work = n * n * m_max * (st.rho_points + 64.0) *
                      static_cast<double>(MultirateStrategies().size()) * partitions * times;
  if (work <= ctx.config.limits.max_steps) return "";
  return fmt::format(
      "mr-euler amplification matrices on model '{}' ({} states): states^2 x max(stability.m) x "
      "(rho_points + 64) x strategies x partitions x times = {:.3g} > limits.max_steps = {:.3g} "
      "(each matrix runs the scheme from every unit vector); skipped, the single-rate methods are "
      "analysed from the eigenvalues (raise limits.max_steps, or lower stability.m, "
      "stability.times, stability.rho_points to run it)",
      ctx.config.model, problem->dim(), work, ctx.config.limits.max_steps);
}

// The linearisation's own growth at every point (linearisation.csv, meta "notes") and
// rho / hmax of every single-rate method from the eigenvalues (single_rate*.csv,
// meta "single_rate_hmax": the minimum over the times).
void AnalyseSingleRate(StudyContext& ctx, const StabilitySettings& st,
                       const std::vector<LinearisationPoint>& points) {
  CsvWriter lin(ctx.out_dir / "linearisation.csv",
                {"t", "max_re_lambda", "max_abs_lambda", "stable", "note"});
  CsvWriter single(ctx.out_dir / "single_rate.csv",
                   {"method", "integrator", "table", "t", "hmax", "linearisation"});
  CsvWriter single_rho(ctx.out_dir / "single_rate_rho.csv", {"method", "H", "t", "rho"});
  const std::vector<double> grid = LogGrid(st.rho_h_min, st.scan.h_last, st.rho_points);
  std::vector<Eigen::VectorXcd> values;
  std::vector<bool> unstable;
  nlohmann::json notes = nlohmann::json::array(), unstable_times = nlohmann::json::array();
  for (const auto& p : points) {
    values.push_back(JacobianEigenvalues(p.J));
    const LinearisationGrowth g = GrowthOf(values.back());
    unstable.push_back(g.unstable);
    std::string note;
    if (g.unstable) {
      note = fmt::format("linearisation unstable at t = {} (max Re lambda = {:.6g} > 0), hmax not "
                         "defined: the exact solution grows, so rho > 1 at small H for every "
                         "explicit method and hmax = 0 is no step-size limit",
                         p.t, g.max_real);
      notes.push_back(note);
      unstable_times.push_back(p.t);
      ctx.progress.Stage(kStudy, note);
    }
    lin.Row({p.t, g.max_real, values.back().cwiseAbs().maxCoeff(),
             std::string(g.unstable ? "no" : "yes"), note});
  }
  nlohmann::json hmax_min = nlohmann::json::object();
  for (const SingleRateMethod& method : SingleRateMethods()) {
    double least = st.scan.h_last;
    for (size_t i = 0; i < points.size(); ++i) {
      const auto rho = [&](double H) { return SingleRateSpectralRadius(method, values[i], H); };
      for (double H : grid) single_rho.Row({method.label, H, points[i].t, rho(H)});
      const double h = FindHmax(rho, st.scan).hmax;
      single.Row({method.label, method.integrator, method.table, points[i].t, h,
                  std::string(unstable[i] ? "unstable" : "stable")});
      least = std::min(least, h);
    }
    hmax_min[method.label] = least;
  }
  ctx.meta["single_rate_hmax"] = hmax_min;
  if (!notes.empty()) {
    ctx.meta["notes"] = notes;
    ctx.meta["unstable_linearisation_times"] = unstable_times;
  }
}

// What the study analyses and what it does not (meta "covered").
nlohmann::json Coverage(const std::string& multirate_skipped) {
  std::vector<std::string> multirate, single;
  for (const auto& s : MultirateStrategies()) multirate.push_back(s.name);
  for (const auto& m : SingleRateMethods()) single.push_back(m.label);
  return {{"multirate", multirate_skipped.empty() ? multirate : std::vector<std::string>{}},
          {"multirate_note", multirate_skipped.empty()
                                 ? "mr-euler with fast_step = explicit, by running the scheme"
                                 : "skipped: " + multirate_skipped},
          {"single_rate", single},
          {"not_covered",
           "arkode-erk, arkode-imex, arkode-mri, mri-adaptive, mr-fleet, cvode (no stability "
           "function built here: SUNDIALS' tables and multistep/multirate couplings), mr-euler "
           "with fast_step = exponential; linear2's region: mr-euler only"}};
}

void RunStabilityStudy(StudyContext& ctx) {
  const StabilitySettings st = ReadSettings(ctx);
  const std::string multirate_skipped = MultirateWork(ctx, st);
  if (ctx.check_only && ctx.refuse_skipped_parts && !multirate_skipped.empty())
    throw InputError(multirate_skipped);
  if (ctx.check_only) return;
  Writers out(ctx.out_dir);
  nlohmann::json largest = nlohmann::json::object();
  ctx.meta["covered"] = Coverage(multirate_skipped);

  // The configured scenario's closed loop along its trajectory (linear2 has a
  // constant Jacobian and is covered by its own part below).
  if (ctx.config.model != "linear2") {
    const auto problem = BuildProblem(ctx.registry, ctx.config);
    const std::vector<double> times = st.times.empty() ? WholeSecondTimes(*problem) : st.times;
    ctx.meta["times"] = times;
    ctx.progress.Stage(kStudy,
                       fmt::format("{} linearised at {} times", ctx.config.model, times.size()));
    const auto points = LineariseAlongReference(*problem, times, "stability.times");
    ctx.progress.Stage(kStudy, "single-rate methods: rho(H) and hmax from the eigenvalues");
    AnalyseSingleRate(ctx, st, points);
    if (multirate_skipped.empty()) {
      bool computed_here = false;
      const Partition suggested = SuggestedPartitionFor(ctx.results_dir, ctx.registry, ctx.config,
                                                        ctx.quick, &computed_here);
      if (computed_here) ctx.meta["suggested_computed_here"] = true;  // no eigen/suggested.json
      const auto partitions = StudyPartitions(ctx.registry, ctx.config, suggested);
      for (const auto& p : partitions)
        ctx.meta["partitions"][p.name] = FastStateNames(p, problem->state_names());
      ctx.progress.Stage(kStudy, "rho(H) and hmax per strategy, partition and m");
      largest.update(LargestRegion(AnalysePoints(ctx, out, st, points, partitions, "")));
    } else {
      ctx.meta["multirate_skipped"] = multirate_skipped;
      ctx.progress.Stage(kStudy, multirate_skipped);
    }
  }

  // linear2 with its parameters from the config.
  ctx.progress.Stage(kStudy,
                     fmt::format("linear2 (a = {}, b = {}, c = {}, d = {})", st.linear2.at("a"),
                                 st.linear2.at("b"), st.linear2.at("c"), st.linear2.at("d")));
  toml::table linear2_params;
  for (const auto& [k, v] : st.linear2) linear2_params.insert(k, v);
  const Config linear2 = ParseConfig(
      ctx.registry, toml::table{{"model", "linear2"}, {"params", std::move(linear2_params)}});
  const auto problem2 = BuildProblem(ctx.registry, linear2);
  LinearisationPoint point2{problem2->t0(), problem2->initial_state(),
                            problem2->Jacobian(problem2->t0(), problem2->initial_state())};
  std::vector<Partition> partitions2 = StudyPartitions(ctx.registry, linear2);
  if (ctx.config.model == "linear2" && ctx.config.partition_is_list)
    partitions2.push_back(ResolvePartition(ctx.registry, ctx.config));
  ctx.meta["linear2"] = st.linear2;
  largest.update(LargestRegion(AnalysePoints(ctx, out, st, {point2}, partitions2, "linear2:")));
  ctx.meta["largest_region"] = largest;

  ctx.progress.Stage(kStudy, "linear2 stability region over (H, a)");
  WriteRegion(ctx, st, ctx.registry.partition("linear2", "split"));
}

}  // namespace quadmr
