// SPEC 3's equal accuracy on both sides, the cost to reach error <= E: the median's
// distribution-free interval and its coverage (ci_level), a line's lower envelope, its
// cost interpolated between the two envelope runs that bracket E or a cheaper run's own
// cost and interval, "not reached" only when no run is that accurate, the factor interval
// and the 1.1 rule (near the threshold within 5 %), the ranking with verdicts, the same
// answer as the report's on stored points, and the sweep extension on the loose side.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "evaluation/metrics.h"
#include "evaluation/references.h"
#include "evaluation/timing.h"
#include "comparison/crossover_bands.h"
#include "comparison/equal_accuracy.h"
#include "comparison/sweep.h"
#include "simulation/config.h"
#include "comparison/run_support.h"
#include "studies/study.h"
#include "test_util.h"

namespace quadmr {
namespace {

TEST(MedianCi95, OrderStatisticsWithTheBinomialCoverage) {
  // n = 5: no pair of order statistics reaches 95 %; [min, max] covers 1 - 2 / 32.
  const MedianInterval five = MedianCi95({5, 1, 4, 2, 3});
  EXPECT_EQ(five.median, 3);
  EXPECT_EQ(five.low, 1);
  EXPECT_EQ(five.high, 5);
  EXPECT_NEAR(five.level, 1 - 2.0 / 32, 1e-15);
  // n = 10: k = 2 covers 1 - 2 (1 + 10) / 1024 = 0.9785; k = 3 only 0.8906.
  const MedianInterval ten = MedianCi95({10, 9, 8, 7, 6, 5, 4, 3, 2, 1});
  EXPECT_EQ(ten.median, 5.5);
  EXPECT_EQ(ten.low, 2);
  EXPECT_EQ(ten.high, 9);
  EXPECT_NEAR(ten.level, 1 - 2 * 11.0 / 1024, 1e-15);
  // n = 20: k = 6, coverage 1 - 2 P(Bin(20, 1/2) <= 5) = 0.9586.
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i);
  const MedianInterval t = MedianCi95(twenty);
  EXPECT_EQ(t.low, 6);
  EXPECT_EQ(t.high, 15);
  EXPECT_NEAR(t.level, 1 - 2 * (1 + 20 + 190 + 1140 + 4845 + 15504) / 1048576.0, 1e-15);
  EXPECT_EQ(MedianCi95({7}).level, 0);  // one run: no interval
  EXPECT_NEAR(MedianCi95({1, 2, 3}).level, 0.75, 1e-15);
  const TimingStats s = Summarise({30, 10, 20});
  EXPECT_EQ(s.median_us, 20);
  EXPECT_EQ(s.min_us, 10);
  EXPECT_EQ(s.ci95_low_us, 10);
  EXPECT_EQ(s.ci95_high_us, 30);
}

// SPEC 3's ci_level (issue 32): the min-max of n runs covers 1 - 2 * 0.5^n of the median,
// 93.75 % for the 5 runs full runs used to take, 98.4375 % for the 7 they take now; a
// factor of two such costs (or an interpolation between two runs) covers at least
// 1 - (1 - a) - (1 - b) by the union bound: 87.5 % at 5 runs a side, 96.875 % at 7.
TEST(CiLevel, TheMinMaxOfNRunsAndAFactorStateTheirCoverage) {
  EXPECT_EQ(MedianCi95({5, 1, 4, 2, 3}).level, 0.9375);
  const MedianInterval seven = MedianCi95({7, 1, 6, 2, 5, 3, 4});
  EXPECT_EQ(seven.low, 1);  // k = 2 covers only 1 - 2 * 8 / 128 = 0.875: [min, max]
  EXPECT_EQ(seven.high, 7);
  EXPECT_EQ(seven.level, 0.984375);
  EXPECT_EQ(CombinedLevel(0.9375, 0.9375), 0.875);
  EXPECT_EQ(CombinedLevel(0.984375, 0.984375), 0.96875);
  EXPECT_TRUE(std::isnan(CombinedLevel(0.9375, std::numeric_limits<double>::quiet_NaN())));
  // Through the studies' path: two timed points of 7 runs each, their costs and factor.
  SweepMeasurement a, b;
  a.status = b.status = "ok";
  a.timing = Summarise({10, 11, 12, 13, 14, 15, 16});
  b.timing = Summarise({30, 31, 32, 33, 34, 35, 36});
  const Cost ca = PointCost(a, "time_us"), cb = PointCost(b, "time_us");
  EXPECT_EQ(ca.level, 0.984375);
  const Factor f = CostFactor(cb, ca);
  EXPECT_NEAR(f.value, 33.0 / 13, 1e-12);
  EXPECT_EQ(f.level, 0.96875);
  EXPECT_EQ(PointCost(a, "rhs_evals").level, 1);  // a count is exact
  // An interpolated cost: the union bound over its two bracketing runs (5 runs each).
  const std::vector<SweepPoint> curve = {{0.01, 1e-2, 100, 80, 150, 0.9375},
                                         {0.001, 1e-4, 10000, 9000, 12000, 0.9375}};
  EXPECT_EQ(InterpolateAtError(curve, 1e-3).cost_level, 0.875);
  EXPECT_EQ(InterpolateAtError(curve, 1e-2).cost_level, 0.9375);  // a run's own
}

// A verdict near the threshold: the deciding bound within 5 % of 1.1 (of 1.2 without an
// interval).
TEST(NearThreshold, TheBoundWithinFivePercentOfTheThresholdIsFlagged) {
  const auto with = [](double low) {
    Factor f;
    f.value = 1.5;
    f.low = low;
    f.high = 2;
    f.has_interval = true;
    return f;
  };
  EXPECT_TRUE(NearThreshold(with(1.12)));   // a win by 2 %: flagged
  EXPECT_FALSE(NearThreshold(with(1.3)));   // a clear win
  EXPECT_TRUE(NearThreshold(with(1.06)));   // a tie 3.6 % short of 1.1
  EXPECT_FALSE(NearThreshold(with(1.04)));  // 5.5 % short
  EXPECT_TRUE(NearThreshold(with(1.15)));
  EXPECT_FALSE(NearThreshold(with(1.16)));
  Factor bare;  // no interval: the factor itself against 1.2
  bare.value = 1.22;
  EXPECT_TRUE(NearThreshold(bare));
  bare.value = 1.3;
  EXPECT_FALSE(NearThreshold(bare));
  EXPECT_FALSE(NearThreshold(Factor{}));  // no factor
}

// Issue 32: results/advice.csv (the report) and `quadmr advise` give the same answer for
// the same points.  advise's code path (RankAtTarget and WithVerdicts in its one metric,
// e_pos) on the stored points of tests/data/advice_points.csv; report/test_advice.py runs
// the report's band_row on the same file and asserts the same numbers.  The points are
// chosen so that the old table's rule (a point at E only when e_pos and the global error
// both are) disagrees: it scored this band a tie (rk4 26.4 us against esdirk's 30).
TEST(AdviceAgreement, AdvisesRankingOfTheStoredPointsMatchesTheReports) {
  const testing::Csv csv =
      testing::ReadCsv(testing::SourceDir() + "/tests/data/advice_points.csv");
  ASSERT_EQ(csv.rows.size(), 5u);
  const auto cell = [&](const std::vector<std::string>& row, const char* name) {
    const int c = csv.column(name);
    EXPECT_GE(c, 0) << name;
    return row.at(static_cast<size_t>(c));
  };
  std::vector<SweepMeasurement> points;
  for (const auto& row : csv.rows) {
    SweepMeasurement p;
    p.method = cell(row, "method");
    p.partition = cell(row, "partition");
    p.parameter_name = cell(row, "parameter_name");
    p.status = cell(row, "status");
    p.parameter = std::stod(cell(row, "parameter"));
    p.error = std::stod(cell(row, "error"));
    p.e_pos = std::stod(cell(row, "e_pos"));
    p.timing.samples_us.assign(7, 0.0);  // 7 timed rounds: the columns hold their summary
    p.timing.median_us = std::stod(cell(row, "time_us_median"));
    p.timing.ci95_low_us = std::stod(cell(row, "time_us_ci95_low"));
    p.timing.ci95_high_us = std::stod(cell(row, "time_us_ci95_high"));
    p.timing.ci_level = std::stod(cell(row, "time_us_ci_level"));
    points.push_back(p);
  }
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : points) all.push_back(&p);
  const std::vector<RankedLine> ranked = WithVerdicts(RankAtTarget(all, "e_pos", "time_us", 1e-3));
  ASSERT_EQ(ranked.size(), 2u);
  const RankedLine& best = ranked[0];
  // rk4 interpolated between h = 0.1 (e_pos 2e-3, 10 us) and 0.05 (1.25e-4, 20 us):
  // w = log(0.5) / log(0.0625) = 1/4, 10 * 2^(1/4) = 11.89 us; esdirk at its loosest run
  // (e_pos 5e-4 <= 1e-3): 30 us; factor 30 / 11.89 = 2.52 [29 / 12.49, 31 / 11.30].
  EXPECT_EQ(best.line.method, "rk4");
  EXPECT_EQ(best.verdict, "winner");
  EXPECT_NEAR(best.line.cost.value, 10 * std::pow(2.0, 0.25), 1e-9);
  EXPECT_NEAR(best.line.parameter, 0.1 * std::pow(0.5, 0.25), 1e-12);
  EXPECT_NEAR(best.factor.value, 30 / (10 * std::pow(2.0, 0.25)), 1e-9);
  EXPECT_NEAR(best.factor.low, 29 / (10.5 * std::pow(2.0, 0.25)), 1e-9);
  EXPECT_NEAR(best.factor.high, 31 / (9.5 * std::pow(2.0, 0.25)), 1e-9);
  // Coverage: rk4's interpolated cost 1 - 2/128 = 0.96875, the factor 1 - 2/128 - 1/128.
  EXPECT_EQ(best.line.cost.level, 0.96875);
  EXPECT_EQ(best.factor.level, 0.953125);
  EXPECT_FALSE(NearThreshold(best.factor));
  EXPECT_EQ(ranked[1].line.method, "esdirk");
  EXPECT_EQ(ranked[1].line.basis, kBasisRun);
  EXPECT_EQ(ranked[1].line.cost.value, 30);
}

