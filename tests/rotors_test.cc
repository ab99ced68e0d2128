// The quadrotor with rotor dynamics (SPEC 1.6): mixer, hover, analytic Jacobian against
// central finite differences (also where a clamp is active), group evaluations, the
// registry entry and the eigenvalues that make it the model with a scale separation.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>

#include "core/errors.h"
#include "models/quadrotor_rotors.h"
#include "simulation/config.h"
#include "simulation/problem.h"
#include "simulation/registry.h"
#include "analysis/linearisation.h"
#include "step_reference.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::CentralDifferences;

using testing::StepReference;

ClosedLoopQuadrotorRotors StepRotors(double tau_m = 0.02) {
  RotorParams rp;
  rp.tau_m = tau_m;
  return ClosedLoopQuadrotorRotors(Airframe{}, rp, CascadeGains{}, StepReference());
}

// A state off hover with every term active: small tilt, rates, rotors within 10 %.
RotorsState RandomState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2, 2), vel(-1, 1), ang(-0.4, 0.4),
      rate(-2, 2), spread(0.9, 1.1);
  const double hover = HoverRotorSpeed(Airframe{}, RotorParams{});
  RotorsState y;
  y << pos(rng), pos(rng), pos(rng), vel(rng), vel(rng), vel(rng), ang(rng), ang(rng),
      3 * ang(rng), rate(rng), rate(rng), rate(rng), hover * spread(rng), hover * spread(rng),
      hover * spread(rng), hover * spread(rng);
  return y;
}

Eigen::VectorXd Eval(const OdeSystem<16>& sys, double t, const Eigen::VectorXd& y) {
  RotorsState f = RotorsState::Zero();
  sys.Evaluate(t, RotorsState(y), AllComponents(16), f);
  return f;
}

