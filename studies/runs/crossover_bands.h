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
};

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
// win over it) or "slower"; a line not reaching the target: rank 0, "not reached".
struct RankedLine {
  LineAtTarget line;
  int rank = 0;
  Factor factor;
  std::string verdict;
  std::string family;
};
std::vector<RankedLine> WithVerdicts(const std::vector<LineAtTarget>& ranked);

struct BandVerdict {
  double target = 0;
  std::optional<LineAtTarget> single, multirate;  // the cheapest reaching line of each kind
  Factor factor;        // single cost / multirate cost (nan unless both reach)
  double tie_band = 0;  // WinThreshold - 1 (0.1 with intervals, 0.2 without)
  // "multirate" (wins by SPEC 3's rule, or the only kind reaching the band),
  // "single-rate" (likewise), "tie", or "not reached".
  std::string verdict;
};

// Per target, over the points of one sweep (lines = distinct (method, partition)).
std::vector<BandVerdict> CompareAtBands(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& is_multirate, const std::string& metric,
    const std::string& measure, const std::vector<double>& targets);

}  // namespace quadmr
