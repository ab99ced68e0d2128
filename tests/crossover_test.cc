// Study `crossover` (SPEC 4.8): the equal-accuracy comparison per band with SPEC 3's tie
// rule on hand-made sweeps, then a small run of the study on quadrotor-rotors.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "comparison/crossover_bands.h"
#include "studies/studies.h"
#include "study_run.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::StudyRun;

// A point of a sweep whose cost is counted (rhs_evals) and whose error is `error`.
SweepMeasurement Pt(const std::string& method, const std::string& partition, double parameter,
                    double error, std::int64_t evals) {
  SweepMeasurement p;
  p.method = method;
  p.partition = partition;
  p.parameter = parameter;
  p.error = p.e_pos = error;
  p.status = "ok";
  p.stats.rhs_components_slow = evals;
  return p;
}

bool MultirateIfPartitioned(const SweepMeasurement& p) { return p.partition != "none"; }

TEST(CrossoverBands, CostAtTargetIsInterpolatedLogLogBetweenTheBracketingPoints) {
  // Error 1e-2 at cost 100, 1e-4 at cost 10000: 1e-3 lies half-way in log, cost 1000.
  const std::vector<SweepMeasurement> pts = {Pt("rk4", "none", 0.01, 1e-2, 100),
                                             Pt("rk4", "none", 0.001, 1e-4, 10000)};
  const auto c = CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-3);
  ASSERT_TRUE(c.reached);
  EXPECT_NEAR(c.cost.value, 1000.0, 1e-9);
  EXPECT_NEAR(c.parameter, std::sqrt(0.01 * 0.001), 1e-12);
  EXPECT_EQ(c.basis, "interpolated");
  // Looser than the whole sweep (its coarsest point is 10x more accurate than 1e-1): the
  // cost to reach error <= 1e-1 is that point's own (SPEC 3), said so.  Tighter than the
  // whole sweep: not reached, never extrapolated.
  const auto loose = CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-1);
  EXPECT_TRUE(loose.reached);
  EXPECT_EQ(loose.basis, kBasisRun);
  EXPECT_EQ(loose.cost.value, 100);
  EXPECT_EQ(loose.parameter, 0.01);
  EXPECT_TRUE(loose.more_accurate);
  EXPECT_EQ(loose.loosest_error, 1e-2);
  const auto tight = CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-6);
  EXPECT_FALSE(tight.reached);
  EXPECT_EQ(tight.basis, "not reached");
  EXPECT_EQ(tight.miss, kMissNeverAccurate);
  EXPECT_FALSE(std::isfinite(tight.cost.value));
}

TEST(CrossoverBands, WithinTwentyPercentOfCountsIsATieAndBeyondItAWin) {
  const std::vector<SweepMeasurement> pts = {
      Pt("euler", "none", 0.01, 1e-2, 1000),   Pt("euler", "none", 0.001, 1e-3, 10000),
      Pt("mr", "rotors", 0.02, 2e-2, 450),      Pt("mr", "rotors", 0.01, 1e-2, 900),
      Pt("mr", "rotors", 0.001, 1e-3, 5000)};
  const auto bands = CompareAtBands(pts, MultirateIfPartitioned, "error", "rhs_evals",
                                    {2e-2, 1e-2, 1e-3, 1e-4});
  ASSERT_EQ(bands.size(), 4u);
  // 2e-2: euler's coarsest run (error 1e-2, 1000) is already more accurate: that is its
  // cost to reach it; multirate's run at exactly 2e-2 costs 450: a win by 2.2x.
  EXPECT_EQ(bands[0].verdict, "multirate");
  ASSERT_TRUE(bands[0].single.has_value());
  EXPECT_EQ(bands[0].single->cost.value, 1000);
  EXPECT_EQ(bands[0].multirate->cost.value, 450);
  EXPECT_NEAR(bands[0].factor.value, 1000.0 / 450.0, 1e-12);
  EXPECT_TRUE(bands[0].dominates.empty());  // the winner's run is exactly at the band
  EXPECT_EQ(bands[1].verdict, "tie");  // 1000 against 900: 11 % < 20 % (counts: no interval)
  EXPECT_NEAR(bands[1].factor.value, 1000.0 / 900.0, 1e-12);
  EXPECT_NEAR(bands[1].tie_band, 0.2, 1e-12);
  EXPECT_EQ(bands[2].verdict, "multirate");  // 10000 against 5000
  EXPECT_NEAR(bands[2].factor.value, 2.0, 1e-12);
  EXPECT_EQ(bands[3].verdict, "not reached");
}

// A timed point: samples given, summarised as the study does (median, MedianCi95).
SweepMeasurement Timed(const std::string& method, const std::string& partition, double parameter,
                       double error, std::vector<double> samples) {
  SweepMeasurement p = Pt(method, partition, parameter, error, 1);
  p.timing = Summarise(std::move(samples));
  return p;
}

