#include "methods/sundials/linear_solver.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "core/errors.h"
#include "methods/sundials/flags.h"

namespace quadmr::sunwrap {

namespace {
constexpr int kKluOrderingAmd = 0;  // KLU's `ordering`: 0 AMD, 1 COLAMD, 2 user
}  // namespace

std::vector<std::string> LinearSolverNames() { return {"dense", "klu", "gmres"}; }

LinearSolverKind ParseLinearSolver(const std::string& field,
                                   const std::optional<std::string>& value) {
  if (!value || *value == "dense") return LinearSolverKind::kDense;
  if (*value == "klu") return LinearSolverKind::kKlu;
  if (*value == "gmres") return LinearSolverKind::kGmres;
  ThrowUnknownChoice(field, *value, LinearSolverNames());
}

const char* LinearSolverName(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::kKlu: return "klu";
    case LinearSolverKind::kGmres: return "gmres";
    case LinearSolverKind::kDense: break;
  }
  return "dense";
}

void RequireDenseWithinBudget(int n, double budget_bytes) {
  const double bytes = 8.0 * static_cast<double>(n) * static_cast<double>(n);
  if (bytes > budget_bytes)
    throw InputError(fmt::format(
        "integrator.linear_solver = dense: the {} x {} Jacobian needs {:.3g} bytes > "
        "limits.max_dense_jacobian = {:.3g}; use linear_solver = klu or gmres",
        n, n, bytes, budget_bytes));
}

// --- BlockJacobi -----------------------------------------------------------------------

BlockJacobi::BlockJacobi(const SparsityPattern& pattern, int block_size)
    : n_(pattern.n), b_(block_size) {
  if (b_ <= 0 || n_ % b_ != 0)
    throw std::logic_error(fmt::format("block size {} does not divide n = {}", b_, n_));
  const int blocks = n_ / b_;
  jblocks_.assign(static_cast<size_t>(blocks) * b_ * b_, 0.0);
  for (int j = 0; j < n_; ++j)
    for (int k = pattern.col_start[static_cast<size_t>(j)]; k < pattern.col_start[static_cast<size_t>(j) + 1]; ++k) {
      const int i = pattern.row_index[static_cast<size_t>(k)];
      if (i / b_ != j / b_) continue;  // off the diagonal blocks: not in P
      slot_.push_back(k);
      dest_.push_back((j / b_) * b_ * b_ + (j % b_) * b_ + (i % b_));
    }
  work_.setZero(b_, b_);
  lu_.assign(static_cast<size_t>(blocks), Eigen::PartialPivLU<Eigen::MatrixXd>(b_));
}

void BlockJacobi::Load(const double* values) {
  std::fill(jblocks_.begin(), jblocks_.end(), 0.0);
  for (size_t e = 0; e < slot_.size(); ++e) jblocks_[static_cast<size_t>(dest_[e])] = values[slot_[e]];
}

bool BlockJacobi::Factor(double gamma) {
  for (size_t k = 0; k < lu_.size(); ++k) {
    const Eigen::Map<const Eigen::MatrixXd> jk(jblocks_.data() + k * b_ * b_, b_, b_);
    work_ = -gamma * jk;
    work_.diagonal().array() += 1.0;  // P_k = I - gamma J_kk
    lu_[k].compute(work_);
    const auto u = lu_[k].matrixLU().diagonal().cwiseAbs();
    if (!u.allFinite() || u.minCoeff() == 0.0) return false;
  }
  return true;
}

void BlockJacobi::Solve(const double* r, double* z) const {
  for (size_t k = 0; k < lu_.size(); ++k) {
    const auto offset = static_cast<Eigen::Index>(k) * b_;
    Eigen::Map<Eigen::VectorXd> zk(z + offset, b_);
    zk = lu_[k].solve(Eigen::Map<const Eigen::VectorXd>(r + offset, b_));
  }
}

// --- NewtonLinearSystem ----------------------------------------------------------------

NewtonLinearSystem::NewtonLinearSystem(LinearSolverKind kind, SparsityPattern pattern,
                                       int block_size, N_Vector y, SUNContext ctx,
                                       double dense_budget_bytes)
    : kind_(kind), n_(pattern.n), pattern_(std::move(pattern)) {
  pattern_.Validate();
  values_.assign(static_cast<size_t>(pattern_.nnz()), 0.0);
  matrix_pattern_ = pattern_.WithDiagonal(&to_matrix_slot_);
  matrix_values_.assign(static_cast<size_t>(matrix_pattern_.nnz()), 0.0);
  switch (kind) {
    case LinearSolverKind::kDense:
      RequireDenseWithinBudget(n_, dense_budget_bytes);
      matrix_.reset(CheckCreated(SUNDenseMatrix(n_, n_, ctx), "SUNDenseMatrix"));
      solver_.reset(CheckCreated(SUNLinSol_Dense(y, matrix_.get(), ctx), "SUNLinSol_Dense"));
      return;
    case LinearSolverKind::kKlu:
      matrix_.reset(CheckCreated(SUNSparseMatrix(n_, n_, matrix_pattern_.nnz(), CSC_MAT, ctx),
                                 "SUNSparseMatrix"));
      solver_.reset(CheckCreated(SUNLinSol_KLU(y, matrix_.get(), ctx), "SUNLinSol_KLU"));
      // AMD (KLU's own default) on the pattern of A + A^T, not SUNDIALS' default COLAMD:
      // the Newton matrix is structurally near-symmetric (each vehicle's block and the
      // symmetric ring coupling), and on the swarm AMD leaves 159 non-zeros of L + U per
      // vehicle against COLAMD's 206, with refactor and solve about 2x cheaper at
      // N = 10,000 (issue 15; measured with klu_l_analyze on I - 0.01 J).
      CheckArkode(SUNLinSol_KLUSetOrdering(solver_.get(), kKluOrderingAmd), "SUNLinSol_KLUSetOrdering");
      return;
    case LinearSolverKind::kGmres:
      block_jacobi_.emplace(matrix_pattern_, block_size);
      // maxl = 0: SUNDIALS' default Krylov dimension (5).
      solver_.reset(CheckCreated(SUNLinSol_SPGMR(y, SUN_PREC_LEFT, 0, ctx), "SUNLinSol_SPGMR"));
      return;
  }
}

