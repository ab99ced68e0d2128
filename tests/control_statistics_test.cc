// Welch's one-sided t-test of the control study against a case computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "control/statistics.h"

namespace quadmr::control {
namespace {

// without = {1, 2, 3}: mean 2, sample variance 1;  with = {0, 1, 2}: mean 1, variance 1.
//   se^2 = 1/3 + 1/3 = 2/3,  t = (1 - 2) / sqrt(2/3) = -sqrt(3/2) = -1.2247448713915890
//   dof = (2/3)^2 / ((1/3)^2/2 + (1/3)^2/2) = (4/9) / (1/9) = 4
//   Student's t with 4 dof has F(t) = 1/2 + (3/4) (x - x^3/3), x = t / sqrt(4 + t^2)
//   (integrate f(t) = (3/8) (1 + t^2/4)^(-5/2) with that substitution):
//   x = -sqrt(1.5/5.5) = -sqrt(3/11), so p = 1/2 - (3/4) sqrt(3/11) (1 - 1/11)
//     = 1/2 - (15/22) sqrt(3/11) = 0.14393244...
//   improvement = 100 (2 - 1) / 2 = 50 %.
TEST(WelchOneSided, MatchesAHandComputedCase) {
  const WelchComparison c = WelchOneSided({1, 2, 3}, {0, 1, 2});
  EXPECT_DOUBLE_EQ(c.without_mean, 2.0);
  EXPECT_DOUBLE_EQ(c.with_mean, 1.0);
  EXPECT_DOUBLE_EQ(c.improvement_percent, 50.0);
  EXPECT_NEAR(c.t, -std::sqrt(1.5), 1e-14);
  EXPECT_NEAR(c.dof, 4.0, 1e-12);
  EXPECT_NEAR(c.p, 0.5 - (15.0 / 22.0) * std::sqrt(3.0 / 11.0), 1e-12);
  EXPECT_EQ(c.n_without, 3);
  EXPECT_EQ(c.n_with, 3);
}

// Unequal variances and sizes: without = {0, 4} (mean 2, s^2 = 8), with = {1, 1, 1, 5}
// (mean 2, s^2 = 4): d = 0, so t = 0 and p = 1/2 whatever the dof;
//   dof = (8/2 + 4/4)^2 / ((8/2)^2/1 + (4/4)^2/3) = 25 / (16 + 1/3) = 75/49.
// The same case's 95 % interval of with - without: -1 -+ t_{0.975, 4} sqrt(2/3), with
// t_{0.975, 4} = 2.7764451051977987 (Student's t table).
TEST(WelchOneSided, GivesTheDifferenceOfMeansWithItsWelchInterval) {
  const WelchComparison c = WelchOneSided({1, 2, 3}, {0, 1, 2});
  const double half = 2.7764451051977987 * std::sqrt(2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.diff_mean, -1.0);
  EXPECT_NEAR(c.ci95_low, -1.0 - half, 1e-12);
  EXPECT_NEAR(c.ci95_high, -1.0 + half, 1e-12);
  EXPECT_NEAR(half, 2.2669579, 1e-6);
}

// d = {-1, 0, -2}: mean -1, s = 1, n = 3: -1 -+ t_{0.975, 2} / sqrt(3), where Student's
// t with 2 dof has the closed-form quantile t_q = (2q - 1) / sqrt(2 q (1 - q)).
TEST(PairedMeanDifference, GivesTheMeanWithItsStudentInterval) {
  const PairedDifference p = PairedMeanDifference({-1, 0, -2});
  const double t = 0.95 / std::sqrt(2 * 0.975 * 0.025);
  EXPECT_DOUBLE_EQ(p.mean, -1.0);
  EXPECT_NEAR(p.ci95_high, -1.0 + t / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(p.ci95_low, -1.0 - t / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(p.n, 3);
  EXPECT_TRUE(std::isnan(PairedMeanDifference({1.0}).ci95_low));
}

TEST(FormatP, WritesTinyValuesAsABoundNeverAsCertainty) {
  EXPECT_EQ(FormatP(0.0), "p < 1e-16");
  EXPECT_EQ(FormatP(3e-300), "p < 1e-16");
  EXPECT_EQ(FormatP(9.99e-17), "p < 1e-16");
  EXPECT_EQ(FormatP(1e-16), "p = 1e-16");
  EXPECT_EQ(FormatP(0.0123456), "p = 0.0123");
  EXPECT_EQ(FormatP(0.5), "p = 0.5");
  EXPECT_EQ(FormatP(std::nan("")), "p = n/a");
}

TEST(WelchOneSided, UsesTheWelchSatterthwaiteDegreesOfFreedom) {
  const WelchComparison c = WelchOneSided({0, 4}, {1, 1, 1, 5});
  EXPECT_DOUBLE_EQ(c.t, 0.0);
  EXPECT_NEAR(c.dof, 75.0 / 49.0, 1e-14);
  EXPECT_NEAR(c.p, 0.5, 1e-14);
}

TEST(WelchOneSided, GivesNaNWithFewerThanTwoRunsAndSignedInfinityWithoutSpread) {
  EXPECT_TRUE(std::isnan(WelchOneSided({1.0}, {0.5, 0.7}).p));
  const WelchComparison c = WelchOneSided({2, 2, 2}, {1, 1});
  EXPECT_TRUE(std::isinf(c.t) && c.t < 0);
  EXPECT_EQ(c.p, 0.0);
}

}  // namespace
}  // namespace quadmr::control
