// SPEC 6.5 against the reproducers of issue 17: each bad input ends with exit 2 and
// one line naming the field (before any work), each write failure with exit 1 naming
// the file, each signal with 130/143; no results folder holds "status": "ok" beside
// an incomplete file.

#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <limits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/errors.h"
#include "methods/run_record.h"
#include "simulation/config.h"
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
      {"simulate --set t_final=1e309", 2, "t_final: must be a finite number (got '1e309')"},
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
      // The report's --out, not its results, is named (issue 26; the damaged-results,
      // meta.json and signal cases need files and are in report/test_damage.py,
      // test_mutation.py and test_signals.py).
      {"report --results . --out /sys/quadmr-report", 2,
       "make_report: --out /sys/quadmr-report: cannot write there"},
      {"report --results . --out /dev/null", 2, "make_report: --out /dev/null: is not a folder"},
  };
  return table;
}

// The reproducers of issue 26 (classes 2, 3 and 5): work bounded before it starts,
// every table validated before any study runs (also of a study not run), messages
// naming the field the user wrote with its true range.
const std::vector<Reproducer>& ReproducersOfIssue26() {
  static const std::vector<Reproducer> table = {
      // The control study's work and the scale study's N.
      {"study control --quick --set control.predictor_seeds=1000000000", 2,
       "control.predictor_seeds for the predictors family) + "},
      {"study control --quick --set control.cost_seeds=1000000000", 2,
       "x control.t_final / control.vehicle_h = "},
      {"study control --quick --set \"control.dt_m=[$(seq -s, 0.005 0.005 10)]\"", 2,
       "runs) x control.t_final / control.vehicle_h = "},
      {"study scale --quick --set 'scale.N=[1000000]'", 2,
       "sum over scale.N and the fixed-step methods of scale.t_final / h (or / H x m) x N = "},
      // Late checks: a table of a study that is not run, in simulate and a study.
      {"study eigen --quick --set 'work-precision.cvode_methods=[RK]'", 2,
       "work-precision.cvode_methods (cvode/RK on partition none): unknown value 'RK'"},
      {"study eigen --quick --set 'work-precision.erk_tables=[FOO]'", 2,
       "work-precision.erk_tables (arkode-erk/FOO on partition none): "},
      {"study eigen --quick --set 'stability.times=[99]'", 2,
       "stability.times: 99 lies outside the run [t0, t_final] = [0, 5]"},
      {"study table2 --quick --set 'eigen.times=[99]'", 2, "eigen.times: 99 lies outside the run"},
      {"simulate --set 'eigen.times=[-1]'", 2, "eigen.times: -1 lies outside the run"},
      {"simulate --set 'work-precision.cvode_rtol=[-1]'", 2,
       "work-precision.cvode_rtol: must be in (0, 1) (got -1)"},
      {"simulate --set 'work-precision.cvode_rtol=[1]'", 2,
       "work-precision.cvode_rtol: must be in (0, 1) (got 1)"},
      {"simulate --set table2.threshold=-0.1", 2, "table2.threshold: must be in (0, 1]"},
      {"simulate --set control.step_time=100", 2,
       "control.step_time: must be in [0, control.t_final = 15)"},
      {"simulate --set control.dropout=1", 2,
       "control.dropout: must be in [0, 1) (1 drops every measurement)"},
      {"simulate --set 'stability.m=[2,2]'", 2, "stability.m: 2 listed twice"},
      {"simulate --set 'crossover.methods=[rk4,rk4]'", 2, "crossover.methods: rk4 listed twice"},
      {"simulate --set 'crossover.methods=[\"rk4 linear_solver=klu\"]'", 2,
       "crossover.methods: rk4 does not take linear_solver in 'rk4 linear_solver=klu'"},
      {"simulate --set integrator.name=arkode-mri --set integrator.H=0.01 "
       "--set integrator.coupling=MIS_KW3 --set integrator.linear_solver=klu", 2,
       "integrator.linear_solver: coupling ARKODE_MIS_KW3 and inner table rk3 are explicit"},
      {"simulate --set params.g=1e308", 2, "params.g: must be in (0, 100] m/s^2"},
      {"simulate --set params.g=0", 2, "params.g: must be in (0, 100] m/s^2"},
      {"study eigen --set params.g=-9.81", 2, "params.g: must be in (0, 100] m/s^2"},
      {"simulate --config ''", 2, "--config: empty path"},
      {"study eigen --config ''", 2, "--config: empty path"},
      {"simulate --config /proc/cpuinfo", 2, "config /proc/cpuinfo:1:"},
      // read(2) fails on /proc/self/mem at offset 0: the message names errno's cause, never
      // "Success" (a stream's failbit without errno said that).
      {"simulate --config /proc/self/mem", 2,
       "config /proc/self/mem: cannot read (Input/output error)"},
      // Options the chosen method ignores are refused, naming why (simulate and studies).
      {"simulate --set integrator.linear_solver=klu", 2,
       "integrator.linear_solver: not used by rk4 (rk4 is explicit: it solves no linear systems)"},
      {"study eigen --quick --set integrator.name=cvode --set integrator.h=0.01", 2,
       "integrator.h: not used by cvode (cvode is adaptive: rtol and atol set its steps)"},
      // Messages: the field written and its true range, values cut at 200 characters.
      {"simulate --set integrator.name=mr-euler-forward --set integrator.m=3000000000", 2,
       "integrator.m: must be a whole number in [1, 1e9] (got 3000000000)"},
      {"study control --quick --set control.seeds=3000000000", 2,
       "control.seeds: must be a whole number in [4, 1e9]"},
      {"study scale --quick --set 'scale.N=[3000000000]'", 2,
       "scale.N: must be a whole number in [1, 1000000]"},
      {"simulate --set model=swarm --set params.K=2147483648", 2,
       "params.K: must be an even whole number in [0, 2000000] (got 2147483648)"},
      {"simulate --set \"scenario=$(printf '%0300d' 0)\"", 2, "... (100 more)"},
      {"simulate --set output_dt=1e-320", 2, "output_dt: must be > 0 and at least"},
      {"simulate --set \"$(printf '%0300d' 0)\"", 2, "--set: expected KEY=VALUE (got '000"},
      {"simulate --set \"$(printf '%0300d' 0)\"", 2, "0 ... (100 more)')"},
      {"study scale --quick --set scale.t_final=-1", 2, "scale.t_final: must be > 0 (got -1)"},
      {"study scale --quick --set scale.rtol=1", 2, "scale.rtol: must be in (0, 1) (got 1)"},
      {"simulate --set 'control.mismatch_airframes=[foo]'", 2,
       "control.mismatch_airframes[]: unknown value 'foo'"},
      {"study eigen --out /etc/passwd", 2, "--out /etc/passwd: is a file, not a results directory"},
      {"study stability --quick --set model=swarm --set params.N=2", 2,
       "stability: needs a model with one block of states"},
      {"simulate --set model=swarm --set params.N=2 --set stability.m=2", 2,
       "stability: needs a model with one block of states"},
      {"study all --quick --set 'work-precision.cvode_methods=[RK]'", 2,
       "work-precision.cvode_methods (cvode/RK"},
  };
  return table;
}

