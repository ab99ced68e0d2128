#include "analysis/stability_function.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>

#include "methods/mri_adaptive_tables.h"

namespace quadmr {

namespace {

SingleRateMethod FromInnerTable(const std::string& integrator, const std::string& table) {
  const InnerRkTable* t = FindInnerRkTable(table);
  if (!t) throw std::logic_error("SingleRateMethods: no table " + table);
  SingleRateMethod m{integrator, table, integrator + ":" + table,
                     Eigen::MatrixXd::Zero(t->stages, t->stages), Eigen::VectorXd(t->stages),
                     t->implicit};
  for (int i = 0; i < t->stages; ++i) {
    m.b[i] = t->b[static_cast<size_t>(i)];
    for (int j = 0; j <= i; ++j) m.A(i, j) = t->A[static_cast<size_t>(i)][static_cast<size_t>(j)];
  }
  return m;
}

SingleRateMethod Fixed(const std::string& name, Eigen::MatrixXd A, Eigen::VectorXd b) {
  return {name, "", name, std::move(A), std::move(b), false};
}

}  // namespace

const std::vector<SingleRateMethod>& SingleRateMethods() {
  static const std::vector<SingleRateMethod> methods = [] {
    std::vector<SingleRateMethod> v;
    v.push_back(Fixed("euler", Eigen::MatrixXd::Zero(1, 1), Eigen::VectorXd::Ones(1)));
    Eigen::MatrixXd heun = Eigen::MatrixXd::Zero(2, 2);  // methods/heun.h
    heun(1, 0) = 1.0;
    v.push_back(Fixed("heun", heun, Eigen::Vector2d(0.5, 0.5)));
    SingleRateMethod rk4 = FromInnerTable("rk4", "rk4");  // the classic tableau (methods/rk4.h)
    rk4.table.clear();
    rk4.label = "rk4";
    v.push_back(rk4);
    for (const char* table : {"bs32", "dp54"}) v.push_back(FromInnerTable("erk-adaptive", table));
    for (const char* table : {"esdirk32", "esdirk43"}) v.push_back(FromInnerTable("esdirk", table));
    return v;
  }();
  return methods;
}

std::complex<double> StabilityFunction(const SingleRateMethod& method, std::complex<double> z) {
  const Eigen::Index s = method.b.size();
  std::vector<std::complex<double>> k(static_cast<size_t>(s));
  std::complex<double> sum = 0.0;
  for (Eigen::Index i = 0; i < s; ++i) {
    std::complex<double> rhs = 1.0;
    for (Eigen::Index j = 0; j < i; ++j) rhs += z * method.A(i, j) * k[static_cast<size_t>(j)];
    k[static_cast<size_t>(i)] = rhs / (1.0 - z * method.A(i, i));
    sum += method.b[i] * k[static_cast<size_t>(i)];
  }
  return 1.0 + z * sum;
}

double SingleRateSpectralRadius(const SingleRateMethod& method, const Eigen::VectorXcd& eigenvalues,
                                double h) {
  double rho = 0.0;
  for (const auto& lambda : eigenvalues) rho = std::max(rho, std::abs(StabilityFunction(method, h * lambda)));
  return rho;
}

Eigen::VectorXcd JacobianEigenvalues(const Eigen::MatrixXd& J) {
  if (J == J.transpose()) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(J, Eigen::EigenvaluesOnly);
    if (solver.info() != Eigen::Success)
      throw std::runtime_error("eigenvalue computation of the Jacobian did not converge");
    return solver.eigenvalues().cast<std::complex<double>>();
  }
  Eigen::EigenSolver<Eigen::MatrixXd> solver(J, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("eigenvalue computation of the Jacobian did not converge");
  return solver.eigenvalues();
}

LinearisationGrowth GrowthOf(const Eigen::VectorXcd& eigenvalues) {
  LinearisationGrowth g;
  if (eigenvalues.size() == 0) return g;
  g.max_real = eigenvalues.real().maxCoeff();
  g.unstable = g.max_real > kUnstableFloor * eigenvalues.cwiseAbs().maxCoeff();
  return g;
}

}  // namespace quadmr
