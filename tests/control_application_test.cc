// The control application on its own (issue 35): the predictor registry, the vehicle
// on another registered model (quadrotor-rotors), the C++ entry point RunControl and
// `quadmr control`'s files and bad input.  Short spans (3 to 4 s, two seeds).

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <thread>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "control/application.h"
#include "control/predictor_registry.h"
#include "control/vehicle_model.h"
#include "core/errors.h"
#include "simulation/registry.h"
#include "test_util.h"

namespace quadmr::control {
namespace {

using quadmr::testing::ReadCsv;
using quadmr::testing::RunCli;
using quadmr::testing::TempDir;

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(PredictorRegistry, ListsEveryPredictorTheStudyRunsSortedAndEachNameSelectsItself) {
  const std::vector<std::string> names = PredictorNames();
  EXPECT_EQ(names, (std::vector<std::string>{"euler", "kinematic", "mr-euler-forward", "none",
                                             "replay", "rk4"}));
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const auto& name : names) {
    ExperimentOptions o;
    SelectPredictor(o, name);
    EXPECT_EQ(PredictorOf(o).name, name);
    EXPECT_EQ(PredictorLabel(o), name);  // summary.json's and predictor_cost.csv's label
    EXPECT_FALSE(FindPredictor(name).description.empty()) << name;
  }
  EXPECT_TRUE(FindPredictor("mr-euler-forward").traits.multirate);
  EXPECT_FALSE(FindPredictor("rk4").traits.multirate);
  EXPECT_FALSE(FindPredictor("kinematic").traits.model);
  EXPECT_FALSE(FindPredictor("replay").traits.uses_dt_m);
}

TEST(PredictorRegistry, AnUnknownNameIsOneLineListingTheValidOnes) {
  EXPECT_EQ(MessageOf([] { FindPredictor("kalman", "control.predictor"); }),
            "control.predictor: unknown value 'kalman' (valid: euler, kinematic, "
            "mr-euler-forward, none, replay, rk4)");
}

TEST(VehicleModel, ARegisteredModelWithoutPositionStatesIsRefusedNamingWhatIsMissing) {
  const Registry registry = Registry::BuiltIn();
  const std::string kpr = MessageOf([&] { CheckVehicleModel(registry, "kpr", "model"); });
  EXPECT_NE(kpr.find("model: model 'kpr' has no position states"), std::string::npos) << kpr;
  EXPECT_NE(kpr.find("missing or out of place: x, y, z, vx"), std::string::npos) << kpr;
  EXPECT_NE(kpr.find("it has: u, v"), std::string::npos) << kpr;
  const std::string swarm = MessageOf([&] { CheckVehicleModel(registry, "swarm", "model"); });
  EXPECT_NE(swarm.find("model 'swarm' has no position states"), std::string::npos) << swarm;
  const std::string unknown = MessageOf([&] { CheckVehicleModel(registry, "hexa", "model"); });
  EXPECT_NE(unknown.find("model: unknown value 'hexa' (valid: "), std::string::npos) << unknown;
  for (const auto& m : VehicleModelNames()) EXPECT_NO_THROW(CheckVehicleModel(registry, m, "model"));
}

TEST(VehicleModel, TheRotorsVehicleHoversAtRestWithTheZeroCommand) {
  // Rotors at sqrt(m g / (4 kT)), the zero command of `tum` (hold velocity 0): the
  // mixer, the rotor wrench and eq. (1) balance, so every derivative vanishes.
  const Airframe af;
  const OnboardRotorsVehicle v(af, OnboardGains{}, VehicleInterface::kTum, RotorParams{});
  QuadState body = QuadState::Zero();
  body[kZ] = 1.0;
  const RotorsState y = v.Initial(body);
  RotorsState dydt;
  v.Evaluate(0.0, y, ComponentSet::All(16), dydt);
  EXPECT_LT(dydt.head<12>().cwiseAbs().maxCoeff(), 1e-12) << dydt.transpose();
  // The rotors' commanded speed is the hover speed itself (relative to ~600 rad/s).
  EXPECT_LT(dydt.tail<4>().cwiseAbs().maxCoeff() * RotorParams{}.tau_m, 1e-9 * y[kW1]);
}

ControlRunOptions ShortRun(const std::string& model, const std::string& predictor) {
  ControlRunOptions o;
  ExperimentOptions& e = o.setting.options;
  e.t_final = 4.0;
  e.partition = Registry::BuiltIn().partition("quadrotor", "paper");  // the predictors'
  e.vehicle_model = model;
  SelectPredictor(e, predictor);
  o.seeds = 2;
  return o;
}

TEST(ControlApplication, RunsOnQuadrotorRotorsWhoseRotorLagShowsInTheVerticalAxis) {
  // The same step in x on both vehicles: with the default tau_m = 0.02 s the lag barely
  // moves e_x (RMSE within 1 %), while a ten times slower motor (0.1 s, still stable)
  // degrades the thrust-driven axis z at least fivefold (measured: 1.9e-4 m on
  // quadrotor, 4.9e-4 at 0.02 s, 3.5e-3 at 0.1 s).
  const ControlRun quad = RunControl(ShortRun("quadrotor", "none"));
  const ControlRun rotors = RunControl(ShortRun("quadrotor-rotors", "none"));
  ControlRunOptions slow_options = ShortRun("quadrotor-rotors", "none");
  slow_options.setting.options.vehicle_rotors.tau_m = 0.1;
  const ControlRun slow = RunControl(slow_options);
  for (const ControlRun* r : {&quad, &rotors, &slow}) {
    ASSERT_EQ(r->runs.size(), 2u);
    EXPECT_EQ(r->failed, 0);
    for (const auto& run : r->runs) EXPECT_EQ(run.status, "ok") << run.reason;
  }
  EXPECT_NE(quad.rmse_mean[0], rotors.rmse_mean[0]);  // another vehicle, not the same run
  EXPECT_LT(std::abs(rotors.rmse_mean[0] - quad.rmse_mean[0]), 0.01 * quad.rmse_mean[0]);
  EXPECT_GT(slow.rmse_mean[2], 5.0 * quad.rmse_mean[2]);
  EXPECT_GT(rotors.rmse_mean[2], quad.rmse_mean[2]);
  // The step of 1 m at t = 1 s, tracked: e_x of the first seed ends well below 1 m.
  ASSERT_FALSE(rotors.runs.front().trace_e_x.empty());
  EXPECT_LT(std::abs(rotors.runs.front().trace_e_x.back()), 0.5);
}

TEST(ControlApplication, EveryPredictorRunsOnTheRotorsVehicleAndTheModelOnesPredictBetterThanNone) {
  // prediction_error: RMS |estimate - true position| at the ticks the predictor fed.
  // At 0.1 s latency the delayed measurement is ~ v * 0.1 s off; a model predictor
  // (replay: the onboard loops replayed) is closer than none on this vehicle too.
  const ControlRun none = RunControl(ShortRun("quadrotor-rotors", "none"));
  const ControlRun replay = RunControl(ShortRun("quadrotor-rotors", "replay"));
  RecordProperty("prediction_error_none", std::to_string(none.runs.front().prediction_error));
  RecordProperty("prediction_error_replay", std::to_string(replay.runs.front().prediction_error));
  EXPECT_LT(replay.runs.front().prediction_error, none.runs.front().prediction_error);
  for (const auto& name : PredictorNames()) {
    const ControlRun r = RunControl(ShortRun("quadrotor-rotors", name));
    EXPECT_EQ(r.failed, 0) << name;
    EXPECT_EQ(r.Summary()["predictor"], name);
    EXPECT_EQ(r.Summary()["model"], "quadrotor-rotors");
    EXPECT_EQ(r.runs.front().rhs_per_tick > 0, FindPredictor(name).traits.model) << name;
  }
}

TEST(ControlCli, WritesRunsErrorTraceAndSummaryForAnotherModelAndPredictor) {
  TempDir dir;
  const auto r = RunCli("control --set model=quadrotor-rotors --set predictor=replay "
                        "--set params.tau_m=0.01 --set t_final=3 --set seeds=2 --out " +
                        dir.file("run"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("quadmr control: predictor replay on model quadrotor-rotors: 2 runs (0 "
                          "failed)"),
            std::string::npos)
      << r.output;
  const auto runs = ReadCsv(dir.file("run/runs.csv"));
  ASSERT_EQ(runs.rows.size(), 2u);
  EXPECT_EQ(runs.header[0], "setting");
  const auto predictor_col = static_cast<size_t>(
      std::find(runs.header.begin(), runs.header.end(), "predictor") - runs.header.begin());
  ASSERT_LT(predictor_col, runs.header.size());
  EXPECT_EQ(runs.rows[1][predictor_col], "replay");
  EXPECT_EQ(runs.rows[1][1], "1");  // seeds 0 and 1
  const auto trace = ReadCsv(dir.file("run/error_x.csv"));
  EXPECT_EQ(trace.rows.size(), 301u);  // t = 0, 0.01, ..., 3
  std::ifstream in(dir.file("run/summary.json"));
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["model"], "quadrotor-rotors");
  EXPECT_EQ(s["runs"], 2);
  EXPECT_EQ(s["settings"]["control"]["t_final"], 3.0);
  EXPECT_EQ(s["settings"]["vehicle_rotors"]["tau_m"], 0.01);  // params.tau_m reaches the rotors
  EXPECT_FALSE(s["settings"]["control"].contains("latencies"));  // a study sweep, not this run's
}

TEST(ControlCli, BadInputIsOneLineExitTwoAndNoFiles) {
  struct Case {
    const char* sets;
    const char* message;
  };
  for (const Case& c : {
           Case{"--set predictor=kalman", "predictor: unknown value 'kalman' (valid: euler, "
                                          "kinematic, mr-euler-forward, none, replay, rk4)"},
           Case{"--set model=kpr", "model: model 'kpr' has no position states"},
           Case{"--set model=hexa", "model: unknown value 'hexa' (valid: "},
           Case{"--set seeds=0", "seeds: must be an integer in [1, 1000000] (got 0)"},
           Case{"--set dt_m=fast", "dt_m: must be a number of seconds, Delta t_m (got 'fast')"},
           // A key typed at the top level is named as typed; under control., as that.
           Case{"--set latency=-0.1", "quadmr: latency: "},
           Case{"--set control.latency=-0.1", "quadmr: control.latency: "},
           Case{"--set control.rate=0", "control.rate"},
           Case{"--set predictor=mr-euler-forward --set dt_m=0.013",
                "control.dt_m: must be a positive multiple of"},
       }) {
    TempDir dir;
    const auto r = RunCli(std::string("control ") + c.sets + " --set t_final=2 --out " +
                          dir.file("run"));
    EXPECT_EQ(r.exit_code, 2) << c.sets << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.sets << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("run"))) << "refused before any work: " << c.sets;
  }
}

TEST(ControlCli, HelpListsThePredictorsTheVehicleModelsAndTheSettings) {
  const auto r = RunCli("control --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& name : PredictorNames())
    EXPECT_NE(r.output.find("    " + name + ": "), std::string::npos) << name;
  EXPECT_NE(r.output.find("quadrotor, quadrotor-rotors"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("latency"), std::string::npos);
  EXPECT_NE(r.output.find("--set"), std::string::npos);
}

TEST(ControlCli, SigintWhileRunningIsExit130AndWritesNoFile) {
  // 40 seeds of 300 s: some seconds of work, signalled after one.
  TempDir dir;
  const std::string out = dir.file("run");
  std::vector<std::string> args = {quadmr::testing::CliPath(), "control", "--set", "t_final=300", "--set",
                                   "seeds=40", "--out", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, dir.file("log").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, quadmr::testing::CliPath(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(std::filesystem::exists(out + "/runs.csv"));
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
}

}  // namespace
}  // namespace quadmr::control
