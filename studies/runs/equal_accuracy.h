#pragma once
// SPEC 3's comparison at equal accuracy: the cost a baseline method would need to
// reach a given error, read off its work-precision curve (a sweep of its step) by
// log-log interpolation between the two swept steps whose errors bracket it.  Never
// extrapolated: outside the sweep's range there is no value, and a note says why.

#include <optional>
#include <string>
#include <vector>

namespace quadmr {

// One swept point of a fixed-step method.
struct SweepPoint {
  double h = 0;
  double error = 0;  // in the metric of the comparison; non-finite or <= 0: unusable
  double cost = 0;   // e.g. the median wall time; non-finite or <= 0: unusable
};

struct EqualAccuracy {
  std::optional<double> h;     // the step at which the curve has the target error
  std::optional<double> cost;  // the curve's cost there
  std::string note;            // why there is no value (empty when there is one)
};

// Interpolates log(h) and log(cost) linearly in log(error) between two consecutive
// usable points (by decreasing h) whose errors bracket `target`.  When several pairs
// bracket it (a curve that is not monotone), the pair with the largest steps (the
// cheapest way to that accuracy) is used.
EqualAccuracy InterpolateAtError(std::vector<SweepPoint> curve, double target);

// 100 (1 - cost / baseline_cost): the saving of a method over the baseline.
inline double SavingPercent(double cost, double baseline_cost) {
  return 100.0 * (1.0 - cost / baseline_cost);
}

}  // namespace quadmr
