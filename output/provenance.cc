#include "output/provenance.h"

#include <sundials/sundials_config.h>
#include <unistd.h>

#include <ctime>
#include <fmt/format.h>
#include <fstream>

#include "output/build_info.h"

namespace quadmr {

nlohmann::json BuildAndMachineInfo() {
  nlohmann::json j;
  j["git_hash"] = kGitHash;
  j["compiler"] = kCompiler;
  j["cxx_flags"] = kCxxFlags;
  j["build_type"] = kBuildType;
  j["sundials_version"] = SUNDIALS_VERSION;
  std::string cpu = "unknown";
  if (std::ifstream cpuinfo("/proc/cpuinfo"); cpuinfo) {
    for (std::string line; std::getline(cpuinfo, line);)
      if (line.rfind("model name", 0) == 0) {
        cpu = line.substr(line.find(':') + 2);
        break;
      }
  }
  j["cpu"] = cpu;
  j["cores"] = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  j["date"] = date;
  return j;
}

namespace {
nlohmann::json TomlToJson(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : *t) j[std::string(k.str())] = TomlToJson(v);
    return j;
  }
  if (const auto* a = n.as_array()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& v : *a) j.push_back(TomlToJson(v));
    return j;
  }
  if (const auto* s = n.as_string()) return s->get();
  if (const auto* i = n.as_integer()) return i->get();
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* b = n.as_boolean()) return b->get();
  // Dates and times: their type name in angle brackets.  (fmt, not operator+ on
  // std::string: GCC 12 gives a false -Wrestrict on the inlined concatenation.)
  return fmt::format("<{}>", toml::impl::node_type_friendly_names[static_cast<int>(n.type())]);
}
}  // namespace

nlohmann::json ConfigToJson(const Config& c) {
  nlohmann::json j = TomlToJson(c.table);
  j["resolved"] = {{"model", c.model},         {"airframe", c.airframe},
                   {"scenario", c.scenario},   {"partition", c.partition_name},
                   {"integrator", c.integrator.name}};
  return j;
}

}  // namespace quadmr
