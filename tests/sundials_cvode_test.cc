// cvode: SPEC 3's `exact` reference.  Against kpr's analytic solution and the
// closed-loop quadrotor's RK4 at h = 1e-4; dense against KLU; counters; bad input.

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "evaluation/references.h"
#include "methods/integrate.h"
#include "methods/integrator_registry.h"
#include "methods/sundials/cvode.h"
#include "simulation/config.h"
#include "core/errors.h"
#include "simulation/registry.h"
#include "models/verification.h"
#include "output/study_common.h"

namespace quadmr {
namespace {

using sunwrap::Cvode;

IntegratorOptions CvodeOptions(std::optional<std::string> method = std::nullopt,
                               std::optional<std::string> linear_solver = std::nullopt) {
  IntegratorOptions o;
  o.name = "cvode";
  o.method = std::move(method);
  o.linear_solver = std::move(linear_solver);
  return o;
}

// A model from the registry and a config, as the CLI and the studies build it.
struct Built {
  Registry registry = Registry::BuiltIn();
  std::unique_ptr<Problem> problem;
  Partition partition;
  explicit Built(const std::vector<std::string>& sets) {
    const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
    problem = BuildProblem(registry, config);
    partition = ResolvePartition(registry, config);
  }
};

// Largest deviation from the analytic solution over the problem's output grid.
double MaxErrorAgainstExact(const Problem& problem, const RunResult& r) {
  double worst = 0;
  for (size_t k = 0; k < r.t.size(); ++k)
    worst =
        std::max(worst, (r.y.row(static_cast<Eigen::Index>(k)).transpose() - *problem.Exact(r.t[k]))
                            .cwiseAbs()
                            .maxCoeff());
  return worst;
}

// CVODE controls the local error; over kpr's ~3e4 steps (80 periods of the fast
// v at omega = 100, G = -100) the global error at the outputs is about 2000 times
// the tolerance: 3e-8 at 1e-10, 2.8e-9 at 1e-12 (with stop times instead of dense
// output: 6e-8 and 1.8e-9, so it is not the interpolation).
TEST(Cvode, MatchesTheAnalyticKprSolutionInProportionToTheTolerance) {
  const Built kpr({"model=kpr"});
  const RunResult r = kpr.problem->Simulate(CvodeOptions(), kpr.partition, 0.1);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  ASSERT_EQ(r.t.size(), 51u);
  const double at_default = MaxErrorAgainstExact(*kpr.problem, r);
  EXPECT_LT(at_default, 1e-8);
  IntegratorOptions loose = CvodeOptions();
  loose.rtol = loose.atol = 1e-10;
  const double at_loose =
      MaxErrorAgainstExact(*kpr.problem, kpr.problem->Simulate(loose, kpr.partition, 0.1));
  EXPECT_LT(at_default, at_loose / 5);
  // SPEC 3's exact reference is this integrator at these tolerances.
  const RunResult ref = ExactReference(*kpr.problem, 0.1);
  EXPECT_EQ(ref.integrator, "cvode");
  EXPECT_EQ(MaxErrorAgainstExact(*kpr.problem, ref), at_default);
}

TEST(Cvode, AdamsAlsoMatchesKpr) {
  const Built kpr({"model=kpr"});
  IntegratorOptions o = CvodeOptions("Adams");
  o.rtol = 1e-10;
  o.atol = 1e-10;
  const RunResult r = kpr.problem->Simulate(o, kpr.partition, 0.1);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  EXPECT_LT(MaxErrorAgainstExact(*kpr.problem, r), 1e-7);
}

TEST(Cvode, MatchesRk4AtTinyStepOnTheClosedLoopQuadrotor) {
  const Built quad({"model=quadrotor", "scenario=step"});
  const Partition none{"none", 12, 0};
  IntegratorOptions rk4;
  rk4.name = "rk4";
  rk4.h = 1e-4;
  const RunResult a = quad.problem->Simulate(CvodeOptions(), none, 0.01);
  const RunResult b = quad.problem->Simulate(rk4, none, 0.01);
  ASSERT_TRUE(a.status.ok && b.status.ok) << a.status.reason << b.status.reason;
  ASSERT_EQ(a.y.rows(), 501);
  EXPECT_LT((a.y - b.y).cwiseAbs().maxCoeff(), 1e-9);
  // Not trivially: the trajectory moves by order 1 (the step to (1, 1, 1)).
  EXPECT_GT(a.y.col(0).maxCoeff(), 0.5);
}

TEST(Cvode, DenseAndKluGiveTheSameTrajectoryToRoundOff) {
  const Built quad({"model=quadrotor", "scenario=step"});
  for (const char* method : {"BDF", "Adams"}) {
    IntegratorOptions o = CvodeOptions(method, "dense");
    o.rtol = o.atol = 1e-8;
    const RunResult dense = quad.problem->Simulate(o, quad.partition, 0.01);
    o.linear_solver = "klu";
    const RunResult klu = quad.problem->Simulate(o, quad.partition, 0.01);
    ASSERT_TRUE(dense.status.ok && klu.status.ok) << dense.status.reason << klu.status.reason;
    EXPECT_LT((dense.y - klu.y).cwiseAbs().maxCoeff(), 1e-12) << method;
    EXPECT_EQ(dense.stats.steps_slow, klu.stats.steps_slow) << method;
  }
}

TEST(Cvode, CountingWrapperEqualsCvodeCounters) {
  const Built quad({"model=quadrotor", "scenario=step"});
  const auto& typed = *AsTyped<12>(*quad.problem);
  for (const char* solver : {"dense", "klu"}) {
    auto integrator =
        MakeIntegrator<12>(CvodeOptions("BDF", solver), typed.system(), quad.partition);
    EXPECT_FALSE(integrator->macro_step().has_value());
    IntegrateOnGrid<12>(*integrator, typed.y0(), MakeOutputGrid(0.0, 5.0, 0.01, std::nullopt),
                        [](double, const Vector<12>&) {});
    ASSERT_TRUE(integrator->status().ok) << integrator->status().reason;
    const auto& c = dynamic_cast<const Cvode<12>&>(*integrator).sundials_counters();
    const RunStats& s = integrator->stats();
    // The Jacobian is analytic: no difference-quotient RHS calls.
    EXPECT_EQ(c.rhs_linear_solver, 0);
    EXPECT_EQ(s.rhs_calls_full, c.rhs_explicit + c.rhs_linear_solver);
    EXPECT_EQ(s.rhs_components(), 12 * s.rhs_calls_full);
    EXPECT_EQ(s.jacobian_evals, c.jacobian_evals);
    EXPECT_GT(s.jacobian_evals, 0);
    EXPECT_EQ(s.steps_slow, c.steps);
    EXPECT_EQ(s.steps_fast, c.steps);
    EXPECT_EQ(s.linear_setups, c.linear_setups);
    EXPECT_EQ(s.linear_solves, c.nonlinear_iterations);
    EXPECT_EQ(s.error_test_failures, c.error_test_fails);
    EXPECT_EQ(s.convergence_failures, c.nonlinear_conv_fails);
  }
}

TEST(Cvode, ResetRepeatsARunExactly) {
  const KprSystem kpr{KprParams{}};
  auto integrator = MakeIntegrator<2>(CvodeOptions(), kpr, Partition{"none", 2, 0});
  const OutputGrid grid = MakeOutputGrid(0.0, 1.0, 0.1, std::nullopt);
  std::vector<Vector<2>> first, second;
  IntegrateOnGrid<2>(*integrator, kpr.Exact(0.0), grid,
                     [&](double, const Vector<2>& y) { first.push_back(y); });
  const RunStats stats = integrator->stats();
  IntegrateOnGrid<2>(*integrator, kpr.Exact(0.0), grid,
                     [&](double, const Vector<2>& y) { second.push_back(y); });
  ASSERT_EQ(first.size(), 11u);
  for (size_t k = 0; k < first.size(); ++k) EXPECT_EQ(first[k], second[k]);
  EXPECT_EQ(integrator->stats().steps_slow, stats.steps_slow);
  EXPECT_EQ(integrator->stats().rhs_calls_full, stats.rhs_calls_full);
  EXPECT_EQ(integrator->stats().jacobian_evals, stats.jacobian_evals);
  EXPECT_EQ(integrator->t(), 1.0);
}

TEST(Cvode, RejectsUnknownMethodsAndLinearSolvers) {
  const KprSystem kpr{KprParams{}};
  const Partition none{"none", 2, 0};
  auto message = [&](const IntegratorOptions& o) -> std::string {
    try {
      MakeIntegrator<2>(o, kpr, none);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(message(CvodeOptions("RK45")),
            "integrator.method: unknown value 'RK45' (valid: BDF, Adams)");
  EXPECT_EQ(message(CvodeOptions("BDF", "lapack")),
            "integrator.linear_solver: unknown value 'lapack' (valid: dense, klu, gmres)");
  IntegratorOptions negative = CvodeOptions();
  negative.rtol = -1e-6;
  EXPECT_NE(message(negative).find("integrator.rtol: must be finite and > 0"), std::string::npos);
  const auto adams = MakeIntegrator<2>(CvodeOptions("adams"), kpr, none);
  EXPECT_EQ(dynamic_cast<const Cvode<2>&>(*adams).settings().method, sunwrap::CvodeMethod::kAdams);
}

TEST(Cvode, BlowUpIsAFailedRunWithTheModelsReason) {
  const Linear2System unstable{Linear2Params{40.0, 1.0, 1.0, -1.0}};
  auto integrator = MakeIntegrator<2>(CvodeOptions(), unstable, Partition{"none", 2, 0});
  IntegrateOnGrid<2>(*integrator, Vector<2>(1.0, 1.0), MakeOutputGrid(0.0, 5.0, 0.1, std::nullopt),
                     [](double, const Vector<2>&) {});
  const RunStatus& s = integrator->status();
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("blow-up"), std::string::npos) << s.reason;
  EXPECT_NEAR(s.t_fail, 0.5, 1e-12);  // the first output past |x| = 1e8 (t = 0.46)
}

}  // namespace
}  // namespace quadmr
