#pragma once
// The linear solvers of the Newton iterations of the implicit SUNDIALS integrators
// (cvode, arkode-mri's implicit slow couplings), `linear_solver` =
//   dense  SUNDenseMatrix + SUNLinSol_Dense (LU with partial pivoting): n^2 doubles,
//          refused above a memory budget (limits.max_dense_jacobian, default 2 GiB)
//          with a message naming the matrix size;
//   klu    SUNSparseMatrix in CSC form whose structure is the model's sparsity pattern
//          plus the diagonal (the iteration matrix is I - gamma J), + SUNLinSol_KLU.
//          The structure never changes, so KLU's symbolic analysis (klu_analyze) runs
//          once, at the first set-up; later set-ups refactor numerically (klu_refactor);
//   gmres  SUNLinSol_SPGMR, matrix-free (SUNDIALS' difference-quotient J v, one RHS
//          call per product), left-preconditioned by block Jacobi: the diagonal blocks
//          of size b = OdeSystem::jacobian_block_size() (one vehicle of a swarm; the
//          whole matrix for a small model) of P = I - gamma J, LU-factored with Eigen.
//
// The Jacobian reaches this class as values in the slots of a SparsityPattern (a model
// with a sparse Jacobian writes them itself, at any dimension) or, for a small model,
// as a dense column-major matrix that is gathered into the slots.

#include <Eigen/LU>
#include <optional>
#include <string>
#include <vector>

#include "core/ode_system.h"
#include "methods/sundials/holders.h"

namespace quadmr::sunwrap {

enum class LinearSolverKind { kDense, kKlu, kGmres };
std::vector<std::string> LinearSolverNames();  // dense, klu, gmres
// "dense" (default), "klu" or "gmres"; anything else throws InputError naming `field`
// and listing the valid names.
LinearSolverKind ParseLinearSolver(const std::string& field,
                                   const std::optional<std::string>& value);
const char* LinearSolverName(LinearSolverKind kind);

inline constexpr double kDefaultDenseBudgetBytes = 2.0 * 1024 * 1024 * 1024;
// InputError when the n x n dense Jacobian (8 n^2 bytes) passes the budget:
// "linear_solver = dense: the 120000 x 120000 Jacobian needs 1.15e+11 bytes > ...".
void RequireDenseWithinBudget(int n, double budget_bytes);

// Block-Jacobi preconditioner: the diagonal blocks of J (block size b divides n) from
// the values of a sparsity pattern, P_k = I - gamma J_kk factored by LU, z = P^-1 r.
class BlockJacobi {
 public:
  BlockJacobi(const SparsityPattern& pattern, int block_size);
  int block_size() const { return b_; }
  int blocks() const { return static_cast<int>(lu_.size()); }
  // Copies the diagonal blocks of J out of `values` (slot order of the pattern).
  void Load(const double* values);
  // Factors P_k = I - gamma J_kk; false when a block is singular to working precision.
  [[nodiscard]] bool Factor(double gamma);
  // z = P^-1 r block by block (r and z of length n; they may alias).
  void Solve(const double* r, double* z) const;

 private:
  int n_, b_;
  std::vector<int> slot_, dest_;   // value slot -> offset in jblocks_
  std::vector<double> jblocks_;    // the blocks J_kk, column-major, one after another
  Eigen::MatrixXd work_;
  std::vector<Eigen::PartialPivLU<Eigen::MatrixXd>> lu_;
};

class NewtonLinearSystem {
 public:
  // `pattern`: the structure of the Jacobian the integrator hands over; `block_size`
  // for gmres' preconditioner.  Throws InputError (dense past `dense_budget_bytes`).
  NewtonLinearSystem(LinearSolverKind kind, SparsityPattern pattern, int block_size, N_Vector y,
                     SUNContext ctx, double dense_budget_bytes = kDefaultDenseBudgetBytes);
  LinearSolverKind kind() const { return kind_; }
  bool matrix_free() const { return kind_ == LinearSolverKind::kGmres; }
  SUNMatrix matrix() const { return matrix_.get(); }  // nullptr for gmres
  SUNLinearSolver solver() const { return solver_.get(); }
  const SparsityPattern& pattern() const { return pattern_; }
  // The slots a sparse model writes its Jacobian into (pattern().nnz() of them);
  // Commit() then takes them over.
  double* values() { return values_.data(); }
  void Commit();
  // Structural non-zeros of the matrix SUNDIALS factors (dense: n^2; klu and the
  // preconditioner's source: pattern + diagonal).
  long matrix_nnz() const;

  // Small models: the dense column-major Jacobian into `out` (dense: copied as it is;
  // klu: gathered into the slots of pattern + diagonal; gmres, out = nullptr: gathered
  // for the preconditioner).  False when the Jacobian has an entry outside pattern +
  // diagonal larger than round-off (a wrong JacobianPattern would otherwise make KLU
  // solve a silently truncated matrix).
  [[nodiscard]] bool Fill(const double* jacobian_col_major, SUNMatrix out);
  // The committed values into `out`.  SUNDIALS zeroes the matrix, structure included,
  // before each Jacobian call, so the structure is written every time.
  void FillFromValues(SUNMatrix out) const;
  // The preconditioner (gmres), loaded with the committed values.
  BlockJacobi& LoadPreconditioner();

 private:
  [[nodiscard]] bool Gather(const double* jac);

  LinearSolverKind kind_;
  int n_;
  SparsityPattern pattern_;     // of the Jacobian handed over
  std::vector<double> values_;  // its values, slot by slot
  SparsityPattern matrix_pattern_;     // pattern_ + diagonal
  std::vector<int> to_matrix_slot_;    // slot of pattern_ -> slot of matrix_pattern_
  std::vector<double> matrix_values_;  // the Jacobian in the slots of matrix_pattern_
  std::optional<BlockJacobi> block_jacobi_;
  MatrixPtr matrix_;
  LinearSolverPtr solver_;
};

}  // namespace quadmr::sunwrap
