#include "studies/analysis/eigen_analysis.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>

#include "studies/analysis/linearisation.h"
#include "studies/study_common.h"

namespace quadmr {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<int> Indices(const Partition& p, bool fast) {
  std::vector<int> idx;
  for (int i = 0; i < p.dim; ++i)
    if (p.is_fast(i) == fast) idx.push_back(i);
  return idx;
}

double SpectralNorm(const Eigen::MatrixXd& block) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(block).singularValues()(0);
}
}  // namespace

ModalAnalysis AnalyseModes(const Eigen::MatrixXd& J) {
  const Eigen::Index n = J.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(J, /*computeEigenvectors=*/true);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("eigenvalue computation of the Jacobian did not converge");
  const Eigen::VectorXcd values = solver.eigenvalues();
  const Eigen::MatrixXcd vectors = solver.eigenvectors();

  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    if (values[a].real() != values[b].real()) return values[a].real() < values[b].real();
    return values[a].imag() < values[b].imag();
  });

  ModalAnalysis out;
  out.eigenvalues.resize(n);
  Eigen::MatrixXcd R(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.eigenvalues[i] = values[order[static_cast<size_t>(i)]];
    R.col(i) = vectors.col(order[static_cast<size_t>(i)]);
  }
  const Eigen::MatrixXcd L = R.partialPivLu().inverse();  // rows: left eigenvectors, L R = I
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(R).singularValues();
  out.eigenvector_condition = sv(0) / sv(n - 1);

  out.participation.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < n; ++k) out.participation(k, i) = std::abs(L(i, k) * R(k, i));
    out.participation.col(i) /= out.participation.col(i).sum();
  }
  out.fastness.resize(n);
  const Eigen::VectorXd rates = out.eigenvalues.cwiseAbs();  // |l|: SPEC 4.1's ranking
  for (Eigen::Index k = 0; k < n; ++k)
    out.fastness[k] = out.participation.row(k).dot(rates) / out.participation.row(k).sum();
  return out;
}

RatioGap LargestRatioGap(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  RatioGap gap;
  gap.split = static_cast<int>(values.size());
  if (values.empty()) return gap;
  gap.lower = gap.upper = values.back();
  // A rate below the floor is zero to round-off: its ratio to the next is a bound,
  // upper / floor, never a division by (nearly) zero.
  const double floor = kGapFloor * values.back();
  for (size_t i = 0; i + 1 < values.size(); ++i) {
    if (!(values[i + 1] > floor)) continue;  // both below the floor: no gap
    const bool floored = !(values[i] > floor);
    const double ratio = values[i + 1] / (floored ? floor : values[i]);
    if (ratio > gap.ratio) gap = {static_cast<int>(i + 1), values[i], values[i + 1], ratio, floored};
  }
  return gap;
}

PartitionMetrics MeasurePartition(const Eigen::MatrixXd& J, const ModalAnalysis& modes,
                                  const Partition& partition) {
  PartitionMetrics m{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, 0, kNaN, kNaN};
  const std::vector<int> S = Indices(partition, false), F = Indices(partition, true);
  const Eigen::Index n = J.rows();
  double slowest_fast = INFINITY, fastest_slow = -INFINITY;
  for (Eigen::Index i = 0; i < n; ++i) {
    double share = 0;
    for (int k : F) share += modes.participation(k, i);
    const double rate = std::abs(modes.eigenvalues[i]);
    if (share > 0.5) {
      ++m.fast_modes;
      slowest_fast = std::min(slowest_fast, rate);
    } else {
      fastest_slow = std::max(fastest_slow, rate);
    }
  }
  if (std::isfinite(slowest_fast)) m.slowest_fast_rate = slowest_fast;
  if (std::isfinite(fastest_slow)) m.fastest_slow_rate = fastest_slow;
  if (S.empty() || F.empty()) return m;
  m.norm_ss = SpectralNorm(J(S, S));
  m.norm_ff = SpectralNorm(J(F, F));
  m.norm_sf = SpectralNorm(J(S, F));
  m.norm_fs = SpectralNorm(J(F, S));
  m.coupling_sf = m.norm_sf / m.norm_ss;
  m.coupling_fs = m.norm_fs / m.norm_ff;
  m.coupling_product = m.coupling_sf * m.coupling_fs;
  return m;
}

