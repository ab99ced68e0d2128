// mri-adaptive (methods/mri_adaptive.h), verified three ways (issue 21):
//   - its tables: the method rows equal SUNDIALS 6.4.1's couplings (ERK33a, ERK45a
//     loaded; ERK22b built from the Heun-Euler table), every row is consistent, the
//     inner pairs equal SUNDIALS' ERK tables;
//   - control off, same H, m and tables: it reproduces arkode-mri (MRIStep 6.4.1) on kpr
//     to 1e-12 relative;
//   - observed orders on kpr: 2, 3, 4 for the method rows, 1, 2, 3 for the embeddings;
//   - adaptive: the error follows the tolerance (slope of log error against log tol)
//     from 1e-3 to 1e-8 on kpr and quadrotor-rotors; counters and bad options.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include <arkode/arkode_butcher_dirk.h>
#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_mristep.h>
#include <cmath>
#include <cstdio>
#include <vector>

#include "kpr_setup.h"
#include "methods/mri_adaptive.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"

namespace quadmr {
namespace {

using kpr_setup::Kpr;
using kpr_setup::KprSplit;

void ExpectMethodRowsEqual(const MriGarkCoupling& ours, MRIStepCoupling theirs) {
  ASSERT_NE(theirs, nullptr);
  ASSERT_EQ(ours.stages, theirs->stages) << ours.name;
  ASSERT_LE(theirs->nmat, ours.nmat) << ours.name;
  EXPECT_EQ(ours.order, theirs->q) << ours.name;
  for (int i = 0; i < ours.stages; ++i) {
    EXPECT_NEAR(ours.c[i], theirs->c[i], 1e-15) << ours.name << " c" << i;
    for (int k = 0; k < ours.nmat; ++k)
      for (int j = 0; j < ours.stages; ++j) {
        const double w = k < theirs->nmat ? theirs->W[k][i][j] : 0.0;
        EXPECT_NEAR(ours.W[k][i][j], w, 1e-15 * std::max(1.0, std::abs(w)))
            << ours.name << " W" << k << "[" << i << "][" << j << "]";
      }
  }
  MRIStepCoupling_Free(theirs);
}

TEST(MriAdaptiveTables, MethodRowsEqualSundials641Couplings) {
  ExpectMethodRowsEqual(*FindMriGarkCoupling("ERK33a"),
                        MRIStepCoupling_LoadTable(ARKODE_MRI_GARK_ERK33a));
  ExpectMethodRowsEqual(*FindMriGarkCoupling("ERK45a"),
                        MRIStepCoupling_LoadTable(ARKODE_MRI_GARK_ERK45a));
  // ERK22b is not in 6.4.1: SUNDIALS 7.2 builds it from the Heun-Euler table.
  ARKodeButcherTable heun = ARKodeButcherTable_LoadERK(ARKODE_HEUN_EULER_2_1_2);
  ExpectMethodRowsEqual(*FindMriGarkCoupling("ERK22b"), MRIStepCoupling_MIStoMRI(heun, 2, 1));
  ARKodeButcherTable_Free(heun);
}

// Every row (stages and the embedding) advances the slow part by its interval:
// sum_j sum_k W^k_ij / (k + 1) = dc_i (the embedding's dc is 1 - c_{s-2}).
TEST(MriAdaptiveTables, EveryRowIsConsistent) {
  for (const auto& cp : MriGarkCouplings()) {
    for (int i = 1; i <= cp.stages; ++i) {
      double sum = 0.0;
      for (int k = 0; k < cp.nmat; ++k)
        for (int j = 0; j < cp.stages; ++j) sum += cp.W[k][i][j] / (k + 1);
      const double dc = i < cp.stages ? cp.c[i] - cp.c[i - 1] : 1.0 - cp.c[cp.stages - 2];
      EXPECT_NEAR(sum, dc, 1e-14) << cp.name << " row " << i;
      // An explicit row uses the stages before it only (the embedding: up to s-2).
      const int last = i < cp.stages ? i - 1 : cp.stages - 2;
      for (int k = 0; k < cp.nmat; ++k)
        for (int j = last + 1; j < cp.stages; ++j)
          EXPECT_EQ(cp.W[k][i][j], 0.0) << cp.name << " row " << i << " col " << j;
    }
  }
  EXPECT_EQ(FindMriGarkCoupling("ARKODE_MRI_GARK_ERK45a"), FindMriGarkCoupling("ERK45a"));
  EXPECT_EQ(FindMriGarkCoupling("ERK99"), nullptr);
}

TEST(MriAdaptiveTables, InnerPairsEqualSundialsErkTables) {
  const std::pair<const char*, int> pairs[] = {{"bs32", ARKODE_BOGACKI_SHAMPINE_4_2_3},
                                               {"dp54", ARKODE_DORMAND_PRINCE_7_4_5}};
  for (const auto& [name, id] : pairs) {
    const InnerRkTable& t = *FindInnerRkTable(name);
    ARKodeButcherTable b = ARKodeButcherTable_LoadERK(static_cast<ARKODE_ERKTableID>(id));
    ASSERT_EQ(t.stages, b->stages) << name;
    EXPECT_EQ(t.order, b->q) << name;
    EXPECT_EQ(t.embedding_order, b->p) << name;
    for (int i = 0; i < t.stages; ++i) {
      EXPECT_NEAR(t.c[i], b->c[i], 1e-15) << name;
      EXPECT_NEAR(t.b[i], b->b[i], 1e-15) << name;
      EXPECT_NEAR(t.bhat[i], b->d[i], 1e-15) << name;
      for (int j = 0; j < t.stages; ++j) EXPECT_NEAR(t.A[i][j], b->A[i][j], 1e-14) << name;
    }
    ARKodeButcherTable_Free(b);
  }
}

// SUNDIALS 7.x's default order-2 and order-4 ERK tables (ralston21 = ARKODE_RALSTON_3_1_2,
// ss43 = ARKODE_SOFRONIOU_SPALETTA_5_3_4) are not in 6.4.1: their Butcher order
// conditions, to the order and no further, with FSAL rows.
TEST(MriAdaptiveTables, Sundials7DefaultErkTablesHaveTheirOrders) {
  // Residuals of the conditions of order 1..4 for weights w over a table.
  auto residuals = [](const InnerRkTable& t, const std::array<double, InnerRkTable::kMaxStages>& w,
                      int order) {
    const int S = t.stages;
    std::vector<double> c(S), Ac(S, 0.0), Ac2(S, 0.0), AAc(S, 0.0);
    for (int i = 0; i < S; ++i) c[i] = t.c[i];
    for (int i = 0; i < S; ++i)
      for (int j = 0; j < S; ++j) Ac[i] += t.A[i][j] * c[j], Ac2[i] += t.A[i][j] * c[j] * c[j];
    for (int i = 0; i < S; ++i)
      for (int j = 0; j < S; ++j) AAc[i] += t.A[i][j] * Ac[j];
    auto sum = [&](auto term, double exact) {
      double v = 0.0;
      for (int i = 0; i < S; ++i) v += w[i] * term(i);
      return std::abs(v - exact);
    };
    std::vector<double> r;
    r.push_back(sum([](int) { return 1.0; }, 1.0));
    if (order >= 2) r.push_back(sum([&](int i) { return c[i]; }, 0.5));
    if (order >= 3) {
      r.push_back(sum([&](int i) { return c[i] * c[i]; }, 1.0 / 3.0));
      r.push_back(sum([&](int i) { return Ac[i]; }, 1.0 / 6.0));
    }
    if (order >= 4) {
      r.push_back(sum([&](int i) { return c[i] * c[i] * c[i]; }, 0.25));
      r.push_back(sum([&](int i) { return c[i] * Ac[i]; }, 0.125));
      r.push_back(sum([&](int i) { return Ac2[i]; }, 1.0 / 12.0));
      r.push_back(sum([&](int i) { return AAc[i]; }, 1.0 / 24.0));
    }
    return r;
  };
  auto max_of = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  for (const char* name : {"ralston21", "ss43"}) {
    const InnerRkTable& t = *FindInnerRkTable(name);
    ASSERT_FALSE(t.implicit) << name;
    for (int i = 0; i < t.stages; ++i) {
      double row = 0.0;
      for (int j = 0; j < i; ++j) row += t.A[i][j];
      EXPECT_NEAR(row, t.c[i], 1e-15) << name << " row " << i;
      for (int j = i; j < t.stages; ++j) EXPECT_EQ(t.A[i][j], 0.0) << name;
    }
    EXPECT_TRUE(t.fsal) << name;
    for (int j = 0; j < t.stages; ++j) EXPECT_EQ(t.A[t.stages - 1][j], t.b[j]) << name;
    EXPECT_LT(max_of(residuals(t, t.b, t.order)), 1e-15) << name;
    EXPECT_LT(max_of(residuals(t, t.bhat, t.embedding_order)), 1e-15) << name << " embedding";
    EXPECT_GT(max_of(residuals(t, t.bhat, t.embedding_order + 1)), 1e-3) << name << " embedding";
    if (t.order < 4) {
      EXPECT_GT(max_of(residuals(t, t.b, t.order + 1)), 1e-3) << name;
    }
  }
  EXPECT_EQ(FindInnerRkTable("ralston21")->order, 2);
  EXPECT_EQ(FindInnerRkTable("ss43")->order, 4);
}

// The adaptive inner table by the coupling's order, as SUNDIALS 7.x's ERKStep with
// ARKodeSetOrder(q); fast_rtol defaults to rtol.
TEST(MriAdaptiveTables, AdaptiveInnerDefaultsAreSundials7ErkDefaultsByOrder) {
  const std::pair<const char*, const char*> expected[] = {
      {"ERK22b", "ralston21"}, {"ERK33a", "bs32"}, {"ERK45a", "ss43"}};
  for (const auto& [coupling, table] : expected) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.coupling = coupling;
    o.rtol = 1e-5;
    const MriAdaptiveSettings s = ParseMriAdaptive(o);
    EXPECT_EQ(s.inner->name, table) << coupling;
    EXPECT_EQ(s.fast_rtol, 1e-5) << coupling;
    o.fast_rtol = 1e-7;
    EXPECT_EQ(ParseMriAdaptive(o).fast_rtol, 1e-7) << coupling;
  }
}

TEST(MriAdaptiveTables, ImplicitInnerPairsEqualSundialsDirkTables) {
  const std::pair<const char*, int> pairs[] = {{"esdirk32", ARKODE_ARK324L2SA_DIRK_4_2_3},
                                               {"esdirk43", ARKODE_ARK436L2SA_DIRK_6_3_4}};
  for (const auto& [name, id] : pairs) {
    const InnerRkTable& t = *FindInnerRkTable(name);
    ARKodeButcherTable b = ARKodeButcherTable_LoadDIRK(static_cast<ARKODE_DIRKTableID>(id));
    ASSERT_TRUE(t.implicit) << name;
    ASSERT_EQ(t.stages, b->stages) << name;
    EXPECT_EQ(t.order, b->q) << name;
    EXPECT_EQ(t.embedding_order, b->p) << name;
    for (int i = 0; i < t.stages; ++i) {
      EXPECT_EQ(t.c[i], b->c[i]) << name;
      EXPECT_EQ(t.b[i], b->b[i]) << name;
      EXPECT_EQ(t.bhat[i], b->d[i]) << name;
      for (int j = 0; j < t.stages; ++j) EXPECT_EQ(t.A[i][j], b->A[i][j]) << name;
    }
    // What the driver relies on: an explicit first stage and a stiffly accurate last
    // row, so FSAL holds.
    EXPECT_EQ(t.A[0][0], 0.0) << name;
    EXPECT_EQ(t.c[t.stages - 1], 1.0) << name;
    EXPECT_TRUE(t.fsal) << name;
    ARKodeButcherTable_Free(b);
  }
}

IntegratorOptions Fixed(const std::string& coupling, double H, int m, const std::string& inner) {
  IntegratorOptions o;
  o.name = "mri-adaptive";
  o.coupling = coupling;
  o.H = H;
  o.m = m;
  o.inner_table = inner;
  return o;
}

// Runs kpr from its exact initial state to each of `times`; the states reached.
std::vector<Vector<2>> RunKpr(Integrator<2>& integrator, const std::vector<double>& times) {
  integrator.Reset(0.0, Kpr().Exact(0.0));
  std::vector<Vector<2>> out;
  for (double t : times) {
    EXPECT_TRUE(integrator.AdvanceTo(t)) << integrator.status().reason;
    out.push_back(integrator.y());
  }
  return out;
}

std::vector<double> Grid(double dt, int n) {
  std::vector<double> t;
  for (int k = 1; k <= n; ++k) t.push_back(k * dt);
  return t;
}

double MaxError(const std::vector<Vector<2>>& y, const std::vector<double>& times) {
  double e = 0.0;
  for (size_t k = 0; k < y.size(); ++k)
    e = std::max(e, (y[k] - Kpr().Exact(times[k])).cwiseAbs().maxCoeff());
  return e;
}

// Control off, the same H, m and inner table: MRIStep 6.4.1 to rounding.  m = 10 makes
// ERK33a's inner stepper shorten its last step in each stage interval (dc m = 10/3).
TEST(MriAdaptive, ControlOffReproducesArkodeMri641OnKpr) {
  struct Case { const char* coupling; const char* inner; };
  for (const Case c : {Case{"ERK33a", "rk3"}, Case{"ERK45a", "rk4"}}) {
    const double H = 0.01;
    const int m = 10;
    auto ours = MakeIntegrator<2>(Fixed(c.coupling, H, m, c.inner), Kpr(), KprSplit());
    auto theirs = MakeIntegrator<2>(
        kpr_setup::Mri(std::string("MRI_GARK_") + c.coupling, H, m, c.inner), Kpr(), KprSplit());
    const std::vector<double> times = Grid(0.1, 20);  // t in [0, 2]
    const auto a = RunKpr(*ours, times);
    const auto b = RunKpr(*theirs, times);
    double worst = 0.0;
    for (size_t k = 0; k < a.size(); ++k) worst = std::max(worst, (a[k] - b[k]).norm() / b[k].norm());
    EXPECT_LT(worst, 1e-12) << c.coupling;
    EXPECT_GT(MaxError(b, times), 1e3 * worst) << "agreement far inside the method error";
    EXPECT_EQ(ours->stats().steps_slow, theirs->stats().steps_slow) << c.coupling;
    EXPECT_EQ(ours->stats().steps_fast, theirs->stats().steps_fast) << c.coupling;
    EXPECT_EQ(ours->stats().steps_slow_rejected, 0);
  }
}

// Error at t = 1 over a halving of H (m fixed, so h = H/m halves too; the inner table's
// order is >= the coupling's), with the method rows and with the embedding propagated.
double KprFixedError(const MriGarkCoupling& cp, double H, bool embedding) {
  MriAdaptiveSettings s;
  s.coupling = &cp;
  s.inner = FindInnerRkTable("rk4");
  s.controller = MriController::kOff;
  s.H = H;
  s.m = 5;
  s.propagate_embedding = embedding;
  MriAdaptive<2> integrator(Kpr(), KprSplit(), s);
  const std::vector<double> times = Grid(0.1, 10);
  return MaxError(RunKpr(integrator, times), times);
}

TEST(MriAdaptive, ObservedOrdersOfMethodsAndEmbeddingsOnKpr) {
  for (const auto& cp : MriGarkCouplings()) {
    for (bool embedding : {false, true}) {
      // kpr's slow part is stiff (G = -100): the embeddings reach their asymptotic
      // order only below H ~ 0.002 (at H = 0.01 ERK33a's looks like 2.5, ERK45a's 3.7).
      const double e1 = KprFixedError(cp, 0.00125, embedding);
      const double e2 = KprFixedError(cp, 0.000625, embedding);
      const double order = std::log2(e1 / e2);
      const int expected = embedding ? cp.embedding_order : cp.order;
      EXPECT_NEAR(order, expected, 0.3)
          << cp.name << (embedding ? " embedding" : "") << ": errors " << e1 << ", " << e2;
    }
  }
}

// Least-squares slope of log error against log tol.
double Slope(const std::vector<double>& tol, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(tol.size());
  for (size_t k = 0; k < tol.size(); ++k) {
    const double x = std::log10(tol[k]), y = std::log10(err[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

const std::vector<double> kTolerances = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};

// Both controllers; htol also moves the fast tolerance factor.  Since issue 33 it is
// MRIHTol with SUNDIALS' defaults (the fast error accumulated as the maximum inner
// estimate, bias 1): on kpr that never asks for a tighter fast tolerance, so the factor
// stays above 1/2 (before, the sum of the inner estimates with bias 1.5 tightened it
// below 1/2 with bs32; the issue found SUNDIALS leaves it as it is).
TEST(MriAdaptive, ErrorIsProportionalToToleranceOnKpr) {
  bool htol_tightened = false;
  for (const char* controller : {"decoupled", "htol"})
    for (const auto& cp : MriGarkCouplings()) {
      SCOPED_TRACE(std::string(controller) + " " + cp.name);
      std::vector<double> err;
      for (double tol : kTolerances) {
        IntegratorOptions o;
        o.name = "mri-adaptive";
        o.coupling = cp.name;
        o.controller = controller;
        o.rtol = o.atol = tol;
        auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
        const std::vector<double> times = Grid(0.1, 20);
        err.push_back(MaxError(RunKpr(*integrator, times), times));
        const RunStats& s = integrator->stats();
        EXPECT_GT(s.steps_fast, s.steps_slow);
        EXPECT_EQ(s.error_test_failures, s.steps_slow_rejected + s.steps_fast_rejected);
        const double factor = dynamic_cast<const MriAdaptive<2>&>(*integrator).tolerance_factor();
        if (std::string(controller) == "htol") {
          EXPECT_LE(factor, 1.0);
          EXPECT_GE(factor, 1e-5);
          htol_tightened = htol_tightened || factor < 0.5;
        } else {
          EXPECT_EQ(factor, 1.0);
        }
      }
      const double slope = Slope(kTolerances, err);
      EXPECT_GT(slope, 0.75);
      EXPECT_LT(slope, 1.25);
      for (size_t k = 0; k < err.size(); ++k)
        EXPECT_LT(err[k], 100 * kTolerances[k]) << "tol " << kTolerances[k];
    }
  EXPECT_FALSE(htol_tightened);
}

TEST(MriAdaptive, ErrorIsProportionalToToleranceOnQuadrotorRotors) {
  const Registry reg = Registry::BuiltIn();
  const Config c = ParseConfig(reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors",
                                                                   "t_final=1"}));
  const auto problem = BuildProblem(reg, c);
  const Partition rotors = reg.partition("quadrotor-rotors", "rotors");
  IntegratorOptions ref;
  ref.name = "cvode";
  ref.rtol = ref.atol = 1e-12;
  const RunResult exact = problem->Simulate(ref, rotors, 0.1);
  ASSERT_TRUE(exact.status.ok) << exact.status.reason;
  const Eigen::ArrayXd scale = exact.y.cwiseAbs().colwise().maxCoeff().transpose().array() + 1e-3;
  for (const char* controller : {"decoupled", "htol"}) {
  SCOPED_TRACE(controller);
  std::vector<double> err;
  for (double tol : kTolerances) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.controller = controller;
    o.rtol = o.atol = tol;
    const RunResult r = problem->Simulate(o, rotors, 0.1);
    ASSERT_TRUE(r.status.ok) << r.status.reason;
    ASSERT_EQ(r.y.rows(), exact.y.rows());
    double e = 0.0;
    for (Eigen::Index k = 0; k < r.y.rows(); ++k)
      e = std::max(e, ((r.y.row(k) - exact.y.row(k)).transpose().array() / scale).abs().maxCoeff());
    err.push_back(e);
  }
  const double slope = Slope(kTolerances, err);
  EXPECT_GT(slope, 0.75);
  EXPECT_LT(slope, 1.25);
  }
}

// --- inner = dirk: the implicit inner method for a stiff fast group ------------------

// Error at t = 1 of ERK45a (order 4) at control off with m fixed inner steps of an
// implicit table: with the inner error dominant the observed order is the table's.
double KprDirkFixedError(const char* coupling, const char* table, double H, int m) {
  MriAdaptiveSettings s;
  s.coupling = FindMriGarkCoupling(coupling);
  s.inner = FindInnerRkTable(table);
  s.controller = MriController::kOff;
  s.H = H;
  s.m = m;
  MriAdaptive<2> integrator(Kpr(), KprSplit(), s);
  const std::vector<double> times = Grid(0.1, 10);
  const double e = MaxError(RunKpr(integrator, times), times);
  const RunStats& st = integrator.stats();
  EXPECT_GT(st.jacobian_evals, 0);
  EXPECT_GT(st.linear_setups, 0);
  EXPECT_GE(st.linear_solves, st.steps_fast) << "at least one Newton iteration per step";
  EXPECT_EQ(st.convergence_failures, 0);
  return e;
}

TEST(MriAdaptiveDirk, ObservedOrderOfTheImplicitInnerTablesOnKpr) {
  struct Case { const char* coupling; const char* table; int m; int order; };
  for (const Case c : {Case{"ERK45a", "esdirk32", 1, 3}, Case{"ERK45a", "esdirk43", 1, 4}}) {
    const double e1 = KprDirkFixedError(c.coupling, c.table, 0.005, c.m);
    const double e2 = KprDirkFixedError(c.coupling, c.table, 0.0025, c.m);
    EXPECT_NEAR(std::log2(e1 / e2), c.order, 0.3)
        << c.coupling << " / " << c.table << ": errors " << e1 << ", " << e2;
  }
}

// Without fast states the inner solves only integrate the forcing polynomial, which
// every table does exactly: dirk equals erk to rounding, with no Newton and no Jacobian.
TEST(MriAdaptiveDirk, WithoutFastStatesItIsTheExplicitInnerMethod) {
  const Partition none{"none", 2, 0};
  for (const char* coupling : {"ERK33a", "ERK45a"}) {
    MriAdaptiveSettings s;
    s.coupling = FindMriGarkCoupling(coupling);
    s.controller = MriController::kOff;
    s.H = 0.001;
    s.m = 2;
    s.inner = FindInnerRkTable("rk4");
    MriAdaptive<2> erk(Kpr(), none, s);
    s.inner = FindInnerRkTable("esdirk43");
    MriAdaptive<2> dirk(Kpr(), none, s);
    const std::vector<double> times = Grid(0.1, 5);
    const auto a = RunKpr(erk, times), b = RunKpr(dirk, times);
    for (size_t k = 0; k < a.size(); ++k)
      EXPECT_LT((a[k] - b[k]).norm(), 1e-13 * a[k].norm()) << coupling << " t = " << times[k];
    EXPECT_EQ(dirk.stats().jacobian_evals, 0);
    EXPECT_EQ(dirk.stats().linear_solves, 0);
  }
}

TEST(MriAdaptiveDirk, ErrorIsProportionalToToleranceOnKpr) {
  for (const char* coupling : {"ERK33a", "ERK45a"}) {
    SCOPED_TRACE(coupling);
    std::vector<double> err;
    for (double tol : kTolerances) {
      IntegratorOptions o;
      o.name = "mri-adaptive";
      o.coupling = coupling;
      o.inner = "dirk";
      o.rtol = o.atol = tol;
      auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
      const std::vector<double> times = Grid(0.1, 20);
      err.push_back(MaxError(RunKpr(*integrator, times), times));
      const RunStats& s = integrator->stats();
      EXPECT_GT(s.steps_fast, s.steps_slow);
      EXPECT_GT(s.linear_solves, 0);
      EXPECT_EQ(s.error_test_failures, s.steps_slow_rejected + s.steps_fast_rejected);
    }
    const double slope = Slope(kTolerances, err);
    EXPECT_GT(slope, 0.75);
    EXPECT_LT(slope, 1.25);
    for (size_t k = 0; k < err.size(); ++k)
      EXPECT_LT(err[k], 100 * kTolerances[k]) << "tol " << kTolerances[k];
  }
}

// quadrotor-rotors with a stiff rotor lag (tau_m = 0.5 ms, separation ~140): the CVODE
// reference, and the scaled max error of a run against it on the 0.1 s grid.
struct StiffRotors {
  static constexpr double kTau = 0.0005;
  Registry reg = Registry::BuiltIn();
  std::unique_ptr<Problem> problem = BuildProblem(
      reg, ParseConfig(reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors", "t_final=1",
                                                           "params.tau_m=0.0005"})));
  Partition rotors = reg.partition("quadrotor-rotors", "rotors");
  RunResult exact = [this] {
    IntegratorOptions ref;
    ref.name = "cvode";
    ref.rtol = ref.atol = 1e-12;
    return problem->Simulate(ref, rotors, 0.1);
  }();
  double Error(const RunResult& r) const {
    const Eigen::ArrayXd scale =
        exact.y.cwiseAbs().colwise().maxCoeff().transpose().array() + 1e-3;
    double e = 0.0;
    for (Eigen::Index k = 0; k < r.y.rows(); ++k)
      e = std::max(e, ((r.y.row(k) - exact.y.row(k)).transpose().array() / scale).abs().maxCoeff());
    return e;
  }
};