TEST(CrossoverBands, ATimedWinNeedsTheWholeFactorIntervalAboveOnePointOne) {
  // Multirate's medians are 1.5x cheaper in both cases; with tight repetitions the
  // interval [low/high] stays above 1.1 (a win), with one slow run in each it does not.
  const auto band = [](double spread) {
    const std::vector<SweepMeasurement> pts = {
        Timed("rk4", "none", 0.01, 1e-2, {150, 150, 150, 150, 150 * spread}),
        Timed("rk4", "none", 0.001, 1e-4, {1500, 1500, 1500, 1500, 1500 * spread}),
        Timed("mr", "rotors", 0.01, 1e-2, {100, 100, 100, 100, 100 * spread}),
        Timed("mr", "rotors", 0.001, 1e-4, {1000, 1000, 1000, 1000, 1000 * spread})};
    return CompareAtBands(pts, MultirateIfPartitioned, "error", "time_us", {1e-3}).front();
  };
  const BandVerdict tight = band(1.02), loose = band(1.5);
  EXPECT_NEAR(tight.factor.value, 1.5, 1e-9);
  EXPECT_NEAR(tight.factor.low, 1.5 / 1.02, 1e-9);  // [min, max] of n = 5
  EXPECT_EQ(tight.verdict, "multirate");
  EXPECT_NEAR(loose.factor.value, 1.5, 1e-9);
  EXPECT_NEAR(loose.factor.low, 1.0, 1e-9);
  EXPECT_NEAR(loose.factor.high, 2.25, 1e-9);
  EXPECT_EQ(loose.verdict, "tie");
  EXPECT_NEAR(loose.tie_band, 0.1, 1e-12);
}

