// The eigen study (SPEC 4.1): files of SPEC 6.3, eigenvalues against a finite-difference
// Jacobian, participation factors, partition metrics and the suggested partition.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <complex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "core/errors.h"
#include "simulation/indexed_names.h"
#include "analysis/eigen_analysis.h"
#include "analysis/linearisation.h"
#include "studies/studies.h"
#include "studies/study.h"
#include "study_run.h"

namespace quadmr {
namespace {

using quadmr::testing::ReadCsv;
using quadmr::testing::StudyRun;

// `quadmr study eigen --quick`, once per test binary.
const StudyRun& Quick() {
  static const StudyRun run("eigen");
  return run;
}

// Pairs each eigenvalue of `b` with the nearest unused one of `a`; the largest
// distance relative to max(1, |lambda|).
double WorstMatch(const std::vector<std::complex<double>>& a, Eigen::VectorXcd b) {
  std::vector<bool> used(a.size(), false);
  double worst = 0;
  for (Eigen::Index i = 0; i < b.size(); ++i) {
    size_t best = 0;
    double d = INFINITY;
    for (size_t j = 0; j < a.size(); ++j)
      if (!used[j] && std::abs(a[j] - b[i]) < d) d = std::abs(a[j] - b[i]), best = j;
    used[best] = true;
    worst = std::max(worst, d / std::max(1.0, std::abs(b[i])));
  }
  return worst;
}

TEST(EigenStudy, QuickRunWritesTheFilesOfSpec63) {
  const auto& run = Quick();
  ASSERT_TRUE(run.ok);
  const auto eig = ReadCsv(run.file("eigenvalues.csv"));
  EXPECT_EQ(eig.header, (std::vector<std::string>{"t", "index", "re", "im"}));
  std::map<double, int> per_time;
  for (const auto& r : eig.rows) ++per_time[std::stod(r[0])];
  for (double t : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0}) EXPECT_EQ(per_time[t], 12) << "t = " << t;

  const auto part = ReadCsv(run.file("participation.csv"));
  EXPECT_EQ(part.header, (std::vector<std::string>{"t", "mode", "state", "factor"}));
  EXPECT_EQ(part.rows.size(), per_time.size() * 12 * 12);
  std::set<std::string> states;
  for (const auto& r : part.rows) states.insert(r[2]);
  const auto& names_of_states = run.registry.model("quadrotor").state_names;
  EXPECT_EQ(states, std::set<std::string>(names_of_states.begin(), names_of_states.end()));

  const auto partitions = ReadCsv(run.file("partitions.csv"));
  ASSERT_GE(partitions.column("partition"), 0);
  ASSERT_GE(partitions.column("coupling_sf_mean"), 0);
  ASSERT_GE(partitions.column("gap_ratio_min"), 0);
  ASSERT_GE(partitions.column("saving_m4"), 0);
  std::set<std::string> names;
  for (const auto& r : partitions.rows) names.insert(r[0]);
  // Every registered partition (taken from the registry: a new one lands in one place)
  // and the suggestion.
  std::set<std::string> expected_names{"suggested"};
  for (const auto& name : run.registry.partition_names("quadrotor")) expected_names.insert(name);
  EXPECT_EQ(names, expected_names);
  // The paper's partition: 4 fast of 12, m = 4 -> 1 - (8/4 + 4)/12 = 1/2.
  for (const auto& r : partitions.rows) {
    if (r[0] == "paper") {
      EXPECT_NEAR(std::stod(r[static_cast<size_t>(partitions.column("saving_m4"))]), 0.5, 1e-15);
    }
  }

  nlohmann::json suggested;
  std::ifstream(run.file("suggested.json")) >> suggested;
  const auto fast = suggested["fast_states"].get<std::vector<std::string>>();
  EXPECT_FALSE(fast.empty());
  EXPECT_LT(fast.size(), 12u);
  // Written for the studies after it, read back from the results folder; the registry
  // is not changed (no study changes it for another).
  const auto read_back = ReadSuggestedPartition(run.dir.path(), run.registry, run.config);
  ASSERT_TRUE(read_back.has_value());
  EXPECT_EQ(FastStateNames(*read_back, run.registry.model("quadrotor").state_names), fast);
  const auto registered = run.registry.partition_names("quadrotor");
  EXPECT_EQ(std::count(registered.begin(), registered.end(), "suggested"), 0);
  // Another model's study does not pick it up.
  Config kpr = run.config;
  kpr.model = "kpr";
  EXPECT_FALSE(ReadSuggestedPartition(run.dir.path(), run.registry, kpr).has_value());

