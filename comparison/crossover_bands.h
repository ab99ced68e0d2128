#pragma once
// SPEC 3's comparison at equal accuracy over the lines of a sweep (used by the crossover
// study's bands, work-precision's cheapest-per-decade, scale's precision bands and
// `quadmr advise`): each line's cost to reach error <= the target (InterpolateAtError:
// its lower envelope, interpolated log-log between the two envelope runs that bracket the
// target, or the cheapest envelope run's own cost when that run is already at least as
// accurate), the median with its 95 % interval; a line is "not reached" only when none
// of its runs is that accurate.  Factors carry intervals and the verdict is SPEC 3's
// (equal_accuracy.h: a win only when the whole interval lies beyond 1.1).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "comparison/equal_accuracy.h"
#include "comparison/sweep.h"

namespace quadmr {

struct LineAtTarget {
  std::string method, partition, parameter_name;
  bool reached = false;
  Cost cost;  // the median cost at the target with its interval (nan when not reached)
  double parameter = std::numeric_limits<double>::quiet_NaN();  // interpolated step/tolerance
  std::string basis;  // kBasisInterpolated, kBasisRun or "not reached"
  std::string note;   // why not reached
  std::string miss;   // the kind of "not reached" (equal_accuracy.h kMiss*), empty when reached
  // Reached at a run more accurate than the target (basis kBasisRun, more_accurate): that
  // run, whose own cost is the line's cost at the target (the names are the old ones of
  // the CSV columns: it is the line's cheapest, usually its loosest, adequate run).
  bool more_accurate = false;
  double loosest_parameter = std::numeric_limits<double>::quiet_NaN();
  double loosest_error = std::numeric_limits<double>::quiet_NaN();
  Cost loosest_cost;
};

// A line's basis at the target: interpolated between two envelope runs, or a run's own
// cost (its error <= the target).
inline constexpr const char* kBasisInterpolated = "interpolated";
inline constexpr const char* kBasisRun = "run";

// A point's cost in `measure`: "time_us" the median of its timed runs with MedianCi95's
// interval (none with fewer than two runs), "rhs_evals" the component count (no
// interval).  nan when it has none (failed, untimed).
Cost PointCost(const SweepMeasurement& p, const std::string& measure);

// The cost of one line (its points, any order) to reach error <= `target` in `metric`
// ("error", "e_pos") and `measure`; not reached only when no ok point is that accurate.
LineAtTarget CostAtTarget(const std::vector<const SweepMeasurement*>& line,
                          const std::string& metric, const std::string& measure, double target);

// Every line (distinct method, partition) of `points` at `target`: the reached ones by
// increasing median cost, then the others in their order of appearance.
std::vector<LineAtTarget> RankAtTarget(const std::vector<const SweepMeasurement*>& points,
                                       const std::string& metric, const std::string& measure,
                                       double target);

// A ranking at one target with SPEC 3's verdicts (scale's precision bands, `quadmr
// advise`).  rank 1 = the cheapest reaching line by median; its runner-up = the next
// reaching line of another family (MethodFamily: a method with other settings is not a
// rival).  Rank 1's factor = runner-up / it, verdict "winner" (Wins, or no runner-up) or
// "tie"; another reaching line's factor = it / rank 1, verdict "tie" (rank 1 does not
// win over it) or "slower"; a line not reaching the target: rank 0, "not reached".  When
// rank 1 reaches the target at a run more accurate than it (more_accurate) and wins, it
// dominates: `dominance` = its factor (the runner-up's cost at the target / its run's).
struct RankedLine {
  LineAtTarget line;
  int rank = 0;
  Factor factor;
  std::string verdict;
  std::string family;
  Factor dominance;  // rank 1 reached at a more accurate run, winning: its factor
};
std::vector<RankedLine> WithVerdicts(const std::vector<LineAtTarget>& ranked);

struct BandVerdict {
  double target = 0;
  std::optional<LineAtTarget> single, multirate;  // the cheapest reaching line of each kind
  Factor factor;        // single cost / multirate cost (nan unless both reach)
  double tie_band = 0;  // WinThreshold - 1 (0.1 with intervals, 0.2 without)
  // "multirate" (wins by SPEC 3's rule, or the only kind reaching the band),
  // "single-rate" (likewise), "tie", or "not reached": the comparison at equal accuracy.
  std::string equal_accuracy_verdict;
  // The winning kind's line when it reaches the target at a run more accurate than the
  // target (more accurate and cheaper than the other kind's cost there: it dominates).
  std::optional<LineAtTarget> dominant;
  std::string dominates;  // its kind, "multirate" or "single-rate"; empty: none
  Factor dominance;       // the other kind's cost at the target / the dominant's (= factor)
  // The same as equal_accuracy_verdict (a dominating line is a win with its factor).
  std::string verdict;
};

// The best multirate line of a band against a named group of single-rate lines (the
// same-code baselines esdirk / erk-adaptive, or CVODE): is a multirate win a win over
// the method or over an implementation?  The group's cheapest line reaching the target
// (never a factor against a line another of the group beats), factor = its cost / the
// multirate line's, with interval, and SPEC 3's verdict: "multirate" (the whole interval
// beyond the threshold, or only the multirate line reaches the target), "baseline"
// (likewise the other way), "tie", or "not reached" (neither).
struct BaselineVerdict {
  std::optional<LineAtTarget> baseline;
  Factor factor;
  std::string verdict;
};
BaselineVerdict CompareWithBaseline(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& in_group,
    const std::optional<LineAtTarget>& multirate, const std::string& metric,
    const std::string& measure, double target);

// Per target, over the points of one sweep (lines = distinct (method, partition)).
std::vector<BandVerdict> CompareAtBands(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& is_multirate, const std::string& metric,
    const std::string& measure, const std::vector<double>& targets);

}  // namespace quadmr
