// The run studies (worst-variable, speedup, work-precision) and what they share: the
// SPEC 3 metrics on hand-made trajectories, the sampled references, the Pareto
// summaries, and each study's --quick run writing the files of SPEC 6.3.

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "evaluation/metrics.h"
#include "evaluation/references.h"
#include "simulation/config.h"
#include "comparison/crossover_bands.h"
#include "comparison/equal_accuracy.h"
#include "comparison/kpr_orders.h"
#include "comparison/pareto.h"
#include "comparison/run_support.h"
#include "comparison/scenario_variants.h"
#include "studies/studies.h"
#include "studies/study.h"
#include "output/study_common.h"
#include "study_run.h"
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

TEST(Pareto, MethodFamiliesGroupTheSettingsOfOneMethod) {
  EXPECT_EQ(MethodFamily("mr-euler-forward/m=4"), "mr-euler");
  EXPECT_EQ(MethodFamily("mr-euler-interp/m=2"), "mr-euler");
  EXPECT_EQ(MethodFamily("arkode-mri/MIS_KW3"), "arkode-mri");
  EXPECT_EQ(MethodFamily("arkode-erk/DORMAND_PRINCE_7_4_5"), "arkode-erk");
  EXPECT_EQ(MethodFamily("cvode/BDF"), "cvode");
  EXPECT_EQ(MethodFamily("rk4"), "rk4");
}

// --- equal accuracy (SPEC 3) --------------------------------------------------------

TEST(EqualAccuracy, LogLogInterpolationIsExactOnAPowerLaw) {
  // RK4-like: error = 3 h^4, cost = 2 / h.  At error e: h = (e / 3)^(1/4), cost = 2 / h.
  std::vector<SweepPoint> curve;
  for (double h : {0.1, 0.05, 0.02, 0.01, 0.005}) curve.push_back({h, 3 * std::pow(h, 4), 2 / h});
  const double target = 3 * std::pow(0.03, 4);  // between the swept 0.05 and 0.02
  const EqualAccuracy ea = InterpolateAtError(curve, target);
  ASSERT_TRUE(ea.h && ea.cost) << ea.note;
  EXPECT_NEAR(*ea.h, 0.03, 1e-12);
  EXPECT_NEAR(*ea.cost, 2 / 0.03, 1e-9);
  EXPECT_TRUE(ea.note.empty());
  EXPECT_NEAR(SavingPercent(50, 2 / 0.03), 25.0, 1e-9);
  // A swept point itself is hit exactly.
  EXPECT_NEAR(*InterpolateAtError(curve, 3 * std::pow(0.02, 4)).cost, 100, 1e-9);
}

TEST(EqualAccuracy, TighterThanTheSweepThereIsNoValueAndANoteSaysWhy) {
  std::vector<SweepPoint> curve = {{0.1, 1e-2, 10}, {0.01, 1e-6, 100}};
  const EqualAccuracy ea = InterpolateAtError(curve, 1e-7);
  EXPECT_FALSE(ea.h.has_value());
  EXPECT_FALSE(ea.cost.has_value());
  EXPECT_EQ(ea.miss, kMissNeverAccurate);
  EXPECT_NE(ea.note.find("never that accurate"), std::string::npos) << ea.note;
  // Looser than the sweep: the loosest run is already as accurate, its cost is the cost to
  // reach error <= 0.5 (SPEC 3's revised rule, no longer "not reached").
  const EqualAccuracy loose = InterpolateAtError(curve, 0.5);
  ASSERT_TRUE(loose.cost.has_value());
  EXPECT_EQ(*loose.cost, 10);
  EXPECT_EQ(*loose.h, 0.1);
  curve.push_back({0.001, std::numeric_limits<double>::infinity(), 1000});  // failed: skipped
  EXPECT_TRUE(InterpolateAtError(curve, 1e-4).cost.has_value());
  // One run exactly at the target: its cost.
  EXPECT_EQ(*InterpolateAtError({{0.1, 1e-2, 10}}, 1e-2).cost, 10);
}

// --- seeded scenario variants (robustness) -------------------------------------------

