#include "simulation/config.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <sstream>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>

#include "core/errors.h"
#include "simulation/swarm_spec.h"

namespace quadmr {

namespace {
std::string TypeName(const toml::node& n) {
  std::ostringstream os;
  os << n.type();
  return os.str();
}
}  // namespace

namespace {
// The readers' default bound 1000000000 as 1e9, every other bound as it is.
std::string FormatBound(int v) {
  if (v == 1000000000) return "1e9";
  if (v == -1000000000) return "-1e9";
  return std::to_string(v);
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

int ReadInteger(const toml::node& n, const std::string& field, int min, int max) {
  const double v = ReadNumber(n, field);
  if (v != std::round(v))
    throw InputError(fmt::format("{}: must be a whole number (got {})", field, v));
  // (Compared as doubles: 2147483648 or 1e300 never wraps; the range stated is the
  // one that applies to this field.)
  if (v < min || v > max)
    throw InputError(fmt::format("{}: must be a whole number in [{}, {}] (got {})", field,
                                 FormatBound(min), FormatBound(max), v));
  return static_cast<int>(v);
}

std::string ReadString(const toml::node& n, const std::string& field) {
  if (!n.is_string()) throw InputError(fmt::format("{}: expected a string (got {})", field, TypeName(n)));
  const std::string& s = n.as_string()->get();
  // A name never holds a control character; refusing them here keeps every name
  // echoed later (file names, CSV cells, messages) on one line.
  if (std::any_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
    throw InputError(fmt::format("{}: contains a control character (got '{}')", field, EchoValue(s)));
  return s;
}

namespace {

const std::vector<std::string> kTopLevelKeys = {
    "airframe", "controller", "initial", "integrator", "limits", "model", "output_dt",
    "params",   "partition",  "reference", "scenario", "t_final"};
const std::vector<std::string> kIntegratorKeys = {
    "atol", "controller", "coupling", "fast_rtol", "fast_step", "h", "H", "inner",
    "inner_table", "linear_solver", "m", "max_classes", "method", "name", "path", "rtol",
    "slow_implicit", "table"};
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

// A [section] of name = number entries whose names must be in `valid`; keys in `skip`
// are read elsewhere.
std::map<std::string, double> ReadNumberTable(const toml::table& root, const std::string& section,
                                              const std::vector<std::string>& valid,
                                              const std::vector<std::string>& skip = {}) {
  std::map<std::string, double> out;
  const toml::node* node = root.get(section);
  if (!node) return out;
  for (const auto& [key, value] : ReadTable(*node, section)) {
    const std::string k(key.str());
    if (Contains(skip, k)) continue;
    if (!Contains(valid, k)) {
      if (valid.empty())
        throw InputError(fmt::format("{}: this model has no {} (got key '{}')", section, section, k));
      ThrowUnknownChoice(section, k, valid);
    }
    out[k] = ReadNumber(value, section + "." + k);
  }
  return out;
}

// Ranges every integrator shares, checked at parse time (each integrator checks its
// own again when built) so that a study that never builds the integrator still
// refuses a meaningless one before any work: `study eigen --set integrator.h=0`.
void CheckIntegratorRanges(const IntegratorOptions& o) {
  if (o.h) RequirePositive("integrator.h", o.h);
  if (o.H) RequirePositive("integrator.H", o.H);
  if (o.m) RequireFactor("integrator.m", o.m, 1);
  if (o.rtol && !(*o.rtol > 0 && *o.rtol < 1))
    throw InputError(fmt::format("integrator.rtol: must be in (0, 1) (got {})", *o.rtol));
  if (o.atol && !(*o.atol > 0))
    throw InputError(fmt::format("integrator.atol: must be > 0 (got {})", *o.atol));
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
    else if (k == "m") o.m = ReadInteger(value, field, 1);
    else if (k == "max_classes") o.max_classes = ReadInteger(value, field, 1);
    else if (k == "rtol") o.rtol = ReadNumber(value, field);
    else if (k == "atol") o.atol = ReadNumber(value, field);
    else if (k == "fast_rtol") o.fast_rtol = ReadNumber(value, field);
    else if (k == "table") o.table = ReadString(value, field);
    else if (k == "coupling") o.coupling = ReadString(value, field);
    else if (k == "inner_table") o.inner_table = ReadString(value, field);
    else if (k == "linear_solver") o.linear_solver = ReadString(value, field);
    else if (k == "method") o.method = ReadString(value, field);
    else if (k == "fast_step") o.fast_step = ReadString(value, field);
    else if (k == "inner") o.inner = ReadString(value, field);
    else if (k == "controller") o.controller = ReadString(value, field);
    else if (k == "path") o.path = ReadString(value, field);
    else if (k == "slow_implicit") o.slow_implicit = ReadString(value, field);
    else ThrowUnknownChoice("integrator", k, kIntegratorKeys);
  }
  // Below 1e-15 a relative tolerance asks for less than round-off: the integrators would
  // run it as about 1e-16 without a word (issue 37: rtol = 1e-300 ran so).
  for (const auto& [field, v] : {std::pair{"integrator.rtol", o.rtol},
                                 std::pair{"integrator.fast_rtol", o.fast_rtol}})
    if (v && *v > 0 && *v < 1e-15)
      throw InputError(fmt::format("{}: must be >= 1e-15 (got {:g}; a tighter relative "
                                   "tolerance is below round-off, about 1e-16)", field, *v));
  FindIntegrator(o.name);  // unknown name: error listing the valid ones
  CheckIntegratorRanges(o);
  ParseFastStep(o);
  ParsePath(o);
  return o;
}

bool HasControlCharacter(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
}

// True for what a user means as a number (1e309, -2.5e-3, +7) even where TOML
// cannot hold it: such a value is an error, not a string.
bool LooksNumeric(const std::string& v) {
  static const std::string digits = "0123456789";
  size_t i = (!v.empty() && (v[0] == '+' || v[0] == '-')) ? 1 : 0;
  const size_t first_digit = i;
  while (i < v.size() && (digits.find(v[i]) != std::string::npos || v[i] == '.' || v[i] == '_')) ++i;
  if (i == first_digit || digits.find(v[first_digit]) == std::string::npos) return false;
  if (i < v.size() && (v[i] == 'e' || v[i] == 'E')) {
    ++i;
    if (i < v.size() && (v[i] == '+' || v[i] == '-')) ++i;
    const size_t exp = i;
    while (i < v.size() && digits.find(v[i]) != std::string::npos) ++i;
    if (i == exp) return false;
  }
  return i == v.size();
}

// Parses VALUE of --set as a TOML value; a bare word is a string, and a bracketed
// list of bare words an array of strings (so `--set partition=[vx,q]` works).
// Parses VALUE of --set KEY as a TOML value; a bare word is a string, and a bracketed
// list of bare words an array of strings (so `--set partition=[vx,q]` works).
toml::node_view<toml::node> ParseSetValue(toml::table& holder, const std::string& key,
                                          const std::string& value) {
  if (HasControlCharacter(value))
    throw InputError(fmt::format("--set {}: the value contains a control character (got '{}')",
                                 key, EchoValue(value)));
  try {
    holder = ParseTomlAsciiOnly("v = " + value, "--set " + key);
    if (holder.size() == 1) return holder["v"];
  } catch (const toml::parse_error&) {
  }
  if (LooksNumeric(value))
    throw InputError(fmt::format("{}: must be a finite number (got '{}')", key, EchoValue(value)));
  holder = toml::table{};
  const std::string& trimmed = value;
  if (trimmed.size() >= 2 && trimmed.front() == '[' && trimmed.back() == ']') {
    toml::array arr;
    std::stringstream ss(trimmed.substr(1, trimmed.size() - 2));
    std::string item;
    while (std::getline(ss, item, ',')) {
      item.erase(0, item.find_first_not_of(" \t\"'"));
      item.erase(item.find_last_not_of(" \t\"'") + 1);
      if (item.empty())
        throw InputError(fmt::format("{}: empty item in the list '{}'", key, EchoValue(value)));
      arr.push_back(item);
    }
    if (!trimmed.empty() && trimmed[trimmed.size() - 2] == ',')
      throw InputError(fmt::format("{}: empty item in the list '{}'", key, EchoValue(value)));
    holder.insert("v", std::move(arr));
  } else {
    holder.insert("v", value);
  }
  return holder["v"];
}

// "a.b.c" -> {a, b, c}, each part trimmed; an empty part (" ", "a..b") is an error.
std::vector<std::string> SplitSetKey(const std::string& kv, const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) {
    part.erase(0, part.find_first_not_of(" \t"));
    part.erase(part.find_last_not_of(" \t") + 1);
    if (part.empty())
      throw InputError(fmt::format("--set: expected KEY=VALUE with no empty component in KEY "
                                   "(got '{}')", EchoValue(kv)));
    parts.push_back(part);
  }
  if (parts.empty() || key.back() == '.')
    throw InputError(fmt::format("--set: expected KEY=VALUE with a non-empty KEY (got '{}')",
                                 EchoValue(kv)));
  return parts;
}

}  // namespace

void ApplySet(toml::table& table, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos)
    throw InputError("--set: expected KEY=VALUE (got '" + EchoValue(kv) + "')");
  std::string key = kv.substr(0, eq);
  key.erase(0, key.find_first_not_of(" \t"));
  key.erase(key.find_last_not_of(" \t") + 1);
  if (HasControlCharacter(key) || key.empty())
    throw InputError(fmt::format("--set: expected KEY=VALUE with a non-empty KEY of printable "
                                 "characters (got '{}')", EchoValue(kv)));
  std::string value = kv.substr(eq + 1);
  value.erase(0, value.find_first_not_of(" \t"));
  const std::vector<std::string> parts = SplitSetKey(kv, key);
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
  auto v = ParseSetValue(holder, key, value);
  t->insert_or_assign(parts.back(), *v.node());
}

namespace {

// Position just past the string that opens at text[i] (a quote), or text.size(). A
// multi-line string may end in up to two more quotes ("""a"""" is `a"`).
size_t SkipString(std::string_view text, size_t i) {
  const char quote = text[i];
  const bool multiline = text.substr(i, 3) == std::string(3, quote);
  const std::string_view end = multiline ? text.substr(i, 3) : text.substr(i, 1);
  for (i += end.size(); i < text.size(); ++i) {
    if (quote == '"' && text[i] == '\\') { ++i; continue; }
    if (!multiline && text[i] == '\n') return i;
    if (text.substr(i, end.size()) == end) {
      i += end.size();
      for (int extra = 0; multiline && extra < 2 && i < text.size() && text[i] == quote; ++extra)
        ++i;
      return i;
    }
  }
  return text.size();
}

bool IsNonAscii(char c) { return static_cast<unsigned char>(c) >= 0x80; }

}  // namespace

std::optional<NonAsciiAt> FindNonAscii(std::string_view text) {
  int line = 1;
  size_t line_start = 0;
  const auto at = [&](size_t k, bool in_string) {
    return NonAsciiAt{line, static_cast<int>(k - line_start) + 1, in_string};
  };
  for (size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '"' || c == '\'') {
      const size_t end = SkipString(text, i);
      for (size_t k = i; k < end; ++k) {
        if (IsNonAscii(text[k])) return at(k, true);
        if (text[k] == '\n') { ++line; line_start = k + 1; }
      }
      i = end;
    } else if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else {
      if (IsNonAscii(c)) return at(i, false);
      if (c == '\n') { ++line; line_start = i + 1; }
      ++i;
    }
  }
  return std::nullopt;
}

