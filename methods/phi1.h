#pragma once
// phi1 of a small dense matrix, for the exponential fast step of the mr-euler family
// (SPEC 2, fast_step = "exponential"):
//   phi1(Z) = sum_k Z^k / (k + 1)! = Z^-1 (e^Z - I)   (the limit where Z is singular),
// read off the exponential of the augmented matrix (Higham, "Functions of Matrices",
// SIAM 2008, section 10.7.4; Al-Mohy & Higham, SIMAX 2011):
//   exp([[Z, I], [0, 0]]) = [[e^Z, phi1(Z)], [0, I]],
// which needs no inverse of Z (Z = h J_FF may be singular or ill conditioned).  The
// exponential is Higham's scaling and squaring with the [7/7] Pade approximant
// (Higham, SIMAX 26 (2005) 1179-1193): s = max(0, ceil(log2(||M||_1 / theta_7))) with
// theta_7 = 0.9504178996162932, so that the approximant's backward error is below the
// unit round-off; r(M / 2^s) = (V - U)^-1 (V + U), U = A (b7 A^6 + b5 A^4 + b3 A^2 + b1 I),
// V = b6 A^6 + b4 A^4 + b2 A^2 + b0 I; then squared s times.
// All work space is sized once, at construction (SPEC 2: a hand-written integrator
// allocates nothing per step); Compute allocates nothing at the sizes it serves (the
// products and the LU of Eigen take their blocking buffers off the stack there).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace quadmr {

class Phi1 {
 public:
  explicit Phi1(int n)
      : n_(n), m_(2 * n, 2 * n), a2_(2 * n, 2 * n), a4_(2 * n, 2 * n), a6_(2 * n, 2 * n),
        u_(2 * n, 2 * n), v_(2 * n, 2 * n), t_(2 * n, 2 * n), r_(2 * n, 2 * n), lu_(2 * n) {}

  int size() const { return n_; }

  // phi1(Z) for the n x n matrix Z into `out` (n x n, sized by the caller).
  template <typename In, typename Out>
  void Compute(const Eigen::MatrixBase<In>& z, Eigen::MatrixBase<Out>& out) {
    const int n = n_;
    m_.setZero();
    m_.topLeftCorner(n, n) = z;
    m_.topRightCorner(n, n).setIdentity();
    constexpr double kTheta7 = 0.9504178996162932;
    const double norm = m_.cwiseAbs().colwise().sum().maxCoeff();
    int s = 0;
    if (norm > kTheta7) s = std::max(0, static_cast<int>(std::ceil(std::log2(norm / kTheta7))));
    m_ *= std::ldexp(1.0, -s);
    // Pade [7/7] coefficients b_j = (14 - j)! 7! / (14! j! (7 - j)!), scaled by 14!/7!.
    constexpr double b[8] = {17297280.0, 8648640.0, 1995840.0, 277200.0,
                             25200.0,    1512.0,    56.0,      1.0};
    a2_.noalias() = m_ * m_;
    a4_.noalias() = a2_ * a2_;
    a6_.noalias() = a4_ * a2_;
    t_ = b[7] * a6_ + b[5] * a4_ + b[3] * a2_;
    t_.diagonal().array() += b[1];
    u_.noalias() = m_ * t_;
    v_ = b[6] * a6_ + b[4] * a4_ + b[2] * a2_;
    v_.diagonal().array() += b[0];
    t_ = v_ - u_;  // denominator
    v_ += u_;      // numerator
    lu_.compute(t_);
    r_ = lu_.solve(v_);
    for (int k = 0; k < s; ++k) {
      t_.noalias() = r_ * r_;
      r_.swap(t_);
    }
    out = r_.topRightCorner(n, n);
  }

 private:
  int n_;
  Eigen::MatrixXd m_, a2_, a4_, a6_, u_, v_, t_, r_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace quadmr