// Fixed inner steps H = 0.01, m = 2, so one step per ERK33a stage, h = H/3 = 6.7 tau_m: outside the explicit tables' stability
// interval on the rotor lag (|h lambda| = 10 > 2.5), inside the L-stable ESDIRK's.
TEST(MriAdaptiveDirk, StableWithFixedInnerStepsTenTimesTauOnStiffRotors) {
  StiffRotors sr;
  ASSERT_TRUE(sr.exact.status.ok) << sr.exact.status.reason;
  auto fixed = [&](const char* inner) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.inner = inner;
    o.H = 0.01;
    o.m = 2;
    return sr.problem->Simulate(o, sr.rotors, 0.1);
  };
  const RunResult erk = fixed("erk"), dirk = fixed("dirk");
  // The explicit inner method blows up (or is far off).
  EXPECT_TRUE(!erk.status.ok || sr.Error(erk) > 1.0) << sr.Error(erk);
  ASSERT_TRUE(dirk.status.ok) << dirk.status.reason;
  EXPECT_LT(sr.Error(dirk), 3e-2);  // measured 0.015: one inner step per stage
  // 100 slow steps of ERK33a's 3 stage intervals, one inner step each (ceil(m dc) = 1).
  EXPECT_EQ(dirk.stats.steps_fast, 100 * 3);
}

