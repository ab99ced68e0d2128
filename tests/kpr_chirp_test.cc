// kpr-chirp (models/verification.h): the KPR adaptivity test of SUNDIALS' MRI-adaptivity
// work (ark_test_kpr_mriadapt.cpp), and mri-adaptive on it (issue 33):
//   - the analytic solution satisfies the ODE (fourth-order central differences), the
//     analytic Jacobian equals finite differences, the model is registered with its
//     parameters, partitions and scenario;
//   - mri-adaptive's fixed-step orders on it (2, 3, 4 for ERK22b, ERK33a, ERK45a);
//   - the run that used to end early (ERK45a, omega = 50, rtol 1e-3): the
//     inner solve fails where u crosses zero inside a fast stage, the slow step is cut
//     and retried as SUNDIALS' MRIStep does, and the run finishes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "methods/mri_adaptive.h"
#include "models/verification.h"
#include "simulation/registry.h"

namespace quadmr {
namespace {

const Partition kSplit{"split", 2, Bit(1)};

KprChirpSystem Chirp(double omega) {
  KprChirpParams p;
  p.omega = omega;
  return KprChirpSystem(p);
}

Vector<2> Rhs(const KprChirpSystem& sys, double t, const Vector<2>& y) {
  Vector<2> f;
  sys.Evaluate(t, y, ComponentSet(Bit(0) | Bit(1)), f);
  return f;
}

TEST(KprChirp, AnalyticSolutionSatisfiesTheOde) {
  for (double omega : {50.0, 500.0}) {
    const KprChirpSystem sys = Chirp(omega);
    // The fastest phase rate is ~2 omega (at t ~ 2): steps far below its period.
    const double h = 1e-3 / omega;
    double worst = 0.0, scale = 0.0;
    for (int k = 0; k <= 500; ++k) {
      const double t = 0.01 + 4.98 * k / 500.0;
      const Vector<2> d = (-sys.Exact(t + 2 * h) + 8.0 * sys.Exact(t + h) - 8.0 * sys.Exact(t - h) +
                           sys.Exact(t - 2 * h)) / (12.0 * h);
      const Vector<2> f = Rhs(sys, t, sys.Exact(t));
      worst = std::max(worst, (d - f).cwiseAbs().maxCoeff());
      scale = std::max(scale, f.cwiseAbs().maxCoeff());
    }
    EXPECT_GT(scale, 0.4 * omega) << "v' ~ omega on the solution";
    EXPECT_LT(worst, 1e-8 * scale) << "omega = " << omega;
  }
}

TEST(KprChirp, JacobianEqualsFiniteDifferences) {
  const KprChirpSystem sys = Chirp(50.0);
  for (double t : {0.3, 1.7, 2.0, 3.9}) {
    for (const Vector<2>& y : {Vector<2>(1.3, 1.1), Vector<2>(1.7, 1.6), sys.Exact(t)}) {
      Matrix<2> jac;
      sys.EvaluateJacobian(t, y, jac);
      for (int j = 0; j < 2; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(y[j]));
        Vector<2> yp = y, ym = y;
        yp[j] += h;
        ym[j] -= h;
        const Vector<2> col = (Rhs(sys, t, yp) - Rhs(sys, t, ym)) / (2.0 * h);
        for (int i = 0; i < 2; ++i)
          EXPECT_NEAR(jac(i, j), col[i], 1e-6 * std::max(1.0, std::abs(col[i])))
              << "t = " << t << " y = " << y.transpose() << " (" << i << ", " << j << ")";
      }
    }
  }
}

TEST(KprChirp, ExplicitPartIsTheExamplesFse) {
  const KprChirpSystem sys = Chirp(50.0);
  const Vector<2> y(1.4, 1.2);
  Vector<2> g;
  sys.imex_explicit_part()->Evaluate(0.8, y, g);
  EXPECT_DOUBLE_EQ(g[0], -std::sin(0.8) / (2.0 * 1.4));
  EXPECT_EQ(g[1], 0.0);
  Matrix<2> jac;
  sys.imex_explicit_part()->Jacobian(0.8, y, jac);
  const double h = 1e-6;
  Vector<2> gp, gm;
  sys.imex_explicit_part()->Evaluate(0.8, Vector<2>(1.4 + h, 1.2), gp);
  sys.imex_explicit_part()->Evaluate(0.8, Vector<2>(1.4 - h, 1.2), gm);
  EXPECT_NEAR(jac(0, 0), (gp[0] - gm[0]) / (2 * h), 1e-8);
}

TEST(KprChirp, RegisteredLikeKprWithItsParametersAndExactSolution) {
  const Registry registry = Registry::BuiltIn();
  const ModelInfo& m = registry.model("kpr-chirp");
  const NamedValues expected = {{"G", -100.0}, {"e", 5.0}, {"omega", 50.0}};
  EXPECT_EQ(m.params, expected);
  EXPECT_EQ(m.default_partition, "split");
  ASSERT_EQ(m.scenarios.size(), 1u);
  EXPECT_EQ(m.scenarios[0].t0, 0.0);
  EXPECT_EQ(m.scenarios[0].t_final, 5.0);
  const Partition split = registry.partition("kpr-chirp", "split");
  EXPECT_TRUE(split.is_fast(1));
  EXPECT_FALSE(split.is_fast(0));
}

// Error at t = 1 (outputs every 0.1) at control off with m = 5 rk4 inner steps.
double ChirpFixedError(const MriGarkCoupling& cp, double H) {
  const KprChirpSystem sys = Chirp(50.0);
  MriAdaptiveSettings s;
  s.coupling = &cp;
  s.inner = FindInnerRkTable("rk4");
  s.controller = MriController::kOff;
  s.H = H;
  s.m = 5;
  MriAdaptive<2> integrator(sys, kSplit, s);
  integrator.Reset(0.0, sys.Exact(0.0));
  double e = 0.0;
  for (int k = 1; k <= 10; ++k) {
    EXPECT_TRUE(integrator.AdvanceTo(0.1 * k)) << integrator.status().reason;
    e = std::max(e, (integrator.y() - sys.Exact(0.1 * k)).cwiseAbs().maxCoeff());
  }
  return e;
}

TEST(KprChirp, MriAdaptiveFixedStepOrders) {
  for (const auto& cp : MriGarkCouplings()) {
    const double e1 = ChirpFixedError(cp, 0.00125), e2 = ChirpFixedError(cp, 0.000625);
    EXPECT_NEAR(std::log2(e1 / e2), cp.order, 0.3) << cp.name << ": errors " << e1 << ", " << e2;
  }
}

struct ChirpRun {
  bool ok = false;
  std::string reason;
  RunStats stats;
  std::int64_t inner_failures = 0;
  double tolerance_factor = 0.0;
  double max_error = 0.0;  // at the 20 outputs, against the analytic solution
  // SUNDIALS' local accuracy (ark_test_kpr_mriadapt): the maximum over slow steps and
  // components of |y - y_ref| / (atol + rtol |y_ref|), y_ref from a tight single-rate
  // solve (erk-adaptive dp54 at rtol 1e-12, atol 1e-14) restarted at each step's start.
  double local_accuracy = 0.0;
};

// The SUNDIALS test's run: t in [0, 5], 20 outputs, atol 1e-11, fast rtol = rtol.
ChirpRun RunChirp(const char* coupling, double omega, double rtol, const char* controller,
                  const char* inner_table = nullptr, bool local_accuracy = false) {
  const KprChirpSystem sys = Chirp(omega);
  IntegratorOptions o;
  o.name = "mri-adaptive";
  o.coupling = coupling;
  o.controller = controller;
  o.rtol = rtol;
  o.atol = 1e-11;
  if (inner_table != nullptr) o.inner_table = inner_table;
  auto integrator = MakeIntegrator<2>(o, sys, kSplit);
  ChirpRun run;
  IntegratorOptions ro;
  ro.name = "erk-adaptive";
  ro.table = "dp54";
  ro.rtol = 1e-12;
  ro.atol = 1e-14;
  const auto reference = MakeIntegrator<2>(ro, sys, kSplit);
  if (local_accuracy)
    dynamic_cast<MriAdaptive<2>&>(*integrator)
        .set_step_observer([&](double t0, const Vector<2>& y0, double t1, const Vector<2>& y1) {
          reference->Reset(t0, y0);
          if (!reference->AdvanceTo(t1)) {
            run.local_accuracy = std::numeric_limits<double>::infinity();
            return;
          }
          const Vector<2>& yr = reference->y();
          for (int i = 0; i < 2; ++i)
            run.local_accuracy = std::max(
                run.local_accuracy, std::abs(y1[i] - yr[i]) / (1e-11 + rtol * std::abs(yr[i])));
        });
  integrator->Reset(0.0, sys.Exact(0.0));
  run.ok = true;
  for (int k = 1; k <= 20 && run.ok; ++k) {
    run.ok = integrator->AdvanceTo(0.25 * k);
    if (run.ok)
      run.max_error = std::max(run.max_error,
                               (integrator->y() - sys.Exact(0.25 * k)).cwiseAbs().maxCoeff());
  }
  run.reason = integrator->status().reason;
  run.stats = integrator->stats();
  const auto& mri = dynamic_cast<const MriAdaptive<2>&>(*integrator);
  run.inner_failures = mri.inner_failures();
  run.tolerance_factor = mri.tolerance_factor();
  return run;
}

// Issue 33: ERK45a at omega = 50, rtol 1e-3 grew its slow step tenfold per step to
// H ~ 0.08 against the slow stiffness G = -100; u crossed zero inside a fast stage, the
// inner step collapsed and the run ended.  SUNDIALS 7.3 finishes it in 197 slow steps;
// with SUNDIALS' constants and first step (growth <= 20) it finishes without an inner
// failure, within 10 % of that count (measured 199).
TEST(KprChirp, Erk45aAtRtol1em3FinishesWithSundialsSlowStepCount) {
  const ChirpRun run = RunChirp("ERK45a", 50.0, 1e-3, "decoupled");
  ASSERT_TRUE(run.ok) << run.reason;
  EXPECT_NEAR(static_cast<double>(run.stats.steps_slow), 197.0, 0.1 * 197.0);
  EXPECT_LT(run.max_error, 100 * 1e-3);
}

// The recovery itself (arkCheckConvergence): ERK45a with the dp54 inner pair at
// omega = 500, rtol 1e-3 has an inner solve fail (the stage's inner control gives up);
// the slow step is cut by 4 and retried, and the run finishes.  Before issue 33 such a
// failure ended the run.
TEST(KprChirp, InnerFailureIsRecoveredAndCounted) {
  const ChirpRun run = RunChirp("ERK45a", 500.0, 1e-3, "decoupled", "dp54");
  ASSERT_TRUE(run.ok) << run.reason;
  EXPECT_GE(run.inner_failures, 1) << "the run passes an inner failure";
  EXPECT_GE(run.stats.convergence_failures, run.inner_failures);
  EXPECT_LT(run.max_error, 1.0);
}

// MRIHTol with SUNDIALS' defaults (maximum accumulation) leaves the fast tolerance as it
// is on this test (the finding for SUNDIALS 7.5): the factor stays at 1 and the
// run equals the decoupled one step for step.
TEST(KprChirp, HtolLeavesTheFastToleranceAsSundialsDoes) {
  const ChirpRun htol = RunChirp("ERK33a", 500.0, 1e-4, "htol");
  const ChirpRun decoupled = RunChirp("ERK33a", 500.0, 1e-4, "decoupled");
  ASSERT_TRUE(htol.ok) << htol.reason;
  EXPECT_EQ(htol.tolerance_factor, 1.0);
  EXPECT_EQ(htol.stats.steps_slow, decoupled.stats.steps_slow);
  EXPECT_EQ(htol.stats.steps_fast, decoupled.stats.steps_fast);
}

// Issue 33's anomaly: IMEX_MRI_SR21 / SR32 in their explicit form took ~1e6 fast steps
// at rtol 1e-3 (DISABLED_DiagnoseSrFastSteps below).  The cause: kpr-chirp's slow part
// is stiff (G = -100) and the explicit form tries slow steps of H ~ 0.09 .. 0.18
// (H |G| = 9 .. 18) past its stability bound; inside such an attempt one stage's inner
// solve collapses (its error estimate stays ~6.4 while h falls to 1e-14, or it passes
// the 1e6 inner steps per stage that SUNDIALS' test allows) before the attempt fails and
// H is cut by 4.  Not the embedding, not the fast tolerance (fast_rtol = 1e-4 changes
// nothing: SR21 282k, SR32 at omega 500 1.08e6).  The published IMEX form treats the
// stiff slow term implicitly and the anomaly is gone: omega = 50, explicit -> split,
// SR21 383239 -> 8832 fast steps (3 -> 0 inner failures), SR32 1005891 -> 3302 (2 -> 0).
TEST(KprChirp, ImplicitSlowPartRemovesTheSrFastStepAnomalyAtRtol1em3) {
  for (const char* coupling : {"IMEX_MRI_SR21", "IMEX_MRI_SR32"}) {
    const KprChirpSystem sys = Chirp(50.0);
    IntegratorOptions o;
    o.name = "mri-adaptive";
    o.coupling = coupling;
    o.slow_implicit = "split";
    o.rtol = 1e-3;
    o.atol = 1e-11;
    auto integrator = MakeIntegrator<2>(o, sys, kSplit);
    integrator->Reset(0.0, sys.Exact(0.0));
    bool ok = true;
    for (int k = 1; k <= 20 && ok; ++k) ok = integrator->AdvanceTo(0.25 * k);
    ASSERT_TRUE(ok) << coupling << ": " << integrator->status().reason;
    const auto& mri = dynamic_cast<const MriAdaptive<2>&>(*integrator);
    EXPECT_EQ(mri.inner_failures(), 0) << coupling;
    EXPECT_LT(integrator->stats().steps_fast, 20000) << coupling;
  }
}

// SUNDIALS' local accuracy (ChirpRun::local_accuracy) on the grid point
// ERK33a, omega = 50, rtol 1e-4, decoupled: measured 3.4 (the local error over the
// tolerance; the global error is 45 rtol).  Asserted: the local error follows the
// tolerance within a decade (0.5 .. 10).  The grid of the SUNDIALS study with this
// column: DISABLED_MeasureAgainstSundials73 below.
TEST(KprChirp, LocalAccuracyAsSundialsDefinesIt) {
  const ChirpRun run = RunChirp("ERK33a", 50.0, 1e-4, "decoupled", nullptr, true);
  ASSERT_TRUE(run.ok) << run.reason;
  std::printf("ERK33a omega 50 rtol 1e-4: local accuracy %.3g, global error / rtol %.3g\n",
              run.local_accuracy, run.max_error / 1e-4);
  EXPECT_GT(run.local_accuracy, 0.5);
  EXPECT_LT(run.local_accuracy, 10.0);
}

// The same over the grid corners and the new couplings (issue 33 item 3).  Why
// MRIHTol 7.5.0 with its defaults cannot tighten here, as the code reads: with maximum
// accumulation dsm = tolfac (fast_rtol / rtol) max_k e_k over accepted inner steps, each
// e_k <= 1, so with fast_rtol = rtol dsm <= tolfac, the update tolfac / dsm >= tolfac,
// and the cap 1 keeps tolfac at 1: htol runs step for step as decoupled.
TEST(KprChirp, HtolLeavesTheFastToleranceOverOmegaAndCouplings) {
  for (double omega : {50.0, 500.0})
    for (const char* coupling : {"ERK22b", "ERK45a", "MERK43", "IMEX_MRI_SR43"}) {
      const ChirpRun htol = RunChirp(coupling, omega, 1e-4, "htol");
      const ChirpRun decoupled = RunChirp(coupling, omega, 1e-4, "decoupled");
      ASSERT_TRUE(htol.ok) << coupling << " omega " << omega << ": " << htol.reason;
      EXPECT_EQ(htol.tolerance_factor, 1.0) << coupling << " omega " << omega;
      EXPECT_EQ(htol.stats.steps_slow, decoupled.stats.steps_slow) << coupling << " omega " << omega;
      EXPECT_EQ(htol.stats.steps_fast, decoupled.stats.steps_fast) << coupling << " omega " << omega;
    }
}

// Measurements for issue 33 (not a test: prints slow and fast steps on the grid of the
// SUNDIALS study; run with --gtest_also_run_disabled_tests).
TEST(KprChirp, DISABLED_MeasureAgainstSundials73) {
  for (const char* controller : {"decoupled", "htol"})
    for (double omega : {50.0, 500.0})
      for (const char* coupling : {"ERK22b", "ERK33a", "ERK45a", "MERK43", "IMEX_MRI_SR21",
                                   "IMEX_MRI_SR32"})
        for (double rtol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
          const ChirpRun r = RunChirp(coupling, omega, rtol, controller, nullptr, true);
          std::printf("%-9s omega %5.0f %-6s rtol %.0e: %s slow %7lld (rej %5lld) fast %9lld "
                      "(rej %6lld) inner_fail %3lld max_err/rtol %.3g local_accuracy %.3g\n",
                      controller, omega, coupling, rtol, r.ok ? "ok  " : "FAIL",
                      static_cast<long long>(r.stats.steps_slow),
                      static_cast<long long>(r.stats.steps_slow_rejected),
                      static_cast<long long>(r.stats.steps_fast),
                      static_cast<long long>(r.stats.steps_fast_rejected),
                      static_cast<long long>(r.inner_failures), r.max_error / rtol,
                      r.local_accuracy);
          if (!r.ok) std::printf("    %s\n", r.reason.c_str());
        }
}

// Diagnosis of issue 33's anomaly (not a test): SR21 and SR32 at rtol 1e-3 took ~1e6
// fast steps.  Prints, per accepted slow step that took more than 20000 fast steps
// (failed attempts included) or passed an inner failure, its time, size, count and
// the failure's reason, and the run's totals; explicit form and slow_implicit = split.
TEST(KprChirp, DISABLED_DiagnoseSrFastSteps) {
  for (const char* coupling : {"IMEX_MRI_SR21", "IMEX_MRI_SR32", "ERK33a"})
    for (double omega : {50.0, 500.0})
      for (const char* slow : {"none", "split"}) {
        if (std::string(coupling) == "ERK33a" && std::string(slow) == "split") continue;
        const KprChirpSystem sys = Chirp(omega);
        IntegratorOptions o;
        o.name = "mri-adaptive";
        o.coupling = coupling;
        o.rtol = 1e-3;
        o.atol = 1e-11;
        o.slow_implicit = slow;
        auto integrator = MakeIntegrator<2>(o, sys, kSplit);
        auto& mri = dynamic_cast<MriAdaptive<2>&>(*integrator);
        std::int64_t last = 0, failures = 0;
        mri.set_step_observer([&](double t0, const Vector<2>& y0, double t1, const Vector<2>& y1) {
          const auto& st = mri.stats();
          const std::int64_t fast = st.steps_fast + st.steps_fast_rejected - last;
          last = st.steps_fast + st.steps_fast_rejected;
          if (fast > 20000 || mri.inner_failures() > failures)
            std::printf("    t %.4f H %.3e fast %8lld inner_failures %lld u %.3f -> %.3f\n", t0,
                        t1 - t0, static_cast<long long>(fast),
                        static_cast<long long>(mri.inner_failures() - failures), y0[0], y1[0]);
          if (mri.inner_failures() > failures) std::printf("      %s\n", mri.last_failure_reason().c_str());
          failures = mri.inner_failures();
        });
        integrator->Reset(0.0, sys.Exact(0.0));
        bool ok = true;
        for (int k = 1; k <= 20 && ok; ++k) ok = integrator->AdvanceTo(0.25 * k);
        const auto& st = integrator->stats();
        std::printf("%-14s omega %3.0f slow_implicit %-5s: %s slow %lld (rej %lld) fast %lld (rej %lld) "
                    "inner failures %lld\n",
                    coupling, omega, slow, ok ? "ok" : "FAIL",
                    static_cast<long long>(st.steps_slow), static_cast<long long>(st.steps_slow_rejected),
                    static_cast<long long>(st.steps_fast), static_cast<long long>(st.steps_fast_rejected),
                    static_cast<long long>(mri.inner_failures()));
      }
}

}  // namespace
}  // namespace quadmr
