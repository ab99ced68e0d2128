// Sparse Newton on additive splits (issue 36 items 1 and 6): a split that declares its
// dfF/dy as a CSC pattern + values runs implicit arkode-mri (DIRK inner table, implicit
// slow coupling, both) and arkode-imex through KLU on a model with a sparse Jacobian,
// on the same trajectory as the dense split of the same model to 1e-10; and AddModel
// refuses a split name the system lacks and a sparse pattern that misses a non-zero or
// has the wrong size, in one line each.
//
// The model: a 1-D brusselator as ark_brusselator1D_imexmri.c (without advection),
// states interleaved (u_0, v_0, u_1, v_1, ...) on M interior points, dx = 1 / (M + 1),
// Dirichlet values u = a, v = b / a at both ends:
//   u_i' = d (u_{i-1} - 2 u_i + u_{i+1}) / dx^2 + a - (b + 1) u_i + u_i^2 v_i
//   v_i' = d (v_{i-1} - 2 v_i + v_{i+1}) / dx^2 + b u_i - u_i^2 v_i
// split as the example: fS = the diffusion, fF = the reaction (2 x 2 blocks).

#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/additive_split.h"
#include "core/errors.h"
#include "simulation/additive_splits.h"
#include "methods/sundials/arkode_imex.h"
#include "methods/sundials/arkode_mri.h"
#include "simulation/config.h"
#include "simulation/indexed_names.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace quadmr {
namespace {

constexpr int kPoints = 40;
constexpr double kA = 1.0, kB = 3.0, kD = 0.01;

// What the test's model gets wrong on purpose (registration tests).
enum class Fault { kNone, kPatternMissesCoupling, kPatternTooSmall, kFastPatternMissesCoupling };

class Brusselator1D final : public OdeSystem<kDynamic> {
 public:
  Brusselator1D(bool sparse, Fault fault = Fault::kNone)
      : sparse_(sparse), fault_(fault), c_(kD * (kPoints + 1.0) * (kPoints + 1.0)) {
    using Fn = FunctionSplit<kDynamic>::Fn;
    const Fn slow = [this](double, const State& y, State& f) { Diffusion(y, f); };
    const Fn fast = [this](double, const State& y, State& f) { Reaction(y, f); };
    dense_split_ = std::make_unique<FunctionSplit<kDynamic>>(
        "reaction-dense", "fF = the reaction, dfF/dy dense", slow, fast,
        [this](double, const State& y, Jacobian& j) { ReactionJacobianDense(y, j); });
    sparse_split_ = std::make_unique<FunctionSplit<kDynamic>>(
        "reaction", "fF = the reaction, dfF/dy sparse (2 x 2 blocks)", slow, fast);
    sparse_split_->SetSparseFastJacobian(ReactionPattern(), [this](double, const State& y, double* v) {
      ReactionValues(y, v);
    });
  }
  int dim() const override { return 2 * kPoints; }
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    State d(dim()), r(dim());
    Diffusion(y, d);
    Reaction(y, r);
    for (int i = 0; i < dim(); ++i)
      if (which.has(i)) dydt[i] = d[i] + r[i];
  }
  void EvaluateJacobian(double, const State& y, Jacobian& jac) const override {
    ReactionJacobianDense(y, jac);
    for (int i = 0; i < dim(); ++i) {
      jac(i, i) -= 2 * c_;
      if (i >= 2) jac(i, i - 2) += c_;
      if (i + 2 < dim()) jac(i, i + 2) += c_;
    }
  }
  bool has_sparse_jacobian() const override { return sparse_; }
  // Column j (point p = j / 2): its species' neighbours j -/+ 2, and rows 2p, 2p + 1.
  SparsityPattern JacobianSparsity() const override {
    SparsityPattern s;
    s.n = fault_ == Fault::kPatternTooSmall ? dim() - 1 : dim();
    for (int j = 0; j < s.n; ++j) {
      const int p = j / 2;
      for (int i : {j - 2, 2 * p, 2 * p + 1, j + 2})
        if (i >= 0 && i < s.n && !(fault_ == Fault::kPatternMissesCoupling && j == 0 && i == 1))
          s.row_index.push_back(i);
      s.col_start.push_back(s.nnz());
    }
    return s;
  }
  // EvaluateJacobianValues: OdeSystem's default (the dense df/dy gathered into the slots).
  std::vector<const AdditiveSplit<kDynamic>*> additive_splits() const override {
    return {sparse_split_.get(), dense_split_.get()};
  }
  static State Initial() {
    State y(2 * kPoints);
    for (int p = 0; p < kPoints; ++p) {
      const double x = (p + 1.0) / (kPoints + 1.0);
      y[2 * p] = kA + 0.5 * std::sin(std::numbers::pi * x);
      y[2 * p + 1] = kB / kA + 0.5 * std::sin(2 * std::numbers::pi * x);
    }
    return y;
  }
  // The reaction's entries at y (for the expected messages).
  static double DvDu(const State& y, int p) { return kB - 2 * y[2 * p] * y[2 * p + 1]; }