// toml++ 3.3 (Debian 12) reaches __builtin_unreachable (undefined behaviour) in its
// whitespace test on U+00A1..U+0499 and U+FC26..U+FEFE, and applies that test in keys
// (quoted ones too), after bare values (a bare value runs on past a quote: `0"a\xc3\xa9`)
// and after escapes in multi-line strings: fuzz/ found three of these. Mirroring its
// lexer to tell the safe places from the others proved fragile, so toml++ never sees a
// non-ASCII byte. It parses the text with each such byte replaced by '!', which TOML
// allows only in strings and comments: if that parses, the original has the same
// structure (valid TOML), so FindNonAscii is exact on it; non-ASCII only in comments
// leaves the table unchanged, and non-ASCII in a string is refused (write \uXXXX).
toml::table ParseTomlAsciiOnly(const std::string& text, std::string_view source) {
  std::string ascii = text;
  std::replace_if(ascii.begin(), ascii.end(), IsNonAscii, '!');
  toml::table table = toml::parse(ascii, source);
  const auto at = ascii != text ? FindNonAscii(text) : std::nullopt;
  if (at)
    throw InputError(fmt::format(
          "{}:{}:{}: a non-ASCII character in a string; write it as an escape \\uXXXX "
        "(toml++ 3.3 mishandles some)", EscapeControl(std::string(source)), at->line,
        at->column));
  return table;
}

