#pragma once
// Runs one study as `quadmr study NAME [--set ...] --quick` does (RunStudy: DIR/NAME/
// with meta.json) into a fresh temp dir, with a registry and config of its own.

#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"
#include "studies/study.h"
#include "test_util.h"

namespace quadmr::testing {

struct StudyRun {
  std::string name;
  TempDir dir;
  Registry registry = Registry::BuiltIn();
  Config config;
  bool ok = false;

  explicit StudyRun(std::string study, const std::vector<std::string>& sets = {}, bool quick = true)
      : name(std::move(study)), config(ParseConfig(registry, LoadConfigTable(std::nullopt, sets))) {
    Progress quiet(/*quiet=*/true);
    ok = RunStudy(Find(name), registry, config, dir.path(), quick, quiet);
  }
  // Path of a file the study wrote.
  std::string file(const std::string& file_name) const {
    return (dir.path() / name / file_name).string();
  }

  static const StudyInfo& Find(const std::string& study) {
    for (const auto& s : StudyCatalog())
      if (s.name == study) return s;
    throw std::logic_error("no study " + study);
  }
};

// The message of the InputError that `study` throws on a config of `sets` alone;
// empty when it throws none.
inline std::string StudyInputError(void (*study)(StudyContext&),
                                   const std::vector<std::string>& sets) {
  Registry registry = Registry::BuiltIn();
  TempDir dir;
  Progress quiet(/*quiet=*/true);
  try {
    const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
    StudyContext ctx{registry, config, dir.path(), dir.path(), /*quick=*/true, quiet};
    study(ctx);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

}  // namespace quadmr::testing
