// SPEC 6.5 against the reproducers of issue 17: each bad input ends with exit 2 and
// one line naming the field (before any work), each write failure with exit 1 naming
// the file, each signal with 130/143; no results folder holds "status": "ok" beside
// an incomplete file.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "test_util.h"

namespace quadmr {
namespace {

using testing::RunCli;
using testing::TempDir;

struct Reproducer {
  std::string args;     // after `quadmr`; shell-quoted
  int exit_code;
  std::string message;  // must appear in the one line
};

int Lines(const std::string& output) {
  return static_cast<int>(std::count(output.begin(), output.end(), '\n'));
}

void ExpectOneLine(const Reproducer& r, const testing::CommandResult& got) {
  EXPECT_EQ(got.exit_code, r.exit_code) << r.args << "\n" << got.output;
  EXPECT_EQ(Lines(got.output), 1) << r.args << "\n" << got.output;
  EXPECT_NE(got.output.find(r.message), std::string::npos)
      << r.args << "\nexpected: " << r.message << "\ngot: " << got.output;
  EXPECT_EQ(got.output.find('\x1b'), std::string::npos) << r.args;
}

// Every reproducer of the issue that needs no file of its own (RunCli runs them with
// /bin/sh, so control characters come from printf, not bash's $'...').  Each refusal comes
// before any work, so the whole table runs in well under a second per row.
const std::vector<Reproducer>& Reproducers() {
  static const std::vector<Reproducer> table = {
      // Crashes.
      {"simulate --set ' =5'", 2, "--set: expected KEY=VALUE with a non-empty KEY"},
      {"simulate --set \"$(printf '\\t=1')\"", 2, "--set: expected KEY=VALUE with a non-empty KEY"},
      {"study eigen --set ' =5'", 2, "--set: expected KEY=VALUE with a non-empty KEY"},
      {"simulate --set 'a..b=1'", 2, "no empty component in KEY"},
      {"study control --quick --set control.threads=1000000", 2,
       "control.threads = 1e+06 threads > limits.max_threads = "},
      // Unbounded work.
      {"simulate --set integrator.h=1e-12", 2,
       "(t_final - t0) / h = 5e+12 steps > limits.max_steps = 1e+09"},
      {"simulate --set integrator.name=mr-euler-forward --set integrator.H=1e-12", 2,
       "(t_final - t0) / H = 5e+12 steps > limits.max_steps = 1e+09"},
      {"simulate --set integrator.name=mr-euler-interp --set integrator.m=1000000000", 2,
       "(t_final - t0) / H x m = 5e+11 steps > limits.max_steps = 1e+09"},
      {"simulate --set integrator.name=arkode-mri --set integrator.H=0.01 "
       "--set integrator.m=1000000000", 2, "(t_final - t0) / H x m = 5e+11 steps"},
      {"simulate --set limits.max_steps=1e8 --set integrator.name=mr-euler-backward "
       "--set integrator.m=1000000", 2, "5e+08 steps > limits.max_steps = 1e+08"},
      {"simulate --set t_final=1e6", 2,
       "(t_final - t0) / output_dt + 1 = 1e+08 rows > limits.max_output_rows = 1e+07"},
      {"study table2 --quick --set table2.m=1000000000", 2,
       "(table2.runs + table2.warmup) x (t_final - t0) / min(H) x table2.m"},
      {"study stability --quick --set 'stability.m=[1000000000]'", 2,
       "max(stability.m) x (rho_points + region_h_points x region_a_points)"},
      {"study eigen --set eigen.dt=1e-9", 2, "(t_final - t0) / eigen.dt x states^2"},
      {"study stability --quick --set stability.region_a_points=1000000000", 2,
       "> limits.max_steps = 1e+09"},
      {"simulate --set t_final=1e300", 2, "rows > limits.max_output_rows"},
      {"simulate --set t_final=1e16", 2, "rows > limits.max_output_rows"},
      {"simulate --set t_final=1e8", 2, "rows > limits.max_output_rows"},
      {"simulate --set limits.bogus=1", 2, "limits key: unknown value 'bogus'"},
      {"simulate --set limits.max_steps=0", 2, "limits.max_steps: must be in [1, 1e15]"},
      // Misleading messages.
      {"simulate --set \"$(printf 'scenario=a\\nb')\"", 2, "the value contains a control character (got 'a\\nb')"},
      {"simulate --set \"$(printf 'scenario=\\033[31mred')\"", 2, "(got '\\x1b[31mred')"},
      {"simulate --bogus", 2, "The following argument was not expected: --bogus"},
      {"study", 2, "name is required"},
      {"simulate --set t_final=1e309", 2, "t_final: not a finite number (got '1e309')"},
      {"simulate --config /nonexistent.toml", 2,
       "config /nonexistent.toml: cannot read (No such file or directory)"},
      {"simulate --config /dev/zero", 2, "config /dev/zero: not a regular file"},
      {"simulate --config /tmp", 2, "config /tmp: not a regular file"},
      {"study eigen --out ''", 2, "--out: must name a results directory (got an empty path)"},
      {"simulate --out ''", 2, "--out: must name a CSV file"},
      // Checks missing.
      {"simulate --set stability.bogus=1", 2, "stability key: unknown value 'bogus'"},
      {"simulate --set table2.runs=-5", 2, "table2.runs: must be >= 1"},
      {"simulate --set stability=5", 2, "stability: expected a table"},
      {"simulate --set stablity.m=1", 2, "config key: unknown value 'stablity'"},
      {"study eigen --set integrator.h=0", 2, "integrator.h: must be finite and > 0 (got 0)"},
      {"study eigen --set params.m=-1", 2, "params.m: must be > 0 (got -1)"},
      {"study eigen --set table2.runs=-5", 2, "table2.runs: must be >= 1"},
      {"simulate --set params.m=-1", 2, "params.m: must be > 0 (got -1)"},
      {"simulate --set params.Ixx=-1", 2, "params.Ixx: must be > 0 (got -1)"},
      {"simulate --set controller.alpha_max=-1", 2, "controller.alpha_max: must be > 0 (got -1)"},
      {"simulate --set integrator.name=cvode --set integrator.rtol=1e308", 2,
       "integrator.rtol: must be in (0, 1) (got 1e+308)"},
      {"simulate --set 'partition=[vx,vx]'", 2, "partition: state 'vx' listed twice"},
      {"simulate --set 'partition=[vx,,q]'", 2, "partition: empty item in the list '[vx,,q]'"},
      {"simulate --set 'partition=[vx,q,]'", 2, "partition: empty item in the list"},
      {"study table2 --quick --set table2.runs=-5", 2, "table2.runs: must be >= 1"},
      {"study all --quick --set stability.rho_points=1", 2, "stability.rho_points"},
      // No shell.
      {"report --results \"x'; touch INJECTED; echo '\"", 2, "--results: no results directory"},
  };
  return table;
}

TEST(Robustness, EveryReproducerOfIssue17EndsWithItsExitCodeAndOneLine) {
  TempDir dir;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());  // anything written lands in the temp dir
  for (const auto& r : Reproducers()) ExpectOneLine(r, RunCli(r.args));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "INJECTED"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "results"));  // no study started
  std::filesystem::current_path(cwd);
}

}  // namespace
}  // namespace quadmr