toml::table ParseConfigText(const std::string& text, const std::string& source) {
  const std::string shown = EchoValue(source);
  try {
    return ParseTomlAsciiOnly(text, source);
  } catch (const toml::parse_error& e) {
    if (const auto at = FindNonAscii(text); at && !at->in_string)
      throw InputError(fmt::format("config {}:{}:{}: malformed TOML: a non-ASCII character "
                                   "outside a string or comment", shown, at->line, at->column));
    const auto& src = e.source();
    throw InputError(fmt::format("config {}:{}:{}: malformed TOML: {}", shown, src.begin.line,
                                 src.begin.column, EscapeControl(e.description())));
  } catch (const InputError& e) {
    throw InputError(std::string("config ") + e.what());
  }
}

toml::table ReadConfigFile(const std::string& path, std::uintmax_t max_bytes) {
  const std::string shown = EchoValue(path);
  if (path.empty())
    throw InputError("--config: empty path (name a TOML file, or leave --config out for the "
                     "defaults)");
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0)
    throw InputError(fmt::format("config {}: cannot read ({})", shown, std::strerror(errno)));
  if (!S_ISREG(info.st_mode))
    throw InputError(fmt::format("config {}: not a regular file", shown));
  const auto too_large = [&](std::uintmax_t bytes) {
    return InputError(fmt::format("config {}: {} bytes, more than the {} a config may have",
                                  shown, bytes, max_bytes));
  };
  if (static_cast<std::uintmax_t>(info.st_size) > max_bytes) throw too_large(info.st_size);
  // Read to the real end, not to st_size: a /proc file says 0 bytes and has content
  // (issue 26: /proc/cpuinfo was read as empty). read(2) sets errno on every failure,
  // so the message never says "Success".
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw InputError(fmt::format("config {}: cannot read ({})", shown, std::strerror(errno)));
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const int error = errno;
      ::close(fd);
      throw InputError(fmt::format("config {}: cannot read ({})", shown, std::strerror(error)));
    }
    if (got == 0) break;
    text.append(buffer, static_cast<size_t>(got));
    if (text.size() > max_bytes) {
      ::close(fd);
      throw too_large(text.size());
    }
  }
  ::close(fd);
  // A UTF-8 byte order mark (some Windows editors write one) is not content.
  if (text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3);
  return ParseConfigText(text, path);
}

