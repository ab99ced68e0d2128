#include "control/summary.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/attribution.h"

namespace quadmr::control {

namespace {

using Results = std::vector<std::vector<ExperimentResult>>;

// Index of the setting called `name`, or -1.
long Find(const std::vector<Setting>& settings, const std::string& name) {
  for (size_t i = 0; i < settings.size(); ++i)
    if (settings[i].name == name) return static_cast<long>(i);
  return -1;
}

// Every seed runs the same sensor noise (and scatter draws) in every setting, so the
// per-seed difference with - without removes what the seeds share; its mean and 95 %
// interval (Student's t, n - 1 dof) sit beside Welch's unpaired test as `paired`.
nlohmann::json Paired(const std::vector<ExperimentResult>& without,
                      const std::vector<ExperimentResult>& with, const std::vector<size_t>& test,
                      bool iae) {
  std::vector<double> d;
  for (size_t k : test)
    if (k < without.size() && k < with.size() && without[k].status == "ok" &&
        with[k].status == "ok")
      d.push_back(iae ? with[k].iae[0] - without[k].iae[0] : with[k].rmse[0] - without[k].rmse[0]);
  const PairedDifference p = PairedMeanDifference(d);
  return {{"diff_mean", p.mean}, {"ci95_low", p.ci95_low}, {"ci95_high", p.ci95_high}, {"n", p.n}};
}

}  // namespace

nlohmann::json CompareRuns(const std::vector<ExperimentResult>& without,
                           const std::vector<ExperimentResult>& with,
                           const std::vector<size_t>& test) {
  auto welch = [&](bool iae) {
    nlohmann::json j = ComparisonJson(
        WelchOneSided(OkValues(without, iae, 0, &test), OkValues(with, iae, 0, &test)));
    nlohmann::json paired = Paired(without, with, test, iae);
    const double to_reduction = -100.0 / j["without_mean"].get<double>();
    paired["reduction_percent"] = paired["diff_mean"].get<double>() * to_reduction;
    paired["reduction_ci95_low"] = paired["ci95_high"].get<double>() * to_reduction;
    paired["reduction_ci95_high"] = paired["ci95_low"].get<double>() * to_reduction;
    j["paired"] = std::move(paired);
    return j;
  };
  return {{"rmse", welch(false)}, {"iae", welch(true)}};
}

namespace {

nlohmann::json Compare(const std::vector<ExperimentResult>& without,
                       const std::vector<ExperimentResult>& with, const std::vector<size_t>& test) {
  return CompareRuns(without, with, test);
}

bool HasDtm(const Setting& s) {
  return s.options.predictor == PredictorKind::kPaper ||
         s.options.predictor == PredictorKind::kKinematic;
}

// The best of a sweep: among the settings in `groups` whose predictor is `label`, the
// one of lowest mean RMSE of e_x on the selection seeds; whether its Delta t_m is the
// smallest or largest of the candidates (then the optimum may lie outside the sweep).
struct Best {
  long index = -1;
  bool at_edge = false;
  // "lower": the smallest Delta t_m won (its continuation, Delta t_m -> 0, is no-model
  // itself); "upper": the largest won, so the optimum may lie beyond the sweep.
  std::string edge;
};
Best BestOf(const std::vector<Setting>& settings, const Results& results,
            const std::vector<std::string>& groups, const std::string& label,
            const std::vector<size_t>& selection) {
  Best best;
  double best_mean = std::numeric_limits<double>::infinity();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int candidates = 0;
  for (size_t i = 0; i < settings.size(); ++i) {
    const Setting& s = settings[i];
    if (std::find(groups.begin(), groups.end(), s.group) == groups.end() ||
        PredictorLabel(s.options) != label)
      continue;
    ++candidates;
    if (HasDtm(s)) {
      lo = std::min(lo, s.options.paper.dt_m);
      hi = std::max(hi, s.options.paper.dt_m);
    }
    const double mean = Mean(OkValues(results[i], false, 0, &selection));
    if (mean < best_mean) {
      best_mean = mean;
      best.index = static_cast<long>(i);
    }
  }
  if (best.index >= 0 && candidates > 1 && HasDtm(settings[best.index])) {
    const double d = settings[best.index].options.paper.dt_m;
    best.at_edge = d == lo || d == hi;
    best.edge = d == hi ? "upper" : d == lo ? "lower" : "";
  }
  return best;
}

// The settings of a sweep that the test seeds cannot tell from its best (SPEC 3's tie
// rule on the error): every candidate of BestOf's sweep against the best, Welch's 95 %
// interval of mean RMSE(candidate) - mean RMSE(best) on the test seeds; a candidate
// whose interval contains 0 ties with the best.  The plateau is the run of ties around
// the best along Delta t_m (dt_m_low .. dt_m_high); `contiguous` says whether every tie
// lies inside it.
nlohmann::json Plateau(const std::vector<Setting>& settings, const Results& results,
                       const std::vector<std::string>& groups, const std::string& label, long best,
                       const std::vector<size_t>& test) {
  struct Candidate {
    double dt_m;
    long index;
    std::string verdict;
  };
  std::vector<Candidate> sweep;
  nlohmann::json members = nlohmann::json::array();
  const std::vector<double> at_best = OkValues(results[best], false, 0, &test);
  for (size_t i = 0; i < settings.size(); ++i) {
    const Setting& s = settings[i];
    if (std::find(groups.begin(), groups.end(), s.group) == groups.end() ||
        PredictorLabel(s.options) != label || !HasDtm(s))
      continue;
    if (static_cast<long>(i) == best) {
      sweep.push_back({s.options.paper.dt_m, best, "best"});
      continue;
    }
    nlohmann::json c = ComparisonJson(WelchOneSided(at_best, OkValues(results[i], false, 0, &test)));
    const std::string verdict = c["verdict"];
    sweep.push_back({s.options.paper.dt_m, static_cast<long>(i), verdict});
    members.push_back({{"setting", s.name},
                       {"dt_m", s.options.paper.dt_m},
                       {"verdict", verdict == "tie" ? "tie" : verdict + " than the best"},
                       {"tie", verdict == "tie"},
                       {"rmse_mean", c["with_mean"]},
                       {"diff_mean", c["diff_mean"]},
                       {"ci95_low", c["ci95_low"]},
                       {"ci95_high", c["ci95_high"]},
                       {"p_two_sided", c["p_two_sided"]}});
  }
  std::sort(sweep.begin(), sweep.end(),
            [](const Candidate& a, const Candidate& b) { return a.dt_m < b.dt_m; });
  size_t lo = 0;
  while (lo < sweep.size() && sweep[lo].index != best) ++lo;
  if (lo == sweep.size()) return nullptr;
  size_t hi = lo;
  while (lo > 0 && sweep[lo - 1].verdict == "tie") --lo;
  while (hi + 1 < sweep.size() && sweep[hi + 1].verdict == "tie") ++hi;
  nlohmann::json dt_m = nlohmann::json::array();
  bool contiguous = true;
  for (size_t k = 0; k < sweep.size(); ++k) {
    const bool inside = k >= lo && k <= hi;
    if (inside) dt_m.push_back(sweep[k].dt_m);
    if (!inside && sweep[k].verdict == "tie") contiguous = false;
  }
  nlohmann::json j;
  j["rule"] =
      "a Delta t_m ties with the best when the 95 % interval (Welch) of mean rmse_x(it) - "
      "mean rmse_x(best) on the test seeds contains 0; the plateau is the run of ties around "
      "the best along Delta t_m";
  j["best_setting"] = settings[best].name;
  j["best_dt_m"] = settings[best].options.paper.dt_m;
  j["dt_m"] = dt_m;
  j["dt_m_low"] = sweep[lo].dt_m;
  j["dt_m_high"] = sweep[hi].dt_m;
  j["at_sweep_edge"] = lo == 0 || hi + 1 == sweep.size();
  j["contiguous"] = contiguous;
  j["candidates"] = members;
  return j;
}

// Mean over all seeds of a per-run measure of the predictor.
double MeanOf(const std::vector<ExperimentResult>& runs, double ExperimentResult::*field) {
  std::vector<double> v;
  for (const auto& r : runs)
    if (r.status == "ok" && std::isfinite(r.*field)) v.push_back(r.*field);
  return Mean(v);
}

nlohmann::json SettingJson(const Setting& s, const std::vector<ExperimentResult>& runs) {
  nlohmann::json j;
  j["group"] = s.group;
  j["predictor"] = PredictorLabel(s.options);
  j["runs"] = runs.size();
  size_t ok = 0;
  for (const auto& r : runs) ok += r.status == "ok";
  j["ok_runs"] = ok;
  for (int axis = 0; axis < 4; ++axis)
    for (bool iae : {false, true}) {
      const std::vector<double> v = OkValues(runs, iae, axis);
      const std::string key = std::string(iae ? "iae_" : "rmse_") + kErrorAxes[axis];
      j[key] = {{"mean", Mean(v)}, {"std", std::sqrt(SampleVariance(v))}};
    }
  j["prediction_error_mean"] = MeanOf(runs, &ExperimentResult::prediction_error);
  j["tick_us_median_mean"] = MeanOf(runs, &ExperimentResult::tick_us_median);
  return j;
}

// One predictor's best setting in a group and its comparison with the group's no-model.
nlohmann::json PredictorEntry(const std::vector<Setting>& settings, const Results& results,
                              const Best& b, long base, const SeedSplit& split) {
  nlohmann::json e;
  const Setting& s = settings[b.index];
  e["best_setting"] = s.name;
  e["best_dt_m"] = HasDtm(s) ? nlohmann::json(s.options.paper.dt_m) : nlohmann::json(nullptr);
  e["best_at_edge"] = b.at_edge;
  e["best_edge"] = b.edge;
  e["comparison"] = Compare(results[base], results[b.index], split.test);
  e["prediction_error_mean"] = MeanOf(results[b.index], &ExperimentResult::prediction_error);
  return e;
}

// The runs every setting of group g (and its baseline, when >= 0) has.
int GroupRuns(const std::vector<Setting>& settings, const Results& results, const std::string& g,
              long base) {
  size_t n = base >= 0 ? results[base].size() : std::numeric_limits<size_t>::max();
  for (size_t i = 0; i < settings.size(); ++i)
    if (settings[i].group == g) n = std::min(n, results[i].size());
  return n == std::numeric_limits<size_t>::max() ? 0 : static_cast<int>(n);
}

std::vector<std::int64_t> Seeds(const std::vector<size_t>& runs, int first_seed) {
  std::vector<std::int64_t> out;
  for (size_t k : runs) out.push_back(first_seed + static_cast<std::int64_t>(k));
  return out;
}

nlohmann::json GroupJson(const std::vector<Setting>& settings, const Results& results,
                         const std::string& g, long base, int first_seed) {
  nlohmann::json gj;
  gj["group"] = g;
  // A family with fewer runs per setting (predictors) splits its own seeds.
  const SeedSplit split = SplitSeeds(GroupRuns(settings, results, g, base));
  gj["selection_seeds"] = Seeds(split.selection, first_seed);
  gj["test_seeds"] = Seeds(split.test, first_seed);
  gj["runs_per_setting"] = GroupRuns(settings, results, g, base);
  gj["baseline_setting"] = settings[base].name;
  const Best paper = BestOf(settings, results, {g}, "mr-euler-forward", split.selection);
  if (paper.index >= 0) {
    gj["best_setting"] = settings[paper.index].name;
    gj["best_dt_m"] = settings[paper.index].options.paper.dt_m;
    gj["best_at_edge"] = paper.at_edge;
    gj["best_edge"] = paper.edge;
    gj["comparison"] = Compare(results[base], results[paper.index], split.test);
    gj["plateau"] = Plateau(settings, results, {g}, "mr-euler-forward", paper.index, split.test);
  }
  nlohmann::json per = nlohmann::json::object();
  for (const char* label : {"mr-euler-forward", "rk4", "euler", "kinematic", "replay"}) {
    const Best b = BestOf(settings, results, {g}, label, split.selection);
    if (b.index >= 0) per[label] = PredictorEntry(settings, results, b, base, split);
  }
  if (per.contains("replay")) {
    const long replay = Find(settings, per["replay"]["best_setting"].get<std::string>());
    gj["replay_setting"] = settings[replay].name;
    gj["replay_comparison"] = per["replay"]["comparison"];
    if (paper.index >= 0) {  // the replay predictor against the paper's best, same seeds
      gj["replay_vs_paper_setting"] = settings[paper.index].name;
      gj["replay_vs_paper"] = Compare(results[paper.index], results[replay], split.test);
    }
  }
  if (per.size() > 1) gj["predictors"] = per;
  if (!settings[base].tags.empty()) {
    gj["tags"] = settings[base].tags;
    if (settings[base].tags.contains("latency"))
      gj["phase_lead"] = settings[base].tags["latency"].get<double>() == 0.0;
  }
  return gj;
}

// The paper's sweep: best setting, its comparison, the paper's own dt_m, the wide sweep.
void MainJson(const std::vector<Setting>& settings, const Results& results, const SeedSplit& split,
              nlohmann::json& j) {
  const long baseline = Find(settings, "no-model");
  const Best best = BestOf(settings, results, {""}, "mr-euler-forward", split.selection);
  j["baseline_setting"] = "no-model";
  j["best_setting"] =
      best.index >= 0 ? nlohmann::json(settings[best.index].name) : nlohmann::json(nullptr);
  if (baseline < 0 || best.index < 0) return;
  j["best_dt_m"] = settings[best.index].options.paper.dt_m;
  j["best_at_edge"] = best.at_edge;
  j["best_edge"] = best.edge;
  j["comparison"] = Compare(results[baseline], results[best.index], split.test);
  j["plateau"] = Plateau(settings, results, {""}, "mr-euler-forward", best.index, split.test);
  const long paper = Find(settings, "dt_m=0.15");
  if (paper >= 0)
    j["paper_setting_comparison"] = {
        {"setting", "dt_m=0.15"},
        {"comparison", Compare(results[baseline], results[paper], split.test)}};
  const Best wide =
      BestOf(settings, results, {"", "sweep=wide"}, "mr-euler-forward", split.selection);
  if (std::any_of(settings.begin(), settings.end(),
                  [](const Setting& s) { return s.group == "sweep=wide"; }))
    j["wide_sweep"] = {{"best_setting", settings[wide.index].name},
                       {"best_dt_m", settings[wide.index].options.paper.dt_m},
                       {"best_at_edge", wide.at_edge},
                       {"best_edge", wide.edge},
                       {"comparison", Compare(results[baseline], results[wide.index], split.test)},
                       {"plateau", Plateau(settings, results, {"", "sweep=wide"}, "mr-euler-forward",
                                           wide.index, split.test)}};
}

}  // namespace

Widening WiderSweeps(const std::vector<Setting>& settings, const Results& results,
                     const std::vector<double>& wider) {
  Widening w;
  std::vector<std::string> groups;
  for (const auto& s : settings)
    if (!s.group.empty() && s.group != "sweep=wide" &&
        std::find(groups.begin(), groups.end(), s.group) == groups.end())
      groups.push_back(s.group);
  for (const auto& g : groups) {
    size_t last = 0;
    for (size_t i = 0; i < settings.size(); ++i)
      if (settings[i].group == g) last = i;
    const SeedSplit split = SplitSeeds(GroupRuns(settings, results, g, -1));
    for (const char* label : {"mr-euler-forward", "rk4", "euler", "kinematic"}) {
      const Best b = BestOf(settings, results, {g}, label, split.selection);
      if (b.index < 0 || b.edge != "upper") continue;
      const Setting& best = settings[b.index];
      const std::string tail = DtmName(best.options.paper.dt_m);
      const std::string stem = best.name.substr(0, best.name.size() - tail.size());
      for (double d : wider)
        if (d > best.options.paper.dt_m) {
          Setting s = best;
          s.options.paper.dt_m = d;
          s.name = stem + DtmName(d);
          w.settings.push_back(std::move(s));
          w.after.push_back(last);
        }
    }
  }
  return w;
}

SeedSplit SplitSeeds(int seeds) {
  SeedSplit s;
  for (int k = 0; k < seeds; ++k)
    (k < seeds / 2 ? s.selection : s.test).push_back(static_cast<size_t>(k));
  return s;
}

std::vector<double> OkValues(const std::vector<ExperimentResult>& runs, bool iae, int axis,
                             const std::vector<size_t>* subset) {
  std::vector<double> v;
  auto take = [&](size_t k) {
    const ExperimentResult& r = runs[k];
    if (r.status == "ok") v.push_back(iae ? r.iae[axis] : r.rmse[axis]);
  };
  if (subset) {
    for (size_t k : *subset)
      if (k < runs.size()) take(k);
  } else {
    for (size_t k = 0; k < runs.size(); ++k) take(k);
  }
  return v;
}

nlohmann::json ComparisonJson(const WelchComparison& c) {
  const char* verdict = c.ci95_high < 0 ? "lower" : c.ci95_low > 0 ? "higher" : "tie";
  // The one sign convention of the page (kReductionConvention): the reduction of the
  // error by the `with` side, in percent of the `without` mean, and its 95 % interval.
  const double to_reduction = -100.0 / c.without_mean;
  return {{"without_mean", c.without_mean},
          {"reduction_percent", c.improvement_percent},
          {"reduction_ci95_low", c.ci95_high * to_reduction},
          {"reduction_ci95_high", c.ci95_low * to_reduction},
          {"p_two_sided", std::isnan(c.p) ? c.p : 2.0 * std::min(c.p, 1.0 - c.p)},
          {"with_mean", c.with_mean},
          {"improvement_percent", c.improvement_percent},
          {"t", c.t},
          {"dof", c.dof},
          {"p", c.p},
          {"p_text", FormatP(c.p)},
          {"diff_mean", c.diff_mean},
          {"ci95_low", c.ci95_low},
          {"ci95_high", c.ci95_high},
          {"verdict", verdict},
          {"n_without", c.n_without},
          {"n_with", c.n_with}};
}

nlohmann::json BuildSummary(const std::vector<Setting>& settings, const Results& results,
                            int first_seed) {
  nlohmann::json j;
  j["test"] =
      "Welch's t-test, one-sided, H1: mean(with model) < mean(without model); "
      "t = (with_mean - without_mean) / sqrt(s_with^2/n_with + s_without^2/n_without), "
      "dof by Welch-Satterthwaite, p = P(T_dof <= t) (Boost.Math students_t); "
      "diff_mean = with_mean - without_mean, ci95 = diff_mean -+ t_0.975,dof se (two-sided); "
      "verdict from the interval (lower / higher / tie); "
      "improvement_percent = 100 (without_mean - with_mean) / without_mean; "
      "runs with status other than ok are left out";
  j["measure"] =
      "e_x = x_r - x of the true state on the vehicle grid; RMSE = sqrt((1/T) int e^2 dt), "
      "IAE = int |e| dt (trapezoidal rule)";
  const int seeds = results.empty() ? 0 : static_cast<int>(results.front().size());
  const SeedSplit split = SplitSeeds(seeds);
  j["convention"] = kReductionConvention;
  j["selection"] =
      "every best setting (lowest mean RMSE of e_x over its sweep) is chosen on "
      "selection_seeds; every comparison uses test_seeds only";
  j["selection_seeds"] = Seeds(split.selection, first_seed);
  j["test_seeds"] = Seeds(split.test, first_seed);
  MainJson(settings, results, split, j);
  nlohmann::json per = nlohmann::json::object();
  for (size_t i = 0; i < settings.size(); ++i)
    per[settings[i].name] = SettingJson(settings[i], results[i]);
  j["settings"] = per;

  // Groups beyond the paper, in the order they ran, each against its own no-model.
  std::vector<std::string> groups;
  for (const auto& s : settings)
    if (!s.group.empty() && (groups.empty() || groups.back() != s.group)) groups.push_back(s.group);
  const long baseline = Find(settings, "no-model");
  nlohmann::json out = nlohmann::json::array();
  for (const auto& g : groups) {
    long base = Find(settings, g + "/no-model");
    if (base < 0) base = baseline;
    if (base >= 0) out.push_back(GroupJson(settings, results, g, base, first_seed));
  }
  j["groups"] = out;
  // The zero-latency cells on their own: a gain there is phase lead (SPEC 5), not delay
  // compensation, and is quoted under that name.
  nlohmann::json lead = nlohmann::json::array();
  for (const auto& g : out)
    if (g.value("phase_lead", false) && g.contains("comparison"))
      lead.push_back({{"group", g["group"]},
                      {"tags", g["tags"]},
                      {"best_setting", g["best_setting"]},
                      {"comparison", g["comparison"]}});
  j["phase_lead"] = lead;
  j["attribution"] = Attribution(settings, results, j, first_seed);
  return j;
}

}  // namespace quadmr::control