// Adaptive at rtol = atol = 1e-3: the dirk inner steps follow accuracy, far above the
// explicit bound h < ~2.5 tau_m, and the explicit pair needs several times more steps
// (measured: 109 against 1430, mean dirk step 24 tau_m; at 1e-6 953 against 1894, the
// dirk step then set by accuracy at 2.8 tau_m).
TEST(MriAdaptiveDirk, AdaptiveInnerStepsFarAboveTauOnStiffRotors) {
  StiffRotors sr;
  ASSERT_TRUE(sr.exact.status.ok) << sr.exact.status.reason;
  auto adaptive = [&](const char* inner) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.inner = inner;
    o.rtol = o.atol = 1e-3;
    return sr.problem->Simulate(o, sr.rotors, 0.1);
  };
  const RunResult erk = adaptive("erk"), dirk = adaptive("dirk");
  ASSERT_TRUE(erk.status.ok) << erk.status.reason;
  ASSERT_TRUE(dirk.status.ok) << dirk.status.reason;
  // ERK33a's inner solves cover 4/3 of the span per slow step (the embedding's third).
  const double mean_h = (4.0 / 3.0) * 1.0 / static_cast<double>(dirk.stats.steps_fast);
  EXPECT_GT(mean_h, 10 * StiffRotors::kTau) << dirk.stats.steps_fast << " inner steps";
  EXPECT_GT(erk.stats.steps_fast, 5 * dirk.stats.steps_fast);
  EXPECT_LT(sr.Error(dirk), 1e-2);
  EXPECT_LE(sr.Error(dirk), sr.Error(erk));
  EXPECT_GT(dirk.stats.jacobian_evals, 0);
  EXPECT_GE(dirk.stats.linear_solves, dirk.stats.steps_fast);
  std::printf("stiff rotors, tol 1e-3: erk %lld inner steps (%lld rejected), error %.3g; "
              "dirk %lld (%lld rejected, %lld Newton iterations, %lld Jacobians, %lld "
              "convergence failures), error %.3g; slow steps %lld / %lld\n",
              static_cast<long long>(erk.stats.steps_fast),
              static_cast<long long>(erk.stats.steps_fast_rejected), sr.Error(erk),
              static_cast<long long>(dirk.stats.steps_fast),
              static_cast<long long>(dirk.stats.steps_fast_rejected),
              static_cast<long long>(dirk.stats.linear_solves),
              static_cast<long long>(dirk.stats.jacobian_evals),
              static_cast<long long>(dirk.stats.convergence_failures), sr.Error(dirk),
              static_cast<long long>(erk.stats.steps_slow),
              static_cast<long long>(dirk.stats.steps_slow));
}

