#include "studies/runs/crossover_bands.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "studies/runs/equal_accuracy.h"

namespace quadmr {

namespace {

struct Usable {
  double parameter, error, cost, spread;
};

// The spread of the two points InterpolateAtError interpolates between: the first
// consecutive pair, by decreasing parameter, whose errors bracket the target (its rule).
double BracketSpread(std::vector<Usable> curve, double target) {
  std::sort(curve.begin(), curve.end(),
            [](const Usable& a, const Usable& b) { return a.parameter > b.parameter; });
  for (size_t i = 0; i + 1 < curve.size(); ++i) {
    const double lo = std::min(curve[i].error, curve[i + 1].error);
    const double hi = std::max(curve[i].error, curve[i + 1].error);
    if (target >= lo && target <= hi) return std::max(curve[i].spread, curve[i + 1].spread);
  }
  return 0.0;
}

}  // namespace

std::optional<LineAtTarget> CostAtTarget(const std::vector<const SweepMeasurement*>& line,
                                         const std::string& metric, const std::string& measure,
                                         double target) {
  if (line.empty()) return std::nullopt;
  std::vector<Usable> usable;
  std::optional<Usable> cheapest_below;
  for (const SweepMeasurement* p : line) {
    const CostPoint c = ToCostPoint(*p, metric, measure);
    if (p->status != "ok" || !std::isfinite(c.cost) || !(c.cost > 0) || !std::isfinite(c.error) ||
        !(c.error > 0))
      continue;
    usable.push_back({p->parameter, c.error, c.cost, c.spread});
    if (c.error <= target && (!cheapest_below || c.cost < cheapest_below->cost))
      cheapest_below = usable.back();
  }
  std::vector<SweepPoint> curve;
  for (const Usable& u : usable) curve.push_back({u.parameter, u.error, u.cost});
  LineAtTarget out{line.front()->method, line.front()->partition, 0, 0, "", 0};
  const EqualAccuracy ea = InterpolateAtError(curve, target);
  if (ea.cost && (!cheapest_below || *ea.cost <= cheapest_below->cost)) {
    out.cost = *ea.cost;
    out.parameter = *ea.h;
    out.spread = BracketSpread(usable, target);
    out.basis = "interpolated";
    return out;
  }
  if (!cheapest_below) return std::nullopt;
  out.cost = cheapest_below->cost;
  out.parameter = cheapest_below->parameter;
  out.spread = cheapest_below->spread;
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
