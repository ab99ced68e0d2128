// The equal-error comparison of the predictors' cost (SPEC 3's rule): interpolation on
// the other curve, and bounds when no point brackets the error.
#include <gtest/gtest.h>

#include <cmath>

#include "control/cost.h"

namespace quadmr::control {
namespace {

// Cost 10 at error 1e-3 and 100 at 1e-4: log-log linear, so at error 10^-3.5 the cost
// is 10^1.5.
TEST(CostAtError, InterpolatesLogCostLinearlyInLogError) {
  const EqualError e = CostAtError({{1e-4, 100.0}, {1e-3, 10.0}, {1e-2, 1.0}}, std::pow(10, -3.5));
  EXPECT_EQ(e.kind, "interpolated");
  EXPECT_NEAR(e.cost, std::pow(10, 1.5), 1e-9);
}

// Every point more accurate than asked: the cheapest one bounds the cost from above
// (the other could be cheaper still at a step not tried); every point less accurate:
// the dearest bounds it from below.
TEST(CostAtError, GivesABoundWhenNoPointBracketsTheError) {
  const std::vector<CostPoint> curve = {{1e-4, 100.0}, {1e-3, 10.0}};
  const EqualError above = CostAtError(curve, 1e-2);
  EXPECT_EQ(above.kind, "at_most");
  EXPECT_EQ(above.cost, 10.0);
  const EqualError below = CostAtError(curve, 1e-5);
  EXPECT_EQ(below.kind, "at_least");
  EXPECT_EQ(below.cost, 100.0);
}

// A curve that is not monotone in H (the error flattens where the model's mismatch, not
// the step, dominates) can cross the error twice: the cheaper crossing counts.
TEST(CostAtError, TakesTheCheapestCrossing) {
  const EqualError e = CostAtError({{1e-3, 100.0}, {2e-3, 50.0}, {1e-3, 2.0}}, 1.5e-3);
  EXPECT_EQ(e.kind, "interpolated");
  EXPECT_LT(e.cost, 50.0);
  EXPECT_GT(e.cost, 2.0);
}

TEST(CostSummary, SavingAtEqualStepAndAtEqualErrorAgainstRk4) {
  auto row = [](const char* p, double H, double err, double rhs) {
    CostRow r;
    r.predictor = p;
    r.sweep = "H";
    r.H = H;
    r.prediction_error = r.integration_error = err;
    r.rhs_per_tick = r.tick_us_mean = rhs;
    return r;
  };
  // mr-euler at H = 0.005: error 1e-3, cost 16; rk4 reaches 1e-3 between H = 0.025
  // (error 2e-3, cost 8) and 0.0125 (5e-4, 16): cost 8 * 2^(ln 2 / ln 4) = 8 sqrt 2.
  // Listed out of the order of H: the curve is sorted by H before it is read.
  const std::vector<CostRow> rows = {row("mr-euler-forward", 0.005, 1e-3, 16.0),
                                     row("rk4", 0.0125, 5e-4, 16.0), row("rk4", 0.025, 2e-3, 8.0),
                                     row("rk4", 0.005, 1e-5, 40.0)};
  const nlohmann::json j = CostSummary(rows, 0.005, 0.025);
  const auto& s = j["rk4"]["prediction_error"]["rhs_per_tick"];
  EXPECT_NEAR(s["equal_step_saving"].get<double>(), 1.0 - 16.0 / 40.0, 1e-12);
  EXPECT_EQ(s["equal_error_kind"], "interpolated");
  EXPECT_NEAR(s["cost_of_other_at_equal_error"].get<double>(), 8.0 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(s["equal_error_saving"].get<double>(), 1.0 - 16.0 / (8.0 * std::sqrt(2.0)), 1e-9);
  EXPECT_EQ(j["budget_us"].get<double>(), 25000.0);
}

}  // namespace
}  // namespace quadmr::control
