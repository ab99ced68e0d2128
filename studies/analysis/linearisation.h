#pragma once
// Linearisation of a scenario's closed loop along its trajectory: the reference run
// (RK4, h = 0.001, as SPEC 3's `paper` reference) sampled at chosen times, with the
// analytic Jacobian df/dy there.  Shared by the eigen and stability studies so both
// analyse the very same matrices.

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

// Step of the reference run; linearisation times must lie on its grid.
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
