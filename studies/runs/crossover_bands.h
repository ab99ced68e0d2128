#pragma once
// The crossover study's comparison (SPEC 4.8): at each accuracy band, the cheapest
// single-rate and the cheapest multirate method at equal accuracy, the factor between
// them and SPEC 3's tie rule.  A line's cost at a target error is read off its curve
// (InterpolateAtError: log-log between the two swept points that bracket the target,
// never extrapolated); when the whole sweep lies below the target, its cheapest swept
// point stands in (an upper bound of what it needs there).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "studies/runs/sweep.h"

namespace quadmr {

struct LineAtTarget {
  std::string method, partition;
  double cost = 0;
  // Relative run-to-run spread of the point(s) the cost comes from (the larger of the two
  // interpolated between; 0 for counts): SPEC 3's tie band widens to it.
  double spread = 0;
  std::string basis;   // "interpolated" or "swept point"
  double parameter = 0;  // the (interpolated) step or tolerance
};

struct BandVerdict {
  double target = 0;
  std::optional<LineAtTarget> single, multirate;  // the cheapest of each kind
  double factor = 0;  // single cost / multirate cost (nan unless both)
  double tie_band = 0;
  // "multirate" (cheaper by more than the tie band, or the only kind reaching the
  // band), "single-rate" (likewise), "tie", or "unreached".
  std::string verdict;
};

// The cost of one line (its points, any order) at `target` in `metric` ("error",
// "e_pos") and `measure` ("time_us", "rhs_evals"); nullopt when no point reaches it.
std::optional<LineAtTarget> CostAtTarget(const std::vector<const SweepMeasurement*>& line,
                                         const std::string& metric, const std::string& measure,
                                         double target);

// Per target, over the points of one sweep (lines = distinct (method, partition)).
std::vector<BandVerdict> CompareAtBands(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& is_multirate, const std::string& metric,
    const std::string& measure, const std::vector<double>& targets);

}  // namespace quadmr
