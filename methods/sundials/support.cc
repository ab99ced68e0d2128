#include "methods/sundials/support.h"

#include <algorithm>
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <cmath>
#include <cstdlib>
#include <cvode/cvode.h>
#include <fmt/format.h>
#include <limits>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "methods/integrate.h"
#include "core/errors.h"

namespace quadmr::sunwrap {

namespace {

// SUNDIALS' *GetReturnFlagName return a malloc'ed string the caller frees.
std::string TakeName(char* name) {
  if (name == nullptr) return "unknown flag";
  std::string s(name);
  std::free(name);
  return s;
}

constexpr const char* kPrefix = "ARKODE_";

// `name` as listed in `valid`, accepting it with or without the ARKODE_ prefix;
// empty when unknown.
std::string Canonical(const std::string& name, const std::vector<std::string>& valid) {
  for (const auto& candidate : {name, kPrefix + name})
    if (std::find(valid.begin(), valid.end(), candidate) != valid.end()) return candidate;
  return {};
}

// Canonical, or InputError naming `field` and listing the valid names.
std::string RequireKnown(const std::string& field, const std::string& name,
                         const std::vector<std::string>& valid) {
  std::string canonical = Canonical(name, valid);
  if (canonical.empty())
    throw InputError(UnknownChoiceMessage(field, name, valid) + "; the ARKODE_ prefix is optional");
  return canonical;
}

// Kutta's third-order method with its order-2 embedding, and the classic RK4, as
// ark_kpr_mri.c builds them (its "ERK-3-3" and "ERK-4-4").
ButcherTablePtr MakeKutta3() {
  realtype c[3] = {0.0, 0.5, 1.0};
  realtype A[9] = {0.0,  0.0, 0.0,  //
                   0.5,  0.0, 0.0,  //
                   -1.0, 2.0, 0.0};
  realtype b[3] = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  realtype d[3] = {0.0, 1.0, 0.0};
  return ButcherTablePtr(
      CheckCreated(ARKodeButcherTable_Create(3, 3, 2, c, A, b, d), "ARKodeButcherTable_Create"));
}
ButcherTablePtr MakeClassicRk4() {
  realtype c[4] = {0.0, 0.5, 0.5, 1.0};
  realtype A[16] = {0.0, 0.0, 0.0, 0.0,  //
                    0.5, 0.0, 0.0, 0.0,  //
                    0.0, 0.5, 0.0, 0.0,  //
                    0.0, 0.0, 1.0, 0.0};
  realtype b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  return ButcherTablePtr(CheckCreated(ARKodeButcherTable_Create(4, 4, 0, c, A, b, nullptr),
                                      "ARKodeButcherTable_Create"));
}

}  // namespace

std::string ArkodeFlagName(long flag) { return TakeName(ARKStepGetReturnFlagName(flag)); }
std::string CvodeFlagName(long flag) { return TakeName(CVodeGetReturnFlagName(flag)); }

std::string ArkodeFailure(const char* function, int flag) {
  return fmt::format("{} failed with flag {} ({})", function, flag, ArkodeFlagName(flag));
}
std::string CvodeFailure(const char* function, int flag) {
  return fmt::format("{} failed with flag {} ({})", function, flag, CvodeFlagName(flag));
}

void CheckArkode(int flag, const char* function) {
  if (flag < 0) throw SundialsError(ArkodeFailure(function, flag));
}
void CheckCvode(int flag, const char* function) {
  if (flag < 0) throw SundialsError(CvodeFailure(function, flag));
}

void FreeErkStep(void* mem) { ERKStepFree(&mem); }
void FreeArkStep(void* mem) { ARKStepFree(&mem); }
void FreeMriStep(void* mem) { MRIStepFree(&mem); }
void FreeCvode(void* mem) { CVodeFree(&mem); }

ContextPtr MakeContext() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr)
    throw SundialsError("SUNContext_Create failed");
  return ContextPtr(ctx);
}

VectorPtr MakeVector(int n, SUNContext ctx) {
  VectorPtr v(CheckCreated(N_VNew_Serial(n, ctx), "N_VNew_Serial"));
  N_VConst(0.0, v.get());
  return v;
}