TEST(EqualAccuracy, TheIntervalIsInterpolatedWithTheCostsWeight) {
  // Half-way in log(error) between (1e-2: 100 in [80, 150]) and (1e-4: 10000 in [9000, 12000]).
  const std::vector<SweepPoint> curve = {{0.01, 1e-2, 100, 80, 150},
                                         {0.001, 1e-4, 10000, 9000, 12000}};
  const EqualAccuracy ea = InterpolateAtError(curve, 1e-3);
  ASSERT_TRUE(ea.cost);
  EXPECT_NEAR(*ea.cost, 1000, 1e-9);
  EXPECT_NEAR(*ea.cost_low, std::sqrt(80.0 * 9000), 1e-9);
  EXPECT_NEAR(*ea.cost_high, std::sqrt(150.0 * 12000), 1e-9);
}

TEST(EqualAccuracy, AFactorCarriesTheConservativeIntervalAndAWinNeedsItAboveOnePointOne) {
  const Cost a{100, 95, 105, true}, b{130, 125, 135, true};
  const Factor f = CostFactor(b, a);
  EXPECT_NEAR(f.value, 1.3, 1e-12);
  EXPECT_NEAR(f.low, 125.0 / 105, 1e-12);
  EXPECT_NEAR(f.high, 135.0 / 95, 1e-12);
  EXPECT_TRUE(Wins(f));  // 1.19 > 1.1
  EXPECT_EQ(Verdict(a, b), "a");
  EXPECT_EQ(Verdict(b, a), "b");
  // Same medians, wider intervals: the low end 1.0 is inside the tie.
  const Cost wa{100, 90, 125, true}, wb{130, 125, 160, true};
  EXPECT_EQ(Verdict(wa, wb), "tie");
  // 1.3 without intervals (counts) wins by the 20 % rule, 1.15 does not.
  EXPECT_EQ(Verdict({100, 100, 100, false}, {130, 130, 130, false}), "a");
  EXPECT_EQ(Verdict({100, 100, 100, false}, {115, 115, 115, false}), "tie");
  EXPECT_DOUBLE_EQ(WinThreshold(f), 1.1);
}