// The reproducers of issue 37 that need no file: advise checked as simulate and study
// are (the base run, [limits], unused keys, its own table, --out), a study refusing a
// model it does not run, and messages that cut echoed input and print integer limits
// as integers.  All are refused before any work.
const std::vector<Reproducer>& ReproducersOfIssue37() {
  static const std::vector<Reproducer> table = {
      {"advise --model quadrotor --error 1e-3 --set model=kpr", 2,
       "--set model: advise runs the model of --model ('quadrotor'), not 'kpr'"},
      {"advise --model quadrotor --error 1e-3 --set integrator.name=rk4", 2,
       "integrator.name: not used by advise"},
      {"advise --model quadrotor --error 1e-3 --set integrator.h=5", 2,
       "integrator.h: not used by advise"},
      {"advise --model quadrotor --error 1e-3 --set advise.error=-1", 2,
       "advise.error: must be a number in (0, 10) (got -1)"},
      {"advise --model quadrotor --error 1e-3 --set advise.budget=0", 2,
       "advise.budget: must be seconds in [1, 86400] (got 0)"},
      {"advise --model quadrotor --error 1e-3 --set t_final=1e12", 2,
       "(t_final - t0) / output_dt + 1 = 1e+14 rows > limits.max_output_rows = 1e+07"},
      {"advise --model quadrotor --error 1e-3 --set t_final=1e6", 2,
       "rows > limits.max_output_rows = 1e+07"},
      {"advise --model quadrotor --error 1e-3 --set limits.max_steps=0", 2,
       "limits.max_steps: must be in [1, 1e15]"},
      {"advise --model quadrotor --error 1e-3 --set stablity.m=1", 2,
       "config key: unknown value 'stablity'"},
      {"study advise --quick --set t_final=1e12", 2, "rows > limits.max_output_rows = 1e+07"},
      {"study advise --quick --set advise.model=linear2 --set advise.error=0", 2,
       "advise.error: must be a number in (0, 10) (got 0)"},
      {"advise --model quadrotor --error ''", 2, "--error: empty (give a target error, e.g. 1e-3)"},
      {"advise --model quadrotor --error 1e-3 --out /etc/passwd", 2,
       "--out /etc/passwd: is a file, not a results directory"},
      {"advise --model quadrotor --error 1e-3 --out ''", 2,
       "--out: must name a results directory (got an empty path)"},
      {"study crossover --quick --set model=brusselator", 2,
       "model: study crossover runs model quadrotor-rotors only (got 'brusselator'"},
      {"study scale --quick --set model=kpr", 2, "model: study scale runs model swarm only"},
      {"study control --quick --set model=linear2", 2,
       "model: study control runs the vehicle models quadrotor, quadrotor-rotors only (got "
       "'linear2'"},
      {"simulate --set integrator.name=cvode --set integrator.rtol=1e-300", 2,
       "integrator.rtol: must be >= 1e-15 (got 1e-300; a tighter relative tolerance is below "
       "round-off, about 1e-16)"},
      {"simulate --set integrator.name=mri-adaptive --set integrator.fast_rtol=1e-17", 2,
       "integrator.fast_rtol: must be >= 1e-15 (got 1e-17"},
      {"simulate --set t_final=100000", 2,
       "(t_final - t0) / output_dt + 1 = 10000001 rows > limits.max_output_rows = 10000000"},
      {"simulate --set limits.max_steps=1e8 --set integrator.h=4.99999e-8", 2,
       "steps > limits.max_steps = 1e+08"},
      {"simulate --config \"$(printf '%03000d' 0).toml\"", 2, "0 ... (2805 more): cannot read"},
      {"simulate --out \"$(printf '%03000d' 0)/x.csv\"", 1, "0 ... (2806 more): File name too long"},
      {"study eigen --out \"$(printf '%03000d' 0)\"", 1, "0 ... (2800 more): File name too long"},
      {"advise --model linear2 --error 1e-3 --out \"$(printf '%03000d' 0)\"", 1,
       "0 ... (2800 more): File name too long"},
      {"report --results \"$(printf '%03000d' 0)\"", 1, "0 ... (2800 more): File name too long"},
  };
  return table;
}