toml::table LoadConfigTable(const std::optional<std::string>& path,
                            const std::vector<std::string>& sets) {
  toml::table table;
  if (path) table = ReadConfigFile(*path);
  for (const auto& s : sets) ApplySet(table, s);
  return table;
}

namespace {

// Every key at the top level is a known setting or one of the settings tables (with
// known keys); without the tables, any table is let through (see ParseConfig).
void CheckTopLevelKeys(const toml::table& table, const std::optional<SettingsTables>& tables) {
  for (const auto& [key, node] : table) {
    const std::string k(key.str());
    if (Contains(kTopLevelKeys, k)) continue;
    if (!tables) {
      if (node.is_table()) continue;
    } else if (const auto it = std::find_if(tables->begin(), tables->end(),
                                            [&](const SettingsTable& t) { return t.name == k; });
               it != tables->end()) {
      const toml::table& settings = ReadTable(node, k);
      for (const auto& [sub, _] : settings)
        if (!Contains(it->keys, std::string(sub.str())))
          ThrowUnknownChoice(k + " key", std::string(sub.str()), it->keys);
      continue;
    }
    std::vector<std::string> valid = kTopLevelKeys;
    if (tables)
      for (const auto& t : *tables) valid.push_back(t.name);
    std::sort(valid.begin(), valid.end());
    ThrowUnknownChoice("config key", k, valid);
  }
}

// A list of fast states: each named once, none empty.
std::vector<std::string> ReadPartitionList(const toml::array& items) {
  std::vector<std::string> states;
  for (const auto& item : items) {
    std::string s = ReadString(item, "partition[]");
    if (s.empty()) throw InputError("partition: empty state name in the list");
    if (Contains(states, s))
      throw InputError(fmt::format("partition: state '{}' listed twice", s));
    states.push_back(std::move(s));
  }
  return states;
}

void ReadPartition(const ModelInfo& info, const toml::table& table, Config& c) {
  const toml::node* p = table.get("partition");
  if (!p) {
    c.partition_name = info.default_partition;
  } else if (p->is_string()) {
    c.partition_name = p->as_string()->get();
    const std::vector<std::string> names = AllPartitionNames(info);  // of `info`, maybe specialised
    if (!Contains(names, c.partition_name)) ThrowUnknownChoice("partition", c.partition_name, names);
  } else if (p->is_array()) {
    c.partition_is_list = true;
    c.partition_name = "custom";
    c.partition_states = ReadPartitionList(*p->as_array());
    MakePartition("custom", c.partition_states,
                  info.block_state_names.empty() ? info.state_names : info.block_state_names);
  } else {
    throw InputError("partition: expected a name or an array of fast state names (got " +
                     TypeName(*p) + ")");
  }
}

// The model's physical constraints (ModelInfo::positive): a mass, an inertia or a
// saturation <= 0 has no meaning, and would run to nonsense rather than fail.
void RequirePositiveEntries(const ModelInfo& info, const std::map<std::string, double>& values,
                            const std::string& section) {
  for (const auto& [k, v] : values)
    if (Contains(info.positive, k) && !(v > 0))
      throw InputError(fmt::format("{}.{}: must be > 0 (got {})", section, k, v));
}

// Gravity, in every model that has a `g` (the quadrotors, the swarm): the models hover
// against it (thrust = m g), so g <= 0 turns the scenarios upside down and a huge g
// overflows the thrust (1e308 gave inf states, not an error).  The bound (0, 100] m/s^2
// holds every planet of the solar system (Jupiter: 24.8) with margin.
void RequirePhysicalGravity(const std::map<std::string, double>& params) {
  const auto it = params.find("g");
  if (it != params.end() && !(it->second > 0 && it->second <= 100))
    throw InputError(fmt::format("params.g: must be in (0, 100] m/s^2, a gravity the vehicle "
                                 "hovers against (got {})", it->second));
}

// The [params] keys that take a name (ModelInfo::choice_params): a string among the
// valid names, the first by default.
std::map<std::string, std::string> ReadChoiceParams(const toml::table& root, const ModelInfo& info) {
  std::map<std::string, std::string> out;
  const toml::node* node = root.get("params");
  for (const auto& [key, valid] : info.choice_params) {
    out[key] = valid.front();
    if (!node || !node->is_table()) continue;
    if (const toml::node* v = node->as_table()->get(key)) {
      const std::string name = ReadString(*v, "params." + key);
      if (!Contains(valid, name)) ThrowUnknownChoice("params." + key, name, valid);
      out[key] = name;
    }
  }
  return out;
}

std::vector<std::string> ChoiceKeys(const ModelInfo& info) {
  std::vector<std::string> keys;
  for (const auto& [key, _] : info.choice_params) keys.push_back(key);
  return keys;
}

// [params], [controller] and [initial] of the model.  A block model (the swarm) sets
// its own initial state (SPEC 1.7), so it has no [initial].
void ReadModelTables(const toml::table& table, const ModelInfo& info, Config& c) {
  std::vector<std::string> param_keys = Keys(info.params);
  for (const auto& k : ChoiceKeys(info)) param_keys.push_back(k);
  c.params = ReadNumberTable(table, "params", param_keys, ChoiceKeys(info));
  c.choices = ReadChoiceParams(table, info);
  c.controller = ReadNumberTable(table, "controller", Keys(info.controller));
  RequirePositiveEntries(info, c.params, "params");
  RequirePhysicalGravity(c.params);
  RequirePositiveEntries(info, c.controller, "controller");
  if (info.check_params) info.check_params(ParamsWithDefaults(info, c.params));
  if (!info.block_state_names.empty() && table.get("initial"))
    throw InputError(fmt::format("initial: model '{}' starts from its own initial state "
                                 "(SPEC 1.7); remove the [initial] table", info.name));
  c.initial = ReadNumberTable(table, "initial", info.state_names);
}

}  // namespace

