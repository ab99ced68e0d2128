#pragma once
// `quadmr study NAME`: each study is a function of a StudyContext that writes
// DIR/NAME/ as tidy CSV plus meta.json (SPEC 4, 6.3).  The list of studies is in
// catalog.cc (sorted by run order for `study all`).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "simulation/config.h"
#include "simulation/registry.h"
#include "output/study_common.h"

namespace quadmr {

struct StudyContext {
  const Registry& registry;  // never changed by a study (issue 11)
  const Config& config;      // base configuration (file + --set)
  std::filesystem::path out_dir;  // DIR/NAME, created before the study runs
  // DIR: where a study finds what others wrote (the eigen study's suggested.json).
  std::filesystem::path results_dir;
  bool quick = false;        // shorter sweeps and fewer repetitions, same code path
  Progress& progress;
  // Check only (SPEC 6.5: every input checked before any work starts): the study
  // reads and checks every setting it takes, its work bounded by config.limits, and
  // returns there, before any work and before writing anything.
  bool check_only = false;
  // With check_only: a part the study would skip past config.limits (with a note, as
  // stability's mr-euler part on a large model) refuses instead, so that the bound the
  // part would need is measured (the main job's budget test, tests/main_job_budget_test.cc).
  bool refuse_skipped_parts = false;
  // Extra entries for meta.json (the study's resolved settings, counts, notes).
  nlohmann::json meta = nlohmann::json::object();
};

struct StudyInfo {
  std::string name;
  std::string description;
  std::vector<std::string> settings;  // the keys of its [name] table (SPEC 6.2)
  std::function<void(StudyContext&)> run;  // honours StudyContext::check_only
};

// In the order `study all` runs them (eigen first: it writes suggested.json, which the
// later studies read from the results folder).
const std::vector<StudyInfo>& StudyCatalog();
std::vector<std::string> StudyNames();

// Every study's settings table, for ParseConfig: the config layer checks their keys
// and knows no study itself.
SettingsTables StudySettingsTables();
// ParseConfig with the studies' tables: what the CLI and the studies' tests parse.
Config ParseStudyConfig(const Registry& registry, const toml::table& table);

// Checks, before any work, every input the run of `todo` reads: the top level, the
// integrator (built on the config's problem and partition), the output grid and its
// limits, and the settings of each study to run and of every study whose table the
// config holds (SPEC 6.5).  InputError on the first bad one.
void CheckStudyInputs(const Registry& registry, const Config& config,
                      const std::vector<const StudyInfo*>& todo, bool quick);

// Runs one study: removes a previous DIR/NAME/meta.json, runs it, writes meta.json
// last (also when the study throws, with the error recorded, and on SIGINT/SIGTERM
// through InterruptStudyInProgress).  Returns false on failure; an InputError
// (bad input found only while running) is rethrown after meta.json records it.
bool RunStudy(const StudyInfo& study, const Registry& registry, const Config& config,
              const std::filesystem::path& results_dir, bool quick, Progress& progress);

// The settings' `partition` key when given (a registered name), else the config's
// partition.
// `suggested` is the eigen study's, read from the results folder (computed here when
// the eigen study did not run there).
Partition StudyPartition(const StudyContext& ctx, const std::optional<std::string>& name);

// For the signal path: writes meta.json of the study in progress (if any) with
// "status": "interrupted" and the signal, and holds every later meta.json back (the
// process ends right after).  Safe to call from a thread other than the study's.
void InterruptStudyInProgress(int signal_number) noexcept;

}  // namespace quadmr