TEST(RotorMixer, CommandedWrenchIsReproducedByTheCommandedRotorSpeeds) {
  const RotorParams rp;
  const Eigen::Matrix4d mix = MixerMatrix(rp);
  const QuadInput command(5.0, 0.03, -0.02, 0.01);  // N, N m: every T_ic > 0, w < w_max
  const Eigen::Vector4d thrust = mix * command;
  RotorSpeeds w;
  for (int i = 0; i < 4; ++i) w[i] = RotorSpeedCommand(rp, thrust[i]);
  EXPECT_LT((RotorWrench(rp, w) - command).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(RotorMixer, SpeedCommandIsClampedAtZeroThrustAndAtWmax) {
  const RotorParams rp;
  EXPECT_EQ(RotorSpeedCommand(rp, -1.0), 0.0);
  EXPECT_EQ(RotorSpeedCommand(rp, 10.0), rp.w_max);  // sqrt(10 / kT) = 1736 rad/s
  EXPECT_EQ(RotorSpeedCommandDerivative(rp, -1.0), 0.0);
  EXPECT_EQ(RotorSpeedCommandDerivative(rp, 10.0), 0.0);
}

TEST(RotorMixer, WrenchJacobianMatchesCentralDifferences) {
  const RotorParams rp;
  const Eigen::VectorXd w = Eigen::Vector4d(610, 590, 605, 598);
  auto f = [&](const Eigen::VectorXd& ww) { return Eigen::VectorXd(RotorWrench(rp, ww)); };
  const Eigen::MatrixXd fd = CentralDifferences(f, w);
  EXPECT_LT((RotorWrenchJacobian(rp, w) - fd).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(QuadrotorRotors, HoversWithZeroDerivativeAtTheReferenceWithRotorsAtHoverSpeed) {
  Reference ref;
  ref.z = 1.0;
  const ClosedLoopQuadrotorRotors sys(Airframe{}, RotorParams{}, CascadeGains{}, ref);
  RotorsState y = RotorsState::Zero();
  y[kZ] = 1.0;
  y.tail<4>().setConstant(HoverRotorSpeed(Airframe{}, RotorParams{}));
  EXPECT_NEAR(y[kW1], 600.1, 0.1);  // SPEC 1.6: about 600 rad/s
  RotorsState f = RotorsState::Constant(1.0);
  sys.Evaluate(0.0, y, AllComponents(16), f);
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-11);
}

TEST(QuadrotorRotors, JacobianMatchesCentralDifferencesAtRandomStates) {
  std::mt19937_64 rng(11);
  for (double tau : {0.02, 0.0005}) {
    const ClosedLoopQuadrotorRotors sys = StepRotors(tau);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd y = RandomState(rng);
      Matrix<16> jac;
      sys.EvaluateJacobian(0.4, RotorsState(y), jac);
      const Eigen::MatrixXd fd =
          CentralDifferences([&](const Eigen::VectorXd& yy) { return Eval(sys, 0.4, yy); }, y);
      // Entries reach 1/tau_m d w_cmd/dy ~ 1e5: compare relative to the entry.
      const Eigen::ArrayXXd scale = fd.array().abs().max(1.0);
      EXPECT_LT(((jac - fd).array().abs() / scale).maxCoeff(), 1e-6)
          << "tau_m " << tau << " trial " << trial;
    }
  }
}

TEST(QuadrotorRotors, ClampedRotorHasZeroCommandDerivativeAsFiniteDifferencesSay) {
  // A yaw error of 2 rad asks for more yaw torque than the rotors give: T1c, T3c above
  // kT w_max^2 (clamped at w_max), T2c, T4c below 0 (clamped at 0).
  Reference ref = StepReference();
  ref.psi = 2.0;
  const ClosedLoopQuadrotorRotors sys(Airframe{}, RotorParams{}, CascadeGains{}, ref);
  RotorsState y = RotorsState::Zero();
  y.tail<4>().setConstant(600.0);
  Matrix<16> jac;
  sys.EvaluateJacobian(0.0, y, jac);
  const Eigen::MatrixXd fd = CentralDifferences(
      [&](const Eigen::VectorXd& yy) { return Eval(sys, 0.0, yy); }, Eigen::VectorXd(y));
  EXPECT_LT((jac - fd).cwiseAbs().maxCoeff(), 1e-6);
  for (int i = kW1; i <= kW4; ++i)
    EXPECT_EQ((jac.block<1, 12>(i, 0).cwiseAbs().maxCoeff()), 0.0) << "rotor " << i - kW1 + 1;
}

TEST(QuadrotorRotors, SplitEvaluationEqualsFullEvaluationBitForBitForEveryPartition) {
  std::mt19937_64 rng(3);
  const ClosedLoopQuadrotorRotors sys = StepRotors();
  const Registry reg = Registry::BuiltIn();
  for (const auto& name : reg.partition_names("quadrotor-rotors")) {
    const Partition p = reg.partition("quadrotor-rotors", name);
    const RotorsState y = RandomState(rng);
    RotorsState full = RotorsState::Zero(), split = RotorsState::Constant(-7.0);
    sys.Evaluate(0.2, y, p.all(), full);
    sys.Evaluate(0.2, y, p.slow(), split);
    sys.Evaluate(0.2, y, p.fast, split);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(full[i], split[i]) << name << " component " << i;
  }
}

// Issue 27: a group evaluation computes only the trigonometry its components read.  Any
// set of states may be a user's group: each of the 65536 is checked against the full
// evaluation bit for bit (entries outside the group untouched), and 2000 random held
// sets against plain calls.
TEST(QuadrotorRotors, EveryGroupAndRandomHeldSetsEqualTheFullEvaluationBitForBit) {
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::uniform_int_distribution<ComponentMask> mask(1, (1u << 16) - 2);
  const ClosedLoopQuadrotorRotors sys = StepRotors();
  const auto same = [](double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  };
  const RotorsState y = RandomState(rng);
  RotorsState full = RotorsState::Zero();
  sys.Evaluate(0.3, y, AllComponents(16), full);
  int mismatches = 0;
  for (ComponentMask group = 0; group < (1u << 16); ++group) {
    RotorsState out = RotorsState::Constant(-7.0);
    sys.Evaluate(0.3, y, ComponentSet(group), out);
    for (int i = 0; i < 16; ++i)
      if (!same(out[i], ((group >> i) & 1u) ? full[i] : -7.0)) ++mismatches;
  }
  int evaluators = 0;
  for (int n = 0; n < 2000; ++n) {
    const ComponentMask held_set = mask(rng);
    auto held = sys.MakeHeldSlowEvaluator(ComponentSet(held_set));
    if (!held) continue;
    ++evaluators;
    held->Hold(0.3, y);
    RotorsState other = y;
    for (int i = 0; i < 16; ++i)
      if (!((held_set >> i) & 1u)) other[i] += (i >= kW1 ? 50.0 : 1.0) * jitter(rng);
    const ComponentMask free_set = AllComponents(16) & ~held_set;
    for (ComponentMask which : {free_set, held_set, AllComponents(16)}) {
      RotorsState plain = RotorsState::Constant(-7.0), cached = RotorsState::Constant(-7.0);
      sys.Evaluate(0.3, other, ComponentSet(which), plain);
      held->Evaluate(0.3, other, ComponentSet(which), cached);
      for (int i = 0; i < 16; ++i)
        if (!same(plain[i], cached[i])) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(evaluators, 100);
}

// SPEC 1.5 on the rotor model: through the held-slow evaluator a call reuses what
// depends on the held states only; the result is bit for bit the plain evaluation's,
// for every partition, group and state sharing the held entries, at other times too
// (the circle's x_r, y_r move, so its tilt and rotor commands are recomputed).
TEST(QuadrotorRotors, HeldSlowEvaluationEqualsPlainEvaluationBitForBitForEveryPartition) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  Reference circle;
  circle.kind = Reference::Kind::kCircle;
  circle.z = 1.0;
  const ClosedLoopQuadrotorRotors systems[] = {
      StepRotors(), ClosedLoopQuadrotorRotors(Airframe{}, RotorParams{}, CascadeGains{}, circle)};
  const Registry reg = Registry::BuiltIn();
  int evaluators = 0;
  for (const ClosedLoopQuadrotorRotors& sys : systems)
    for (const auto& name : reg.partition_names("quadrotor-rotors")) {
      const Partition p = reg.partition("quadrotor-rotors", name);
      auto held = sys.MakeHeldSlowEvaluator(p.slow());
      if (!held) continue;
      ++evaluators;
      const RotorsState y = RandomState(rng);
      held->Hold(0.2, y);
      for (double t : {0.2, 0.25, 1.7}) {
        RotorsState other = y;  // the same slow entries, other fast ones
        for (int i = 0; i < 16; ++i)
          if (p.is_fast(i)) other[i] += (i >= kW1 ? 50.0 : 1.0) * jitter(rng);
        for (const ComponentSet& which : {p.fast, p.slow(), p.all(), ComponentSet(Bit(kW2)),
                                          ComponentSet(Bit(kW1) | Bit(kW3) | Bit(kQ))}) {
          RotorsState plain = RotorsState::Constant(-7.0), cached = RotorsState::Constant(-7.0);
          sys.Evaluate(t, other, which, plain);
          held->Evaluate(t, other, which, cached);
          for (int i = 0; i < 16; ++i)
            EXPECT_EQ(std::bit_cast<std::uint64_t>(plain[i]), std::bit_cast<std::uint64_t>(cached[i]))
                << name << " t = " << t << " component " << i;
        }
      }
    }
  // Every partition holds something: the rotors' wrench where they are slow, the
  // trigonometry (and more) where the angles are.  `none` has nothing fast, but an
  // evaluator holding everything is still one.
  EXPECT_EQ(evaluators, 2 * static_cast<int>(reg.partition_names("quadrotor-rotors").size()));
}

// On `rotors` every controller input is slow: the evaluator holds the four w_i,cmd and a
// rotor call reads the rotor speeds only.  Seen by a caller's error (the contract's):
// body entries changed behind the evaluator's back leave the rotor call unchanged, while
// on `rotors+rates` (u2..u4 read p, q, r) a changed rate changes it.
TEST(QuadrotorRotors, OnRotorsTheHeldRotorCallIsTheFourLagsOfHeldCommands) {
  const ClosedLoopQuadrotorRotors sys = StepRotors(0.0005);
  const Registry reg = Registry::BuiltIn();
  // Near the step's reference (1, 1, 1, yaw 0.5), so that no w_i,cmd is clamped (a
  // clamped command would not see the rates either).
  RotorsState y;
  const double hover = HoverRotorSpeed(Airframe{}, RotorParams{});
  y << 0.9, 1.1, 0.95, 0.05, -0.05, 0.02, 0.02, -0.03, 0.45, 0.1, -0.1, 0.05, 1.01 * hover,
      0.99 * hover, 1.02 * hover, 0.98 * hover;
  RotorsState moved = y;
  moved.head<12>().array() += 0.01;
  const ComponentSet rotors = reg.partition("quadrotor-rotors", "rotors").fast;
  auto held = sys.MakeHeldSlowEvaluator(reg.partition("quadrotor-rotors", "rotors").slow());
  ASSERT_NE(held, nullptr);
  held->Hold(0.0, y);
  RotorsState at_hold = RotorsState::Zero(), after = RotorsState::Zero(), plain = RotorsState::Zero();
  held->Evaluate(0.0, y, rotors, at_hold);
  held->Evaluate(0.0, moved, rotors, after);
  sys.Evaluate(0.0, moved, rotors, plain);
  for (int i = kW1; i <= kW4; ++i) {
    EXPECT_EQ(at_hold[i], after[i]) << i;
    EXPECT_NE(plain[i], after[i]) << i;  // the plain call does read the body
    // w_i' = (w_i,cmd - w_i) / tau_m with w_i,cmd from the controller at y.
    RotorsState f = RotorsState::Zero();
    sys.Evaluate(0.0, y, AllComponents(16), f);
    EXPECT_EQ(after[i], f[i]);
  }
  const Partition rates = reg.partition("quadrotor-rotors", "rotors+rates");
  auto partial = sys.MakeHeldSlowEvaluator(rates.slow());
  ASSERT_NE(partial, nullptr);
  partial->Hold(0.0, y);
  RotorsState other_rate = y, a = RotorsState::Zero(), b = RotorsState::Zero();
  other_rate[kR] += 0.5;
  partial->Evaluate(0.0, y, rates.fast, a);
  partial->Evaluate(0.0, other_rate, rates.fast, b);
  for (int i = kW1; i <= kW4; ++i) EXPECT_NE(a[i], b[i]) << i;  // u4 reads r
}

TEST(QuadrotorRotors, GroupEvaluationWritesOnlyTheRequestedComponents) {
  std::mt19937_64 rng(5);
  const ClosedLoopQuadrotorRotors sys = StepRotors();
  const RotorsState y = RandomState(rng);
  for (ComponentMask which : {Bit(kW2), Bit(kW1) | Bit(kQ), Bit(kX) | Bit(kR)}) {
    RotorsState f = RotorsState::Constant(42.0);
    sys.Evaluate(0.0, y, which, f);
    for (int i = 0; i < 16; ++i) {
      if (which & Bit(i)) EXPECT_NE(f[i], 42.0) << i;
      else EXPECT_EQ(f[i], 42.0) << i;
    }
  }
}

TEST(QuadrotorRotors, RegistryEntryHasTheStatesPartitionsAndHoverStartOfSpec16) {
  const Registry reg = Registry::BuiltIn();
  const ModelInfo& info = reg.model("quadrotor-rotors");
  ASSERT_EQ(info.state_names.size(), 16u);
  EXPECT_EQ(info.state_names[12], "w1");
  EXPECT_TRUE(info.capabilities.position && info.capabilities.reference);
  EXPECT_EQ(reg.partition("quadrotor-rotors", "rotors").fast_count(), 4);
  EXPECT_EQ(reg.partition("quadrotor-rotors", "rotors+rates").fast_count(), 7);
  EXPECT_EQ(reg.partition("quadrotor-rotors", "paper").fast_count(), 4);
  const Config c = ParseConfig(reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors",
                                                                   "params.tau_m=0.001"}));
  const auto problem = BuildProblem(reg, c);
  const Eigen::VectorXd y0 = problem->initial_state();
  EXPECT_EQ(y0.head<12>().cwiseAbs().maxCoeff(), 0.0);  // scenario step: at rest at 0
  EXPECT_NEAR(y0[12], std::sqrt(0.4875 * 9.81 / (4 * 3.32e-6)), 1e-9);
  // tau_m reaches the model: w' = (w_cmd - w) / tau_m at t = 0.
  const Eigen::MatrixXd j = problem->Jacobian(0.0, y0);
  EXPECT_DOUBLE_EQ(j(12, 12), -1000.0);
}

TEST(QuadrotorRotors, BadRotorParameterIsAOneLineErrorNamingTheField) {
  const Registry reg = Registry::BuiltIn();
  try {
    ParseConfig(reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors", "params.tau_m=0"}));
    ADD_FAILURE() << "tau_m = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("params.tau_m"), std::string::npos) << e.what();
  }
  // ardrone2 has no rotor parameters: refused when the problem is built, naming one.
  const Config c = ParseConfig(
      reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors", "airframe=ardrone2"}));
  EXPECT_THROW(BuildProblem(reg, c), InputError);
}

// |Re lambda| of the closed-loop Jacobian along scenario step at t = 1, 2, ..., 5
// (as the eigen study linearises), descending, per time.  Not at t = 0: the rotors
// start at hover while the controller commands the step, so there the mixer's
// d w_cmd / d T (at w_cmd) and the wrench's d u / d w (at w) differ and the loop gain
// through each rotor is not the 12-state model's.
std::vector<std::vector<double>> DecayRates(double tau_m) {
  const Registry reg = Registry::BuiltIn();
  const Config c = ParseConfig(
      reg, LoadConfigTable(std::nullopt, {"model=quadrotor-rotors",
                                          "params.tau_m=" + std::to_string(tau_m)}));
  const auto problem = BuildProblem(reg, c);
  std::vector<std::vector<double>> out;
  for (const auto& point : LineariseAlongReference(*problem, {1, 2, 3, 4, 5}, "times")) {
    const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(point.J).eigenvalues();
    std::vector<double> rates;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) rates.push_back(std::abs(lambda[i].real()));
    std::sort(rates.rbegin(), rates.rend());
    out.push_back(rates);
  }
  return out;
}

TEST(QuadrotorRotors, AtHalfAMillisecondRotorModesNear2000AndTheNextNear14) {
  for (const std::vector<double>& r : DecayRates(0.0005)) {
    for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(r[i], 2000.0, 50.0) << i;
    EXPECT_NEAR(r[4], 14.0, 1.0);
    EXPECT_GT(r[3] / r[4], 130.0);  // SPEC 1.6: a gap of about 140
  }
}

// Flightmare's tau_m = 1e-4 s (SPEC 4.8): the linearisation runs along CVODE at 1e-12
// (SPEC 4.1).  Along the paper's RK4 at h = 0.001 it could not: h / tau_m = 10 is beyond
// RK4's real-axis limit 2.79, and that run blows up at t = 0.002 s.
TEST(QuadrotorRotors, AtFlightmaresTenthOfAMillisecondRotorModesNear10000) {
  for (const std::vector<double>& r : DecayRates(0.0001)) {
    for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(r[i], 1e4, 100.0) << i;
    EXPECT_NEAR(r[4], 14.0, 1.0);
    EXPECT_GT(r[3] / r[4], 650.0);
  }
}

TEST(QuadrotorRotors, AtTwentyMillisecondsThereIsNoGap) {
  // The rotor lag (1/tau_m = 50 1/s) mixes with the body's modes: no ratio between
  // consecutive decay rates of the fast modes comes near the 140 of tau_m = 0.5 ms.
  for (const std::vector<double>& r : DecayRates(0.02))
    for (size_t i = 0; i + 1 < 6; ++i) EXPECT_LT(r[i] / r[i + 1], 5.0) << i;
}

}  // namespace
}  // namespace quadmr
