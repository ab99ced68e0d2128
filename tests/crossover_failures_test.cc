// The crossover study's failed points explained (SPEC 4.8, comparison/
// crossover_failures.h): the reason class and the step bound of each kind of method,
// and a small study run whose explicit fast substeps cross 2 tau_m: failures.csv names
// that bound with its value for every failed point, failure_groups.csv counts them,
// and the exponential fast step at the same H/m does not fail.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "comparison/crossover_failures.h"
#include "study_run.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::StudyRun;

FailureContext Failed(const std::string& integrator, const std::string& parameter_name,
                      double parameter, int m, double tau_m) {
  FailureContext c;
  c.integrator = integrator;
  c.parameter_name = parameter_name;
  c.parameter = parameter;
  c.m = m;
  c.tau_m = tau_m;
  c.fastest_slow_rate = 20.0;  // slow limit of explicit Euler: 0.1 s
  c.status_reason = "the state left the admissible set: |x| = 3e8 exceeds the blow-up bound";
  return c;
}

TEST(CrossoverFailures, EachMethodKindMeetsItsOwnBound) {
  // mr-euler, explicit fast substep H/m = 2.5 ms above 2 tau_m = 1 ms.
  FailureExplanation e = ExplainFailure(Failed("mr-euler-forward", "H", 0.01, 4, 0.0005));
  EXPECT_EQ(e.reason, "state blew up");
  EXPECT_NE(e.bound.find("explicit fast substep H/m"), std::string::npos) << e.bound;
  EXPECT_DOUBLE_EQ(e.bound_value, 0.001);
  EXPECT_DOUBLE_EQ(e.step, 0.0025);
  // The same with exponential fast steps: no fast bound; H = 0.2 above 2 / 20 s.
  FailureContext c = Failed("mr-euler-forward", "H", 0.2, 4, 0.0005);
  c.fast_step = "exponential";
  e = ExplainFailure(c);
  EXPECT_NE(e.bound.find("slow step H"), std::string::npos) << e.bound;
  EXPECT_DOUBLE_EQ(e.bound_value, 0.1);
  // H = 0.05 is inside both: no bound; the reason alone explains it.
  c.parameter = 0.05;
  EXPECT_EQ(ExplainFailure(c).bound, "none");
  // rk4 single rate: 2.7853 tau_m.
  e = ExplainFailure(Failed("rk4", "h", 0.002, 1, 0.0005));
  EXPECT_NEAR(e.bound_value, 2.7853 * 0.0005, 1e-15);
  // arkode-mri's rk3 inner table: 2.5127 tau_m on H/m; a DIRK inner table has none.
  e = ExplainFailure(Failed("arkode-mri", "H", 0.02, 4, 0.0005));
  EXPECT_NEAR(e.bound_value, 2.5127 * 0.0005, 1e-15);
  FailureContext dirk = Failed("arkode-mri", "H", 0.02, 4, 0.0005);
  dirk.inner_table = "ARKODE_ESDIRK324L2SA_4_2_3";
  dirk.status_reason = "MRIStepEvolve failed with flag -34 (ARK_INNERSTEP_FAIL): ...";
  e = ExplainFailure(dirk);
  EXPECT_EQ(e.reason, "inner stepper failed (ARK_INNERSTEP_FAIL)");
  EXPECT_EQ(e.bound, "none");
  EXPECT_TRUE(std::isnan(e.bound_value));
  // Adaptive: never a step bound.
  EXPECT_EQ(ExplainFailure(Failed("cvode", "rtol", 1e-3, 1, 0.0005)).bound, "none");
}

TEST(CrossoverFailures, AStudyRunWritesEveryFailedPointWithItsBound) {
  // tau_m = 0.5 ms, H/m = 5 and 2.5 ms: both above 2 tau_m = 1 ms.
  StudyRun run("crossover",
               {"crossover.tau_m=[0.0005]", "crossover.h=[0.0005]", "crossover.H=[0.01, 0.005]",
                "crossover.rtol=[1e-4]",
                "crossover.methods=[\"mr-euler-forward partition=rotors m=2\", "
                "\"mr-euler-forward partition=rotors m=2 fast_step=exponential\"]"});
  ASSERT_TRUE(run.ok);
  const auto points = ReadCsv(run.file("points.csv"));
  const auto failures = ReadCsv(run.file("failures.csv"));
  int failed = 0;
  for (const auto& row : points.rows) {
    const bool exponential = row[static_cast<size_t>(points.column("method"))].find("exponential") !=
                             std::string::npos;
    const bool ok = row[static_cast<size_t>(points.column("status"))] == "ok";
    EXPECT_EQ(ok, exponential) << row[static_cast<size_t>(points.column("method"))];
    failed += !ok;
  }
  EXPECT_EQ(failed, 2);
  ASSERT_EQ(failures.rows.size(), 2u);
  for (const auto& row : failures.rows) {
    EXPECT_NE(row[static_cast<size_t>(failures.column("bound"))].find("explicit fast substep"),
              std::string::npos);
    EXPECT_DOUBLE_EQ(std::stod(row[static_cast<size_t>(failures.column("bound_value"))]), 0.001);
    EXPECT_GT(std::stod(row[static_cast<size_t>(failures.column("step_over_bound"))]), 1.0);
  }
  const auto groups = ReadCsv(run.file("failure_groups.csv"));
  ASSERT_EQ(groups.rows.size(), 1u);
  EXPECT_EQ(groups.rows[0][static_cast<size_t>(groups.column("points"))], "2");
  std::ifstream in(run.file("summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  ASSERT_EQ(summary["failures"].size(), 1u);
  EXPECT_EQ(summary["failures"][0]["points"].get<int>(), 2);
}

}  // namespace
}  // namespace quadmr
