#include "studies/runs/table2_rule.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "core/errors.h"

namespace quadmr {

void RequireTable2Set(const std::string& field, const std::vector<double>& H_set,
                      const Problem& problem) {
  if (H_set.empty()) throw InputError(field + ": must not be empty");
  for (double H : H_set) {
    RequireSampleable(field, H, problem);
    RequireSampleable(field + " (H/2 of the four cases)", 0.5 * H, problem);
  }
}

SearchResult SearchLargestH(const Problem& problem, const Partition& partition,
                            const std::string& strategy, const std::string& set_name,
                            const std::vector<double>& H_set, int m, double threshold,
                            const References& refs) {
  const std::string integrator = StrategyIntegrator("strategy", strategy);
  SearchResult result;
  for (double H : H_set) {
    const RunResult run = problem.Simulate(MultirateOptions(integrator, H, m), partition, H);
    SearchPoint p;
    p.strategy = StrategyShortName(integrator);
    p.set = set_name;
    p.H = H;
    p.m = m;
    p.e_pos = PositionErrorOrInf(run, refs.Paper(H));
    p.e_pos_exact = refs.has_exact() ? PositionErrorOrInf(run, refs.Exact(H))
                                     : std::numeric_limits<double>::quiet_NaN();
    p.status = run.status.ok ? "ok" : "failed";
    p.reason = run.status.ok ? "" : run.status.Describe(problem.state_names());
    result.points.push_back(std::move(p));
  }
  // The rule: the largest H whose run succeeded with e_pos < threshold (a failed run has
  // e_pos = inf and never qualifies).
  SearchPoint* best = nullptr;
  for (auto& p : result.points)
    if (p.status == "ok" && p.e_pos < threshold && (!best || p.H > best->H)) best = &p;
  result.met_threshold = best != nullptr;
  if (!best) {
    best = &*std::min_element(result.points.begin(), result.points.end(),
                              [](const auto& a, const auto& b) { return a.H < b.H; });
    best->reason += fmt::format("{}no H of the set has e_pos < {}; the smallest is used",
                                best->reason.empty() ? "" : "; ", threshold);
  }
  best->chosen = true;
  result.chosen_H = best->H;
  return result;
}

}  // namespace quadmr