SweepMeasurement Pt(const std::string& method, double parameter, double error, double cost,
                    const std::string& status = "ok") {
  SweepMeasurement p;
  p.method = method;
  p.partition = "none";
  p.parameter = parameter;
  p.error = error;
  p.e_pos = std::numeric_limits<double>::quiet_NaN();
  p.status = status;
  p.stats.rhs_components_slow = static_cast<std::int64_t>(cost);
  return p;
}

TEST(EqualAccuracy, ALineMoreAccurateAtItsLoosestReachesTheTargetAtThatRunsCost) {
  // rk4's loosest run (error 1e-4, cost 10) is already more accurate than 1e-2: its cost
  // to reach error <= 1e-2 is 10 (SPEC 3), and it beats euler, whose cost at 1e-2 is
  // interpolated between (5e-2, 10) and (5e-3, 100): 10 * 10^(log 5 / log 10) = 50.
  const std::vector<SweepMeasurement> pts = {Pt("rk4", 0.01, 1e-4, 10), Pt("rk4", 0.005, 1e-5, 20),
                                             Pt("euler", 0.01, 5e-2, 10), Pt("euler", 0.001, 5e-3, 100)};
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : pts) all.push_back(&p);
  const auto ranked = WithVerdicts(RankAtTarget(all, "error", "rhs_evals", 1e-2));
  ASSERT_EQ(ranked.size(), 2u);
  EXPECT_EQ(ranked[0].line.method, "rk4");
  EXPECT_EQ(ranked[0].rank, 1);
  EXPECT_EQ(ranked[0].verdict, "winner");
  EXPECT_EQ(ranked[0].line.basis, kBasisRun);
  EXPECT_TRUE(ranked[0].line.more_accurate);
  EXPECT_EQ(ranked[0].line.cost.value, 10);
  EXPECT_EQ(ranked[0].line.parameter, 0.01);
  EXPECT_EQ(ranked[0].line.loosest_error, 1e-4);
  EXPECT_NEAR(ranked[0].factor.value, 5.0, 1e-9);     // a win with its factor
  EXPECT_NEAR(ranked[0].dominance.value, 5.0, 1e-9);  // and it dominates: more accurate too
  EXPECT_EQ(ranked[1].line.method, "euler");
  EXPECT_EQ(ranked[1].rank, 2);
  EXPECT_EQ(ranked[1].verdict, "slower");
  EXPECT_EQ(ranked[1].line.basis, kBasisInterpolated);
  EXPECT_NEAR(ranked[1].line.cost.value, 50.0, 1e-9);
  EXPECT_FALSE(ranked[1].line.more_accurate);
  EXPECT_FALSE(std::isfinite(ranked[1].dominance.value));
}