TEST(CrossoverStudy, AnUnknownMethodKeyIsAnInputErrorListingTheValidKeys) {
  const std::string msg = testing::StudyInputError(
      RunCrossoverStudy, {"crossover.methods=[\"mr-euler-forward partition=rotors k=3\"]"});
  EXPECT_NE(msg.find("crossover.methods"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inner_table"), std::string::npos) << msg;
}

TEST(CrossoverStudy, SmallRunWritesEveryFileWithOneSeparationPerTauM) {
  StudyRun run("crossover",
               {"crossover.tau_m=[0.02, 0.0005]", "crossover.h=[0.0005, 0.0002]",
                "crossover.H=[0.01, 0.005]", "crossover.rtol=[1e-4, 1e-6]",
                "crossover.methods=[\"euler\", \"rk4\", \"mr-euler-forward partition=rotors m=16\"]"});
  ASSERT_TRUE(run.ok);
  const auto points = ReadCsv(run.file("points.csv"));
  // 2 tau_m x 3 lines x 2 values, plus the sweep extension's coarser points (they
  // reach 1e-1 or the stability limit on the loose side).
  const int extended = points.column("extended");
  size_t swept = 0;
  for (const auto& row : points.rows) swept += row[static_cast<size_t>(extended)] == "0";
  EXPECT_EQ(swept, 2u * 6u);
  EXPECT_GT(points.rows.size(), swept);
  const int runs = points.column("runs");
  for (const auto& row : points.rows) {
    if (row[static_cast<size_t>(points.column("status"))] == "ok") {
      EXPECT_EQ(row[static_cast<size_t>(runs)], "3");  // --quick's interleaved repetitions
    }
  }
  const auto sep = ReadCsv(run.file("separation.csv"));
  ASSERT_EQ(sep.rows.size(), 2u * 6u);  // t = 0 ... 5 per tau_m
  const int tau = sep.column("tau_m"), ratio = sep.column("separation");
  for (const auto& row : sep.rows) {
    const double s = std::stod(row[static_cast<size_t>(ratio)]);
    const double t = std::stod(row[static_cast<size_t>(sep.column("t"))]);
    if (t < 0.5) continue;  // t = 0: rotors at hover, commands off hover
    if (std::stod(row[static_cast<size_t>(tau)]) == 0.0005) EXPECT_GT(s, 100.0) << row[1];
    else EXPECT_LT(s, 10.0) << row[1];
  }
  const auto bands = ReadCsv(run.file("bands.csv"));
  EXPECT_EQ(bands.rows.size(), 2u * 2u * 2u * 8u);  // tau_m x metric x measure x 1e-1..1e-8
  // SPEC 3: a line's cost is interpolated between two envelope runs or a run's own cost
  // (error <= the band), or the line is not reached.
  for (const char* basis : {"best_single_basis", "best_multirate_basis"})
    for (const auto& row : bands.rows) {
      const std::string b = row[static_cast<size_t>(bands.column(basis))];
      EXPECT_TRUE(b == kBasisInterpolated || b == kBasisRun || b == "not reached") << b;
    }
  // Every row against the runs of points.csv: the cheapest ok run of each kind with error
  // <= the band, in the band's metric and measure.  A kind that has such a run is reached;
  // its cost at the band is never dearer than that run; and when that run is cheaper than
  // the other kind's cost at the band (or the other kind is not reached), the band is
  // never the other kind's win nor "not reached" (a dominating line wins with its factor).
  const auto cell = [](const testing::Csv& csv, const std::vector<std::string>& row, const char* c) {
    return row[static_cast<size_t>(csv.column(c))];
  };
  const auto number = [](const std::string& v) { return v.empty() ? std::nan("") : std::stod(v); };
  int checked = 0, dominated_rows = 0;
  for (const auto& row : bands.rows) {
    const double tau = std::stod(cell(bands, row, "tau_m"));
    const double target = std::stod(cell(bands, row, "error_target"));
    const std::string metric = cell(bands, row, "metric"), measure = cell(bands, row, "cost_measure");
    double cheapest[2] = {std::nan(""), std::nan("")};  // [single-rate, multirate]
    for (const auto& p : points.rows) {
      if (std::stod(cell(points, p, "tau_m")) != tau || cell(points, p, "status") != "ok") continue;
      const double e = number(cell(points, p, metric == "e_pos" ? "e_pos" : "error"));
      const double c = number(cell(points, p, measure == "time_us" ? "time_us_median" : "rhs_evals"));
      if (!(e <= target) || !(c > 0)) continue;
      const int k = cell(points, p, "multirate") == "1";
      if (!(cheapest[k] <= c)) cheapest[k] = c;
    }
    const std::string verdict = cell(bands, row, "verdict");
    EXPECT_EQ(verdict, cell(bands, row, "equal_accuracy_verdict"));
    const double at[2] = {number(cell(bands, row, "best_single_cost")),
                          number(cell(bands, row, "best_multirate_cost"))};
    const char* kinds[2] = {"single-rate", "multirate"};
    for (int k = 0; k < 2; ++k) {
      if (!std::isfinite(cheapest[k])) {
        EXPECT_FALSE(std::isfinite(at[k])) << tau << " " << metric << " " << measure << " " << target;
        continue;
      }
      ++checked;
      ASSERT_TRUE(std::isfinite(at[k])) << kinds[k] << " has a run with error <= " << target
                                        << " but is not reached: tau_m " << tau << " " << metric;
      EXPECT_LE(at[k], cheapest[k] * (1 + 1e-9)) << kinds[k] << " " << tau << " " << metric << " " << target;
      if (!(cheapest[k] < at[1 - k]) && std::isfinite(at[1 - k])) continue;
      EXPECT_NE(verdict, kinds[1 - k]) << kinds[k] << " reaches " << target << " at " << cheapest[k]
                                       << ", cheaper than " << at[1 - k] << " (tau_m " << tau << ", "
                                       << metric << ", " << measure << ")";
      EXPECT_NE(verdict, "not reached");
    }
    // The dominance columns: the winner, reached at a run more accurate than the band.
    const std::string dominates = cell(bands, row, "dominates");
    if (dominates.empty()) continue;
    ++dominated_rows;
    EXPECT_EQ(dominates, verdict);
    const bool mr = dominates == "multirate";
    const double other = at[mr ? 0 : 1], cost = number(cell(bands, row, "dominant_cost"));
    EXPECT_NEAR(cost, at[mr ? 1 : 0], 1e-9 * cost);
    EXPECT_NEAR(number(cell(bands, row, "dominance_factor")), other / cost, 1e-6 * other / cost);
    EXPECT_LT(number(cell(bands, row, "dominant_error")), target);
  }
  EXPECT_GT(checked, 0);
  std::cout << "bands.csv: " << checked << " (row, kind) pairs with a run <= the band checked, "
            << dominated_rows << " row(s) won at a run more accurate than the band\n";
  std::ifstream in(run.file("summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_FALSE(summary["headline"].get<std::string>().empty());
  EXPECT_EQ(summary["separation"].size(), 2u);
  // band_orders.csv (issue 33): one row per tau_m, metric, tight band (1e-4 .. 1e-6) and
  // line; where two envelope runs bracket the band, the order recomputed from them.
  const auto orders = ReadCsv(run.file("band_orders.csv"));
  EXPECT_EQ(orders.rows.size(), 2u * 2u * 3u * 3u);
  int bracketed = 0;
  for (const auto& row : orders.rows) {
    const std::string basis = cell(orders, row, "basis");
    EXPECT_TRUE(basis == "bracketed" || basis == "below" || basis == "not reached") << basis;
    const double target = std::stod(cell(orders, row, "error_target"));
    EXPECT_TRUE(target <= 1e-4 * (1 + 1e-9) && target >= 1e-6 * (1 - 1e-9)) << target;
    if (basis != "bracketed") continue;
    ++bracketed;
    const double ea = number(cell(orders, row, "error_a")), eb = number(cell(orders, row, "error_b"));
    const double ca = number(cell(orders, row, "rhs_evals_a")), cb = number(cell(orders, row, "rhs_evals_b"));
    EXPECT_GT(ea, target);
    EXPECT_LE(eb, target);
    EXPECT_NEAR(number(cell(orders, row, "order_vs_rhs_evals")), -std::log(eb / ea) / std::log(cb / ca), 1e-6);
  }
  std::cout << "band_orders.csv: " << bracketed << " bracketed row(s)\n";
  EXPECT_GT(bracketed, 0) << "no tight band bracketed: the order formula was not checked";
}

}  // namespace
}  // namespace quadmr