TEST(MriAdaptiveDirk, ErrorIsProportionalToToleranceOnStiffRotors) {
  StiffRotors sr;
  ASSERT_TRUE(sr.exact.status.ok) << sr.exact.status.reason;
  std::vector<double> err;
  for (double tol : kTolerances) {
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.inner = "dirk";
    o.rtol = o.atol = tol;
    const RunResult r = sr.problem->Simulate(o, sr.rotors, 0.1);
    ASSERT_TRUE(r.status.ok) << r.status.reason;
    err.push_back(sr.Error(r));
  }
  const double slope = Slope(kTolerances, err);
  EXPECT_GT(slope, 0.75) << ::testing::PrintToString(err);
  EXPECT_LT(slope, 1.25) << ::testing::PrintToString(err);
}

// --- ERK45a on a stiff fast group (the documented limitation, README) ----------------
//
// quadrotor-rotors at rotor lag tau_m, t in [0, 1].  Its scaled error as StiffRotors.
struct Rotors {
  explicit Rotors(double tau)
      : problem(BuildProblem(reg, ParseConfig(reg, LoadConfigTable(std::nullopt, {
                                                       "model=quadrotor-rotors", "t_final=1",
                                                       "params.tau_m=" + std::to_string(tau)})))) {}
  Registry reg = Registry::BuiltIn();
  std::unique_ptr<Problem> problem;
  Partition rotors = reg.partition("quadrotor-rotors", "rotors");
};

