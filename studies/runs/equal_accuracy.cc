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
    out.h = std::exp(std::log(a.h) + w * std::log(b.h / a.h));
    out.cost = std::exp(std::log(a.cost) + w * std::log(b.cost / a.cost));
    return out;
  }
  double lo = curve.front().error, hi = lo;
  for (const auto& p : curve) lo = std::min(lo, p.error), hi = std::max(hi, p.error);
  out.note = fmt::format(
      "error {:.3g} lies outside the sweep's range [{:.3g}, {:.3g}] (h from {} to {}); not "
      "extrapolated",
      target, lo, hi, curve.back().h, curve.front().h);
  return out;
}

}  // namespace quadmr
