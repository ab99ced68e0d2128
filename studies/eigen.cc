// Study `eigen` (SPEC 4.1, paper Fig. 2): the closed-loop Jacobian along the
// scenario's reference trajectory; its eigenvalues, the time-scale gap, participation
// factors and a per-state fastness; for every partition the fast/slow coupling, the
// spectral gap and the predicted saving; and a partition suggested by the analysis,
// written to suggested.json as `suggested` for the studies that run after this one.
//
// Files (SPEC 6.3): eigenvalues.csv, participation.csv, partitions.csv,
// suggested.json; also gap.csv (largest gap of the spectrum per time), fastness.csv
// (per state) and partitions_by_time.csv (the per-time values partitions.csv sums up);
// for a model with additive splits, splits.csv (per time and split: the norms and
// fastest rates of J_S = df/dy - dfF/dy and J_F = dfF/dy, their ratio and the
// normalised commutator ||J_S J_F - J_F J_S|| / (||J_S|| ||J_F||),
// analysis/split_coupling.h) and meta "splits" (their means).

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "analysis/eigen_analysis.h"
#include "analysis/linearisation.h"
#include "analysis/split_coupling.h"
#include "studies/studies.h"

namespace quadmr {

namespace {

constexpr const char* kStudy = "eigen";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean, maximum and minimum of a per-time series; a NaN entry (a metric undefined at
// some time) makes every summary NaN, so nothing is hidden.
struct Series {
  std::vector<double> v;
  void Add(double x) { v.push_back(x); }
  bool Undefined() const {
    return v.empty() || std::any_of(v.begin(), v.end(), [](double x) { return std::isnan(x); });
  }
  double Mean() const {
    return Undefined() ? kNaN
                       : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  }
  double Max() const { return Undefined() ? kNaN : *std::max_element(v.begin(), v.end()); }
  double Min() const { return Undefined() ? kNaN : *std::min_element(v.begin(), v.end()); }
};

std::string JoinNames(const std::vector<std::string>& names) {
  return fmt::format("{}", fmt::join(names, " "));
}

nlohmann::json EigenvaluesJson(const ModalAnalysis& a) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < a.eigenvalues.size(); ++i)
    j.push_back({a.eigenvalues[i].real(), a.eigenvalues[i].imag()});
  return j;
}

void WriteSpectra(const std::filesystem::path& dir, const std::vector<LinearisationPoint>& points,
                  const std::vector<ModalAnalysis>& modes,
                  const std::vector<std::string>& state_names) {
  CsvWriter eig(dir / "eigenvalues.csv", {"t", "index", "re", "im"});
  CsvWriter part(dir / "participation.csv", {"t", "mode", "state", "factor"});
  CsvWriter gap(dir / "gap.csv",
                {"t", "slow_edge", "fast_edge", "ratio", "fast_modes", "eigenvector_condition"});
  for (size_t n = 0; n < points.size(); ++n) {
    const double t = points[n].t;
    const ModalAnalysis& a = modes[n];
    std::vector<double> rates;
    for (Eigen::Index i = 0; i < a.eigenvalues.size(); ++i) {
      eig.Row({t, std::int64_t{i}, a.eigenvalues[i].real(), a.eigenvalues[i].imag()});
      rates.push_back(std::abs(a.eigenvalues[i]));  // |lambda| (SPEC 4.1)
      for (Eigen::Index k = 0; k < a.participation.rows(); ++k)
        part.Row({t, std::int64_t{i}, state_names[static_cast<size_t>(k)], a.participation(k, i)});
    }
    const RatioGap g = LargestRatioGap(rates);
    gap.Row({t, g.lower, g.upper, g.ratio,
             std::int64_t{static_cast<std::int64_t>(rates.size()) - g.split},
             a.eigenvector_condition});
  }
}

void WritePartitions(const std::filesystem::path& dir, const std::vector<Partition>& partitions,
                     const std::vector<LinearisationPoint>& points,
                     const std::vector<ModalAnalysis>& modes,
                     const std::vector<std::string>& state_names, nlohmann::json& meta) {
  CsvWriter by_time(dir / "partitions_by_time.csv",
                    {"t", "partition", "coupling_sf", "coupling_fs", "coupling_product",
                     "fast_modes", "slowest_fast_rate", "fastest_slow_rate"});
  CsvWriter summary(dir / "partitions.csv",
                    {"partition", "fast_states", "n_fast", "n_slow", "coupling_sf_mean",
                     "coupling_sf_max", "coupling_fs_mean", "coupling_fs_max",
                     "coupling_product_mean", "coupling_product_max", "norm_ss_mean",
                     "norm_ff_mean", "norm_sf_mean", "norm_fs_mean", "fast_modes_mean",
                     "slowest_fast_rate_mean", "fastest_slow_rate_mean", "gap_mean", "gap_min",
                     "gap_ratio_mean", "gap_ratio_min", "saving_m2", "saving_m4"});
  for (const Partition& p : partitions) {
    Series sf, fs, prod, nss, nff, nsf, nfs, nmodes, slow_fast, fast_slow, gap, ratio;
    for (size_t n = 0; n < points.size(); ++n) {
      const PartitionMetrics m = MeasurePartition(points[n].J, modes[n], p);
      by_time.Row({points[n].t, p.name, m.coupling_sf, m.coupling_fs, m.coupling_product,
                   std::int64_t{m.fast_modes}, m.slowest_fast_rate, m.fastest_slow_rate});
      sf.Add(m.coupling_sf);
      fs.Add(m.coupling_fs);
      prod.Add(m.coupling_product);
      nss.Add(m.norm_ss);
      nff.Add(m.norm_ff);
      nsf.Add(m.norm_sf);
      nfs.Add(m.norm_fs);
      nmodes.Add(m.fast_modes);
      slow_fast.Add(m.slowest_fast_rate);
      fast_slow.Add(m.fastest_slow_rate);
      gap.Add(m.slowest_fast_rate - m.fastest_slow_rate);
      ratio.Add(m.slowest_fast_rate / m.fastest_slow_rate);
    }
    summary.Row({p.name, JoinNames(FastStateNames(p, state_names)),
                 std::int64_t{p.fast_count()}, std::int64_t{p.slow_count()}, sf.Mean(),
                 sf.Max(), fs.Mean(), fs.Max(), prod.Mean(), prod.Max(), nss.Mean(),
                 nff.Mean(), nsf.Mean(), nfs.Mean(), nmodes.Mean(), slow_fast.Mean(),
                 fast_slow.Mean(), gap.Mean(), gap.Min(), ratio.Mean(), ratio.Min(),
                 PredictedSaving(p, 2), PredictedSaving(p, 4)});
    meta["partitions"][p.name] = {{"fast_states", FastStateNames(p, state_names)},
                                  {"coupling_product_mean", prod.Mean()},
                                  {"gap_ratio_min", ratio.Min()}};
  }
}

// How a partition fits the trajectory, for suggested.json: coupling, mode gap, saving.
nlohmann::json FitOf(const Partition& partition, const std::vector<LinearisationPoint>& points,
                     const std::vector<ModalAnalysis>& modes) {
  Series prod, ratio;
  for (size_t n = 0; n < points.size(); ++n) {
    const PartitionMetrics m = MeasurePartition(points[n].J, modes[n], partition);
    prod.Add(m.coupling_product);
    ratio.Add(m.slowest_fast_rate / m.fastest_slow_rate);
  }
  return {
      {"coupling_product_mean", prod.Mean()},       {"coupling_product_max", prod.Max()},
      {"mode_gap_ratio_mean", ratio.Mean()},        {"mode_gap_ratio_min", ratio.Min()},
      {"saving_m2", PredictedSaving(partition, 2)}, {"saving_m4", PredictedSaving(partition, 4)}};
}

// suggested.json and fastness.csv: the scores, the gap they were split at, and how
// the suggestion couples, so that the choice can be argued from the file alone; and
// the second opinion by fast-mode share beside it.
void WriteSuggestion(const std::filesystem::path& dir, const std::string& model,
                     const SuggestedPartition& s,
                     const std::vector<ModalAnalysis>& modes,
                     const std::vector<LinearisationPoint>& points, const Partition& partition,
                     const std::vector<std::string>& state_names) {
  CsvWriter fastness(dir / "fastness.csv",
                     {"state", "mean", "min", "max", "suggested_fast", "fast_mode_share"});
  nlohmann::json scores = nlohmann::json::object(), shares = nlohmann::json::object();
  for (size_t k = 0; k < state_names.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    Series f;
    for (const auto& a : modes) f.Add(a.fastness[i]);
    const bool fast = partition.is_fast(static_cast<int>(k));
    fastness.Row({state_names[k], f.Mean(), f.Min(), f.Max(), std::int64_t{fast ? 1 : 0},
                  s.fast_mode_share[i]});
    scores[state_names[k]] = f.Mean();
    shares[state_names[k]] = s.fast_mode_share[i];
  }
  nlohmann::json j;
  j["name"] = kSuggestedPartitionName;
  j["model"] = model;  // readers check it (ReadSuggestedPartition)
  j["fast_states"] = s.fast_states;
  j["rule"] = kSuggestionRule;
  j["ranking"] = "modulus";  // modes ranked by |lambda| (SPEC 4.1)
  j["fastness_mean"] = scores;
  j["gap"] = {{"below", s.gap.lower},
              {"above", s.gap.upper},
              {"ratio", s.gap.ratio},
              {"ratio_floored", s.gap.floored},
              {"threshold", s.threshold}};
  j["separated"] = s.separated;  // false: no gap >= kMinSeparation, no state suggested fast
  j["frozen_states"] = s.frozen_states;  // fastness ~0: left out of the gap, never fast
  if (!s.note.empty()) j["note"] = s.note;
  j["fit"] = FitOf(partition, points, modes);
  const Partition by_modes =
      MakePartition("by-mode-share", s.mode_share_fast_states, state_names, "eigen");
  j["second_opinion"] = {
      {"rule",
       "at each time the modes above the largest ratio gap of |lambda| are fast; share of "
       "state k = sum over fast modes of p_ki / sum over all modes of p_ki, averaged over the "
       "analysis times; fast states: share > 1/2 (not registered, for comparison)"},
      {"fast_states", s.mode_share_fast_states},
      {"fast_mode_share_mean", shares},
      {"fit", FitOf(by_modes, points, modes)}};
  j["times"] = points.size();
  WriteResultFile(dir / "suggested.json", j.dump(2) + "\n");
}

// splits.csv: for each additive split of the model (core/additive_split.h), how it
// divides the Jacobian along the trajectory (analysis/split_coupling.h).
void WriteSplits(const std::filesystem::path& dir, const Problem& problem,
                 const std::vector<LinearisationPoint>& points, nlohmann::json& meta) {
  const std::vector<std::string> splits = problem.additive_split_names();
  if (splits.empty()) return;
  CsvWriter csv(dir / "splits.csv", {"t", "split", "norm_slow", "norm_fast", "rate_slow",
                                     "rate_fast", "scale_ratio", "commutator",
                                     "fast_jacobian"});
  for (const auto& name : splits) {
    Series ratio, commutator, rate_fast, rate_slow;
    bool analytic = false;
    for (const auto& p : points) {
      const SplitCoupling c = MeasureSplit(problem, name, p.t, p.y, p.J);
      analytic = c.analytic_fast_jacobian;
      csv.Row({p.t, std::string(kSplitPrefix) + name, c.norm_slow, c.norm_fast, c.rate_slow,
               c.rate_fast, c.scale_ratio, c.commutator,
               std::string(analytic ? "analytic" : "finite differences")});
      ratio.Add(c.scale_ratio);
      commutator.Add(c.commutator);
      rate_fast.Add(c.rate_fast);
      rate_slow.Add(c.rate_slow);
    }
    meta["splits"][std::string(kSplitPrefix) + name] = {
        {"scale_ratio_mean", ratio.Mean()},   {"scale_ratio_min", ratio.Min()},
        {"commutator_mean", commutator.Mean()}, {"commutator_max", commutator.Max()},
        {"rate_fast_mean", rate_fast.Mean()}, {"rate_slow_mean", rate_slow.Mean()},
        {"fast_jacobian", analytic ? "analytic" : "finite differences"}};
  }
}

}  // namespace