MriAdaptiveSettings FixedDp54(const char* coupling, double H, double h, bool embedding) {
  MriAdaptiveSettings s;
  s.coupling = FindMriGarkCoupling(coupling);
  s.inner = FindInnerRkTable("dp54");
  s.controller = MriController::kOff;
  s.H = H;
  s.m = static_cast<int>(std::lround(H / h));
  s.propagate_embedding = embedding;
  return s;
}

// The coefficients and the embedding are right on this model when its fast group is
// not stiff (tau_m = 20 ms): at fixed H, with the inner error far below the slow one
// (dp54 at h = 0.1 ms), ERK45a converges with order 4 and its embedding with order 3
// (measured 4.07 and 3.10), as on kpr.  So the miss on stiff rotors below is not a
// wrong coefficient.
TEST(MriAdaptive, Erk45aOrdersOnNonStiffRotors) {
  const Rotors r(0.02);
  IntegratorOptions ref;
  ref.name = "cvode";
  ref.rtol = ref.atol = 1e-12;
  const RunResult exact = r.problem->Simulate(ref, r.rotors, 0.1);
  ASSERT_TRUE(exact.status.ok) << exact.status.reason;
  const Eigen::ArrayXd scale = exact.y.cwiseAbs().colwise().maxCoeff().transpose().array() + 1e-3;
  const auto sys = r.problem->DynamicSystem();
  auto error = [&](double H, bool embedding) {
    MriAdaptive<kDynamic> it(*sys, r.rotors, FixedDp54("ERK45a", H, 1e-4, embedding));
    it.Reset(0.0, r.problem->initial_state());
    double e = 0.0;
    for (Eigen::Index k = 1; k < exact.y.rows(); ++k) {
      EXPECT_TRUE(it.AdvanceTo(exact.t[k])) << it.status().reason;
      e = std::max(e, ((it.y() - exact.y.row(k).transpose()).array() / scale).abs().maxCoeff());
    }
    return e;
  };
  for (bool embedding : {false, true}) {
    const double e1 = error(0.005, embedding), e2 = error(0.0025, embedding);
    EXPECT_NEAR(std::log2(e1 / e2), embedding ? 3 : 4, 0.3)
        << (embedding ? "embedding" : "method") << ": errors " << e1 << ", " << e2;
  }
}

