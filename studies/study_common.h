#pragma once
// What every study shares: CSV writing, meta.json, progress on stderr, timing of
// repeated runs, and the error metrics of SPEC 3.

#include <Eigen/Core>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "methods/problem.h"
#include "models/config.h"

namespace quadmr {

// A tidy CSV file: header once, then rows; numbers with 17 significant digits.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);
  // Each cell is a number or a string; strings with commas or quotes are quoted.
  using Cell = std::variant<double, std::int64_t, std::string>;
  void Row(const std::vector<Cell>& cells);
  void Flush() { out_.flush(); }

 private:
  std::ofstream out_;
  size_t columns_;
};

std::string FormatNumber(double v);  // %.17g, "nan"/"inf" spelled out

// Progress lines on stderr: one per stage; a bar that redraws when stderr is a
// terminal.
class Progress {
 public:
  explicit Progress(bool quiet = false);
  void Stage(const std::string& study, const std::string& what);
  // done of total within the current stage.
  void Tick(std::int64_t done, std::int64_t total);
  void Done(const std::string& study, double seconds);

 private:
  bool quiet_;
  bool tty_;
  std::string study_;
};

// The build and machine description for meta.json: git hash, compiler and flags,
// SUNDIALS version, CPU, date.
nlohmann::json BuildAndMachineInfo();
// The configuration table as JSON.
nlohmann::json ConfigToJson(const Config& config);

// Wall-time statistics of repeated runs, in microseconds.
struct TimingStats {
  std::vector<double> samples_us;
  double mean_us = 0, std_us = 0, min_us = 0, median_us = 0;
};
TimingStats Summarise(std::vector<double> samples_us);
// Times `runs` calls of run.Run(grid, record=false) after `warmup` untimed ones.
TimingStats TimeRuns(PreparedRun& run, const OutputGrid& grid, int runs, int warmup = 1);

// SPEC 3 metrics.  Both trajectories on the same output times (rows).
// Max position relative error: max_n ||s - s_ref||_2 / max_n ||s_ref||_2 over the
// first three columns (x, y, z).
double MaxPositionRelativeError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref);
// Global state error: max over rows of max_i |y_i - y_ref,i| / (max_t |y_ref,i| + 1e-3).
double GlobalStateError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref);
// Per-state MAE of min-max normalised trajectories (normalised by the reference's
// min and max; a constant reference component is normalised by 1).
Eigen::VectorXd NormalisedMae(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref);

// References of SPEC 3 on an output grid: `paper` = RK4 at h = 0.001 on the grid
// (grid dt must be a multiple of 0.001), `exact` = CVODE BDF at rtol = atol = 1e-12.
RunResult PaperReference(const Problem& problem, double output_dt);
RunResult ExactReference(const Problem& problem, double output_dt);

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
  int Integer(const std::string& key, int fallback);
  // An array of numbers (a single number is a one-element list).
  std::vector<double> Numbers(const std::string& key, std::vector<double> fallback);
  std::vector<int> Integers(const std::string& key, std::vector<int> fallback);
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

// The partitions a study covers: every one registered for the config's model (sorted
// by name, `none` included), plus the config's own list of fast states as `custom`.
std::vector<Partition> StudyPartitions(const Registry& registry, const Config& config);

}  // namespace quadmr
