// The run studies (worst-variable, speedup, work-precision) and what they share: the
// SPEC 3 metrics on hand-made trajectories, the sampled references, the Pareto
// summaries, and each study's --quick run writing the files of SPEC 6.3.

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include "simulation/config.h"
#include "studies/runs/pareto.h"
#include "studies/runs/run_support.h"
#include "studies/study_common.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::RunCli;
using testing::TempDir;

// --- a study's settings table (SPEC 6.2) ----------------------------------------

Config ConfigWith(const std::vector<std::string>& sets) {
  const Registry registry = Registry::BuiltIn();
  return ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(StudySettings, ReadsScalarsArraysAndDefaultsAndRecordsWhatItUsed) {
  const Config c = ConfigWith({"table2.runs=4", "table2.H_set=[0.1, 0.05]", "table2.m_set=2",
                               "table2.strategies=forward"});
  StudySettings s(c, "table2", {"H_set", "m_set", "runs", "strategies", "t_final"});
  EXPECT_EQ(s.Integer("runs", 10), 4);
  EXPECT_EQ(s.Numbers("H_set", {1.0}), (std::vector<double>{0.1, 0.05}));
  EXPECT_EQ(s.Integers("m_set", {1}), (std::vector<int>{2}));  // a scalar is a one-item list
  EXPECT_EQ(s.Strings("strategies", {}), (std::vector<std::string>{"forward"}));
  EXPECT_EQ(s.Number("t_final", 5.0), 5.0);  // not given: the default
  EXPECT_EQ(s.resolved()["t_final"], 5.0);
  EXPECT_EQ(s.resolved()["H_set"], nlohmann::json::array({0.1, 0.05}));
}

TEST(StudySettings, BadValuesNameTheStudyKeyAsConfigKeysDo) {
  const std::vector<std::string> valid = {"H_set", "m_set", "runs", "strategies"};
  auto error = [&](const std::string& set, auto read) {
    return ErrorOf([&] {
      const Config c = ConfigWith({set});  // StudySettings reads c's table in place
      StudySettings s(c, "table2", valid);
      read(s);
    });
  };
  EXPECT_EQ(error("table2.runs=2.5", [](StudySettings& s) { s.Integer("runs", 1); }),
            "table2.runs: must be a whole number (got 2.5)");
  EXPECT_EQ(error("table2.H_set=[0.1, nan]", [](StudySettings& s) { s.Numbers("H_set", {}); }),
            "table2.H_set: must be a finite number (got nan)");
  EXPECT_EQ(error("table2.m_set=[]", [](StudySettings& s) { s.Integers("m_set", {1}); }),
            "table2.m_set: must not be empty");
  EXPECT_EQ(error("table2.strategies=[1]", [](StudySettings& s) { s.Strings("strategies", {}); }),
            "table2.strategies: expected a string (got integer)");
  EXPECT_EQ(error("table2.step=1", [](StudySettings&) {}),
            "table2 key: unknown value 'step' (valid: H_set, m_set, runs, strategies)");
}

// --- SPEC 3 metrics ---------------------------------------------------------------

TEST(Metrics, MaxPositionRelativeErrorIsLargestPositionGapOverLargestReferenceNorm) {
  Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(3, 4), y = ref;
  ref.row(1) << 3, 4, 0, 9;   // |s| = 5 (the 4th column is not a position)
  ref.row(2) << 0, 0, 10, 9;  // |s| = 10: the denominator
  y = ref;
  y.row(1) << 3, 4, 2, -100;  // gap 2
  y.row(2) << 1, 0, 10, 0;    // gap 1
  EXPECT_DOUBLE_EQ(MaxPositionRelativeError(y, ref), 2.0 / 10.0);
}

TEST(Metrics, GlobalStateErrorScalesEachComponentByItsReferenceMaximum) {
  Eigen::MatrixXd ref(2, 2), y(2, 2);
  ref << 1, 0,
         -2, 0;                // scales: 2 + 1e-3 and 0 + 1e-3
  y << 1.5, 0,
       -2, 1e-5;
  EXPECT_DOUBLE_EQ(GlobalStateError(y, ref), std::max(0.5 / 2.001, 1e-5 / 1e-3));
}

TEST(Metrics, NormalisedMaeDividesByTheReferenceRangeAndOneForAConstant) {
  Eigen::MatrixXd ref(4, 2), y(4, 2);
  ref << 0, 7,
         1, 7,
         2, 7,
         4, 7;                 // range 4; constant 7
  y = ref;
  y(0, 0) += 1;
  y(3, 0) -= 1;                // |err| = 1, 0, 0, 1 -> mean 0.5, / 4
  y(1, 1) += 0.4;              // constant: normalised by 1 -> 0.1
  const Eigen::VectorXd mae = NormalisedMae(y, ref);
  EXPECT_DOUBLE_EQ(mae[0], 0.125);
  EXPECT_NEAR(mae[1], 0.1, 1e-15);
}

// --- References and strategy names -------------------------------------------------

TEST(References, PaperReferenceSampledAtHIsBitForBitTheRunOnThatMesh) {
  const Registry registry = Registry::BuiltIn();
  const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, {"t_final=1.0"}));
  const auto problem = BuildProblem(registry, config);
  const References refs(*problem, /*with_exact=*/false);
  const RunResult direct = PaperReference(*problem, 0.05);
  ASSERT_TRUE(direct.status.ok);
  EXPECT_EQ(refs.Paper(0.05), direct.y);
  EXPECT_THROW(RequireSampleable("field", 0.0125, *problem), InputError);
  EXPECT_THROW(RequireSampleable("field", 0.3, *problem), InputError);  // 1 / 0.3 not whole
}

