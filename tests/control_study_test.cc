// `quadmr study control` in-process on a tiny configuration: the files of SPEC 6.3, and
// summary.json recomputed from runs.csv gives the same numbers bit for bit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "core/errors.h"
#include "simulation/config.h"
#include "control/statistics.h"
#include "studies/studies.h"
#include "test_util.h"

namespace quadmr {
namespace {

struct StudyRun {
  // Owned by the run: each test (a process of its own under ctest -j) gets a fresh
  // random directory, removed when the run goes. A name from gtest's random_seed() was
  // time-based, and two tests started in the same millisecond removed each other's files.
  std::shared_ptr<testing::TempDir> temp;
  std::filesystem::path dir;
  nlohmann::json summary;
};

StudyRun RunTinyStudy(const std::vector<std::string>& sets) {
  Registry registry = Registry::BuiltIn();
  const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
  auto temp = std::make_shared<testing::TempDir>();
  const std::filesystem::path dir = temp->path();
  Progress progress(/*quiet=*/true);
  StudyContext ctx{registry, config, dir, dir.parent_path(), /*quick=*/true, progress};
  RunControlStudy(ctx);
  StudyRun run{temp, dir, nlohmann::json::parse(std::ifstream(dir / "summary.json"))};
  return run;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  return cells;
}

TEST(ControlStudy, SummaryStandsARecomputationFromRunsCsv) {
  const StudyRun run =
      RunTinyStudy({"control.seeds=4", "control.t_final=3.0", "control.dt_m=[0.05, 0.1, 0.2]",
                    "control.extras=[\"latency\"]", "control.latencies=[0.2]",
                    "control.wide_dt_m=[0.2]"});  // nothing above 0.2: no widening here
  std::ifstream runs(run.dir / "runs.csv");
  std::string line;
  std::getline(runs, line);
  ASSERT_EQ(line.rfind("setting,seed,rmse_x,iae_x,", 0), 0u) << line;
  // Seeds 0, 1 select, seeds 2, 3 test (disjoint halves, recorded).
  EXPECT_EQ(run.summary["selection_seeds"], nlohmann::json({0, 1}));
  EXPECT_EQ(run.summary["test_seeds"], nlohmann::json({2, 3}));
  std::map<std::string, std::vector<double>> rmse, iae, rmse_sel;
  std::set<int> seeds;
  while (std::getline(runs, line)) {
    const auto cells = SplitCsvLine(line);
    const int seed = std::stoi(cells[1]);
    seeds.insert(seed);
    (seed >= 2 ? rmse : rmse_sel)[cells[0]].push_back(std::stod(cells[2]));
    if (seed >= 2) iae[cells[0]].push_back(std::stod(cells[3]));
    EXPECT_EQ(cells[10], "ok");
  }
  EXPECT_EQ(seeds, (std::set<int>{0, 1, 2, 3}));
  const std::set<std::string> expected = {"no-model",
                                          "dt_m=0.05",
                                          "dt_m=0.10",
                                          "dt_m=0.20",
                                          "latency=0.2/no-model",
                                          "latency=0.2/dt_m=0.05",
                                          "latency=0.2/dt_m=0.10",
                                          "latency=0.2/dt_m=0.20",
                                          "latency=0.2/predictor=replay"};
  std::set<std::string> got;
  for (const auto& [name, values] : rmse) {
    got.insert(name);
    EXPECT_EQ(values.size(), 2u) << name;
  }
  EXPECT_EQ(got, expected);

  // The best setting is the paper-sweep setting of lowest mean RMSE on the selection
  // seeds; the comparison uses the test seeds only.
  const std::string best = run.summary["best_setting"];
  const std::vector<std::pair<double, std::string>> sweep = {
      {0.05, "dt_m=0.05"}, {0.1, "dt_m=0.10"}, {0.2, "dt_m=0.20"}};
  std::string lowest = sweep[0].second;
  for (const auto& [d, name] : sweep)
    if (control::Mean(rmse_sel[name]) < control::Mean(rmse_sel[lowest])) lowest = name;
  EXPECT_EQ(best, lowest);
  for (const auto& [key, values] : {std::pair{"rmse", &rmse}, std::pair{"iae", &iae}}) {
    const control::WelchComparison c =
        control::WelchOneSided((*values)["no-model"], (*values)[best]);
    const auto& s = run.summary["comparison"][key];
    EXPECT_EQ(s["without_mean"].get<double>(), c.without_mean) << key;
    EXPECT_EQ(s["with_mean"].get<double>(), c.with_mean) << key;
    EXPECT_EQ(s["improvement_percent"].get<double>(), c.improvement_percent) << key;
    EXPECT_EQ(s["t"].get<double>(), c.t) << key;
    EXPECT_EQ(s["dof"].get<double>(), c.dof) << key;
    EXPECT_EQ(s["p"].get<double>(), c.p) << key;
    EXPECT_EQ(s["diff_mean"].get<double>(), c.diff_mean) << key;
    EXPECT_EQ(s["ci95_low"].get<double>(), c.ci95_low) << key;
    EXPECT_EQ(s["ci95_high"].get<double>(), c.ci95_high) << key;
    EXPECT_LT(s["ci95_low"].get<double>(), s["diff_mean"].get<double>()) << key;
    EXPECT_EQ(s["p_text"].get<std::string>(), control::FormatP(c.p)) << key;
    // One sign convention: reduction > 0 = lower with the model; its interval is
    // diff_mean's over the no-model mean, the bounds swapped.
    EXPECT_EQ(s["reduction_percent"].get<double>(), c.improvement_percent) << key;
    EXPECT_DOUBLE_EQ(s["reduction_ci95_low"].get<double>(), -100.0 * c.ci95_high / c.without_mean);
    EXPECT_DOUBLE_EQ(s["reduction_ci95_high"].get<double>(), -100.0 * c.ci95_low / c.without_mean);
    EXPECT_DOUBLE_EQ(s["p_two_sided"].get<double>(), 2.0 * std::min(c.p, 1.0 - c.p)) << key;
  }
  EXPECT_TRUE(run.summary["convention"].is_string());
  // The plateau: every other Delta t_m against the best on the test seeds (Welch); a tie
  // when the 95 % interval contains 0; the run of ties around the best along Delta t_m.
  const auto& plateau = run.summary["plateau"];
  EXPECT_EQ(plateau["best_setting"], best);
  std::vector<bool> tie;
  size_t at = 0;
  for (size_t k = 0; k < sweep.size(); ++k) {
    if (sweep[k].second == best) {
      at = k;
      tie.push_back(true);
      continue;
    }
    const control::WelchComparison c = control::WelchOneSided(rmse[best], rmse[sweep[k].second]);
    tie.push_back(!(c.ci95_high < 0) && !(c.ci95_low > 0));
    bool found = false;
    for (const auto& m : plateau["candidates"])
      if (m["setting"] == sweep[k].second) {
        found = true;
        EXPECT_EQ(m["tie"].get<bool>(), tie.back()) << sweep[k].second;
        EXPECT_EQ(m["diff_mean"].get<double>(), c.diff_mean) << sweep[k].second;
      }
    EXPECT_TRUE(found) << sweep[k].second;
  }
  size_t lo = at, hi = at;
  while (lo > 0 && tie[lo - 1]) --lo;
  while (hi + 1 < sweep.size() && tie[hi + 1]) ++hi;
  EXPECT_EQ(plateau["dt_m_low"].get<double>(), sweep[lo].first);
  EXPECT_EQ(plateau["dt_m_high"].get<double>(), sweep[hi].first);
  // error_x.csv: e_x(t) of one seed for every setting, long format.
  std::ifstream err(run.dir / "error_x.csv");
  std::getline(err, line);
  EXPECT_EQ(line, "setting,t,e_x");
  std::set<std::string> traced;
  while (std::getline(err, line)) traced.insert(SplitCsvLine(line)[0]);
  EXPECT_EQ(traced, expected);
  std::filesystem::remove_all(run.dir);
}

// The predictors family of issue 13 and the cost runs, on one cell: every predictor's
// setting exists, the zero-latency cell is marked phase lead, each predictor has its
// comparison, and predictor_cost.csv has a row per predictor and per point of the H
// sweep with a measured time within the 25 ms budget.
TEST(ControlStudy, PredictorsFamilyAndCostRunsWriteWhatTheyPromise) {
  const StudyRun run = RunTinyStudy(
      {"control.seeds=4", "control.t_final=2.0", "control.dt_m=[0.1]",
       "control.extras=[\"predictors\", \"cost\"]", "control.predictor_latencies=[0.0]",
       "control.predictor_missions=[\"step\"]", "control.predictor_loops=[\"p\", \"pd\"]",
       "control.predictor_dt_m=[0.1]", "control.cost_H=[0.005, 0.025]", "control.cost_seeds=1",
       "control.predictor_seeds=6"});
  const std::string g = "predictors=step:p:0";
  std::set<std::string> names;
  for (const auto& [name, _] : run.summary["settings"].items()) names.insert(name);
  for (const char* v : {"/no-model", "/dt_m=0.10", "/rk4/dt_m=0.10", "/euler/dt_m=0.10",
                        "/kinematic/dt_m=0.10", "/predictor=replay"})
    EXPECT_TRUE(names.count(g + v)) << g + v;
  const auto& group = run.summary["groups"][0];
  EXPECT_EQ(group["group"], g);
  // Its own seeds (6 runs): 0-2 select, 3-5 test.
  EXPECT_EQ(run.summary["settings"][g + "/no-model"]["runs"], 6);
  EXPECT_EQ(group["selection_seeds"], nlohmann::json({0, 1, 2}));
  EXPECT_EQ(group["test_seeds"], nlohmann::json({3, 4, 5}));
  EXPECT_EQ(group["runs_per_setting"], 6);
  EXPECT_EQ(run.summary["predictors_runs_per_setting"], 6);
  EXPECT_EQ(group["phase_lead"], true);
  ASSERT_EQ(run.summary["phase_lead"].size(), 2u);  // the p and the pd cell
  EXPECT_EQ(run.summary["phase_lead"][0]["group"], g);
  EXPECT_EQ(run.summary["phase_lead"][0]["comparison"], group["comparison"]);
  EXPECT_EQ(group["tags"]["mission"], "step");
  for (const char* p : {"mr-euler-forward", "rk4", "euler", "kinematic", "replay"})
    EXPECT_TRUE(group["predictors"][p]["comparison"]["rmse"].contains("ci95_high")) << p;

  std::ifstream cost(run.dir / "predictor_cost.csv");
  std::string line;
  std::getline(cost, line);
  EXPECT_EQ(line.rfind("predictor,sweep,latency,H,dt_m,tick_us_median,", 0), 0u) << line;
  std::map<std::string, int> rows;
  while (std::getline(cost, line)) {
    const auto cells = SplitCsvLine(line);
    ++rows[cells[0] + "/" + cells[1]];
    const double share = std::stod(cells[7]);
    EXPECT_GT(share, 0.0) << line;
    EXPECT_LT(share, 1.0) << line;
  }
  for (const char* p : {"none", "mr-euler-forward", "rk4", "euler", "kinematic", "replay"})
    EXPECT_EQ(rows[std::string(p) + "/latency"], 1) << p;
  for (const char* p : {"mr-euler-forward", "rk4", "euler"})
    EXPECT_EQ(rows[std::string(p) + "/H"], 2) << p;
  for (const char* p : {"none", "mr-euler-forward", "rk4", "euler", "kinematic", "replay"})
    EXPECT_EQ(rows[std::string(p) + "/noise-free"], 1) << p;

  // Attribution: both cells ran every predictor; each gap is the predictor's reduction
  // less mr-euler-forward's, as the group says; PD without a model against the P cell's
  // best, on the P cell's test seeds, recomputed from runs.csv.
  const auto& attribution = run.summary["attribution"];
  ASSERT_EQ(attribution["cells"].size(), 2u);
  for (const auto& cell : attribution["cells"]) {
    const auto& per = run.summary["groups"][cell["group"] == g ? 0 : 1]["predictors"];
    auto reduction = [&](const char* p) {
      return per[p]["comparison"]["rmse"]["reduction_percent"].get<double>();
    };
    EXPECT_DOUBLE_EQ(cell["rk4"]["gap_points"].get<double>(),
                     reduction("rk4") - reduction("mr-euler-forward"));
    EXPECT_TRUE(cell["euler"]["vs_mr_euler_forward"].contains("verdict"));
  }
  std::map<std::string, std::vector<double>> test_rmse;
  std::ifstream runs(run.dir / "runs.csv");
  std::getline(runs, line);
  while (std::getline(runs, line)) {
    const auto cells = SplitCsvLine(line);
    if (std::stoi(cells[1]) >= 3) test_rmse[cells[0]].push_back(std::stod(cells[2]));
  }
  const auto& pd = attribution["pd_without_model_vs_p_with_predictor"]["cells"];
  ASSERT_EQ(pd.size(), 1u);
  const auto& c = pd[0]["comparison"];
  EXPECT_EQ(c["without_setting"], group["best_setting"]);
  EXPECT_EQ(c["with_setting"], "predictors=step:pd:0/no-model");
  const control::WelchComparison w = control::WelchOneSided(
      test_rmse[group["best_setting"].get<std::string>()], test_rmse["predictors=step:pd:0/no-model"]);
  EXPECT_EQ(c["diff_mean"].get<double>(), w.diff_mean);
  EXPECT_EQ(c["p"].get<double>(), w.p);
  EXPECT_TRUE(run.summary["predictor_cost"]["rk4"]["integration_error"].contains("rhs_per_tick"));
  std::filesystem::remove_all(run.dir);
}

// At 0.3 s latency the P loop's best Delta t_m is beyond 0.1 s: a sweep of 0.05 and
// 0.1 has its best at the upper edge, so the study runs it again at the wide values
// above, within the group, and the summary then reads the wider sweep.
TEST(ControlStudy, ASweepWhoseBestIsItsLargestValueIsWidened) {
  const StudyRun run = RunTinyStudy({"control.seeds=4", "control.t_final=4.0",
                                     "control.dt_m=[0.05, 0.1]", "control.wide_dt_m=[0.2, 0.3]",
                                     "control.extras=[\"latency\"]", "control.latencies=[0.3]"});
  std::vector<std::string> order;
  for (const auto& name : run.summary["settings"].items()) order.push_back(name.key());
  const auto& s = run.summary["settings"];
  EXPECT_TRUE(s.contains("latency=0.3/dt_m=0.20"));
  EXPECT_TRUE(s.contains("latency=0.3/dt_m=0.30"));
  EXPECT_FALSE(s.contains("dt_m=0.20"));  // the paper's own sweep is not widened
  const auto& group = run.summary["groups"][0];
  EXPECT_EQ(group["group"], "latency=0.3");
  EXPECT_GT(group["best_dt_m"].get<double>(), 0.1);
  std::ifstream runs(run.dir / "runs.csv");
  std::string line, last_group;
  std::getline(runs, line);
  std::vector<std::string> groups;  // the widened rows sit with their group
  while (std::getline(runs, line)) {
    const std::string name = SplitCsvLine(line)[0];
    const std::string g = name.find('/') == std::string::npos ? "" : name.substr(0, name.find('/'));
    if (groups.empty() || groups.back() != g) groups.push_back(g);
  }
  EXPECT_EQ(groups, (std::vector<std::string>{"", "latency=0.3"}));
  std::filesystem::remove_all(run.dir);
}

// The study flies the config's model when the control application has a vehicle for
// it: quadrotor-rotors' runs differ from the quadrotor's with the same seeds (the rotor
// lag is in the loop), and the resolved settings name it.  A model without an onboard
// vehicle (swarm, as `study all --set model=swarm` passes it) leaves the quadrotor flying,
// with a note naming the model and the vehicle models.
nlohmann::json ResolvedControlSettings(const std::vector<std::string>& sets) {
  Registry registry = Registry::BuiltIn();
  const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
  Progress progress(/*quiet=*/true);
  StudyContext ctx{registry, config, {}, {}, /*quick=*/true, progress};
  ctx.check_only = true;
  RunControlStudy(ctx);
  return ctx.meta["resolved"];
}

TEST(ControlStudy, FliesTheConfigsVehicleModelAndNotesAModelWithoutOne) {
  const std::vector<std::string> tiny = {"control.seeds=4", "control.t_final=2.0",
                                         "control.dt_m=[0.1]", "control.extras=none"};
  auto with = [&](const std::string& model) {
    std::vector<std::string> sets = tiny;
    sets.push_back("model=" + model);
    return sets;
  };
  EXPECT_EQ(ResolvedControlSettings(with("quadrotor-rotors"))["vehicle_model"],
            "quadrotor-rotors");
  const nlohmann::json on_swarm = ResolvedControlSettings(with("swarm"));
  EXPECT_EQ(on_swarm["vehicle_model"], "quadrotor");
  const std::string note = on_swarm.value("vehicle_note", "");
  EXPECT_NE(note.find("'swarm'"), std::string::npos) << note;
  EXPECT_NE(note.find("quadrotor-rotors"), std::string::npos) << note;

  const StudyRun rotors = RunTinyStudy(with("quadrotor-rotors"));
  const StudyRun rigid = RunTinyStudy(with("quadrotor"));
  auto first_rmse = [](const StudyRun& run) {
    std::ifstream runs(run.dir / "runs.csv");
    std::string line;
    std::getline(runs, line);
    std::getline(runs, line);
    const auto cells = SplitCsvLine(line);
    EXPECT_EQ(cells[10], "ok") << line;
    return std::stod(cells[2]);
  };
  const double rmse_rotors = first_rmse(rotors), rmse_rigid = first_rmse(rigid);
  EXPECT_GT(rmse_rotors, 0.0);
  EXPECT_NE(rmse_rotors, rmse_rigid);
}

TEST(ControlStudy, BadNewSettingsNameTheFieldAndTheChoices) {
  for (const auto& [set, field, choice] :
       {std::tuple{"control.predictor_loops=[\"pid\"]", "control.predictor_loops", "pd"},
        std::tuple{"control.predictor_missions=[\"loop\"]", "control.predictor_missions",
                   "figure-eight"},
        std::tuple{"control.extras=[\"predictor-s\"]", "control.extras", "predictors"}}) {
    try {
      RunTinyStudy({set});
      ADD_FAILURE() << "no error for " << set;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(field), std::string::npos) << what;
      EXPECT_NE(what.find(choice), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  EXPECT_THROW(RunTinyStudy({"control.seeds=3"}), InputError);  // halves need 2 runs each
}

TEST(ControlStudy, RejectsUnknownKeysListingTheValidOnes) {
  try {
    RunTinyStudy({"control.sedes=3"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sedes"), std::string::npos) << what;
    EXPECT_NE(what.find("seeds"), std::string::npos) << what;
  }
  EXPECT_THROW(RunTinyStudy({"control.dt_m=[0.0123]"}), InputError);  // not a multiple of H
  EXPECT_THROW(RunTinyStudy({"control.vehicle=\"quad\""}), InputError);
}

}  // namespace
}  // namespace quadmr