void ErrorLog::Handler(int error_code, const char* module, const char* function, char* msg,
                       void* self) {
  // Warnings (positive codes, e.g. "t + h = t") are not failures; keep errors only.
  if (error_code >= 0) return;
  static_cast<ErrorLog*>(self)->last =
      fmt::format("[{} {}] {}", module ? module : "", function ? function : "", msg ? msg : "");
}

std::vector<std::string> ErkTableNames() {
  return {"rk3",
          "rk4",
          "ARKODE_HEUN_EULER_2_1_2",
          "ARKODE_BOGACKI_SHAMPINE_4_2_3",
          "ARKODE_ARK324L2SA_ERK_4_2_3",
          "ARKODE_ZONNEVELD_5_3_4",
          "ARKODE_ARK436L2SA_ERK_6_3_4",
          "ARKODE_SAYFY_ABURUB_6_3_4",
          "ARKODE_CASH_KARP_6_4_5",
          "ARKODE_FEHLBERG_6_4_5",
          "ARKODE_DORMAND_PRINCE_7_4_5",
          "ARKODE_ARK548L2SA_ERK_8_4_5",
          "ARKODE_VERNER_8_5_6",
          "ARKODE_FEHLBERG_13_7_8",
          "ARKODE_KNOTH_WOLKE_3_3",
          "ARKODE_ARK437L2SA_ERK_7_3_4",
          "ARKODE_ARK548L2SAb_ERK_8_4_5"};
}

std::string CanonicalErkTableName(const std::string& name) {
  const std::string c = Canonical(name, ErkTableNames());
  return c.empty() ? name : c;
}

ButcherTablePtr LoadErkTable(const std::string& field, const std::string& name) {
  const std::string canonical = RequireKnown(field, name, ErkTableNames());
  if (canonical == "rk3") return MakeKutta3();
  if (canonical == "rk4") return MakeClassicRk4();
  return ButcherTablePtr(CheckCreated(ARKodeButcherTable_LoadERKByName(canonical.c_str()),
                                      "ARKodeButcherTable_LoadERKByName"));
}

std::vector<std::string> MriCouplingNames() {
  return {"ARKODE_MIS_KW3",         "ARKODE_MRI_GARK_ERK33a",    "ARKODE_MRI_GARK_ERK45a",
          "ARKODE_MRI_GARK_IRK21a", "ARKODE_MRI_GARK_ESDIRK34a", "ARKODE_MRI_GARK_ESDIRK46a",
          "ARKODE_IMEX_MRI_GARK3a", "ARKODE_IMEX_MRI_GARK3b",    "ARKODE_IMEX_MRI_GARK4"};
}

std::string CanonicalMriCouplingName(const std::string& name) {
  const std::string c = Canonical(name, MriCouplingNames());
  return c.empty() ? name : c;
}

CouplingPtr LoadMriCoupling(const std::string& field, const std::string& name) {
  const std::string canonical = RequireKnown(field, name, MriCouplingNames());
  return CouplingPtr(CheckCreated(MRIStepCoupling_LoadTableByName(canonical.c_str()),
                                  "MRIStepCoupling_LoadTableByName"));
}

LinearSolverKind ParseLinearSolver(const std::string& field,
                                   const std::optional<std::string>& value) {
  if (!value || *value == "dense") return LinearSolverKind::kDense;
  if (*value == "klu") return LinearSolverKind::kKlu;
  ThrowUnknownChoice(field, *value, {"dense", "klu"});
}

const char* LinearSolverName(LinearSolverKind kind) {
  return kind == LinearSolverKind::kKlu ? "klu" : "dense";
}

