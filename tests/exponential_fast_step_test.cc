// fast_step = "exponential" of the mr-euler family (SPEC 2): phi1 itself against its
// series and the scalar closed form; on the rotor lag of quadrotor-rotors (SPEC 1.6,
// partition `rotors`, input held by the held-slow evaluator of SPEC 1.5) exact to
// rounding against w_cmd + (w - w_cmd) exp(-h / tau_m); stable at H/m far above the
// explicit limit 2 tau_m where the explicit substeps diverge; and equal to the
// explicit scheme as h -> 0, their difference shrinking at order 1.  phi1 elementwise
// near 0 and for large negative z; a block-diagonal J taking the per-block path and
// agreeing with the dense phi1; on the rotor model the structured path (the model's
// J_FF alone, diagonal, phi1 computed once) equal to the dense reference.  The option
// is validated in one line and refused for other integrators.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "core/errors.h"
#include "methods/integrator_registry.h"
#include "methods/multirate_euler.h"
#include "methods/phi1.h"
#include "models/quadrotor_rotors.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "allocation_counter.h"
#include "linear3.h"
#include "step_reference.h"


namespace quadmr {
namespace {

using Sys = DynamicSystemView<16>;

std::shared_ptr<const Sys> Rotors(double tau_m) {
  RotorParams rp;
  rp.tau_m = tau_m;
  return std::make_shared<const Sys>(std::make_shared<const ClosedLoopQuadrotorRotors>(
      Airframe{}, rp, CascadeGains{}, testing::StepReference()));
}

// Near the step's reference, rotors off hover, no command clamped.
Eigen::VectorXd NearReference() {
  Eigen::VectorXd y(16);
  const double hover = HoverRotorSpeed(Airframe{}, RotorParams{});
  y << 0.9, 1.1, 0.95, 0.05, -0.05, 0.02, 0.02, -0.03, 0.45, 0.1, -0.1, 0.05, 1.01 * hover,
      0.99 * hover, 1.02 * hover, 0.98 * hover;
  return y;
}

Eigen::VectorXd Hover() {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(16);
  y.tail<4>().setConstant(HoverRotorSpeed(Airframe{}, RotorParams{}));
  return y;
}

const Partition& RotorsPartition() {
  static const Partition p = Registry::BuiltIn().partition("quadrotor-rotors", "rotors");
  return p;
}

IntegratorOptions MrEuler(const std::string& strategy, double H, int m, const char* fast_step) {
  IntegratorOptions o;
  o.name = "mr-euler-" + strategy;
  o.H = H;
  o.m = m;
  o.fast_step = fast_step;
  return o;
}

// Both runs from y0 over 0..1 s, compared at every 0.1 s: the largest |a_i - b_i| /
// max(|b_i|, 1); infinity when either run fails.
double WorstRelativeDifferenceOverOneSecond(Integrator<kDynamic>& a, Integrator<kDynamic>& b,
                                            const Eigen::VectorXd& y0) {
  a.Reset(0.0, y0);
  b.Reset(0.0, y0);
  double worst = 0.0;
  for (int k = 1; k <= 10; ++k) {
    if (!a.AdvanceTo(0.1 * k) || !b.AdvanceTo(0.1 * k)) {
      ADD_FAILURE() << a.status().reason << " / " << b.status().reason;
      return std::numeric_limits<double>::infinity();
    }
    worst = std::max(worst, ((a.y() - b.y()).array().abs() / b.y().array().abs().max(1.0)).maxCoeff());
  }
  return worst;
}

TEST(Phi1, MatchesTheScalarClosedFormAndTheSeriesOfANonNormalMatrix) {
  Phi1 phi(1);
  for (double z : {-1e-8, -0.3, -5.0, -40.0, -700.0, 2.0}) {
    Eigen::MatrixXd out(1, 1);
    phi.Compute(Eigen::MatrixXd::Constant(1, 1, z), out);
    const double exact = std::expm1(z) / z;
    EXPECT_NEAR(out(0, 0), exact, 1e-14 * std::abs(exact)) << z;
  }
  // A Jordan block: phi1([[a, 1], [0, a]]) = [[phi1(a), phi1'(a)], [0, phi1(a)]],
  // phi1'(a) = (e^a (a - 1) + 1) / a^2.
  Phi1 two(2);
  const double a = -3.0;
  Eigen::MatrixXd z(2, 2), out(2, 2);
  z << a, 1.0, 0.0, a;
  two.Compute(z, out);
  EXPECT_NEAR(out(0, 0), std::expm1(a) / a, 1e-15);
  EXPECT_NEAR(out(0, 1), (std::exp(a) * (a - 1) + 1) / (a * a), 1e-15);
  EXPECT_NEAR(out(1, 0), 0.0, 1e-16);
  // The singular zero matrix: phi1(0) = I.
  two.Compute(Eigen::MatrixXd::Zero(2, 2), out);
  EXPECT_NEAR((out - Eigen::MatrixXd::Identity(2, 2)).norm(), 0.0, 1e-15);
}

// One macro step of mr-euler-backward (held slow states: the four commands are held,
// SPEC 1.5) at h = H/m = 10 tau_m: each substep is the exact lag solution, so after m
// of them w = w_cmd + (w0 - w_cmd) exp(-H / tau_m), to rounding.
TEST(ExponentialFastStep, IsExactToRoundingForTheHeldRotorLag) {
  const double tau = 0.0005, H = 0.02;
  const int m = 4;
  const auto sys = Rotors(tau);
  const Eigen::VectorXd y0 = NearReference();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(16);
  sys->Evaluate(0.0, y0, AllComponents(16), f);
  for (const char* strategy : {"backward", "forward"}) {
    SCOPED_TRACE(strategy);
    auto integrator = MakeIntegrator<kDynamic>(MrEuler(strategy, H, m, "exponential"), *sys,
                                               RotorsPartition());
    integrator->Reset(0.0, y0);
    ASSERT_TRUE(integrator->AdvanceTo(H)) << integrator->status().reason;
    const Eigen::VectorXd& y = integrator->y();
    // The commands the fast group sees: backward at yS(n), forward at yS(n+1).
    Eigen::VectorXd slow = y0;
    if (std::string(strategy) == "forward") slow.head<12>() = y.head<12>();
    Eigen::VectorXd fs = Eigen::VectorXd::Zero(16);
    sys->Evaluate(0.0, slow, AllComponents(16), fs);
    for (int i = kW1; i <= kW4; ++i) {
      const double w_cmd = y0[i] + tau * fs[i];  // w' = (w_cmd - w) / tau
      const double exact = w_cmd + (y0[i] - w_cmd) * std::exp(-H / tau);
      EXPECT_NEAR(y[i], exact, 4e-16 * std::abs(exact) * m) << i;
    }
    EXPECT_EQ(integrator->stats().jacobian_evals, 1);  // once per macro step
    EXPECT_EQ(integrator->stats().steps_fast, m);
  }
}

// tau_m = 0.5 ms, H = 0.01, m = 2: h = 5 ms = 10 tau_m, five times the explicit limit
// 2 tau_m.  Explicit substeps blow up; exponential ones stay within 1e-2 (relative
// position) of CVODE at 1e-10 over two seconds of the step scenario.
TEST(ExponentialFastStep, IsStableFarAboveTheExplicitLimitWhereExplicitDiverges) {
  const double tau = 0.0005, H = 0.01;
  const int m = 2;
  ASSERT_GT(H / m, 2 * tau);
  const auto sys = Rotors(tau);
  const Eigen::VectorXd y0 = Hover();
  auto explicit_run = MakeIntegrator<kDynamic>(MrEuler("forward", H, m, "explicit"), *sys,
                                               RotorsPartition());
  explicit_run->Reset(0.0, y0);
  EXPECT_FALSE(explicit_run->AdvanceTo(2.0));
  IntegratorOptions ref_options;
  ref_options.name = "cvode";
  ref_options.rtol = ref_options.atol = 1e-10;
  auto reference = MakeIntegrator<kDynamic>(ref_options, *sys, Partition{"none", 16, 0});
  reference->Reset(0.0, y0);
  for (const char* strategy : {"backward", "forward", "interp"}) {
    SCOPED_TRACE(strategy);
    auto run = MakeIntegrator<kDynamic>(MrEuler(strategy, H, m, "exponential"), *sys,
                                        RotorsPartition());
    run->Reset(0.0, y0);
    reference->Reset(0.0, y0);
    double worst = 0.0;
    for (int k = 1; k <= 20; ++k) {
      ASSERT_TRUE(run->AdvanceTo(0.1 * k)) << run->status().reason;
      ASSERT_TRUE(reference->AdvanceTo(0.1 * k));
      worst = std::max(worst, (run->y().head<3>() - reference->y().head<3>()).norm());
    }
    EXPECT_LT(worst / std::sqrt(3.0), 1e-2);  // |s_ref| reaches sqrt(3)
  }
}

// tau_m = 20 ms (no stiffness), m = 2: the exponential and the explicit runs differ by
// O(h) at t = 0.5 for H = 2, 1, 0.5 ms (per substep h phi1(h J) f - h f = h^2 J f / 2 + O(h^3)); halving H
// halves the difference.
TEST(ExponentialFastStep, TendsToTheExplicitSchemeAsTheStepShrinks) {
  const auto sys = Rotors(0.02);
  const Eigen::VectorXd y0 = NearReference();
  for (const char* strategy : {"backward", "forward", "interp"}) {
    SCOPED_TRACE(strategy);
    double diff[3];
    for (int k = 0; k < 3; ++k) {
      const double H = 0.002 / (1 << k);
      Eigen::VectorXd end[2];
      int j = 0;
      for (const char* fast : {"explicit", "exponential"}) {
        auto run = MakeIntegrator<kDynamic>(MrEuler(strategy, H, 2, fast), *sys, RotorsPartition());
        run->Reset(0.0, y0);
        ASSERT_TRUE(run->AdvanceTo(0.5)) << run->status().reason;
        end[j++] = run->y();
      }
      diff[k] = (end[0] - end[1]).cwiseAbs().maxCoeff();
      ASSERT_GT(diff[k], 0.0);
    }
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(std::log2(diff[k] / diff[k + 1]), 1.0, 0.15) << k << ": " << diff[k] << ", " << diff[k + 1];
  }
}

// phi1 elementwise (the diagonal path): z = 0 exactly 1; near 0 the series
// 1 + z/2 + z^2/6 + z^3/24 to 2 ulps, where (e^z - 1)/z in two steps has lost digits;
// for large negative z, -(1 - e^z)/z = -1/z to an ulp (e^z < 2e-22 there); and the
// dense Pade path of one state agrees.
TEST(Phi1Scalar, IsAccurateNearZeroAndForLargeNegativeArguments) {
  EXPECT_EQ(Phi1Scalar(0.0), 1.0);
  for (double z : {1e-300, -1e-300, 1e-12, -1e-12, 3e-8, -3e-8, 1e-5, -1e-5}) {
    const double series = 1.0 + z / 2 + z * z / 6 + z * z * z / 24;
    EXPECT_NEAR(Phi1Scalar(z), series, 4.5e-16) << z;
  }
  EXPECT_GT(std::abs((std::exp(1e-12) - 1.0) / 1e-12 - 1.0), 1e-6);  // the naive form's loss
  for (double z : {-50.0, -1e3, -1e8, -1e300}) EXPECT_NEAR(Phi1Scalar(z), -1.0 / z, 2.3e-16 / std::abs(z)) << z;
  Phi1 dense(1);
  Eigen::MatrixXd out(1, 1);
  for (double z : {-1e-9, -0.3, -20.0, -700.0}) {
    dense.Compute(Eigen::MatrixXd::Constant(1, 1, z), out);
    EXPECT_NEAR(Phi1Scalar(z), out(0, 0), 1e-14 * out(0, 0)) << z;
  }
}

// A block-diagonal, not diagonal, 5 x 5 J (after a permutation): blocks {0, 3} (coupled
// both ways, stiff) and {2, 4} (one way: a Jordan-like non-normal block), state 1 alone.
// The structured phi1 finds them, takes the per-block path and gives the dense phi1 of
// the whole to 1e-13; it reuses its result only while h J is bitwise unchanged.
TEST(StructuredPhi1, TakesThePerBlockPathOnABlockDiagonalMatrixAndAgreesWithTheDenseOne) {
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(5, 5);
  jac(0, 0) = -2000.0, jac(0, 3) = 300.0, jac(3, 0) = -150.0, jac(3, 3) = -800.0;
  jac(1, 1) = -40.0;
  jac(2, 2) = -500.0, jac(2, 4) = 900.0, jac(4, 4) = -450.0;
  const StructuredPhi1::Pattern pattern = (jac.array() != 0.0).matrix();
  StructuredPhi1 structured(pattern), dense(pattern, /*dense=*/true, /*reuse=*/false);
  EXPECT_EQ(structured.structure(), StructuredPhi1::Structure::kBlockDiagonal);
  EXPECT_EQ(structured.blocks(), (std::vector<std::vector<int>>{{0, 3}, {2, 4}}));
  EXPECT_EQ(structured.scalar_count(), 1);
  EXPECT_EQ(dense.structure(), StructuredPhi1::Structure::kDense);
  const double h = 0.005;
  structured.Compute(jac, h);
  dense.Compute(jac, h);
  Eigen::MatrixXd a(5, 5), b(5, 5);  // h phi1(h J), column by column
  for (int j = 0; j < 5; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Unit(5, j), out_s(5), out_d(5);
    structured.Apply(e, out_s);
    dense.Apply(e, out_d);
    a.col(j) = out_s;
    b.col(j) = out_d;
  }
  EXPECT_LT((a - b).norm(), 1e-13 * b.norm()) << a << "\n\n" << b;
  EXPECT_NE(a(2, 4), 0.0);  // the block's coupling is kept
  EXPECT_NEAR(a(1, 1), h * std::expm1(-40.0 * h) / (-40.0 * h), 1e-18);
  structured.Compute(jac, h);
  EXPECT_EQ(structured.evaluations(), 1);  // the same h J: reused
  jac(2, 4) = 901.0;
  structured.Compute(jac, h);
  EXPECT_EQ(structured.evaluations(), 2);
}

// On quadrotor-rotors at tau_m = 0.5 ms, partition `rotors`, mr-euler-forward m = 2,
// H = 0.02 (issue 32's case): J_FF is the diagonal -1/tau_m, which the model gives
// without the rest of the Jacobian (bitwise the whole Jacobian's block); the
// structured path (elementwise phi1, computed once and reused) gives the dense
// reference's trajectory to 1e-13 (relative to max(|y_i|, 1)) over 1 s, with one Jacobian evaluation per
// macro step on both.
TEST(ExponentialFastStep, StructuredPathEqualsTheDenseReferenceOnTheRotorModel) {
  const double tau = 0.0005, H = 0.02;
  const auto sys = Rotors(tau);
  const Eigen::VectorXd y0 = NearReference();
  Eigen::MatrixXd whole(16, 16), block(4, 4);
  sys->EvaluateJacobian(0.1, y0, whole);
  ASSERT_TRUE(sys->EvaluateJacobianBlock(0.1, y0, RotorsPartition().fast, block));
  EXPECT_TRUE(block == whole.bottomRightCorner(4, 4)) << block << "\n\n" << whole.bottomRightCorner(4, 4);
  Eigen::MatrixXd with_body(5, 5);
  EXPECT_FALSE(sys->EvaluateJacobianBlock(0.1, y0, RotorsPartition().fast | ComponentSet(Bit(kZ)), with_body));

  MultirateEuler<kDynamic> structured(*sys, RotorsPartition(), SlowCoupling::kForward, H, 2,
                                      FastStep::kExponential, FastPhi1Path::kStructured);
  MultirateEuler<kDynamic> dense(*sys, RotorsPartition(), SlowCoupling::kForward, H, 2,
                                 FastStep::kExponential, FastPhi1Path::kDenseReference);
  EXPECT_EQ(structured.fast_phi1()->structure(), StructuredPhi1::Structure::kDiagonal);
  EXPECT_EQ(dense.fast_phi1()->structure(), StructuredPhi1::Structure::kDense);
  EXPECT_LT(WorstRelativeDifferenceOverOneSecond(structured, dense, y0), 1e-13);
  // The rotor block is -I / tau_m at every state: the structured path evaluates it at
  // the run's first macro step only, the reference at every one of the 50.
  EXPECT_TRUE(sys->JacobianBlockIsConstant(RotorsPartition().fast));
  EXPECT_FALSE(sys->JacobianBlockIsConstant(RotorsPartition().fast | ComponentSet(Bit(kZ))));
  EXPECT_EQ(structured.stats().jacobian_evals, 1);
  EXPECT_EQ(dense.stats().jacobian_evals, 50);
  structured.Reset(0.0, y0);  // once per run, not once per integrator
  ASSERT_TRUE(structured.AdvanceTo(0.1));
  EXPECT_EQ(structured.stats().jacobian_evals, 1);
  EXPECT_EQ(structured.fast_phi1()->evaluations(), 1);  // h J_FF constant: computed once
  EXPECT_EQ(dense.fast_phi1()->evaluations(), 50);
}

// Where J_FF is dense the structured path is the dense one (one block, the Pade
// scaling and squaring), evaluated at every macro step where J_FF changes: on
// `rotors+rates` (7 fast states, J_FF connected, state dependent) over 1 s, and on a
// 3-state linear model with the dense 2 x 2 fast block {0, 1} (constant J: the
// structured path computes phi1 once, bitwise reused), the structured trajectory equals
// the dense reference's to 1e-12 (relative to max(|y_i|, 1)).
TEST(ExponentialFastStep, StructuredPathEqualsTheDenseReferenceWhereTheFastBlockIsDense) {
  struct Case {
    const char* name;
    std::shared_ptr<const OdeSystem<kDynamic>> sys;
    Partition partition;
    Eigen::VectorXd y0;
    double H;
    long structured_phi1_evals;
  };
  Eigen::VectorXd y3(3);
  y3 << 1.0, -0.5, 2.0;
  const std::vector<Case> cases = {
      {"rotors+rates", Rotors(0.0005), Registry::BuiltIn().partition("quadrotor-rotors", "rotors+rates"),
       NearReference(), 0.01, 100},
      {"linear3", std::make_shared<const DynamicSystemView<3>>(std::make_shared<const testing::Linear3>()),
       Partition{"fast01", 3, ComponentSet(Bit(0) | Bit(1))}, y3, 0.05, 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    MultirateEuler<kDynamic> structured(*c.sys, c.partition, SlowCoupling::kForward, c.H, 2,
                                        FastStep::kExponential, FastPhi1Path::kStructured);
    MultirateEuler<kDynamic> dense(*c.sys, c.partition, SlowCoupling::kForward, c.H, 2,
                                   FastStep::kExponential, FastPhi1Path::kDenseReference);
    EXPECT_EQ(structured.fast_phi1()->structure(), StructuredPhi1::Structure::kDense);
    EXPECT_LT(WorstRelativeDifferenceOverOneSecond(structured, dense, c.y0), 1e-12);
    const long steps = std::lround(1.0 / c.H);
    EXPECT_EQ(structured.stats().jacobian_evals, steps);  // no constant-block claim here
    EXPECT_EQ(structured.fast_phi1()->evaluations(), c.structured_phi1_evals);
    EXPECT_EQ(dense.fast_phi1()->evaluations(), steps);
  }
}

// The structured exponential step keeps the method's order 1 in H (fixed m = 2): on
// `rotors` at tau_m = 20 ms, the error at t = 1 against CVODE at 1e-11 for H = 4, 2,
// 1 ms halves with H (observed order within 0.15 of 1).
TEST(ExponentialFastStep, StructuredPathIsOfOrderOneInTheMacroStep) {
  const auto sys = Rotors(0.02);
  const Eigen::VectorXd y0 = NearReference();
  IntegratorOptions ref_options;
  ref_options.name = "cvode";
  ref_options.rtol = ref_options.atol = 1e-11;
  auto reference = MakeIntegrator<kDynamic>(ref_options, *sys, Partition{"none", 16, 0});
  reference->Reset(0.0, y0);
  ASSERT_TRUE(reference->AdvanceTo(1.0));
  double err[3];
  for (int k = 0; k < 3; ++k) {
    auto run = MakeIntegrator<kDynamic>(MrEuler("forward", 0.004 / (1 << k), 2, "exponential"), *sys,
                                        RotorsPartition());
    run->Reset(0.0, y0);
    ASSERT_TRUE(run->AdvanceTo(1.0)) << run->status().reason;
    err[k] = (run->y() - reference->y()).cwiseAbs().maxCoeff();
  }
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(std::log2(err[k] / err[k + 1]), 1.0, 0.15) << err[k] << ", " << err[k + 1];
}

// SPEC 2: no allocation per step, on both paths, with a diagonal J_FF (`rotors`: the
// model's block, elementwise phi1) and a dense one (`rotors+rates`: the rates read the
// rotors' wrench and the rotor commands the rates, so J_FF is connected; the whole
// Jacobian and the Pade path).
TEST(ExponentialFastStep, AllocatesNothingWhileStepping) {
  const auto sys = Rotors(0.0005);
  const Partition rates = Registry::BuiltIn().partition("quadrotor-rotors", "rotors+rates");
  for (const Partition* p : {&RotorsPartition(), &rates})
    for (FastPhi1Path path : {FastPhi1Path::kStructured, FastPhi1Path::kDenseReference}) {
      MultirateEuler<kDynamic> run(*sys, *p, SlowCoupling::kForward, 0.01, 2, FastStep::kExponential, path);
      EXPECT_EQ(run.fast_phi1()->structure(), p == &rates || path == FastPhi1Path::kDenseReference
                                                  ? StructuredPhi1::Structure::kDense
                                                  : StructuredPhi1::Structure::kDiagonal)
          << p->name;
      run.Reset(0.0, Hover());
      const long before = g_allocations.load();
      ASSERT_TRUE(run.AdvanceTo(0.5)) << p->name << ": " << run.status().reason;
      EXPECT_EQ(g_allocations.load() - before, 0) << p->name;
    }
}

// quadrotor-rotors (16 states) has integrators of its own size (kHasIntegrators<16>):
// every method runs on fixed-size Eigen vectors there, and gives bit for bit the
// trajectory of the same method on run-time vectors through DynamicSystemView (the
// path every 16-state run took before).  Each integrator of the catalog that steps one
// system (the swarm's mr-fleet aside), with its defaults at a short span: 0..0.3 s,
// compared at every 0.05 s; the exponential fast step and the single-rate implicit
// methods at tau_m = 0.5 ms (issue 32's case), the rest at 20 ms; multirate (and
// additive) ones on `rotors`.
TEST(ExponentialFastStep, FixedSizePathOnTheRotorModelEqualsTheDynamicPathBitForBit) {
  for (const IntegratorInfo& info : IntegratorCatalog()) {
    if (info.traits.batched_items) continue;
    for (const char* fast_step : {"explicit", "exponential"}) {
      const bool exponential = std::string(fast_step) == "exponential";
      if (exponential && !info.takes("fast_step")) continue;
      IntegratorOptions o;
      o.name = info.name;
      if (exponential) o.fast_step = fast_step;
      if (info.traits.multirate) {
        o.H = 0.005;
        if (info.takes("m")) o.m = 2;
        if (info.traits.adaptive) o.H.reset();  // mri-adaptive: its error control
      } else if (info.traits.fixed_step && !info.traits.adaptive) {
        o.h = 0.001;
      }
      // The single-rate implicit methods at the stiff lag; arkode-mri's default explicit
      // coupling and inner steps need the mild one.
      const bool stiff = exponential || (info.traits.implicit && !info.traits.multirate);
      RotorParams rp;
      rp.tau_m = stiff ? 0.0005 : 0.02;
      const auto fixed = std::make_shared<const ClosedLoopQuadrotorRotors>(
          Airframe{}, rp, CascadeGains{}, testing::StepReference());
      const Sys view(fixed);
      const Partition p = info.traits.multirate || info.traits.additive
                              ? RotorsPartition()
                              : Registry::BuiltIn().partition("quadrotor-rotors", "none");
      SCOPED_TRACE(info.name + " " + fast_step);
      std::unique_ptr<Integrator<16>> a;
      std::unique_ptr<Integrator<kDynamic>> b;
      try {
        a = MakeIntegrator<16>(o, *fixed, p);
        b = MakeIntegrator<kDynamic>(o, view, p);
      } catch (const InputError& e) {
        ADD_FAILURE() << e.what();
        continue;
      }
      const Eigen::VectorXd y0 = NearReference();
      a->Reset(0.0, RotorsState(y0));
      b->Reset(0.0, y0);
      for (int k = 1; k <= 6; ++k) {
        ASSERT_TRUE(a->AdvanceTo(0.05 * k)) << a->status().reason;
        ASSERT_TRUE(b->AdvanceTo(0.05 * k)) << b->status().reason;
        ASSERT_TRUE((a->y().array() == b->y().array()).all())
            << "t = " << 0.05 * k << ": " << (a->y() - b->y()).transpose();
      }
      EXPECT_EQ(a->stats().rhs_calls_full, b->stats().rhs_calls_full);
      EXPECT_EQ(a->stats().rhs_components(), b->stats().rhs_components());
      EXPECT_EQ(a->stats().jacobian_evals, b->stats().jacobian_evals);
    }
  }
}

TEST(ExponentialFastStep, BadValueOrAnotherIntegratorIsAOneLineErrorNamingTheField) {
  const auto sys = Rotors(0.02);
  auto message = [&](const IntegratorOptions& o) -> std::string {
    try {
      MakeIntegrator<kDynamic>(o, *sys, RotorsPartition());
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string bad = message(MrEuler("forward", 0.01, 2, "implicit"));
  EXPECT_NE(bad.find("integrator.fast_step: unknown value 'implicit'"), std::string::npos) << bad;
  EXPECT_NE(bad.find("exponential"), std::string::npos) << bad;
  EXPECT_EQ(bad.find('\n'), std::string::npos);
  IntegratorOptions rk4;
  rk4.name = "rk4";
  rk4.fast_step = "exponential";
  const std::string other = message(rk4);
  EXPECT_NE(other.find("integrator.fast_step: only the mr-euler family"), std::string::npos)
      << other;
  EXPECT_NE(other.find("not rk4"), std::string::npos) << other;
  // In a configuration too, before any work.
  const Registry reg = Registry::BuiltIn();
  EXPECT_THROW(ParseConfig(reg, LoadConfigTable(std::nullopt,
                                                {"model=quadrotor-rotors", "integrator.name=cvode",
                                                 "integrator.fast_step=exponential"})),
               InputError);
  const Config ok = ParseConfig(
      reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors", "integrator.name=mr-euler-interp",
                                          "integrator.fast_step=exponential"}));
  EXPECT_EQ(ok.integrator.fast_step, "exponential");
}

}  // namespace
}  // namespace quadmr
