// Cost beyond wall time (SPEC 3, runs/cost_columns.h) and the crossover's comparison with
// the same-code baselines (runs/crossover_bands.h CompareWithBaseline): the counters'
// arithmetic, then the columns of a small crossover run checked against each other.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "comparison/cost_columns.h"
#include "comparison/crossover_bands.h"
#include "studies/studies.h"
#include "study_run.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::StudyRun;

TEST(CostColumns, OverheadPerStepIsWallTimeBeyondRhsEquivalentsPerStep) {
  RunStats s;
  s.steps_slow = s.steps_fast = 100;
  s.rhs_components_slow = 4 * 100 * 16;  // rk4: 4 full calls per step on 16 states
  s.jacobian_evals = 3;
  s.linear_setups = 5;
  s.linear_solves = 70;
  s.error_test_failures = 2;
  const CostBeyondWallTime c = CostOfRun(s, 16, /*wall_us=*/100.0, /*rhs_time_us=*/0.125);
  EXPECT_EQ(c.rhs_full_equivalents, 400.0);
  EXPECT_EQ(c.steps, 100);
  EXPECT_EQ(c.rejected_steps, 2);
  EXPECT_EQ(c.jacobian_evals, 3);
  EXPECT_EQ(c.linear_setups, 5);
  EXPECT_EQ(c.linear_solves, 70);
  EXPECT_DOUBLE_EQ(c.overhead_us_per_step, (100.0 - 400 * 0.125) / 100);  // 0.5 us
  // Untimed, or no step: no overhead (nan), never a division by zero.
  EXPECT_TRUE(std::isnan(CostOfRun(s, 16, std::nan(""), 0.125).overhead_us_per_step));
  EXPECT_TRUE(std::isnan(CostOfRun(RunStats{}, 16, 10.0, 0.125).overhead_us_per_step));
  // A file that already has two of the columns keeps them and gets the rest appended.
  const std::vector<std::string> had = {"rhs_full_equivalents", "jacobian_evals"};
  EXPECT_EQ(CostColumnNames(had),
            (std::vector<std::string>{"linear_setups", "linear_solves", "steps", "rejected_steps",
                                      "overhead_us_per_step"}));
  EXPECT_EQ(CostCells(c, had).size(), CostColumnNames(had).size());
  EXPECT_EQ(CostCells(c).size(), CostColumnNames().size());
}

SweepMeasurement Counted(const std::string& method, double parameter, double error,
                         std::int64_t evals) {
  SweepMeasurement p;
  p.method = method;
  p.partition = method == "mr" ? "rotors" : "none";
  p.parameter = parameter;
  p.error = p.e_pos = error;
  p.status = "ok";
  p.stats.rhs_components_slow = evals;
  return p;
}

TEST(CostColumns, TheBestMultirateLineIsComparedWithTheCheapestLineOfTheGroup) {
  // Two same-code baselines: "b2" is cheaper at 1e-3 (1000 against 4000); multirate 400.
  const std::vector<SweepMeasurement> pts = {
      Counted("b1", 0.01, 1e-2, 2000), Counted("b1", 0.001, 1e-4, 8000),
      Counted("b2", 0.01, 1e-2, 500),  Counted("b2", 0.001, 1e-4, 2000),
      Counted("mr", 0.01, 1e-2, 300),  Counted("mr", 0.001, 1e-4, 540)};
  const auto group = [](const SweepMeasurement& p) { return p.method != "mr"; };
  const auto bands = CompareAtBands(
      pts, [](const SweepMeasurement& p) { return p.method == "mr"; }, "error", "rhs_evals",
      {1e-3, 1e-5});
  const BaselineVerdict v = CompareWithBaseline(pts, group, bands[0].multirate, "error",
                                                "rhs_evals", 1e-3);
  ASSERT_TRUE(v.baseline.has_value());
  EXPECT_EQ(v.baseline->method, "b2");
  EXPECT_NEAR(v.baseline->cost.value, 1000.0, 1e-9);            // sqrt(500 x 2000)
  EXPECT_NEAR(v.factor.value, 1000.0 / std::sqrt(300.0 * 540.0), 1e-9);  // 2.48
  EXPECT_EQ(v.verdict, "multirate");
  // A multirate line only 1.11x cheaper (counts: the threshold is 1.2): a tie; at a band
  // neither reaches: "not reached".
  const std::vector<SweepMeasurement> close = {Counted("b2", 0.01, 1e-2, 500),
                                               Counted("b2", 0.001, 1e-4, 2000),
                                               Counted("mr", 0.01, 1e-2, 450),
                                               Counted("mr", 0.001, 1e-4, 1800)};
  const auto close_bands = CompareAtBands(
      close, [](const SweepMeasurement& p) { return p.method == "mr"; }, "error", "rhs_evals",
      {1e-3});
  EXPECT_EQ(CompareWithBaseline(close, group, close_bands[0].multirate, "error", "rhs_evals", 1e-3)
                .verdict,
            "tie");
  EXPECT_EQ(CompareWithBaseline(pts, group, bands[1].multirate, "error", "rhs_evals", 1e-5).verdict,
            "not reached");
}