TEST(Strategies, ShortAndIntegratorNamesMapBothWaysAndOthersAreRejected) {
  EXPECT_EQ(StrategyIntegrator("f", "forward"), "mr-euler-forward");
  EXPECT_EQ(StrategyIntegrator("f", "mr-euler-interp"), "mr-euler-interp");
  EXPECT_EQ(StrategyShortName("mr-euler-backward"), "backward");
  try {
    StrategyIntegrator("speedup.strategy", "sideways");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("speedup.strategy"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("backward"), std::string::npos);
  }
}

// --- Pareto summaries ---------------------------------------------------------------

TEST(Pareto, FrontKeepsPointsNoOtherBeatsInBothCostAndError) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<CostPoint> p = {{"a", 1, 1e-1}, {"a", 2, 1e-3}, {"b", 3, 1e-2},
                                    {"b", 4, 1e-5}, {"c", 0.5, inf}, {"c", 2, 1e-3}};
  EXPECT_EQ(ParetoFront(p), (std::vector<size_t>{0, 1, 3}));
}

TEST(Pareto, CheapestPerDecadeNamesTheRunnerUpOfAnotherMethod) {
  const std::vector<CostPoint> p = {{"a", 1, 5e-2}, {"a", 2, 5e-4}, {"b", 3, 5e-3},
                                    {"b", 10, 5e-5}};
  const auto c = CheapestPerDecade(p);
  ASSERT_EQ(c.size(), 5u);  // 1, 1e-1, 1e-2, 1e-3, 1e-4
  EXPECT_DOUBLE_EQ(c[0].target, 1.0);
  EXPECT_EQ(c[0].best, 0u);
  EXPECT_EQ(c[0].runner_up, 2u);
  EXPECT_EQ(c[2].best, 1u);  // <= 1e-2: a at cost 2 beats b at cost 3
  EXPECT_EQ(c[2].runner_up, 2u);
  EXPECT_EQ(c[4].best, 3u);  // <= 1e-4: only b reaches it
  EXPECT_FALSE(c[4].runner_up.has_value());
}

// --- --quick runs --------------------------------------------------------------------

void ExpectColumns(const testing::Csv& csv, const std::vector<std::string>& cols) {
  for (const auto& c : cols) EXPECT_GE(csv.column(c), 0) << c;
}

