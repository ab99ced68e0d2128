#pragma once
// Shared helpers for the tests: running the CLI, temp dirs, CSV reading,
// central finite differences, log-log slopes.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace quadmr::testing {

// A parameterised case's name as gtest accepts it ([A-Za-z0-9_], not empty): the case's
// own name with every other character made '_', so that ctest and a failure report say
// "EveryKind/CliBadInput.X/NegativeStep", not the parameter's index and byte dump.
inline std::string CaseName(std::string name) {
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name.empty() ? std::string("unnamed") : name;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// True when `output` holds a report of AddressSanitizer / LeakSanitizer ("==PID==ERROR:
// AddressSanitizer: ...", "==PID==ERROR: LeakSanitizer: ...") or of UBSan ("file:line:
// col: runtime error: ...").
inline bool HasSanitizerReport(const std::string& output) {
  return output.find("==ERROR: ") != std::string::npos ||
         output.find(": runtime error: ") != std::string::npos;
}

// The paths a test needs come from the environment that ctest sets
// (tests/CMakeLists.txt, ENVIRONMENT), not from -D definitions: an object then holds no
// path of its clone, so ccache shares it between clones (issue 35).  Unset (a test binary
// run by hand): one line naming the variable, and the process aborts.
inline const char* PathFromEnvironment(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') {
    std::fprintf(stderr, "%s is not set: run the tests through ctest, or set it (see tests/CMakeLists.txt)\n",
                 name);
    std::abort();
  }
  return value;
}
// The quadmr binary built with the tests (QUADMR_CLI).
inline const char* CliPath() { return PathFromEnvironment("QUADMR_CLI"); }
// The repository's root (QUADMR_SOURCE_DIR).
inline std::string SourceDir() { return PathFromEnvironment("QUADMR_SOURCE_DIR"); }

// Runs `quadmr ARGS` (the binary built with the tests) and captures its output.
// A sanitizer report from the CLI fails the calling test: a test that expects the
// CLI to exit non-zero would otherwise pass on the sanitizer's own exit code, and the
// report, inside the captured output, would never be shown.
inline CommandResult RunCli(const std::string& args) {
  const std::string cmd = std::string(CliPath()) + " " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (HasSanitizerReport(r.output))
    ADD_FAILURE() << "sanitizer report from `quadmr " << args << "`:\n" << r.output;
  return r;
}

// A fresh directory under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("quadmr_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
  // Numeric view of all rows (every cell must be a number).
  Eigen::MatrixXd numbers() const {
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(header.size()));
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t c = 0; c < header.size(); ++c)
        m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = std::stod(rows[r][c]);
    return m;
  }
};

// CSV as CsvWriter writes it: a cell holding a comma or a quote is quoted, its quotes
// doubled (output/csv.cc); no cell holds a newline.
inline Csv ReadCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (size_t i = 0; i < s.size(); ++i) {
      const char c = s[i];
      if (quoted && c == '"' && i + 1 < s.size() && s[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) cells.emplace_back();
      else cells.back() += c;
    }
    if (s.empty()) cells.clear();
    return cells;
  };
  if (std::getline(in, line)) csv.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) csv.rows.push_back(split(line));
  return csv;
}

// Central finite differences of f: R^n -> R^m at x.
template <class F>
Eigen::MatrixXd CentralDifferences(F f, const Eigen::VectorXd& x, double eps = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd jac(f0.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    const double h = eps * std::max(1.0, std::abs(x[j]));
    xp[j] += h;
    xm[j] -= h;
    jac.col(j) = (f(xp) - f(xm)) / (2 * h);
  }
  return jac;
}

// Slope of log(err) against log(step) by least squares.
inline double LogLogSlope(const std::vector<double>& steps, const std::vector<double>& errors) {
  const size_t n = steps.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double x = std::log(steps[i]), y = std::log(errors[i]);
    sx += x; sy += y; sxx += x * x; sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace quadmr::testing
