// Study `crossover` (SPEC 4.8): the equal-accuracy comparison per band with SPEC 3's tie
// rule on hand-made sweeps, then a small run of the study on quadrotor-rotors.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "studies/runs/crossover_bands.h"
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
  // Looser than the whole sweep (its coarsest point is 10x more accurate than 1e-1) and
  // tighter than it: not reached.  The coarsest point never stands in for the band.
  const auto loose = CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-1);
  EXPECT_FALSE(loose.reached);
  EXPECT_EQ(loose.basis, "not reached");
  EXPECT_FALSE(std::isfinite(loose.cost.value));
  EXPECT_FALSE(CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-6).reached);
}

TEST(CrossoverBands, WithinTwentyPercentOfCountsIsATieAndBeyondItAWin) {
  const std::vector<SweepMeasurement> pts = {
      Pt("euler", "none", 0.01, 1e-2, 1000),   Pt("euler", "none", 0.001, 1e-3, 10000),
      Pt("mr", "rotors", 0.02, 2e-2, 450),      Pt("mr", "rotors", 0.01, 1e-2, 900),
      Pt("mr", "rotors", 0.001, 1e-3, 5000)};
  const auto bands = CompareAtBands(pts, MultirateIfPartitioned, "error", "rhs_evals",
                                    {2e-2, 1e-2, 1e-3, 1e-4});
  ASSERT_EQ(bands.size(), 4u);
  // 2e-2: euler's sweep (coarsest error 1e-2) does not reach it; multirate alone does.
  EXPECT_EQ(bands[0].verdict, "multirate");
  EXPECT_FALSE(bands[0].single.has_value());
  EXPECT_FALSE(std::isfinite(bands[0].factor.value));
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
  // SPEC 3: a line's cost is interpolated or the line is not reached, never a swept point.
  for (const char* basis : {"best_single_basis", "best_multirate_basis"})
    for (const auto& row : bands.rows) {
      const std::string b = row[static_cast<size_t>(bands.column(basis))];
      EXPECT_TRUE(b == "interpolated" || b == "not reached") << b;
    }
  // A band's verdict is the one at equal accuracy unless a line not reached there is more
  // accurate and cheaper at its loosest point: then the dominant's columns say so, and the
  // point's cost is below the other kind's cost at the band (never its cost there).
  const size_t verdict = static_cast<size_t>(bands.column("verdict"));
  const size_t ea = static_cast<size_t>(bands.column("equal_accuracy_verdict"));
  const size_t dominates = static_cast<size_t>(bands.column("dominates"));
  for (const auto& row : bands.rows) {
    if (row[dominates].empty()) {
      EXPECT_EQ(row[verdict], row[ea]);
      continue;
    }
    const bool mr = row[dominates] == "multirate";
    const double other = std::stod(row[static_cast<size_t>(
        bands.column(mr ? "best_single_cost" : "best_multirate_cost"))]);
    const double cost = std::stod(row[static_cast<size_t>(bands.column("dominant_cost"))]);
    EXPECT_LT(cost, other);
    EXPECT_NEAR(std::stod(row[static_cast<size_t>(bands.column("dominance_factor"))]), other / cost,
                1e-6 * other / cost);
    EXPECT_LT(std::stod(row[static_cast<size_t>(bands.column("dominant_error"))]),
              std::stod(row[static_cast<size_t>(bands.column("error_target"))]));
    if (row[verdict] != row[ea]) {
      EXPECT_NE(row[verdict].find("more accurate and cheaper"), std::string::npos) << row[verdict];
    }
  }
  std::ifstream in(run.file("summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_FALSE(summary["headline"].get<std::string>().empty());
  EXPECT_EQ(summary["separation"].size(), 2u);
}

}  // namespace
}  // namespace quadmr