double PredictedSaving(const Partition& p, int m) {
  return 1.0 - (static_cast<double>(p.slow_count()) / m + p.fast_count()) / p.dim;
}

SuggestedPartition SuggestPartition(const std::vector<ModalAnalysis>& along,
                                    const std::vector<std::string>& state_names) {
  if (along.empty()) throw std::logic_error("SuggestPartition: no analysis");
  SuggestedPartition s;
  s.scores = Eigen::VectorXd::Zero(along.front().fastness.size());
  for (const auto& a : along) s.scores += a.fastness;
  s.scores /= static_cast<double>(along.size());
  s.gap = LargestRatioGap({s.scores.data(), s.scores.data() + s.scores.size()});
  s.threshold = std::sqrt(std::max(s.gap.lower, s.gap.upper / s.gap.ratio) * s.gap.upper);
  for (Eigen::Index k = 0; k < s.scores.size(); ++k)
    if (s.scores[k] > s.threshold) s.fast_states.push_back(state_names[static_cast<size_t>(k)]);

  s.fast_mode_share = Eigen::VectorXd::Zero(s.scores.size());
  for (const auto& a : along) {
    const Eigen::VectorXd rates = a.eigenvalues.cwiseAbs();
    const RatioGap gap = LargestRatioGap({rates.data(), rates.data() + rates.size()});
    const Eigen::VectorXd fast_mode = (rates.array() >= gap.upper).cast<double>();
    s.fast_mode_share +=
        (a.participation * fast_mode).cwiseQuotient(a.participation.rowwise().sum());
  }
  s.fast_mode_share /= static_cast<double>(along.size());
  for (Eigen::Index k = 0; k < s.fast_mode_share.size(); ++k)
    if (s.fast_mode_share[k] > 0.5)
      s.mode_share_fast_states.push_back(state_names[static_cast<size_t>(k)]);
  return s;
}

std::vector<double> EigenStudyTimes(const Config& config, const Problem& problem, bool quick,
                                    nlohmann::json* resolved) {
  StudySettings settings(config, "eigen", {"dt", "times"});
  std::vector<double> times;
  if (settings.Has("times")) {
    times = settings.Numbers("times", {});
    RequireTimesInSpan(times, problem, "eigen.times");
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
  } else {
    const double dt = settings.Number("dt", quick ? 1.0 : 0.05);
    // participation.csv has a row per time, mode and state.
    const double states = problem.dim();
    config.limits.RequireRows((problem.t_final() - problem.t0()) / dt * states * states,
                              "(t_final - t0) / eigen.dt x states^2");
    times = UniformTimesWithWholeSeconds(problem, dt, "eigen.dt");
  }
  if (resolved) *resolved = settings.resolved();
  return times;
}

SuggestedPartition SuggestForConfig(const Registry& registry, const Config& config, bool quick) {
  const auto problem = BuildProblem(registry, config);
  const auto points =
      LineariseAlongReference(*problem, EigenStudyTimes(config, *problem, quick), "eigen.times");
  std::vector<ModalAnalysis> modes;
  for (const auto& p : points) modes.push_back(AnalyseModes(p.J));
  return SuggestPartition(modes, problem->state_names());
}

std::optional<Partition> ReadSuggestedPartition(const std::filesystem::path& results_dir,
                                                const Registry& registry, const Config& config) {
  const auto path = results_dir / "eigen" / "suggested.json";
  std::ifstream in(path);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.value("model", "") != config.model || !j.contains("fast_states"))
    return std::nullopt;  // another model's (or an older) file: not ours to use
  return MakePartition(kSuggestedPartitionName, j["fast_states"].get<std::vector<std::string>>(),
                       registry.model(config.model).state_names, path.string());
}

Partition SuggestedPartitionFor(const std::filesystem::path& results_dir, const Registry& registry,
                                const Config& config, bool quick, bool* computed_here) {
  std::optional<Partition> p = ReadSuggestedPartition(results_dir, registry, config);
  if (computed_here) *computed_here = !p.has_value();
  if (p) return *p;
  return MakePartition(kSuggestedPartitionName, SuggestForConfig(registry, config, quick).fast_states,
                       registry.model(config.model).state_names);
}

}  // namespace quadmr