  nlohmann::json meta;
  std::ifstream(run.file("meta.json")) >> meta;
  EXPECT_EQ(meta["status"], "ok");
}

TEST(EigenStudy, EigenvaluesAtStartEqualThoseOfACentralDifferenceJacobian) {
  const auto& run = Quick();
  ASSERT_TRUE(run.ok);
  std::vector<std::complex<double>> from_csv;
  for (const auto& r : ReadCsv(run.file("eigenvalues.csv")).rows)
    if (std::stod(r[0]) == 0.0) from_csv.emplace_back(std::stod(r[2]), std::stod(r[3]));
  ASSERT_EQ(from_csv.size(), 12u);

  const auto problem = BuildProblem(run.registry, run.config);
  const Eigen::MatrixXd fd = quadmr::testing::CentralDifferences(
      [&](const Eigen::VectorXd& y) { return problem->Rhs(0.0, y); }, problem->initial_state());
  const Eigen::VectorXcd expected = Eigen::EigenSolver<Eigen::MatrixXd>(fd, false).eigenvalues();
  EXPECT_LT(WorstMatch(from_csv, expected), 1e-5);
}

TEST(EigenStudy, AnalyticJacobianAlongTheTrajectoryEqualsCentralDifferences) {
  const auto& run = Quick();
  const auto problem = BuildProblem(run.registry, run.config);
  for (const auto& p : LineariseAlongReference(*problem, WholeSecondTimes(*problem), "times")) {
    const Eigen::MatrixXd fd = quadmr::testing::CentralDifferences(
        [&](const Eigen::VectorXd& y) { return problem->Rhs(p.t, y); }, p.y);
    EXPECT_LT((fd - p.J).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, p.J.cwiseAbs().maxCoeff()))
        << "t = " << p.t;
  }
}

TEST(EigenStudy, FullGridHoldsEveryTwentiethOfASecondAndTheWholeSeconds) {
  Registry registry = Registry::BuiltIn();
  const Config config = ParseConfig(registry, toml::table{});
  const auto problem = BuildProblem(registry, config);
  const auto times = EigenStudyTimes(config, *problem, /*quick=*/false);
  ASSERT_EQ(times.size(), 101u);
  for (int k = 0; k <= 5; ++k)
    EXPECT_TRUE(std::find(times.begin(), times.end(), static_cast<double>(k)) != times.end()) << k;
  EXPECT_EQ(EigenStudyTimes(config, *problem, /*quick=*/true),
            (std::vector<double>{0, 1, 2, 3, 4, 5}));
}

// Issue 36: the default grid runs on a large model: 0.05 s (doubled while
// participation.csv would pass half of limits.max_output_rows = 1e7).
TEST(EigenStudy, DefaultStepKeepsTheParticipationRowsInsideTheLimit) {
  EXPECT_EQ(DefaultEigenDt(5.0, 12, 1e7, false), 0.05);  // the quadrotor: as before
  EXPECT_EQ(DefaultEigenDt(5.0, 16, 1e7, false), 0.05);
  EXPECT_EQ(DefaultEigenDt(1.0, 1000, 1e7, false), 0.2);  // 5 x 1e6 rows <= 5e6
  EXPECT_EQ(DefaultEigenDt(1.0, 1000, 1e7, true), 1.0);
  EXPECT_LE(1.0 / DefaultEigenDt(1.0, 1001, 1e7, false) * 1001.0 * 1001.0, 5e6);
}

TEST(EigenStudy, UnknownSettingIsAnInputErrorListingTheValidKeys) {
  const std::string what = quadmr::testing::StudyInputError(RunEigenStudy, {"eigen.step=0.1"});
  ASSERT_FALSE(what.empty());
  EXPECT_NE(what.find("step"), std::string::npos) << what;
  EXPECT_NE(what.find("dt, times"), std::string::npos) << what;
}