TEST(WorstVariableQuick, WritesMaeOfEveryStateAndTheWorstTrajectory) {
  TempDir dir;
  const auto r = RunCli("study worst-variable --quick --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto mae = ReadCsv(dir.file("worst-variable/mae.csv"));
  ExpectColumns(mae, {"state", "mae", "mae_units", "worst"});
  ASSERT_EQ(mae.rows.size(), 12u);
  const auto traj = ReadCsv(dir.file("worst-variable/trajectory.csv"));
  EXPECT_EQ(traj.header, (std::vector<std::string>{"t", "state", "baseline", "multirate"}));
  std::string worst;
  double worst_mae = -1;
  for (const auto& row : mae.rows)
    if (std::stod(row[1]) > worst_mae) worst_mae = std::stod(row[1]), worst = row[0];
  ASSERT_FALSE(traj.rows.empty());
  EXPECT_EQ(traj.rows.front()[1], worst);
  EXPECT_EQ(traj.rows.back()[0], "5");
}

TEST(SpeedupQuick, WritesInterleavedRunsAndASummaryWithTheSaving) {
  TempDir dir;
  const auto r = RunCli("study speedup --quick --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto runs = ReadCsv(dir.file("speedup/runs.csv"));
  EXPECT_EQ(runs.header, (std::vector<std::string>{"method", "run", "time_us"}));
  ASSERT_EQ(runs.rows.size(), 6u);  // 3 runs each, A B A B A B
  for (size_t i = 0; i < runs.rows.size(); ++i)
    EXPECT_EQ(runs.rows[i][0], i % 2 ? "mr-euler-forward/m=4" : "rk4");
  nlohmann::json s;
  std::ifstream(dir.file("speedup/summary.json")) >> s;
  ASSERT_TRUE(s.contains("saving_percent"));
  const auto& rk4 = s["methods"]["rk4"];
  const auto& mr = s["methods"]["mr-euler-forward/m=4"];
  EXPECT_NEAR(s["saving_percent"].get<double>(),
              100 * (1 - mr["mean_us"].get<double>() / rk4["mean_us"].get<double>()), 1e-9);
  // By components: RK4 makes 4 x 12 per 1 ms step; the multirate scheme 8 slow every
  // 4 ms and 4 fast every 1 ms: 1 - (2 + 4) / 48.
  EXPECT_NEAR(s["saving_percent_rhs"].get<double>(), 100 * (1 - 6.0 / 48.0), 1e-9);
  EXPECT_GT(s["e_pos_paper"].get<double>(), 0);
  EXPECT_LT(s["e_pos_paper"].get<double>(), 0.1);
  EXPECT_GT(s["e_pos_exact"].get<double>(), 0);
}

TEST(WorkPrecisionQuick, WritesEveryPointWithStatusAndAParetoSummary) {
  TempDir dir;
  const auto r = RunCli("study work-precision --quick --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto pts = ReadCsv(dir.file("work-precision/points.csv"));
  const std::vector<std::string> first = {"method", "partition", "parameter", "error",
                                          "time_us", "rhs_evals", "status"};
  ASSERT_GE(pts.header.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(pts.header.begin(), pts.header.begin() + 7), first);
  const int scenario = pts.column("scenario"), method = pts.column("method"),
            partition = pts.column("partition");
  ASSERT_GE(scenario, 0);
  std::set<std::string> scenarios, methods, mr_partitions;
  for (const auto& row : pts.rows) {
    scenarios.insert(row[static_cast<size_t>(scenario)]);
    methods.insert(row[static_cast<size_t>(method)]);
    if (row[0] == "mr-euler-forward/m=8") mr_partitions.insert(row[static_cast<size_t>(partition)]);
    EXPECT_TRUE(row[6] == "ok" || row[6] == "failed") << row[6];
  }
  EXPECT_EQ(scenarios, (std::set<std::string>{"step", "aggressive"}));
  for (const char* m : {"rk4", "euler", "mr-euler-interp/m=2", "mr-euler-backward/m=4",
                        "arkode-erk/DORMAND_PRINCE_7_4_5", "arkode-erk/BOGACKI_SHAMPINE_4_2_3",
                        "arkode-mri/MIS_KW3", "arkode-mri/MRI_GARK_ERK45a", "cvode/BDF"})
    EXPECT_TRUE(methods.count(m)) << m;
  const Registry registry = Registry::BuiltIn();
  for (const auto& p : registry.partition_names("quadrotor")) EXPECT_TRUE(mr_partitions.count(p)) << p;
  const auto pareto = ReadCsv(dir.file("work-precision/pareto.csv"));
  ExpectColumns(pareto, {"scenario", "cost_measure", "kind", "error_target", "method", "error",
                         "runner_up", "factor"});
  EXPECT_FALSE(pareto.rows.empty());
}

}  // namespace
}  // namespace quadmr