TEST(Robustness, EveryReproducerOfIssue37EndsWithItsExitCodeAndOneLine) {
  TempDir dir;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  for (const auto& r : ReproducersOfIssue37()) {
    const auto got = RunCli(r.args);
    ExpectOneLine(r, got);
    EXPECT_LT(got.output.size(), 600u) << r.args;  // no echo of 3000 characters
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "results"));  // refused before any study
  std::filesystem::current_path(cwd);
}

TEST(Robustness, EveryReproducerOfIssue26EndsWithItsExitCodeAndOneLine) {
  TempDir dir;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  for (const auto& r : ReproducersOfIssue26()) ExpectOneLine(r, RunCli(r.args));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "results"));  // refused before any study
  std::filesystem::current_path(cwd);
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

// Files a folder holds under their real names (temporaries start with '.').
std::vector<std::string> Partials(const std::filesystem::path& dir) {
  std::vector<std::string> partial;
  if (!std::filesystem::exists(dir)) return partial;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().find(".partial-") != std::string::npos)
      partial.push_back(e.path().string());
  return partial;
}

std::string Status(const std::filesystem::path& meta) {
  std::ifstream in(meta);
  if (!in) return "absent";
  return nlohmann::json::parse(in).value("status", "none");
}

// A results file is complete when it ends with a newline (every writer ends its
// last row with one) and is not empty.
bool EndsWithNewline(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return !text.empty() && text.back() == '\n';
}

// Sets an environment variable for the life of the object (the CLI inherits it).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { unsetenv(name_); }

 private:
  const char* name_;
};

