#pragma once
// Linearisation of a scenario's closed loop along its trajectory: the reference run
// (SPEC 4.1: CVODE BDF at rtol = atol = 1e-12, SPEC 3's `exact` reference) sampled at
// chosen times, with the analytic Jacobian df/dy there.  Shared by the eigen and
// stability studies (and the crossover's separation) so all analyse the very same
// matrices.  Not the paper's RK4 at h = 0.001: on the rotor lag (lambda = -1/tau_m) it
// is unstable below tau_m = h / 2.79 = 0.36 ms (RK4's real-axis limit) and blows up at
// Flightmare's 1e-4 s, where CVODE is not troubled.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "simulation/problem.h"

namespace quadmr {

struct LinearisationPoint {
  double t = 0.0;
  Eigen::VectorXd y;  // reference state at t
  Eigen::MatrixXd J;  // closed-loop Jacobian df/dy at (t, y)
};

// The reference's output grid; linearisation times must lie on it (the state at t is
// CVODE's value at that output time, no interpolation afterwards).
inline constexpr double kLinearisationReferenceStep = 0.001;

// The reference trajectory at each of `times` (each within [t0, t_final] and a
// multiple of 0.001 from t0, else InputError naming `field`) and its Jacobian there.
// A failed reference run is a std::runtime_error with the run's status.
std::vector<LinearisationPoint> LineariseAlongReference(const Problem& problem,
                                                        const std::vector<double>& times,
                                                        const std::string& field);

// t0, t0 + 1, ..., up to t_final: the times SPEC 6.3 requires (0, 1, ..., 5 on `step`).
std::vector<double> WholeSecondTimes(const Problem& problem);
// t0, t0 + dt, ... up to t_final, merged with WholeSecondTimes (so the whole seconds
// are always there), sorted, without duplicates.  dt <= 0: InputError naming `field`.
std::vector<double> UniformTimesWithWholeSeconds(const Problem& problem, double dt,
                                                 const std::string& field);

}  // namespace quadmr