Config ParseConfig(const Registry& registry, const toml::table& table,
                   std::optional<SettingsTables> settings_tables) {
  CheckTopLevelKeys(table, settings_tables);
  Config c;
  c.table = table;
  c.settings_tables = std::move(settings_tables);
  c.limits = ReadLimits(table);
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
  // A choice parameter may change the model's block (the swarm's vehicle): its
  // partitions are those of the specialised model.
  ReadPartition(SpecialisedModel(info, ReadChoiceParams(table, info)), table, c);

  if (const toml::node* n = table.get("t_final")) c.t_final = ReadNumber(*n, "t_final");
  if (const toml::node* n = table.get("output_dt")) {
    c.output_dt = ReadNumber(*n, "output_dt");
    if (!(*c.output_dt > 0)) throw InputError(fmt::format("output_dt: must be > 0 (got {})", *c.output_dt));
  }
  c.integrator = ReadIntegrator(table);
  c.integrator.dense_budget_bytes = c.limits.max_dense_jacobian;
  c.integrator.max_steps = c.limits.max_steps;
  ReadModelTables(table, info, c);
  c.reference = ReadNumberTable(table, "reference",
                                info.capabilities.reference ? kReferenceKeys : std::vector<std::string>{});
  return c;
}

Config WithOverrides(const Registry& registry, const Config& base,
                     const std::vector<std::string>& sets) {
  toml::table t = base.table;
  for (const auto& s : sets) ApplySet(t, s);
  return ParseConfig(registry, t, base.settings_tables);
}