TEST(EqualAccuracy, NotReachedOnlyWhenNoRunIsAtLeastAsAccurate) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The loosest usable run (h = 0.1, error 1e-4, cost 50 in [45, 55]) is already more
  // accurate than 1e-2; a looser run (h = 0.2) failed.  Reached at that run's own cost
  // and interval (never interpolated toward a cost that does not exist).
  const std::vector<SweepPoint> accurate = {{0.2, nan, nan}, {0.1, 1e-4, 50, 45, 55}, {0.01, 1e-6, 500}};
  const EqualAccuracy a = InterpolateAtError(accurate, 1e-2);
  ASSERT_TRUE(a.cost);
  EXPECT_TRUE(a.miss.empty());
  EXPECT_EQ(*a.cost, 50);
  EXPECT_EQ(*a.cost_low, 45);
  EXPECT_EQ(*a.cost_high, 55);
  EXPECT_EQ(*a.h, 0.1);
  ASSERT_TRUE(a.run);
  EXPECT_EQ(a.run->error, 1e-4);
  EXPECT_TRUE(a.more_accurate);
  EXPECT_EQ(a.unusable_looser, 1);
  // One usable run, more accurate: reached there; a run exactly at the target: its own
  // cost, not "more accurate".
  EXPECT_EQ(*InterpolateAtError({{0.1, 1e-4, 50}}, 1e-2).cost, 50);
  const EqualAccuracy exact = InterpolateAtError({{0.2, 1e-1, 5}, {0.1, 1e-2, 50}, {0.05, 1e-3, 500}}, 1e-2);
  ASSERT_TRUE(exact.cost);
  EXPECT_EQ(*exact.cost, 50);
  EXPECT_FALSE(exact.more_accurate);
  // Tight side: never that accurate.
  const EqualAccuracy n = InterpolateAtError({{0.1, 1e-1, 5}, {0.01, 5e-2, 50}}, 1e-3);
  EXPECT_FALSE(n.cost);
  EXPECT_EQ(n.miss, kMissNeverAccurate);
  EXPECT_FALSE(n.run);
  // Every run failed (no error); the runs with error <= E untimed: no usable points.
  EXPECT_EQ(InterpolateAtError({{0.1, nan, nan}, {0.01, nan, nan}}, 1e-2).miss, kMissNoPoints);
  EXPECT_EQ(InterpolateAtError({{0.1, 1e-1, nan}, {0.01, 1e-3, nan}}, 1e-2).miss, kMissNoPoints);
  EXPECT_EQ(InterpolateAtError({{0.1, 1e-1, 5}, {0.01, 1e-3, nan}}, 1e-2).miss, kMissNoPoints);
  EXPECT_EQ(InterpolateAtError({{0.1, 1e-1, 5}}, -1).miss, kMissBadTarget);
  // Bracketed by two envelope runs: interpolated, the interval's ends alike (an end
  // without an interval counts as the cost itself).
  const EqualAccuracy i = InterpolateAtError(accurate, 1e-5);
  ASSERT_TRUE(i.cost);
  EXPECT_FALSE(i.run);
  EXPECT_NEAR(*i.cost, std::sqrt(50.0 * 500), 1e-9);
  EXPECT_NEAR(*i.cost_low, std::sqrt(45.0 * 500), 1e-9);
  EXPECT_NEAR(*i.cost_high, std::sqrt(55.0 * 500), 1e-9);
  EXPECT_NEAR(*i.h, std::sqrt(0.1 * 0.01), 1e-12);
}

