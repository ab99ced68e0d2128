#include "output/study_common.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fmt/format.h>
#include <iostream>
#include <numeric>

#include "core/errors.h"
#include "parallel/ranks.h"

namespace quadmr {

// Under mpirun only rank 0 reports progress.
Progress::Progress(bool quiet) : quiet_(quiet || !parallel::IsRoot()), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::Stage(const std::string& study, const std::string& what) {
  study_ = study;
  if (quiet_) return;
  std::cerr << (tty_ ? "\r\033[K" : "") << "[" << study << "] " << what << std::endl;
}

void Progress::Tick(std::int64_t done, std::int64_t total) {
  if (quiet_ || !tty_ || total <= 0) return;
  const int width = 30;
  const int filled = static_cast<int>(width * done / total);
  std::cerr << "\r[" << study_ << "] [" << std::string(filled, '#')
            << std::string(width - filled, '.') << "] " << done << "/" << total << std::flush;
  if (done >= total) std::cerr << "\r\033[K" << std::flush;
}

void Progress::Done(const std::string& study, double seconds, bool ok) {
  if (quiet_) return;
  std::cerr << (tty_ ? "\r\033[K" : "")
            << fmt::format("[{}] {} {:.1f} s", study, ok ? "done in" : "failed after", seconds)
            << std::endl;
}

StudySettings::StudySettings(const Config& config, std::string study,
                             std::vector<std::string> valid)
    : study_(std::move(study)) {
  const toml::node* node = config.table.get(study_);
  if (!node) return;
  table_ = node->as_table();
  if (!table_) throw InputError(fmt::format("{}: expected a table of settings", study_));
  std::sort(valid.begin(), valid.end());
  for (const auto& [key, _] : *table_) {
    const std::string k(key.str());
    if (std::find(valid.begin(), valid.end(), k) == valid.end())
      ThrowUnknownChoice(study_ + " key", k, valid);
  }
}

const toml::node* StudySettings::Find(const std::string& key) const {
  return table_ ? table_->get(key) : nullptr;
}

namespace {
// A list a study sweeps: a value given twice would run (and write) the same case twice
// (issue 26: stability.m = [2, 2], crossover.methods).
template <class T>
void RequireNoDuplicates(const std::vector<T>& values, const std::string& field) {
  for (size_t i = 0; i < values.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (values[i] == values[j])
        throw InputError(fmt::format("{}: {} listed twice", field, EchoValue(fmt::format("{}", values[i]))));
}
}  // namespace

void RequireTimesInSpan(const std::vector<double>& times, const Problem& problem,
                        const std::string& field) {
  for (double t : times)
    if (!(t >= problem.t0() && t <= problem.t_final()))
      throw InputError(fmt::format("{}: {} lies outside the run [t0, t_final] = [{}, {}]", field,
                                   t, problem.t0(), problem.t_final()));
}

bool StudySettings::Has(const std::string& key) const { return Find(key) != nullptr; }

// The values come through the config's readers (models/config.h), so a study key gets
// the same messages as a config key ("table2.runs: must be a whole number (got 2.5)").
double StudySettings::Number(const std::string& key, double fallback) {
  const toml::node* n = Find(key);
  const double v = n ? ReadNumber(*n, Field(key)) : fallback;
  resolved_[key] = v;
  return v;
}

int StudySettings::Integer(const std::string& key, int fallback, int min, int max) {
  const toml::node* n = Find(key);
  const int v = n ? ReadInteger(*n, Field(key), min, max) : fallback;
  resolved_[key] = v;
  return v;
}

std::vector<double> StudySettings::Numbers(const std::string& key, std::vector<double> fallback) {
  const toml::node* n = Find(key);
  std::vector<double> v = n ? ReadOneOrMany(*n, Field(key), ReadNumber) : std::move(fallback);
  if (n) RequireNoDuplicates(v, Field(key));
  resolved_[key] = v;
  return v;
}

std::vector<int> StudySettings::Integers(const std::string& key, std::vector<int> fallback,
                                         int min, int max) {
  const toml::node* n = Find(key);
  const auto read = [min, max](const toml::node& item, const std::string& field) {
    return ReadInteger(item, field, min, max);
  };
  std::vector<int> v = n ? ReadOneOrMany(*n, Field(key), read) : std::move(fallback);
  if (n) RequireNoDuplicates(v, Field(key));
  resolved_[key] = v;
  return v;
}

std::string StudySettings::String(const std::string& key, std::string fallback) {
  const toml::node* n = Find(key);
  std::string v = n ? ReadString(*n, Field(key)) : std::move(fallback);
  resolved_[key] = v;
  return v;
}

std::vector<std::string> StudySettings::Strings(const std::string& key,
                                                std::vector<std::string> fallback) {
  const toml::node* n = Find(key);
  std::vector<std::string> v = n ? ReadOneOrMany(*n, Field(key), ReadString) : std::move(fallback);
  if (n) RequireNoDuplicates(v, Field(key));
  resolved_[key] = v;
  return v;
}

std::vector<Partition> StudyPartitions(const Registry& registry, const Config& config,
                                       const std::optional<Partition>& suggested) {
  std::vector<Partition> out;
  for (const auto& name : registry.partition_names(config.model))
    if (!suggested || name != suggested->name) out.push_back(registry.partition(config.model, name));
  if (suggested) {
    const auto at = std::find_if(out.begin(), out.end(),
                                 [&](const Partition& p) { return p.name > suggested->name; });
    out.insert(at, *suggested);
  }
  if (config.partition_is_list) out.push_back(ResolvePartition(registry, config));
  return out;
}

}  // namespace quadmr
