#include "analysis/split_coupling.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadmr {

namespace {

double Norm2(const Eigen::MatrixXd& a) {
  if (a.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(a).singularValues()(0);
}

double SpectralRadius(const Eigen::MatrixXd& a) {
  if (a.size() == 0) return 0.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

SplitCoupling MeasureSplit(const Problem& problem, const std::string& name, double t,
                           const Eigen::VectorXd& y, const Eigen::MatrixXd& J) {
  const auto values = problem.EvaluateSplit(name, t, y);
  if (!values) throw std::invalid_argument("the model has no additive split '" + name + "'");
  SplitCoupling c;
  Eigen::MatrixXd JF(J.rows(), J.cols());
  if (values->fast_jacobian) {
    JF = *values->fast_jacobian;
    c.analytic_fast_jacobian = true;
  } else {
    for (Eigen::Index j = 0; j < y.size(); ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(y[j]));
      Eigen::VectorXd yp = y, ym = y;
      yp[j] += h;
      ym[j] -= h;
      JF.col(j) = (problem.EvaluateSplit(name, t, yp)->fast -
                   problem.EvaluateSplit(name, t, ym)->fast) / (2 * h);
    }
  }
  const Eigen::MatrixXd JS = J - JF;
  c.norm_slow = Norm2(JS);
  c.norm_fast = Norm2(JF);
  c.rate_slow = SpectralRadius(JS);
  c.rate_fast = SpectralRadius(JF);
  c.scale_ratio = c.rate_slow > 0 ? c.rate_fast / c.rate_slow
                                  : std::numeric_limits<double>::infinity();
  const double denom = c.norm_slow * c.norm_fast;
  c.commutator = denom > 0 ? Norm2(JS * JF - JF * JS) / denom : 0.0;
  return c;
}

}  // namespace quadmr
