#pragma once
// SPEC 3's comparison at equal accuracy, on both sides.
//
// A method's cost at an error E is read off its own work-precision curve (a sweep of
// its step or tolerance) by log-log interpolation between two of its own points whose
// errors bracket E.  Never extrapolated, and never a swept point standing in for E: a
// point more accurate than E costs more than E needs, so a curve that does not bracket
// E is "not reached" there (a sweep short on its loose side is extended first,
// studies/runs/sweep.h).  Timed costs are medians with a 95 % interval
// (evaluation/timing.h, MedianCi95); the interval is interpolated with the same weight.
// A factor between two methods carries the conservative interval of the ratio, and a
// verdict names a winner only when that whole interval lies beyond 1.1 (beyond 1.2 when
// there is no interval: counts, or a single timed run); otherwise it is a tie.

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace quadmr {

// One swept point.
struct SweepPoint {
  double h = 0;      // the swept parameter (step or tolerance)
  double error = 0;  // in the metric of the comparison; non-finite or <= 0: unusable
  double cost = 0;   // e.g. the median wall time; non-finite or <= 0: unusable
  // The cost's 95 % interval; nan (the default): none, i.e. [cost, cost].
  double cost_low = std::numeric_limits<double>::quiet_NaN();
  double cost_high = std::numeric_limits<double>::quiet_NaN();
};

// Why a curve has no cost at E (SPEC 3's two kinds of "not reached"), judged by the errors
// of the points that have one (finite h and error; a cost is not needed): every one is
// more accurate than E, so even the loosest is (the sweep, extended to its loose limit,
// does not get as inaccurate as E: a point that may dominate, never its cost at E); or
// every one is less accurate (it never gets that accurate); or there is no such point
// (every run failed), or too few usable costs to interpolate (untimed points).
inline constexpr const char* kMissMoreAccurate = "more accurate at its loosest";
inline constexpr const char* kMissNeverAccurate = "never that accurate";
inline constexpr const char* kMissNoPoints = "no usable points";
inline constexpr const char* kMissBadTarget = "bad target";

struct EqualAccuracy {
  std::optional<double> h;     // the step at which the curve has the target error
  std::optional<double> cost;  // the curve's cost there
  std::optional<double> cost_low, cost_high;  // its interval (interpolated alike)
  std::string note;            // why there is no value (empty when there is one)
  std::string miss;            // kMiss*: the kind of "not reached" (empty when reached)
  // kMissMoreAccurate: the point with an error of the largest step (more accurate than E;
  // its cost may be nan: untimed), and how many points of larger steps have no error
  // (failed: past the stability limit).
  std::optional<SweepPoint> loosest;
  int unusable_looser = 0;
};

// Interpolates log(h), log(cost) and the log of the interval's ends linearly in
// log(error) between two consecutive usable points (by decreasing h) whose errors
// bracket `target`.  When several pairs bracket it (a curve that is not monotone), the
// pair with the largest steps (the cheapest way to that accuracy) is used.
EqualAccuracy InterpolateAtError(std::vector<SweepPoint> curve, double target);

// 100 (1 - cost / baseline_cost): the saving of a method over the baseline.
inline double SavingPercent(double cost, double baseline_cost) {
  return 100.0 * (1.0 - cost / baseline_cost);
}

// A cost with its 95 % interval (low = high = value when it has none).
struct Cost {
  double value = std::numeric_limits<double>::quiet_NaN();
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
  bool has_interval = false;  // a timed median of >= 2 repetitions
};

// SPEC 3's thresholds: a win needs the whole factor interval beyond 1.1, or the factor
// itself beyond 1.2 where there is no interval.
inline constexpr double kWinFactor = 1.1;
inline constexpr double kWinFactorWithoutInterval = 1.2;

// dearer / cheaper with the conservative interval [dearer.low / cheaper.high,
// dearer.high / cheaper.low]: if each cost lies in its interval, the ratio lies in this.
struct Factor {
  double value = std::numeric_limits<double>::quiet_NaN();
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
  bool has_interval = false;  // both costs have one
};
Factor CostFactor(const Cost& dearer, const Cost& cheaper);

// The threshold the factor must pass (1.1 with an interval, 1.2 without).
double WinThreshold(const Factor& f);
// True when `cheaper` (the denominator of f) wins: f.low > 1.1 (with an interval) or
// f.value > 1.2 (without).  False is a tie (or a loss when f < 1).
bool Wins(const Factor& f);
// "a" when a is the winner over b, "b" when b wins, "tie" otherwise (factor b / a).
std::string Verdict(const Cost& a, const Cost& b);

// A line not reached at E because its loosest point is already more accurate than E
// (kMissMoreAccurate) dominates another line there when that point's cost is below the
// other's interpolated cost at E by SPEC 3's win rule (Wins(CostFactor(other, loosest))):
// more accurate and cheaper at once.  Its cost at E stays unknown (never that point), so
// the factor other / loosest is a measured ratio at two different errors, not a saving
// at equal accuracy; callers report it as "not reached (more accurate and cheaper at its
// loosest)", never as a win at E.
bool Dominates(const Cost& loosest, const Cost& other_at_target);

}  // namespace quadmr
