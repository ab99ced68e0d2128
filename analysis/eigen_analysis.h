#pragma once
// Modal analysis of a closed-loop Jacobian J (the eigen study, paper Fig. 2, and what
// the paper argued only by heuristics): eigenvalues, participation factors, a
// per-state "fastness", the fast/slow coupling and spectral gap of a partition, and a
// partition suggested by the largest gap in the states' fastness.
//
// Participation factors (Perez-Arriaga, Verghese, Schweppe 1982): with J = R diag(l) L,
// L = R^-1 (rows of L are the left eigenvectors, normalised so that L R = I), the
// participation of state k in mode i is p_ki = |L_ik R_ki|, here normalised so that
// each mode's factors sum to 1.  They are invariant under scaling of the states, so
// they compare metres with radians fairly; the block norms below are not.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "simulation/config.h"
#include "core/partition.h"

namespace quadmr {

struct ModalAnalysis {
  // Sorted by real part ascending (fastest decay first), ties by imaginary part.
  Eigen::VectorXcd eigenvalues;
  // participation(k, i): share of state k in mode i; every column sums to 1.
  Eigen::MatrixXd participation;
  // Per state k: sum_i p_ki |l_i| / sum_i p_ki, the rate (1/s, the modulus |l|, so an
  // undamped oscillation at +/-50i is as fast as a decay at -50) of the modes the state
  // takes part in, weighted by how much it takes part.
  Eigen::VectorXd fastness;
  // 2-norm condition number of R: large means near-defective J and participation
  // factors to be read with care.  On the sparse path (below) the largest eigenvalue
  // condition number 1 / |l^T r| (unit l, r) instead, a lower bound of it.
  double eigenvector_condition = 0.0;
  // How the modes were computed: "symmetric" (SelfAdjointEigenSolver), "real Schur"
  // (EigenSolver with its real eigenvectors) or "sparse inverse iteration".
  std::string method;
};
// kAuto: a symmetric J takes SelfAdjointEigenSolver; a non-symmetric J of at least
// kSparseModesMinStates states with at most kSparseModesMaxFill of its entries nonzero
// (a PDE's banded Jacobian) the sparse path (eigenvalues without Schur vectors, the
// participation by inverse iteration on the sparse J, one sparse LU per eigenvalue);
// any other the real Schur form with its eigenvectors.  kDense / kSparse force a path
// (tests compare them).
enum class ModeMethod { kAuto, kDense, kSparse };
inline constexpr int kSparseModesMinStates = 200;
inline constexpr double kSparseModesMaxFill = 0.05;
ModalAnalysis AnalyseModes(const Eigen::MatrixXd& J, ModeMethod method = ModeMethod::kAuto);

// A split of positive rates sorted ascending at their largest ratio: everything above
// `upper` is on the fast side.  A ratio's denominator is at least kGapFloor times the
// largest value: a rate below that is zero to round-off (a pure oscillation's real
// part, 1e-15), and dividing by it would report a gap of 1e16 that is no gap.
inline constexpr double kGapFloor = 1e-9;
struct RatioGap {
  int split = 0;       // number of values on the slow side
  double lower = 0.0;  // largest value on the slow side
  double upper = 0.0;  // smallest value on the fast side
  double ratio = 1.0;  // upper / max(lower, floor) (the gap; 1 when there is only one value)
  bool floored = false;  // lower was below the floor: ratio is upper / floor, a bound
};
RatioGap LargestRatioGap(std::vector<double> values);

// How a partition fits one Jacobian.  Blocks: J_SF = d f_S / d y_F (slow equations'
// dependence on fast states), J_FS = d f_F / d y_S; norms are spectral (2-)norms.
// NaN where the partition has no fast or no slow state (or no such mode).
struct PartitionMetrics {
  double norm_ss, norm_ff, norm_sf, norm_fs;
  double coupling_sf;  // ||J_SF|| / ||J_SS||
  double coupling_fs;  // ||J_FS|| / ||J_FF||
  // ||J_SF|| ||J_FS|| / (||J_SS|| ||J_FF||): unchanged when the fast states are
  // rescaled against the slow ones (J_SF -> J_SF / s, J_FS -> s J_FS).
  double coupling_product;
  int fast_modes = 0;        // modes whose participation in the fast states is > 1/2
  double slowest_fast_rate;  // min |l| over those modes
  double fastest_slow_rate;  // max |l| over the other modes
};
PartitionMetrics MeasurePartition(const Eigen::MatrixXd& J, const ModalAnalysis& modes,
                                  const Partition& partition);

// Predicted saving of component evaluations of the multirate scheme with factor m
// against single rate at the fast step h = H/m: per micro step the scheme evaluates
// n_fast components plus n_slow every m-th, so 1 - (n_slow/m + n_fast)/n.
double PredictedSaving(const Partition& partition, int m);

// The suggestion: states whose time-averaged fastness lies above the largest ratio gap
// of the sorted scores (threshold: the geometric mean of the two scores at the gap, the
// lower one floored as in LargestRatioGap).  kSuggestionRule says so in words
// (suggested.json's "rule").
struct SuggestedPartition {
  std::vector<std::string> fast_states;  // in state order
  Eigen::VectorXd scores;                // time-averaged fastness per state
  RatioGap gap;
  double threshold = 0.0;
  // A second opinion by modes rather than states, reported beside the suggestion: at
  // each time the modes above the largest ratio gap of the spectrum's |l| are the
  // fast ones; a state's share is its participation in them over its participation
  // in all modes, averaged over time; states with share > 1/2.
  Eigen::VectorXd fast_mode_share;
  std::vector<std::string> mode_share_fast_states;
  // False when the largest ratio gap of the scores is below kMinSeparation: the states'
  // time scales run into each other (a 1-D diffusion's 1000 states: 1.00002), so no
  // state is suggested fast (fast_states empty, the partition `none`) and `note` says
  // "no time-scale separation" and why.
  bool separated = true;
  // States at fastness ~0 (at most kGapFloor x the largest score: constant boundary
  // values, a state no equation moves; brusselator1D's 6 boundary points).  They are
  // left out of the gap search (the scores' gap is sought among the others, so a
  // constant is never the "slow" side of a time-scale gap) and are never suggested
  // fast; the partition, which has two groups, keeps them in the slow one (their
  // derivative is ~0: evaluated least often there).  `note` names their number.
  std::vector<std::string> frozen_states;
  std::string note;
};
// The smallest gap ratio that counts as a separation of time scales: a fast side less
// than 1.5 times faster than the slow side is none for any multirate factor m >= 2.
// (The quadrotor's suggestion sits at a ratio of 1.99, quadrotor-rotors' at 1.93; a
// 1-D diffusion grid's largest ratio is 1 + O(1/n).)
inline constexpr double kMinSeparation = 1.5;
SuggestedPartition SuggestPartition(const std::vector<ModalAnalysis>& along_trajectory,
                                    const std::vector<std::string>& state_names);

// The eigen study's default [eigen] dt: 1 s with --quick; else 0.05 s, doubled until
// participation.csv (span / dt x states^2 rows) holds at most half of
// limits.max_output_rows, so that the default runs on a large model (1000 states over
// 1 s: 0.2 s, 6 times) where 0.05 s was refused; 0.05 s on every built-in model.
double DefaultEigenDt(double span, int states, double max_rows, bool quick);
// The eigen study's times ([eigen] dt, default DefaultEigenDt; or [eigen] times, a
// list; whole seconds t0, t0 + 1, ... always included).  `resolved` gets the settings
// used.
std::vector<double> EigenStudyTimes(const Config& config, const Problem& problem, bool quick,
                                    nlohmann::json* resolved = nullptr);

// The suggestion for the config's scenario at the eigen study's times.
SuggestedPartition SuggestForConfig(const Registry& registry, const Config& config, bool quick);

inline constexpr const char* kSuggestedPartitionName = "suggested";
inline constexpr const char* kSuggestionRule =
    "modulus: fastness of state k = sum_i p_ki |lambda_i| / sum_i p_ki (participation-weighted "
    "|lambda| of the modes it takes part in, so an oscillation at +/-50i is fast), averaged over "
    "the analysis times; frozen states (score <= 1e-9 x the largest) are left out; the fast states "
    "are those above the largest ratio gap of the other sorted scores (threshold: geometric mean of "
    "the two scores at the gap), none when that gap is below 1.5 (no time-scale separation)";

// The `suggested` partition as the eigen study wrote it to
// results_dir/eigen/suggested.json, when that file is there and was written for the
// config's model; nullopt otherwise.  No study registers it: whoever wants it reads it.
std::optional<Partition> ReadSuggestedPartition(const std::filesystem::path& results_dir,
                                                const Registry& registry, const Config& config);
// The same, computed here from the config's scenario when the eigen study's file is not
// there (a study run on its own); `computed_here` tells which.
Partition SuggestedPartitionFor(const std::filesystem::path& results_dir, const Registry& registry,
                                const Config& config, bool quick, bool* computed_here = nullptr);

}  // namespace quadmr
