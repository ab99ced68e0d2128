#include "studies/runs/pareto.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace quadmr {

namespace {
bool Usable(const CostPoint& p) { return std::isfinite(p.cost) && std::isfinite(p.error); }

// Cheapest usable point with error <= target whose method is not `exclude`.
std::optional<size_t> CheapestBelow(const std::vector<CostPoint>& points, double target,
                                    const std::string* exclude) {
  std::optional<size_t> best;
  for (size_t i = 0; i < points.size(); ++i) {
    const CostPoint& p = points[i];
    if (!Usable(p) || p.error > target || (exclude && p.method == *exclude)) continue;
    if (!best || p.cost < points[*best].cost) best = i;
  }
  return best;
}
}  // namespace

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

std::vector<Cheapest> CheapestPerDecade(const std::vector<CostPoint>& points) {
  double min_error = std::numeric_limits<double>::infinity();
  for (const auto& p : points)
    if (Usable(p) && p.error > 0) min_error = std::min(min_error, p.error);
  std::vector<Cheapest> out;
  if (!std::isfinite(min_error)) return out;
  const int k_min = static_cast<int>(std::floor(std::log10(min_error)));
  for (int k = std::max(0, k_min); k >= k_min; --k) {
    const double target = std::pow(10.0, k);
    const auto best = CheapestBelow(points, target, nullptr);
    if (!best) continue;
    out.push_back({target, *best, CheapestBelow(points, target, &points[*best].method)});
  }
  return out;
}

}  // namespace quadmr
