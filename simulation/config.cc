#include "simulation/config.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <sstream>

#include "core/errors.h"

namespace quadmr {

const std::vector<std::string>& StudyTableNames() {
  static const std::vector<std::string> names = {
      "control", "eigen", "stability", "speedup", "table2", "work-precision", "worst-variable"};
  return names;
}

namespace {
std::string TypeName(const toml::node& n) {
  std::ostringstream os;
  os << n.type();
  return os.str();
}
}  // namespace

double ReadNumber(const toml::node& n, const std::string& field) {
  std::optional<double> v;
  if (n.is_floating_point()) v = n.as_floating_point()->get();
  else if (n.is_integer()) v = static_cast<double>(n.as_integer()->get());
  if (!v) throw InputError(fmt::format("{}: expected a number (got {})", field, TypeName(n)));
  if (!std::isfinite(*v)) throw InputError(fmt::format("{}: must be a finite number (got {})", field, *v));
  return *v;
}

int ReadInteger(const toml::node& n, const std::string& field) {
  const double v = ReadNumber(n, field);
  if (v != std::round(v) || std::abs(v) > 1e9)
    throw InputError(fmt::format("{}: must be a whole number (got {})", field, v));
  return static_cast<int>(v);
}

std::string ReadString(const toml::node& n, const std::string& field) {
  if (!n.is_string()) throw InputError(fmt::format("{}: expected a string (got {})", field, TypeName(n)));
  return n.as_string()->get();
}

namespace {

const std::vector<std::string> kTopLevelKeys = {
    "airframe", "controller", "initial", "integrator", "model", "output_dt",
    "params",   "partition",  "reference", "scenario", "t_final"};
const std::vector<std::string> kIntegratorKeys = {
    "atol", "coupling", "h", "H", "inner_table", "linear_solver", "m", "method", "name",
    "rtol", "table"};
const std::vector<std::string> kReferenceKeys = {"psi", "x", "y", "z"};

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::vector<std::string> Keys(const NamedValues& values) {
  std::vector<std::string> k;
  for (const auto& [name, _] : values) k.push_back(name);
  return k;
}

const toml::table& ReadTable(const toml::node& n, const std::string& field) {
  if (!n.is_table()) throw InputError(fmt::format("{}: expected a table (got {})", field, TypeName(n)));
  return *n.as_table();
}

// A [section] of name = number entries whose names must be in `valid`.
std::map<std::string, double> ReadNumberTable(const toml::table& root, const std::string& section,
                                              const std::vector<std::string>& valid) {
  std::map<std::string, double> out;
  const toml::node* node = root.get(section);
  if (!node) return out;
  for (const auto& [key, value] : ReadTable(*node, section)) {
    const std::string k(key.str());
    if (!Contains(valid, k)) {
      if (valid.empty())
        throw InputError(fmt::format("{}: this model has no {} (got key '{}')", section, section, k));
      ThrowUnknownChoice(section, k, valid);
    }
    out[k] = ReadNumber(value, section + "." + k);
  }
  return out;
}

IntegratorOptions ReadIntegrator(const toml::table& root) {
  IntegratorOptions o;
  const toml::node* node = root.get("integrator");
  if (!node) return o;
  for (const auto& [key, value] : ReadTable(*node, "integrator")) {
    const std::string k(key.str());
    const std::string field = "integrator." + k;
    if (k == "name") o.name = ReadString(value, field);
    else if (k == "h") o.h = ReadNumber(value, field);
    else if (k == "H") o.H = ReadNumber(value, field);
    else if (k == "m") o.m = ReadInteger(value, field);
    else if (k == "rtol") o.rtol = ReadNumber(value, field);
    else if (k == "atol") o.atol = ReadNumber(value, field);
    else if (k == "table") o.table = ReadString(value, field);
    else if (k == "coupling") o.coupling = ReadString(value, field);
    else if (k == "inner_table") o.inner_table = ReadString(value, field);
    else if (k == "linear_solver") o.linear_solver = ReadString(value, field);
    else if (k == "method") o.method = ReadString(value, field);
    else ThrowUnknownChoice("integrator", k, kIntegratorKeys);
  }
  FindIntegrator(o.name);  // unknown name: error listing the valid ones
  return o;
}

// Parses VALUE of --set as a TOML value; a bare word is a string, and a bracketed
// list of bare words an array of strings (so `--set partition=[vx,q]` works).
toml::node_view<toml::node> ParseSetValue(toml::table& holder, const std::string& value) {
  try {
    holder = toml::parse("v = " + value);
    return holder["v"];
  } catch (const toml::parse_error&) {
  }
  holder = toml::table{};
  std::string trimmed = value;
  if (trimmed.size() >= 2 && trimmed.front() == '[' && trimmed.back() == ']') {
    toml::array arr;
    std::stringstream ss(trimmed.substr(1, trimmed.size() - 2));
    std::string item;
    while (std::getline(ss, item, ',')) {
      item.erase(0, item.find_first_not_of(" \t\"'"));
      item.erase(item.find_last_not_of(" \t\"'") + 1);
      if (!item.empty()) arr.push_back(item);
    }
    holder.insert("v", std::move(arr));
  } else {
    holder.insert("v", value);
  }
  return holder["v"];
}

}  // namespace

void ApplySet(toml::table& table, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set: expected KEY=VALUE (got '" + kv + "')");
  std::string key = kv.substr(0, eq);
  key.erase(key.find_last_not_of(" \t") + 1);
  std::string value = kv.substr(eq + 1);
  value.erase(0, value.find_first_not_of(" \t"));
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw InputError("--set: empty component in key '" + key + "'");
    parts.push_back(part);
  }
  toml::table* t = &table;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table())
      throw InputError("--set " + key + ": '" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  toml::table holder;
  auto v = ParseSetValue(holder, value);
  t->insert_or_assign(parts.back(), *v.node());
}

