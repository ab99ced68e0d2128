// The contract every registered integrator and model keeps (issue 11; Drake's generic
// integrator tests): parametrised over IntegratorCatalog() and the registry's models,
// so a new entry is tested without an edit here.
//   - the measured order on a problem with an analytic solution is the declared one;
//   - statistics are consistent with the work done;
//   - a bad option gives a one-line error naming the field;
//   - every model passes quadmr::CheckModel (finite RHS, Jacobian against central
//     differences, pattern, slow + fast = full for every partition, IMEX part).
//   - every additive split's fS + fF equals the full RHS (CheckAdditiveSplits).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/errors.h"
#include "evaluation/check_model.h"
#include "methods/integrator_registry.h"
#include "simulation/additive_splits.h"
#include "simulation/config.h"
#include "linear3.h"
#include "test_util.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace quadmr {
namespace {

using testing::Linear3;

struct Linear3Problem {
  std::shared_ptr<const Linear3> system = std::make_shared<const Linear3>();
  Vector<3> y0{1.0, -0.5, 2.0};
  TypedProblem<3> problem{"linear3", {"a", "b", "c"}, system, y0, 0.0, 1.0, 0.2,
                          [s = system, y0 = y0](double t) { return s->Exact(t, y0); }};
  Partition partition{"first-fast", 3, Bit(0)};
};

// The integrator at step `h` (fixed-step use) or tolerance `tol` (adaptive only).
IntegratorOptions AtStep(const IntegratorInfo& info, double h) {
  IntegratorOptions o;
  o.name = info.name;
  if (info.takes("H")) o.H = h;
  else if (info.takes("h")) o.h = h;
  return o;
}

double MaxError(const Linear3Problem& lp, const RunResult& r) {
  double err = 0.0;
  for (Eigen::Index k = 0; k < r.y.rows(); ++k) {
    const Eigen::VectorXd exact = *lp.problem.Exact(r.t[static_cast<size_t>(k)]);
    err = std::max(err, (r.y.row(k).transpose() - exact).cwiseAbs().maxCoeff());
  }
  return err;
}

class EveryIntegrator : public ::testing::TestWithParam<std::string> {
 protected:
  // mr-fleet runs on the swarm's batched items only: its contract (order, counters, bad
  // options) is tested there, tests/mr_fleet_test.cc.
  void SetUp() override {
    if (info().traits.batched_items) GTEST_SKIP() << GetParam() << " needs the swarm";
  }
  const IntegratorInfo& info() const { return FindIntegrator(GetParam()); }
  Linear3Problem lp;
};

TEST_P(EveryIntegrator, MeasuredOrderIsTheDeclaredOne) {
  const IntegratorInfo& i = info();
  if (!i.traits.fixed_step) GTEST_SKIP() << i.name << " has no fixed step (variable order)";
  ASSERT_GT(i.traits.order, 0);
  const double h = 0.04;
  const RunResult coarse = lp.problem.Simulate(AtStep(i, h), lp.partition, 0.2);
  const RunResult fine = lp.problem.Simulate(AtStep(i, h / 2), lp.partition, 0.2);
  ASSERT_TRUE(coarse.status.ok && fine.status.ok) << coarse.status.reason << fine.status.reason;
  const double order = std::log2(MaxError(lp, coarse) / MaxError(lp, fine));
  EXPECT_NEAR(order, i.traits.order, 0.2) << "errors " << MaxError(lp, coarse) << ", "
                                         << MaxError(lp, fine);
}

TEST_P(EveryIntegrator, AdaptiveErrorFollowsTheTolerance) {
  const IntegratorInfo& i = info();
  if (!i.traits.adaptive || !i.takes("rtol")) GTEST_SKIP() << i.name << " is not adaptive";
  auto at = [&](double tol) {
    IntegratorOptions o;
    o.name = i.name;
    o.rtol = o.atol = tol;
    const RunResult r = lp.problem.Simulate(o, Partition{"none", 3, 0}, 0.2);
    EXPECT_TRUE(r.status.ok) << r.status.reason;
    return MaxError(lp, r);
  };
  const double loose = at(1e-5), tight = at(1e-9);
  EXPECT_LT(loose, 1e-3);
  EXPECT_LT(tight, loose / 100);  // four decades of tolerance buy at least two of error
}

TEST_P(EveryIntegrator, StatisticsAreConsistentWithTheWorkDone) {
  const IntegratorInfo& i = info();
  IntegratorOptions o = AtStep(i, 0.05);  // an adaptive one: its defaults
  if (!i.traits.fixed_step) o.H = o.h = std::nullopt;
  const RunResult r = lp.problem.Simulate(o, lp.partition, 0.2);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  const RunStats& s = r.stats;
  // Components counted per call and group: full calls count all 3, group calls theirs.
  // Multirate and additive (IMEX) methods evaluate the groups on their own
  // (partition first-fast: one fast component, two slow).
  const bool split = i.traits.multirate || i.traits.additive;
  EXPECT_EQ(s.rhs_components_fast, s.rhs_calls_full + s.rhs_calls_fast);
  EXPECT_EQ(s.rhs_components_slow, (s.rhs_calls_full + s.rhs_calls_slow) * 2);
  EXPECT_GT(s.steps_slow, 0);
  if (!split) {
    EXPECT_EQ(s.rhs_calls_slow + s.rhs_calls_fast, 0);
  }
  if (i.traits.fixed_step && i.traits.hand_written) {
    EXPECT_EQ(s.steps_slow, 20);  // t in [0, 1] at H = 0.05
    if (split && !i.traits.adaptive) {
      EXPECT_EQ(s.steps_fast, 20 * 2);  // m = 2 by default (mr-euler)
    }
  }
  EXPECT_GE(s.steps_fast, s.steps_slow);
}

TEST_P(EveryIntegrator, ANegativeStepOrToleranceIsAOneLineErrorNamingTheField) {
  const IntegratorInfo& i = info();
  for (const char* key : {"h", "H", "rtol"}) {
    if (!i.takes(key)) continue;
    IntegratorOptions o = AtStep(i, 0.05);
    if (std::string(key) == "rtol") o.rtol = -1.0;
    else (std::string(key) == "H" ? o.H : o.h) = -1.0;
    try {
      lp.problem.Prepare(o, lp.partition);
      ADD_FAILURE() << i.name << " accepted " << key << " = -1";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(std::string("integrator.") + key), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryIntegrator, ::testing::ValuesIn(IntegratorNames()),
                         [](const auto& p) { return testing::CaseName(p.param); });

// Integrator variants that are options of a registered name, not names of their own, keep
// the same contract: mri-adaptive's implicit inner method (inner = dirk) on linear3.
TEST(IntegratorVariant, MriAdaptiveDirkInnerKeepsTheContract) {
  Linear3Problem lp;
  auto fixed = [](double H) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.inner = "dirk";
    o.H = H;
    return o;
  };
  // Order: ERK33a with esdirk32 (both 3).
  const RunResult coarse = lp.problem.Simulate(fixed(0.04), lp.partition, 0.2);
  const RunResult fine = lp.problem.Simulate(fixed(0.02), lp.partition, 0.2);
  ASSERT_TRUE(coarse.status.ok && fine.status.ok) << coarse.status.reason << fine.status.reason;
  EXPECT_NEAR(std::log2(MaxError(lp, coarse) / MaxError(lp, fine)), 3.0, 0.3)
      << "errors " << MaxError(lp, coarse) << ", " << MaxError(lp, fine);
  // Statistics: the groups counted as for every multirate method; Newton counted.
  const RunStats& s = fine.stats;
  EXPECT_EQ(s.rhs_components_fast, s.rhs_calls_full + s.rhs_calls_fast);
  EXPECT_EQ(s.rhs_components_slow, (s.rhs_calls_full + s.rhs_calls_slow) * 2);
  EXPECT_EQ(s.steps_slow, 50);  // t in [0, 1] at H = 0.02
  EXPECT_GE(s.steps_fast, s.steps_slow);
  EXPECT_GT(s.jacobian_evals, 0);
  EXPECT_GE(s.linear_solves, s.steps_fast);
  // Adaptive: four decades of tolerance buy at least two of error.
  auto at = [&](double tol) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.inner = "dirk";
    o.rtol = o.atol = tol;
    const RunResult r = lp.problem.Simulate(o, lp.partition, 0.2);
    EXPECT_TRUE(r.status.ok) << r.status.reason;
    return MaxError(lp, r);
  };
  const double loose = at(1e-5), tight = at(1e-9);
  EXPECT_LT(loose, 1e-3);
  EXPECT_LT(tight, loose / 100);
}

// --- every registered model ---------------------------------------------------------

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const Config config =
        ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=" + GetParam()}));
    problem = BuildProblem(registry, config);
    // A state off the scenario's start, where every term of the model is active.
    y = problem->initial_state();
    for (Eigen::Index i = 0; i < y.size(); ++i) y[i] += 0.05 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  }
  Registry registry = Registry::BuiltIn();
  std::unique_ptr<Problem> problem;
  Eigen::VectorXd y;
};

