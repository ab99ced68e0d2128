// The same-code single-rate baselines `esdirk` and `erk-adaptive` (methods/esdirk.h,
// issue 32): mri-adaptive's inner methods on the whole state.
//   - fixed step: each equals SUNDIALS 6.4.1's ARKStep with the same table (esdirk:
//     ARKStep implicit-only with the DIRK table, dense Newton on the analytic Jacobian;
//     erk-adaptive: ARKStep explicit-only with the ERK table) to 1e-13 relative on
//     linear2 and for erk on kpr; esdirk on kpr to 5e-12 (its fixed-step Newton stops at
//     rtol 1e-10); with the same number of steps;
//   - observed orders on kpr at fixed steps (3, 4 for esdirk32, esdirk43; 3, 5 for
//     bs32, dp54);
//   - adaptive: the error follows the tolerance (slope of log error against log tol);
//   - the counters: steps, RHS calls per step and Newton iteration, Jacobians,
//     factorisations, rejections;
//   - bad options: one line naming the field.

#include <gtest/gtest.h>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>
#include <arkode/arkode_butcher_erk.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kpr_setup.h"
#include "methods/esdirk.h"
#include "models/verification.h"
#include "test_util.h"

namespace quadmr {
namespace {

using kpr_setup::Kpr;

const Linear2System& Linear2() {
  static const Linear2System l{Linear2Params{}};
  return l;
}
const Vector<2> kLinear2Start{1.0, 0.5};

Vector<2> Start(const OdeSystem<2>& sys) {
  return &sys == &Kpr() ? Kpr().Exact(0.0) : kLinear2Start;
}
Vector<2> Exact(const OdeSystem<2>& sys, double t) {
  return &sys == &Kpr() ? Kpr().Exact(t) : Linear2().Exact(t, 0.0, kLinear2Start);
}

std::vector<double> Grid(double dt, int n) {
  std::vector<double> v;
  for (int k = 1; k <= n; ++k) v.push_back(k * dt);
  return v;
}

// --- SUNDIALS' ARKStep, driven directly with one table -------------------------------

int Rhs(realtype t, N_Vector y, N_Vector ydot, void* data) {
  const auto& sys = *static_cast<const OdeSystem<2>*>(data);
  Vector<2> v(NV_Ith_S(y, 0), NV_Ith_S(y, 1)), d;
  sys.Evaluate(t, v, ComponentSet::All(2), d);
  NV_Ith_S(ydot, 0) = d[0];
  NV_Ith_S(ydot, 1) = d[1];
  return 0;
}

int Jac(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  const auto& sys = *static_cast<const OdeSystem<2>*>(data);
  Vector<2> v(NV_Ith_S(y, 0), NV_Ith_S(y, 1));
  Matrix<2> j;
  sys.EvaluateJacobian(t, v, j);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) SM_ELEMENT_D(J, r, c) = j(r, c);
  return 0;
}

struct ArkStepResult {
  std::vector<Vector<2>> y;
  long steps = 0, nfe = 0, nfi = 0, newton_iters = 0;
};

// ARKStep at fixed step h with one table: implicit-only (`dirk`, fi = f, Newton to
// rtol 1e-12, atol 1e-14, at most 10 iterations, the implicit RHS deduced from the
// stage as mri-adaptive's dirk inner method does) or explicit-only (`erk`, fe = f).
ArkStepResult RunArkStep(const OdeSystem<2>& sys, const char* table, bool implicit, double h,
                         const std::vector<double>& times) {
  SUNContext ctx = nullptr;
  EXPECT_EQ(SUNContext_Create(nullptr, &ctx), 0);
  N_Vector y = N_VNew_Serial(2, ctx);
  const Vector<2> y0 = Start(sys);
  NV_Ith_S(y, 0) = y0[0];
  NV_Ith_S(y, 1) = y0[1];
  void* mem = implicit ? ARKStepCreate(nullptr, Rhs, 0.0, y, ctx) : ARKStepCreate(Rhs, nullptr, 0.0, y, ctx);
  ARKStepSetUserData(mem, const_cast<OdeSystem<2>*>(&sys));
  ARKodeButcherTable b = implicit ? ARKodeButcherTable_LoadDIRKByName(table)
                                  : ARKodeButcherTable_LoadERKByName(table);
  EXPECT_NE(b, nullptr) << table;
  EXPECT_EQ(implicit ? ARKStepSetTables(mem, b->q, b->p, b, nullptr)
                     : ARKStepSetTables(mem, b->q, b->p, nullptr, b),
            0);
  ARKStepSetFixedStep(mem, h);
  ARKStepSetMaxNumSteps(mem, -1);
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  if (implicit) {
    A = SUNDenseMatrix(2, 2, ctx);
    LS = SUNLinSol_Dense(y, A, ctx);
    ARKStepSetLinearSolver(mem, LS, A);
    ARKStepSetJacFn(mem, Jac);
    ARKStepSStolerances(mem, 1e-12, 1e-14);
    ARKStepSetMaxNonlinIters(mem, 10);
    ARKStepSetDeduceImplicitRhs(mem, SUNTRUE);
  }
  ArkStepResult r;
  for (double t : times) {
    realtype reached = 0;
    ARKStepSetStopTime(mem, t);
    EXPECT_GE(ARKStepEvolve(mem, t, y, &reached, ARK_NORMAL), 0) << table << " t = " << t;
    r.y.emplace_back(NV_Ith_S(y, 0), NV_Ith_S(y, 1));
  }
  ARKStepGetNumSteps(mem, &r.steps);
  ARKStepGetNumRhsEvals(mem, &r.nfe, &r.nfi);
  if (implicit) ARKStepGetNumNonlinSolvIters(mem, &r.newton_iters);
  ARKodeButcherTable_Free(b);
  ARKStepFree(&mem);
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return r;
}

// --- ours ---------------------------------------------------------------------------

IntegratorOptions Options(const char* name, const char* table) {
  IntegratorOptions o;
  o.name = name;
  o.table = table;
  return o;
}

struct OurResult {
  std::vector<Vector<2>> y;
  RunStats stats;
};

OurResult RunOurs(const IntegratorOptions& o, const OdeSystem<2>& sys, const std::vector<double>& times) {
  // Any partition: a single-rate method ignores it (here kpr's split fast = {v}).
  auto integrator = MakeIntegrator<2>(o, sys, Partition{"split", 2, Bit(1)});
  integrator->Reset(0.0, Start(sys));
  OurResult r;
  for (double t : times) {
    EXPECT_TRUE(integrator->AdvanceTo(t)) << integrator->status().reason;
    r.y.push_back(integrator->y());
  }
  r.stats = integrator->stats();
  return r;
}

double MaxRelativeDifference(const std::vector<Vector<2>>& a, const std::vector<Vector<2>>& b) {
  double d = 0.0;
  for (size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).norm() / b[k].norm());
  return d;
}