TEST(ScenarioVariants, SameSeedSameVariantWithinTheScalesAndTheProblemStartsThere) {
  const Registry registry = Registry::BuiltIn();
  const Config base = ParseConfig(registry, LoadConfigTable(std::nullopt, {}));  // step
  const VariantScales scales;
  const ScenarioVariant a = MakeVariant(registry, base, 7, scales);
  const ScenarioVariant b = MakeVariant(registry, base, 7, scales);
  const ScenarioVariant c = MakeVariant(registry, base, 8, scales);
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.psi_r, b.psi_r);
  EXPECT_NE(a.x0, c.x0);
  // step: y0 = 0, s_r = (1, 1, 1), psi_r = 0.5.
  for (double v : {a.x0, a.y0, a.z0}) EXPECT_LE(std::abs(v), scales.initial_position);
  EXPECT_LE(std::abs(a.psi0), scales.initial_yaw);
  for (double v : {a.x_r, a.y_r, a.z_r}) EXPECT_LE(std::abs(v - 1.0), scales.reference_position);
  EXPECT_LE(std::abs(a.psi_r - 0.5), scales.reference_yaw);
  const auto problem = BuildProblem(registry, a.config);
  const Eigen::VectorXd y0 = problem->initial_state();
  EXPECT_EQ(y0[0], a.x0);
  EXPECT_EQ(y0[2], a.z0);
  EXPECT_EQ(y0[8], a.psi0);  // psi is the 9th state
  EXPECT_EQ(y0[3], 0.0);     // velocities untouched
}

// --- kpr: SUNDIALS' published outputs ---------------------------------------------

