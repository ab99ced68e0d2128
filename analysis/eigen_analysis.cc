#include "analysis/eigen_analysis.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>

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
// columns it runs the same JacobiSVD as before).  A block whose both sides exceed
// kGramNormMin (a PDE's 900 x 900 slow block) takes sqrt(lambda_max(B^T B)) of the
// smaller Gram matrix instead: a symmetric rank update (a third of the flops of the
// bidiagonalisation, in GEMM kernels) and the tridiagonal eigenvalues; the largest
// singular value keeps its relative accuracy (only the small ones lose it by squaring).
constexpr Eigen::Index kGramNormMin = 64;
double SpectralNorm(const Eigen::MatrixXd& block) {
  if (std::min(block.rows(), block.cols()) <= kGramNormMin)
    return Eigen::BDCSVD<Eigen::MatrixXd>(block).singularValues()(0);
  const Eigen::Index k = std::min(block.rows(), block.cols());
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(k, k);
  if (block.rows() >= block.cols())
    gram.selfadjointView<Eigen::Lower>().rankUpdate(block.transpose());
  else
    gram.selfadjointView<Eigen::Lower>().rankUpdate(block);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(solver.eigenvalues().maxCoeff(), 0.0));
}

void RequireConverged(Eigen::ComputationInfo info) {
  if (info != Eigen::Success)
    throw std::runtime_error("eigenvalue computation of the Jacobian did not converge");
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
  RequireConverged(solver.info());
  return {solver.eigenvalues().cast<std::complex<double>>(),
          solver.eigenvectors().cwiseAbs2(), 1.0};
}

