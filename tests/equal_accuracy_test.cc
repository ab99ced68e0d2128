// SPEC 3's equal accuracy on both sides: the median's distribution-free 95 % interval,
// interpolation of a cost and its interval between a line's own bracketing points, the
// factor interval and the 1.1 rule, the ranking with verdicts, and the sweep extension
// on the loose side.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "evaluation/timing.h"
#include "studies/runs/crossover_bands.h"
#include "studies/runs/equal_accuracy.h"
#include "studies/runs/sweep.h"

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

TEST(EqualAccuracy, ACoarsestPointMoreAccurateThanTheTargetIsNeverItsCost) {
  // rk4's coarsest point (error 1e-4, cost 10) is 100x more accurate than 1e-2: it is no
  // bound for rk4's cost at 1e-2.  euler brackets 1e-2 and wins there alone.
  const std::vector<SweepMeasurement> pts = {Pt("rk4", 0.01, 1e-4, 10), Pt("rk4", 0.005, 1e-5, 20),
                                             Pt("euler", 0.01, 5e-2, 10), Pt("euler", 0.001, 5e-3, 100)};
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : pts) all.push_back(&p);
  const auto ranked = WithVerdicts(RankAtTarget(all, "error", "rhs_evals", 1e-2));
  ASSERT_EQ(ranked.size(), 2u);
  EXPECT_EQ(ranked[0].line.method, "euler");
  EXPECT_EQ(ranked[0].rank, 1);
  EXPECT_EQ(ranked[0].verdict, "winner");
  EXPECT_EQ(ranked[1].line.method, "rk4");
  // Not ranked, but said: its loosest point is more accurate and cheaper than euler at 1e-2.
  EXPECT_EQ(ranked[1].verdict, kVerdictDominates);
  EXPECT_EQ(ranked[1].rank, 0);
  // Had the swept point stood in (cost 10), rk4 would rank first: it must not.
  EXPECT_GT(ranked[0].line.cost.value, 10);
}

TEST(EqualAccuracy, TheTwoKindsOfNotReachedAreTold) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Loose side: the loosest usable point (h = 0.1, error 1e-4) is already more accurate
  // than 1e-2; a looser point (h = 0.2) failed.  Not reached, and the point is kept aside,
  // never as the cost.
  const std::vector<SweepPoint> accurate = {{0.2, nan, nan}, {0.1, 1e-4, 50, 45, 55}, {0.01, 1e-6, 500}};
  const EqualAccuracy a = InterpolateAtError(accurate, 1e-2);
  EXPECT_FALSE(a.cost);
  EXPECT_EQ(a.miss, kMissMoreAccurate);
  ASSERT_TRUE(a.loosest);
  EXPECT_EQ(a.loosest->h, 0.1);
  EXPECT_EQ(a.loosest->error, 1e-4);
  EXPECT_EQ(a.loosest->cost, 50);
  EXPECT_EQ(a.unusable_looser, 1);
  EXPECT_NE(a.note.find("more accurate"), std::string::npos) << a.note;
  // One usable point, more accurate: the same kind.
  EXPECT_EQ(InterpolateAtError({{0.1, 1e-4, 50}}, 1e-2).miss, kMissMoreAccurate);
  // Tight side: never that accurate; no loosest point is reported.
  const EqualAccuracy n = InterpolateAtError({{0.1, 1e-1, 5}, {0.01, 5e-2, 50}}, 1e-3);
  EXPECT_FALSE(n.cost);
  EXPECT_EQ(n.miss, kMissNeverAccurate);
  EXPECT_FALSE(n.loosest);
  // Every point failed (no error); errors on both sides without costs (untimed).
  EXPECT_EQ(InterpolateAtError({{0.1, nan, nan}, {0.01, nan, nan}}, 1e-2).miss, kMissNoPoints);
  EXPECT_EQ(InterpolateAtError({{0.1, 1e-1, nan}, {0.01, 1e-3, nan}}, 1e-2).miss, kMissNoPoints);
  // The kind goes by the errors: an untimed point more accurate than the target is the
  // loosest, without a cost (so it can dominate nothing).
  const EqualAccuracy u = InterpolateAtError({{0.1, nan, nan}, {0.01, 1e-3, nan}}, 1e-2);
  EXPECT_EQ(u.miss, kMissMoreAccurate);
  ASSERT_TRUE(u.loosest);
  EXPECT_EQ(u.loosest->h, 0.01);
  EXPECT_EQ(u.unusable_looser, 1);
  EXPECT_FALSE(Dominates({u.loosest->cost, nan, nan, false}, {200, 200, 200, false}));
  // Bracketed: no kind.
  EXPECT_TRUE(InterpolateAtError(accurate, 1e-5).miss.empty());
}

