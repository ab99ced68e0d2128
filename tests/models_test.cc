// The models of SPEC 1: analytic Jacobians against central finite differences, the
// split evaluation against the full one, admissibility checks, verification problems.

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

#include "models/quadrotor.h"
#include "core/errors.h"
#include "simulation/registry.h"
#include "models/verification.h"
#include "step_reference.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::CentralDifferences;

QuadState RandomState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2, 2), vel(-1, 1), ang(-0.6, 0.6), rate(-2, 2);
  QuadState y;
  y << pos(rng), pos(rng), pos(rng), vel(rng), vel(rng), vel(rng), ang(rng), ang(rng),
      3 * ang(rng), rate(rng), rate(rng), rate(rng);
  return y;
}

ClosedLoopQuadrotor StepClosedLoop() {
  return ClosedLoopQuadrotor(Airframe{}, CascadeGains{}, testing::StepReference());
}

template <int N>
Eigen::VectorXd Eval(const OdeSystem<N>& sys, double t, const Eigen::VectorXd& y) {
  Vector<N> f = Vector<N>::Zero();
  sys.Evaluate(t, Vector<N>(y), AllComponents(N), f);
  return f;
}

TEST(QuadrotorDynamics, StateAndInputJacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(7);
  const Airframe af;
  for (int trial = 0; trial < 20; ++trial) {
    const QuadState y = RandomState(rng);
    const QuadInput u(af.m * af.g * 1.1, 0.002, -0.003, 0.001);
    QuadJacobian fy;
    QuadInputJacobian fu;
    QuadrotorDynamicsJacobians(af, y, u, fy, fu);
    auto f_of_y = [&](const Eigen::VectorXd& yy) {
      QuadState f = QuadState::Zero();
      QuadrotorDynamics(af, QuadState(yy), AttitudeTrig(QuadState(yy)), u, AllComponents(12), f);
      return Eigen::VectorXd(f);
    };
    auto f_of_u = [&](const Eigen::VectorXd& uu) {
      QuadState f = QuadState::Zero();
      QuadrotorDynamics(af, y, AttitudeTrig(y), QuadInput(uu), AllComponents(12), f);
      return Eigen::VectorXd(f);
    };
    EXPECT_LT((fy - CentralDifferences(f_of_y, y)).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
    EXPECT_LT((fu - CentralDifferences(f_of_u, Eigen::VectorXd(u))).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(ClosedLoopQuadrotor, JacobianMatchesCentralDifferencesAtRandomStates) {
  std::mt19937_64 rng(11);
  const ClosedLoopQuadrotor sys = StepClosedLoop();
  for (int trial = 0; trial < 20; ++trial) {
    const QuadState y = RandomState(rng);
    QuadJacobian jac;
    sys.EvaluateJacobian(0.3, y, jac);
    const Eigen::MatrixXd fd =
        CentralDifferences([&](const Eigen::VectorXd& yy) { return Eval<12>(sys, 0.3, yy); }, y);
    const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
    EXPECT_LT((jac - fd).cwiseAbs().maxCoeff() / scale, 1e-6) << "trial " << trial;
  }
}

TEST(ClosedLoopQuadrotor, JacobianMatchesFiniteDifferencesWhereTiltSaturates) {
  // Far from the reference the tanh saturation is active: its derivative matters.
  Reference ref;
  ref.x = 8; ref.y = -6; ref.z = 2; ref.psi = 1.2;
  const ClosedLoopQuadrotor sys(Airframe{}, CascadeGains{}, ref);
  QuadState y = QuadState::Zero();
  y[kPhi] = 0.1; y[kTheta] = -0.2; y[kPsi] = 0.4;
  QuadJacobian jac;
  sys.EvaluateJacobian(0.0, y, jac);
  const Eigen::MatrixXd fd =
      CentralDifferences([&](const Eigen::VectorXd& yy) { return Eval<12>(sys, 0.0, yy); }, y);
  EXPECT_LT((jac - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ClosedLoopQuadrotor, SplitEvaluationEqualsFullEvaluationBitForBit) {
  std::mt19937_64 rng(3);
  const ClosedLoopQuadrotor sys = StepClosedLoop();
  const Registry reg = Registry::BuiltIn();
  for (const auto& name : reg.partition_names("quadrotor")) {
    const Partition p = reg.partition("quadrotor", name);
    const QuadState y = RandomState(rng);
    QuadState full = QuadState::Zero(), split = QuadState::Constant(-7.0);
    sys.Evaluate(0.2, y, p.all(), full);
    sys.Evaluate(0.2, y, p.slow(), split);
    sys.Evaluate(0.2, y, p.fast, split);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(full[i], split[i]) << name << " component " << i;
  }
}

// SPEC 1.5: a group costs what it computes.  Through the held-slow evaluator a call
// reuses what depends on the held (slow) states only; the result is bit for bit the
// plain evaluation's, for every group and every state that shares the held entries,
// at other times too (the circle's reference moves, so its tilt commands are
// recomputed; its z and yaw are constant, so the thrust command is reused).
TEST(ClosedLoopQuadrotor, HeldSlowEvaluationEqualsPlainEvaluationBitForBit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  Reference circle;
  circle.kind = Reference::Kind::kCircle;
  circle.z = 1.0;
  const ClosedLoopQuadrotor systems[] = {StepClosedLoop(),
                                         ClosedLoopQuadrotor(Airframe{}, CascadeGains{}, circle)};
  const Registry reg = Registry::BuiltIn();
  int evaluators = 0;
  for (const ClosedLoopQuadrotor& sys : systems)
    for (const auto& name : reg.partition_names("quadrotor")) {
      const Partition p = reg.partition("quadrotor", name);
      auto held = sys.MakeHeldSlowEvaluator(p.slow());
      if (!held) continue;
      ++evaluators;
      const QuadState y = RandomState(rng);
      held->Hold(0.2, y);
      for (double t : {0.2, 0.25, 1.7}) {
        QuadState other = y;  // the same slow entries, other fast ones
        for (int i = 0; i < 12; ++i)
          if (p.is_fast(i)) other[i] += jitter(rng);
        for (const ComponentSet& which : {p.fast, p.slow(), p.all()}) {
          QuadState plain = QuadState::Constant(-7.0), cached = QuadState::Constant(-7.0);
          sys.Evaluate(t, other, which, plain);
          held->Evaluate(t, other, which, cached);
          for (int i = 0; i < 12; ++i)
            EXPECT_EQ(std::bit_cast<std::uint64_t>(plain[i]), std::bit_cast<std::uint64_t>(cached[i]))
                << name << " t = " << t << " component " << i;
        }
      }
    }
  // paper and rates hold the attitude's trigonometry (and more) in both scenarios.
  EXPECT_GE(evaluators, 4);
}

// Issue 27: a group evaluation computes only the trigonometry and the controller inputs
// its components read.  A user's partition may be any set of states, so every one of
// the 4096 groups is checked: each entry is bit for bit the full evaluation's (and the
// entries outside the group stay untouched); and, holding every one of the 4096 sets
// of states that yields an evaluator, its calls equal the plain ones bit for bit.
TEST(ClosedLoopQuadrotor, EveryGroupAndEveryHeldSetEqualsTheFullEvaluationBitForBit) {
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  Reference circle;
  circle.kind = Reference::Kind::kCircle;
  circle.z = 1.0;
  const ClosedLoopQuadrotor systems[] = {StepClosedLoop(),
                                         ClosedLoopQuadrotor(Airframe{}, CascadeGains{}, circle)};
  const auto same = [](double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  };
  int mismatches = 0, evaluators = 0;
  for (const ClosedLoopQuadrotor& sys : systems) {
    const QuadState y = RandomState(rng);
    QuadState full = QuadState::Zero();
    sys.Evaluate(0.3, y, AllComponents(12), full);
    for (ComponentMask group = 0; group < (1u << 12); ++group) {
      QuadState out = QuadState::Constant(-7.0);
      sys.Evaluate(0.3, y, ComponentSet(group), out);
      for (int i = 0; i < 12; ++i)
        if (!same(out[i], ((group >> i) & 1u) ? full[i] : -7.0)) ++mismatches;
    }
    for (ComponentMask held_set = 1; held_set + 1 < (1u << 12); ++held_set) {
      auto held = sys.MakeHeldSlowEvaluator(ComponentSet(held_set));
      if (!held) continue;
      ++evaluators;
      held->Hold(0.3, y);
      QuadState other = y;  // the same held entries, other free ones
      for (int i = 0; i < 12; ++i)
        if (!((held_set >> i) & 1u)) other[i] += jitter(rng);
      const ComponentMask free_set = AllComponents(12) & ~held_set;
      for (double t : {0.3, 1.1})
        for (ComponentMask which : {free_set, held_set, AllComponents(12)}) {
          QuadState plain = QuadState::Constant(-7.0), cached = QuadState::Constant(-7.0);
          sys.Evaluate(t, other, ComponentSet(which), plain);
          held->Evaluate(t, other, ComponentSet(which), cached);
          for (int i = 0; i < 12; ++i)
            if (!same(plain[i], cached[i])) ++mismatches;
        }
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(evaluators, 100);
}

TEST(ClosedLoopQuadrotor, OffersNoHeldEvaluatorWhereNoTermDependsOnHeldStatesAlone) {
  // `attitude` makes every angle fast: trigonometry, thrust and tilt commands all
  // depend on a fast state, so there is nothing to reuse.
  const ClosedLoopQuadrotor sys = StepClosedLoop();
  const Partition attitude = Registry::BuiltIn().partition("quadrotor", "attitude");
  EXPECT_EQ(sys.MakeHeldSlowEvaluator(attitude.slow()), nullptr);
  EXPECT_NE(sys.MakeHeldSlowEvaluator(Registry::BuiltIn().partition("quadrotor", "paper").slow()),
            nullptr);
}

TEST(ClosedLoopQuadrotor, GroupEvaluationWritesOnlyTheRequestedComponents) {
  const ClosedLoopQuadrotor sys = StepClosedLoop();
  const QuadState y = QuadState::Constant(0.1);
  QuadState f = QuadState::Constant(42.0);
  sys.Evaluate(0.0, y, Bit(kVx) | Bit(kQ), f);
  for (int i = 0; i < 12; ++i) {
    if (i == kVx || i == kQ) EXPECT_NE(f[i], 42.0);
    else EXPECT_EQ(f[i], 42.0);
  }
}

TEST(ClosedLoopQuadrotor, HoversWithZeroDerivativeAtTheReference) {
  // At the reference with zero velocities and attitude, thrust balances gravity.
  Reference ref;
  ref.z = 1.0;
  const ClosedLoopQuadrotor sys(Airframe{}, CascadeGains{}, ref);
  QuadState y = QuadState::Zero();
  y[kZ] = 1.0;
  QuadState f = QuadState::Constant(1.0);
  sys.Evaluate(0.0, y, AllComponents(12), f);
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-14);
}

TEST(QuadrotorState, NearVerticalPitchIsReportedAsSingularAttitude) {
  QuadState y = QuadState::Zero();
  y[kTheta] = M_PI / 2 - 1e-5;
  EXPECT_NE(CheckQuadrotorState(y, false).find("singular attitude"), std::string::npos);
  y[kTheta] = 0.3;
  EXPECT_TRUE(CheckQuadrotorState(y, false).empty());
  y[kVx] = std::nan("");
  EXPECT_NE(CheckQuadrotorState(y, false).find("non-finite"), std::string::npos);
}

TEST(Kpr, JacobianMatchesCentralDifferencesAndExactSolutionSolvesTheOde) {
  const KprSystem sys(KprParams{});
  for (double t : {0.0, 0.37, 1.3, 4.2}) {
    const Vector<2> y(1.2, 1.5);
    Matrix<2> jac;
    sys.EvaluateJacobian(t, y, jac);
    const Eigen::MatrixXd fd =
        CentralDifferences([&](const Eigen::VectorXd& yy) { return Eval<2>(sys, t, yy); }, y);
    EXPECT_LT((jac - fd).cwiseAbs().maxCoeff(), 1e-5 * fd.cwiseAbs().maxCoeff());
    // On the exact solution the RHS equals the exact derivative.
    const double dt = 1e-6;
    const Eigen::VectorXd dexact = (sys.Exact(t + dt) - sys.Exact(t - dt)) / (2 * dt);
    const Eigen::VectorXd f = Eval<2>(sys, t, sys.Exact(t));
    EXPECT_LT((f - dexact).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Linear2, ExactSolutionSolvesTheOde) {
  const Linear2System sys(Linear2Params{});
  const Vector<2> y0(1.0, 1.0);
  for (double t : {0.1, 0.5, 2.0}) {
    const double dt = 1e-6;
    const Eigen::VectorXd d = (sys.Exact(t + dt, 0, y0) - sys.Exact(t - dt, 0, y0)) / (2 * dt);
    EXPECT_LT((Eval<2>(sys, t, sys.Exact(t, 0, y0)) - d).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Registry, UnknownNamesListTheValidChoices) {
  Registry reg = Registry::BuiltIn();
  try {
    reg.partition("quadrotor", "fastest");
    FAIL();
  } catch (const InputError& e) {
    std::string valid;
    for (const auto& name : reg.partition_names("quadrotor")) valid += (valid.empty() ? "" : ", ") + name;
    EXPECT_NE(std::string(e.what()).find("(valid: " + valid + ")"), std::string::npos) << e.what();
  }
  EXPECT_THROW(reg.model("hexacopter"), InputError);
  EXPECT_THROW(reg.AddPartition("quadrotor", "bad", {"vx", "omega"}), InputError);
}

TEST(Registry, AddedPartitionIsAvailableByNameWithOneRegistration) {
  Registry reg = Registry::BuiltIn();
  reg.AddPartition("quadrotor", "velocities", {"vx", "vy", "vz"});
  const Partition p = reg.partition("quadrotor", "velocities");
  EXPECT_EQ(p.fast, Bit(kVx) | Bit(kVy) | Bit(kVz));
  EXPECT_EQ(p.slow_count(), 9);
}

}  // namespace
}  // namespace quadmr
