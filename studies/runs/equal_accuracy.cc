#include "studies/runs/equal_accuracy.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace quadmr {

namespace {
bool Usable(const SweepPoint& p) {
  return std::isfinite(p.h) && p.h > 0 && std::isfinite(p.error) && p.error > 0 &&
         std::isfinite(p.cost) && p.cost > 0;
}
// The interval's end, or the cost itself when there is none.
double End(double end, double cost) { return std::isfinite(end) && end > 0 ? end : cost; }
double LogLerp(double a, double b, double w) { return std::exp(std::log(a) + w * std::log(b / a)); }
}  // namespace

EqualAccuracy InterpolateAtError(std::vector<SweepPoint> curve, double target) {
  EqualAccuracy out;
  if (!std::isfinite(target) || !(target > 0)) {
    out.note = fmt::format("the target error {} is not a positive finite number", target);
    return out;
  }
  curve.erase(std::remove_if(curve.begin(), curve.end(), [](const auto& p) { return !Usable(p); }),
              curve.end());
  if (curve.size() < 2) {
    out.note = fmt::format("the sweep has {} usable point(s); two are needed", curve.size());
    return out;
  }
  std::sort(curve.begin(), curve.end(), [](const auto& a, const auto& b) { return a.h > b.h; });
  for (size_t i = 0; i + 1 < curve.size(); ++i) {
    const SweepPoint &a = curve[i], &b = curve[i + 1];
    const double lo = std::min(a.error, b.error), hi = std::max(a.error, b.error);
    if (target < lo || target > hi) continue;
    // Equal errors at both ends (a flat stretch at the target): the larger step.
    const double w = hi == lo ? 0.0 : std::log(target / a.error) / std::log(b.error / a.error);
    out.h = LogLerp(a.h, b.h, w);
    out.cost = LogLerp(a.cost, b.cost, w);
    out.cost_low = LogLerp(End(a.cost_low, a.cost), End(b.cost_low, b.cost), w);
    out.cost_high = LogLerp(End(a.cost_high, a.cost), End(b.cost_high, b.cost), w);
    return out;
  }
  double lo = curve.front().error, hi = lo;
  for (const auto& p : curve) lo = std::min(lo, p.error), hi = std::max(hi, p.error);
  out.note = fmt::format(
      "error {:.3g} lies outside the sweep's range [{:.3g}, {:.3g}] (parameter from {} to {}); "
      "not reached, not extrapolated",
      target, lo, hi, curve.back().h, curve.front().h);
  return out;
}

Factor CostFactor(const Cost& dearer, const Cost& cheaper) {
  Factor f;
  f.value = dearer.value / cheaper.value;
  f.has_interval = dearer.has_interval && cheaper.has_interval;
  f.low = End(dearer.low, dearer.value) / End(cheaper.high, cheaper.value);
  f.high = End(dearer.high, dearer.value) / End(cheaper.low, cheaper.value);
  return f;
}

double WinThreshold(const Factor& f) {
  return f.has_interval ? kWinFactor : kWinFactorWithoutInterval;
}

bool Wins(const Factor& f) {
  if (!std::isfinite(f.value)) return false;
  return f.has_interval ? f.low > kWinFactor : f.value > kWinFactorWithoutInterval;
}

std::string Verdict(const Cost& a, const Cost& b) {
  if (Wins(CostFactor(b, a))) return "a";
  if (Wins(CostFactor(a, b))) return "b";
  return "tie";
}

}  // namespace quadmr
