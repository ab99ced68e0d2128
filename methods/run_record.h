#pragma once
// What every run reports, whatever the integrator (Drake's first-class statistics,
// Ceres' summary with an outcome): counters, wall time, and a status.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace quadmr {

struct RunStats {
  // Macro (slow) and micro (fast) steps taken.  A single-rate method counts every
  // step as both: its one step advances every component.
  std::int64_t steps_slow = 0;
  std::int64_t steps_fast = 0;
  // Rejected steps of each level, for the methods that control both (mri-adaptive);
  // steps_slow and steps_fast count accepted ones.
  std::int64_t steps_slow_rejected = 0;
  std::int64_t steps_fast_rejected = 0;
  // RHS calls by kind and component evaluations by group (SPEC 1.5: the split RHS
  // must save work, so what is counted is components actually evaluated).
  std::int64_t rhs_calls_full = 0;
  std::int64_t rhs_calls_slow = 0;
  std::int64_t rhs_calls_fast = 0;
  std::int64_t rhs_components_slow = 0;
  std::int64_t rhs_components_fast = 0;
  // Implicit/adaptive methods (SUNDIALS' own counters where they exist).
  std::int64_t jacobian_evals = 0;
  std::int64_t linear_setups = 0;
  std::int64_t linear_solves = 0;
  std::int64_t error_test_failures = 0;
  std::int64_t convergence_failures = 0;
  double wall_time_s = 0.0;
  // Methods that step items at their own rates (mr-fleet, SPEC 1.8): accepted steps per
  // item, and the number of (item, macro step) pairs in each step class H / 2^k.
  std::vector<std::int64_t> item_steps;
  std::vector<std::int64_t> class_histogram;

  std::int64_t rhs_components() const { return rhs_components_slow + rhs_components_fast; }
  // Work in units of full RHS evaluations: components / dimension.
  double full_rhs_equivalents(int dim) const {
    return static_cast<double>(rhs_components()) / dim;
  }
};

struct RunStatus {
  bool ok = true;
  std::string reason;  // why it failed
  double t_fail = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd y_fail;
  // "failed at t = 1.23: singular attitude ... ; state: x=..., y=..."
  std::string Describe(const std::vector<std::string>& state_names) const;
};

}  // namespace quadmr
