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
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->cost, 1000.0, 1e-9);
  EXPECT_EQ(c->basis, "interpolated");
  // Below the whole sweep: its cheapest point stands in; above it: nothing.
  EXPECT_EQ(CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-1)->basis, "swept point");
  EXPECT_FALSE(CostAtTarget({&pts[0], &pts[1]}, "error", "rhs_evals", 1e-6));
}

// A timed point: cost = minimum of its runs, spread = (median - min) / min.
SweepMeasurement Timed(double parameter, double error, double min_us, double median_us) {
  SweepMeasurement p = Pt("rk4", "none", parameter, error, 1);
  p.timing.samples_us = {min_us, median_us, median_us};
  p.timing.min_us = min_us;
  p.timing.median_us = median_us;
  return p;
}

TEST(CrossoverBands, TheTieBandWidensOnlyToTheSpreadOfThePointsInterpolatedBetween) {
  // A preempted run far from the target (spread 3 at h = 0.0001) does not widen the band
  // at 1e-3, which lies between the first two points (spreads 0.1 and 0.3).
  const std::vector<SweepMeasurement> pts = {Timed(0.01, 1e-2, 100, 110), Timed(0.001, 1e-4, 1000, 1300),
                                             Timed(0.0001, 1e-8, 10000, 40000)};
  const auto c = CostAtTarget({&pts[0], &pts[1], &pts[2]}, "error", "time_us", 1e-3);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->spread, 0.3, 1e-12);
  EXPECT_NEAR(CostAtTarget({&pts[0], &pts[1], &pts[2]}, "error", "time_us", 1e-6)->spread, 3.0, 1e-12);
}

TEST(CrossoverBands, WithinTwentyPercentIsATieAndBeyondItAWin) {
  const std::vector<SweepMeasurement> pts = {
      Pt("euler", "none", 0.01, 1e-2, 1000),   Pt("euler", "none", 0.001, 1e-3, 10000),
      Pt("mr", "rotors", 0.01, 1e-2, 900),     Pt("mr", "rotors", 0.001, 1e-3, 5000)};
  const auto bands = CompareAtBands(pts, MultirateIfPartitioned, "error", "rhs_evals",
                                    {1e-2, 1e-3, 1e-4});
  ASSERT_EQ(bands.size(), 3u);
  EXPECT_EQ(bands[0].verdict, "tie");  // 1000 against 900: 11 % < 20 %
  EXPECT_NEAR(bands[0].factor, 1000.0 / 900.0, 1e-12);
  EXPECT_EQ(bands[1].verdict, "multirate");  // 10000 against 5000
  EXPECT_NEAR(bands[1].factor, 2.0, 1e-12);
  EXPECT_EQ(bands[2].verdict, "unreached");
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
  EXPECT_EQ(points.rows.size(), 2u * 6u);  // 2 tau_m x 3 lines x 2 values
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
  std::ifstream in(run.file("summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_FALSE(summary["headline"].get<std::string>().empty());
  EXPECT_EQ(summary["separation"].size(), 2u);
}

}  // namespace
}  // namespace quadmr