 private:
  void Diffusion(const State& y, State& f) const {
    for (int i = 0; i < dim(); ++i) {
      const double boundary = i % 2 == 0 ? kA : kB / kA;
      const double left = i >= 2 ? y[i - 2] : boundary, right = i + 2 < dim() ? y[i + 2] : boundary;
      f[i] = c_ * (left - 2 * y[i] + right);
    }
  }
  static void Reaction(const State& y, State& f) {
    for (int p = 0; p < kPoints; ++p) {
      const double u = y[2 * p], v = y[2 * p + 1];
      f[2 * p] = kA - (kB + 1) * u + u * u * v;
      f[2 * p + 1] = kB * u - u * u * v;
    }
  }
  // The 2 x 2 blocks [du/du du/dv; dv/du dv/dv], column-major per point.
  static void Block(const State& y, int p, double out[4]) {
    const double u = y[2 * p], v = y[2 * p + 1];
    out[0] = -(kB + 1) + 2 * u * v;  // (2p, 2p)
    out[1] = kB - 2 * u * v;         // (2p + 1, 2p)
    out[2] = u * u;                  // (2p, 2p + 1)
    out[3] = -u * u;                 // (2p + 1, 2p + 1)
  }
  void ReactionJacobianDense(const State& y, Jacobian& j) const {
    j.setZero(dim(), dim());
    for (int p = 0; p < kPoints; ++p) {
      double b[4];
      Block(y, p, b);
      j(2 * p, 2 * p) = b[0];
      j(2 * p + 1, 2 * p) = b[1];
      j(2 * p, 2 * p + 1) = b[2];
      j(2 * p + 1, 2 * p + 1) = b[3];
    }
  }
  SparsityPattern ReactionPattern() const {
    SparsityPattern s;
    s.n = dim();
    for (int j = 0; j < dim(); ++j) {
      const int p = j / 2;
      for (int i : {2 * p, 2 * p + 1})
        if (!(fault_ == Fault::kFastPatternMissesCoupling && j == 2 && i == 3)) s.row_index.push_back(i);
      s.col_start.push_back(s.nnz());
    }
    return s;
  }
  void ReactionValues(const State& y, double* v) const {
    int k = 0;
    for (int p = 0; p < kPoints; ++p) {
      double b[4];
      Block(y, p, b);
      v[k++] = b[0];
      if (!(fault_ == Fault::kFastPatternMissesCoupling && p == 1)) v[k++] = b[1];
      v[k++] = b[2];
      v[k++] = b[3];
    }
  }

  bool sparse_;
  Fault fault_;
  double c_;
  std::unique_ptr<FunctionSplit<kDynamic>> dense_split_, sparse_split_;
};

ModelInfo Brusselator1DModel(const std::string& name, bool sparse, Fault fault = Fault::kNone,
                             std::vector<std::pair<std::string, std::string>> splits = {
                                 {"reaction", "fF = the reaction (sparse dfF/dy)"},
                                 {"reaction-dense", "fF = the reaction (dense dfF/dy)"}}) {
  ModelInfo m;
  m.name = name;
  m.description = "1-D brusselator, diffusion slow, reaction fast";
  for (int p = 0; p < kPoints; ++p) {
    m.state_names.push_back(fmt::format("u{}", p));
    m.state_names.push_back(fmt::format("v{}", p));
  }
  m.capabilities.sparse_jacobian = sparse;
  m.splits = std::move(splits);
  m.partitions = {{"none", {}}};
  m.default_partition = "none";
  m.scenarios = {{.name = "bump", .description = "from a bump", .t_final = 1.0, .output_dt = 0.1}};
  m.default_scenario = "bump";
  m.default_initial = [](const ProblemSpec&) -> Eigen::VectorXd { return Brusselator1D::Initial(); };
  m.build = [sparse, fault](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    return std::make_unique<TypedProblem<kDynamic>>(s, std::make_shared<Brusselator1D>(sparse, fault));
  };
  return m;
}

