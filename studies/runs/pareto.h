#pragma once
// Work-precision summaries: the Pareto front of (cost, error) points and the cheapest
// method family at each decade of accuracy, with SPEC 3's tie rule.

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace quadmr {

struct CostPoint {
  CostPoint() = default;
  CostPoint(std::string method_, double cost_, double error_, double spread_ = 0,
            std::string family_ = "")
      : method(std::move(method_)), cost(cost_), error(error_), spread(spread_),
        family(std::move(family_)) {}
  std::string method;  // the curve's label ("mr-euler-forward/m=4", "cvode/BDF")
  double cost = 0;
  double error = 0;
  // Relative run-to-run spread of the cost (0 for a deterministic count); SPEC 3's tie
  // rule widens the 20 % band to it.
  double spread = 0;
  // The family the runner-up must differ from; empty: MethodFamily(method).
  std::string family;
};

// The family of a work-precision label: rk4, euler, arkode-erk, cvode, mr-euler (all
// three strategies and every m), arkode-mri (every coupling); otherwise the part
// before the first '/'.
std::string MethodFamily(const std::string& method, const std::string& partition = "");

// Relative run-to-run spread of repeated timings: (median - min) / min, i.e. how far a
// typical run lies above the reported minimum.  Not the full range, so that one
// preempted run on a shared machine does not turn every comparison into a tie.
double RelativeSpread(double min_us, double median_us);

// SPEC 3: two costs are a tie when they are within the larger of 20 % and their
// measured run-to-run spread.  "Within" is relative to the cheaper of the two:
// max(a, b) / min(a, b) - 1 <= TieBand(spread_a, spread_b).
inline constexpr double kTieFraction = 0.2;
double TieBand(double spread_a, double spread_b);
bool IsTie(double cost_a, double spread_a, double cost_b, double spread_b);

// Indices of the points no other point beats in both cost and error (lower is better
// in both), by increasing cost.  Points with a non-finite cost or error are ignored.
std::vector<size_t> ParetoFront(const std::vector<CostPoint>& points);

// One decade target 10^k of the cheapest-per-accuracy summary.
struct Cheapest {
  double target = 0;
  // The cheapest point with error <= target; none when no point reaches the decade.
  std::optional<size_t> best;
  // The cheapest point of another family with error <= target.
  std::optional<size_t> runner_up;
  // "win" (the runner-up is more than the tie band dearer, or there is none), "tie",
  // or empty when the decade is not reached.
  std::string verdict;
  double tie_band = kTieFraction;
  // Families with usable points none of which reaches the target (their sweep stops
  // short of this decade), sorted.
  std::vector<std::string> short_families;
};

// Decades 1e-1, 1e-2, ... (none above 1e-1: errors of 10 % and more are not an
// accuracy anyone asks for) down to the smaller of `lowest_decade` and the smallest
// decade a point reaches.  Decades below the smallest error are kept, with no
// best point, so that a summary says where every sweep stops short.
std::vector<Cheapest> CheapestPerDecade(const std::vector<CostPoint>& points,
                                        double lowest_decade = 1e-10);

}  // namespace quadmr
