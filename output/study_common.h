#pragma once
// What the studies share among themselves: progress on stderr, a study's settings
// table, the partitions a study covers.  The output layer's CSV and provenance are
// included for every study (the evaluation layer's metrics, references and timing
// sit beside this layer, not below it: a study includes them itself).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "output/csv.h"
#include "output/provenance.h"
#include "simulation/config.h"
#include "simulation/problem.h"

namespace quadmr {

// Progress lines on stderr: one per stage; a bar that redraws when stderr is a
// terminal.
class Progress {
 public:
  explicit Progress(bool quiet = false);
  void Stage(const std::string& study, const std::string& what);
  // done of total within the current stage.
  void Tick(std::int64_t done, std::int64_t total);
  // "done in X s", or "failed after X s" when the study failed (meta.json says why).
  void Done(const std::string& study, double seconds, bool ok = true);

 private:
  bool quiet_;
  bool tty_;
  std::string study_;
};

// The settings table of a study ([eigen], [stability], ...; SPEC 6.2), read with
// defaults.  Every key of the table must be one of `valid`, else InputError listing
// them; a value of the wrong type is an InputError naming "study.key".  resolved()
// holds every value used (given or default), for meta.json.  It reads config.table in
// place: the Config must outlive it.
class StudySettings {
 public:
  StudySettings(const Config& config, std::string study, std::vector<std::string> valid);
  bool Has(const std::string& key) const;
  double Number(const std::string& key, double fallback);
  // Whole numbers in [min, max], the range the message states (issue 26: seeds, m and
  // N are not "[-1e9, 1e9]").
  int Integer(const std::string& key, int fallback, int min = -1000000000, int max = 1000000000);
  // An array of numbers (a single number is a one-element list).
  std::vector<double> Numbers(const std::string& key, std::vector<double> fallback);
  std::vector<int> Integers(const std::string& key, std::vector<int> fallback,
                            int min = -1000000000, int max = 1000000000);
  std::string String(const std::string& key, std::string fallback);
  // An array of strings (a single string is a one-element list).
  std::vector<std::string> Strings(const std::string& key, std::vector<std::string> fallback);
  const nlohmann::json& resolved() const { return resolved_; }

 private:
  const toml::node* Find(const std::string& key) const;
  std::string Field(const std::string& key) const { return study_ + "." + key; }
  const toml::table* table_ = nullptr;
  std::string study_;
  nlohmann::json resolved_ = nlohmann::json::object();
};

// Linearisation times must be times of the run (issue 26: eigen.times = [-1] or [99]
// were accepted): InputError naming `field` and the span otherwise.
void RequireTimesInSpan(const std::vector<double>& times, const Problem& problem,
                        const std::string& field);

// The partitions a study covers: every one registered for the config's model (sorted
// by name, `none` included), plus the config's own list of fast states as `custom`.
// `suggested` (the eigen study's, when given) sits among them in name order.
std::vector<Partition> StudyPartitions(const Registry& registry, const Config& config,
                                       const std::optional<Partition>& suggested = std::nullopt);

}  // namespace quadmr
