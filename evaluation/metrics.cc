#include "evaluation/metrics.h"

#include <fmt/format.h>
#include <stdexcept>

namespace quadmr {

namespace {
void RequireSameShape(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  if (y.rows() != y_ref.rows() || y.cols() != y_ref.cols())
    throw std::logic_error(fmt::format("trajectory {}x{} against reference {}x{}", y.rows(),
                                       y.cols(), y_ref.rows(), y_ref.cols()));
}
}  // namespace

double MaxPositionRelativeError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  RequireSameShape(y, y_ref);
  const auto s = y.leftCols(3), s_ref = y_ref.leftCols(3);
  const double num = (s - s_ref).rowwise().norm().maxCoeff();
  const double den = s_ref.rowwise().norm().maxCoeff();
  return num / den;
}

double GlobalStateError(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  RequireSameShape(y, y_ref);
  const Eigen::RowVectorXd scale = y_ref.cwiseAbs().colwise().maxCoeff().array() + 1e-3;
  return ((y - y_ref).array().rowwise() / scale.array()).abs().maxCoeff();
}

Eigen::VectorXd NormalisedMae(const Eigen::MatrixXd& y, const Eigen::MatrixXd& y_ref) {
  RequireSameShape(y, y_ref);
  Eigen::VectorXd mae(y.cols());
  for (Eigen::Index i = 0; i < y.cols(); ++i) {
    const double lo = y_ref.col(i).minCoeff(), hi = y_ref.col(i).maxCoeff();
    const double range = hi - lo > 0 ? hi - lo : 1.0;
    mae[i] = ((y.col(i) - y_ref.col(i)).array().abs() / range).mean();
  }
  return mae;
}

}  // namespace quadmr