// Why ERK45a misses its tolerance on a stiff fast group (tau_m = 0.5 ms): one slow step
// H = 2 ms (4 tau_m) from the exact state.  The true local error of y_{n+1} sits in the
// rotor speeds (the fast group at the step's end, set by the last stage's forcing), and
// ERK45a's embedding carries nearly the same fast error, so y_{n+1} - y^_{n+1} sees a
// small part of it: measured true / estimate 27 at t = 0.3 and 11 at t = 0.7, with the
// slow components' estimate above their true error.  ERK33a's estimate follows its true
// error (0.8 - 1.4).  The inner method is not the cause: dp54 at h = H / 2000 gives the
// same numbers as at H / 20.  If this test fails because ERK45a's estimate became
// reliable, update the limitation in README and methods/mri_adaptive.h.
TEST(MriAdaptive, Erk45aEmbeddingMissesTheStiffFastGroupsError) {
  const Rotors r(0.0005);
  const auto sys = r.problem->DynamicSystem();
  IntegratorOptions ref;
  ref.name = "cvode";
  ref.rtol = 1e-13;
  ref.atol = 1e-14;
  auto cvode = MakeIntegrator<kDynamic>(ref, *sys, r.rotors);
  const double H = 0.002, tol = 1e-8;
  // Weighted RMS with weights tol (|y_n| + 1), over the entries [from, from + n).
  auto norm = [&](const Eigen::VectorXd& e, const Eigen::VectorXd& y, int from, int n) {
    const Eigen::ArrayXd w = tol * (y.segment(from, n).array().abs() + 1.0);
    return std::sqrt((e.segment(from, n).array() / w).square().mean());
  };
  for (double t0 : {0.3, 0.7}) {
    cvode->Reset(0.0, r.problem->initial_state());
    ASSERT_TRUE(cvode->AdvanceTo(t0));
    const Eigen::VectorXd y0 = cvode->y();
    ASSERT_TRUE(cvode->AdvanceTo(t0 + H));
    const Eigen::VectorXd exact = cvode->y();
    for (const char* coupling : {"ERK33a", "ERK45a"}) {
      Eigen::VectorXd y[2];
      for (bool embedding : {false, true}) {
        MriAdaptive<kDynamic> it(*sys, r.rotors, FixedDp54(coupling, H, H / 20, embedding));
        it.Reset(t0, y0);
        ASSERT_TRUE(it.AdvanceTo(t0 + H)) << it.status().reason;
        y[embedding] = it.y();
      }
      const Eigen::VectorXd truth = y[0] - exact, estimate = y[0] - y[1];
      const int n = static_cast<int>(y0.size());
      const double ratio = norm(truth, y0, 0, n) / norm(estimate, y0, 0, n);
      SCOPED_TRACE(::testing::Message() << coupling << " t0 = " << t0 << ": true / estimate "
                                        << ratio);
      if (std::string(coupling) == "ERK33a") {
        EXPECT_GT(ratio, 0.5);
        EXPECT_LT(ratio, 2.0);
      } else {
        EXPECT_GT(ratio, 5.0);
        // The missed part is the fast group's (w1..w4, the last four states).
        EXPECT_GT(norm(truth, y0, n - 4, 4), 5.0 * norm(estimate, y0, n - 4, 4));
        EXPECT_LT(norm(truth, y0, 0, n - 4), norm(estimate, y0, 0, n - 4));
      }
    }
  }
}

