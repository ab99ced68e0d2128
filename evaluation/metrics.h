#pragma once
// The error metrics of SPEC 3 (shared by the studies and the bench).

#include <Eigen/Core>

namespace quadmr {

// SPEC 3 metrics.  Both trajectories on the same output times (rows).
// Max position relative error: max_n ||s - s_ref||_2 / max_n ||s_ref||_2 over the
// first three columns (x, y, z).
double MaxPositionRelativeError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref);
// Global state error: max over rows of max_i |y_i - y_ref,i| / (max_t |y_ref,i| + 1e-3).
double GlobalStateError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref);
// Per-state MAE of min-max normalised trajectories (normalised by the reference's
// min and max; a constant reference component is normalised by 1).
Eigen::VectorXd NormalisedMae(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref);

}  // namespace quadmr