TEST(ModalAnalysis, ParticipationOfATriangularMatrixFollowsItsDiagonal) {
  // Upper triangular with distinct diagonal: mode i is e_i on the right, so each
  // mode lies mostly in its own state; columns sum to 1, eigenvalues sorted.
  Eigen::MatrixXd J(3, 3);
  J << -1.0, 0.1, 0.0, 0.0, -10.0, 0.2, 0.0, 0.0, -100.0;
  const ModalAnalysis a = AnalyseModes(J);
  EXPECT_NEAR(a.eigenvalues[0].real(), -100.0, 1e-12);
  EXPECT_NEAR(a.eigenvalues[1].real(), -10.0, 1e-12);
  EXPECT_NEAR(a.eigenvalues[2].real(), -1.0, 1e-12);
  for (Eigen::Index i = 0; i < 3; ++i) EXPECT_NEAR(a.participation.col(i).sum(), 1.0, 1e-14);
  EXPECT_GT(a.participation(2, 0), 0.99);  // mode -100 lives in state 2
  EXPECT_GT(a.participation(1, 1), 0.99);
  EXPECT_GT(a.participation(0, 2), 0.99);
  EXPECT_NEAR(a.fastness[2], 100.0, 1.0);
  EXPECT_NEAR(a.fastness[0], 1.0, 0.1);
}

