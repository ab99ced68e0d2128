// The hand-written integrators of SPEC 2: measured convergence orders, the identities
// between the schemes, component counts, failure reporting and no allocation per step.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "methods/explicit_euler.h"
#include "methods/integrate.h"
#include "methods/multirate_euler.h"
#include "simulation/problem.h"
#include "methods/rk4.h"
#include "simulation/config.h"
#include "core/errors.h"
#include "models/quadrotor.h"
#include "models/quadrotor_rotors.h"
#include "simulation/registry.h"
#include "models/verification.h"
#include "test_util.h"

// g_allocations: every global allocation, so a test can assert that stepping allocates nothing.
#include "allocation_counter.h"

namespace quadmr {
namespace {

using testing::LogLogSlope;

const Registry& Reg() {
  static const Registry r = Registry::BuiltIn();
  return r;
}

std::unique_ptr<Problem> ProblemFor(const std::vector<std::string>& sets) {
  return BuildProblem(Reg(), WithOverrides(Reg(), ParseConfig(Reg(), {}), sets));
}

IntegratorOptions Options(const std::string& name, double step, int m = 1) {
  IntegratorOptions o;
  o.name = name;
  if (name.rfind("mr-euler", 0) == 0) {
    o.H = step;
    o.m = m;
  } else {
    o.h = step;
  }
  return o;
}

// Error at t_final against `exact` (max-norm).
double FinalError(const Problem& problem, const IntegratorOptions& o, const Partition& p,
                  const Eigen::VectorXd& exact) {
  RunResult r = problem.Simulate(o, p, problem.t_final() - problem.t0());
  EXPECT_TRUE(r.status.ok) << r.status.reason;
  return (r.y.bottomRows(1).transpose() - exact).cwiseAbs().maxCoeff();
}

double MeasuredOrder(const Problem& problem, const std::string& name, std::vector<double> steps,
                     const Partition& p, const Eigen::VectorXd& exact, int m = 1) {
  std::vector<double> errors;
  for (double h : steps) errors.push_back(FinalError(problem, Options(name, h, m), p, exact));
  return LogLogSlope(steps, errors);
}

TEST(Euler, ConvergesAtFirstOrderOnLinear2) {
  auto problem = ProblemFor({"model=linear2", "t_final=1.0"});
  const Eigen::VectorXd exact = *problem->Exact(1.0);
  const double order = MeasuredOrder(*problem, "euler", {0.004, 0.002, 0.001, 0.0005},
                                     Reg().partition("linear2", "none"), exact);
  EXPECT_NEAR(order, 1.0, 0.05);
}

TEST(Rk4, ConvergesAtFourthOrderOnLinear2) {
  auto problem = ProblemFor({"model=linear2", "t_final=1.0"});
  const Eigen::VectorXd exact = *problem->Exact(1.0);
  const double order = MeasuredOrder(*problem, "rk4", {0.04, 0.02, 0.01, 0.005},
                                     Reg().partition("linear2", "none"), exact);
  EXPECT_NEAR(order, 4.0, 0.1);
}

// Reference for the closed loop: RK4 at a step far below those measured.
Eigen::VectorXd ClosedLoopReference(const Problem& problem) {
  return problem.Simulate(Options("rk4", 1e-4), Reg().partition("quadrotor", "none"),
                          problem.t_final())
      .y.bottomRows(1)
      .transpose();
}

TEST(Rk4, ConvergesAtFourthOrderOnTheClosedLoopQuadrotor) {
  auto problem = ProblemFor({"t_final=1.0"});
  const Eigen::VectorXd ref = ClosedLoopReference(*problem);
  const double order = MeasuredOrder(*problem, "rk4", {0.02, 0.01, 0.005},
                                     Reg().partition("quadrotor", "none"), ref);
  EXPECT_NEAR(order, 4.0, 0.15);
}

TEST(Euler, ConvergesAtFirstOrderOnTheClosedLoopQuadrotor) {
  auto problem = ProblemFor({"t_final=1.0"});
  const Eigen::VectorXd ref = ClosedLoopReference(*problem);
  const double order = MeasuredOrder(*problem, "euler", {0.004, 0.002, 0.001},
                                     Reg().partition("quadrotor", "none"), ref);
  EXPECT_NEAR(order, 1.0, 0.05);
}

class MultirateStrategy : public ::testing::TestWithParam<std::string> {};

TEST_P(MultirateStrategy, ConvergesAtFirstOrderAsHHalvesWithMFixedOnTheQuadrotor) {
  auto problem = ProblemFor({"t_final=1.0"});
  const Eigen::VectorXd ref = ClosedLoopReference(*problem);
  for (int m : {2, 4}) {
    const double order = MeasuredOrder(*problem, GetParam(), {0.004, 0.002, 0.001},
                                       Reg().partition("quadrotor", "paper"), ref, m);
    EXPECT_NEAR(order, 1.0, 0.1) << "m = " << m;
  }
}

TEST_P(MultirateStrategy, ConvergesAtFirstOrderOnLinear2AgainstTheMatrixExponential) {
  auto problem = ProblemFor({"model=linear2", "t_final=1.0"});
  const Eigen::VectorXd exact = *problem->Exact(1.0);
  const double order = MeasuredOrder(*problem, GetParam(), {0.004, 0.002, 0.001, 0.0005},
                                     Reg().partition("linear2", "split"), exact, 3);
  EXPECT_NEAR(order, 1.0, 0.05);
}

TEST_P(MultirateStrategy, WithPartitionNoneEqualsExplicitEulerBitForBit) {
  auto problem = ProblemFor({"t_final=1.0"});
  const Partition none = Reg().partition("quadrotor", "none");
  const RunResult euler = problem->Simulate(Options("euler", 0.01), none, 0.01);
  const RunResult mr = problem->Simulate(Options(GetParam(), 0.01, 4), none, 0.01);
  ASSERT_EQ(euler.y.rows(), mr.y.rows());
  EXPECT_TRUE((euler.y.array() == mr.y.array()).all());
}

TEST_P(MultirateStrategy, CountsEightSlowAndFourMFastComponentsPerMacroStepOnPaper) {
  auto problem = ProblemFor({"t_final=1.0"});
  const Partition paper = Reg().partition("quadrotor", "paper");
  for (int m : {1, 2, 4, 8}) {
    const RunResult r = problem->Simulate(Options(GetParam(), 0.02, m), paper, 0.02);
    const long n = 50;
    EXPECT_EQ(r.stats.steps_slow, n);
    EXPECT_EQ(r.stats.steps_fast, m * n);
    EXPECT_EQ(r.stats.rhs_components_slow, 8 * n);
    EXPECT_EQ(r.stats.rhs_components_fast, 4 * m * n);
    EXPECT_EQ(r.stats.rhs_calls_full, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllStrategies, MultirateStrategy,
                         ::testing::Values("mr-euler-backward", "mr-euler-forward",
                                           "mr-euler-interp"),
                         [](const auto& info) { return testing::CaseName(info.param.substr(9)); });

TEST(MultirateEulerBackward, WithFactorOneEqualsExplicitEulerBitForBit) {
  auto problem = ProblemFor({"t_final=2.0"});
  for (const auto& name : Reg().partition_names("quadrotor")) {
    const Partition p = Reg().partition("quadrotor", name);
    const RunResult euler = problem->Simulate(Options("euler", 0.005), p, 0.005);
    const RunResult mr = problem->Simulate(Options("mr-euler-backward", 0.005, 1), p, 0.005);
    EXPECT_TRUE((euler.y.array() == mr.y.array()).all()) << name;
  }
}

TEST(MultirateEuler, StrategiesDifferOnlyInTheSlowValueSeenByTheFastSteps) {
  // One macro step on linear2 by hand: x fast, z slow, H = 0.1, m = 2.
  const Linear2Params c{-3.0, 0.5, 0.7, -1.0};
  const Linear2System sys(c);
  const Partition p = MakePartition("split", {"x"}, {"x", "z"});
  const double H = 0.1, h = 0.05, x0 = 1.0, z0 = 2.0;
  const double z1 = z0 + H * (c.c * x0 + c.d * z0);
  auto fast = [&](double zs0, double zs1) {
    double x = x0 + h * (c.a * x0 + c.b * zs0);
    return x + h * (c.a * x + c.b * zs1);
  };
  const std::vector<std::pair<SlowCoupling, double>> cases = {
      {SlowCoupling::kBackward, fast(z0, z0)},
      {SlowCoupling::kForward, fast(z1, z1)},
      {SlowCoupling::kInterp, fast(z0, z0 + 0.5 * (z1 - z0))}};
  for (const auto& [coupling, x1] : cases) {
    MultirateEuler<2> mr(sys, p, coupling, H, 2);
    mr.Reset(0.0, Vector<2>(x0, z0));
    ASSERT_TRUE(mr.AdvanceTo(H));
    EXPECT_DOUBLE_EQ(mr.y()[0], x1) << mr.name();
    EXPECT_DOUBLE_EQ(mr.y()[1], z1) << mr.name();
  }
}

// The model seen without its held-slow evaluator: every call is a plain Evaluate.
template <int N = 12>
class WithoutHeldEvaluator final : public OdeSystem<N> {
 public:
  using typename OdeSystem<N>::State;
  using typename OdeSystem<N>::Jacobian;
  explicit WithoutHeldEvaluator(const OdeSystem<N>& inner) : inner_(inner) {}
  void Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const override {
    inner_.Evaluate(t, y, which, dydt);
  }
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override {
    inner_.EvaluateJacobian(t, y, jac);
  }
  std::string CheckState(double t, const State& y) const override { return inner_.CheckState(t, y); }

 private:
  const OdeSystem<N>& inner_;
};

// SPEC 1.5: backward and forward hold the slow states once per macro step and reuse
// what depends on them only; the trajectory is bit for bit that of plain calls, on
// every partition, in a scenario with a constant and one with a moving reference.
TEST(MultirateEuler, HeldSlowStatesGiveTheSameTrajectoryBitForBit) {
  for (const char* scenario : {"step", "circle"}) {
    auto problem = ProblemFor({std::string("scenario=") + scenario, "t_final=3.0"});
    const auto& typed = *AsTyped<12>(*problem);
    const WithoutHeldEvaluator<> plain(typed.system());
    for (SlowCoupling c : {SlowCoupling::kBackward, SlowCoupling::kForward}) {
      for (const auto& name : Reg().partition_names("quadrotor")) {
        const Partition p = Reg().partition("quadrotor", name);
        MultirateEuler<12> cached(typed.system(), p, c, 0.02, 4), reference(plain, p, c, 0.02, 4);
        EXPECT_FALSE(reference.holds_slow_states());
        if (name == "paper" || name == "rates") {
          EXPECT_TRUE(cached.holds_slow_states()) << name;
        }
        cached.Reset(0.0, typed.y0());
        reference.Reset(0.0, typed.y0());
        for (int k = 1; k <= 150; ++k) {
          ASSERT_TRUE(cached.AdvanceTo(0.02 * k));
          ASSERT_TRUE(reference.AdvanceTo(0.02 * k));
          ASSERT_TRUE((cached.y().array() == reference.y().array()).all())
              << scenario << " " << cached.name() << " " << name << " t = " << 0.02 * k;
        }
        EXPECT_EQ(cached.stats().rhs_components(), reference.stats().rhs_components());
      }
    }
  }
  // interp's slow value moves across the substeps: it never holds.
  const Partition paper = Reg().partition("quadrotor", "paper");
  const ClosedLoopQuadrotor sys(Airframe{}, CascadeGains{}, Reference{});
  EXPECT_FALSE(MultirateEuler<12>(sys, paper, SlowCoupling::kInterp, 0.02, 4).holds_slow_states());
}

// The same on the rotor model (SPEC 1.6), which the integrators step as a dynamic-size
// system through DynamicSystemView (it forwards the hook): every partition, step and
// circle, at the default tau_m (20 ms: the partitions with slow rotors step the lag
// with H, stable at H / tau_m = 0.25).  On `rotors` the fast call is the lags.
TEST(MultirateEuler, HeldSlowStatesOfTheRotorModelGiveTheSameTrajectoryBitForBit) {
  for (const char* scenario : {"step", "circle"}) {
    auto problem = ProblemFor({"model=quadrotor-rotors", std::string("scenario=") + scenario,
                               "t_final=2.0"});
    const auto* typed = AsTyped<16>(*problem);
    ASSERT_NE(typed, nullptr);
    const DynamicSystemView<16> cached_view(typed->shared_system());
    const DynamicSystemView<16> plain_view(
        std::make_shared<const WithoutHeldEvaluator<16>>(typed->system()));
    const Eigen::VectorXd y0 = typed->y0();
    for (SlowCoupling c : {SlowCoupling::kBackward, SlowCoupling::kForward}) {
      for (const auto& name : Reg().partition_names("quadrotor-rotors")) {
        const Partition p = Reg().partition("quadrotor-rotors", name);
        MultirateEuler<kDynamic> cached(cached_view, p, c, 0.005, 8),
            reference(plain_view, p, c, 0.005, 8);
        EXPECT_FALSE(reference.holds_slow_states());
        if (p.fast_count() > 0) {
          EXPECT_TRUE(cached.holds_slow_states()) << name;
        }
        cached.Reset(0.0, y0);
        reference.Reset(0.0, y0);
        for (int k = 1; k <= 400; ++k) {
          ASSERT_TRUE(cached.AdvanceTo(0.005 * k)) << cached.status().reason;
          ASSERT_TRUE(reference.AdvanceTo(0.005 * k)) << reference.status().reason;
          ASSERT_TRUE((cached.y().array() == reference.y().array()).all())
              << scenario << " " << cached.name() << " " << name << " t = " << 0.005 * k;
        }
        EXPECT_EQ(cached.stats().rhs_components(), reference.stats().rhs_components());
      }
    }
  }
}

TEST(FixedStepIntegrator, SingularAttitudeEndsTheRunWithTimeStateAndReason) {
  // A large initial pitch rate carries theta through 90 degrees.
  auto problem = ProblemFor({"initial.theta=1.5", "initial.q=20.0", "t_final=1.0"});
  const RunResult r = problem->Simulate(Options("rk4", 0.001), Reg().partition("quadrotor", "none"),
                                        0.001);
  ASSERT_FALSE(r.status.ok);
  EXPECT_NE(r.status.reason.find("singular attitude"), std::string::npos) << r.status.reason;
  EXPECT_GT(r.status.t_fail, 0.0);
  EXPECT_LT(r.status.t_fail, 1.0);
  EXPECT_EQ(r.status.y_fail.size(), 12);
  // Every output before the failure was kept.
  EXPECT_NEAR(r.t.back(), r.status.t_fail - 0.001, 1e-12);
  EXPECT_TRUE(r.y.allFinite());
}

TEST(FixedStepIntegrator, BlowUpOnAStiffLinearProblemIsAFailedStatusNotNaN) {
  auto problem = ProblemFor({"model=linear2", "params.a=-1000.0", "t_final=5.0"});
  const RunResult r = problem->Simulate(Options("euler", 0.01), Reg().partition("linear2", "none"),
                                        0.01);
  ASSERT_FALSE(r.status.ok);
  EXPECT_NE(r.status.reason.find("blow-up"), std::string::npos) << r.status.reason;
  EXPECT_TRUE(r.y.allFinite());
}

TEST(FixedStepIntegrator, AllocatesNothingWhileStepping) {
  const ClosedLoopQuadrotor sys(Airframe{}, CascadeGains{}, Reference{});
  const Partition paper = Reg().partition("quadrotor", "paper");
  QuadState y0 = QuadState::Zero();
  y0[kX] = 0.5;
  Rk4<12> rk4(sys, paper, 0.001);
  MultirateEuler<12> mr(sys, paper, SlowCoupling::kInterp, 0.004, 4);
  // Backward and forward hold the slow states (SPEC 1.5): Hold allocates nothing either.
  MultirateEuler<12> forward(sys, paper, SlowCoupling::kForward, 0.004, 4);
  MultirateEuler<12> backward(sys, paper, SlowCoupling::kBackward, 0.004, 4);
  ASSERT_TRUE(forward.holds_slow_states() && backward.holds_slow_states());
  ExplicitEuler<12> euler(sys, paper, 0.001);
  for (Integrator<12>* integ :
       std::initializer_list<Integrator<12>*>{&rk4, &mr, &forward, &backward, &euler}) {
    integ->Reset(0.0, y0);
    const long before = g_allocations.load();
    ASSERT_TRUE(integ->AdvanceTo(2.0));
    EXPECT_EQ(g_allocations.load() - before, 0) << integ->name();
  }
}

TEST(OutputGrid, RejectsAnOutputStepThatIsNotAMultipleOfTheMacroStep) {
  EXPECT_THROW(MakeOutputGrid(0, 5, 0.01, 0.04), InputError);
  EXPECT_THROW(MakeOutputGrid(0, 5, 0.03, std::nullopt), InputError);
  const OutputGrid g = MakeOutputGrid(0, 5, 0.04, 0.02);
  EXPECT_EQ(g.size(), 126);
  EXPECT_EQ(g.time(125), 5.0);
}

}  // namespace
}  // namespace quadmr
