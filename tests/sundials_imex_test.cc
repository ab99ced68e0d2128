// arkode-imex (SUNDIALS ARKStep additive Runge-Kutta, SPEC 2): fixed-step orders 3, 4,
// 5 on kpr (its IMEX split, against the exact solution); RHS counts against ARKStep's
// own counters (ARKStepGetNumRhsEvals, ARKStepGetNumLinRhsEvals) for both splits; on
// quadrotor-rotors at tau_m = 0.1 ms with dense, klu and gmres it agrees with CVODE
// and takes far fewer steps than the explicit ERK pair at the same tolerance; on the
// rotor swarm (sparse Jacobian) with klu and gmres; bad options are one-line errors.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/errors.h"
#include "kpr_setup.h"
#include "methods/integrator_registry.h"
#include "methods/sundials/arkode_imex.h"
#include "models/quadrotor_rotors.h"
#include "models/swarm.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "step_reference.h"

namespace quadmr {
namespace {

using kpr_setup::Kpr;
using kpr_setup::KprSplit;

IntegratorOptions Imex(const std::string& table) {
  IntegratorOptions o;
  o.name = "arkode-imex";
  o.table = table;
  return o;
}

template <int N>
const sunwrap::ArkodeImex<N>& AsImex(const Integrator<N>& i) {
  return dynamic_cast<const sunwrap::ArkodeImex<N>&>(i);
}

// Max error against kpr's exact solution at t = 0.1, 0.2, ..., 1 with fixed step h.
double KprError(const std::string& table, double h) {
  IntegratorOptions o = Imex(table);
  o.h = h;
  o.rtol = 1e-12;  // Newton tolerances well below the method's error
  o.atol = 1e-14;
  auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
  EXPECT_TRUE(AsImex(*integrator).uses_model_split());
  integrator->Reset(0.0, Kpr().Exact(0.0));
  double err = 0.0;
  for (int k = 1; k <= 10; ++k) {
    const double t = 0.1 * k;
    EXPECT_TRUE(integrator->AdvanceTo(t)) << integrator->status().reason;
    err = std::max(err, (integrator->y() - Kpr().Exact(t)).cwiseAbs().maxCoeff());
  }
  return err;
}

TEST(ArkodeImex, FixedStepOrdersOnKprAreThreeFourAndFive) {
  struct Case {
    const char* table;
    int order;
    double h;
  };
  // h = 2.5 and 1.25 ms: in the asymptotic range of all three (at 10 and 5 ms the
  // stiff G = -100 still shows: observed 4 to 7); below 0.3 ms ARK548's error nears
  // round-off.
  for (const Case c : {Case{"ARK324L2SA", 3, 0.0025}, Case{"ARK436L2SA", 4, 0.0025},
                       Case{"ARK548L2SA", 5, 0.0025}}) {
    const double coarse = KprError(c.table, c.h), fine = KprError(c.table, c.h / 2);
    const double observed = std::log2(coarse / fine);
    EXPECT_NEAR(observed, c.order, 0.2) << c.table << ": errors " << coarse << ", " << fine;
  }
}

TEST(ArkodeImex, RhsCountsEqualArkStepsOwnCountersOnKpr) {
  IntegratorOptions o = Imex("ARK436L2SA");
  o.rtol = 1e-6;
  o.atol = 1e-10;
  auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
  integrator->Reset(0.0, Kpr().Exact(0.0));
  ASSERT_TRUE(integrator->AdvanceTo(5.0)) << integrator->status().reason;
  const auto& c = AsImex(*integrator).sundials_counters();
  const RunStats& s = integrator->stats();
  ASSERT_GT(c.rhs_implicit, 0);
  // fI = f - g: one full evaluation per fI call; fE = g is not the model's RHS.
  EXPECT_EQ(s.rhs_calls_full, c.rhs_implicit + c.rhs_linear_solver);
  EXPECT_EQ(s.rhs_calls_slow + s.rhs_calls_fast, 0);
  EXPECT_EQ(s.steps_slow, c.steps);
  EXPECT_EQ(s.jacobian_evals, c.jacobian_evals);
  EXPECT_GT(c.rhs_explicit, c.steps);  // ARK436: six stages
  EXPECT_LT((integrator->y() - Kpr().Exact(5.0)).cwiseAbs().maxCoeff(), 1e-4);
}

std::shared_ptr<const DynamicSystemView<16>> Rotors(double tau_m) {
  RotorParams rp;
  rp.tau_m = tau_m;
  return std::make_shared<const DynamicSystemView<16>>(
      std::make_shared<const ClosedLoopQuadrotorRotors>(Airframe{}, rp, CascadeGains{},
                                                        testing::StepReference()));
}

Eigen::VectorXd Hover() {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(16);
  y.tail<4>().setConstant(HoverRotorSpeed(Airframe{}, RotorParams{}));
  return y;
}

Eigen::VectorXd RunTo(const IntegratorOptions& o, const OdeSystem<kDynamic>& sys,
                      const Partition& p, const Eigen::VectorXd& y0, double t_end,
                      RunStats* stats = nullptr, sunwrap::SundialsCounters* counters = nullptr) {
  auto integrator = MakeIntegrator<kDynamic>(o, sys, p);
  integrator->Reset(0.0, y0);
  EXPECT_TRUE(integrator->AdvanceTo(t_end)) << o.name << ": " << integrator->status().reason;
  if (stats) *stats = integrator->stats();
  if (counters)
    *counters = dynamic_cast<const sunwrap::ArkodeImex<kDynamic>&>(*integrator).sundials_counters();
  return integrator->y();
}

// tau_m = 0.1 ms (Flightmare's constant): the rotor lag at -10^4 /s.  Implicit on
// `rotors`, explicit on the rest, the step follows the slow dynamics.
TEST(ArkodeImex, RunsOnTheStiffRotorModelWithEveryLinearSolverAndCountsAsArkStep) {
  const auto sys = Rotors(1e-4);
  const Partition rotors = Registry::BuiltIn().partition("quadrotor-rotors", "rotors");
  const Partition none{"none", 16, 0};
  IntegratorOptions cvode;
  cvode.name = "cvode";
  cvode.rtol = cvode.atol = 1e-10;
  const Eigen::VectorXd ref = RunTo(cvode, *sys, none, Hover(), 1.0);
  for (const char* solver : {"dense", "klu", "gmres"}) {
    SCOPED_TRACE(solver);
    IntegratorOptions o = Imex("ARK324L2SA");
    o.rtol = 1e-6;
    o.atol = 1e-8;
    o.linear_solver = solver;
    RunStats s;
    sunwrap::SundialsCounters c;
    const Eigen::VectorXd y = RunTo(o, *sys, rotors, Hover(), 1.0, &s, &c);
    EXPECT_LT((y.head<3>() - ref.head<3>()).norm(), 1e-4);
    // Group calls as ARKStep counts them: fE = fS, fI = fF (+ gmres' J v quotients).
    EXPECT_EQ(s.rhs_calls_slow, c.rhs_explicit);
    EXPECT_EQ(s.rhs_calls_fast, c.rhs_implicit + c.rhs_linear_solver);
    EXPECT_EQ(s.rhs_calls_full, 0);
    EXPECT_EQ(s.steps_slow, c.steps);
    EXPECT_GT(s.linear_solves, 0);
    if (std::string(solver) == "gmres") {
      EXPECT_GT(c.rhs_linear_solver, 0);
    }
    // The explicit ERK half alone (partition none: no fast group) must resolve the
    // lag: its steps are bound by the stability of -10^4 /s.
    if (std::string(solver) == "dense") {
      RunStats explicit_stats;
      RunTo(o, *sys, none, Hover(), 1.0, &explicit_stats);
      EXPECT_EQ(explicit_stats.jacobian_evals, 0);
      EXPECT_GT(explicit_stats.steps_slow, 5 * s.steps_slow)
          << explicit_stats.steps_slow << " vs " << s.steps_slow;
    }
  }
}

TEST(ArkodeImex, RunsOnTheRotorSwarmWithItsSparseJacobian) {
  const Swarm swarm(Airframe{}, CascadeGains{}, testing::StepReference(),
                    SwarmParams{4, 2, 0.2, 2.0, SwarmVehicle::kRotors, RotorParams{}});
  const Eigen::VectorXd y0 = swarm.InitialState();
  ComponentSet fast;
  for (int v = 0; v < 4; ++v)
    for (int i = kW1; i <= kW4; ++i) fast.insert(16 * v + i);
  const Partition rotors{"rotors", swarm.dim(), fast};
  IntegratorOptions cvode;
  cvode.name = "cvode";
  cvode.rtol = cvode.atol = 1e-10;
  cvode.linear_solver = "klu";
  const Eigen::VectorXd ref = RunTo(cvode, swarm, Partition{"none", swarm.dim(), 0}, y0, 0.5);
  for (const char* solver : {"klu", "gmres", "dense"}) {
    SCOPED_TRACE(solver);
    IntegratorOptions o = Imex("ARK436L2SA");
    o.rtol = 1e-7;
    o.atol = 1e-9;
    o.linear_solver = solver;
    RunStats s;
    const Eigen::VectorXd y = RunTo(o, swarm, rotors, y0, 0.5, &s);
    EXPECT_LT((y - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff()), 1e-4);
    EXPECT_GT(s.jacobian_evals, 0);
  }
}

TEST(ArkodeImex, BadTableOrStepIsAOneLineErrorNamingTheField) {
  IntegratorOptions o = Imex("ARK999");
  const std::string bad = kpr_setup::InputErrorOf(o);
  EXPECT_NE(bad.find("integrator.table: unknown value 'ARK999'"), std::string::npos) << bad;
  EXPECT_NE(bad.find("ARKODE_ARK548L2SA"), std::string::npos) << bad;
  EXPECT_EQ(bad.find('\n'), std::string::npos);
  o = Imex("ARK324L2SA");
  o.h = -0.1;
  EXPECT_NE(kpr_setup::InputErrorOf(o).find("integrator.h"), std::string::npos);
  o = Imex("ARK324L2SA");
  o.linear_solver = "lu";
  EXPECT_NE(kpr_setup::InputErrorOf(o).find("integrator.linear_solver"), std::string::npos);
  EXPECT_TRUE(FindIntegrator("arkode-imex").takes("linear_solver"));
  EXPECT_FALSE(FindIntegrator("arkode-imex").traits.multirate);  // single rate
}

}  // namespace
}  // namespace quadmr
