#pragma once
// SUNDIALS' ark_onewaycouple_mri.c as a user registers it (issue 23): three states, a
// fast rotation u' = -50 v, v' = 50 u (eigenvalues +/-50i) driving a slow decay
// w' = -w + u + v (eigenvalue -1), from (u, v, w) = (1, 0, 2); exact solution
//   u = cos 50t, v = sin 50t, w = 5051/2501 e^-t - 49/2501 cos 50t + 51/2501 sin 50t.
// The registry tests break this entry one field at a time; the eigen, stability and
// CheckModel tests run it as it is.
#include <cmath>
#include <memory>

#include "core/ode_system.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace quadmr::testing {

class OneWayCouple final : public OdeSystem<3> {
 public:
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    if (which.has(0)) dydt[0] = -50.0 * y[1];
    if (which.has(1)) dydt[1] = 50.0 * y[0];
    if (which.has(2)) dydt[2] = -y[2] + y[0] + y[1];
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac << 0, -50, 0, 50, 0, 0, 1, 1, -1;
  }
  // From (1, 0, 2) at t = 0.
  static State Exact(double t) {
    return State(std::cos(50 * t), std::sin(50 * t),
                 5051.0 / 2501.0 * std::exp(-t) - 49.0 / 2501.0 * std::cos(50 * t) +
                     51.0 / 2501.0 * std::sin(50 * t));
  }
};

inline ModelInfo OneWayCoupleModel() {
  ModelInfo m;
  m.name = "onewaycouple";
  m.description = "SUNDIALS ark_onewaycouple_mri: rotation at +/-50i driving a decay at -1";
  m.state_names = {"u", "v", "w"};
  m.partitions = {{"none", {}}, {"rotation", {"u", "v"}}};
  m.default_partition = "rotation";
  m.scenarios = {{.name = "example",
                  .description = "from (1, 0, 2), t in [0, 1] as the SUNDIALS example",
                  .t_final = 1.0,
                  .output_dt = 0.1,
                  .initial = {{"u", 1.0}, {"w", 2.0}}}};
  m.default_scenario = "example";
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<3>>(s, std::make_shared<OneWayCouple>(),
                                             [](double t) { return OneWayCouple::Exact(t); });
  };
  return m;
}

}  // namespace quadmr::testing