// The model checks are quadmr::CheckModel's (evaluation/check_model.h), the function
// `quadmr check-model` and a user's program run: one test per check, so a failure
// names it.  (CheckModel's own tests break a model on purpose: tests/check_model_test.cc.)
void ExpectCheckPasses(const Registry& registry, const std::string& model, const std::string& check) {
  const ModelCheckReport report = CheckModel(registry, model);
  const ModelCheck& c = report.check(check);
  EXPECT_EQ(c.result, ModelCheck::Result::kPass) << FormatModelChecks(report);
}

TEST_P(EveryModel, RhsIsFiniteAtEveryScenario) { ExpectCheckPasses(registry, GetParam(), "rhs"); }

TEST_P(EveryModel, JacobianMatchesCentralFiniteDifferences) {
  ExpectCheckPasses(registry, GetParam(), "jacobian");
}

TEST_P(EveryModel, JacobianPatternCoversTheJacobian) {
  ExpectCheckPasses(registry, GetParam(), "pattern");
}

// With m = 1, mr-euler-backward is explicit Euler, so one step of it equals one step
// of euler bit for bit exactly when slow + fast = the full RHS (CheckPartitions).
TEST_P(EveryModel, SlowPlusFastEqualsTheFullRhsForEveryPartition) {
  ExpectCheckPasses(registry, GetParam(), "partitions");
}

