#include "simulation/additive_splits.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "simulation/config.h"
#include "simulation/problem.h"

namespace quadmr {

std::vector<std::string> CheckAdditiveSplits(const Registry& registry, const std::string& model) {
  const ModelInfo& info = registry.model(model);
  std::vector<std::string> failures;
  std::vector<std::string> listed;
  for (const auto& [name, _] : info.splits) listed.push_back(name);
  std::sort(listed.begin(), listed.end());
  for (const auto& scenario : info.scenarios) {
    const Config config = ParseConfig(
        registry, LoadConfigTable(std::nullopt, {"model=" + model, "scenario=" + scenario.name}));
    const auto problem = BuildProblem(registry, config);
    std::vector<std::string> built = problem->additive_split_names();
    std::sort(built.begin(), built.end());
    if (built != listed)
      failures.push_back(fmt::format(
          "{} (scenario {}): the system's additive splits [{}] are not the entry's [{}]", model,
          scenario.name, fmt::join(built, ", "), fmt::join(listed, ", ")));
    Eigen::VectorXd off = problem->initial_state();
    for (Eigen::Index i = 0; i < off.size(); ++i)
      off[i] += 0.05 * std::sin(1.7 * static_cast<double>(i) + 0.3);
    const double t0 = problem->t0(), t_mid = 0.5 * (problem->t0() + problem->t_final());
    const std::pair<double, Eigen::VectorXd> points[] = {
        {t0, problem->initial_state()}, {t0, off}, {t_mid, off}};
    for (const auto& name : built)
      for (const auto& [t, y] : points) {
        const std::string why = problem->CheckSplitAt(name, t, y);
        if (!why.empty())
          failures.push_back(fmt::format("{} (scenario {}): {}", model, scenario.name, why));
      }
  }
  return failures;
}

}  // namespace quadmr
