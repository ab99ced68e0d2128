#include "comparison/crossover_failures.h"

#include <fmt/format.h>

namespace quadmr {

namespace {

bool Has(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

// The status reason's class.
std::string ReasonClass(const std::string& r) {
  if (Has(r, "ARK_INNERSTEP_FAIL")) return "inner stepper failed (ARK_INNERSTEP_FAIL)";
  if (Has(r, "CONV_FAIL") || Has(r, "convergence")) return "Newton did not converge";
  if (Has(r, "ERR_FAIL") || Has(r, "error test")) return "error test failed repeatedly";
  if (Has(r, "TOO_MUCH_WORK") || Has(r, "mxstep")) return "too many steps";
  if (Has(r, "TOO_CLOSE") || Has(r, "TOO_SMALL") || Has(r, "h = 0")) return "step size underflow";
  if (Has(r, "non-finite") || Has(r, "not finite") || Has(r, "blow") || Has(r, "bound") ||
      Has(r, "singular") || Has(r, "exceeds"))
    return "state blew up";
  if (r.empty()) return "failed (no reason given)";
  return r.substr(0, 80);
}

// The real-axis stability interval [-c, 0] of an explicit table, by name.
double RealInterval(const std::string& table) {
  if (table == "euler") return 2.0;
  if (table == "heun" || table == "rk2") return 2.0;
  if (table == "rk3") return 2.5127;
  return 2.7853;  // rk4 and the fourth-order default tables
}

}  // namespace

FailureExplanation ExplainFailure(const FailureContext& c) {
  FailureExplanation e;
  e.reason = ReasonClass(c.status_reason);
  e.bound = "none";
  if (c.parameter_name == "rtol") return e;  // adaptive: no step of ours to bound
  const bool multirate = c.parameter_name == "H";
  double fast_c = 0, slow_c = 0;  // 0: that level has no explicit limit
  std::string fast_name, slow_name;
  if (c.integrator.starts_with("mr-euler")) {
    slow_c = 2.0;
    slow_name = "explicit Euler";
    if (c.fast_step != "exponential") fast_c = 2.0, fast_name = "explicit Euler";
  } else if (c.integrator == "arkode-mri") {
    const std::string inner = c.inner_table.empty() ? "rk3" : c.inner_table;
    slow_c = 2.5127;  // MIS_KW3's slow Runge-Kutta method (3 stages, order 3)
    slow_name = "the slow RK3 coupling";
    if (inner == "rk3" || inner == "rk4" || inner == "euler" || inner == "heun")
      fast_c = RealInterval(inner), fast_name = "the " + inner + " inner table";
  } else if (c.integrator == "euler" || c.integrator == "heun" || c.integrator == "rk4" ||
             c.integrator == "arkode-erk") {
    const std::string table = c.integrator == "arkode-erk"
                                  ? (c.table.empty() ? "rk4" : c.table)
                                  : c.integrator;
    fast_c = slow_c = RealInterval(table);
    fast_name = slow_name = table;
  }
  const double fast_step = multirate ? c.parameter / c.m : c.parameter;
  if (fast_c > 0 && fast_step > fast_c * c.tau_m) {
    e.bound = fmt::format("{} above the rotor lag's stability limit {} tau_m ({})",
                          multirate ? "explicit fast substep H/m" : "explicit step h", fast_c,
                          fast_name);
    e.bound_value = fast_c * c.tau_m;
    e.step = fast_step;
    return e;
  }
  if (slow_c > 0 && c.fastest_slow_rate > 0 && c.parameter > slow_c / c.fastest_slow_rate) {
    e.bound = fmt::format(
        "{} above the fastest slow mode's real-axis limit {} / |lambda_S| ({})",
        multirate ? "slow step H" : "step h", slow_c, slow_name);
    e.bound_value = slow_c / c.fastest_slow_rate;
    e.step = c.parameter;
  }
  return e;
}

}  // namespace quadmr