TEST(RobustnessFiles, AFullDiskFailsSimulateWithExitOneNamingTheFileAndLeavesNoFile) {
  TempDir dir;
  const ScopedEnv full("QUADMR_FAIL_WRITE_AFTER_BYTES", "1000");
  const auto r = RunCli("simulate --out " + dir.file("out.csv"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot write " + dir.file("out.csv") + ": No space left on device"),
            std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.csv")));
  EXPECT_TRUE(Partials(dir.path()).empty());
}

TEST(RobustnessFiles, DevFullAsOutIsExitOne) {
  const auto r = RunCli("simulate --out /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("cannot write /dev/full: No space left on device"), std::string::npos);
}

TEST(RobustnessFiles, AStudyOnAFullDiskLeavesNoOkAndNoIncompleteFile) {
  TempDir dir;
  const ScopedEnv full("QUADMR_FAIL_WRITE_AFTER_BYTES", "100000");
  const auto r = RunCli("study stability --quick --out " + dir.path().string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("stability/rho.csv: No space left on device"), std::string::npos)
      << r.output;
  const auto study = dir.path() / "stability";
  EXPECT_NE(Status(study / "meta.json"), "ok");
  EXPECT_TRUE(Partials(study).empty());
  for (const auto& e : std::filesystem::directory_iterator(study))
    EXPECT_TRUE(EndsWithNewline(e.path())) << e.path();
}

// Starts `quadmr ARGS...` with its output into `log`; returns its pid.  With
// `ignoring`, SIGINT and SIGTERM start ignored, as in a script's background job.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log, bool ignoring = false) {
  const char* const cli = testing::CliPath();  // before the fork: the child only execs
  const pid_t pid = fork();
  if (pid == 0) {
    if (ignoring) {
      signal(SIGINT, SIG_IGN);
      signal(SIGTERM, SIG_IGN);
    }
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    std::vector<char*> argv = {const_cast<char*>(cli)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(cli, argv.data());
    _exit(127);
  }
  return pid;
}

// SIGTERM while a rerun rewrites a complete result (the issue's case: the old
// "ok" stayed beside a truncated rho.csv): exit 143, the study marked interrupted,
// every file under its real name complete, no temporary left.
TEST(RobustnessSignals, SigtermDuringARerunMarksTheStudyInterruptedAndLeavesCompleteFiles) {
  TempDir dir;
  const auto study = dir.path() / "stability";
  ASSERT_EQ(RunCli("study stability --quick --out " + dir.path().string()).exit_code, 0);
  ASSERT_EQ(Status(study / "meta.json"), "ok");
  const pid_t pid = Spawn({"study", "stability", "--out", dir.path().string()}, dir.file("log"));
  // Signal once the rerun is writing rho.csv (its temporary exists), at most 60 s on.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (Partials(study).empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_FALSE(Partials(study).empty()) << "the rerun never started writing";
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_EQ(Status(study / "meta.json"), "interrupted");
  EXPECT_TRUE(Partials(study).empty());
  for (const auto& e : std::filesystem::directory_iterator(study))
    EXPECT_TRUE(EndsWithNewline(e.path())) << e.path();
}

TEST(RobustnessSignals, SigintDuringSimulateIsExit130AndLeavesNoPartialFile) {
  TempDir dir;
  // 1e7 rk4 steps: long enough to be signalled while running.
  const pid_t pid = Spawn({"simulate", "--set", "integrator.h=1e-6", "--set", "t_final=10",
                           "--out", dir.file("o.csv")},
                          dir.file("log"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (Partials(dir.path()).empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_FALSE(Partials(dir.path()).empty());
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.csv")));
  EXPECT_TRUE(Partials(dir.path()).empty());
}

// SIGHUP (the terminal closed) and SIGQUIT end a study as SIGTERM does (issue 26):
// 128 + the signal, meta.json "interrupted" with the signal named, no temporary left.
TEST(RobustnessSignals, SighupAndSigquitMarkTheStudyInterrupted) {
  for (const auto& [signal_number, name] : {std::pair{SIGHUP, "SIGHUP"}, {SIGQUIT, "SIGQUIT"}}) {
    TempDir dir;
    const auto study = dir.path() / "stability";
    const pid_t pid = Spawn({"study", "stability", "--out", dir.path().string()}, dir.file("log"));
    // Signalled once the study runs (its folder exists, locked, meta.json not yet there).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!std::filesystem::exists(study) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(std::filesystem::exists(study));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_EQ(kill(pid, signal_number), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << name;
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal_number) << name;
    EXPECT_EQ(Status(study / "meta.json"), "interrupted") << name;
    std::ifstream meta(study / "meta.json");
    EXPECT_EQ(nlohmann::json::parse(meta).value("signal", ""), name);
    EXPECT_TRUE(Partials(study).empty()) << name;
  }
}

// An inherited SIG_IGN (issue 37: a script's background job) no longer hides SIGINT or
// SIGTERM: the study ends with 130/143 and is marked interrupted.
TEST(RobustnessSignals, AnInheritedSigIgnDoesNotHideTheSignal) {
  for (const int signal_number : {SIGTERM, SIGINT}) {
    TempDir dir;
    const auto study = dir.path() / "stability";
    const pid_t pid = Spawn({"study", "stability", "--out", dir.path().string()}, dir.file("log"),
                            /*ignoring=*/true);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!std::filesystem::exists(study) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(std::filesystem::exists(study));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ASSERT_EQ(kill(pid, signal_number), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << signal_number;
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal_number);
    EXPECT_EQ(Status(study / "meta.json"), "interrupted");
  }
}

// A signal at any time into advise (issue 37: 4-15 ms in gave exit 0, status ok and "no
// integrator reached the target"): ended by the signal (before main, its default action)
// or with 128 + the signal, never an answer on stdout, never a meta.json saying ok.
// Signals to `args` after each delay (SIGINT and SIGTERM in turn): each run still going
// ends by the signal (130/143 or the signal itself), prints no answer and leaves no
// meta.json "ok"; a run that ended before its signal must have ended well.  Returns how
// many delays found it running.
int SignalEarlyAndExpectNoAnswer(const std::vector<std::string>& args, const std::vector<int>& delays_ms) {
  int k = 0, signalled_while_running = 0;
  for (const int delay_ms : delays_ms) {
    const int signal_number = ++k % 2 ? SIGINT : SIGTERM;
    TempDir dir;
    std::vector<std::string> argv = args;
    argv.insert(argv.end(), {"--out", dir.path().string()});
    const pid_t pid = Spawn(argv, dir.file("log"));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    int status = 0;
    // A run that already ended before the signal (a fast machine) answered legitimately:
    // not this test's case, but it must have ended well.
    if (waitpid(pid, &status, WNOHANG) == pid) {
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << delay_ms << " ms: " << status;
      continue;
    }
    EXPECT_EQ(kill(pid, signal_number), 0);
    ++signalled_while_running;
    EXPECT_EQ(waitpid(pid, &status, 0), pid);
    const bool by_signal = WIFSIGNALED(status) && WTERMSIG(status) == signal_number;
    const bool exited = WIFEXITED(status) && WEXITSTATUS(status) == 128 + signal_number;
    std::ifstream log(dir.file("log"));
    const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    EXPECT_TRUE(by_signal || exited) << delay_ms << " ms: status " << status << "\n" << text;
    EXPECT_EQ(text.find("kpr at global"), std::string::npos) << delay_ms << " ms\n" << text;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "advise" / "advice.csv")) << delay_ms << " ms";
    EXPECT_NE(Status(dir.path() / "advise" / "meta.json"), "ok") << delay_ms << " ms";
  }
  return signalled_while_running;
}

TEST(RobustnessSignals, AnEarlySignalToAdviseIsNeverAnAnswer) {
  // kpr: about 0.5 s of advise on an idle machine, past the longest delay.
  const int running = SignalEarlyAndExpectNoAnswer(
      {"advise", "--model", "kpr", "--error", "1e-3", "--budget", "1"}, {0, 5, 10, 20, 40, 80, 160});
  // Most delays must find advise still running, or the test says nothing.
  EXPECT_GE(running, 5) << "advise on kpr ended before most signals";
}

// The same for `study advise` (issue 37: SIGINT or SIGTERM 4-15 ms into it ended with rc 0
// and the answer "no integrator reached the target").
TEST(RobustnessSignals, AnEarlySignalToStudyAdviseIsNeverAnAnswer) {
  const int running = SignalEarlyAndExpectNoAnswer(
      {"study", "advise", "--quick", "--set", "advise.model=kpr", "--set", "advise.budget=1"},
      {0, 4, 8, 15, 40});
  EXPECT_GE(running, 3) << "study advise on kpr ended before most signals";
}

// Issue 37: a SIGTERM 2 s into `study work-precision --quick --set model=brusselator`
// exited 2 instead of 143.  The signal once the study is at work: 143 (or the signal
// itself) and meta.json "interrupted".
TEST(RobustnessSignals, SigtermDuringAStudyOnAnotherModelIs143) {
  TempDir dir;
  const pid_t pid = Spawn({"study", "work-precision", "--quick", "--set", "model=brusselator",
                           "--out", dir.path().string()}, dir.file("log"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  bool ended = false;
  while (!std::filesystem::exists(dir.path() / "work-precision") &&
         std::chrono::steady_clock::now() < deadline && !ended)
    if (waitpid(pid, &status, WNOHANG) == pid) ended = true;
    else std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::ifstream early(dir.file("log"));
  const std::string early_text((std::istreambuf_iterator<char>(early)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(ended) << "ended before it started work: status " << status << "\n" << early_text;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  std::ifstream log(dir.file("log"));
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_TRUE((WIFEXITED(status) && WEXITSTATUS(status) == 143) ||
              (WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM))
      << "status " << status << "\n" << text;
  EXPECT_EQ(Status(dir.path() / "work-precision" / "meta.json"), "interrupted") << text;
}

// advise's budget covers its exact reference (issue 37: the swarm's reference ran 31 s
// of a 3 s budget): a probe over 1/50 of the span predicts it, and a reference past the
// budget is refused before it starts, in one line naming the budget; a reference that
// passes the prediction is cut where the sweeps' share of the budget ends.  N = 1000: its
// reference (CVODE at 1e-12, Newton through KLU as the swarm's Jacobian is sparse) is
// predicted at about 12 s here (N = 100 now takes well under the budget), so that no
// plausible machine finishes it within the 0.6 s: either way the answer is a refusal
// naming the budget, never a slow run.
TEST(RobustnessWork, AdviseRefusesAReferencePastItsBudget) {
  TempDir dir;
  const auto start = std::chrono::steady_clock::now();
  const auto r = RunCli("advise --model swarm --set params.N=1000 --error 1e-3 --budget 1 --out " +
                        dir.path().string());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("quadmr: budget: the exact reference (CVODE at rtol = atol = 1e-12 over t "
                          "in [0, 5]) "), std::string::npos) << r.output;
  const bool refused = r.output.find("would take about") != std::string::npos &&
                       r.output.find("past the budget of 1 s") != std::string::npos;
  const bool cut = r.output.find("was cut after") != std::string::npos &&
                   r.output.find("of the budget of 1 s") != std::string::npos;
  EXPECT_TRUE(refused || cut) << r.output;
  // Generous: the budget is 1 s; the bound only catches a reference run to its end.
  EXPECT_LT(seconds, 10.0) << r.output;
}

// advise's budget covers every run it starts (issue 37 item 7: at tau_m = 1e-9 advise
// took 14.3 s of a 5 s budget): a point, a line's first one included (it has nothing to
// predict its time from), is cut at its share of the sweeps' part of the budget, and
// advise says which runs it cut, in its answer, in meta.json and in the line's note in
// advice.csv.  At tau_m =
// 1e-9 the explicit lines' loosest points take millions of steps (mri-adaptive's inner
// erk about 5e6 per 0.01 s), far more than any machine runs in 3 s, while CVODE's
// reference is cheap: the cut does not depend on the machine's speed.
TEST(RobustnessWork, AdviseCutsARunPastItsBudgetAndSaysWhichItCut) {
  TempDir dir;
  const auto start = std::chrono::steady_clock::now();
  const auto r = RunCli("advise --model quadrotor-rotors --set params.tau_m=1e-9 --error 1e-3 "
                        "--budget 5 --out " + dir.path().string());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Generous (5 s budget; 14.3 s before the fix): a cut must not wait for a run's end.
  EXPECT_LT(seconds, 12.0) << r.output;
  EXPECT_NE(r.output.find("The budget cut "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" (sweep)"), std::string::npos) << r.output;
  std::ifstream meta_file(dir.path() / "advise" / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(meta_file);
  EXPECT_EQ(meta["status"], "ok");
  ASSERT_TRUE(meta["settings"].contains("runs_cut_by_budget")) << meta.dump();
  EXPECT_GE(meta["settings"]["runs_cut_by_budget"].size(), 1u) << meta.dump();
  std::ifstream csv(dir.path() / "advise" / "advice.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("that run was cut after "), std::string::npos) << text;
  EXPECT_NE(text.find("its share of the sweeps' part of the budget (3 s)"), std::string::npos) << text;
}

// advise --out on a full disk: exit 1 naming the file, no "ok" left (issue 37: rc 0).
TEST(RobustnessFiles, AdviseOnAFullDiskIsExitOneNamingTheFile) {
  TempDir dir;
  const ScopedEnv full("QUADMR_FAIL_WRITE_AFTER_BYTES", "3000");
  const auto r = RunCli("advise --model linear2 --error 1e-3 --budget 1 --out " + dir.path().string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("advise/advice.csv: No space left on device"), std::string::npos)
      << r.output;
  EXPECT_NE(Status(dir.path() / "advise" / "meta.json"), "ok");
}

// Two runs into one --out (issue 26): the second is refused in one line while the first
// holds the folder's lock, and the lock goes with the first process.
TEST(RobustnessFiles, ASecondRunIntoTheSameOutIsRefusedWhileTheFirstRuns) {
  TempDir dir;
  const pid_t pid = Spawn({"study", "stability", "--out", dir.path().string()}, dir.file("log"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(dir.path() / "stability") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto second = RunCli("study eigen --quick --out " + dir.path().string());
  const auto advise = RunCli("advise --model linear2 --error 1e-3 --out " + dir.path().string());
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_EQ(Lines(second.output), 1) << second.output;
  EXPECT_NE(second.output.find("another quadmr run is writing into it (locked)"),
            std::string::npos) << second.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "eigen"));
  // advise --out takes the same lock.
  EXPECT_EQ(advise.exit_code, 2) << advise.output;
  EXPECT_EQ(Lines(advise.output), 1) << advise.output;
  EXPECT_NE(advise.output.find("(locked)"), std::string::npos) << advise.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "advise"));
  // The first ended: its lock with it.
  EXPECT_EQ(RunCli("study eigen --quick --out " + dir.path().string()).exit_code, 0);
}

// A UTF-8 byte order mark is not content (issue 26: "non-ASCII character at 1:1").
TEST(RobustnessInput, AUtf8ByteOrderMarkIsAccepted) {
  TempDir dir;
  std::ofstream(dir.file("c.toml")) << "\xEF\xBB\xBFt_final = 1.0\n";
  const auto r = RunCli("simulate --config " + dir.file("c.toml") + " --out " + dir.file("o.csv"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream csv(dir.file("o.csv"));
  std::string last, line;
  while (std::getline(csv, line)) last = line;
  EXPECT_EQ(last.substr(0, 2), "1,") << last;  // t_final = 1 was read
}

// A failed run's status names at most the 10 largest state components (issue 26: a
// swarm's 120,000 states on one 1.5 MB line), non-finite ones first, in state order.
TEST(RobustnessMessages, AFailureNamesAtMostTheTenLargestStates) {
  RunStatus status;
  status.ok = false;
  status.t_fail = 0.5;
  status.reason = "the state is not finite";
  status.y_fail = Eigen::VectorXd::LinSpaced(120000, 0.0, 1.0);
  status.y_fail[7] = std::numeric_limits<double>::infinity();
  std::vector<std::string> names;
  for (int i = 0; i < 120000; ++i) names.push_back(std::string("s").append(std::to_string(i)));
  const std::string text = status.Describe(names);
  EXPECT_LT(text.size(), 400u) << text.size();
  EXPECT_NE(text.find("the 10 largest of 120000 states: s7=inf s119991="), std::string::npos)
      << text;
  EXPECT_NE(text.find("s119999=1"), std::string::npos) << text;
  EXPECT_EQ(text.find("s119990="), std::string::npos) << text;
  // Few states: every one, as before.
  status.y_fail = Eigen::VectorXd::Constant(3, 2.0);
  EXPECT_EQ(status.Describe({"a", "b", "c"}),
            "failed at t = 0.5: the state is not finite; state: a=2 b=2 c=2");
}

TEST(RobustnessInput, ANulInAConfigStringIsEscapedNotACutMessage) {
  TempDir dir;
  std::ofstream(dir.file("c.toml")) << "scenario = \"a\\u0000b\"\n";
  const auto r = RunCli("simulate --config " + dir.file("c.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("scenario: contains a control character (got 'a\\0b')"),
            std::string::npos) << r.output;
}

// Found by fuzz/: toml++ 3.3 reaches __builtin_unreachable on U+00A1..U+0499 in a
// bare key; such a config is refused before the parser sees it.
TEST(RobustnessInput, ANonAsciiBareKeyIsMalformedTomlNotUndefinedBehaviour) {
  TempDir dir;
  std::ofstream(dir.file("c.toml")) << "t_final = 1.0\ncaf\xc3\xa9 = 1\n";
  const auto r = RunCli("simulate --config " + dir.file("c.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir.file("c.toml") + ":2:4: malformed TOML: a non-ASCII character"),
            std::string::npos) << r.output;
  // Inside strings and comments non-ASCII is fine.
  std::ofstream(dir.file("ok.toml")) << "t_final = 1.0  # caf\xc3\xa9\n";
  EXPECT_EQ(RunCli("simulate --config " + dir.file("ok.toml") + " --out " + dir.file("o.csv"))
                .exit_code, 0);
  EXPECT_EQ(RunCli("simulate --set \"scenario=caf\xc3\xa9\"").exit_code, 2);
}

// Found by fuzz/ in CI: toml++ 3.3 also tests non-ASCII for whitespace after a bare
// value that runs on past a quote (`0"av\xc3\xa9`, `3t="b\xc3\xa9`), in quoted keys and
// after escapes in multi-line strings; it never sees a non-ASCII byte now.
TEST(RobustnessInput, ADirectoryAsSimulateOutIsBadInput) {
  TempDir dir;
  const auto r = RunCli("simulate --out " + dir.path().string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is a directory; simulate writes one CSV file"), std::string::npos)
      << r.output;
}

TEST(RobustnessInput, NonAsciiReachesTomlOnlyInComments) {
  EXPECT_EQ(FindNonAscii("v = 0\"av\xc3\xa9"), (NonAsciiAt{1, 9, true}));
  EXPECT_EQ(FindNonAscii("# caf\xc3\xa9\nv = 1 # \xc3\xa9\n"), std::nullopt);
  EXPECT_EQ(FindNonAscii("v = \"\"\"a\"\"\"\" # \xc3\xa9"), std::nullopt);
  EXPECT_EQ(FindNonAscii("v = 1\nk\xc3\xa9 = 2"), (NonAsciiAt{2, 2, false}));
  for (const std::string text : {"v = 0\"av\xc3\xa9", "v = 3titcel=\"beaw\xc3\xa9" "A@= @",
                                 "\"k\xc3\xa9\" = 1", "v = \"\"\"\\\xc3\xa9\"\"\"",
                                 "v = \"caf\xc3\xa9\""})
    EXPECT_THROW(ParseConfigText(text, "c.toml"), InputError) << text;
  const toml::table table = ParseConfigText("t_final = 2.0  # \xcf\x89 in rad/s\n", "c.toml");
  EXPECT_EQ(table["t_final"].value<double>(), 2.0);
  try {
    ParseConfigText("scenario = \"caf\xc3\xa9\"\n", "c.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "config c.toml:1:16: a non-ASCII character in a string; "
                                     "write it as an escape \\uXXXX (toml++ 3.3 mishandles some)");
  }
  EXPECT_EQ(RunCli("simulate --set \"integrator.m=0\\\"av\xc3\xa9\"").exit_code, 2);
}

TEST(RobustnessInput, AFifoAsConfigIsRefusedWithoutBlocking) {
  TempDir dir;
  ASSERT_EQ(mkfifo(dir.file("fifo").c_str(), 0644), 0);
  const auto r = RunCli("simulate --config " + dir.file("fifo"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not a regular file"), std::string::npos) << r.output;
}

TEST(RobustnessInput, AMalformedConfigNamesLineAndColumn) {
  TempDir dir;
  std::ofstream(dir.file("c.toml")) << "t_final = = 1\n";
  const auto r = RunCli("simulate --config " + dir.file("c.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir.file("c.toml") + ":1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("malformed TOML"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace quadmr