// The same at the adaptive level, in SPEC 3's error on t in [0, 1]: ERK33a's error
// stays within a fixed factor of the tolerance from 1e-6 to 1e-9; ERK45a's is several
// times further off, for both inner methods (measured error / tol at 1e-6 and 1e-9:
// erk: ERK33a 15, 22, ERK45a 51, 93; dirk: ERK33a 6.8, 10, ERK45a 55, 96; over t in
// [0, 5] ERK45a's grows to 460 at 1e-10, README).
TEST(MriAdaptive, Erk45aMissesItsToleranceOnStiffRotors) {
  StiffRotors sr;
  ASSERT_TRUE(sr.exact.status.ok) << sr.exact.status.reason;
  for (const char* inner : {"erk", "dirk"}) {
    auto ratio = [&](const char* coupling, double tol) {
      IntegratorOptions o;
      o.name = "mri-adaptive";
      o.coupling = coupling;
      o.inner = inner;
      o.rtol = o.atol = tol;
      const RunResult r = sr.problem->Simulate(o, sr.rotors, 0.1);
      EXPECT_TRUE(r.status.ok) << r.status.reason;
      return sr.Error(r) / tol;
    };
    SCOPED_TRACE(inner);
    const double a6 = ratio("ERK33a", 1e-6), a9 = ratio("ERK33a", 1e-9);
    const double b6 = ratio("ERK45a", 1e-6), b9 = ratio("ERK45a", 1e-9);
    std::printf("stiff rotors, %s: error / tol at 1e-6, 1e-9: ERK33a %.3g, %.3g; "
                "ERK45a %.3g, %.3g\n", inner, a6, a9, b6, b9);
    EXPECT_LT(std::max(a6, a9), 50.0);
    EXPECT_LT(a9 / a6, 5.0);
    EXPECT_GT(b6, 3.0 * a6);
    EXPECT_GT(b9, 3.0 * a9);
    EXPECT_GT(b9, 50.0);
  }
}