double MaxError(const OdeSystem<2>& sys, const std::vector<Vector<2>>& y,
                const std::vector<double>& times) {
  double e = 0.0;
  for (size_t k = 0; k < y.size(); ++k)
    e = std::max(e, (y[k] - Exact(sys, times[k])).cwiseAbs().maxCoeff());
  return e;
}

struct TableCase {
  const char* ours;
  const char* sundials;
  int order;
  int stages;
};
constexpr TableCase kEsdirkTables[] = {{"esdirk32", "ARKODE_ARK324L2SA_DIRK_4_2_3", 3, 4},
                                       {"esdirk43", "ARKODE_ARK436L2SA_DIRK_6_3_4", 4, 6}};
constexpr TableCase kErkTables[] = {{"bs32", "ARKODE_BOGACKI_SHAMPINE_4_2_3", 3, 4},
                                    {"dp54", "ARKODE_DORMAND_PRINCE_7_4_5", 5, 7}};

TEST(Esdirk, FixedStepEqualsArkStepImplicitOnlyWithTheSameTable) {
  const std::vector<double> times = Grid(0.1, 10);
  for (const TableCase& c : kEsdirkTables)
    for (const OdeSystem<2>* sys : {static_cast<const OdeSystem<2>*>(&Kpr()),
                                    static_cast<const OdeSystem<2>*>(&Linear2())}) {
      SCOPED_TRACE(std::string(c.ours) + (sys == &Kpr() ? " on kpr" : " on linear2"));
      IntegratorOptions o = Options("esdirk", c.ours);
      o.h = 0.005;
      const OurResult ours = RunOurs(o, *sys, times);
      const ArkStepResult theirs = RunArkStep(*sys, c.sundials, true, 0.005, times);
      // linear2: Newton is exact after one iteration on both sides (measured 1.4e-15,
      // 1.6e-15).  kpr is nonlinear and the fixed-step Newton stops at rtol 1e-10 (mri-
      // adaptive's kFixedNewtonRtol; ARKStep here at 1e-12): measured 4.9e-13 (esdirk32),
      // 2.7e-12 (esdirk43) over 200 steps.
      EXPECT_LT(MaxRelativeDifference(ours.y, theirs.y), sys == &Kpr() ? 5e-12 : 1e-13);
      EXPECT_EQ(ours.stats.steps_slow, 200);
      EXPECT_EQ(ours.stats.steps_slow, theirs.steps);
      EXPECT_EQ(ours.stats.steps_fast, ours.stats.steps_slow);
      std::printf("%s: |ours - ARKStep| %.3g, Newton iterations %lld against ARKStep's %ld, "
                  "RHS calls %lld against %ld\n", c.ours, MaxRelativeDifference(ours.y, theirs.y),
                  static_cast<long long>(ours.stats.linear_solves), theirs.newton_iters,
                  static_cast<long long>(ours.stats.rhs_calls_full), theirs.nfi);
      // One call for the explicit first stage per step (fixed steps keep no FSAL), one
      // per Newton iteration; a fresh Jacobian every 20 steps, each factorised.
      EXPECT_EQ(ours.stats.rhs_calls_full, ours.stats.steps_slow + ours.stats.linear_solves);
      EXPECT_GE(ours.stats.linear_solves, (c.stages - 1) * ours.stats.steps_slow);
      EXPECT_EQ(ours.stats.jacobian_evals, 10);
      EXPECT_EQ(ours.stats.linear_setups, 10);
      EXPECT_EQ(ours.stats.convergence_failures, 0);
      EXPECT_EQ(ours.stats.rhs_calls_slow + ours.stats.rhs_calls_fast, 0);
      EXPECT_EQ(theirs.nfe, 0);
    }
}

