// libFuzzer target on the config path of `quadmr simulate` (SPEC 6.5): the input
// parsed as TOML through ParseConfigText (as the CLI reads a file), ApplySet of its
// `#set KEY=VALUE` lines (TOML comments, so one input holds a config and its --set
// overrides), ParseConfig, BuildProblem, the partition, the integrator set up, the
// limits and the output grid; the integration itself does not run.  Only the
// project's InputError counts as an answer: anything else escaping, a crash, a leak
// or undefined behaviour is a finding.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "simulation/config.h"
#include "simulation/limits.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace {

// The `#set KEY=VALUE` lines of the input, in order.
std::vector<std::string> SetLines(const std::string& text) {
  std::vector<std::string> sets;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("#set ", 0) == 0) sets.push_back(line.substr(5));
  return sets;
}

void CheckConfig(const quadmr::Registry& registry, const std::string& text) {
  toml::table table = quadmr::ParseConfigText(text, "fuzz.toml");
  for (const auto& s : SetLines(text)) quadmr::ApplySet(table, s);
  const quadmr::Config config = quadmr::ParseConfig(registry, table);
  const auto problem = quadmr::BuildProblem(registry, config);
  const quadmr::Partition partition = quadmr::ResolvePartition(registry, config);
  const double span = problem->t_final() - problem->t0();
  quadmr::RequireGridRows(config.limits, span, problem->output_dt(), problem->dim() + 1);
  const auto run = problem->Prepare(config.integrator, partition);
  quadmr::RequireRunSteps(config.limits, span, run->macro_step(), config.integrator);
  problem->Grid(problem->output_dt(), run->macro_step());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const quadmr::Registry registry = quadmr::Registry::BuiltIn();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    CheckConfig(registry, text);
  } catch (const quadmr::InputError&) {
  }
  return 0;
}