RawModes GeneralModes(const Eigen::MatrixXd& J) {
  const Eigen::Index n = J.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(J, /*computeEigenvectors=*/true);
  RequireConverged(solver.info());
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

// SparseModes: a large sparse non-symmetric J (issue 36: the real Schur form's
// accumulated Schur vectors were most of the time at n = 1000).  The eigenvalues come
// from the real Schur form without vectors; the participation from inverse iteration
// on the sparse J, one sparse LU per eigenvalue (pattern analysed once): for the
// eigenvalues within kClusterTol x max |lambda| of each other (a cluster of k, e.g. the
// zero eigenvalues of frozen boundary states), the right and left invariant subspaces
// X, Y (n x k, orthonormal columns) by three steps of block inverse iteration at the
// shift sigma = lambda + 1e-10 max |lambda| (1 + i/2),
//   X <- orth((J - sigma I)^-1 X),   Y <- orth((J - sigma I)^-T Y),
// and the cluster's spectral projector P = X (Y^T X)^-1 Y^T.  For a simple eigenvalue
// P = r l^T / (l^T r), so |P_kk| = |l_k r_k| / |l^T r|: the participation factor up to
// the column scale (removed by the normalisation in AnalyseModes); a cluster's |P_kk|
// is shared equally by its k modes (the split of a multiple eigenvalue's
// participation among its modes depends on the basis; the sum does not).  Work: one
// sparse LU per eigenvalue, O(n w^2) for bandwidth w, instead of O(n^3).  `condition`
// is max over clusters of ||P||_2 = ||(Y^T X)^-1||_2 (1 / |l^T r| for unit l, r: the
// largest eigenvalue condition number, a lower bound of the eigenvector matrix's
// 2-norm condition number, which would take an n x n SVD).
constexpr double kClusterTol = 1e-8;
RawModes SparseModes(const Eigen::MatrixXd& J) {
  using Complex = std::complex<double>;
  using SparseC = Eigen::SparseMatrix<Complex>;
  const Eigen::Index n = J.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(J, /*computeEigenvectors=*/false);
  RequireConverged(solver.info());
  RawModes raw;
  raw.values = solver.eigenvalues();
  raw.participation = Eigen::MatrixXd::Zero(n, n);
  raw.condition = 1.0;
  const double scale = std::max(raw.values.cwiseAbs().maxCoeff(), 1e-300);

  std::vector<Eigen::Triplet<Complex>> entries;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      if (J(i, j) != 0.0 || i == j) entries.emplace_back(i, j, J(i, j));
  SparseC A(n, n);
  A.setFromTriplets(entries.begin(), entries.end());
  A.makeCompressed();
  std::vector<Complex*> diagonal(static_cast<size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) diagonal[static_cast<size_t>(j)] = &A.coeffRef(j, j);
  Eigen::SparseLU<SparseC, Eigen::COLAMDOrdering<int>> lu;
  lu.analyzePattern(A);

  auto orthonormal = [](const Eigen::MatrixXcd& M) -> Eigen::MatrixXcd {
    if (M.cols() == 1) return M / M.norm();
    Eigen::HouseholderQR<Eigen::MatrixXcd> qr(M);
    return qr.householderQ() * Eigen::MatrixXcd::Identity(M.rows(), M.cols());
  };
  std::mt19937 random(20250101);  // fixed: the same start vectors on every run
  std::normal_distribution<double> normal;
  std::vector<bool> done(static_cast<size_t>(n), false);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (done[static_cast<size_t>(j)]) continue;
    std::vector<Eigen::Index> cluster;
    for (Eigen::Index i = j; i < n; ++i)
      if (!done[static_cast<size_t>(i)] && std::abs(raw.values[i] - raw.values[j]) <= kClusterTol * scale) {
        cluster.push_back(i);
        done[static_cast<size_t>(i)] = true;
      }
    const auto k = static_cast<Eigen::Index>(cluster.size());
    bool factored = false;
    for (double shift = 1e-10; shift < 1e-5 && !factored; shift *= 10) {
      const Complex sigma = raw.values[j] + shift * scale * Complex(1.0, 0.5);
      for (Eigen::Index d = 0; d < n; ++d) *diagonal[static_cast<size_t>(d)] = J(d, d) - sigma;
      lu.factorize(A);
      factored = lu.info() == Eigen::Success;
    }
    if (!factored)
      throw std::runtime_error("inverse iteration: the shifted Jacobian could not be factored");
    Eigen::MatrixXcd X(n, k), Y(n, k);
    for (Eigen::Index c = 0; c < k; ++c)
      for (Eigen::Index r = 0; r < n; ++r) {
        X(r, c) = Complex(normal(random), normal(random));
        Y(r, c) = Complex(normal(random), normal(random));
      }
    for (int step = 0; step < 3; ++step) {
      X = orthonormal(lu.solve(X));
      Y = orthonormal(lu.transpose().solve(Y));
    }
    const Eigen::MatrixXcd G = (Y.transpose() * X).partialPivLu().inverse();
    const Eigen::MatrixXcd Z = X * G;  // P = Z Y^T
    Eigen::VectorXd p(n);
    for (Eigen::Index r = 0; r < n; ++r) p[r] = std::abs(Z.row(r).dot(Y.row(r).conjugate())) / k;
    for (Eigen::Index i : cluster) raw.participation.col(i) = p;
    raw.condition = std::max(raw.condition, Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0));
  }
  return raw;
}

bool UseSparseModes(const Eigen::MatrixXd& J, ModeMethod method) {
  if (method != ModeMethod::kAuto) return method == ModeMethod::kSparse;
  if (J.rows() < kSparseModesMinStates) return false;
  const double nonzeros = static_cast<double>((J.array() != 0.0).count());
  return nonzeros <= kSparseModesMaxFill * static_cast<double>(J.size());
}

}  // namespace

