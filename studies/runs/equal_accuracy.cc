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
bool HasError(const SweepPoint& p) {
  return std::isfinite(p.h) && p.h > 0 && std::isfinite(p.error) && p.error > 0;
}
// The interval's end, or the cost itself when there is none.
double End(double end, double cost) { return std::isfinite(end) && end > 0 ? end : cost; }
double LogLerp(double a, double b, double w) { return std::exp(std::log(a) + w * std::log(b / a)); }
}  // namespace

EqualAccuracy InterpolateAtError(std::vector<SweepPoint> curve, double target) {
  EqualAccuracy out;
  if (!std::isfinite(target) || !(target > 0)) {
    out.note = fmt::format("the target error {} is not a positive finite number", target);
    out.miss = kMissBadTarget;
    return out;
  }
  std::sort(curve.begin(), curve.end(), [](const auto& a, const auto& b) { return a.h > b.h; });
  // The kind of "not reached" goes by the errors of the points that have one (a point
  // without a usable cost, e.g. untimed, still tells how accurate the line gets there).
  std::vector<SweepPoint> measured;
  for (const auto& p : curve)
    if (HasError(p)) measured.push_back(p);
  const std::vector<SweepPoint> all = curve;
  curve.erase(std::remove_if(curve.begin(), curve.end(), [](const auto& p) { return !Usable(p); }),
              curve.end());
  for (size_t i = 0; curve.size() >= 2 && i + 1 < curve.size(); ++i) {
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
  std::string range;
  if (curve.size() < 2) {
    range = fmt::format("the sweep has {} usable point(s); two are needed", curve.size());
  } else {
    double lo = curve.front().error, hi = lo;
    for (const auto& p : curve) lo = std::min(lo, p.error), hi = std::max(hi, p.error);
    range = fmt::format(
        "error {:.3g} lies outside the sweep's range [{:.3g}, {:.3g}] (parameter from {} to {})",
        target, lo, hi, curve.back().h, curve.front().h);
  }
  const bool all_below = !measured.empty() && std::all_of(measured.begin(), measured.end(),
                                                          [&](const auto& p) { return p.error < target; });
  const bool all_above = !measured.empty() && std::all_of(measured.begin(), measured.end(),
                                                          [&](const auto& p) { return p.error > target; });
  if (all_below) {
    // Even the loosest point with an error is more accurate than the target; the points
    // of larger steps have none (failed: past the stability limit, or not run).
    out.miss = kMissMoreAccurate;
    out.loosest = measured.front();
    for (const auto& p : all) out.unusable_looser += p.h > measured.front().h;
    out.note = fmt::format(
        "{}: even its loosest point (parameter {}, error {:.3g}) is more accurate than {:.3g}{}; "
        "not reached, that point is never its cost there",
        range, measured.front().h, measured.front().error, target,
        out.unusable_looser ? fmt::format(" ({} looser point(s) failed)", out.unusable_looser) : "");
  } else if (all_above) {
    out.miss = kMissNeverAccurate;
    out.note = range + "; never that accurate: not reached, not extrapolated";
  } else {
    // No errors at all (every point failed), or errors on both sides without two usable
    // costs to interpolate (untimed points).
    out.miss = kMissNoPoints;
    out.note = range + "; not reached, not extrapolated";
  }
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

bool Dominates(const Cost& loosest, const Cost& other_at_target) {
  return std::isfinite(loosest.value) && loosest.value > 0 &&
         std::isfinite(other_at_target.value) && Wins(CostFactor(other_at_target, loosest));
}

}  // namespace quadmr
