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
  // The coverage of [cost_low, cost_high] (TimingStats::ci_level; 1 for an exact count);
  // nan: unknown.
  double cost_level = std::numeric_limits<double>::quiet_NaN();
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
  // The interval's coverage: the run's own, or for an interpolated one the union bound
  // over the two bracketing runs (CombinedLevel); nan when unknown.
  double cost_level = std::numeric_limits<double>::quiet_NaN();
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
  // The coverage of [low, high] (SPEC 3's ci_level: 1 - 2^(1-n) for the min-max of n
  // runs, MedianCi95); 1 for an exact count; nan when unknown or without an interval.
  double level = std::numeric_limits<double>::quiet_NaN();
};

// The coverage of an interval built from intervals of coverage a and b (a factor's, or
// an interpolation between two runs'): by the union bound, it holds whenever both do,
// so it covers with probability at least 1 - (1 - a) - (1 - b), whatever the dependence
// between the runs (interleaved rounds share a machine's slow spells).  At 5 runs a side
// (0.9375 each) a factor covers >= 0.875; at 7 (0.984375) >= 0.96875.  nan when either is.
double CombinedLevel(double a, double b);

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
  double level = std::numeric_limits<double>::quiet_NaN();  // CombinedLevel of the costs'
};
Factor CostFactor(const Cost& dearer, const Cost& cheaper);

// The threshold the factor must pass (1.1 with an interval, 1.2 without).
double WinThreshold(const Factor& f);
// True when `cheaper` (the denominator of f) wins: f.low > 1.1 (with an interval) or
// f.value > 1.2 (without).  False is a tie (or a loss when f < 1).
bool Wins(const Factor& f);
// A verdict near the threshold (issue 32): the bound that decides it, the factor's
// interval's low end (the factor itself without an interval), lies within 5 % of the
// threshold (1.1, or 1.2 without an interval): |bound / threshold - 1| <= 0.05, e.g. a
// low end of 1.12 against 1.1 is near it, 1.3 is not.  Such a win (or tie) would flip
// with a few percent of noise, and the page says so.
inline constexpr double kNearThresholdFraction = 0.05;
bool NearThreshold(const Factor& f);

// "a" when a is the winner over b, "b" when b wins, "tie" otherwise (factor b / a).
std::string Verdict(const Cost& a, const Cost& b);

}  // namespace quadmr