NewtonLinearSystem::NewtonLinearSystem(
    LinearSolverKind kind, const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& pattern,
    N_Vector y, SUNContext ctx)
    : kind_(kind), n_(static_cast<int>(pattern.rows())) {
  if (kind == LinearSolverKind::kDense) {
    matrix_.reset(CheckCreated(SUNDenseMatrix(n_, n_, ctx), "SUNDenseMatrix"));
    solver_.reset(CheckCreated(SUNLinSol_Dense(y, matrix_.get(), ctx), "SUNLinSol_Dense"));
    return;
  }
  // CSC: the rows of column j in increasing order, diagonal always present.
  col_start_.push_back(0);
  in_pattern_.assign(static_cast<size_t>(n_) * n_, false);
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i)
      if (pattern(i, j) || i == j) {
        row_index_.push_back(i);
        in_pattern_[static_cast<size_t>(i + j * n_)] = true;
      }
    col_start_.push_back(static_cast<sunindextype>(row_index_.size()));
  }
  matrix_.reset(CheckCreated(
      SUNSparseMatrix(n_, n_, static_cast<sunindextype>(row_index_.size()), CSC_MAT, ctx),
      "SUNSparseMatrix"));
  solver_.reset(CheckCreated(SUNLinSol_KLU(y, matrix_.get(), ctx), "SUNLinSol_KLU"));
}

bool NewtonLinearSystem::Fill(const double* jac, SUNMatrix out) const {
  const auto size = static_cast<size_t>(n_) * n_;
  if (kind_ == LinearSolverKind::kDense) {
    std::copy(jac, jac + size, SUNDenseMatrix_Data(out));
    return true;
  }
  // Outside the pattern only round-off of an analytic cancellation may remain (the
  // closed-loop quadrotor's d(vz')/d(theta) is -5.6e-17, not 0); it is dropped.
  double largest = 0.0;
  for (size_t k = 0; k < size; ++k) largest = std::max(largest, std::abs(jac[k]));
  const double roundoff = 1e3 * std::numeric_limits<double>::epsilon() * largest;
  for (size_t k = 0; k < size; ++k)
    if (!in_pattern_[k] && std::abs(jac[k]) > roundoff) return false;
  const auto nnz = static_cast<sunindextype>(row_index_.size());
  if (SUNSparseMatrix_NNZ(out) < nnz)
    CheckArkode(SUNSparseMatrix_Reallocate(out, nnz), "SUNSparseMatrix_Reallocate");
  sunindextype* start = SUNSparseMatrix_IndexPointers(out);
  sunindextype* rows = SUNSparseMatrix_IndexValues(out);
  realtype* data = SUNSparseMatrix_Data(out);
  std::copy(col_start_.begin(), col_start_.end(), start);
  for (int j = 0; j < n_; ++j)
    for (sunindextype k = col_start_[j]; k < col_start_[j + 1]; ++k) {
      rows[k] = row_index_[static_cast<size_t>(k)];
      data[k] = jac[rows[k] + static_cast<sunindextype>(j) * n_];
    }
  return true;
}

// --- SundialsIntegrator --------------------------------------------------------------

template <int N>
SundialsIntegrator<N>::SundialsIntegrator(const OdeSystem<N>& system, const Partition& partition)
    : Integrator<N>(system, partition),
      ctx_(MakeContext()),
      y_(MakeVector(system.dim(), ctx_.get())) {
  for (State* v : {&y_work_, &f_full_, &f_slow_, &f_fast_, &rhs_failure_y_})
    v->setZero(this->dim());
  // jac_work_ is sized by the first Jacobian call: explicit methods never need the
  // dim x dim matrix (a swarm's would not fit in memory).
}

template <int N>
void SundialsIntegrator<N>::SetLinearSystem(LinearSolverKind kind) {
  linear_system_ = std::make_unique<NewtonLinearSystem>(
      kind, ImplicitJacobianPattern().template cast<bool>(), y_.get(), ctx_.get());
}

template <int N>
void SundialsIntegrator<N>::BeginRun(double t0, const State& y0) {
  run_t0_ = t0;
  AsEigen<N>(y_.get()) = y0;
  rhs_failure_.clear();
  error_log_.last.clear();
  counters_ = SundialsCounters{};
}

template <int N>
bool SundialsIntegrator<N>::OnStepGrid(double tout) {
  const std::optional<double> step = this->macro_step();
  if (!step || WholeNumber((tout - run_t0_) / *step) >= 1) return true;
  return this->Fail(this->t(), this->y(),
                    fmt::format("output time {} is not on the step grid t0 + n H (t0 = {}, H = {})",
                                tout, run_t0_, *step));
}

