// arkode-mri with an implicit inner stepper (a DIRK inner table, Newton on the fast
// Jacobian): the tables by name, the settings, the inner order, stability on a stiff
// fast group where the explicit inner table blows up, and the fast Jacobian Newton
// uses.  The comparison with SUNDIALS' published ark_kpr_mri output (solve type 2)
// sits with the other example cases in sundials_arkode_test.cc.

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "core/errors.h"
#include "methods/integrate.h"
#include "methods/integrator_registry.h"
#include "methods/sundials/arkode_mri.h"
#include "methods/sundials/arkode_mri_implicit.h"
#include "models/verification.h"
#include "kpr_setup.h"
#include "test_util.h"

namespace quadmr {
namespace {

using namespace kpr_setup;
using sunwrap::ArkodeMri;

// SUNDIALS names a table NAME_stages_embeddingorder_order.
TEST(DirkInnerTables, EveryTableLoadsAsAnImplicitTableOfItsNamedStagesAndOrder) {
  const std::vector<std::string> names = sunwrap::DirkTableNames();
  ASSERT_EQ(names.size(), 1u + 23u);  // esdirk3 + ARKODE_DIRKTableID of 6.4.1
  for (const auto& name : names) {
    const sunwrap::ButcherTablePtr table = sunwrap::LoadInnerTable("integrator.inner_table", name);
    bool implicit_stage = false;
    for (int i = 0; i < table->stages; ++i) {
      for (int j = i + 1; j < table->stages; ++j) EXPECT_EQ(table->A[i][j], 0.0) << name;
      implicit_stage = implicit_stage || table->A[i][i] != 0.0;
    }
    EXPECT_TRUE(implicit_stage) << name;
    std::smatch m;
    if (name == "esdirk3") {
      EXPECT_EQ(table->stages, 3);
      EXPECT_EQ(table->q, 3);
      EXPECT_NEAR(table->A[1][1], 0.5 + std::sqrt(3.0) / 6.0, 1e-15);
    } else {
      ASSERT_TRUE(std::regex_search(name, m, std::regex("_([0-9])_([0-9])_([0-9])$"))) << name;
      EXPECT_EQ(table->stages, std::stoi(m[1])) << name;
      EXPECT_EQ(table->q, std::stoi(m[3])) << name;
    }
    EXPECT_TRUE(sunwrap::IsDirkTableName(name)) << name;
  }
  EXPECT_TRUE(sunwrap::IsDirkTableName("SDIRK_2_1_2"));  // prefix optional
  EXPECT_FALSE(sunwrap::IsDirkTableName("rk3"));
  EXPECT_FALSE(sunwrap::IsDirkTableName("ARKODE_ARK324L2SA_ERK_4_2_3"));
}

TEST(DirkInnerTables, SettingsMakeTheInnerStepperImplicitWithTheExamplesTolerances) {
  const auto s = sunwrap::ParseArkodeMri(Mri("MIS_KW3", 0.01, 4, "SDIRK_2_1_2"));
  EXPECT_EQ(s.inner_table, "ARKODE_SDIRK_2_1_2");
  EXPECT_TRUE(s.inner_implicit);
  EXPECT_EQ(s.inner_order, 2);
  EXPECT_EQ(s.inner_rtol, std::max(0.01 * 0.01, 1e-10));  // max(H^p, 1e-10)
  EXPECT_EQ(s.inner_atol, 1e-11);
  EXPECT_EQ(s.rtol, 0.0);  // explicit coupling: no slow Newton
  const auto four = sunwrap::ParseArkodeMri(Mri("MIS_KW3", 0.01, 4, "ARKODE_CASH_5_3_4"));
  EXPECT_EQ(four.inner_order, 4);
  EXPECT_EQ(four.inner_rtol, 1e-8);  // max(H^4, 1e-14)
  EXPECT_EQ(four.inner_atol, 1e-14);
  // Given tolerances set both Newton levels.
  IntegratorOptions both = Mri("MRI_GARK_ESDIRK34a", 0.01, 4, "ESDIRK324L2SA_4_2_3");
  both.rtol = 1e-9;
  both.atol = 1e-12;
  const auto b = sunwrap::ParseArkodeMri(both);
  EXPECT_EQ(b.rtol, 1e-9);
  EXPECT_EQ(b.inner_rtol, 1e-9);
  EXPECT_EQ(b.inner_atol, 1e-12);
  // Explicit both ways: still no tolerances on a fixed-step method.
  IntegratorOptions erk = Mri("MIS_KW3", 0.01, 4, "rk3");
  erk.rtol = 1e-6;
  EXPECT_NE(InputErrorOf(erk).find("tolerances on a fixed-step method"), std::string::npos)
      << InputErrorOf(erk);
  IntegratorOptions dirk = Mri("MIS_KW3", 0.01, 4, "SDIRK_2_1_2");
  dirk.rtol = 1e-6;
  EXPECT_EQ(InputErrorOf(dirk), "(no error)");
}

TEST(DirkInnerTables, UnknownInnerTableListsTheExplicitAndTheDirkTables) {
  const std::string msg = InputErrorOf(Mri("MIS_KW3", 0.01, 4, "SDIRK_9_9_9"));
  for (const char* s : {"integrator.inner_table: unknown value 'SDIRK_9_9_9'", "rk3", "rk4",
                        "ARKODE_DORMAND_PRINCE_7_4_5", "esdirk3", "ARKODE_SDIRK_2_1_2",
                        "ARKODE_ESDIRK547L2SA2_7_4_5", "prefix is optional"})
    EXPECT_NE(msg.find(s), std::string::npos) << s << " in " << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

// kpr's error (max over outputs every 0.1 of |y - exact|) on (0, 1].
double KprError(const IntegratorOptions& o) {
  auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
  double err = 0.0;
  IntegrateOnGrid<2>(*integrator, Kpr().Exact(0.0), MakeOutputGrid(0.0, 1.0, 0.1, *o.H),
                     [&](double t, const Vector<2>& y) {
                       err = std::max(err, (y - Kpr().Exact(t)).cwiseAbs().maxCoeff());
                     });
  EXPECT_TRUE(integrator->status().ok) << integrator->status().reason;
  return err;
}

// A fourth-order coupling over an inner table of order p < 4, H halved with m fixed:
// the inner error O((H/m)^p) dominates, so the slope is p.  m = 10 keeps h omega
// = 0.05 .. 0.0125 (kpr's fast forcing cos(100 t)) in the asymptotic range; the Newton
// tolerance is fixed and tight so that it does not set the error.
struct InnerOrderCase {
  const char* table;
  double order;
};
void PrintTo(const InnerOrderCase& c, std::ostream* os) { *os << c.table; }
class DirkInnerOrder : public ::testing::TestWithParam<InnerOrderCase> {};

TEST_P(DirkInnerOrder, ErrorShrinksAtTheInnerTablesOrder) {
  std::vector<double> steps, errors;
  for (double H : {0.005, 0.0025, 0.00125}) {
    IntegratorOptions o = Mri("MRI_GARK_ERK45a", H, 10, GetParam().table);
    o.rtol = 1e-12;
    o.atol = 1e-14;
    steps.push_back(H);
    errors.push_back(KprError(o));
  }
  EXPECT_NEAR(testing::LogLogSlope(steps, errors), GetParam().order, 0.3)
      << errors[0] << " " << errors[1] << " " << errors[2];
}

INSTANTIATE_TEST_SUITE_P(Tables, DirkInnerOrder,
                         ::testing::Values(InnerOrderCase{"ARKODE_SDIRK_2_1_2", 2},
                                           InnerOrderCase{"ARKODE_BILLINGTON_3_3_2", 2},
                                           InnerOrderCase{"esdirk3", 3},
                                           InnerOrderCase{"ARKODE_ESDIRK324L2SA_4_2_3", 3},
                                           InnerOrderCase{"ARKODE_KVAERNO_4_2_3", 3}),
                         [](const auto& info) { return testing::CaseName(info.param.table); });

// linear2 with a stiff fast x (a = -2000) weakly coupled to a slow z: at h = H/m =
// 0.0025, h a = -5 lies outside rk3's real stability interval (about [-2.5, 0]), so
// the explicit inner table blows up, while an L-stable SDIRK (gamma = 1 - 1/sqrt 2)
// follows the exact solution exp(A t) y0.
TEST(DirkInnerStiffness, ImplicitInnerTableIsStableWhereTheExplicitOneBlowsUp) {
  const Linear2System stiff{Linear2Params{-2000.0, 1.0, 1.0, -1.0}};
  const Partition fast_x{"x", 2, Bit(0)};
  const Vector<2> y0(1.0, 1.0);
  auto run = [&](const std::string& inner, double* error) {
    auto integrator = MakeIntegrator<2>(Mri("MIS_KW3", 0.01, 4, inner), stiff, fast_x);
    double err = 0.0;
    IntegrateOnGrid<2>(*integrator, y0, MakeOutputGrid(0.0, 2.0, 0.1, 0.01),
                       [&](double t, const Vector<2>& y) {
                         err = std::max(err, (y - stiff.Exact(t, 0.0, y0)).cwiseAbs().maxCoeff());
                       });
    *error = err;
    return integrator->status();
  };
  double explicit_error = 0.0, dirk_error = 0.0;
  const RunStatus explicit_status = run("rk3", &explicit_error);
  EXPECT_FALSE(explicit_status.ok);
  EXPECT_NE(explicit_status.reason.find("blow-up"), std::string::npos) << explicit_status.reason;
  const RunStatus dirk_status = run("ARKODE_SDIRK_2_1_2", &dirk_error);
  ASSERT_TRUE(dirk_status.ok) << dirk_status.reason;
  // x follows its quasi-steady state z / 2000 after the initial layer; the error is
  // the slow method's, O(H^3) on z, and the SDIRK's on the layer.
  EXPECT_LT(dirk_error, 1e-3);
}

// Newton's matrix is I - h a_ii J_F, J_F = the fast rows of df/dy.  On a linear fast
// group with the exact J_F the first iteration solves the stage equation up to
// round-off, so the second (which SUNDIALS' convergence test needs whenever the first
// correction is not already below the tolerance) finds nothing left: at most two
// iterations per implicit stage, and no failure.  A wrong J_F would contract at
// |1 - (I - h a J)^-1 (I - h a J_true)| per iteration and need more.
TEST(DirkInnerStiffness, ExactFastJacobianSolvesALinearFastGroupInAtMostTwoIterations) {
  const Linear2System stiff{Linear2Params{-2000.0, 1.0, 1.0, -1.0}};
  auto integrator = MakeIntegrator<2>(Mri("MIS_KW3", 0.01, 4, "ARKODE_SDIRK_2_1_2"), stiff,
                                      Partition{"x", 2, Bit(0)});
  IntegrateOnGrid<2>(*integrator, Vector<2>(1.0, 1.0), MakeOutputGrid(0.0, 1.0, 0.1, 0.01),
                     [](double, const Vector<2>&) {});
  ASSERT_TRUE(integrator->status().ok) << integrator->status().reason;
  const auto& c = dynamic_cast<const ArkodeMri<2>&>(*integrator).sundials_counters();
  const long stages = 2 * c.inner_steps;  // SDIRK_2_1_2: two implicit stages per step
  EXPECT_GE(c.inner_nonlinear_iterations, stages);
  EXPECT_LE(c.inner_nonlinear_iterations, 2 * stages);
  EXPECT_EQ(c.inner_nonlinear_conv_fails, 0);
  EXPECT_GT(c.inner_jacobian_evals, 0);
  EXPECT_LT(c.inner_jacobian_evals, c.inner_steps / 10);  // reused between setups
  EXPECT_EQ(integrator->stats().jacobian_evals, c.inner_jacobian_evals);
  EXPECT_EQ(c.nonlinear_iterations, 0);  // the explicit coupling has no slow Newton
}

}  // namespace
}  // namespace quadmr
