#pragma once
// Linear stability of the multirate explicit Euler of SPEC 2 (the stability study).
//
// On a linear system y' = A y one macro step is a linear map y(n+1) = M(H) y(n); the
// scheme is stable at step H when the spectral radius rho(M(H)) <= 1.  Applied to the
// closed-loop Jacobian frozen at a trajectory time this is the usual linearised
// stability of the scheme along the trajectory.
//
// M is built in two independent ways, checked against each other in a test:
//  - by the scheme itself: quadmr::MultirateEuler on FrozenLinearSystem, applied to
//    each unit vector (column j of M = one macro step from e_j), so the analysed code
//    is the code the simulations run;
//  - in closed form.  With S, F the slow and fast index sets, h = H/m:
//      yS(n+1) = Phi_SS yS(n) + Phi_SF yF(n),   Phi_SS = I + H A_SS, Phi_SF = H A_SF
//      w(k+1)  = P w(k) + h A_FS yS~(k),        P = I + h A_FF,   w(0) = yF(n)
//      yS~(k)  = alpha_k yS(n) + beta_k yS(n+1):
//        backward (1, 0), forward (0, 1), interp (1 - k/m, k/m)
//    so yF(n+1) = P^m yF(n) + B_a yS(n) + B_b yS(n+1) with
//      B_a = h sum_k alpha_k P^(m-1-k) A_FS,  B_b = h sum_k beta_k P^(m-1-k) A_FS,
//    and in (S, F) block order
//      M = [ Phi_SS               Phi_SF            ]
//          [ B_a + B_b Phi_SS     P^m + B_b Phi_SF  ].
//    With no fast state M = I + H A (explicit Euler, step H); with no slow state
//    M = (I + h A)^m (explicit Euler, step h).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "methods/multirate_euler.h"
#include "core/ode_system.h"
#include "core/partition.h"

namespace quadmr {

// y' = A y with A frozen, e.g. the closed-loop Jacobian at one trajectory time.
template <int N>
class FrozenLinearSystem final : public OdeSystem<N> {
 public:
  using typename OdeSystem<N>::State;
  using typename OdeSystem<N>::Jacobian;
  explicit FrozenLinearSystem(const Matrix<N>& a) : a_(a) {}
  int dim() const override { return static_cast<int>(a_.rows()); }
  void Evaluate(double /*t*/, const State& y, const ComponentSet& which,
                State& dydt) const override {
    for (int i = 0; i < dim(); ++i)
      if (which.has(i)) dydt[i] = a_.row(i).dot(y);
  }
  void EvaluateJacobian(double /*t*/, const State& /*y*/, Jacobian& jac) const override {
    jac = a_;
  }

 private:
  Matrix<N> a_;
};

// The three strategies of SPEC 2 under their integrator names.
struct MultirateStrategy {
  std::string name;
  SlowCoupling coupling;
};
const std::vector<MultirateStrategy>& MultirateStrategies();

// M by running quadmr::MultirateEuler on y' = A y from each unit vector over one
// macro step.  Where a column would exceed the integrators' blow-up bound (huge H),
// the unit vector is scaled by 2^-k first and the result by 2^k, which is exact for a
// linear map in floating point.  Any size: 2, 12 and 16 (the built-in models) on
// fixed-size vectors, any other on run-time ones (kDynamic), the same scheme.
Eigen::MatrixXd AmplificationByScheme(const Eigen::MatrixXd& A, const Partition& partition,
                                      SlowCoupling coupling, double H, int m);
// M from the block formulas above, any size.
Eigen::MatrixXd AmplificationClosedForm(const Eigen::MatrixXd& A, const Partition& partition,
                                        SlowCoupling coupling, double H, int m);

// max |eigenvalue|; +inf when M has a non-finite entry.
double SpectralRadius(const Eigen::MatrixXd& M);

// hmax of SPEC 6.3: the supremum of H with rho(H) <= 1 on all of (0, H], searched
// over (0, h_last].  Scans the geometric grid h_first * ratio^k upward to the first
// H with rho > 1 + slack, then bisects between the last stable and the first unstable
// grid point to rel_tol.  h_last when every grid point is stable; 0 when rho > 1 down
// to H = 1e-9 (the linearisation itself is unstable).  An unstable window narrower
// than the grid spacing can be missed; the slack absorbs eigenvalue round-off.
struct StabilityScan {
  double h_first = 1e-4;
  double h_last = 2.0;
  double ratio = 1.002;
  double rel_tol = 1e-9;  // bisection is cheap; hmax to 1e-9 relative
  double slack = 1e-12;
};
struct HmaxResult {
  double hmax = 0.0;
  int evaluations = 0;  // of rho
};
HmaxResult FindHmax(const std::function<double(double)>& rho, const StabilityScan& scan);

}  // namespace quadmr
