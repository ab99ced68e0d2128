// Study `fleet` (studies/fleet.cc, issue 34 item 3) in its quick form on a tiny fleet (8
// vehicles over 0.5 s): the files and their columns, every line of the study, the errors
// ordered as they must be (mean <= max over vehicles, rk4's error falling with h), the
// vehicle-step counts (fixed steps: N t_final / h exactly; mr-fleet: at least N per macro
// step), SPEC 3's verdicts in both metrics, the reference's own error estimate, the cost
// rows, the size gates (no sweep above sweep_max_N, no scalar solver above solver_max_N, no
// erk-global where start times x N exceeds erk_global_max_work) and the one-line refusals.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "studies/studies.h"
#include "study_run.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::StudyRun;

double Num(const testing::Csv& csv, const std::vector<std::string>& row, const char* col) {
  const int c = csv.column(col);
  EXPECT_GE(c, 0) << col;
  return c < 0 ? NAN : std::stod(row[static_cast<size_t>(c)]);
}
std::string Text(const testing::Csv& csv, const std::vector<std::string>& row, const char* col) {
  const int c = csv.column(col);
  EXPECT_GE(c, 0) << col;
  return c < 0 ? "" : row[static_cast<size_t>(c)];
}

TEST(FleetStudy, QuickFormOnATinyFleetWritesEveryLineAndItsVerdicts) {
  StudyRun run("fleet", {"fleet.N=[8]", "fleet.active=[0.25]", "fleet.t_final=0.5",
                         "fleet.solver_max_N=8", "fleet.rtol=[1e-2, 1e-3]",
                         "fleet.solver_rtol=[1e-3, 1e-5]"});
  ASSERT_TRUE(run.ok);
  const auto points = ReadCsv(run.file("points.csv"));
  for (const char* col : {"N", "active", "method", "partition", "parameter_name", "parameter", "status",
                          "e_pos_max", "e_pos_mean", "time_us_median", "time_us_ci95_low",
                          "time_us_ci95_high", "rhs_evals", "vehicle_steps", "us_per_vehicle_step",
                          "multirate"})
    EXPECT_GE(points.column(col), 0) << col;
  std::set<std::string> methods;
  std::map<double, double> rk4;  // h -> e_pos_max
  for (const auto& r : points.rows) {
    const std::string m = Text(points, r, "method");
    methods.insert(m);
    EXPECT_EQ(Num(points, r, "N"), 8);
    EXPECT_EQ(Num(points, r, "multirate"), m.rfind("mr-fleet", 0) == 0 || m.rfind("mri-adaptive", 0) == 0);
    if (Text(points, r, "status") != "ok") continue;
    const double mx = Num(points, r, "e_pos_max"), mean = Num(points, r, "e_pos_mean");
    EXPECT_TRUE(std::isfinite(mx) && mx > 0) << m;
    EXPECT_LE(mean, mx * (1 + 1e-12)) << m;
    EXPECT_GT(Num(points, r, "time_us_median"), 0) << m;
    const double h = Num(points, r, "parameter");
    if (m == "rk4" || m == "euler" || m == "heun") {
      EXPECT_NEAR(Num(points, r, "vehicle_steps"), 8 * std::round(0.5 / h), 1e-9) << m << " h " << h;
    }
    if (m == "mr-fleet/bs32") {
      EXPECT_GE(Num(points, r, "vehicle_steps"), 8 * Num(points, r, "steps")) << "rtol " << h;
    }
    if (m == "rk4") rk4[h] = mx;
  }
  for (const char* m : {"euler", "heun", "rk4", "erk-global/bs32", "mr-fleet/bs32", "cvode/klu",
                        "cvode/gmres", "mri-adaptive/active-fast"})
    EXPECT_TRUE(methods.count(m)) << m;
  ASSERT_TRUE(rk4.count(0.005) && rk4.count(0.02));
  EXPECT_LT(rk4[0.005], rk4[0.02] / 4);  // order >= 1 over a factor 4 in h

  const auto verdicts = ReadCsv(run.file("verdicts.csv"));
  std::set<std::string> metrics;
  int decided = 0;
  for (const auto& r : verdicts.rows) {
    metrics.insert(Text(verdicts, r, "metric"));
    const std::string v = Text(verdicts, r, "verdict");
    EXPECT_TRUE(v == "multirate" || v == "single-rate" || v == "tie" || v == "not reached") << v;
    decided += v != "not reached";
  }
  EXPECT_EQ(metrics, (std::set<std::string>{"e_pos_max", "e_pos_mean"}));
  // 2 metrics x 2 cost measures x 6 decades.
  EXPECT_EQ(verdicts.rows.size(), 24u);
  EXPECT_GT(decided, 4);
  const auto bands = ReadCsv(run.file("bands.csv"));
  EXPECT_GE(bands.column("factor_ci95_low"), 0);
  EXPECT_FALSE(bands.rows.empty());

  const auto costs = ReadCsv(run.file("costs.csv"));
  ASSERT_EQ(costs.rows.size(), 5u);  // euler, heun, rk4, erk-global, mr-fleet
  for (const auto& r : costs.rows) {
    EXPECT_EQ(Text(costs, r, "status"), "ok");
    EXPECT_GT(Num(costs, r, "ns_per_vehicle_step"), 0);
    EXPECT_GT(Num(costs, r, "cpu_ns_per_vehicle_step"), 0);
    EXPECT_GT(Num(costs, r, "peak_rss_mb"), 0);
  }
  std::ifstream in(run.file("meta.json"));
  const auto meta = nlohmann::json::parse(in);
  EXPECT_EQ(meta["status"], "ok");
  const auto& ref = meta["settings"]["reference_error"];
  ASSERT_EQ(ref.size(), 1u);
  // The reference (rk4 at 5e-4) against rk4 at 1e-3: far below the bands (1e-1 .. 1e-6 m).
  EXPECT_LT(ref[0]["e_pos_max"].get<double>(), 1e-6);
  EXPECT_EQ(ref[0]["active_vehicles"].get<double>(), 2);  // ceil(0.25 x 8)
}

