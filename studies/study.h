#pragma once
// `quadmr study NAME`: each study is a function of a StudyContext that writes
// DIR/NAME/ as tidy CSV plus meta.json (SPEC 4, 6.3).  The list of studies is in
// catalog.cc (sorted by run order for `study all`).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "simulation/config.h"
#include "simulation/registry.h"
#include "studies/study_common.h"

namespace quadmr {

struct StudyContext {
  const Registry& registry;  // never changed by a study (issue 11)
  const Config& config;      // base configuration (file + --set)
  std::filesystem::path out_dir;  // DIR/NAME, created before the study runs
  // DIR: where a study finds what others wrote (the eigen study's suggested.json).
  std::filesystem::path results_dir;
  bool quick = false;        // shorter sweeps and fewer repetitions, same code path
  Progress& progress;
  // Extra entries for meta.json (the study's resolved settings, counts, notes).
  nlohmann::json meta = nlohmann::json::object();
};

struct StudyInfo {
  std::string name;
  std::string description;
  std::function<void(StudyContext&)> run;
};

// In the order `study all` runs them (eigen first: it writes suggested.json, which the
// later studies read from the results folder).
const std::vector<StudyInfo>& StudyCatalog();
std::vector<std::string> StudyNames();

// Runs one study: creates DIR/NAME, runs it, writes meta.json (also when the study
// throws, with the error recorded), returns false on failure.
bool RunStudy(const StudyInfo& study, const Registry& registry, const Config& config,
              const std::filesystem::path& results_dir, bool quick, Progress& progress);

}  // namespace quadmr