std::string RegistrationError(ModelInfo info) {
  Registry registry = Registry::BuiltIn();
  try {
    registry.AddModel(std::move(info));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

IntegratorOptions Mri(const std::string& coupling, const std::string& inner, const std::string& solver) {
  IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = coupling;
  o.inner_table = inner;
  o.H = 0.01;
  o.m = 5;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.linear_solver = solver;
  return o;
}

struct Outcome {
  Eigen::VectorXd y;
  bool ok = false;
  std::string reason;
  long slow_nnz = -1, inner_nnz = -1;
  sunwrap::LinearSolverKind slow_kind = sunwrap::LinearSolverKind::kDense;
  sunwrap::LinearSolverKind inner_kind = sunwrap::LinearSolverKind::kDense;
  long inner_newton = 0, slow_newton = 0;
};

// arkode-mri on split `split` of a model (sparse or not) over [0, 0.2].
Outcome RunMri(bool sparse_model, const std::string& split, const IntegratorOptions& o) {
  const Brusselator1D system(sparse_model);
  const Partition partition = AdditiveSplitPartition(split, system.dim());
  sunwrap::ArkodeMri<kDynamic> mri(system, partition, sunwrap::ParseArkodeMri(o));
  mri.Reset(0.0, Brusselator1D::Initial());
  Outcome out;
  out.ok = mri.AdvanceTo(0.2);
  out.reason = mri.status().reason;
  out.y = mri.y();
  if (const auto* ls = mri.linear_system()) {
    out.slow_nnz = ls->matrix_nnz();
    out.slow_kind = ls->kind();
  }
  if (const auto* ls = mri.inner_linear_system()) {
    out.inner_nnz = ls->matrix_nnz();
    out.inner_kind = ls->kind();
  }
  out.inner_newton = mri.sundials_counters().inner_nonlinear_iterations;
  out.slow_newton = mri.sundials_counters().nonlinear_iterations;
  return out;
}

constexpr int kDim = 2 * kPoints;
// The reaction's 2 x 2 blocks: 4 per point (the diagonal is in them).
constexpr long kReactionNnz = 4L * kPoints;
// df/dy: the blocks and the two off-diagonals of each species (2 per state, less 4 at
// the ends), which is also the union with the blocks (dfS/dy = df/dy - dfF/dy).
constexpr long kModelNnz = kReactionNnz + 2L * kDim - 4;

// A DIRK inner table (solve type 0's shape: MIS_KW3 with an implicit fast method):
// Newton on the split's sparse dfF/dy through KLU, the trajectory of the dense split on
// the dense model to 1e-10.
TEST(SparseSplitNewton, DirkInnerTableThroughKluMatchesTheDenseSplit) {
  const Outcome klu = RunMri(true, "reaction", Mri("MIS_KW3", "ARKODE_ESDIRK324L2SA_4_2_3", "klu"));
  const Outcome dense = RunMri(false, "reaction-dense", Mri("MIS_KW3", "ARKODE_ESDIRK324L2SA_4_2_3", "dense"));
  ASSERT_TRUE(klu.ok) << klu.reason;
  ASSERT_TRUE(dense.ok) << dense.reason;
  EXPECT_EQ(klu.inner_kind, sunwrap::LinearSolverKind::kKlu);
  EXPECT_EQ(klu.inner_nnz, kReactionNnz);  // KLU factors the 2 x 2 blocks, not 80 x 80
  EXPECT_EQ(dense.inner_nnz, long{kDim} * kDim);
  EXPECT_GT(klu.inner_newton, 0);
  EXPECT_EQ(klu.inner_newton, dense.inner_newton);
  EXPECT_LT((klu.y - dense.y).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_GT((klu.y - Brusselator1D::Initial()).cwiseAbs().maxCoeff(), 0.01);  // it moved
}

// An implicit slow coupling with an explicit inner table (solve type 3 without its
// implicit fast level): dfS/dy = df/dy - dfF/dy on the union pattern, through KLU.
TEST(SparseSplitNewton, ImplicitSlowCouplingThroughKluMatchesTheDenseSplit) {
  const Outcome klu = RunMri(true, "reaction", Mri("MRI_GARK_ESDIRK34a", "rk3", "klu"));
  const Outcome dense = RunMri(false, "reaction-dense", Mri("MRI_GARK_ESDIRK34a", "rk3", "dense"));
  ASSERT_TRUE(klu.ok) << klu.reason;
  ASSERT_TRUE(dense.ok) << dense.reason;
  EXPECT_EQ(klu.slow_kind, sunwrap::LinearSolverKind::kKlu);
  EXPECT_EQ(klu.slow_nnz, kModelNnz);
  EXPECT_EQ(dense.slow_nnz, long{kDim} * kDim);
  EXPECT_GT(klu.slow_newton, 0);
  EXPECT_EQ(klu.slow_newton, dense.slow_newton);
  EXPECT_LT((klu.y - dense.y).cwiseAbs().maxCoeff(), 1e-10);
}

// Both levels implicit (solve type 3: MRI_GARK_ESDIRK34a over an ESDIRK fast method),
// and gmres with block Jacobi on the slow level.
TEST(SparseSplitNewton, BothLevelsImplicitMatchTheDenseSplit) {
  const Outcome dense = RunMri(false, "reaction-dense",
                               Mri("MRI_GARK_ESDIRK34a", "ARKODE_ESDIRK324L2SA_4_2_3", "dense"));
  const Outcome klu = RunMri(true, "reaction", Mri("MRI_GARK_ESDIRK34a", "ARKODE_ESDIRK324L2SA_4_2_3", "klu"));
  ASSERT_TRUE(dense.ok) << dense.reason;
  ASSERT_TRUE(klu.ok) << klu.reason;
  EXPECT_EQ(klu.slow_nnz, kModelNnz);
  EXPECT_EQ(klu.inner_nnz, kReactionNnz);
  EXPECT_LT((klu.y - dense.y).cwiseAbs().maxCoeff(), 1e-10);
  const Outcome gmres = RunMri(true, "reaction", Mri("MRI_GARK_ESDIRK34a", "rk3", "gmres"));
  ASSERT_TRUE(gmres.ok) << gmres.reason;
  EXPECT_EQ(gmres.slow_kind, sunwrap::LinearSolverKind::kGmres);
  // gmres solves only to its linear tolerance: the Newton tolerance's order.
  const Outcome dense3 = RunMri(false, "reaction-dense", Mri("MRI_GARK_ESDIRK34a", "rk3", "dense"));
  EXPECT_LT((gmres.y - dense3.y).cwiseAbs().maxCoeff(), 1e-7);
}

// arkode-imex on the sparse split: fI = fF through KLU on its 2 x 2 blocks.
TEST(SparseSplitNewton, ArkodeImexThroughKluMatchesTheDenseSplit) {
  auto run = [](bool sparse_model, const std::string& split, const std::string& solver) {
    const Brusselator1D system(sparse_model);
    IntegratorOptions o;
    o.name = "arkode-imex";
    o.rtol = 1e-9;
    o.atol = 1e-11;
    o.linear_solver = solver;
    sunwrap::ArkodeImex<kDynamic> imex(system, AdditiveSplitPartition(split, system.dim()),
                                       sunwrap::ParseArkodeImex(o));
    imex.Reset(0.0, Brusselator1D::Initial());
    EXPECT_TRUE(imex.AdvanceTo(0.2)) << imex.status().reason;
    return std::make_pair(Eigen::VectorXd(imex.y()), imex.linear_system()->matrix_nnz());
  };
  const auto [y_klu, nnz_klu] = run(true, "reaction", "klu");
  const auto [y_dense, nnz_dense] = run(false, "reaction-dense", "dense");
  EXPECT_EQ(nnz_klu, kReactionNnz);
  EXPECT_EQ(nnz_dense, long{kDim} * kDim);
  EXPECT_LT((y_klu - y_dense).cwiseAbs().maxCoeff(), 1e-10);
}

// A model with a sparse Jacobian took no implicit method on a split before; now only a
// split that cannot give dfS/dy is refused for an implicit coupling, in one line: the
// dense split of the sparse model (df/dy comes as sparse values, dfF/dy as n x n).
TEST(SparseSplitNewton, TheDenseSplitOfASparseModelIsRefusedForAnImplicitCouplingInOneLine) {
  try {
    RunMri(true, "reaction-dense", Mri("MRI_GARK_ESDIRK34a", "rk3", "klu"));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "integrator.coupling: ARKODE_MRI_GARK_ESDIRK34a is implicit and needs the Jacobian of "
              "the split's slow function; partition 'split:reaction-dense' belongs to a model with a "
              "sparse Jacobian and supplies no sparse dfF/dy or dfS/dy (take an explicit coupling and "
              "inner table)");
  }
}

// The split's sparse dfF/dy is checked with the split (values and pattern against
// central differences).
TEST(SparseSplitCheck, CheckAdditiveSplitsFindsNothingOnTheSparseSplit) {
  Registry registry = Registry::BuiltIn();
  registry.AddModel(Brusselator1DModel("bruss1d", true));
  EXPECT_TRUE(CheckAdditiveSplits(registry, "bruss1d").empty());
}

// --- Registration checks (issue 36 item 6) ----------------------------------------------

TEST(SparseRegistration, ACorrectSparseModelWithSplitsIsAccepted) {
  EXPECT_EQ(RegistrationError(Brusselator1DModel("bruss1d", true)), "(accepted)");
  EXPECT_EQ(RegistrationError(Brusselator1DModel("bruss1d-dense", false)), "(accepted)");
}

TEST(SparseRegistration, ASplitNameTheSystemLacksIsRefused) {
  EXPECT_EQ(RegistrationError(Brusselator1DModel(
                "bruss1d", true, Fault::kNone,
                {{"reaction", ""}, {"reaction-dense", ""}, {"diffusion", ""}})),
            "models.bruss1d.splits: 'diffusion' is not an additive split of the built system (its "
            "additive_splits(): reaction, reaction-dense)");
  EXPECT_EQ(RegistrationError(Brusselator1DModel("bruss1d", true, Fault::kNone, {{"reaction", ""}})),
            "models.bruss1d.splits: the built system's additive split 'reaction-dense' is not listed "
            "(list every name of its additive_splits(): reaction, reaction-dense)");
}

TEST(SparseRegistration, APatternMissingANonZeroIsRefused) {
  const Eigen::VectorXd y0 = Brusselator1D::Initial();
  // d v_0' / d u_0 = b - 2 u_0 v_0, outside the declared pattern.
  EXPECT_EQ(RegistrationError(Brusselator1DModel("bruss1d", true, Fault::kPatternMissesCoupling)),
            fmt::format("models.bruss1d.capabilities.sparse_jacobian: JacobianSparsity(): the pattern "
                        "misses entry (1, 0) = {:.6g} found by central differences at t = 0 (add it "
                        "to the pattern)",
                        Brusselator1D::DvDu(y0, 0)));
  // The split's dfF/dy: d v_1' / d u_1 missing.
  EXPECT_EQ(RegistrationError(Brusselator1DModel("bruss1d", true, Fault::kFastPatternMissesCoupling)),
            fmt::format("models.bruss1d.splits.reaction: FastJacobianSparsity(): the pattern misses "
                        "entry (3, 2) = {:.6g} found by central differences at t = 0 (add it to the "
                        "pattern)",
                        Brusselator1D::DvDu(y0, 1)));
}

TEST(SparseRegistration, APatternOfTheWrongSizeIsRefused) {
  EXPECT_EQ(RegistrationError(Brusselator1DModel("bruss1d", true, Fault::kPatternTooSmall)),
            "models.bruss1d.capabilities.sparse_jacobian: JacobianSparsity(): the pattern is 79 x 79 "
            "but the system has 80 states");
}

}  // namespace
}  // namespace quadmr