TEST(ModalAnalysis, ParticipationIsUnchangedWhenStatesAreRescaled) {
  Eigen::MatrixXd J(3, 3);
  J << -2.0, 1.0, 0.5, -3.0, -4.0, 1.0, 0.2, 0.7, -9.0;
  const Eigen::Vector3d scale(1.0, 1000.0, 0.01);
  const Eigen::MatrixXd scaled = scale.asDiagonal().inverse() * J * scale.asDiagonal();
  const ModalAnalysis a = AnalyseModes(J), b = AnalyseModes(scaled);
  EXPECT_LT((a.participation - b.participation).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((a.fastness - b.fastness).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PartitionMetrics, BlocksOfLinear2AreItsOffDiagonalEntries) {
  // States (x, z), fast = {x}: J_SF = dz'/dx = c, J_FS = dx'/dz = b.
  Eigen::MatrixXd J(2, 2);
  J << -20.0, 3.0, 0.5, -1.0;
  const Partition split{"split", 2, Bit(0)};
  const PartitionMetrics m = MeasurePartition(J, AnalyseModes(J), split);
  EXPECT_DOUBLE_EQ(m.coupling_sf, 0.5 / 1.0);
  EXPECT_DOUBLE_EQ(m.coupling_fs, 3.0 / 20.0);
  EXPECT_DOUBLE_EQ(m.coupling_product, 0.5 * 3.0 / 20.0);
  EXPECT_EQ(m.fast_modes, 1);
  const double disc = std::sqrt(19.0 * 19.0 + 4.0 * 1.5);
  EXPECT_NEAR(m.slowest_fast_rate, (21.0 + disc) / 2.0, 1e-12);
  EXPECT_NEAR(m.fastest_slow_rate, (21.0 - disc) / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(PredictedSaving(split, 4), 1.0 - (1.0 / 4.0 + 1.0) / 2.0);
}

TEST(SuggestPartition, TakesTheStatesAboveTheLargestGapInFastness) {
  // Two decoupled time scales: states 1 and 3 at about -50, states 0 and 2 at about -1.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4, 4);
  J(0, 0) = -1.0, J(2, 2) = -1.5, J(0, 2) = 0.3;
  J(1, 1) = -50.0, J(3, 3) = -40.0, J(3, 1) = 5.0;
  J(1, 0) = 0.1;
  const SuggestedPartition s = SuggestPartition({AnalyseModes(J)}, {"a", "b", "c", "d"});
  EXPECT_EQ(s.fast_states, (std::vector<std::string>{"b", "d"}));
  EXPECT_EQ(s.mode_share_fast_states, (std::vector<std::string>{"b", "d"}));
  EXPECT_GT(s.fast_mode_share[1], 0.99);
  EXPECT_LT(s.fast_mode_share[0], 0.01);
  EXPECT_GT(s.gap.ratio, 20.0);
  EXPECT_GT(s.threshold, s.gap.lower);
  EXPECT_LT(s.threshold, s.gap.upper);
}

// SUNDIALS' ark_onewaycouple_mri (tests/onewaycouple.h): u, v rotate at +/-50i, w
// decays at -1.  Ranked by |Re lambda| the rotation would count as slow (rate 0) and
// {w} as fast, with a gap of 1 / round-off; ranked by |lambda| (SPEC 4.1) u and v are
// fast at exactly 50 against w's 1, a gap of 50.
TEST(SuggestPartition, RanksModesByModulusSoAFastRotationIsFast) {
  Eigen::MatrixXd J(3, 3);
  J << 0, -50, 0, 50, 0, 0, 1, 1, -1;
  const ModalAnalysis a = AnalyseModes(J);
  EXPECT_NEAR(a.fastness[0], 50.0, 1e-9);
  EXPECT_NEAR(a.fastness[1], 50.0, 1e-9);
  EXPECT_NEAR(a.fastness[2], 1.0, 1e-9);
  const SuggestedPartition s = SuggestPartition({a}, {"u", "v", "w"});
  EXPECT_EQ(s.fast_states, (std::vector<std::string>{"u", "v"}));
  EXPECT_EQ(s.mode_share_fast_states, (std::vector<std::string>{"u", "v"}));
  EXPECT_NEAR(s.gap.ratio, 50.0, 1e-8);
  EXPECT_FALSE(s.gap.floored);
  EXPECT_NEAR(s.threshold, std::sqrt(50.0), 1e-9);
  const PartitionMetrics m = MeasurePartition(J, a, Partition{"rotation", 3, Bit(0) | Bit(1)});
  EXPECT_EQ(m.fast_modes, 2);
  EXPECT_NEAR(m.slowest_fast_rate, 50.0, 1e-9);
  EXPECT_NEAR(m.fastest_slow_rate, 1.0, 1e-9);
}

// Issue 36: AnalyseModes works on the real form of the Schur decomposition (one real
// LU, a real SVD).  Against the complex computation it replaced (L = R^-1 of the
// normalised complex eigenvectors, the 2-norm condition number by a complex Jacobi
// SVD), on a non-normal matrix with complex pairs, a real mode and a double eigenvalue
// pair: the same participation and condition number to round-off.
TEST(ModalAnalysis, RealFormAgreesWithTheComplexEigenvectorComputation) {
  Eigen::MatrixXd J(6, 6);
  J << -1.0, 40.0, 0.3, 0.0, 2.0, 0.1,   //
      -40.0, -1.0, 0.0, 0.5, 0.0, 0.0,   //
      0.2, 0.0, -7.0, 3.0, 0.0, 1.0,     //
      0.0, -0.1, -3.0, -7.0, 0.4, 0.0,   //
      1.0, 0.0, 0.0, 0.0, -300.0, 5.0,   //
      0.0, 0.3, 0.0, 0.2, 0.0, -0.5;
  const ModalAnalysis a = AnalyseModes(J);
  Eigen::EigenSolver<Eigen::MatrixXd> solver(J);
  const Eigen::VectorXcd values = solver.eigenvalues();
  const Eigen::MatrixXcd R = solver.eigenvectors();
  const Eigen::MatrixXcd L = R.inverse();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(R).singularValues();
  EXPECT_NEAR(a.eigenvector_condition / (sv(0) / sv(5)), 1.0, 1e-12);
  int pairs = 0;
  for (Eigen::Index j = 0; j < 6; ++j) {
    pairs += values[j].imag() > 0;
    // Mode j of the solver is mode i of the analysis (sorted by real, then imaginary part).
    Eigen::Index i = 0;
    while (std::abs(a.eigenvalues[i] - values[j]) > 1e-12 * std::abs(values[j])) ++i;
    Eigen::VectorXd p(6);
    for (Eigen::Index k = 0; k < 6; ++k) p[k] = std::abs(L(j, k) * R(k, j));
    p /= p.sum();
    EXPECT_LT((a.participation.col(i) - p).cwiseAbs().maxCoeff(), 1e-13) << "mode " << values[j];
  }
  EXPECT_EQ(pairs, 2);  // the rotation at +/-40i and the pair at -7 +/- 3i
}

// The discrete 1-D Laplacian of a reaction-diffusion model (tests/find_package/
// pde_consumer.cc at n = 120): eigenvalues -k - 4c sin^2(j pi / (2 (n + 1))); every
// state's fastness runs into its neighbours' (no gap of kMinSeparation = 1.5), so no state is suggested
// fast and the suggestion says there is no separation.
TEST(SuggestPartition, SaysThereIsNoSeparationOnADiffusionGrid) {
  const int n = 120;
  const double c = 0.01 * (n + 1.0) * (n + 1.0), k = 1.0;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    J(i, i) = -2 * c - k;
    if (i > 0) J(i, i - 1) = c;
    if (i + 1 < n) J(i, i + 1) = c;
  }
  const ModalAnalysis a = AnalyseModes(J);
  for (int j = 1; j <= n; ++j) {
    const double s = std::sin(j * std::numbers::pi / (2.0 * (n + 1)));
    EXPECT_NEAR(a.eigenvalues[n - j].real(), -k - 4 * c * s * s, 1e-9 * 4 * c) << j;
  }
  // Symmetric: SelfAdjointEigenSolver, the same participation as the complex computation.
  EXPECT_EQ(a.eigenvector_condition, 1.0);
  {
    Eigen::EigenSolver<Eigen::MatrixXd> solver(J);
    const Eigen::MatrixXcd R = solver.eigenvectors();
    const Eigen::MatrixXcd L = R.inverse();
    for (Eigen::Index j = 0; j < n; j += 17) {
      Eigen::Index i = 0;
      while (std::abs(a.eigenvalues[i] - solver.eigenvalues()[j]) > 1e-9 * 4 * c) ++i;
      Eigen::VectorXd p(n);
      for (Eigen::Index k = 0; k < n; ++k) p[k] = std::abs(L(j, k) * R(k, j));
      p /= p.sum();
      EXPECT_LT((a.participation.col(i) - p).cwiseAbs().maxCoeff(), 1e-12) << "mode " << j;
    }
  }
  const SuggestedPartition s = SuggestPartition({a}, IndexedNames("u", 0, n));
  EXPECT_FALSE(s.separated);
  EXPECT_LT(s.gap.ratio, kMinSeparation);
  EXPECT_TRUE(s.fast_states.empty());
  EXPECT_NE(s.note.find("no time-scale separation"), std::string::npos) << s.note;
  // Two decoupled time scales are still separated (and say nothing).
  Eigen::MatrixXd two = Eigen::MatrixXd::Zero(2, 2);
  two << -1.0, 0.0, 0.1, -50.0;
  const SuggestedPartition t = SuggestPartition({AnalyseModes(two)}, {"slow", "fast"});
  EXPECT_TRUE(t.separated);
  EXPECT_TRUE(t.note.empty());
  EXPECT_TRUE(t.frozen_states.empty());
  EXPECT_EQ(t.fast_states, (std::vector<std::string>{"fast"}));
}

// Issue 36: brusselator1D's 6 constant boundary states (zero rows of J, fastness 0)
// made the suggestion "those 6 slow, the rest fast" at a floored gap of 6.6e8.  Frozen
// states are left out of the gap search: here x0 and x4 are frozen, x1 and x2 decay at
// about -1, x3 at -100, so the gap is the one between time scales (about 100 / 1.5)
// and only x3 is fast.
TEST(SuggestPartition, FrozenStatesAreLeftOutOfTheGapAndAreNotFast) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(5, 5);
  J(1, 0) = 0.5, J(1, 1) = -1.0, J(1, 2) = 0.2;
  J(2, 1) = 0.1, J(2, 2) = -1.5;
  J(3, 2) = 2.0, J(3, 3) = -100.0, J(3, 4) = 1.0;
  const ModalAnalysis a = AnalyseModes(J);
  EXPECT_LT(a.fastness[0], 1e-12);
  EXPECT_LT(a.fastness[4], 1e-12);
  const SuggestedPartition s = SuggestPartition({a}, {"x0", "x1", "x2", "x3", "x4"});
  EXPECT_EQ(s.frozen_states, (std::vector<std::string>{"x0", "x4"}));
  EXPECT_EQ(s.fast_states, (std::vector<std::string>{"x3"}));
  EXPECT_TRUE(s.separated);
  EXPECT_FALSE(s.gap.floored);
  EXPECT_NEAR(s.gap.upper, 100.0, 1e-9);
  EXPECT_GT(s.gap.ratio, 50.0);
  EXPECT_LT(s.gap.ratio, 100.0);
  EXPECT_NE(s.note.find("2 frozen state(s)"), std::string::npos) << s.note;
  EXPECT_EQ(s.mode_share_fast_states, (std::vector<std::string>{"x3"}));
}

// Issue 36: a large sparse non-symmetric J takes the sparse path (eigenvalues without
// Schur vectors, participation by inverse iteration on the sparse J).  On a banded
// non-normal matrix with real and complex modes (n = 240, above no threshold: forced)
// it gives the dense real form's participation and fastness to 1e-9, and a condition
// number (the largest eigenvalue condition number) no larger than the dense one.
TEST(ModalAnalysis, SparseInverseIterationAgreesWithTheDenseRealForm) {
  const int n = 240;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    J(i, i) = -1.0 - 4.0 * i;  // distinct decay rates 1 .. 957
    if (i + 1 < n) J(i, i + 1) = 1.3 + 0.01 * (i % 7);
    if (i > 0) J(i, i - 1) = (i % 5 == 0) ? -3.0 : 0.7;  // negative products: complex pairs
    if (i + 3 < n) J(i, i + 3) = 0.05;
  }
  const ModalAnalysis dense = AnalyseModes(J, ModeMethod::kDense);
  const ModalAnalysis sparse = AnalyseModes(J, ModeMethod::kSparse);
  EXPECT_EQ(dense.method, "real Schur");
  EXPECT_EQ(sparse.method, "sparse inverse iteration");
  int complex_modes = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    complex_modes += std::abs(dense.eigenvalues[i].imag()) > 1e-6;
    EXPECT_LT(std::abs(sparse.eigenvalues[i] - dense.eigenvalues[i]), 1e-9 * 1000) << i;
    EXPECT_LT((sparse.participation.col(i) - dense.participation.col(i)).cwiseAbs().maxCoeff(), 1e-9)
        << "mode " << dense.eigenvalues[i];
  }
  EXPECT_GT(complex_modes, 0);
  EXPECT_LT(((sparse.fastness - dense.fastness).array() / dense.fastness.array()).abs().maxCoeff(), 1e-9);
  EXPECT_GE(sparse.eigenvector_condition, 1.0);
  EXPECT_LE(sparse.eigenvector_condition, dense.eigenvector_condition * (1 + 1e-9));
  // kAuto picks it for such a J at n >= kSparseModesMinStates.
  EXPECT_EQ(AnalyseModes(J).method, n >= kSparseModesMinStates ? "sparse inverse iteration" : "real Schur");
}