ModalAnalysis AnalyseModes(const Eigen::MatrixXd& J, ModeMethod method) {
  const Eigen::Index n = J.rows();
  const bool symmetric = method == ModeMethod::kAuto && J == J.transpose();
  const bool sparse = !symmetric && UseSparseModes(J, method);
  const RawModes raw = symmetric ? SymmetricModes(J) : sparse ? SparseModes(J) : GeneralModes(J);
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
  out.method = symmetric ? "symmetric" : sparse ? "sparse inverse iteration" : "real Schur";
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

namespace {
// The values above kGapFloor x the largest (the rest is zero to round-off: a frozen
// state, a zero eigenvalue), so that the gap is sought between time scales, not
// between a time scale and a constant.
std::vector<double> AboveFloor(const Eigen::VectorXd& values) {
  std::vector<double> kept;
  const double floor = values.size() ? kGapFloor * values.maxCoeff() : 0.0;
  for (double v : values)
    if (v > floor) kept.push_back(v);
  return kept;
}
}  // namespace

SuggestedPartition SuggestPartition(const std::vector<ModalAnalysis>& along,
                                    const std::vector<std::string>& state_names) {
  if (along.empty()) throw std::logic_error("SuggestPartition: no analysis");
  SuggestedPartition s;
  s.scores = Eigen::VectorXd::Zero(along.front().fastness.size());
  for (const auto& a : along) s.scores += a.fastness;
  s.scores /= static_cast<double>(along.size());
  // Frozen states (fastness ~0: constant boundary values, states no equation moves)
  // are left out of the gap search: on brusselator1D the 6 boundary states against the
  // rest were a "gap" of 6.6e8 that separates nothing.
  const double frozen_below = s.scores.size() ? kGapFloor * s.scores.maxCoeff() : 0.0;
  for (Eigen::Index k = 0; k < s.scores.size(); ++k)
    if (!(s.scores[k] > frozen_below)) s.frozen_states.push_back(state_names[static_cast<size_t>(k)]);
  s.gap = LargestRatioGap(AboveFloor(s.scores));
  s.threshold = std::sqrt(std::max(s.gap.lower, s.gap.upper / s.gap.ratio) * s.gap.upper);
  s.separated = s.gap.ratio >= kMinSeparation;
  std::vector<std::string> notes;
  if (!s.separated)
    notes.push_back(fmt::format(
        "no time-scale separation: the largest ratio gap of the states' fastness is {:.6g} "
        "(< {}), between {:.6g} and {:.6g} 1/s; no state is suggested fast",
        s.gap.ratio, kMinSeparation, s.gap.lower, s.gap.upper));
  if (!s.frozen_states.empty())
    notes.push_back(fmt::format(
        "{} frozen state(s) at fastness ~0 (below 1e-9 x the largest: constant values, e.g. "
        "boundary points) are left out of the gap search and not called slow; the partition "
        "keeps them in its slow group, where their zero derivative is evaluated least often",
        s.frozen_states.size()));
  s.note = fmt::format("{}", fmt::join(notes, "; "));
  for (Eigen::Index k = 0; s.separated && k < s.scores.size(); ++k)
    if (s.scores[k] > s.threshold && s.scores[k] > frozen_below)
      s.fast_states.push_back(state_names[static_cast<size_t>(k)]);

  s.fast_mode_share = Eigen::VectorXd::Zero(s.scores.size());
  for (const auto& a : along) {
    const Eigen::VectorXd rates = a.eigenvalues.cwiseAbs();
    // The gap between nonzero rates (zero modes are the frozen states' own).
    const RatioGap gap = LargestRatioGap(AboveFloor(rates));
    const Eigen::VectorXd fast_mode =
        (rates.array() >= gap.upper && rates.array() > kGapFloor * rates.maxCoeff()).cast<double>();
    s.fast_mode_share +=
        (a.participation * fast_mode).cwiseQuotient(a.participation.rowwise().sum());
  }
  s.fast_mode_share /= static_cast<double>(along.size());
  for (Eigen::Index k = 0; k < s.fast_mode_share.size(); ++k)
    if (s.fast_mode_share[k] > 0.5)
      s.mode_share_fast_states.push_back(state_names[static_cast<size_t>(k)]);
  return s;
}

double DefaultEigenDt(double span, int states, double max_rows, bool quick) {
  if (quick) return 1.0;
  double dt = 0.05;
  const double per_time = static_cast<double>(states) * states;
  while (span / dt * per_time > max_rows / 2) dt *= 2;
  return dt;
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
    const double states = problem.dim();
    const double dt = settings.Number(
        "dt", DefaultEigenDt(problem.t_final() - problem.t0(), static_cast<int>(states),
                             config.limits.max_output_rows, quick));
    // participation.csv has a row per time, mode and state.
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