void RunEigenStudy(StudyContext& ctx) {
  const auto problem = BuildProblem(ctx.registry, ctx.config);
  nlohmann::json settings;
  const std::vector<double> times = EigenStudyTimes(ctx.config, *problem, ctx.quick, &settings);
  ctx.meta["settings"] = settings;
  ctx.meta["times"] = times.size();
  if (ctx.check_only) return;

  ctx.progress.Stage(kStudy,
                     fmt::format("reference trajectory (cvode, rtol = atol = 1e-12, every {} s) "
                                 "and Jacobians at {} times",
                                 kLinearisationReferenceStep, times.size()));
  const auto points = LineariseAlongReference(*problem, times, "eigen.times");

  ctx.progress.Stage(kStudy, "eigenvalues and participation factors");
  std::vector<ModalAnalysis> modes;
  modes.reserve(points.size());
  for (size_t n = 0; n < points.size(); ++n) {
    modes.push_back(AnalyseModes(points[n].J));
    ctx.progress.Tick(static_cast<std::int64_t>(n + 1), static_cast<std::int64_t>(points.size()));
  }
  const auto& names = problem->state_names();
  WriteSpectra(ctx.out_dir, points, modes, names);
  ctx.meta["eigenvalues_t0"] = EigenvaluesJson(modes.front());

  ctx.progress.Stage(kStudy, "suggested partition");
  const SuggestedPartition suggestion = SuggestPartition(modes, names);
  const Partition suggested =
      MakePartition(kSuggestedPartitionName, suggestion.fast_states, names, "eigen");
  WriteSuggestion(ctx.out_dir, ctx.config.model, suggestion, modes, points, suggested, names);
  ctx.meta["suggested"] = suggestion.fast_states;
  if (!suggestion.note.empty()) {
    ctx.meta["suggestion_note"] = suggestion.note;
    ctx.progress.Stage(kStudy, suggestion.note);
  }

  ctx.progress.Stage(kStudy, "partitions: coupling, spectral gap, predicted saving");
  WritePartitions(ctx.out_dir, StudyPartitions(ctx.registry, ctx.config, suggested), points, modes, names,
                  ctx.meta);
  WriteSplits(ctx.out_dir, *problem, points, ctx.meta);  // additive splits, if any
}

}  // namespace quadmr
