// Three-way additive splits fS = fSE + fSI, fF (issue 36 item 2; core/additive_split.h):
// SUNDIALS' ark_brusselator1D_imexmri solve types 4-7 (IMEX MRI couplings on the
// split) reproduced from their shipped .out files under arkode-mri on split:imex (and
// types 0, 2, 3 on the two-way split:example; type 1 ships no output), through KLU; a
// three-way split and the two-way split with the same fS give the same trajectory
// under an explicit coupling; the check of a three-way split; the refusals.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "brusselator1d.h"
#include "core/additive_split.h"
#include "core/errors.h"
#include "simulation/additive_splits.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing_models::Brusselator1D;
using testing_models::Brusselator1DModel;

const char* kExampleDir = "/usr/share/doc/libsundials-dev/examples/arkode/C_serial";

// The first printed row (t ||u||_rms ||v||_rms ||w||_rms) and the step counts of
// ark_brusselator1D_imexmri_<type>_0.001.out.
struct ShippedRun {
  std::vector<double> first_row;
  long nsts = -1, nstf = -1;
};

std::optional<ShippedRun> ReadShipped(int type) {
  std::ifstream in(std::string(kExampleDir) + "/ark_brusselator1D_imexmri_" + std::to_string(type) +
                   "_0.001.out");
  if (!in) return std::nullopt;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  ShippedRun out;
  std::smatch m;
  if (std::regex_search(text, m, std::regex("nsts = ([0-9]+)"))) out.nsts = std::stol(m[1]);
  if (std::regex_search(text, m, std::regex("nstf = ([0-9]+)"))) out.nstf = std::stol(m[1]);
  const std::regex row("^\\s+([-0-9.]+)\\s+([-0-9.]+)\\s+([-0-9.]+)\\s+([-0-9.]+)\\s*$");
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (std::regex_match(line, m, row)) {
      out.first_row = {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
      break;
    }
  return out;
}

Registry WithBrusselator1D() {
  Registry registry = Registry::BuiltIn();
  registry.AddModel(Brusselator1DModel());
  return registry;
}

// The example's solve types 0 and 2-7 (type 1, a 5th-order DIRK on the whole problem
// without a slow part, ships no .out): MRIStep with the coupling (types 4-7: fse, fsi
// of split:imex; 0-3: fs of split:example), the inner ARKStep at hf = hs / 10,
// reltol = 1e-12 and abstol = 1e-14 for every Newton solve.
struct SolveType {
  int type;
  const char* coupling;
  const char* inner_table;  // the example's tables: rk3 / rk4 are its ERK-3-3 / ERK-4-4,
                            // esdirk3 its ESDIRK-3-3 (methods/sundials/arkode_mri_implicit.h)
  const char* split = "imex";  // types 0-3 run on split:example
  // The Newton iterations (slow and inner) through KLU on the splits' sparse Jacobians
  // (tests/brusselator1d.h: the 3 x 3 reaction blocks, the tridiagonal diffusion); type
  // 4 keeps the dense path (dense dfSI/dy, dfF/dy unused by its ERK inner table).
  // A DIRK inner table (types 0, 3, 5, 7) is re-initialised at every slow stage and so
  // refactors its Newton matrix there (the shipped counts: 3 / 5 fast Jacobian
  // evaluations per slow step): with the dense 303 x 303 LU that was 47.7 s of CPU for
  // types 5 and 7 to t = 1, through KLU on the 891 + 891 non-zeros (the reaction
  // blocks, the diffusion) 1.0 and 1.9 s.
  const char* linear_solver = "klu";
};
void PrintTo(const SolveType& s, std::ostream* os) { *os << "type" << s.type; }

IntegratorOptions AsTheExample(const SolveType& s) {
  IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = s.coupling;
  o.inner_table = s.inner_table;
  o.H = 0.001;
  o.m = 10;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  o.linear_solver = s.linear_solver;
  return o;
}

class Brusselator1DImex : public ::testing::TestWithParam<SolveType> {
 protected:
  Registry registry = WithBrusselator1D();
};

// The first printed row (t = 1, 1000 slow steps) to the printed digits (%10.6f: half a
// unit of the sixth decimal), and the inner steps per slow step of the shipped counts
// (nstf / nsts: 12 for MIS_KW3 and MRI_GARK_ESDIRK34a, 11 for IMEX_MRI_GARK3b, 13 for IMEX_MRI_GARK4).  Only to t = 1: the
// example's span [0, 10] would take the test budget several times over.
TEST_P(Brusselator1DImex, FirstRowEqualsTheShippedOutput) {
  const auto shipped = ReadShipped(GetParam().type);
  if (!shipped) GTEST_SKIP() << "ark_brusselator1D_imexmri_" << GetParam().type << "_0.001.out not installed";
  ASSERT_EQ(shipped->first_row.size(), 4u);
  ASSERT_EQ(shipped->first_row[0], 1.0);
  const auto problem = BuildProblem(
      registry, ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=brusselator1d"})));
  auto run = problem->Prepare(AsTheExample(GetParam()), registry.partition("brusselator1d", std::string("split:") + GetParam().split));
  const RunResult r = run->Run(OutputGrid{0.0, 1.0, 1.0, 1}, true);
  ASSERT_TRUE(r.status.ok) << r.status.reason;
  ASSERT_EQ(r.y.rows(), 2);
  const Eigen::VectorXd y = r.y.row(1).transpose();
  EXPECT_NEAR(r.t[1], 1.0, 1e-12);
  for (int field = 0; field < 3; ++field)
    EXPECT_NEAR(Brusselator1D::Rms(y, field), shipped->first_row[static_cast<size_t>(field) + 1], 5.01e-7)
        << "field " << "uvw"[field];
  EXPECT_EQ(r.stats.steps_slow, 1000);
  ASSERT_EQ(shipped->nstf % shipped->nsts, 0);
  EXPECT_EQ(r.stats.steps_fast, 1000 * (shipped->nstf / shipped->nsts));
  // A Newton iteration ran (the slow one on dfSI/dy or dfS/dy, or the inner one on dfF/dy),
  // and the slow function (fS, or fSI) was called at every slow stage.
  EXPECT_GT(r.stats.jacobian_evals, 0);
  EXPECT_GT(r.stats.rhs_calls_slow, 1000);
}

INSTANTIATE_TEST_SUITE_P(SolveTypes, Brusselator1DImex,
                         ::testing::Values(SolveType{0, "MIS_KW3", "esdirk3", "example"},
                                           SolveType{2, "MRI_GARK_ESDIRK34a", "rk3", "example"},
                                           SolveType{3, "MRI_GARK_ESDIRK34a", "esdirk3", "example"},
                                           SolveType{4, "IMEX_MRI_GARK3b", "rk3", "imex", "dense"},
                                           SolveType{5, "IMEX_MRI_GARK3b", "esdirk3"},
                                           SolveType{6, "IMEX_MRI_GARK4", "rk4"},
                                           SolveType{7, "IMEX_MRI_GARK4", "ARKODE_CASH_5_3_4"}),
                         [](const auto& info) { return "Type" + std::to_string(info.param.type); });

// mri-adaptive's IMEX-MRI-SR on a three-way split (issue 33 item 3: the slow implicit
// part from the model's split): fSE / fSI of split:imex, Newton on its dfSI/dy.  At a
// fixed step (H = 0.001, m = 10, to t = 0.05) it agrees with arkode-mri's
// IMEX_MRI_GARK3b on the same split (both third order) far inside the state's change:
// measured 8.4e-12 relative, the state moving 0.021 (asserted: below 1e-6 of it).
TEST(ThreeWaySplit, MriAdaptiveImexSrTakesTheSlowImplicitPartFromTheSplit) {
  const Registry registry = WithBrusselator1D();
  const auto problem = BuildProblem(
      registry, ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=brusselator1d"})));
  const Partition split = registry.partition("brusselator1d", std::string("split:imex"));
  IntegratorOptions sr;
  sr.name = "mri-adaptive";
  sr.coupling = "IMEX_MRI_SR32";
  sr.slow_implicit = "split";
  sr.H = 0.001;
  sr.m = 10;
  IntegratorOptions gark;
  gark.name = "arkode-mri";
  gark.coupling = "IMEX_MRI_GARK3b";
  gark.H = 0.001;
  gark.m = 10;
  gark.rtol = 1e-12;
  gark.atol = 1e-14;
  const RunResult a = problem->Prepare(sr, split)->Run(OutputGrid{0.0, 0.05, 0.05, 1}, true);
  const RunResult b = problem->Prepare(gark, split)->Run(OutputGrid{0.0, 0.05, 0.05, 1}, true);
  ASSERT_TRUE(a.status.ok) << a.status.reason;
  ASSERT_TRUE(b.status.ok) << b.status.reason;
  const Eigen::VectorXd ya = a.y.row(1).transpose(), yb = b.y.row(1).transpose(),
                        y0 = a.y.row(0).transpose();
  const double diff = (ya - yb).norm() / yb.norm(), moved = (yb - y0).norm() / yb.norm();
  std::printf("IMEX_MRI_SR32 vs IMEX_MRI_GARK3b at t = 0.05: %.3g (the state moved %.3g)\n", diff, moved);
  EXPECT_LT(diff, 1e-6 * moved);
  EXPECT_GT(a.stats.jacobian_evals, 0);
  EXPECT_GT(a.stats.linear_solves, 0);
}

// split:imex (fSE + fSI) and split:example (fS in one expression) have the same fS up to
// rounding, so under an explicit coupling (MIS_KW3, inner rk3) the trajectories agree
// to rounding over 100 slow steps, with the same counts.
TEST(ThreeWaySplit, EqualsTheTwoWaySplitUnderAnExplicitCoupling) {
  const Registry registry = WithBrusselator1D();
  const auto problem = BuildProblem(
      registry, ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=brusselator1d"})));
  IntegratorOptions o;
  o.name = "arkode-mri";
  o.coupling = "MIS_KW3";
  o.inner_table = "rk3";
  o.H = 0.001;
  o.m = 10;
  const OutputGrid grid{0.0, 0.1, 0.05, 2};
  const RunResult three = problem->Prepare(o, registry.partition("brusselator1d", "split:imex"))->Run(grid, true);
  const RunResult two = problem->Prepare(o, registry.partition("brusselator1d", "split:example"))->Run(grid, true);
  ASSERT_TRUE(three.status.ok) << three.status.reason;
  ASSERT_TRUE(two.status.ok) << two.status.reason;
  ASSERT_EQ(three.y.rows(), 3);
  const double diff = (three.y - two.y).cwiseAbs().maxCoeff();
  EXPECT_LE(diff, 1e-13 * two.y.cwiseAbs().maxCoeff());
  // The run moved: the state at t = 0.1 differs from the start by far more than that.
  EXPECT_GT((two.y.row(2) - two.y.row(0)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(three.stats.steps_slow, 100);
  EXPECT_EQ(three.stats.rhs_calls_slow, two.stats.rhs_calls_slow);
  EXPECT_EQ(three.stats.rhs_calls_fast, two.stats.rhs_calls_fast);
}

// A three-way split's fSE, fSI and fF forwarded to `split`, with the given dfSI/dy
// (a wrong one, for the checks below) and no dfF/dy.
FunctionSplit<kDynamic>::ThreeWay ForwardedParts(const AdditiveSplit<kDynamic>& split,
                                                 FunctionSplit<kDynamic>::JacobianFn slow_implicit_jacobian) {
  return {.slow_explicit = [&split](double t, const Vector<kDynamic>& y,
                                    Vector<kDynamic>& out) { split.SlowExplicit(t, y, out); },
          .slow_implicit = [&split](double t, const Vector<kDynamic>& y,
                                    Vector<kDynamic>& out) { split.SlowImplicit(t, y, out); },
          .fast = [&split](double t, const Vector<kDynamic>& y, Vector<kDynamic>& out) { split.Fast(t, y, out); },
          .fast_jacobian = {},
          .slow_implicit_jacobian = std::move(slow_implicit_jacobian)};
}

// CheckAdditiveSplits: fS + fF = f, fSE + fSI = fS and dfSI/dy, dfF/dy against central
// differences hold for the model's splits; a wrong dfSI/dy is one line naming it.
TEST(ThreeWaySplit, CheckFindsTheSplitsRightAndAWrongImplicitJacobian) {
  const Registry registry = WithBrusselator1D();
  EXPECT_TRUE(CheckAdditiveSplits(registry, "brusselator1d").empty())
      << CheckAdditiveSplits(registry, "brusselator1d").front();
  const Brusselator1D system;
  const AdditiveSplit<kDynamic>& imex = *FindAdditiveSplit<kDynamic>(system, "imex");
  const FunctionSplit<kDynamic> wrong(
      "wrong", "dfSI/dy off by a factor 2",
      ForwardedParts(imex, [&](double t, const Vector<kDynamic>& y, Matrix<kDynamic>& jac) {
        imex.SlowImplicitJacobian(t, y, jac);
        jac *= 2.0;
      }));
  const std::string why = CheckAdditiveSplitAt<kDynamic>(system, wrong, 0.0, system.Initial());
  EXPECT_NE(why.find("split:wrong: dfSI/dy("), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos);
}

// The sparse dfSI/dy (tests/brusselator1d.h's, on split:imex) is checked as the dense
// one: the model's passes (above); the same pattern with its values doubled is one line
// naming "sparse dfSI/dy".
TEST(ThreeWaySplit, CheckFindsAWrongSparseImplicitJacobian) {
  const Brusselator1D system;
  const AdditiveSplit<kDynamic>& imex = *FindAdditiveSplit<kDynamic>(system, "imex");
  ASSERT_TRUE(imex.has_sparse_slow_implicit_jacobian());
  // 3 x 99 interior rows, 3 entries each.
  ASSERT_EQ(imex.SlowImplicitJacobianSparsity().nnz(), 3 * 99 * 3);
  FunctionSplit<kDynamic> wrong(
      "wrong", "sparse dfSI/dy off by a factor 2",
      ForwardedParts(imex, {}));
  const SparsityPattern pattern = imex.SlowImplicitJacobianSparsity();
  wrong.SetSparseSlowImplicitJacobian(pattern, [&](double t, const Vector<kDynamic>& y, double* v) {
    imex.SlowImplicitJacobianValues(t, y, v);
    for (int k = 0; k < pattern.nnz(); ++k) v[k] *= 2.0;
  });
  EXPECT_EQ(CheckAdditiveSplitAt<kDynamic>(system, imex, 0.0, system.Initial()), "");
  const std::string why = CheckAdditiveSplitAt<kDynamic>(system, wrong, 0.0, system.Initial());
  EXPECT_NE(why.find("split:wrong: sparse dfSI/dy"), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos);
}

// Refusals, one line each: an IMEX coupling on a two-way split; a three-way split with
// a part missing; an IMEX coupling on a three-way split without dfSI/dy.
TEST(ThreeWaySplit, RefusalsAreOneLine) {
  const Registry registry = WithBrusselator1D();
  const auto problem = BuildProblem(
      registry, ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=brusselator1d"})));
  const IntegratorOptions imex = AsTheExample({4, "IMEX_MRI_GARK3b", "rk3", "imex", "dense"});
  try {
    problem->Prepare(imex, registry.partition("brusselator1d", "split:example"));
    ADD_FAILURE() << "an IMEX coupling ran on a two-way split";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("integrator.coupling: ARKODE_IMEX_MRI_GARK3b is an IMEX coupling"), std::string::npos) << what;
    EXPECT_NE(what.find("two-way additive split"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  auto part = [](double, const Vector<2>&, Vector<2>& out) { out.setZero(); };
  try {
    FunctionSplit<2> missing("half", "", FunctionSplit<2>::ThreeWay{.slow_explicit = part, .slow_implicit = {}, .fast = part, .fast_jacobian = {}, .slow_implicit_jacobian = {}});
    ADD_FAILURE() << "a three-way split without fSI was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "split half: a three-way split needs fSE, fSI and fF; fSI (the implicit slow "
                 "part) is missing");
  }
}

}  // namespace
}  // namespace quadmr