toml::table LoadConfigTable(const std::optional<std::string>& path,
                            const std::vector<std::string>& sets) {
  toml::table table;
  if (path) {
    try {
      table = toml::parse_file(*path);
    } catch (const toml::parse_error& e) {
      const auto& src = e.source();
      throw InputError(fmt::format("config {}:{}:{}: malformed TOML: {}", *path, src.begin.line,
                                   src.begin.column, e.description()));
    }
  }
  for (const auto& s : sets) ApplySet(table, s);
  return table;
}

Config ParseConfig(const Registry& registry, const toml::table& table) {
  Config c;
  c.table = table;
  for (const auto& [key, _] : table) {
    const std::string k(key.str());
    if (!Contains(kTopLevelKeys, k) && !Contains(StudyTableNames(), k)) {
      std::vector<std::string> valid = kTopLevelKeys;
      valid.insert(valid.end(), StudyTableNames().begin(), StudyTableNames().end());
      std::sort(valid.begin(), valid.end());
      ThrowUnknownChoice("config key", k, valid);
    }
  }
  auto str = [&](const char* key, std::string fallback) {
    const toml::node* n = table.get(key);
    return n ? ReadString(*n, key) : fallback;
  };
  c.model = str("model", "quadrotor");
  const ModelInfo& info = registry.model(c.model);
  c.airframe = str("airframe", info.uses_airframe ? "bebop2" : "");
  if (info.uses_airframe) registry.airframe(c.airframe);
  else if (table.get("airframe"))
    throw InputError("airframe: model '" + c.model + "' has no airframes");
  c.scenario = str("scenario", info.default_scenario);
  registry.scenario(c.model, c.scenario);

  if (const toml::node* p = table.get("partition")) {
    if (p->is_string()) {
      c.partition_name = p->as_string()->get();
      registry.partition(c.model, c.partition_name);
    } else if (p->is_array()) {
      c.partition_is_list = true;
      c.partition_name = "custom";
      for (const auto& item : *p->as_array())
        c.partition_states.push_back(ReadString(item, "partition[]"));
      MakePartition("custom", c.partition_states, info.state_names);
    } else {
      throw InputError("partition: expected a name or an array of fast state names (got " +
                       TypeName(*p) + ")");
    }
  } else {
    c.partition_name = info.default_partition;
  }

  if (const toml::node* n = table.get("t_final")) c.t_final = ReadNumber(*n, "t_final");
  if (const toml::node* n = table.get("output_dt")) {
    c.output_dt = ReadNumber(*n, "output_dt");
    if (!(*c.output_dt > 0)) throw InputError(fmt::format("output_dt: must be > 0 (got {})", *c.output_dt));
  }
  c.integrator = ReadIntegrator(table);
  c.params = ReadNumberTable(table, "params", Keys(info.params));
  c.controller = ReadNumberTable(table, "controller", Keys(info.controller));
  c.initial = ReadNumberTable(table, "initial", info.state_names);
  c.reference = ReadNumberTable(table, "reference",
                                info.name == "quadrotor" ? kReferenceKeys : std::vector<std::string>{});
  return c;
}

Config WithOverrides(const Registry& registry, const Config& base,
                     const std::vector<std::string>& sets) {
  toml::table t = base.table;
  for (const auto& s : sets) ApplySet(t, s);
  return ParseConfig(registry, t);
}

Partition ResolvePartition(const Registry& registry, const Config& c) {
  if (c.partition_is_list)
    return MakePartition("custom", c.partition_states, registry.model(c.model).state_names);
  return registry.partition(c.model, c.partition_name);
}

std::unique_ptr<Problem> BuildProblem(const Registry& registry, const Config& c) {
  const ModelInfo& info = registry.model(c.model);
  const ScenarioInfo& sc = registry.scenario(c.model, c.scenario);
  ProblemSpec s;
  s.airframe = c.airframe;
  s.scenario = c.scenario;
  if (info.uses_airframe)
    for (const auto& [k, v] : registry.airframe(c.airframe)) s.params[k] = v;
  else
    for (const auto& [k, v] : info.params) s.params[k] = v;
  for (const auto& [k, v] : c.params) s.params[k] = v;
  for (const auto& [k, v] : info.controller) s.controller[k] = v;
  for (const auto& [k, v] : c.controller) s.controller[k] = v;
  s.t0 = sc.t0;
  s.t_final = c.t_final.value_or(sc.t_final);
  if (!(s.t_final > s.t0))
    throw InputError(fmt::format("t_final: must be > t0 = {} (got {})", s.t0, s.t_final));
  s.output_dt = c.output_dt.value_or(sc.output_dt);
  s.reference = sc.reference;
  if (!c.reference.empty()) {
    const Reference::Value r0 = sc.reference.At(sc.t0);
    Reference constant;
    constant.kind = Reference::Kind::kConstant;
    auto pick = [&](const char* key, double fallback) {
      auto it = c.reference.find(key);
      return it == c.reference.end() ? fallback : it->second;
    };
    constant.x = pick("x", r0.x);
    constant.y = pick("y", r0.y);
    constant.z = pick("z", r0.z);
    constant.psi = pick("psi", r0.psi);
    s.reference = constant;
  }
  s.y0 = info.default_initial ? info.default_initial(s) : ScenarioInitialState(info, sc);
  for (const auto& [state, value] : c.initial) {
    auto it = std::find(info.state_names.begin(), info.state_names.end(), state);
    s.y0[it - info.state_names.begin()] = value;
  }
  return info.build(s);
}

}  // namespace quadmr
