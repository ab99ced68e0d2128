#pragma once
// How an additive split f = fS + fF (core/additive_split.h) divides the linearised
// dynamics, for the eigen study: with J = df/dy, J_F = dfF/dy (the split's analytic
// fast Jacobian, else central differences of fF) and J_S = J - J_F at one point,
//   norm_slow, norm_fast  ||J_S||_2, ||J_F||_2
//   rate_slow, rate_fast  the fastest decay or rotation rate of each part, max_i
//                         |lambda_i(J_S)| and max_i |lambda_i(J_F)| (its stiffness:
//                         what bounds an explicit step on it)
//   scale_ratio           rate_fast / rate_slow: the time-scale separation the split
//                         offers an MRI method (large: fF needs far smaller steps)
//   commutator            ||J_S J_F - J_F J_S||_2 / (||J_S||_2 ||J_F||_2), in [0, 2]:
//                         the coupling of the two parts; 0 when they commute (for a
//                         linear problem the split flows then compose exactly), the
//                         leading term of every splitting's error otherwise.

#include <Eigen/Core>
#include <string>

#include "simulation/problem.h"

namespace quadmr {

struct SplitCoupling {
  double norm_slow = 0, norm_fast = 0, rate_slow = 0, rate_fast = 0, scale_ratio = 0,
         commutator = 0;
  bool analytic_fast_jacobian = false;  // else central differences of fF
};

// The coupling of split `name` of `problem` at (t, y), J = df/dy there.  Throws
// std::invalid_argument for a name the model does not have.
SplitCoupling MeasureSplit(const Problem& problem, const std::string& name, double t,
                           const Eigen::VectorXd& y, const Eigen::MatrixXd& J);

}  // namespace quadmr