TEST(ErkAdaptive, FixedStepEqualsArkStepExplicitOnlyWithTheSameTable) {
  const std::vector<double> times = Grid(0.1, 10);
  for (const TableCase& c : kErkTables)
    for (const OdeSystem<2>* sys : {static_cast<const OdeSystem<2>*>(&Kpr()),
                                    static_cast<const OdeSystem<2>*>(&Linear2())}) {
      SCOPED_TRACE(std::string(c.ours) + (sys == &Kpr() ? " on kpr" : " on linear2"));
      IntegratorOptions o = Options("erk-adaptive", c.ours);
      o.h = 0.002;
      const OurResult ours = RunOurs(o, *sys, times);
      const ArkStepResult theirs = RunArkStep(*sys, c.sundials, false, 0.002, times);
      EXPECT_LT(MaxRelativeDifference(ours.y, theirs.y), 1e-13);  // measured <= 2e-15
      EXPECT_EQ(ours.stats.steps_slow, 500);
      EXPECT_EQ(ours.stats.steps_slow, theirs.steps);
      // Every stage evaluated at a fixed step: S calls per step, no Newton.
      EXPECT_EQ(ours.stats.rhs_calls_full, c.stages * ours.stats.steps_slow);
      std::printf("%s: |ours - ARKStep| %.3g, RHS calls %lld against ARKStep's %ld\n", c.ours,
                  MaxRelativeDifference(ours.y, theirs.y),
                  static_cast<long long>(ours.stats.rhs_calls_full), theirs.nfe);
      EXPECT_EQ(ours.stats.jacobian_evals + ours.stats.linear_solves + ours.stats.linear_setups, 0);
      EXPECT_EQ(theirs.nfi, 0);
    }
}

// Observed order at fixed steps on kpr (t in [0, 1]): h = 0.005 and 0.0025 (dp54: 0.0025
// and 0.00125, errors 3.8e-9 and 1.1e-10); at h = 0.02 -> 0.01 every table is still
// pre-asymptotic on kpr's stiff coupling (G = -100; ratios 2^6.7 to 2^7.7).
TEST(SingleRateBaselines, ObservedOrdersOnKpr) {
  const std::vector<double> times = Grid(0.1, 10);
  auto error_at = [&](const char* name, const char* table, double h) {
    IntegratorOptions o = Options(name, table);
    o.h = h;
    return MaxError(Kpr(), RunOurs(o, Kpr(), times).y, times);
  };
  for (const TableCase& c : kEsdirkTables) {
    const double e1 = error_at("esdirk", c.ours, 0.005), e2 = error_at("esdirk", c.ours, 0.0025);
    EXPECT_NEAR(std::log2(e1 / e2), c.order, 0.3) << c.ours << ": " << e1 << ", " << e2;
  }
  for (const TableCase& c : kErkTables) {
    const double h = c.order == 5 ? 0.0025 : 0.005;
    const double e1 = error_at("erk-adaptive", c.ours, h), e2 = error_at("erk-adaptive", c.ours, h / 2);
    EXPECT_NEAR(std::log2(e1 / e2), c.order, 0.3) << c.ours << ": " << e1 << ", " << e2;
  }
}

