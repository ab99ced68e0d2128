#include "studies/commands.h"

#include "core/errors.h"
#include "output/result_file.h"
#include "simulation/limits.h"

namespace quadmr {

SimulationSetup SetUpSimulation(const Registry& registry, const Config& config, bool prepare) {
  // Study tables in the config are checked too (SPEC 6.5), though no study runs.
  CheckStudyInputs(registry, config, {}, /*quick=*/false);
  SimulationSetup s;
  s.problem = BuildProblem(registry, config);
  s.partition = ResolvePartition(registry, config);
  if (!prepare) return s;
  const double span = s.problem->t_final() - s.problem->t0();
  RequireGridRows(config.limits, span, s.problem->output_dt(), s.problem->dim() + 1);
  s.run = s.problem->Prepare(config.integrator, s.partition);
  RequireRunSteps(config.limits, span, s.run->macro_step(), config.integrator,
                  ModelBlocks(registry, config));
  s.grid = s.problem->Grid(s.problem->output_dt(), s.run->macro_step());
  return s;
}

std::vector<const StudyInfo*> StudiesNamed(const std::string& name) {
  std::vector<const StudyInfo*> todo;
  for (const auto& s : StudyCatalog())
    if (name == "all" || s.name == name) todo.push_back(&s);
  if (todo.empty()) {
    auto valid = StudyNames();
    valid.push_back("all");
    ThrowUnknownChoice("study", name, valid);
  }
  return todo;
}

std::vector<std::string> RunStudies(const Registry& registry, const Config& config,
                                    const std::vector<const StudyInfo*>& todo,
                                    const std::filesystem::path& results_dir, bool quick,
                                    Progress& progress) {
  CheckStudyInputs(registry, config, todo, quick);
  // One run per results folder (issue 26): a second one is refused before it writes.
  const ResultsDirectoryLock lock = LockResultsDirectory(results_dir);
  std::vector<std::string> failed;
  for (const StudyInfo* s : todo)
    if (!RunStudy(*s, registry, config, results_dir, quick, progress)) failed.push_back(s->name);
  return failed;
}

}  // namespace quadmr
