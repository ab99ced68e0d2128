#include "studies/study_common.h"

#include <sundials/sundials_config.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fmt/format.h>
#include <iostream>
#include <numeric>

#include "models/errors.h"
#include "studies/build_info.h"

namespace quadmr {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", v);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : out_(path), columns_(header.size()) {
  if (!out_) throw std::runtime_error("cannot write " + path.string());
  for (size_t i = 0; i < header.size(); ++i) out_ << (i ? "," : "") << header[i];
  out_ << '\n';
}

void CsvWriter::Row(const std::vector<Cell>& cells) {
  if (cells.size() != columns_)
    throw std::logic_error(fmt::format("CSV row has {} cells, header {}", cells.size(), columns_));
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) out_ << ',';
    if (const double* d = std::get_if<double>(&cells[i])) out_ << FormatNumber(*d);
    else if (const auto* n = std::get_if<std::int64_t>(&cells[i])) out_ << *n;
    else {
      const std::string& s = std::get<std::string>(cells[i]);
      if (s.find_first_of(",\"\n") == std::string::npos) {
        out_ << s;
      } else {
        out_ << '"';
        for (char c : s) out_ << (c == '"' ? "\"\"" : std::string(1, c));
        out_ << '"';
      }
    }
  }
  out_ << '\n';
}

Progress::Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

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

void Progress::Done(const std::string& study, double seconds) {
  if (quiet_) return;
  std::cerr << (tty_ ? "\r\033[K" : "") << fmt::format("[{}] done in {:.1f} s", study, seconds)
            << std::endl;
}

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
  return std::string("<") + std::string(toml::impl::node_type_friendly_names[static_cast<int>(n.type())]) + ">";  // dates and times
}
}  // namespace

nlohmann::json ConfigToJson(const Config& c) {
  nlohmann::json j = TomlToJson(c.table);
  j["resolved"] = {{"model", c.model},         {"airframe", c.airframe},
                   {"scenario", c.scenario},   {"partition", c.partition_name},
                   {"integrator", c.integrator.name}};
  return j;
}

TimingStats Summarise(std::vector<double> samples) {
  TimingStats s;
  s.samples_us = samples;
  if (samples.empty()) return s;
  const double n = static_cast<double>(samples.size());
  s.mean_us = std::accumulate(samples.begin(), samples.end(), 0.0) / n;
  double ss = 0;
  for (double x : samples) ss += (x - s.mean_us) * (x - s.mean_us);
  s.std_us = samples.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;  // sample std
  std::sort(samples.begin(), samples.end());
  s.min_us = samples.front();
  const size_t mid = samples.size() / 2;
  s.median_us = samples.size() % 2 ? samples[mid] : 0.5 * (samples[mid - 1] + samples[mid]);
  return s;
}

TimingStats TimeRuns(PreparedRun& run, const OutputGrid& grid, int runs, int warmup) {
  for (int i = 0; i < warmup; ++i) run.Run(grid, false);
  std::vector<double> samples;
  samples.reserve(static_cast<size_t>(runs));
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run.Run(grid, false);
    samples.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  }
  return Summarise(std::move(samples));
}

namespace {
void RequireSameShape(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  if (y.rows() != y_ref.rows() || y.cols() != y_ref.cols())
    throw std::logic_error(fmt::format("trajectory {}x{} against reference {}x{}", y.rows(),
                                       y.cols(), y_ref.rows(), y_ref.cols()));
}
}  // namespace

double MaxPositionRelativeError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  RequireSameShape(y, y_ref);
  const auto s = y.leftCols(3), s_ref = y_ref.leftCols(3);
  const double num = (s - s_ref).rowwise().norm().maxCoeff();
  const double den = s_ref.rowwise().norm().maxCoeff();
  return num / den;
}

double GlobalStateError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  RequireSameShape(y, y_ref);
  const Eigen::RowVectorXd scale = y_ref.cwiseAbs().colwise().maxCoeff().array() + 1e-3;
  return ((y - y_ref).array().rowwise() / scale.array()).abs().maxCoeff();
}

Eigen::VectorXd NormalisedMae(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  RequireSameShape(y, y_ref);
  Eigen::VectorXd mae(y.cols());
  for (Eigen::Index i = 0; i < y.cols(); ++i) {
    const double lo = y_ref.col(i).minCoeff(), hi = y_ref.col(i).maxCoeff();
    const double range = hi - lo > 0 ? hi - lo : 1.0;
    mae[i] = ((y.col(i) - y_ref.col(i)).array().abs() / range).mean();
  }
  return mae;
}

RunResult PaperReference(const Problem& problem, double output_dt) {
  IntegratorOptions rk4;
  rk4.name = "rk4";
  rk4.h = 0.001;
  return problem.Simulate(rk4, Partition{"none", problem.dim(), 0}, output_dt);
}

RunResult ExactReference(const Problem& problem, double output_dt) {
  IntegratorOptions cvode;
  cvode.name = "cvode";
  cvode.rtol = 1e-12;
  cvode.atol = 1e-12;
  return problem.Simulate(cvode, Partition{"none", problem.dim(), 0}, output_dt);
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

bool StudySettings::Has(const std::string& key) const { return Find(key) != nullptr; }

// The values come through the config's readers (models/config.h), so a study key gets
// the same messages as a config key ("table2.runs: must be a whole number (got 2.5)").
double StudySettings::Number(const std::string& key, double fallback) {
  const toml::node* n = Find(key);
  const double v = n ? ReadNumber(*n, Field(key)) : fallback;
  resolved_[key] = v;
  return v;
}

int StudySettings::Integer(const std::string& key, int fallback) {
  const toml::node* n = Find(key);
  const int v = n ? ReadInteger(*n, Field(key)) : fallback;
  resolved_[key] = v;
  return v;
}

std::vector<double> StudySettings::Numbers(const std::string& key, std::vector<double> fallback) {
  const toml::node* n = Find(key);
  std::vector<double> v = n ? ReadOneOrMany(*n, Field(key), ReadNumber) : std::move(fallback);
  resolved_[key] = v;
  return v;
}

std::vector<int> StudySettings::Integers(const std::string& key, std::vector<int> fallback) {
  const toml::node* n = Find(key);
  std::vector<int> v = n ? ReadOneOrMany(*n, Field(key), ReadInteger) : std::move(fallback);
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
  resolved_[key] = v;
  return v;
}

std::vector<Partition> StudyPartitions(const Registry& registry, const Config& config) {
  std::vector<Partition> out;
  for (const auto& name : registry.partition_names(config.model))
    out.push_back(registry.partition(config.model, name));
  if (config.partition_is_list) out.push_back(ResolvePartition(registry, config));
  return out;
}

}  // namespace quadmr
