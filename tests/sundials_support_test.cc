// The shared SUNDIALS layer: tables and couplings by name, flag messages, the KLU
// matrix structure, the registry entries, and every SUNDIALS integrator run from the
// CLI on every model.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <vector>

#include "methods/integrator_registry.h"
#include "methods/sundials/arkode_erk.h"
#include "methods/sundials/arkode_mri.h"
#include "methods/sundials/support.h"
#include "core/errors.h"
#include "models/verification.h"
#include "test_util.h"

namespace quadmr {
namespace {

using namespace sunwrap;

std::string WithoutPrefix(const std::string& name) {
  return name.rfind("ARKODE_", 0) == 0 ? name.substr(7) : name;
}

TEST(SundialsTables, EveryErkTableLoadsWithOrWithoutThePrefix) {
  const auto names = ErkTableNames();
  EXPECT_EQ(names.size(), 17u);  // the 15 of SUNDIALS 6.4.1, rk3, rk4
  for (const auto& name : names) {
    const ButcherTablePtr a = LoadErkTable("integrator.table", name);
    const ButcherTablePtr b = LoadErkTable("integrator.table", WithoutPrefix(name));
    ASSERT_TRUE(a && b) << name;
    EXPECT_EQ(a->stages, b->stages) << name;
    EXPECT_EQ(a->q, b->q) << name;
    EXPECT_EQ(CanonicalErkTableName(WithoutPrefix(name)), name);
    // Explicit: strictly lower triangular, consistent c = row sums of A.
    for (int i = 0; i < a->stages; ++i) {
      double row = 0;
      for (int j = 0; j < a->stages; ++j) {
        if (j >= i) {
          EXPECT_EQ(a->A[i][j], 0.0) << name;
        }
        row += a->A[i][j];
      }
      EXPECT_NEAR(row, a->c[i], 1e-14) << name << " stage " << i;
    }
  }
}

TEST(SundialsTables, HandBuiltTablesAreKuttaAndClassicRk4) {
  const ButcherTablePtr rk3 = LoadErkTable("t", "rk3");
  EXPECT_EQ(rk3->stages, 3);
  EXPECT_EQ(rk3->q, 3);
  EXPECT_EQ(rk3->p, 2);
  EXPECT_EQ(rk3->A[1][0], 0.5);
  EXPECT_EQ(rk3->A[2][0], -1.0);
  EXPECT_EQ(rk3->A[2][1], 2.0);
  EXPECT_DOUBLE_EQ(rk3->b[1], 2.0 / 3.0);
  ASSERT_NE(rk3->d, nullptr);
  EXPECT_EQ(rk3->d[1], 1.0);
  const ButcherTablePtr rk4 = LoadErkTable("t", "rk4");
  EXPECT_EQ(rk4->stages, 4);
  EXPECT_EQ(rk4->q, 4);
  EXPECT_EQ(rk4->d, nullptr);
  EXPECT_EQ(rk4->A[3][2], 1.0);
  EXPECT_DOUBLE_EQ(rk4->b[0] + rk4->b[1] + rk4->b[2] + rk4->b[3], 1.0);
}

TEST(SundialsTables, TablesErkStepWouldMistakeForFsalRunWithArkStep) {
  const std::vector<std::string> mistaken = {"rk3",
                                             "rk4",
                                             "ARKODE_HEUN_EULER_2_1_2",
                                             "ARKODE_ARK324L2SA_ERK_4_2_3",
                                             "ARKODE_ARK436L2SA_ERK_6_3_4",
                                             "ARKODE_SAYFY_ABURUB_6_3_4",
                                             "ARKODE_ARK548L2SA_ERK_8_4_5",
                                             "ARKODE_VERNER_8_5_6",
                                             "ARKODE_FEHLBERG_13_7_8",
                                             "ARKODE_ARK437L2SA_ERK_7_3_4",
                                             "ARKODE_ARK548L2SAb_ERK_8_4_5"};
  const KprSystem kpr{KprParams{}};
  for (const auto& name : ErkTableNames()) {
    const bool expected = std::find(mistaken.begin(), mistaken.end(), name) != mistaken.end();
    EXPECT_EQ(ErkStepMistakesForFsal(*LoadErkTable("t", name)), expected) << name;
    IntegratorOptions o;
    o.name = "arkode-erk";
    o.table = name;
    o.h = 0.01;
    const auto erk = MakeIntegrator<2>(o, kpr, Partition{"none", 2, 0});
    EXPECT_EQ(dynamic_cast<const ArkodeErk<2>&>(*erk).uses_arkstep(), expected) << name;
  }
}

TEST(SundialsTables, CouplingsHaveTheirKindOrderAndTheExamplesTolerances) {
  struct Expect {
    const char* name;
    MriCouplingKind kind;
    int order;
  };
  const std::vector<Expect> all = {{"MIS_KW3", MriCouplingKind::kExplicit, 3},
                                   {"MRI_GARK_ERK33a", MriCouplingKind::kExplicit, 3},
                                   {"MRI_GARK_ERK45a", MriCouplingKind::kExplicit, 4},
                                   {"MRI_GARK_IRK21a", MriCouplingKind::kImplicit, 2},
                                   {"MRI_GARK_ESDIRK34a", MriCouplingKind::kImplicit, 3},
                                   {"MRI_GARK_ESDIRK46a", MriCouplingKind::kImplicit, 4},
                                   {"IMEX_MRI_GARK3a", MriCouplingKind::kImex, 3},
                                   {"IMEX_MRI_GARK3b", MriCouplingKind::kImex, 3},
                                   {"IMEX_MRI_GARK4", MriCouplingKind::kImex, 4}};
  ASSERT_EQ(MriCouplingNames().size(), all.size());
  for (const Expect& e : all) {
    IntegratorOptions o;
    o.name = "arkode-mri";
    o.coupling = e.name;
    o.H = 0.001;
    const ArkodeMriSettings s = ParseArkodeMri(o);
    EXPECT_EQ(s.coupling, std::string("ARKODE_") + e.name);
    EXPECT_EQ(s.kind, e.kind) << e.name;
    EXPECT_EQ(s.order, e.order) << e.name;
    EXPECT_EQ(s.inner_table, e.order <= 3 ? "rk3" : "rk4") << e.name;
    EXPECT_EQ(s.m, 4);
    if (e.kind == MriCouplingKind::kExplicit) continue;
    // ark_kpr_mri.c at hs = 0.001 prints reltol 1e-9, abstol 1e-11 for its order-3
    // couplings and 1e-12, 1e-14 for IMEX-MRI-GARK4.
    EXPECT_DOUBLE_EQ(s.rtol, e.order == 2 ? 1e-6 : e.order == 3 ? 1e-9 : 1e-12) << e.name;
    EXPECT_DOUBLE_EQ(s.atol, e.order <= 3 ? 1e-11 : 1e-14) << e.name;
  }
}

TEST(SundialsFlags, FailedCallsNameTheFunctionAndTheFlag) {
  try {
    CheckArkode(-22, "MRIStepSetCoupling");
    FAIL();
  } catch (const SundialsError& e) {
    EXPECT_STREQ(e.what(), "MRIStepSetCoupling failed with flag -22 (ARK_ILL_INPUT)");
  }
  try {
    CheckCvode(-1, "CVode");
    FAIL();
  } catch (const SundialsError& e) {
    EXPECT_STREQ(e.what(), "CVode failed with flag -1 (CV_TOO_MUCH_WORK)");
  }
  EXPECT_NO_THROW(CheckArkode(1, "ARKStepEvolve"));  // ARK_TSTOP_RETURN is a success
  EXPECT_THROW(CheckCreated(static_cast<void*>(nullptr), "ERKStepCreate"), SundialsError);
}

TEST(SundialsLinearSystem, KluStructureIsThePatternPlusTheDiagonal) {
  const ContextPtr ctx = MakeContext();
  const VectorPtr y = MakeVector(3, ctx.get());
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> pattern(3, 3);
  pattern << false, true, false,  //
      false, false, false,        //
      true, false, false;
  NewtonLinearSystem klu(LinearSolverKind::kKlu, SparsityPattern::FromDense(pattern), 3, y.get(),
                         ctx.get());
  EXPECT_EQ(SUNSparseMatrix_NNZ(klu.matrix()), 5);  // (0,1), (2,0) and three diagonal
  Eigen::Matrix3d jac;
  jac << 1, 2, 0,  //
      0, 3, 0,     //
      4, 0, 5;
  ASSERT_TRUE(klu.Fill(jac.data(), klu.matrix()));
  const sunindextype* start = SUNSparseMatrix_IndexPointers(klu.matrix());
  const sunindextype* rows = SUNSparseMatrix_IndexValues(klu.matrix());
  const realtype* data = SUNSparseMatrix_Data(klu.matrix());
  EXPECT_EQ(std::vector<sunindextype>(start, start + 4), (std::vector<sunindextype>{0, 2, 4, 5}));
  EXPECT_EQ(std::vector<sunindextype>(rows, rows + 5), (std::vector<sunindextype>{0, 2, 0, 1, 2}));
  EXPECT_EQ(std::vector<double>(data, data + 5), (std::vector<double>{1, 4, 2, 3, 5}));
  jac(1, 0) = 1e-20;  // round-off of a cancellation outside the pattern: dropped
  EXPECT_TRUE(klu.Fill(jac.data(), klu.matrix()));
  jac(1, 0) = 0.5;  // a real entry outside the pattern: refused
  EXPECT_FALSE(klu.Fill(jac.data(), klu.matrix()));

  NewtonLinearSystem dense(LinearSolverKind::kDense, SparsityPattern::FromDense(pattern), 3, y.get(),
                           ctx.get());
  ASSERT_TRUE(dense.Fill(jac.data(), dense.matrix()));
  EXPECT_EQ(SUNDenseMatrix_Data(dense.matrix())[1], 0.5);  // column-major (1, 0)
}

TEST(SundialsRegistry, EntriesListTheOptionKeysTheyRead) {
  auto keys = [](const std::string& name) { return FindIntegrator(name).parameters; };
  EXPECT_EQ(keys("arkode-erk"), (std::vector<std::string>{"table", "h", "rtol", "atol"}));
  EXPECT_EQ(keys("arkode-mri"), (std::vector<std::string>{"coupling", "H", "m", "inner_table",
                                                          "rtol", "atol", "linear_solver"}));
  EXPECT_EQ(keys("cvode"), (std::vector<std::string>{"method", "rtol", "atol", "linear_solver"}));
  const auto names = IntegratorNames();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}

// `quadmr simulate` with every SUNDIALS integrator (and its solver variants) on every
// model: exit 0 and one CSV row per output time (an IMEX coupling on a model without
// an IMEX split: exit 2, one line).
TEST(SundialsCli, EveryIntegratorRunsOnEveryModel) {
  const std::vector<std::pair<std::string, int>> models = {
      {"quadrotor", 501}, {"kpr", 51}, {"linear2", 0}};
  const std::vector<std::string> integrators = {
      "integrator.name=arkode-erk --set integrator.h=0.001",
      "integrator.name=arkode-erk --set integrator.table=BOGACKI_SHAMPINE_4_2_3",
      "integrator.name=arkode-mri --set integrator.coupling=MIS_KW3 --set integrator.H=0.01 "
      "--set integrator.m=4",
      "integrator.name=arkode-mri --set integrator.coupling=MRI_GARK_ERK45a --set "
      "integrator.H=0.005",
      "integrator.name=arkode-mri --set integrator.coupling=MRI_GARK_ESDIRK34a --set "
      "integrator.H=0.01 "
      "--set integrator.linear_solver=klu",
      "integrator.name=arkode-mri --set integrator.coupling=IMEX_MRI_GARK3b --set "
      "integrator.H=0.01",
      "integrator.name=arkode-mri --set integrator.coupling=MIS_KW3 --set integrator.H=0.01 "
      "--set integrator.inner_table=ARKODE_SDIRK_2_1_2",
      "integrator.name=arkode-mri --set integrator.coupling=MRI_GARK_ESDIRK34a --set "
      "integrator.H=0.01 --set integrator.inner_table=esdirk3 --set integrator.linear_solver=klu",
      "integrator.name=cvode",
      "integrator.name=cvode --set integrator.method=Adams --set integrator.linear_solver=klu"};
  testing::TempDir dir;
  for (const auto& [model, rows] : models) {
    for (const auto& integrator : integrators) {
      const std::string out = dir.file(model + ".csv");
      const auto r = testing::RunCli("simulate --set model=" + model + " --set " + integrator +
                                     " --out " + out);
      // IMEX couplings need the model's IMEX split (kpr's): elsewhere bad input.
      if (integrator.find("IMEX") != std::string::npos && model != "kpr") {
        EXPECT_EQ(r.exit_code, 2) << model << " " << integrator << "\n" << r.output;
        EXPECT_NE(r.output.find("supplies no IMEX split"), std::string::npos) << r.output;
        continue;
      }
      EXPECT_EQ(r.exit_code, 0) << model << " " << integrator << "\n" << r.output;
      const auto csv = testing::ReadCsv(out);
      if (rows > 0) {
        EXPECT_EQ(csv.rows.size(), static_cast<size_t>(rows)) << model << integrator;
      }
      EXPECT_GT(csv.rows.size(), 1u) << model << integrator;
      EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    }
  }
}

TEST(SundialsCli, BadInputIsOneLineNamingTheFieldAndTheChoices) {
  const auto coupling = testing::RunCli(
      "simulate --set integrator.name=arkode-mri --set integrator.coupling=KW3 --set "
      "integrator.H=0.01 --out -");
  EXPECT_NE(coupling.exit_code, 0);
  EXPECT_NE(coupling.output.find("integrator.coupling: unknown value 'KW3' (valid: ARKODE_MIS_KW3"),
            std::string::npos)
      << coupling.output;
  const auto no_step = testing::RunCli("simulate --set integrator.name=arkode-mri --out -");
  EXPECT_NE(no_step.exit_code, 0);
  EXPECT_NE(no_step.output.find("integrator.H: required"), std::string::npos) << no_step.output;
  const auto tolerance = testing::RunCli(
      "simulate --set integrator.name=arkode-erk --set integrator.h=0.01 --set "
      "integrator.rtol=1e-6 "
      "--out -");
  EXPECT_NE(tolerance.exit_code, 0);
  EXPECT_NE(tolerance.output.find("tolerances on a fixed-step method"), std::string::npos)
      << tolerance.output;
}

}  // namespace
}  // namespace quadmr
