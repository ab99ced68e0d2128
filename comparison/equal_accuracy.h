#pragma once
// SPEC 3's comparison at equal accuracy, on both sides: the cost to reach error <= E.
//
// A line (one method with fixed options, swept over its step or tolerance) is first
// reduced to its lower envelope: a run is dropped when another run of the line is at
// least as accurate and no dearer, one of the two strictly.  Sorted by cost, the
// envelope's errors decrease strictly.  The line's cost at E is then
//   - the cheapest envelope run's own cost, when that run already has error <= E (a
//     run more accurate than E that costs less than any way to exactly E: the line
//     reaches E there, and dominates every line dearer at E);
//   - else the log-log interpolation between the two consecutive envelope runs a, b
//     that bracket E (e_a > E >= e_b, c_a < c_b):
//       w = log(E / e_a) / log(e_b / e_a),   log c = log c_a + w log(c_b / c_a),
//     and log h alike; this is never dearer than b, the cheapest run with error <= E.
// Never extrapolated: a line is "not reached" at E only when none of its runs has error
// <= E ("never that accurate"), or when the runs that do have no usable cost ("no
// usable points": failed, untimed).  Timed costs are medians with a 95 % interval
// (evaluation/timing.h, MedianCi95): a run's own interval when the cost is a run's, the
// ends interpolated with the same weight otherwise.  A factor between two methods
// carries the conservative interval of the ratio, and a verdict names a winner only
// when that whole interval lies beyond 1.1 (beyond 1.2 when there is no interval:
// counts, or a single timed run); otherwise it is a tie.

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

// Why a curve has no cost at E (SPEC 3's "not reached"): none of its runs with an error
// (finite h and error; a cost is not needed) is as accurate as E (it never gets that
// accurate), or there is no such run (every run failed), or the runs with error <= E have
// no usable cost (untimed).  A line whose every run is more accurate than E is no miss:
// it reaches E at its cheapest run.
inline constexpr const char* kMissNeverAccurate = "never that accurate";
inline constexpr const char* kMissNoPoints = "no usable points";
inline constexpr const char* kMissBadTarget = "bad target";

struct EqualAccuracy {
  std::optional<double> h;     // the step at which the curve has its cost at the target
  std::optional<double> cost;  // the curve's cost at the target (to reach error <= E)
  std::optional<double> cost_low, cost_high;  // its interval (a run's own, or interpolated)
  std::string note;            // why there is no value (empty when there is one)
  std::string miss;            // kMiss*: the kind of "not reached" (empty when reached)
  // Reached at a run's own cost (the cheapest envelope run, whose error is <= E): that
  // run.  Its error below E means the line reaches E at a run more accurate than E.
  std::optional<SweepPoint> run;
  // With `run`: how many runs of larger steps have no error (failed: past the stability
  // limit), i.e. why the line gets no looser.
  int unusable_looser = 0;
  // `run` has error < E: the line reaches E at a run more accurate than E.
  bool more_accurate = false;
};

// The line's cost to reach error <= target, by the rule above.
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

}  // namespace quadmr