long NewtonLinearSystem::matrix_nnz() const {
  switch (kind_) {
    case LinearSolverKind::kDense: return static_cast<long>(n_) * n_;
    case LinearSolverKind::kKlu:
    case LinearSolverKind::kGmres: break;
  }
  return matrix_pattern_.nnz();
}

void NewtonLinearSystem::Commit() {
  std::fill(matrix_values_.begin(), matrix_values_.end(), 0.0);  // diagonal slots the model lacks
  for (size_t k = 0; k < values_.size(); ++k)
    matrix_values_[static_cast<size_t>(to_matrix_slot_[k])] = values_[k];
}

BlockJacobi& NewtonLinearSystem::LoadPreconditioner() {
  if (!block_jacobi_) throw std::logic_error("LoadPreconditioner: not a gmres linear system");
  block_jacobi_->Load(matrix_values_.data());
  return *block_jacobi_;
}

bool NewtonLinearSystem::Gather(const double* jac) {
  // Outside the pattern only round-off of an analytic cancellation may remain (the
  // closed-loop quadrotor's d(vz')/d(theta) is -5.6e-17, not 0); it is dropped.
  const auto size = static_cast<size_t>(n_) * static_cast<size_t>(n_);
  double largest = 0.0;
  for (size_t k = 0; k < size; ++k) largest = std::max(largest, std::abs(jac[k]));
  const double roundoff = 1e3 * std::numeric_limits<double>::epsilon() * largest;
  const SparsityPattern& p = matrix_pattern_;
  for (int j = 0; j < n_; ++j) {
    int k = p.col_start[static_cast<size_t>(j)];
    const int last = p.col_start[static_cast<size_t>(j) + 1];
    for (int i = 0; i < n_; ++i) {
      const double v = jac[static_cast<size_t>(i) + static_cast<size_t>(j) * static_cast<size_t>(n_)];
      if (k < last && p.row_index[static_cast<size_t>(k)] == i)
        matrix_values_[static_cast<size_t>(k++)] = v;
      else if (std::abs(v) > roundoff)
        return false;
    }
  }
  return true;
}

bool NewtonLinearSystem::Fill(const double* jac, SUNMatrix out) {
  if (kind_ == LinearSolverKind::kDense) {
    std::copy(jac, jac + static_cast<size_t>(n_) * static_cast<size_t>(n_), SUNDenseMatrix_Data(out));
    return true;
  }
  if (!Gather(jac)) return false;
  if (kind_ == LinearSolverKind::kKlu) FillFromValues(out);
  return true;
}

void NewtonLinearSystem::FillFromValues(SUNMatrix out) const {
  const SparsityPattern& p = matrix_pattern_;
  if (kind_ == LinearSolverKind::kDense) {
    double* data = SUNDenseMatrix_Data(out);
    std::fill(data, data + static_cast<size_t>(n_) * static_cast<size_t>(n_), 0.0);
    for (int j = 0; j < n_; ++j)
      for (int k = p.col_start[static_cast<size_t>(j)]; k < p.col_start[static_cast<size_t>(j) + 1]; ++k)
        data[static_cast<size_t>(p.row_index[static_cast<size_t>(k)]) +
             static_cast<size_t>(j) * static_cast<size_t>(n_)] = matrix_values_[static_cast<size_t>(k)];
    return;
  }
  if (kind_ != LinearSolverKind::kKlu) throw std::logic_error("FillFromValues: gmres has no matrix");
  const auto nnz = static_cast<sunindextype>(matrix_pattern_.nnz());
  if (SUNSparseMatrix_NNZ(out) < nnz)
    CheckArkode(SUNSparseMatrix_Reallocate(out, nnz), "SUNSparseMatrix_Reallocate");
  std::copy(matrix_pattern_.col_start.begin(), matrix_pattern_.col_start.end(),
            SUNSparseMatrix_IndexPointers(out));
  std::copy(matrix_pattern_.row_index.begin(), matrix_pattern_.row_index.end(),
            SUNSparseMatrix_IndexValues(out));
  std::copy(matrix_values_.begin(), matrix_values_.end(), SUNSparseMatrix_Data(out));
}

}  // namespace quadmr::sunwrap
