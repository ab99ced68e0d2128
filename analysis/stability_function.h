#pragma once
// Linear stability of the single-rate Runge-Kutta methods (the stability study, issue 36):
// on y' = J y one step of a Runge-Kutta method with tableau (A, b) is y(n+1) = R(h J) y(n),
//   R(z) = 1 + z b^T (I - z A)^-1 1,
// a polynomial for an explicit method (euler 1 + z, heun 1 + z + z^2/2, rk4 the Taylor
// polynomial to z^4) and a rational function for a diagonally implicit one.  By the
// spectral mapping theorem the eigenvalues of R(h J) are R(h lambda_i), so
//   rho(h) = max_i |R(h lambda_i)|
// from J's eigenvalues alone: one eigenvalue computation per linearisation time, then
// O(n s^2) per step size (no n x n matrix per h, which is what makes the study run on a
// 1000-state model).  Exact for any J, diagonalisable or not.  For the adaptive methods
// (erk-adaptive, esdirk) it is the amplification of one step of the propagated
// solution (b, not the embedding) at step h: the step size at which the controller is
// held by stability rather than accuracy.

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

namespace quadmr {

struct SingleRateMethod {
  std::string integrator;  // SPEC 2 name: euler, heun, rk4, erk-adaptive, esdirk
  std::string table;       // its table setting ("" where there is none)
  std::string label;       // integrator, or integrator:table
  Eigen::MatrixXd A;       // s x s, lower triangular (explicit: strictly)
  Eigen::VectorXd b;
  bool implicit = false;
};
// euler, heun, rk4, erk-adaptive (bs32, dp54), esdirk (esdirk32, esdirk43); the tables
// are the integrators' own (methods/mri_adaptive_tables.h for the adaptive ones).
const std::vector<SingleRateMethod>& SingleRateMethods();

// R(z) by forward substitution: k_i = (1 + z sum_{j<i} A_ij k_j) / (1 - z A_ii),
// R = 1 + z sum_i b_i k_i.
std::complex<double> StabilityFunction(const SingleRateMethod& method, std::complex<double> z);

// max_i |R(h lambda_i)|.
double SingleRateSpectralRadius(const SingleRateMethod& method, const Eigen::VectorXcd& eigenvalues,
                                double h);

// The eigenvalues of J (SelfAdjointEigenSolver when J is symmetric, else the real Schur
// form), no eigenvectors.
Eigen::VectorXcd JacobianEigenvalues(const Eigen::MatrixXd& J);

// The linearisation y' = J y is itself unstable (its exact solution grows) when some
// Re lambda > kUnstableFloor x max |lambda| (above the eigenvalues' round-off): every
// explicit method then has rho > 1 at small h, and hmax is not a step-size limit.
inline constexpr double kUnstableFloor = 1e-9;
struct LinearisationGrowth {
  double max_real = 0.0;  // max Re lambda
  bool unstable = false;
};
LinearisationGrowth GrowthOf(const Eigen::VectorXcd& eigenvalues);

}  // namespace quadmr