TEST_P(EveryModel, ImexExplicitPartIsConsistentWhereThereIsOne) {
  const ModelCheckReport report = CheckModel(registry, GetParam());
  const ModelCheck& c = report.check("imex");
  EXPECT_EQ(c.result, registry.model(GetParam()).capabilities.imex_split ? ModelCheck::Result::kPass
                                                                         : ModelCheck::Result::kSkip)
      << FormatModelChecks(report);
  EXPECT_TRUE(report.passed()) << FormatModelChecks(report);
}

// arkode-mri with implicit parts (an implicit slow coupling, a DIRK inner table with
// Newton on the fast Jacobian, both, an IMEX coupling) on every registered partition
// with a fast group: each runs, and its error against CVODE at rtol = atol = 1e-12
// over ten slow steps shrinks at its order min(q, p) (coupling q, inner table p) when H
// halves (Newton tolerances rtol = 1e-10, atol = 1e-12; unless both errors already sit
// below 1e-9, near that floor);
// or, an IMEX coupling on a model without an IMEX split
// (ModelCapabilities::imex_split), is refused up front with a one-line reason.
struct MriImplicitCase {
  const char* coupling;
  const char* inner;
  int order;  // min(q, p)
};
constexpr MriImplicitCase kMriImplicitCases[] = {
    {"MRI_GARK_ESDIRK34a", "rk3", 3},
    {"MIS_KW3", "SDIRK_2_1_2", 2},
    {"MRI_GARK_ESDIRK46a", "ARKODE_ESDIRK436L2SA_6_3_4", 4},
    {"MRI_GARK_IRK21a", "esdirk3", 2},
    {"IMEX_MRI_GARK3b", "esdirk3", 3}};

