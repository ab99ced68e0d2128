#pragma once
// SPEC 3's comparison at equal accuracy over the lines of a sweep (used by the crossover
// study's bands, work-precision's cheapest-per-decade, scale's precision bands and
// `quadmr advise`): each line's cost at a target error is interpolated log-log between
// two of its own points that bracket the target (InterpolateAtError), the median with
// its 95 % interval; a line whose points do not bracket the target is "not reached"
// there, never stood in for by a more accurate swept point.  Factors carry intervals and
// the verdict is SPEC 3's (equal_accuracy.h: a win only when the whole interval lies
// beyond 1.1).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "studies/runs/equal_accuracy.h"
#include "studies/runs/sweep.h"

namespace quadmr {

struct LineAtTarget {
  std::string method, partition, parameter_name;
  bool reached = false;
  Cost cost;  // the median cost at the target with its interval (nan when not reached)
  double parameter = std::numeric_limits<double>::quiet_NaN();  // interpolated step/tolerance
  std::string basis;  // "interpolated" or "not reached"
  std::string note;   // why not reached
  std::string miss;   // the kind of "not reached" (equal_accuracy.h kMiss*), empty when reached
  // miss == kMissMoreAccurate: its loosest ok point, more accurate than the target (never
  // its cost there, SPEC 3; kept to show whether it dominates).
  double loosest_parameter = std::numeric_limits<double>::quiet_NaN();
  double loosest_error = std::numeric_limits<double>::quiet_NaN();
  Cost loosest_cost;
};

// The verdict of a line (WithVerdicts) or a band (CompareAtBands) where a line is not
// reached only because its loosest point is already more accurate than the target, and
// that point is cheaper than the other side's cost at the target by SPEC 3's win rule
// (Dominates): more accurate and cheaper at once, but no cost at the target, so no
// factor at equal accuracy.
inline constexpr const char* kVerdictDominates = "not reached (more accurate and cheaper at its loosest)";

// A point's cost in `measure`: "time_us" the median of its timed runs with MedianCi95's
// interval (none with fewer than two runs), "rhs_evals" the component count (no
// interval).  nan when it has none (failed, untimed).
Cost PointCost(const SweepMeasurement& p, const std::string& measure);

// The cost of one line (its points, any order) at `target` in `metric` ("error",
// "e_pos") and `measure`; not reached unless two of its ok points bracket the target.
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
// win over it) or "slower"; a line not reaching the target: rank 0, "not reached", or
// kVerdictDominates when its loosest point (more accurate than the target) dominates rank
// 1's cost at the target (`dominance` = rank 1's cost / that point's cost, with interval).
struct RankedLine {
  LineAtTarget line;
  int rank = 0;
  Factor factor;
  std::string verdict;
  std::string family;
  Factor dominance;  // kVerdictDominates only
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
  // A line of one kind that is not reached at the target because its loosest point is
  // already more accurate, and whose cost there is below the other kind's cheapest cost
  // at the target by the win rule (Dominates); the cheapest such line of either kind.
  std::optional<LineAtTarget> dominant;
  std::string dominates;  // its kind, "multirate" or "single-rate"; empty: none
  Factor dominance;       // the other kind's cost at the target / the dominant's loosest cost
  // equal_accuracy_verdict, unless a dominant line says otherwise: then "<kind> " +
  // kVerdictDominates (when its kind does not already win at equal accuracy), or "not
  // reached (both kinds more accurate and cheaper at their loosest)" when lines of both
  // kinds dominate the other kind's cost.
  std::string verdict;
};

// Per target, over the points of one sweep (lines = distinct (method, partition)).
std::vector<BandVerdict> CompareAtBands(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& is_multirate, const std::string& metric,
    const std::string& measure, const std::vector<double>& targets);

}  // namespace quadmr