TEST(MriAdaptive, BadOptionsAreOneLineErrorsNamingTheFieldAndChoices) {
  auto error_of = [](IntegratorOptions o) {
    o.name = "mri-adaptive";
    return kpr_setup::InputErrorOf(o);
  };
  IntegratorOptions o;
  o.coupling = "ERK99";
  EXPECT_NE(error_of(o).find("integrator.coupling: unknown value 'ERK99'"), std::string::npos)
      << error_of(o);
  EXPECT_NE(error_of(o).find("ERK45a"), std::string::npos);
  o = {};
  o.controller = "pid";
  EXPECT_NE(error_of(o).find("integrator.controller"), std::string::npos) << error_of(o);
  EXPECT_NE(error_of(o).find("decoupled"), std::string::npos) << error_of(o);
  o = {};
  o.inner = "exp";
  EXPECT_NE(error_of(o).find("integrator.inner: unknown value 'exp'"), std::string::npos)
      << error_of(o);
  EXPECT_NE(error_of(o).find("dirk"), std::string::npos) << error_of(o);
  o = {};
  o.inner = "dirk";
  o.inner_table = "bs32";  // an explicit table for the implicit inner method
  EXPECT_NE(error_of(o).find("integrator.inner_table (inner = dirk): unknown value 'bs32'"),
            std::string::npos)
      << error_of(o);
  EXPECT_NE(error_of(o).find("esdirk32"), std::string::npos) << error_of(o);
  o = {};
  o.inner_table = "esdirk32";  // an implicit table needs inner = dirk
  EXPECT_NE(error_of(o).find("integrator.inner_table (inner = erk)"), std::string::npos)
      << error_of(o);
  o = {};
  o.inner_table = "rk4";  // adaptive inner needs an embedding
  EXPECT_NE(error_of(o).find("integrator.inner_table: rk4 has no embedded"), std::string::npos)
      << error_of(o);
  o = {};
  o.controller = "off";
  EXPECT_NE(error_of(o).find("integrator.H: required"), std::string::npos) << error_of(o);
  o = {};
  o.H = 0.01;
  o.rtol = 1e-6;
  EXPECT_NE(error_of(o).find("integrator.rtol"), std::string::npos) << error_of(o);
  o = {};
  o.controller = "decoupled";
  o.H = 0.01;
  EXPECT_NE(error_of(o).find("integrator.H"), std::string::npos) << error_of(o);
  for (const auto& e : {error_of(o)}) EXPECT_EQ(e.find('\n'), std::string::npos);
  o = {};
  o.fast_rtol = 2.0;
  EXPECT_NE(error_of(o).find("integrator.fast_rtol: must be in (0, 1)"), std::string::npos)
      << error_of(o);
}

// Issue 37 item 7: limits.max_steps counts the inner steps too; a run that would pass it
// stops with a failure status naming the limit (before: 5.3e6 fast steps per 0.01 s at
// tau_m = 1e-9 went unbounded).
TEST(MriAdaptive, MaxStepsCountsTheFastStepsAndStopsTheRun) {
  IntegratorOptions o;
  o.name = "mri-adaptive";
  o.rtol = o.atol = 1e-8;
  o.max_steps = 2000;
  auto integrator = MakeIntegrator<2>(o, Kpr(), KprSplit());
  integrator->Reset(0.0, Kpr().Exact(0.0));
  EXPECT_FALSE(integrator->AdvanceTo(2.0));
  const RunStats& s = integrator->stats();
  EXPECT_NE(integrator->status().reason.find("limits.max_steps = 2e+03 reached"), std::string::npos)
      << integrator->status().reason;
  EXPECT_EQ(s.steps_slow + s.steps_slow_rejected + s.steps_fast + s.steps_fast_rejected, 2000);
  EXPECT_GT(s.steps_fast, 10 * s.steps_slow) << "the fast steps are what is counted";
  EXPECT_LT(integrator->t(), 2.0);
  // The same run without the limit finishes.
  o.max_steps = 1e9;
  auto free_run = MakeIntegrator<2>(o, Kpr(), KprSplit());
  free_run->Reset(0.0, Kpr().Exact(0.0));
  EXPECT_TRUE(free_run->AdvanceTo(2.0)) << free_run->status().reason;
}

}  // namespace
}  // namespace quadmr