// A multiple eigenvalue (the zero eigenvalue of frozen states, n = 3 of them) on the
// sparse path: the cluster's spectral projector, shared by its modes; the frozen
// states take part only in the zero modes and their fastness is 0, as on the dense path.
TEST(ModalAnalysis, SparsePathSharesAMultipleEigenvalueAmongItsModes) {
  const int n = 60;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 3; i < n; ++i) {
    J(i, i) = -2.0 - i;
    J(i, i - 1) = 0.5;
    if (i + 1 < n) J(i, i + 1) = 0.8;
  }
  const ModalAnalysis sparse = AnalyseModes(J, ModeMethod::kSparse);
  const ModalAnalysis dense = AnalyseModes(J, ModeMethod::kDense);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(sparse.fastness[k], 1e-12) << k;
    EXPECT_LT(dense.fastness[k], 1e-12) << k;
  }
  for (Eigen::Index i = 0; i < n; ++i) EXPECT_NEAR(sparse.participation.col(i).sum(), 1.0, 1e-12);
  EXPECT_LT(((sparse.fastness - dense.fastness).array().abs() /
             dense.fastness.array().max(1.0)).maxCoeff(), 1e-9);
}

// A rate at round-off (an undamped mode's real part, 1e-16) is no denominator: the
// ratio is bounded by upper / (kGapFloor x largest) and says it was floored.
TEST(LargestRatioGap, GuardsANearZeroDenominator) {
  const RatioGap g = LargestRatioGap({3e-16, 2.0, 4.0});
  EXPECT_EQ(g.split, 1);
  EXPECT_TRUE(g.floored);
  EXPECT_DOUBLE_EQ(g.ratio, 2.0 / (kGapFloor * 4.0));
  const RatioGap plain = LargestRatioGap({1.0, 2.0, 50.0});
  EXPECT_FALSE(plain.floored);
  EXPECT_DOUBLE_EQ(plain.ratio, 25.0);
  EXPECT_DOUBLE_EQ(LargestRatioGap({0.0, 0.0}).ratio, 1.0);
  EXPECT_EQ(LargestRatioGap({0.0, 0.0}).split, 2);
}

}  // namespace
}  // namespace quadmr
