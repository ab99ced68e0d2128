#include "studies/runs/crossover_bands.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "studies/runs/equal_accuracy.h"

namespace quadmr {

std::optional<LineAtTarget> CostAtTarget(const std::vector<const SweepMeasurement*>& line,
                                         const std::string& metric, const std::string& measure,
                                         double target) {
  if (line.empty()) return std::nullopt;
  std::vector<SweepPoint> curve;
  double spread = 0;
  std::optional<size_t> cheapest_below;
  std::vector<CostPoint> costs;
  for (const SweepMeasurement* p : line) {
    costs.push_back(ToCostPoint(*p, metric, measure));
    const CostPoint& c = costs.back();
    if (p->status != "ok" || !std::isfinite(c.cost) || !std::isfinite(c.error)) continue;
    curve.push_back({p->parameter, c.error, c.cost});
    spread = std::max(spread, c.spread);
    if (c.error <= target && (!cheapest_below || c.cost < costs[*cheapest_below].cost))
      cheapest_below = costs.size() - 1;
  }
  LineAtTarget out{line.front()->method, line.front()->partition, 0, spread, "", 0};
  const EqualAccuracy ea = InterpolateAtError(curve, target);
  if (ea.cost && (!cheapest_below || *ea.cost <= costs[*cheapest_below].cost)) {
    out.cost = *ea.cost;
    out.parameter = *ea.h;
    out.basis = "interpolated";
    return out;
  }
  if (!cheapest_below) return std::nullopt;
  out.cost = costs[*cheapest_below].cost;
  out.parameter = line[*cheapest_below]->parameter;
  out.basis = "swept point";
  return out;
}

namespace {
// The cheaper of two candidates (either may be absent).
void KeepCheaper(std::optional<LineAtTarget>& best, const std::optional<LineAtTarget>& c) {
  if (c && (!best || c->cost < best->cost)) best = c;
}
}  // namespace

std::vector<BandVerdict> CompareAtBands(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& is_multirate, const std::string& metric,
    const std::string& measure, const std::vector<double>& targets) {
  std::map<std::pair<std::string, std::string>, std::vector<const SweepMeasurement*>> lines;
  for (const auto& p : points) lines[{p.method, p.partition}].push_back(&p);
  std::vector<BandVerdict> out;
  for (double target : targets) {
    BandVerdict v;
    v.target = target;
    for (const auto& [key, line] : lines)
      KeepCheaper(is_multirate(*line.front()) ? v.multirate : v.single,
                  CostAtTarget(line, metric, measure, target));
    v.factor = std::numeric_limits<double>::quiet_NaN();
    v.tie_band = TieBand(v.single ? v.single->spread : 0, v.multirate ? v.multirate->spread : 0);
    if (v.single && v.multirate) {
      v.factor = v.single->cost / v.multirate->cost;
      if (v.factor - 1 > v.tie_band) v.verdict = "multirate";
      else if (1 / v.factor - 1 > v.tie_band) v.verdict = "single-rate";
      else v.verdict = "tie";
    } else {
      v.verdict = v.multirate ? "multirate" : v.single ? "single-rate" : "unreached";
    }
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace quadmr