TEST(KprOrders, ReadsThePublishedSettingsAndErrorOfExplicitSolveTypesOnly) {
  TempDir dir;
  auto write = [&](const std::string& name, const std::string& solver) {
    std::ofstream(dir.file(name)) << "    hs = 0.002\n    hf = 2e-05\n    G = -100\n    w = 100\n"
                                     "    e = 0.5\n    solver: " << solver << "\n"
                                     "   u error = 1e-10, v error = 2e-11, "
                                     "total error = 1.296e-10\n";
  };
  write("ark_kpr_mri_5_0.002.out", "exp-4/exp-4 (MRI-GARK-ERK45a / ERK-4-4)");
  write("ark_kpr_mri_0_0.002.out", "exp-3/exp-3 (standard MIS)");
  write("ark_kpr_mri_3_0.01.out", "exp-3/none (explicit slow, no fast)");
  write("other.out", "exp-3/exp-3 (standard MIS)");
  auto runs = ReadPublishedKpr(dir.path());
  std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) { return a.file < b.file; });
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].coupling, "MIS_KW3");
  EXPECT_EQ(runs[0].inner_table, "rk3");
  EXPECT_EQ(runs[1].coupling, "MRI_GARK_ERK45a");
  EXPECT_EQ(runs[1].inner_table, "rk4");
  EXPECT_DOUBLE_EQ(runs[1].hs, 0.002);
  EXPECT_DOUBLE_EQ(runs[1].hf, 2e-5);
  EXPECT_DOUBLE_EQ(runs[1].G, -100);
  EXPECT_DOUBLE_EQ(runs[1].total_error, 1.296e-10);
  EXPECT_TRUE(ReadPublishedKpr(dir.file("missing")).empty());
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

  // The paper's Fig. 3 is at its seventh test, H = 0.05: where the rule picks another H, the
  // same files at paper_H, with their MAE recomputable from trajectory_paper_H.csv's worst state.
  nlohmann::json meta;
  std::ifstream(dir.file("worst-variable/meta.json")) >> meta;
  const auto& st = meta["settings"];
  ASSERT_TRUE(st.contains("paper_H"));
  EXPECT_EQ(st["paper_H"]["H"].get<double>(), 0.05);
  if (st["configuration"]["H"].get<double>() != 0.05) {
    const auto mae_p = ReadCsv(dir.file("worst-variable/mae_paper_H.csv"));
    ASSERT_EQ(mae_p.rows.size(), 12u);
    const auto traj_p = ReadCsv(dir.file("worst-variable/trajectory_paper_H.csv"));
    ASSERT_FALSE(traj_p.rows.empty());
    EXPECT_EQ(traj_p.rows.front()[1], st["paper_H"]["state"].get<std::string>());
    EXPECT_NEAR(std::stod(traj_p.rows[1][0]) - std::stod(traj_p.rows[0][0]), 0.05, 1e-12);
    // Max-min normalised MAE of the worst state, from the trajectory file.
    double lo = 1e300, hi = -1e300, sum = 0;
    for (const auto& row : traj_p.rows) {
      lo = std::min(lo, std::stod(row[2]));
      hi = std::max(hi, std::stod(row[2]));
    }
    for (const auto& row : traj_p.rows)
      sum += std::abs(std::stod(row[3]) - std::stod(row[2])) / (hi - lo);
    EXPECT_NEAR(sum / static_cast<double>(traj_p.rows.size()), st["paper_H"]["mae"].get<double>(), 1e-9);
  }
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

  // SPEC 3: the saving at equal accuracy beside the equal-step one, in both metrics.
  const auto robust = ReadCsv(dir.file("speedup/robustness.csv"));
  ASSERT_EQ(robust.rows.size(), 2u);  // --quick: seeds 1 and 2
  for (const char* col : {"seed", "x0", "x_r", "saving_percent", "saving_percent_equal_accuracy",
                          "saving_percent_equal_accuracy_global", "e_pos_exact", "note"})
    EXPECT_GE(robust.column(col), 0) << col;
  EXPECT_NE(robust.rows[0][1], robust.rows[1][1]) << "two seeds, two initial states";
  const auto sweep = ReadCsv(dir.file("speedup/sweep.csv"));
  // SPEC 6.3's columns, then the appended cost beyond wall time (runs/cost_columns.h).
  EXPECT_EQ(sweep.header, (std::vector<std::string>{"method", "h", "e_pos", "global_error",
                                                    "time_us_median", "time_us_min", "runs",
                                                    "rhs_evals", "status", "rhs_full_equivalents",
                                                    "jacobian_evals", "linear_setups",
                                                    "linear_solves", "steps", "rejected_steps",
                                                    "overhead_us_per_step", "rhs_time_us"}));
  ASSERT_TRUE(s.contains("saving_percent_equal_accuracy"));
  ASSERT_TRUE(s.contains("saving_percent_equal_accuracy_global"));
  for (const char* key : {"equal_accuracy", "equal_accuracy_global"}) {
    const auto& ea = s[key];
    const std::string metric = ea["metric"];
    EXPECT_EQ(metric, std::string(key) == "equal_accuracy" ? "e_pos" : "global_error");
    EXPECT_EQ(ea["extrapolated"], false);
    EXPECT_EQ(ea["mr_error"].get<double>(),
              s[metric == "e_pos" ? "e_pos_exact" : "global_error_exact"].get<double>());
    for (const char* base : {"rk4", "euler"}) {
      const std::string b(base);
      ASSERT_TRUE(ea.contains(b + "_points")) << key;
      EXPECT_GE(ea[b + "_points"].size(), 2u);
      const auto& t = ea[b + "_time_us_interpolated"];
      if (t.is_null()) {  // outside the sweep: no value, and a note
        EXPECT_TRUE(ea["note"].is_string()) << key << " " << b;
        continue;
      }
      // The interpolated step lies between two swept steps whose errors bracket mr_error.
      const double e = ea["mr_error"], h = ea[b + "_h_interpolated"];
      bool bracketed = false;
      const auto& pts = ea[b + "_points"];
      for (size_t i = 0; i + 1 < pts.size(); ++i) {
        const double h0 = pts[i]["h"], h1 = pts[i + 1]["h"];
        if (pts[i][metric].is_null() || pts[i + 1][metric].is_null()) continue;
        const double e0 = pts[i][metric], e1 = pts[i + 1][metric];
        bracketed |= std::min(e0, e1) <= e && e <= std::max(e0, e1) &&
                     std::min(h0, h1) <= h && h <= std::max(h0, h1);
      }
      EXPECT_TRUE(bracketed) << key << " " << b;
      const std::string saving = "saving_percent_vs_" + b + "_equal_accuracy";
      EXPECT_NEAR(ea[saving].get<double>(),
                  100 * (1 - ea["mr_time_us_median"].get<double>() / t.get<double>()), 1e-9);
    }
    // The top-level figure is the rk4 one (null when out of the sweep's range).
    // (robustness.csv below repeats the whole comparison per seeded variant.)
    EXPECT_EQ(s[std::string(key) == "equal_accuracy" ? "saving_percent_equal_accuracy"
                                                     : "saving_percent_equal_accuracy_global"],
              ea["saving_percent_vs_rk4_equal_accuracy"]);
  }
}