TEST(EqualAccuracy, ANonMonotoneLineIsReducedToItsLowerEnvelope) {
  // (h, error, cost): B is dominated by A (A more accurate and cheaper), D by C.  The
  // envelope is A (10, 5e-2), C (100, 1e-3), E (400, 1e-4); at 1e-2 the cost lies
  // between A and C.  The old pairing by step (B, C) would have given 43.
  const std::vector<SweepPoint> line = {{0.2, 5e-2, 10}, {0.1, 8e-2, 20}, {0.05, 1e-3, 100},
                                        {0.04, 2e-3, 120}, {0.02, 1e-4, 400}};
  const double w = std::log(1e-2 / 5e-2) / std::log(1e-3 / 5e-2);
  const EqualAccuracy at = InterpolateAtError(line, 1e-2);
  ASSERT_TRUE(at.cost);
  EXPECT_NEAR(*at.cost, 10 * std::pow(10.0, w), 1e-9);  // 25.8
  EXPECT_NEAR(*at.h, 0.2 * std::pow(0.25, w), 1e-12);
  EXPECT_LT(*at.cost, 26);
  // At 1.5e-3 (between C and D's errors) D is no bracket: dropped, so A and C again.
  const double w2 = std::log(1.5e-3 / 5e-2) / std::log(1e-3 / 5e-2);
  EXPECT_NEAR(*InterpolateAtError(line, 1.5e-3).cost, 10 * std::pow(10.0, w2), 1e-9);
  // Order of the runs does not matter.
  std::vector<SweepPoint> shuffled = {line[3], line[0], line[4], line[2], line[1]};
  EXPECT_NEAR(*InterpolateAtError(shuffled, 1e-2).cost, *at.cost, 1e-12);
  // A run more accurate and cheaper than a looser one (e.g. an adaptive method rejecting
  // steps at a loose tolerance): the looser one is dropped, and the line reaches 1e-2 at
  // the cheaper run's own cost, 30, not at an interpolation toward the dearer run (40.5).
  const EqualAccuracy cheaper = InterpolateAtError({{0.2, 5e-2, 50}, {0.1, 1e-3, 30}}, 1e-2);
  ASSERT_TRUE(cheaper.cost);
  EXPECT_EQ(*cheaper.cost, 30);
  EXPECT_EQ(*cheaper.h, 0.1);
  EXPECT_TRUE(cheaper.more_accurate);
  // Equal costs: the more accurate run is kept; equal errors: the cheaper.
  EXPECT_EQ(*InterpolateAtError({{0.2, 5e-2, 30}, {0.1, 1e-3, 30}}, 1e-2).h, 0.1);
  EXPECT_EQ(*InterpolateAtError({{0.2, 1e-3, 30}, {0.1, 1e-3, 60}}, 1e-2).cost, 30);
}

