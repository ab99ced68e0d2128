#include "analysis/eigen_analysis.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <numeric>

#include "analysis/linearisation.h"
#include "output/study_common.h"

namespace quadmr {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<int> Indices(const Partition& p, bool fast) {
  std::vector<int> idx;
  for (int i = 0; i < p.dim; ++i)
    if (p.is_fast(i) == fast) idx.push_back(i);
  return idx;
}

// The largest singular value, by divide and conquer without singular vectors (Eigen's
// BDCSVD: bidiagonalisation, O(m n^2), instead of one-sided Jacobi sweeps; below 16
// columns it runs the same JacobiSVD as before).
double SpectralNorm(const Eigen::MatrixXd& block) {
  return Eigen::BDCSVD<Eigen::MatrixXd>(block).singularValues()(0);
}

// EigenSolver's own test for a real eigenvalue in eigenvectors() (a complex pair
// otherwise, on columns j and j + 1 of the real form), so that the pairing below is
// the one the solver's complex eigenvectors use.
bool RealMode(const std::complex<double>& value, Eigen::Index j, Eigen::Index n) {
  return Eigen::internal::isMuchSmallerThan(value.imag(), value.real(),
                                            2 * std::numeric_limits<double>::epsilon()) ||
         j + 1 == n;
}

// GeneralModes: everything from the real form J V = V D of the real Schur decomposition (EigenSolver:
// Hessenberg reduction, Francis double-shift QR, back substitution; V real, D block
// diagonal with a 2 x 2 block [[p, z], [-z, p]] per complex pair p +/- i z), never a
// complex matrix of size n (issue 36: the complex inverse and the complex Jacobi SVD
// per mode were most of the study's time at n = 1001).
//   Right eigenvectors: r_j = V_j for a real mode; for a pair (j, j + 1), r = a +/- i b
//   with a = V_j, b = V_j+1.  So R = V T with T = [[1, 1], [i, -i]] per pair, and the
//   left eigenvectors (rows of L = R^-1 = T^-1 V^-1, T^-1 = [[1, -i], [1, i]] / 2) are
//   l_j = w_j for a real mode and l = (w_j -/+ i w_j+1) / 2 for a pair, w_j the rows of
//   W = V^-1 (one real LU).  Participation |L_ik R_ki| does not change when the columns
//   of R are scaled (L's rows scale inversely), so the unnormalised R and L give it.
//   Condition number: with the columns of R normalised (as EigenSolver::eigenvectors()
//   gives them), R = V S Q with Q unitary (Q = T / sqrt 2 per pair) and S real diagonal
//   (1 / ||V_j|| for a real mode; sqrt 2 / sqrt(||a||^2 + ||b||^2) for both columns of a
//   pair), so R's singular values are those of the real V S.

// The modes in the eigensolver's order: eigenvalues, participation (column j: mode j,
// unnormalised) and the condition number of the normalised eigenvectors.
struct RawModes {
  Eigen::VectorXcd values;
  Eigen::MatrixXd participation;
  double condition = 1.0;
};

// A symmetric J (a diffusion operator, a gradient system): SelfAdjointEigenSolver
// (tridiagonalisation and implicit QR, several times cheaper than the real Schur form);
// the eigenvectors are orthonormal, so L = V^T, p_ki = V_ki^2 and the condition number
// is 1.
RawModes SymmetricModes(const Eigen::MatrixXd& J) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(J);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("eigenvalue computation of the Jacobian did not converge");
  return {solver.eigenvalues().cast<std::complex<double>>(),
          solver.eigenvectors().cwiseAbs2(), 1.0};
}

RawModes GeneralModes(const Eigen::MatrixXd& J) {
  const Eigen::Index n = J.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(J, /*computeEigenvectors=*/true);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("eigenvalue computation of the Jacobian did not converge");
  RawModes raw;
  raw.values = solver.eigenvalues();
  const Eigen::VectorXcd& values = raw.values;
  const Eigen::MatrixXd& V = solver.pseudoEigenvectors();
  const Eigen::MatrixXd W = V.partialPivLu().inverse();
  Eigen::MatrixXd& participation = raw.participation;
  participation.resize(n, n);
  Eigen::VectorXd scale(n);  // the column scaling S
  for (Eigen::Index j = 0; j < n; ++j) {
    if (RealMode(values[j], j, n)) {
      participation.col(j) = (W.row(j).transpose().cwiseProduct(V.col(j))).cwiseAbs();
      scale[j] = 1.0 / V.col(j).norm();
      continue;
    }
    // |l_jk r_kj| = |w_jk - i w_j+1,k| |a_k + i b_k| / 2, the same for the conjugate.
    for (Eigen::Index k = 0; k < n; ++k)
      participation(k, j) = std::hypot(W(j, k), W(j + 1, k)) * std::hypot(V(k, j), V(k, j + 1)) / 2;
    participation.col(j + 1) = participation.col(j);
    scale[j] = scale[j + 1] = std::sqrt(2.0) / std::hypot(V.col(j).norm(), V.col(j + 1).norm());
    ++j;
  }
  const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(V * scale.asDiagonal()).singularValues();
  raw.condition = sv(0) / sv(n - 1);
  return raw;
}

}  // namespace

ModalAnalysis AnalyseModes(const Eigen::MatrixXd& J) {
  const Eigen::Index n = J.rows();
  const RawModes raw = J == J.transpose() ? SymmetricModes(J) : GeneralModes(J);
  const Eigen::VectorXcd& values = raw.values;

  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    if (values[a].real() != values[b].real()) return values[a].real() < values[b].real();
    return values[a].imag() < values[b].imag();
  });

  ModalAnalysis out;
  out.eigenvalues.resize(n);
  out.participation.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = order[static_cast<size_t>(i)];
    out.eigenvalues[i] = values[j];
    out.participation.col(i) = raw.participation.col(j) / raw.participation.col(j).sum();
  }
  out.eigenvector_condition = raw.condition;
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
  s.separated = s.gap.ratio >= kMinSeparation;
  if (!s.separated) {
    s.note = fmt::format(
        "no separation: the largest ratio gap of the states' fastness is {:.6g} (< {}), between "
        "{:.6g} and {:.6g} 1/s; no state is suggested fast",
        s.gap.ratio, kMinSeparation, s.gap.lower, s.gap.upper);
  } else if (s.gap.floored) {
    s.note = fmt::format(
        "the slow side holds {} state(s) at fastness ~0 (below 1e-9 x the largest: constant "
        "states, e.g. boundary values); the gap sets them apart rather than two time scales",
        s.gap.split);
  }
  for (Eigen::Index k = 0; s.separated && k < s.scores.size(); ++k)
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
