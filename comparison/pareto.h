#pragma once
// Work-precision summaries: the Pareto front of (cost, error) points and the method
// families.  The cheapest method at each accuracy is crossover_bands.h's (SPEC 3: costs
// interpolated on each line's own curve, with intervals).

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
  // Relative run-to-run spread of the cost (0 for a deterministic count).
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

// Indices of the points no other point beats in both cost and error (lower is better
// in both), by increasing cost.  Points with a non-finite cost or error are ignored.
std::vector<size_t> ParetoFront(const std::vector<CostPoint>& points);

}  // namespace quadmr