double Number(const std::string& v) { return v.empty() ? std::nan("") : std::stod(v); }

TEST(CostColumns, CrossoverPointsAndBandsCarryTheCostBeyondWallTime) {
  StudyRun run("crossover",
               {"crossover.tau_m=[0.005]", "crossover.h=[0.001, 0.0005]",
                "crossover.H=[0.01, 0.005]", "crossover.rtol=[1e-4, 1e-6]",
                "crossover.methods=[\"rk4\", \"cvode\", \"esdirk\", \"erk-adaptive\", "
                "\"mri-adaptive partition=rotors inner=dirk\", "
                // (wins the loose e_pos bands in wall time in most runs, so that the
                // survival counts below usually have a win to count)
                "\"mr-euler-forward partition=rotors m=2 fast_step=exponential\"]"});
  ASSERT_TRUE(run.ok);
  const auto points = ReadCsv(run.file("points.csv"));
  const auto cell = [](const testing::Csv& csv, const std::vector<std::string>& row, const char* c) {
    return row[static_cast<size_t>(csv.column(c))];
  };
  for (const char* c : {"rhs_full_equivalents", "jacobian_evals", "linear_setups", "linear_solves",
                        "steps", "rejected_steps", "overhead_us_per_step", "rhs_time_us"})
    ASSERT_GE(points.column(c), 0) << c;
  int rk4 = 0, adaptive = 0;
  for (const auto& p : points.rows) {
    if (cell(points, p, "status") != "ok") continue;
    const double steps = Number(cell(points, p, "steps"));
    const double equivalents = Number(cell(points, p, "rhs_full_equivalents"));
    const double rhs_us = Number(cell(points, p, "rhs_time_us"));
    ASSERT_GT(rhs_us, 0.0);
    EXPECT_LT(rhs_us, 1000.0);  // one RHS of 16 states, in us
    EXPECT_EQ(steps, Number(cell(points, p, "steps_slow")));
    // RHS equivalents = components / 16 = rhs_evals / 16 on every row.
    EXPECT_DOUBLE_EQ(equivalents, Number(cell(points, p, "rhs_evals")) / 16);
    const std::string method = cell(points, p, "method");
    if (method == "rk4") {
      // rk4: four full RHS calls per step; the span (5 s) over h.
      const double h = Number(cell(points, p, "parameter"));
      EXPECT_EQ(steps, std::round(5.0 / h)) << h;
      EXPECT_EQ(equivalents, 4 * steps) << h;
      EXPECT_EQ(Number(cell(points, p, "jacobian_evals")), 0);
      EXPECT_EQ(Number(cell(points, p, "rejected_steps")), 0);
      ++rk4;
    }
    if (method == "cvode" || method == "esdirk") {
      // The implicit adaptive methods factorise and solve; the overhead per step is finite
      // and not below zero beyond the noise of the two timings (the RHS share of the wall
      // time at most 1.5x the whole wall time).
      EXPECT_GT(Number(cell(points, p, "linear_setups")), 0) << method;
      EXPECT_GE(Number(cell(points, p, "linear_solves")), Number(cell(points, p, "linear_setups")));
      const double overhead = Number(cell(points, p, "overhead_us_per_step"));
      const double wall = Number(cell(points, p, "time_us_median"));
      ASSERT_TRUE(std::isfinite(overhead)) << method;
      EXPECT_GE(overhead * steps, -0.5 * wall) << method;
      EXPECT_NEAR(overhead, (wall - equivalents * rhs_us) / steps, 1e-9 * wall);
      ++adaptive;
    }
  }
  EXPECT_GE(rk4, 2);
  EXPECT_GE(adaptive, 4);
  // bands.csv: the best multirate line against the same-code baselines and CVODE.
  const auto bands = ReadCsv(run.file("bands.csv"));
  for (const std::string who : {"same_code", "cvode"})
    for (const auto& c : {who + "_baseline", who + "_baseline_cost", "factor_over_" + who,
                          "factor_over_" + who + "_ci95_low", "verdict_over_" + who})
      ASSERT_GE(bands.column(c), 0) << c;
  int compared = 0;
  for (const auto& b : bands.rows) {
    for (const std::string who : {"same_code", "cvode"}) {
      const std::string verdict = cell(bands, b, ("verdict_over_" + who).c_str());
      const std::string baseline = cell(bands, b, (who + "_baseline").c_str());
      const double base_cost = Number(cell(bands, b, (who + "_baseline_cost").c_str()));
      const double mr_cost = Number(cell(bands, b, "best_multirate_cost"));
      const double f = Number(cell(bands, b, ("factor_over_" + who).c_str()));
      const double f_low = Number(cell(bands, b, ("factor_over_" + who + "_ci95_low").c_str()));
      if (who == "same_code") EXPECT_TRUE(baseline.empty() || baseline == "esdirk" || baseline == "erk-adaptive") << baseline;
      else EXPECT_TRUE(baseline.empty() || baseline == "cvode") << baseline;
      if (!std::isfinite(base_cost) || !std::isfinite(mr_cost)) {
        EXPECT_FALSE(std::isfinite(f));
        continue;
      }
      ++compared;
      EXPECT_NEAR(f, base_cost / mr_cost, 1e-9 * f);
      const bool timed = cell(bands, b, "cost_measure") == "time_us";
      const bool wins = timed ? f_low > 1.1 : f > 1.2;
      if (wins) EXPECT_EQ(verdict, "multirate");
      else EXPECT_NE(verdict, "multirate");
    }
  }
  EXPECT_GT(compared, 10);
  // summary.json's `same_code` counts the bands.csv rows: per metric and measure, the
  // multirate wins over the best single-rate line split by their verdict over the baseline.
  std::ifstream in(run.file("summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  ASSERT_EQ(summary["same_code"].size(), 4u);
  for (const auto& s : summary["same_code"]) {
    int wins = 0, survive = 0;
    for (const auto& b : bands.rows)
      if (cell(bands, b, "metric") == s["metric"].get<std::string>() &&
          cell(bands, b, "cost_measure") == s["cost_measure"].get<std::string>() &&
          cell(bands, b, "verdict") == "multirate") {
        ++wins;
        survive += cell(bands, b, "verdict_over_same_code") == "multirate" &&
                   !cell(bands, b, "same_code_baseline").empty();
      }
    EXPECT_EQ(s["multirate_wins"].get<int>(), wins);
    EXPECT_EQ(s["also_over_same_code"].get<int>(), survive);
    EXPECT_EQ(wins, s["also_over_same_code"].get<int>() + s["tie_with_same_code"].get<int>() +
                        s["lost_to_same_code"].get<int>() + s["same_code_not_reached"].get<int>());
  }
}

}  // namespace
}  // namespace quadmr
