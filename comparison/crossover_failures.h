#pragma once
// The crossover study's failed points explained (SPEC 4.8): each failed point gets a
// reason (from its status: the state blew up, Newton did not converge, the inner
// stepper failed, ...) and the step bound it crossed, with the bound's value:
//   - an explicit fast substep H/m (mr-euler with fast_step = explicit, arkode-mri
//     with an explicit inner table) or an explicit single-rate step h above the real-axis
//     stability limit of the rotor lag w' = -(w - w_cmd) / tau_m, c tau_m with c the
//     method's real stability interval (explicit Euler and Heun 2, Kutta's RK3 2.5127,
//     classic RK4 2.7853);
//   - otherwise a slow (or single-rate) step above the same limit on the fastest slow
//     mode, c / |lambda_S| (|lambda_S| the fastest decay rate outside the rotor modes,
//     the eigen analysis' median along the trajectory: a real-axis estimate, the true
//     limit of an oscillatory mode is lower);
//   - "none" when neither is crossed (an implicit or exponential fast step, an adaptive
//     method): the reason alone then explains it.

#include <cmath>
#include <string>
#include <vector>

namespace quadmr {

struct FailureContext {
  std::string integrator;   // registry name
  std::string inner_table;  // arkode-mri (empty: its default, rk3 / rk4)
  std::string table;        // arkode-erk (empty: its default)
  std::string fast_step;    // mr-euler (empty: explicit)
  std::string parameter_name;  // h, H or rtol
  double parameter = 0;
  int m = 1;
  double tau_m = 0;
  double fastest_slow_rate = 0;  // |lambda_S|, 1/s
  std::string status_reason;
};

struct FailureExplanation {
  std::string reason;  // class of the status reason
  std::string bound;   // which bound was crossed ("none" if none)
  double bound_value = std::nan("");  // the bound's value in seconds (nan for none)
  double step = std::nan("");         // the step held against it
};

FailureExplanation ExplainFailure(const FailureContext& c);

}  // namespace quadmr