// Synthetic work-precision curves like the crossover's at tau_m = 0.5 ms: an adaptive
// multirate line whose loosest tolerance is already 100x more accurate than the band.
TEST(EqualAccuracy, ABandWhereALineIsMoreAccurateAndCheaperAtItsLoosestIsItsWin) {
  const auto band = [](double mr_loosest_cost) {
    std::vector<SweepMeasurement> pts = {
        Pt("cvode/BDF", 1e-1, 1e-1, 100), Pt("cvode/BDF", 1e-3, 1e-3, 400),
        Pt("mri-adaptive/dirk", 1e-1, 1e-4, mr_loosest_cost),
        Pt("mri-adaptive/dirk", 1e-2, 1e-5, 4 * mr_loosest_cost),
        // never as accurate as the band: not reached
        Pt("mr-euler-forward/m=16", 0.05, 0.5, 20), Pt("mr-euler-forward/m=16", 0.02, 0.2, 50)};
    for (auto& p : pts)
      if (p.method != "cvode/BDF") p.partition = "rotors";
    return CompareAtBands(pts, [](const SweepMeasurement& p) { return p.partition != "none"; },
                          "error", "rhs_evals", {1e-2});
  };
  // cvode at 1e-2: 200 (half-way in log between 100 and 400); mri-adaptive reaches 1e-2 at
  // its loosest run, 50 at error 1e-4: 4x cheaper (and more accurate), a multirate win.
  const BandVerdict dom = band(50).front();
  ASSERT_TRUE(dom.multirate.has_value());
  ASSERT_TRUE(dom.single.has_value());
  EXPECT_EQ(dom.multirate->method, "mri-adaptive/dirk");
  EXPECT_EQ(dom.multirate->cost.value, 50);
  EXPECT_EQ(dom.multirate->basis, kBasisRun);
  EXPECT_NEAR(dom.single->cost.value, 200, 1e-9);
  EXPECT_NEAR(dom.factor.value, 4.0, 1e-9);
  EXPECT_EQ(dom.equal_accuracy_verdict, "multirate");
  EXPECT_EQ(dom.verdict, "multirate");
  EXPECT_EQ(dom.dominates, "multirate");
  ASSERT_TRUE(dom.dominant.has_value());
  EXPECT_EQ(dom.dominant->method, "mri-adaptive/dirk");
  EXPECT_EQ(dom.dominant->loosest_parameter, 1e-1);
  EXPECT_EQ(dom.dominant->loosest_error, 1e-4);
  EXPECT_NEAR(dom.dominance.value, 4.0, 1e-9);
  // At 180 (cvode 200 / 180 = 1.11 < 1.2 without intervals): a tie, nothing dominates.
  const BandVerdict no = band(180).front();
  EXPECT_EQ(no.verdict, "tie");
  EXPECT_EQ(no.equal_accuracy_verdict, "tie");
  EXPECT_TRUE(no.dominates.empty());
  EXPECT_FALSE(no.dominant.has_value());
  // At 300: dearer than cvode by 1.5, a single-rate win (it is reached, just dearer).
  const BandVerdict loss = band(300).front();
  EXPECT_EQ(loss.verdict, "single-rate");
  EXPECT_NEAR(loss.factor.value, 200.0 / 300, 1e-9);
  EXPECT_TRUE(loss.dominates.empty());

  // The ranking (advise, scale): the dominating line ranks first with its factor.
  std::vector<SweepMeasurement> pts = {Pt("cvode/BDF", 1e-1, 1e-1, 100), Pt("cvode/BDF", 1e-3, 1e-3, 400),
                                       Pt("mri-adaptive/dirk", 1e-1, 1e-4, 50),
                                       Pt("mri-adaptive/dirk", 1e-2, 1e-5, 200),
                                       Pt("euler", 0.05, 0.5, 20), Pt("euler", 0.02, 0.2, 50)};
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : pts) all.push_back(&p);
  const auto ranked = WithVerdicts(RankAtTarget(all, "error", "rhs_evals", 1e-2));
  ASSERT_EQ(ranked.size(), 3u);
  EXPECT_EQ(ranked[0].line.method, "mri-adaptive/dirk");
  EXPECT_EQ(ranked[0].rank, 1);
  EXPECT_EQ(ranked[0].verdict, "winner");
  EXPECT_NEAR(ranked[0].factor.value, 4.0, 1e-9);
  EXPECT_NEAR(ranked[0].dominance.value, 4.0, 1e-9);
  EXPECT_EQ(ranked[1].line.method, "cvode/BDF");
  EXPECT_EQ(ranked[1].rank, 2);
  EXPECT_EQ(ranked[1].verdict, "slower");
  EXPECT_EQ(ranked[2].line.method, "euler");
  EXPECT_EQ(ranked[2].verdict, "not reached");
  EXPECT_EQ(ranked[2].line.miss, kMissNeverAccurate);
  EXPECT_FALSE(std::isfinite(ranked[2].line.loosest_cost.value));
}

