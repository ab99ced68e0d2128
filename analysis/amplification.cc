#include "analysis/amplification.h"


#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadmr {

const std::vector<MultirateStrategy>& MultirateStrategies() {
  static const std::vector<MultirateStrategy> strategies = {
      {"mr-euler-backward", SlowCoupling::kBackward},
      {"mr-euler-forward", SlowCoupling::kForward},
      {"mr-euler-interp", SlowCoupling::kInterp},
  };
  return strategies;
}

namespace {

template <int N>
Eigen::MatrixXd AmplificationBySchemeN(const Eigen::MatrixXd& A, const Partition& partition,
                                       SlowCoupling coupling, double H, int m) {
  const FrozenLinearSystem<N> system{Matrix<N>(A)};
  MultirateEuler<N> scheme(system, partition, coupling, H, m);
  const auto n = A.rows();
  Eigen::MatrixXd M(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    bool done = false;
    // Powers of two keep the scaling exact; 2^-990 still leaves room below overflow.
    for (int k = 0; k <= 990 && !done; k += 30) {
      scheme.Reset(0.0, std::ldexp(1.0, -k) * Vector<N>::Unit(n, j));
      if (scheme.AdvanceTo(H)) {
        M.col(j) = std::ldexp(1.0, k) * scheme.y();
        done = true;
      }
    }
    if (!done) M.col(j).setConstant(std::numeric_limits<double>::infinity());
  }
  return M;
}

}  // namespace

Eigen::MatrixXd AmplificationByScheme(const Eigen::MatrixXd& A, const Partition& partition,
                                      SlowCoupling coupling, double H, int m) {
  if (A.rows() != A.cols() || A.rows() != partition.dim)
    throw std::logic_error("AmplificationByScheme: matrix and partition sizes differ");
  switch (A.rows()) {
    case 2:
      return AmplificationBySchemeN<2>(A, partition, coupling, H, m);
    case 12:
      return AmplificationBySchemeN<12>(A, partition, coupling, H, m);
    case 16:  // quadrotor-rotors
      return AmplificationBySchemeN<16>(A, partition, coupling, H, m);
    default:  // any other model (a user's, the swarm): the same scheme on run-time vectors
      return AmplificationBySchemeN<kDynamic>(A, partition, coupling, H, m);
  }
}

Eigen::MatrixXd AmplificationClosedForm(const Eigen::MatrixXd& A, const Partition& partition,
                                        SlowCoupling coupling, double H, int m) {
  std::vector<int> S, F;
  for (int i = 0; i < partition.dim; ++i) (partition.is_fast(i) ? F : S).push_back(i);
  const auto ns = static_cast<Eigen::Index>(S.size()), nf = static_cast<Eigen::Index>(F.size());
  const double h = H / m;
  const Eigen::MatrixXd phi_ss = Eigen::MatrixXd::Identity(ns, ns) + H * A(S, S);
  const Eigen::MatrixXd phi_sf = H * A(S, F);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(nf, nf) + h * A(F, F);
  const Eigen::MatrixXd a_fs = A(F, S);
  Eigen::MatrixXd b_a = Eigen::MatrixXd::Zero(nf, ns), b_b = Eigen::MatrixXd::Zero(nf, ns);
  Eigen::MatrixXd p_pow = Eigen::MatrixXd::Identity(nf, nf);  // P^(m-1-k)
  for (int k = m - 1; k >= 0; --k) {
    const double theta = static_cast<double>(k) / m;
    const double alpha = coupling == SlowCoupling::kBackward  ? 1.0
                         : coupling == SlowCoupling::kForward ? 0.0
                                                              : 1.0 - theta;
    const Eigen::MatrixXd term = h * p_pow * a_fs;
    b_a += alpha * term;
    b_b += (1.0 - alpha) * term;
    p_pow = P * p_pow;
  }
  Eigen::MatrixXd M(A.rows(), A.cols());
  M(S, S) = phi_ss;
  M(S, F) = phi_sf;
  M(F, S) = b_a + b_b * phi_ss;
  M(F, F) = p_pow + b_b * phi_sf;
  return M;
}

double SpectralRadius(const Eigen::MatrixXd& M) {
  if (!M.allFinite()) return std::numeric_limits<double>::infinity();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(M, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("eigenvalues of the amplification matrix did not converge");
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

HmaxResult FindHmax(const std::function<double(double)>& rho, const StabilityScan& scan) {
  HmaxResult result;
  auto stable = [&](double H) {
    ++result.evaluations;
    return rho(H) <= 1.0 + scan.slack;
  };
  double lo = 0.0, hi = 0.0;
  for (int k = 0;; ++k) {
    const double H = std::min(scan.h_first * std::pow(scan.ratio, k), scan.h_last);
    if (!stable(H)) {
      hi = H;
      break;
    }
    lo = H;
    if (H >= scan.h_last) {
      result.hmax = scan.h_last;
      return result;
    }
  }
  // Below kFloor rho - 1 is of the order of the slack itself and stability cannot be
  // told from round-off: hmax = 0 there (an unstable linearisation).
  constexpr double kFloor = 1e-9;
  while (hi - lo > scan.rel_tol * hi && hi > kFloor) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  result.hmax = hi <= kFloor ? 0.0 : lo;
  return result;
}

}  // namespace quadmr