TEST(FleetStudy, AboveItsSizeGatesOnlyTheCostRowsRun) {
  StudyRun run("fleet", {"fleet.N=[8]", "fleet.active=[0.25, 1]", "fleet.t_final=0.2",
                         "fleet.sweep_max_N=4", "fleet.cost_runs=1"});
  ASSERT_TRUE(run.ok);
  EXPECT_TRUE(ReadCsv(run.file("points.csv")).rows.empty());
  EXPECT_TRUE(ReadCsv(run.file("verdicts.csv")).rows.empty());
  // The fixed-step kernels at the first active fraction only, the adaptive ones at both.
  EXPECT_EQ(ReadCsv(run.file("costs.csv")).rows.size(), 3u + 2u + 2u);
  // Where (start times) x N exceeds erk_global_max_work the one global step (erk-global,
  // landing on every start time) is left out of the cost rows too: at active 0.25 it runs
  // (2 x 8 = 16 <= 20), at active 1 not (8 x 8 = 64).
  StudyRun above("fleet", {"fleet.N=[8]", "fleet.active=[0.25, 1]", "fleet.t_final=0.2",
                           "fleet.sweep_max_N=4", "fleet.erk_global_max_work=20", "fleet.cost_runs=1"});
  ASSERT_TRUE(above.ok);
  const auto costs = ReadCsv(above.file("costs.csv"));
  EXPECT_EQ(costs.rows.size(), 3u + 2u + 1u);
  for (const auto& r : costs.rows) {
    if (Text(costs, r, "method") == "erk-global/bs32") {
      EXPECT_EQ(Num(costs, r, "active"), 0.25);
    }
  }
}

TEST(FleetStudy, BadSettingsAreOneLineNamingTheField) {
  EXPECT_NE(testing::StudyInputError(RunFleetStudy, {"fleet.active=[1.5]"}).find("fleet.active"),
            std::string::npos);
  EXPECT_NE(testing::StudyInputError(RunFleetStudy, {"fleet.rk4_h=[0.03]"}).find("does not divide"),
            std::string::npos);
  EXPECT_NE(testing::StudyInputError(RunFleetStudy, {"fleet.rtol=[2]"}).find("fleet.rtol"),
            std::string::npos);
  EXPECT_NE(testing::StudyInputError(RunFleetStudy, {"fleet.N=[0]"}).find("fleet.N"), std::string::npos);
  EXPECT_NE(testing::StudyInputError(RunFleetStudy, {"fleet.erk_global_max_work=-1"}).find("fleet.erk_global_max_work"),
            std::string::npos);
}

}  // namespace
}  // namespace quadmr
