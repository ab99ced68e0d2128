#include "studies/runs/pareto.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

namespace quadmr {

namespace {
bool Usable(const CostPoint& p) { return std::isfinite(p.cost) && std::isfinite(p.error); }

std::string FamilyOf(const CostPoint& p) {
  return p.family.empty() ? MethodFamily(p.method) : p.family;
}

// Cheapest usable point with error <= target whose family is not `exclude`.
std::optional<size_t> CheapestBelow(const std::vector<CostPoint>& points, double target,
                                    const std::string* exclude) {
  std::optional<size_t> best;
  for (size_t i = 0; i < points.size(); ++i) {
    const CostPoint& p = points[i];
    if (!Usable(p) || p.error > target || (exclude && FamilyOf(p) == *exclude)) continue;
    if (!best || p.cost < points[*best].cost) best = i;
  }
  return best;
}

// Families whose usable points all have error > target.
std::vector<std::string> ShortFamilies(const std::vector<CostPoint>& points, double target) {
  std::set<std::string> present, reaching;
  for (const auto& p : points) {
    if (!Usable(p)) continue;
    present.insert(FamilyOf(p));
    if (p.error <= target) reaching.insert(FamilyOf(p));
  }
  std::vector<std::string> out;
  std::set_difference(present.begin(), present.end(), reaching.begin(), reaching.end(),
                      std::back_inserter(out));
  return out;
}
}  // namespace

std::string MethodFamily(const std::string& method, const std::string& partition) {
  const std::string base = method.substr(0, method.find('/'));
  // Multirate Euler on `none` (no fast state) is explicit Euler (SPEC 2).
  if (base.rfind("mr-euler", 0) == 0) return partition == "none" ? "euler" : "mr-euler";
  return base;
}

double RelativeSpread(double min_us, double median_us) {
  if (!std::isfinite(min_us) || !std::isfinite(median_us) || !(min_us > 0)) return 0.0;
  return std::max(0.0, median_us / min_us - 1.0);
}

double TieBand(double spread_a, double spread_b) {
  return std::max({kTieFraction, spread_a, spread_b});
}

bool IsTie(double cost_a, double spread_a, double cost_b, double spread_b) {
  const double lo = std::min(cost_a, cost_b), hi = std::max(cost_a, cost_b);
  return hi / lo - 1.0 <= TieBand(spread_a, spread_b);
}

std::vector<size_t> ParetoFront(const std::vector<CostPoint>& points) {
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return points[a].cost != points[b].cost ? points[a].cost < points[b].cost
                                            : points[a].error < points[b].error;
  });
  std::vector<size_t> front;
  double best_error = std::numeric_limits<double>::infinity();
  for (size_t i : order) {
    if (!Usable(points[i]) || !(points[i].error < best_error)) continue;
    front.push_back(i);
    best_error = points[i].error;
  }
  return front;
}

std::vector<Cheapest> CheapestPerDecade(const std::vector<CostPoint>& points,
                                        double lowest_decade) {
  double min_error = std::numeric_limits<double>::infinity();
  for (const auto& p : points)
    if (Usable(p) && p.error > 0) min_error = std::min(min_error, p.error);
  std::vector<Cheapest> out;
  if (!std::isfinite(min_error)) return out;
  // The smallest decade the sweep reaches (10^k >= min_error), or lowest_decade if lower.
  const int k_low = std::min(static_cast<int>(std::ceil(std::log10(min_error) - 1e-12)),
                             static_cast<int>(std::round(std::log10(lowest_decade))));
  for (int k = -1; k >= k_low; --k) {
    Cheapest c;
    c.target = std::pow(10.0, k);
    c.short_families = ShortFamilies(points, c.target);
    c.best = CheapestBelow(points, c.target, nullptr);
    if (c.best) {
      const CostPoint& b = points[*c.best];
      const std::string family = FamilyOf(b);
      c.runner_up = CheapestBelow(points, c.target, &family);
      c.verdict = "win";
      if (c.runner_up) {
        const CostPoint& r = points[*c.runner_up];
        c.tie_band = TieBand(b.spread, r.spread);
        if (IsTie(b.cost, b.spread, r.cost, r.spread)) c.verdict = "tie";
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace quadmr