TEST(WorkPrecisionQuick, WritesEveryPointWithStatusAndAParetoSummary) {
  TempDir dir;
  const auto r = RunCli("study work-precision --quick --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto pts = ReadCsv(dir.file("work-precision/points.csv"));
  const std::vector<std::string> first = {"method", "partition", "parameter", "error",
                                          "e_pos", "time_us", "rhs_evals", "status"};
  ASSERT_GE(pts.header.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(pts.header.begin(), pts.header.begin() + 8), first);
  const int scenario = pts.column("scenario"), method = pts.column("method"),
            partition = pts.column("partition");
  ASSERT_GE(scenario, 0);
  std::set<std::string> scenarios, methods, mr_partitions;
  for (const auto& row : pts.rows) {
    scenarios.insert(row[static_cast<size_t>(scenario)]);
    methods.insert(row[static_cast<size_t>(method)]);
    if (row[0] == "mr-euler-forward/m=8") mr_partitions.insert(row[static_cast<size_t>(partition)]);
    EXPECT_TRUE(row[7] == "ok" || row[7] == "failed") << row[7];
    if (row[7] == "ok") {  // e_pos: a fraction, finite, at most the global error's order
      EXPECT_GE(std::stod(row[4]), 0) << row[0];
      EXPECT_TRUE(std::isfinite(std::stod(row[4]))) << row[0];
    }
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
                         "runner_up", "factor", "metric", "verdict", "tie_band",
                         "short_families"});
  ASSERT_FALSE(pareto.rows.empty());
  const int kind = pareto.column("kind"), target = pareto.column("error_target"),
            verdict = pareto.column("verdict"), metric = pareto.column("metric"),
            factor = pareto.column("factor"), band = pareto.column("tie_band"),
            runner = pareto.column("runner_up");
  std::set<std::string> metrics;
  for (const auto& row : pareto.rows) {
    metrics.insert(row[static_cast<size_t>(metric)]);
    if (row[static_cast<size_t>(kind)] == "front") continue;
    EXPECT_LE(std::stod(row[static_cast<size_t>(target)]), 0.1 * (1 + 1e-12));  // none above
    if (row[static_cast<size_t>(kind)] == "unreached") continue;
    ASSERT_EQ(row[static_cast<size_t>(kind)], "cheapest");
    const std::string v = row[static_cast<size_t>(verdict)];
    EXPECT_TRUE(v == "win" || v == "tie") << v;
    if (row[static_cast<size_t>(runner)].empty()) continue;
    // SPEC 3: a win only when the factor's whole interval lies above 1.1 (counts, which
    // have none: the factor above 1.2); tie_band says which threshold applied.
    const double f = std::stod(row[static_cast<size_t>(factor)]);
    const double low = std::stod(row[static_cast<size_t>(pareto.column("factor_ci95_low"))]);
    const double threshold = 1 + std::stod(row[static_cast<size_t>(band)]);
    const bool timed = row[1] == "time_us" && threshold < 1.15;
    EXPECT_EQ(v, (timed ? low : f) > threshold ? "win" : "tie") << f << " " << low;
    EXPECT_LE(low, f);
    // interpolated between two envelope runs, or a run's own cost (its error <= target)
    const std::string basis = row[static_cast<size_t>(pareto.column("basis"))];
    EXPECT_TRUE(basis == kBasisInterpolated || basis == kBasisRun) << basis;
    EXPECT_NE(MethodFamily(row[static_cast<size_t>(runner)], row[static_cast<size_t>(runner) + 1]),
              MethodFamily(row[4], row[5]));
  }
  EXPECT_EQ(metrics, (std::set<std::string>{"error", "e_pos"}));

  // kpr's orders against its analytic solution: the last observed order of each method
  // near its formal order; SUNDIALS' published errors, where they match, agree.
  const auto kpr = ReadCsv(dir.file("work-precision/kpr_orders.csv"));
  ASSERT_GE(kpr.header.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(kpr.header.begin(), kpr.header.begin() + 4),
            (std::vector<std::string>{"method", "h", "error", "observed_order"}));
  std::map<std::string, double> last_order;
  const int published = kpr.column("published_error");
  ASSERT_GE(published, 0);
  for (const auto& row : kpr.rows) {
    if (row[3] != "nan") last_order[row[0]] = std::stod(row[3]);
    const double theirs = std::stod(row[static_cast<size_t>(published)]);
    if (std::isfinite(theirs)) {
      EXPECT_NEAR(std::stod(row[2]) / theirs, 1.0, 0.01) << row[0] << " h = " << row[1];
    }
  }
  const std::map<std::string, double> formal = {
      {"euler", 1}, {"rk4", 4}, {"mr-euler-interp/m=100", 1}, {"mr-euler-forward/m=100", 1},
      {"mr-euler-backward/m=100", 1}, {"arkode-mri/MIS_KW3/rk3", 3},
      {"arkode-mri/MRI_GARK_ERK33a/rk3", 3}, {"arkode-mri/MRI_GARK_ERK45a/rk4", 4}};
  for (const auto& [method, order] : formal) {
    ASSERT_TRUE(last_order.count(method)) << method;
    EXPECT_NEAR(last_order[method], order, 0.3) << method;
  }
}