TEST_P(EveryModel, ArkodeMriWithImplicitPartsConvergesOrIsRefusedWithAReason) {
  const ModelInfo& info = registry.model(GetParam());
  IntegratorOptions reference;
  reference.name = "cvode";
  reference.rtol = reference.atol = 1e-12;
  const double H = 0.004, t0 = problem->t0();
  const OutputGrid grid = MakeOutputGrid(t0, t0 + 10 * H, 5 * H, H / 2);
  const RunResult exact =
      problem->Prepare(reference, Partition{"none", problem->dim(), 0})->Run(grid);
  ASSERT_TRUE(exact.status.ok) << exact.status.reason;
  const double scale = std::max(1.0, exact.y.cwiseAbs().maxCoeff());
  for (const auto& name : registry.partition_names(GetParam())) {
    const Partition p = registry.partition(GetParam(), name);
    if (p.fast_count() == 0) continue;  // MRIStep needs a fast group (work-precision too)
    for (const MriImplicitCase& c : kMriImplicitCases) {
      SCOPED_TRACE(name + " " + c.coupling + " / " + c.inner);
      auto options = [&](double step) {
        IntegratorOptions o;
        o.name = "arkode-mri";
        o.coupling = c.coupling;
        o.inner_table = c.inner;
        o.H = step;
        o.rtol = 1e-10;  // Newton tolerances below the method's error (the defaults
        o.atol = 1e-12;  // follow H^q, and IRK21a's H^2 would set its error)
        return o;
      };
      if (std::string(c.coupling).starts_with("IMEX") && !info.capabilities.imex_split) {
        try {
          problem->Prepare(options(H), p);
          ADD_FAILURE() << "IMEX coupling accepted without an IMEX split";
        } catch (const InputError& e) {
          const std::string msg = e.what();
          EXPECT_NE(msg.find("supplies no IMEX split"), std::string::npos) << msg;
          EXPECT_NE(msg.find("valid here: ARKODE_MIS_KW3"), std::string::npos) << msg;
          EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
        continue;
      }
      double error[2] = {0, 0};
      for (int k = 0; k < 2; ++k) {
        const RunResult r = problem->Prepare(options(H / (1 << k)), p)->Run(grid);
        ASSERT_TRUE(r.status.ok) << r.status.reason;
        ASSERT_EQ(r.y.rows(), exact.y.rows());
        error[k] = (r.y - exact.y).cwiseAbs().maxCoeff() / scale;
        EXPECT_GT(r.stats.jacobian_evals, 0);
        EXPECT_GT(r.stats.linear_solves, 0);
      }
      if (error[0] < 1e-9 && error[1] < 1e-9) continue;
      EXPECT_GT(std::log2(error[0] / error[1]), c.order - 0.5)
          << "errors " << error[0] << ", " << error[1];
    }
  }
}

// mri-adaptive with the implicit inner method (inner = dirk, Newton on the fast
// Jacobian block) on every registered partition with a fast group: at control off
// (ERK33a, esdirk32, m = 4) its error against CVODE over ten slow steps shrinks at
// order 3 when H halves (unless both already sit below 1e-9), and adaptive at 1e-6
// it runs; a split without dfF/dy is refused up front with a one-line reason.
TEST_P(EveryModel, MriAdaptiveWithTheImplicitInnerMethodConvergesOrIsRefused) {
  IntegratorOptions reference;
  reference.name = "cvode";
  reference.rtol = reference.atol = 1e-12;
  const double H = 0.004, t0 = problem->t0();
  const OutputGrid grid = MakeOutputGrid(t0, t0 + 10 * H, 5 * H, H / 2);
  const RunResult exact =
      problem->Prepare(reference, Partition{"none", problem->dim(), 0})->Run(grid);
  ASSERT_TRUE(exact.status.ok) << exact.status.reason;
  const double scale = std::max(1.0, exact.y.cwiseAbs().maxCoeff());
  for (const auto& name : registry.partition_names(GetParam())) {
    const Partition p = registry.partition(GetParam(), name);
    if (p.fast_count() == 0 && !p.is_additive_split()) continue;
    SCOPED_TRACE(name);
    auto options = [](std::optional<double> step) {
      IntegratorOptions o;
      o.name = "mri-adaptive";
      o.inner = "dirk";
      if (step) o.H = *step;
      else o.rtol = o.atol = 1e-6;
      return o;
    };
    std::unique_ptr<PreparedRun> run;
    try {
      run = problem->Prepare(options(H), p);
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_TRUE(p.is_additive_split()) << msg;
      EXPECT_NE(msg.find("supplies none"), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      continue;
    }
    double error[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const RunResult r = problem->Prepare(options(H / (1 << k)), p)->Run(grid);
      ASSERT_TRUE(r.status.ok) << r.status.reason;
      ASSERT_EQ(r.y.rows(), exact.y.rows());
      error[k] = (r.y - exact.y).cwiseAbs().maxCoeff() / scale;
      EXPECT_GT(r.stats.jacobian_evals, 0);
      EXPECT_GT(r.stats.linear_solves, 0);
    }
    const RunResult adaptive = problem->Prepare(options(std::nullopt), p)->Run(grid);
    EXPECT_TRUE(adaptive.status.ok) << adaptive.status.reason;
    if (error[0] < 1e-9 && error[1] < 1e-9) continue;
    EXPECT_GT(std::log2(error[0] / error[1]), 2.5) << "errors " << error[0] << ", " << error[1];
  }
}

// Every additive split (core/additive_split.h) sums to the full RHS at the model's
// scenarios, and the entry lists the system's splits (CheckAdditiveSplits).
TEST_P(EveryModel, AdditiveSplitsSumToTheFullRhs) {
  for (const auto& failure : CheckAdditiveSplits(registry, GetParam())) ADD_FAILURE() << failure;
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryModel,
                         ::testing::ValuesIn(Registry::BuiltIn().model_names()),
                         [](const auto& p) { return testing::CaseName(p.param); });

}  // namespace
}  // namespace quadmr
