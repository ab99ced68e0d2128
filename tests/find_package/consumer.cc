// Registers a partition from user code and integrates the quadrotor with it.
#include <iostream>

#include "simulation/problem.h"
#include "simulation/config.h"
#include "simulation/registry.h"

int main() {
  quadmr::Registry registry = quadmr::Registry::BuiltIn();
  registry.AddPartition("quadrotor", "velocities", {"vx", "vy", "vz"});
  const quadmr::Config config = quadmr::ParseConfig(registry, toml::table{});
  const auto problem = quadmr::BuildProblem(registry, config);
  quadmr::IntegratorOptions options;
  options.name = "mr-euler-forward";
  options.H = 0.01;
  options.m = 4;
  const auto result =
      problem->Simulate(options, registry.partition("quadrotor", "velocities"), 0.01);
  if (!result.status.ok || result.stats.rhs_components_fast != 3 * 4 * 500) return 1;
  std::cout << "consumer ok: x(5) = " << result.y(result.y.rows() - 1, 0) << "\n";
  return 0;
}
