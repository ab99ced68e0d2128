#pragma once
// Work-precision summaries: the Pareto front of (cost, error) points and the cheapest
// method at each accuracy.

#include <optional>
#include <string>
#include <vector>

namespace quadmr {

struct CostPoint {
  std::string method;  // points of one method compete only with other methods
  double cost = 0;
  double error = 0;
};

// Indices of the points no other point beats in both cost and error (lower is better
// in both), by increasing cost.  Points with a non-finite cost or error are ignored.
std::vector<size_t> ParetoFront(const std::vector<CostPoint>& points);

// The cheapest point with error <= target and the cheapest point of another method
// with error <= target (the runner-up), when there are any.
struct Cheapest {
  double target = 0;
  size_t best = 0;
  std::optional<size_t> runner_up;
};
// One entry per decade target 10^k, from 10^k_max down to the smallest error reached;
// k_max = 0 (error 1, i.e. 100 % of the state's scale) unless no point reaches it.
std::vector<Cheapest> CheapestPerDecade(const std::vector<CostPoint>& points);

}  // namespace quadmr