TEST(EqualAccuracy, RankedLinesNameTheRunnerUpOfAnotherFamily) {
  const std::vector<SweepMeasurement> pts = {
      Pt("mr-euler-forward/m=4", 0.02, 1e-1, 100), Pt("mr-euler-forward/m=4", 0.01, 1e-3, 1000),
      Pt("mr-euler-forward/m=8", 0.02, 1e-1, 105), Pt("mr-euler-forward/m=8", 0.01, 1e-3, 1050),
      Pt("rk4", 0.02, 1e-1, 300), Pt("rk4", 0.01, 1e-3, 3000)};
  std::vector<SweepMeasurement> part = pts;
  for (auto& p : part) p.partition = "rotors";
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : part) all.push_back(&p);
  all[4] = &pts[4];  // rk4 on none
  all[5] = &pts[5];
  const auto ranked = WithVerdicts(RankAtTarget(all, "error", "rhs_evals", 1e-2));
  ASSERT_EQ(ranked.size(), 3u);
  EXPECT_EQ(ranked[0].verdict, "winner");  // over rk4 at 3x, not over its own m = 8
  EXPECT_NEAR(ranked[0].factor.value, 3.0, 1e-9);
  EXPECT_EQ(ranked[1].verdict, "tie");  // m = 8, 5 % dearer
  EXPECT_EQ(ranked[2].verdict, "slower");
}

TEST(SweepExtension, EverySweepGoesToItsLimitOnTheOutputGrid) {
  // error = 2 h on a grid of output_dt = 0.1; unstable (failed) above h = 0.03; a line
  // blowing up (error >= 1 without failing) above h = 0.015.
  SweepLine fixed{"euler", {"none", 2, 0}, 1, "h", {0.002, 0.005}, nullptr};
  SweepLine unstable{"rk4", {"none", 2, 0}, 1, "h", {0.002, 0.005}, nullptr};
  SweepLine blowing{"heun", {"none", 2, 0}, 1, "h", {0.002, 0.005}, nullptr};
  SweepLine tol{"cvode/BDF", {"none", 2, 0}, 1, "rtol", {1e-6, 1e-5}, nullptr};
  std::vector<SweepCase> cases;
  for (const SweepLine* l : {&fixed, &unstable, &blowing, &tol})
    for (double v : l->values) cases.push_back({0, l, v, false});
  int calls = 0;
  const auto measure = [&](const std::vector<SweepCase>& batch) {
    ++calls;
    std::vector<SweepMeasurement> out;
    for (const auto& c : batch) {
      SweepMeasurement p;
      p.method = c.line->method;
      p.partition = "none";
      p.parameter_name = c.line->parameter_name;
      p.parameter = c.value;
      p.status = c.line == &unstable && c.value > 0.03 ? "failed" : "ok";
      p.error = c.line == &tol ? c.value : c.line == &blowing && c.value > 0.015 ? 5.0 : 2 * c.value;
      p.e_pos = std::numeric_limits<double>::quiet_NaN();
      out.push_back(p);
    }
    return out;
  };
  std::vector<SweepCase> all;
  const auto points = ExtendSweeps(cases, 0.1, measure, 8, &all);
  ASSERT_EQ(points.size(), all.size());
  std::map<const SweepLine*, std::vector<double>> ext;
  std::map<const SweepLine*, std::vector<std::string>> status;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].extended) continue;
    ext[all[i].line].push_back(points[i].parameter);
    status[all[i].line].push_back(points[i].status);
  }
  // 0.005 -> 0.01 -> 0.02 -> 0.05 -> 0.1 (output_dt: the limit of SPEC 6.2), past the
  // band (error 0.1 at h = 0.05): steps of the 0.1 grid, each at least 1.5x the last.
  EXPECT_EQ(ext[&fixed], (std::vector<double>{0.01, 0.02, 0.05, 0.1}));
  // The same ladder, stopped by the failure at 0.05 (the stability limit), kept as a
  // failed point.
  EXPECT_EQ(ext[&unstable], (std::vector<double>{0.01, 0.02, 0.05}));
  EXPECT_EQ(status[&unstable].back(), "failed");
  // Stopped by the blow-up at 0.02 (error 5), which is kept.
  EXPECT_EQ(ext[&blowing], (std::vector<double>{0.01, 0.02}));
  // Tolerances x10 up to 0.1, then 0.5 (rtol must be < 1), where they stop.
  ASSERT_EQ(ext[&tol].size(), 5u);
  EXPECT_NEAR(ext[&tol][3], 0.1, 1e-15);
  EXPECT_NEAR(ext[&tol].back(), 0.5, 1e-15);
  EXPECT_EQ(calls, 6);  // the sweep, then 5 rounds
  // With the span known (1 s: 10 output intervals), fixed steps go on beyond output_dt
  // on their own mesh, h = j output_dt with j dividing 10: 0.2, then 0.5, where the error
  // 2 h = 1 is a blow-up that stops it short of the span.
  std::vector<SweepCase> beyond_all;
  const auto beyond = ExtendSweeps(cases, 0.1, measure, 8, &beyond_all, [](size_t) { return 1.0; });
  std::vector<double> euler_beyond;
  for (size_t i = 0; i < beyond.size(); ++i)
    if (beyond[i].extended && beyond_all[i].line == &fixed) euler_beyond.push_back(beyond[i].parameter);
  EXPECT_EQ(euler_beyond, (std::vector<double>{0.01, 0.02, 0.05, 0.1, 0.2, 0.5}));
  EXPECT_EQ(CoarseStride("h", 0.2, 0.1), 2);
  EXPECT_EQ(CoarseStride("H", 0.5, 0.1), 5);
  EXPECT_EQ(CoarseStride("h", 0.1, 0.1), 1);
  EXPECT_EQ(CoarseStride("h", 0.15, 0.1), 1);  // not a whole multiple: never proposed
  EXPECT_EQ(CoarseStride("rtol", 0.5, 0.1), 1);
  // --quick's bound: 3 rounds, so at most 3 looser points per line.
  calls = 0;
  const auto quick = ExtendSweeps(cases, 0.1, measure, ExtensionRounds(true), nullptr);
  EXPECT_EQ(calls, 4);
  EXPECT_LE(quick.size(), cases.size() + 3 * 4);
  // Nothing to extend: a line at output_dt, whose loosest point failed, or blew up.
  std::vector<SweepMeasurement> at_limit = {measure({{0, &fixed, 0.1, false}})};
  std::vector<const SweepMeasurement*> r = {&at_limit[0]};
  EXPECT_FALSE(NextLooserValue("h", r, 0.1).has_value());
  at_limit[0].parameter = 0.05;
  EXPECT_NEAR(NextLooserValue("h", r, 0.1).value(), 0.1, 1e-15);
  at_limit[0].status = "failed";
  at_limit[0].error = 1e-3;
  EXPECT_FALSE(NextLooserValue("h", r, 0.1).has_value());
  at_limit[0].status = "ok";
  at_limit[0].error = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(NextLooserValue("h", r, 0.1).has_value());
}