// Adaptive: error against rtol = atol from 1e-4 to 1e-8 on kpr; the RHS calls per
// attempt as the code promises (one after each output time, S - 1 per attempt for
// erk: FSAL; esdirk one per Newton iteration).
TEST(SingleRateBaselines, ErrorIsProportionalToToleranceAndCountersAddUp) {
  const std::vector<double> tols = {1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
  const std::vector<double> times = Grid(0.1, 20);
  const std::int64_t outputs = static_cast<std::int64_t>(times.size());
  struct Case { const char* name; TableCase table; };
  const Case cases[] = {{"esdirk", kEsdirkTables[0]}, {"esdirk", kEsdirkTables[1]},
                        {"erk-adaptive", kErkTables[0]}, {"erk-adaptive", kErkTables[1]}};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.name) + " " + c.table.ours);
    const bool implicit = std::string(c.name) == "esdirk";
    std::vector<double> err;
    for (double tol : tols) {
      IntegratorOptions o = Options(c.name, c.table.ours);
      o.rtol = o.atol = tol;
      const OurResult r = RunOurs(o, Kpr(), times);
      err.push_back(MaxError(Kpr(), r.y, times));
      const RunStats& s = r.stats;
      EXPECT_EQ(s.steps_fast, s.steps_slow);
      EXPECT_EQ(s.error_test_failures, s.steps_fast_rejected);
      EXPECT_EQ(s.steps_slow_rejected, 0);
      const std::int64_t attempts = s.steps_slow + s.steps_fast_rejected;
      if (implicit) {
        EXPECT_EQ(s.rhs_calls_full, outputs + s.linear_solves);
        EXPECT_GE(s.linear_solves, (c.table.stages - 1) * attempts);
        EXPECT_GT(s.jacobian_evals, 0);
        EXPECT_GE(s.linear_setups, s.jacobian_evals);
      } else {
        // One call per output interval (K_0 at its start), S - 1 per attempt (FSAL),
        // and ARKODE's first-step estimate (arkHin) once at the start: at most
        // H0_ITERS = 4 calls, none again at later output times (the step carries over).
        const std::int64_t first_step_calls =
            s.rhs_calls_full - (outputs + (c.table.stages - 1) * attempts);
        EXPECT_GE(first_step_calls, 0);
        EXPECT_LE(first_step_calls, 4);
        EXPECT_EQ(s.jacobian_evals + s.linear_solves + s.linear_setups, 0);
      }
      EXPECT_LT(err.back(), 100 * tol) << "tol " << tol;
    }
    const double slope = testing::LogLogSlope(tols, err);
    std::printf("%s %s: slope of log error against log tol %.3g, error / tol %.3g to %.3g\n",
                c.name, c.table.ours, slope, err.front() / tols.front(), err.back() / tols.back());
    EXPECT_GT(slope, 0.75);
    EXPECT_LT(slope, 1.35);
  }
}

std::string ErrorOf(const IntegratorOptions& o) {
  try {
    MakeIntegrator<2>(o, Kpr(), Partition{"none", 2, 0});
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SingleRateBaselines, BadOptionsAreOneLineErrorsNamingTheField) {
  IntegratorOptions o = Options("esdirk", "bs32");
  EXPECT_NE(ErrorOf(o).find("integrator.table"), std::string::npos) << ErrorOf(o);
  EXPECT_NE(ErrorOf(o).find("esdirk43"), std::string::npos) << ErrorOf(o);
  o.table = "ARK436L2SA";  // SUNDIALS' pair name for the same table
  EXPECT_EQ(ErrorOf(o), "(no error)");
  o.linear_solver = "klu";
  EXPECT_NE(ErrorOf(o).find("integrator.linear_solver"), std::string::npos) << ErrorOf(o);
  o = Options("erk-adaptive", "rk4");  // no embedding: fixed step only
  EXPECT_NE(ErrorOf(o).find("integrator.table"), std::string::npos) << ErrorOf(o);
  o.h = 0.01;
  EXPECT_EQ(ErrorOf(o), "(no error)");
  o.rtol = 1e-6;
  EXPECT_NE(ErrorOf(o).find("integrator.rtol"), std::string::npos) << ErrorOf(o);
  for (const auto& msg : {ErrorOf(o)}) EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

}  // namespace
}  // namespace quadmr
