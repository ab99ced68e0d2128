#include "comparison/equal_accuracy.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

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
  // The kind of "not reached" goes by the runs that have an error (a run without a usable
  // cost, e.g. untimed, still tells how accurate the line gets).
  std::vector<SweepPoint> measured, usable;
  for (const auto& p : curve) {
    if (HasError(p)) measured.push_back(p);
    if (Usable(p)) usable.push_back(p);
  }
  const auto range = [&] {
    if (measured.empty()) return std::string("no run has an error (every run failed)");
    double lo = measured.front().error, hi = lo, hlo = measured.front().h, hhi = hlo;
    for (const auto& p : measured)
      lo = std::min(lo, p.error), hi = std::max(hi, p.error), hlo = std::min(hlo, p.h),
      hhi = std::max(hhi, p.h);
    return fmt::format("error {:.3g} against the runs' range [{:.3g}, {:.3g}] (parameter from {} to {})",
                       target, lo, hi, hlo, hhi);
  };
  if (measured.empty()) {
    out.miss = kMissNoPoints;
    out.note = range() + "; not reached";
    return out;
  }
  if (std::none_of(measured.begin(), measured.end(), [&](const auto& p) { return p.error <= target; })) {
    out.miss = kMissNeverAccurate;
    out.note = range() + "; never that accurate: not reached, not extrapolated";
    return out;
  }
  // The lower envelope: by increasing cost (equal costs: the more accurate first, then the
  // larger step), a run is kept only when it is strictly more accurate than every cheaper
  // (or equally cheap) run kept before it.
  std::sort(usable.begin(), usable.end(), [](const auto& a, const auto& b) {
    if (a.cost != b.cost) return a.cost < b.cost;
    if (a.error != b.error) return a.error < b.error;
    return a.h > b.h;
  });
  std::vector<SweepPoint> envelope;
  for (const auto& p : usable)
    if (envelope.empty() || p.error < envelope.back().error) envelope.push_back(p);
  const auto first = std::find_if(envelope.begin(), envelope.end(),
                                  [&](const auto& p) { return p.error <= target; });
  if (first == envelope.end()) {
    out.miss = kMissNoPoints;
    out.note = range() + "; the runs with error <= the target have no usable cost: not reached";
    return out;
  }
  const SweepPoint& b = *first;
  if (first == envelope.begin() || b.error == target) {
    // The cheapest run with error <= E is the cheapest of the envelope (or has exactly E):
    // its own cost, step and interval.
    out.h = b.h;
    out.cost = b.cost;
    out.cost_low = End(b.cost_low, b.cost);
    out.cost_high = End(b.cost_high, b.cost);
    out.cost_level = b.cost_level;
    out.run = b;
    out.more_accurate = b.error < target;
    for (const auto& p : curve) out.unusable_looser += p.h > b.h && !HasError(p);
    return out;
  }
  // Between the previous envelope run (cheaper, error > E) and b (error < E).
  const SweepPoint& a = *(first - 1);
  const double w = std::log(target / a.error) / std::log(b.error / a.error);
  out.h = LogLerp(a.h, b.h, w);
  out.cost = LogLerp(a.cost, b.cost, w);
  out.cost_low = LogLerp(End(a.cost_low, a.cost), End(b.cost_low, b.cost), w);
  out.cost_high = LogLerp(End(a.cost_high, a.cost), End(b.cost_high, b.cost), w);
  // When both runs' intervals hold, the interpolated ends bracket the interpolated
  // median (LogLerp is monotone in each end): the union bound over the two.
  out.cost_level = CombinedLevel(a.cost_level, b.cost_level);
  return out;
}

Factor CostFactor(const Cost& dearer, const Cost& cheaper) {
  Factor f;
  f.value = dearer.value / cheaper.value;
  f.has_interval = dearer.has_interval && cheaper.has_interval;
  f.low = End(dearer.low, dearer.value) / End(cheaper.high, cheaper.value);
  f.high = End(dearer.high, dearer.value) / End(cheaper.low, cheaper.value);
  f.level = f.has_interval ? CombinedLevel(dearer.level, cheaper.level)
                           : std::numeric_limits<double>::quiet_NaN();
  return f;
}

double CombinedLevel(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b)) return std::numeric_limits<double>::quiet_NaN();
  return std::max(0.0, 1.0 - (1.0 - a) - (1.0 - b));
}

bool NearThreshold(const Factor& f) {
  const double bound = f.has_interval ? f.low : f.value;
  if (!std::isfinite(bound)) return false;
  return std::abs(bound / WinThreshold(f) - 1.0) <= kNearThresholdFraction;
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
