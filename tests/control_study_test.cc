// `quadmr study control` in-process on a tiny configuration: the files of SPEC 6.3, and
// summary.json recomputed from runs.csv gives the same numbers bit for bit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "simulation/config.h"
#include "core/errors.h"
#include "studies/control/statistics.h"
#include "studies/studies.h"

namespace quadmr {
namespace {

struct StudyRun {
  std::filesystem::path dir;
  nlohmann::json summary;
};

StudyRun RunTinyStudy(const std::vector<std::string>& sets) {
  Registry registry = Registry::BuiltIn();
  const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("quadmr_control_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Progress progress(/*quiet=*/true);
  StudyContext ctx{registry, config, dir, dir.parent_path(), /*quick=*/true, progress};
  RunControlStudy(ctx);
  StudyRun run{dir, nlohmann::json::parse(std::ifstream(dir / "summary.json"))};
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
      RunTinyStudy({"control.seeds=3", "control.t_final=3.0", "control.dt_m=[0.1, 0.2]",
                    "control.extras=[\"latency\"]", "control.latencies=[0.2]"});
  std::ifstream runs(run.dir / "runs.csv");
  std::string line;
  std::getline(runs, line);
  ASSERT_EQ(line.rfind("setting,seed,rmse_x,iae_x,", 0), 0u) << line;
  std::map<std::string, std::vector<double>> rmse, iae;
  while (std::getline(runs, line)) {
    const auto cells = SplitCsvLine(line);
    rmse[cells[0]].push_back(std::stod(cells[2]));
    iae[cells[0]].push_back(std::stod(cells[3]));
    EXPECT_EQ(cells[10], "ok");
  }
  const std::set<std::string> expected = {"no-model",
                                          "dt_m=0.10",
                                          "dt_m=0.20",
                                          "latency=0.2/no-model",
                                          "latency=0.2/dt_m=0.10",
                                          "latency=0.2/dt_m=0.20",
                                          "latency=0.2/predictor=replay"};
  std::set<std::string> got;
  for (const auto& [name, values] : rmse) {
    got.insert(name);
    EXPECT_EQ(values.size(), 3u) << name;
  }
  EXPECT_EQ(got, expected);

  // The best setting is the paper-sweep setting of lowest mean RMSE.
  const std::string best = run.summary["best_setting"];
  const double m1 = control::Mean(rmse["dt_m=0.10"]), m2 = control::Mean(rmse["dt_m=0.20"]);
  EXPECT_EQ(best, m1 <= m2 ? "dt_m=0.10" : "dt_m=0.20");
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
  }
  // error_x.csv: e_x(t) of one seed for every setting, long format.
  std::ifstream err(run.dir / "error_x.csv");
  std::getline(err, line);
  EXPECT_EQ(line, "setting,t,e_x");
  std::set<std::string> traced;
  while (std::getline(err, line)) traced.insert(SplitCsvLine(line)[0]);
  EXPECT_EQ(traced, expected);
  std::filesystem::remove_all(run.dir);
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
