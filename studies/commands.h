#pragma once
// What the `simulate` and `study` commands do around their work, shared by the CLI
// (cli/main.cc) and the Python module (python/): the same checks in the same order,
// so that a setting gets the same message from both (SPEC 6.5, 6.6).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "methods/integrate.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "studies/study.h"

namespace quadmr {

struct SimulationSetup {
  std::unique_ptr<Problem> problem;
  Partition partition;
  std::unique_ptr<PreparedRun> run;  // null when not prepared
  OutputGrid grid;
};

// simulate's checks of `config` (the top level, the integrator, every study table the
// config holds: SPEC 6.5), then its problem and partition; with `prepare`, also the
// output rows bounded, the integrator prepared (its options validated), its steps
// bounded and the output grid made.  InputError on the first bad input, before any
// work.  (The CLI prepares nothing itself when the swarm runs distributed.)
SimulationSetup SetUpSimulation(const Registry& registry, const Config& config,
                                bool prepare = true);

// The studies `name` selects: one, or all in run order ("all"); InputError listing the
// valid names otherwise.
std::vector<const StudyInfo*> StudiesNamed(const std::string& name);

// Checks every input of `todo` (CheckStudyInputs), then runs each study into
// results_dir as `quadmr study` does; returns the names of the studies that failed.
std::vector<std::string> RunStudies(const Registry& registry, const Config& config,
                                    const std::vector<const StudyInfo*>& todo,
                                    const std::filesystem::path& results_dir, bool quick,
                                    Progress& progress);

}  // namespace quadmr