TEST(EqualAccuracy, AMoreAccurateLoosestPointDominatesOnlyBeyondTheTieRule) {
  const Cost other{200, 190, 210, true};
  EXPECT_TRUE(Dominates({50, 45, 55, true}, other));     // 190 / 55 = 3.5 > 1.1
  EXPECT_FALSE(Dominates({180, 170, 190, true}, other));  // 190 / 190 = 1: a tie
  EXPECT_FALSE(Dominates({250, 240, 260, true}, other));  // dearer
  EXPECT_FALSE(Dominates({}, other));                     // untimed
  // Counts (no interval): beyond 1.2.
  EXPECT_TRUE(Dominates({100, 100, 100, false}, {130, 130, 130, false}));
  EXPECT_FALSE(Dominates({100, 100, 100, false}, {115, 115, 115, false}));
}

// Synthetic work-precision curves like the crossover's at tau_m = 0.5 ms: an adaptive
// multirate line whose loosest tolerance is already 100x more accurate than the band.
TEST(EqualAccuracy, ABandWhereANotReachedLineIsMoreAccurateAndCheaperSaysSo) {
  const auto band = [](double mr_loosest_cost) {
    std::vector<SweepMeasurement> pts = {
        Pt("cvode/BDF", 1e-1, 1e-1, 100), Pt("cvode/BDF", 1e-3, 1e-3, 400),
        Pt("mri-adaptive/dirk", 1e-1, 1e-4, mr_loosest_cost),
        Pt("mri-adaptive/dirk", 1e-2, 1e-5, 4 * mr_loosest_cost),
        // never as accurate as the band: the other kind of "not reached"
        Pt("mr-euler-forward/m=16", 0.05, 0.5, 20), Pt("mr-euler-forward/m=16", 0.02, 0.2, 50)};
    for (auto& p : pts)
      if (p.method != "cvode/BDF") p.partition = "rotors";
    return CompareAtBands(pts, [](const SweepMeasurement& p) { return p.partition != "none"; },
                          "error", "rhs_evals", {1e-2});
  };
  // cvode at 1e-2: 200 (half-way in log between 100 and 400); mri-adaptive's loosest
  // point costs 50 at error 1e-4: 4x cheaper and more accurate.
  const BandVerdict dom = band(50).front();
  EXPECT_FALSE(dom.multirate.has_value());  // no multirate line reaches the band
  ASSERT_TRUE(dom.single.has_value());
  EXPECT_NEAR(dom.single->cost.value, 200, 1e-9);
  EXPECT_EQ(dom.equal_accuracy_verdict, "single-rate");
  EXPECT_EQ(dom.dominates, "multirate");
  EXPECT_EQ(dom.verdict, std::string("multirate ") + kVerdictDominates);
  ASSERT_TRUE(dom.dominant.has_value());
  EXPECT_EQ(dom.dominant->method, "mri-adaptive/dirk");
  EXPECT_FALSE(dom.dominant->reached);
  EXPECT_FALSE(std::isfinite(dom.dominant->cost.value));  // no cost at the band
  EXPECT_EQ(dom.dominant->loosest_parameter, 1e-1);
  EXPECT_EQ(dom.dominant->loosest_error, 1e-4);
  EXPECT_NEAR(dom.dominance.value, 4.0, 1e-9);
  EXPECT_FALSE(std::isfinite(dom.factor.value));  // no factor at equal accuracy
  // Its loosest point at 180 (cvode 200 / 180 = 1.11 < 1.2): more accurate, not cheaper
  // by the rule; the band stays single-rate and nothing dominates.
  const BandVerdict no = band(180).front();
  EXPECT_EQ(no.verdict, "single-rate");
  EXPECT_TRUE(no.dominates.empty());
  EXPECT_FALSE(no.dominant.has_value());

  // The ranking (advise, scale) tells the kinds apart per line.
  std::vector<SweepMeasurement> pts = {Pt("cvode/BDF", 1e-1, 1e-1, 100), Pt("cvode/BDF", 1e-3, 1e-3, 400),
                                       Pt("mri-adaptive/dirk", 1e-1, 1e-4, 50),
                                       Pt("mri-adaptive/dirk", 1e-2, 1e-5, 200),
                                       Pt("euler", 0.05, 0.5, 20), Pt("euler", 0.02, 0.2, 50)};
  std::vector<const SweepMeasurement*> all;
  for (const auto& p : pts) all.push_back(&p);
  const auto ranked = WithVerdicts(RankAtTarget(all, "error", "rhs_evals", 1e-2));
  ASSERT_EQ(ranked.size(), 3u);
  EXPECT_EQ(ranked[0].line.method, "cvode/BDF");
  EXPECT_EQ(ranked[0].rank, 1);
  EXPECT_EQ(ranked[1].line.method, "mri-adaptive/dirk");
  EXPECT_EQ(ranked[1].rank, 0);  // never ranked with a made-up cost
  EXPECT_EQ(ranked[1].verdict, kVerdictDominates);
  EXPECT_EQ(ranked[1].line.miss, kMissMoreAccurate);
  EXPECT_NEAR(ranked[1].dominance.value, 4.0, 1e-9);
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

TEST(SweepExtension, FixedStepsGrowOnTheOutputGridUntilTheBandOrTheStabilityLimit) {
  // error = 2 h on a grid of output_dt = 0.1; unstable (failed) above h = 0.03.
  SweepLine fixed{"euler", {"none", 2, 0}, 1, "h", {0.002, 0.005}, nullptr};
  SweepLine unstable{"rk4", {"none", 2, 0}, 1, "h", {0.002, 0.005}, nullptr};
  SweepLine tol{"cvode/BDF", {"none", 2, 0}, 1, "rtol", {1e-6, 1e-5}, nullptr};
  std::vector<SweepCase> cases;
  for (const SweepLine* l : {&fixed, &unstable, &tol})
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
      p.error = c.line == &tol ? c.value : 2 * c.value;
      p.e_pos = std::numeric_limits<double>::quiet_NaN();
      out.push_back(p);
    }
    return out;
  };
  std::vector<SweepCase> all;
  const auto points = ExtendSweeps(cases, 0.1, 0.1, measure, 8, &all);
  ASSERT_EQ(points.size(), all.size());
  std::vector<double> euler, rk4, cvode;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].extended) continue;
    (all[i].line == &fixed ? euler : all[i].line == &unstable ? rk4 : cvode).push_back(points[i].parameter);
  }
  // 0.005 -> 0.01 -> 0.02 -> 0.05 (error 0.1 reaches the band): steps of the 0.1 grid.
  EXPECT_EQ(euler, (std::vector<double>{0.01, 0.02, 0.05}));
  // The same ladder, stopped by the failure at 0.05 (the stability limit).
  EXPECT_EQ(rk4, (std::vector<double>{0.01, 0.02, 0.05}));
  EXPECT_EQ(points.back().status, "ok");
  // Tolerances x10 up to 1e-1, where they stop.
  ASSERT_EQ(cvode.size(), 4u);
  EXPECT_NEAR(cvode.back(), 0.1, 1e-15);
  EXPECT_EQ(calls, 5);  // the sweep, then 4 rounds
  // Nothing to extend: a line already reaching the band, or whose loosest point failed.
  std::vector<SweepMeasurement> reached = {measure({{0, &fixed, 0.05, false}})};
  std::vector<const SweepMeasurement*> r = {&reached[0]};
  EXPECT_FALSE(NextLooserValue("h", r, 0.1, 0.1).has_value());
  reached[0].status = "failed";
  reached[0].error = 1e-3;
  EXPECT_FALSE(NextLooserValue("h", r, 0.1, 0.1).has_value());
}

}  // namespace
}  // namespace quadmr
