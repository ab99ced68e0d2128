#include "comparison/pareto.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

namespace quadmr {

namespace {
bool Usable(const CostPoint& p) { return std::isfinite(p.cost) && std::isfinite(p.error); }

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

}  // namespace quadmr
