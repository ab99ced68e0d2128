#pragma once
// The configuration of SPEC 6.2: a TOML table (from a file, then `--set key=value`
// overrides) resolved against the registry into a problem, a partition and an
// integrator.  Studies read their own tables ([eigen], [stability], ...) from
// `table` and derive variants with WithOverrides.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <toml++/toml.h>
#include <vector>

#include "methods/integrator_registry.h"
#include "simulation/problem.h"
#include "core/errors.h"
#include "simulation/limits.h"
#include "simulation/registry.h"

namespace quadmr {

// Readers of one TOML value; each throws InputError naming `field` and what it
// expected (a finite number, a whole number, a string).  The config and the studies'
// own tables read through these, so one value gets one message wherever it sits.
double ReadNumber(const toml::node& n, const std::string& field);
// A whole number in [min, max] (the field's own range, stated in the message).
int ReadInteger(const toml::node& n, const std::string& field, int min = -1000000000,
                int max = 1000000000);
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

// A table of settings a config may hold beside the top level ([eigen], [stability],
// ...): its name and its keys.  The layer that owns those settings (studies/, one
// entry per study in its catalog) passes them down; this layer lists none itself.
struct SettingsTable {
  std::string name;
  std::vector<std::string> keys;
};
using SettingsTables = std::vector<SettingsTable>;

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
  std::map<std::string, std::string> choices;  // [params] keys that take a name (swarm: vehicle)
  Limits limits;  // [limits], defaults when absent
  // The settings tables this config was checked against (kept for WithOverrides);
  // nullopt: any table beside the top level is accepted unchecked.
  std::optional<SettingsTables> settings_tables;
};

// Reads FILE (when given) and applies each "key=value" of `sets`; the value is parsed
// as a TOML value, a bare word as a string; `a.b=v` is `[a] b = v`.
toml::table LoadConfigTable(const std::optional<std::string>& path,
                            const std::vector<std::string>& sets);
void ApplySet(toml::table& table, const std::string& key_equals_value);

// Validates keys and types (unknown key, non-finite number, wrong type, a physically
// meaningless value: InputError naming the field and the constraint) and fills
// defaults from the registry.  Each key of the table must be a top-level key or one
// of `settings_tables` (with one of its keys); without them (a program building its
// own configs), other tables are accepted unchecked: the CLI always passes them.
Config ParseConfig(const Registry& registry, const toml::table& table,
                   std::optional<SettingsTables> settings_tables = std::nullopt);

// TOML text as a table: InputError "config SOURCE:LINE:COLUMN: malformed TOML: ..." on
// a parse error, and on a non-ASCII character outside strings and comments.
toml::table ParseConfigText(const std::string& text, const std::string& source);
// Where the first non-ASCII byte outside comments is (line and column from 1), and
// whether it is inside a string. Exact on valid TOML, where every quote outside strings
// and comments opens a string; on invalid TOML a hint for the message only.
struct NonAsciiAt {
  int line = 0;
  int column = 0;
  bool in_string = false;
  bool operator==(const NonAsciiAt&) const = default;
};
std::optional<NonAsciiAt> FindNonAscii(std::string_view text);

// toml::parse without ever showing toml++ a non-ASCII byte (see config.cc): throws
// toml::parse_error as toml::parse does, and InputError naming `source` for a non-ASCII
// character in a string. Non-ASCII in comments is fine.
toml::table ParseTomlAsciiOnly(const std::string& text, std::string_view source);

// Reads a config file: a regular file (not a FIFO or a device, which could block or
// never end) of at most `max_bytes`; "cannot read" on an I/O error, "malformed TOML"
// with line and column on a parse error.
toml::table ReadConfigFile(const std::string& path, std::uintmax_t max_bytes = 16 << 20);

// A copy of `base` with more --set style overrides applied and re-parsed.
Config WithOverrides(const Registry& registry, const Config& base,
                     const std::vector<std::string>& sets);

// The problem and partition the config describes.
std::unique_ptr<Problem> BuildProblem(const Registry& registry, const Config& config);
Partition ResolvePartition(const Registry& registry, const Config& config);
// The number of identical blocks of the config's model (the swarm's N; 1 for others).
int ModelBlocks(const Registry& registry, const Config& config);

}  // namespace quadmr