// Issue 36: on a model without SPEC 4.5's scenarios the study takes the model's own
// default scenario (its inputs pass the check), and a scenario named in the settings
// that the model lacks is refused naming the key.
TEST(WorkPrecision, DefaultsToTheModelsOwnScenarioAndNamesTheKeyOfAnUnknownOne) {
  const Registry registry = Registry::BuiltIn();
  const StudyInfo* wp = nullptr;
  for (const auto& s : StudyCatalog())
    if (s.name == "work-precision") wp = &s;
  ASSERT_NE(wp, nullptr);
  const Config config =
      ParseStudyConfig(registry, LoadConfigTable(std::nullopt, {"model=twowaycouple"}));
  EXPECT_NO_THROW(CheckStudyInputs(registry, config, {wp}, /*quick=*/true));
  TempDir dir;
  const auto r = RunCli("study work-precision --quick --set model=twowaycouple "
                        "--set 'work-precision.scenarios=[\"step\"]' --out " + dir.path().string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("work-precision.scenarios: unknown value 'step' (valid: example)"),
            std::string::npos)
      << r.output;
}

// arkode-mri lines by name with an inner table ("COUPLING/INNER_TABLE"): a DIRK inner
// stepper is a line of its own, named with its table, and a name the integrator would
// refuse (an IMEX coupling without the model's IMEX split, an unknown table) is a
// one-line error naming the setting before any point runs.
TEST(WorkPrecision, RunsArkodeMriLinesWithADirkInnerTableByName) {
  const testing::StudyRun run(
      "work-precision",
      {"model=kpr", "work-precision.scenarios=[\"kpr\"]",
       "work-precision.mri_couplings=[\"MIS_KW3/ARKODE_SDIRK_2_1_2\", \"IMEX_MRI_GARK3b/esdirk3\"]",
       "work-precision.mri_H=[0.005, 0.0025]", "work-precision.runs=1"});
  ASSERT_TRUE(run.ok);
  const auto pts = ReadCsv(run.file("points.csv"));
  std::map<std::string, std::vector<double>> errors;
  const int extended = pts.column("extended");
  for (const auto& row : pts.rows)
    if (row[0].starts_with("arkode-mri/") && row[static_cast<size_t>(extended)] == "0") {
      EXPECT_EQ(row[7], "ok") << row[0];
      errors[row[0]].push_back(std::stod(row[3]));
    }
  ASSERT_EQ(errors.size(), 2u);
  // Orders 2 (SDIRK_2_1_2) and 3 (esdirk3, IMEX-MRI-GARK3b) as H halves.
  const auto& sdirk = errors["arkode-mri/MIS_KW3/SDIRK_2_1_2"];
  const auto& imex = errors["arkode-mri/IMEX_MRI_GARK3b/esdirk3"];
  ASSERT_EQ(sdirk.size(), 2u);
  ASSERT_EQ(imex.size(), 2u);
  EXPECT_GT(sdirk[0] / sdirk[1], 3.0);
  EXPECT_GT(imex[0] / imex[1], 6.0);

  const std::string imex_quadrotor = testing::StudyInputError(
      RunWorkPrecisionStudy, {"work-precision.mri_couplings=[\"IMEX_MRI_GARK3b\"]"});
  EXPECT_NE(imex_quadrotor.find("work-precision.mri_couplings (arkode-mri/IMEX_MRI_GARK3b"),
            std::string::npos)
      << imex_quadrotor;
  EXPECT_NE(imex_quadrotor.find("supplies no IMEX split"), std::string::npos) << imex_quadrotor;
  const std::string unknown = testing::StudyInputError(
      RunWorkPrecisionStudy, {"work-precision.mri_couplings=[\"MIS_KW3/SDIRK_9\"]"});
  EXPECT_NE(unknown.find("integrator.inner_table: unknown value 'SDIRK_9'"), std::string::npos)
      << unknown;
}

}  // namespace
}  // namespace quadmr
