#pragma once
// The configuration of SPEC 6.2: a TOML table (from a file, then `--set key=value`
// overrides) resolved against the registry into a problem, a partition and an
// integrator.  Studies read their own tables ([eigen], [stability], ...) from
// `table` and derive variants with WithOverrides.

#include <memory>
#include <optional>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "methods/integrator_registry.h"
#include "simulation/problem.h"
#include "core/errors.h"
#include "simulation/registry.h"

namespace quadmr {

// Readers of one TOML value; each throws InputError naming `field` and what it
// expected (a finite number, a whole number, a string).  The config and the studies'
// own tables read through these, so one value gets one message wherever it sits.
double ReadNumber(const toml::node& n, const std::string& field);
int ReadInteger(const toml::node& n, const std::string& field);
std::string ReadString(const toml::node& n, const std::string& field);

// A value that may be one item or an array of them, each read with `read(node, field)`;
// an empty array is an error.
template <class Read>
auto ReadOneOrMany(const toml::node& n, const std::string& field, Read read) {
  std::vector<decltype(read(n, field))> out;
  if (const auto* arr = n.as_array()) {
    for (const auto& item : *arr) out.push_back(read(item, field));
  } else {
    out.push_back(read(n, field));
  }
  if (out.empty()) throw InputError(field + ": must not be empty");
  return out;
}

// Names of the study tables a config may hold (also `quadmr study` names).
const std::vector<std::string>& StudyTableNames();

struct Config {
  toml::table table;  // everything as given (file + --set)
  std::string model;
  std::string airframe;
  std::string scenario;
  std::string partition_name;               // registry name, or "custom"
  std::vector<std::string> partition_states;  // set when the config lists fast states
  bool partition_is_list = false;
  std::optional<double> t_final, output_dt;
  IntegratorOptions integrator;
  std::map<std::string, double> params, controller, initial, reference;
};

// Reads FILE (when given) and applies each "key=value" of `sets`; the value is parsed
// as a TOML value, a bare word as a string; `a.b=v` is `[a] b = v`.
toml::table LoadConfigTable(const std::optional<std::string>& path,
                            const std::vector<std::string>& sets);
void ApplySet(toml::table& table, const std::string& key_equals_value);

// Validates keys and types (unknown key, non-finite number, wrong type: InputError
// naming the field) and fills defaults from the registry.
Config ParseConfig(const Registry& registry, const toml::table& table);

// A copy of `base` with more --set style overrides applied and re-parsed.
Config WithOverrides(const Registry& registry, const Config& base,
                     const std::vector<std::string>& sets);

// The problem and partition the config describes.
std::unique_ptr<Problem> BuildProblem(const Registry& registry, const Config& config);
Partition ResolvePartition(const Registry& registry, const Config& config);

}  // namespace quadmr