template <int N>
int SundialsIntegrator<N>::RecordFailure(double t, const State& y, std::string reason) {
  if (rhs_failure_.empty()) {  // the first failure is the cause; keep it
    rhs_failure_ = std::move(reason);
    rhs_failure_t_ = t;
    rhs_failure_y_ = y;
  }
  return -1;
}

template <int N>
int SundialsIntegrator<N>::Rhs(Group group, double t, N_Vector y, N_Vector ydot) {
  try {
    y_work_ = AsEigen<N>(y);
    const auto& f = this->rhs();
    State* out = &f_full_;
    switch (group) {
      case Group::kFull:
        f.Full(t, y_work_, f_full_);
        break;
      case Group::kSlow:
        f.Slow(t, y_work_, f_slow_);
        out = &f_slow_;
        break;
      case Group::kFast:
        f.Fast(t, y_work_, f_fast_);
        out = &f_fast_;
        break;
    }
    if (!out->allFinite())
      return RecordFailure(t, y_work_, fmt::format("non-finite right-hand side at t = {}", t));
    AsEigen<N>(ydot) = *out;
    return 0;
  } catch (const std::exception& e) {  // never unwind through SUNDIALS' C frames
    return RecordFailure(t, y_work_,
                         fmt::format("right-hand side threw at t = {}: {}", t, e.what()));
  }
}

template <int N>
int SundialsIntegrator<N>::JacobianCallback(realtype t, N_Vector y, N_Vector, SUNMatrix jac,
                                            void* self_data, N_Vector, N_Vector, N_Vector) {
  auto* self = static_cast<SundialsIntegrator*>(self_data);
  try {
    self->y_work_ = AsEigen<N>(y);
    const int n = self->dim();
    if (self->jac_work_.rows() != n) self->jac_work_.setZero(n, n);
    self->ImplicitJacobian(t, self->y_work_, self->jac_work_);
    if (!self->jac_work_.allFinite())
      return self->RecordFailure(t, self->y_work_, fmt::format("non-finite Jacobian at t = {}", t));
    if (!self->linear_system_->Fill(self->jac_work_.data(), jac))
      return self->RecordFailure(
          t, self->y_work_,
          fmt::format("the Jacobian at t = {} has a non-zero outside the model's "
                      "JacobianPattern",
                      t));
    return 0;
  } catch (const std::exception& e) {
    return self->RecordFailure(t, self->y_work_,
                               fmt::format("Jacobian threw at t = {}: {}", t, e.what()));
  }
}

template <int N>
bool SundialsIntegrator<N>::Finish(int flag, const char* function, double t_reached, double tout) {
  counters_ = ReadCounters();
  RunStats& s = this->mutable_stats();
  s.steps_slow = counters_.steps;
  s.steps_fast = has_inner_stepper_ ? counters_.inner_steps : counters_.steps;
  // Both Newton levels (MRIStep's slow one and a DIRK inner stepper's) count.
  s.linear_setups = counters_.linear_setups + counters_.inner_linear_setups;
  // A direct solver does one linear solve per Newton iteration.
  s.linear_solves = counters_.nonlinear_iterations + counters_.inner_nonlinear_iterations;
  s.error_test_failures = counters_.error_test_fails;
  s.convergence_failures = counters_.nonlinear_conv_fails + counters_.inner_nonlinear_conv_fails;

  const State y = AsEigen<N>(y_.get());
  if (flag < 0) {
    std::string reason = fmt::format("{} failed with flag {} ({})", function, flag, FlagName(flag));
    if (!error_log_.last.empty()) reason += ": " + error_log_.last;
    if (!rhs_failure_.empty())
      return this->Fail(rhs_failure_t_, rhs_failure_y_, rhs_failure_ + "; " + reason);
    return this->Fail(t_reached, y, reason);
  }
  std::string bad = this->system().CheckState(tout, y);
  if (!bad.empty()) return this->Fail(tout, y, std::move(bad));
  this->set_point(tout, y);
  return true;
}

template class SundialsIntegrator<2>;
template class SundialsIntegrator<12>;
template class SundialsIntegrator<kDynamic>;

}  // namespace quadmr::sunwrap