TEST(SweepExtension, AStepBeyondTheOutputIntervalIsMeasuredOnItsOwnMesh) {
  // rk4 at h = 0.2 on the 12-state quadrotor's 0.1 s grid (stable there, issue 32): run
  // with output_dt = 0.2 (SPEC 6.2) and its errors against every 2nd row of the 0.1 s
  // reference, the same as against a reference made on its own 0.2 s mesh (CVODE at
  // 1e-12: agreement to its tolerance).
  const Registry registry = Registry::BuiltIn();
  const auto problem = BuildProblem(
      registry, ParseStudyConfig(registry, LoadConfigTable(std::nullopt, {"model=quadrotor", "t_final=2"})));
  const RunResult fine = ExactReference(*problem, 0.1), coarse = ExactReference(*problem, 0.2);
  ASSERT_TRUE(fine.status.ok && coarse.status.ok);
  SweepLine rk4{"rk4", {"none", problem->dim(), {}}, 1, "h", {0.2}, [](double h) {
                  IntegratorOptions o;
                  o.name = "rk4";
                  o.h = h;
                  return o;
                }};
  const SweepMeasurement p = MeasureSweepPoint(*problem, {0.1, 0, 0, true}, rk4, 0.2, fine.y);
  ASSERT_EQ(p.status, "ok") << p.reason;
  const Measured direct = Measure(*problem, rk4.options(0.2), rk4.partition, 0.2, 0, 0);
  ASSERT_EQ(direct.run.y.rows(), 11);
  const double expected = GlobalStateError(direct.run.y, coarse.y);
  EXPECT_GT(p.error, 1e-8);
  EXPECT_NEAR(p.error, expected, 1e-6 * expected);
  const double e_pos = MaxPositionRelativeError(direct.run.y, coarse.y);
  EXPECT_NEAR(p.e_pos, e_pos, 1e-6 * e_pos);
  EXPECT_EQ(p.stats.steps_slow, 10);  // 2 s at h = 0.2
}

}  // namespace
}  // namespace quadmr
