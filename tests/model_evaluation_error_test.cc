// A model that cannot evaluate itself at run time (core/errors.h ModelEvaluationError:
// a Python rhs that raised) ends the run with a failed status under every registered
// integrator: the reason names the model's message, the time is where it happened, the
// rows before it are kept, and the integrator runs again afterwards.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/errors.h"
#include "methods/integrator_registry.h"
#include "simulation/problem.h"

namespace quadmr {
namespace {

// u' = -u, v' = -2 v, which gives up past t_fail (at any size: the dynamic path, as a
// Python model runs).
class GivesUp final : public OdeSystem<kDynamic> {
 public:
  explicit GivesUp(double t_fail) : t_fail_(t_fail) {}
  int dim() const override { return 2; }
  void Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const override {
    if (t > t_fail_) throw ModelEvaluationError("rhs raised Boom: gave up at t = " + std::to_string(t));
    if (which.has(0)) dydt[0] = -y[0];
    if (which.has(1)) dydt[1] = -2.0 * y[1];
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac.setZero(2, 2);
    jac(0, 0) = -1.0;
    jac(1, 1) = -2.0;
  }

 private:
  double t_fail_;
};

// Each integrator at a step or tolerance it reads (by its declared parameters).
IntegratorOptions OptionsFor(const IntegratorInfo& info) {
  IntegratorOptions o;
  o.name = info.name;
  if (info.takes("H")) o.H = 0.01;
  else if (info.takes("h")) o.h = 0.01;
  return o;
}

TEST(ModelEvaluationError, EndsTheRunFailedUnderEveryIntegratorWithTheRowsBeforeIt) {
  const TypedProblem<kDynamic> failing("gives-up", {"u", "v"}, std::make_shared<GivesUp>(0.5),
                                       Eigen::Vector2d(1.0, 1.0), 0.0, 1.0, 0.1);
  const TypedProblem<kDynamic> fine("fine", {"u", "v"}, std::make_shared<GivesUp>(2.0),
                                    Eigen::Vector2d(1.0, 1.0), 0.0, 1.0, 0.1);
  const Partition partition = MakePartition("v", {"v"}, {"u", "v"});
  for (const IntegratorInfo& info : IntegratorCatalog()) {
    SCOPED_TRACE(info.name);
    if (info.traits.batched_items) continue;  // mr-fleet: the swarm only (mr_fleet_test.cc)
    auto run = failing.Prepare(OptionsFor(info), partition);
    const RunResult r = run->Run(failing.Grid(0.1, run->macro_step()), true);
    ASSERT_FALSE(r.status.ok);
    EXPECT_NE(r.status.reason.find("rhs raised Boom: gave up at t = 0.5"), std::string::npos)
        << r.status.reason;
    // Where it gave up: a SUNDIALS method names the stage time of the call, a
    // hand-written one its last good point, at most one step (0.01) past 0.5.
    EXPECT_GE(r.status.t_fail, 0.4);
    EXPECT_LE(r.status.t_fail, 0.51 + 1e-12);
    ASSERT_GE(r.t.size(), 5u);  // t = 0, ..., 0.4 at least
    EXPECT_LE(r.t.back(), 0.5 + 1e-12);
    for (size_t k = 0; k < r.t.size(); ++k)
      EXPECT_NEAR(r.y(static_cast<Eigen::Index>(k), 0), std::exp(-r.t[k]), 5e-3);
    // A failure is the run's, not the integrator's: the next run starts clean.
    const RunResult again = run->Run(failing.Grid(0.1, run->macro_step()), true);
    EXPECT_EQ(again.status.reason, r.status.reason);
    EXPECT_EQ(again.t.size(), r.t.size());
    const RunResult ok = fine.Simulate(OptionsFor(info), partition, 0.1);
    EXPECT_TRUE(ok.status.ok) << ok.status.reason;
  }
}

}  // namespace
}  // namespace quadmr
