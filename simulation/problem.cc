#include "simulation/problem.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/errors.h"

namespace quadmr {

void CheckSystemDimension(const ProblemSpec& spec, int fixed_dim, int system_dim) {
  const auto n = static_cast<int>(spec.state_names.size());
  const std::string names = fmt::format("{} state names ({})", n, fmt::join(spec.state_names, ", "));
  if (system_dim < 0)
    throw InputError(fmt::format("models.{}.build: the factory passed no system", spec.model));
  if (fixed_dim != kDynamic && fixed_dim != n)
    throw InputError(fmt::format("models.{}.state_names: {}, but the factory builds "
                                 "TypedProblem<{}>", spec.model, names, fixed_dim));
  if (system_dim != n)
    throw InputError(fmt::format("models.{}.state_names: {}, but the factory's system has "
                                 "dim() = {}", spec.model, names, system_dim));
  if (spec.y0.size() != n)
    throw InputError(fmt::format("models.{}.default_initial: {} values for {}", spec.model,
                                 spec.y0.size(), names));
}

RunResult Problem::Simulate(const IntegratorOptions& options, const Partition& partition,
                            double output_dt) const {
  auto run = Prepare(options, partition);
  return run->Run(Grid(output_dt, run->macro_step()), /*record=*/true);
}

}  // namespace quadmr
