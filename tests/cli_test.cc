// `quadmr simulate` and `quadmr list` as a user runs them: the CSV format of SPEC 6.3
// and one clear line with a non-zero exit for each kind of bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "simulation/registry.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::RunCli;
using testing::TempDir;

TEST(CliSimulate, WithoutConfigRunsRk4OnTheStepScenarioAndWritesTheSpecCsv) {
  TempDir dir;
  const auto r = RunCli("simulate --out " + dir.file("out.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto csv = ReadCsv(dir.file("out.csv"));
  const std::vector<std::string> header = {"t",   "x",     "y",   "z", "vx", "vy", "vz",
                                           "phi", "theta", "psi", "p", "q",  "r"};
  EXPECT_EQ(csv.header, header);
  ASSERT_EQ(csv.rows.size(), 501u);  // t = 0, 0.01, ..., 5
  EXPECT_EQ(csv.rows.back()[0], "5");
  // 17 significant digits: round-trips a double exactly.
  const std::string x = csv.rows[100][1];
  EXPECT_EQ(std::stod(x), std::stod(x));
  EXPECT_GE(x.size(), 17u) << x;
  EXPECT_NE(r.output.find("rk4 on quadrotor"), std::string::npos);
}

TEST(CliSimulate, ConfigFileAndSetOverridesCombine) {
  TempDir dir;
  {
    std::ofstream cfg(dir.file("c.toml"));
    cfg << "model = \"quadrotor\"\nscenario = \"circle\"\nt_final = 1.0\noutput_dt = 0.1\n"
           "[integrator]\nname = \"mr-euler-forward\"\nH = 0.05\nm = 2\n";
  }
  const auto r = RunCli("simulate --config " + dir.file("c.toml") +
                        " --set integrator.m=4 --set partition=[vx,vy,q,r] --out " +
                        dir.file("o.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto csv = ReadCsv(dir.file("o.csv"));
  EXPECT_EQ(csv.rows.size(), 11u);
  EXPECT_EQ(std::stod(csv.rows[0][1]), 1.0);  // circle starts at x = 1
  EXPECT_NE(r.output.find("steps slow/fast 20/80"), std::string::npos) << r.output;
}

TEST(CliSimulate, AKeyTheIntegratorDoesNotUseIsRefusedNamingWhy) {
  // Issue 26: an option the method ignores would be a silent wrong answer; refused in one
  // line before any work, naming the field, why, and what the method takes.
  TempDir dir;
  struct Case {
    const char* sets;
    const char* message;
  };
  for (const Case& c : {
           Case{"--set integrator.name=mr-euler-backward --set integrator.h=0.01",
                "integrator.h: not used by mr-euler-backward (mr-euler-backward is multirate: its "
                "steps are H (slow) and H/m (fast)); its parameters: H, m, fast_step, path"},
           Case{"--set integrator.name=rk4 --set integrator.linear_solver=klu",
                "integrator.linear_solver: not used by rk4 (rk4 is explicit: it solves no linear "
                "systems)"},
           Case{"--set integrator.name=cvode --set integrator.h=0.001 --set integrator.m=2",
                "integrator.h: not used by cvode (cvode is adaptive: rtol and atol set its steps); "
                "its parameters: method, rtol, atol, linear_solver; also unused: m"},
           Case{"--set integrator.name=euler --set integrator.rtol=1e-6",
                "integrator.rtol: not used by euler (euler has a fixed step: h sets it)"},
           Case{"--set integrator.name=heun --set integrator.coupling=ERK33a",
                "integrator.coupling: not used by heun (only arkode-mri, mri-adaptive take it)"},
       }) {
    const std::string out = dir.file("o.csv");
    const auto r = RunCli(std::string("simulate ") + c.sets + " --set t_final=0.1 --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.sets << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.sets << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << "refused before any work: " << c.sets;
  }
}

TEST(CliSimulate, RunsTheVerificationModelsWithTheirDefaultPartitions) {
  TempDir dir;
  for (const char* model : {"kpr", "linear2"}) {
    const auto r = RunCli(std::string("simulate --set model=") + model +
                          " --set integrator.name=mr-euler-interp --set integrator.H=0.001 --out " +
                          dir.file("o.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("split partition"), std::string::npos) << r.output;
  }
}

TEST(CliSimulate, SingularAttitudeFailsNamingTimeAndStateAndKeepsTheRowsSoFar) {
  TempDir dir;
  const auto r = RunCli("simulate --set initial.theta=1.0 --set initial.q=20.0 --set t_final=1.0 "
                        "--out " + dir.file("o.csv"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("failed at t = "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("singular attitude"), std::string::npos);
  EXPECT_NE(r.output.find("theta="), std::string::npos);
  const auto csv = ReadCsv(dir.file("o.csv"));
  EXPECT_GT(csv.rows.size(), 1u);
  EXPECT_LT(csv.rows.size(), 101u);
}

struct BadInput {
  std::string name;
  std::string args;
  std::string message;  // what the one line must contain
};
// gtest prints a parameter it cannot print as its bytes ("96-byte object <40-DA ...>").
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name << ": simulate " << c.args; }

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

// "(valid: a, b, c)" of the registry's names, so that a model, scenario or partition
// added in registry.cc changes no expectation here.
std::string Valid(const std::vector<std::string>& names) {
  std::string out = "(valid: ";
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out + ")";
}

TEST_P(CliBadInput, ExitsNonZeroWithOneLineNamingTheField) {
  TempDir dir;
  {
    std::ofstream(dir.file("bad.toml")) << "model = \"quadrotor\"\n[integrator\nname = 3\n";
  }
  std::string args = GetParam().args;
  const std::string placeholder = "BAD_TOML";
  if (auto pos = args.find(placeholder); pos != std::string::npos)
    args.replace(pos, placeholder.size(), dir.file("bad.toml"));
  const auto r = RunCli("simulate " + args + " --out " + dir.file("o.csv"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(GetParam().message), std::string::npos) << r.output;
  // One line.
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    EveryKind, CliBadInput,
    ::testing::Values(
        BadInput{"UnknownModel", "--set model=hexa",
                 "model: unknown value 'hexa' " + Valid(Registry::BuiltIn().model_names())},
        BadInput{"UnknownAirframe", "--set airframe=mavic", "airframe: unknown value 'mavic' (valid: "},
        BadInput{"UnknownScenario", "--set scenario=loop",
                 "scenario: unknown value 'loop' " + Valid(Registry::BuiltIn().scenario_names("quadrotor"))},
        BadInput{"UnknownPartition", "--set partition=fastest",
                 "partition: unknown value 'fastest' " + Valid(Registry::BuiltIn().partition_names("quadrotor"))},
        BadInput{"UnknownIntegrator", "--set integrator.name=rk5", "integrator.name: unknown value 'rk5' (valid: "},
        BadInput{"UnknownStateInPartition", "--set partition=[vx,omega]", "partition: unknown value 'omega' (valid: x, y, z, vx"},
        BadInput{"UnknownStateInInitial", "--set initial.w=1.0", "initial: unknown value 'w' (valid: x, y, z, vx"},
        BadInput{"UnknownTopLevelKey", "--set solver=rk4", "config key: unknown value 'solver' (valid: "},
        BadInput{"UnknownIntegratorKey", "--set integrator.step=0.1", "integrator: unknown value 'step' (valid: "},
        BadInput{"NegativeStep", "--set integrator.h=-0.001", "integrator.h: must be finite and > 0 (got -0.001)"},
        BadInput{"ZeroStep", "--set integrator.name=mr-euler-forward --set integrator.H=0", "integrator.H: must be finite and > 0 (got 0)"},
        BadInput{"FactorBelowOne", "--set integrator.name=mr-euler-forward --set integrator.m=0", "integrator.m: must be a whole number in [1, 1e9] (got 0)"},
        BadInput{"FractionalFactor", "--set integrator.name=mr-euler-forward --set integrator.m=2.5", "integrator.m: must be a whole number (got 2.5)"},
        BadInput{"NotANumber", "--set integrator.h=nan", "integrator.h: must be a finite number"},
        BadInput{"Infinite", "--set t_final=inf", "t_final: must be a finite number"},
        BadInput{"WrongType", "--set integrator.h=fast", "integrator.h: expected a number (got string)"},
        BadInput{"OutputNotOnTheMacroGrid", "--set integrator.name=mr-euler-forward --set integrator.H=0.04", "output_dt: 0.01 is not a whole multiple of the integrator's (macro) step 0.04"},
        BadInput{"SpanNotAMultipleOfOutput", "--set output_dt=0.03", "output_dt: t_final - t0 = 5 is not a whole multiple of output_dt = 0.03"},
        BadInput{"MalformedToml", "--config BAD_TOML", "malformed TOML"},
        BadInput{"SetWithoutEquals", "--set integrator.h", "--set: expected KEY=VALUE"}),
    [](const auto& info) { return testing::CaseName(info.param.name); });

TEST(CliList, ListsModelsPartitionsIntegratorsScenariosAndStudies) {
  const auto r = RunCli("list");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* needle : {"quadrotor", "kpr", "linear2", "paper: {vx, vy, q, r}", "bebop2",
                             "mr-euler-interp", "parameters: H, m", "circle", "stability",
                             "with vehicle = \"rotors\": states of each block i: x.i"})
    EXPECT_NE(r.output.find(needle), std::string::npos) << needle;
}

TEST(CliHelp, EverySubcommandHasHelp) {
  for (const char* sub : {"", "list", "simulate", "study", "report"}) {
    const auto r = RunCli(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub;
  }
}

// RunCli fails a test on these; the lines are the reports' first lines as GCC 12's
// runtimes print them.
TEST(RunCli, RecognisesSanitizerReportsAndNotTheCliOwnErrors) {
  using testing::HasSanitizerReport;
  EXPECT_TRUE(HasSanitizerReport(
      "==4242==ERROR: AddressSanitizer: heap-use-after-free on address 0x602000000010\n"));
  EXPECT_TRUE(HasSanitizerReport("ok\n==77==ERROR: LeakSanitizer: detected memory leaks\n"));
  EXPECT_TRUE(HasSanitizerReport(
      "models/quadrotor.cc:12:5: runtime error: signed integer overflow: 2147483647 + 1 "
      "cannot be represented in type 'int'\n"));
  EXPECT_FALSE(HasSanitizerReport(""));
  EXPECT_FALSE(HasSanitizerReport("quadmr: integrator.H: must be > 0 (got -1)\n"));
  EXPECT_FALSE(HasSanitizerReport("quadmr: error: pose sensor: delivery queue overflow\n"));
  EXPECT_FALSE(HasSanitizerReport("failed at t = 0.5: singular attitude (theta=1.57)\n"));
}

}  // namespace
}  // namespace quadmr