Partition ResolvePartition(const Registry& registry, const Config& c) {
  if (c.partition_is_list)
    return ModelPartition(SpecialisedModel(registry.model(c.model), c.choices), "custom",
                          c.partition_states, c.params);
  return registry.partition(c.model, c.partition_name, c.params, c.choices);
}

int ModelBlocks(const Registry& registry, const Config& c) {
  const ModelInfo& info = registry.model(c.model);
  return info.blocks ? info.blocks(ParamsWithDefaults(info, c.params)) : 1;
}

ProblemSpec ResolveProblemSpec(const Registry& registry, const Config& c) {
  const ModelInfo& info = registry.model(c.model);
  const ScenarioInfo& sc = registry.scenario(c.model, c.scenario);
  ProblemSpec s;
  s.model = c.model;
  s.airframe = c.airframe;
  s.scenario = c.scenario;
  // Defaults, then (for a model with airframes) the airframe's values, then [params].
  for (const auto& [k, v] : info.params) s.params[k] = v;
  if (info.uses_airframe)
    for (const auto& [k, v] : registry.airframe(c.airframe)) s.params[k] = v;
  for (const auto& [k, v] : c.params) s.params[k] = v;
  s.choices = c.choices;
  for (const auto& [k, v] : info.controller) s.controller[k] = v;
  for (const auto& [k, v] : c.controller) s.controller[k] = v;
  s.t0 = sc.t0;
  s.t_final = c.t_final.value_or(sc.t_final);
  if (!(s.t_final > s.t0))
    throw InputError(fmt::format("t_final: must be > t0 = {} (got {})", s.t0, s.t_final));
  s.output_dt = c.output_dt.value_or(sc.output_dt);
  s.reference = sc.reference.value_or(Reference{});
  if (!c.reference.empty()) {
    const Reference::Value r0 = s.reference.At(sc.t0);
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
  return s;
}

std::unique_ptr<Problem> BuildProblem(const Registry& registry, const Config& c) {
  const ModelInfo& info = registry.model(c.model);
  const ScenarioInfo& sc = registry.scenario(c.model, c.scenario);
  ProblemSpec s = ResolveProblemSpec(registry, c);
  s.state_names = ModelStateNames(SpecialisedModel(info, c.choices), c.params);
  s.y0 = info.default_initial ? info.default_initial(s) : ScenarioInitialState(info, sc);
  if (s.y0.size() != static_cast<Eigen::Index>(s.state_names.size()))
    throw InputError(fmt::format("models.{}.default_initial: {} values for {} states", c.model,
                                 s.y0.size(), s.state_names.size()));
  for (const auto& [state, value] : c.initial) {
    auto it = std::find(info.state_names.begin(), info.state_names.end(), state);
    s.y0[it - info.state_names.begin()] = value;
  }
  std::unique_ptr<Problem> problem = info.build(s);
  if (!problem) throw InputError(fmt::format("models.{}.build: the factory returned no problem", c.model));
  if (problem->state_names() != s.state_names)
    throw InputError(fmt::format("models.{}.state_names: ({}), but the factory's problem has "
                                 "({}); build it with TypedProblem<N>(spec, system)",
                                 c.model, fmt::join(s.state_names, ", "),
                                 fmt::join(problem->state_names(), ", ")));
  return problem;
}

}  // namespace quadmr
