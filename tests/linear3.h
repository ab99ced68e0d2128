#pragma once
// y' = A y with a fixed 3x3 A, eigenvalues near -0.7 .. -2.4 (smooth, non-stiff);
// exact solution exp(A t) y0.  Three states, a size no integrator is compiled for, so
// it runs the kDynamic path through DynamicSystemView (tests of any dimension and the
// contract suite).
#include <unsupported/Eigen/MatrixFunctions>

#include "core/ode_system.h"

namespace quadmr::testing {

class Linear3 final : public OdeSystem<3> {
 public:
  Linear3() { a_ << -2.0, 1.0, 0.0, 0.5, -1.0, 0.3, 0.0, 0.2, -0.5; }
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    for (int i = 0; i < 3; ++i)
      if (which.has(i)) dydt[i] = a_.row(i).dot(y);
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override { jac = a_; }
  State Exact(double t, const State& y0) const { return (a_ * t).exp() * y0; }

 private:
  Matrix<3> a_;
};

}  // namespace quadmr::testing
