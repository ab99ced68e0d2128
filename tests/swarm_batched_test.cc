// The swarm's batched path (issue 24; models/swarm_batched.cc, methods/batched_integrators.h)
// against the scalar one, the reference: the RHS to 1e-13 relative per state (scaled by
// max(1, |f|)) over random states, every group the integrators ask for, every swarm size
// from 1 to 17 (every remainder modulo the 8 vehicles of a block) and both vehicles; the
// held-slow evaluation of SPEC 1.5; euler, heun, rk4 and the mr-euler family to 1e-12
// over a short span with the same counters; and the one-line refusals of the option.

#include <gtest/gtest.h>

#include <hwy/targets.h>

#include <random>

#include "core/errors.h"
#include "models/swarm.h"
#include "simulation/config.h"
#include "simulation/registry.h"
#include "step_reference.h"

namespace quadmr {
namespace {

Reference CircleReference() {
  Reference r;
  r.kind = Reference::Kind::kCircle;
  r.z = 1.0;
  return r;
}

Swarm MakeSwarm(int n, SwarmVehicle v, const Reference& ref = testing::StepReference()) {
  return Swarm(Airframe{}, CascadeGains{}, ref, SwarmParams{n, 2, 0.2, 2.0, v, RotorParams{}});
}

// The initial state moved at random (angles by up to 0.4 rad, rotors by up to 15 %).
Eigen::VectorXd RandomState(const Swarm& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  Eigen::VectorXd y = s.InitialState();
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const int c = static_cast<int>(i % s.vehicle_dim());
    y[i] += c >= kW1 ? 0.35 * u(rng) * y[i] : u(rng);
  }
  return y;
}

// The vehicle groups the integrators evaluate: all, and the slow and fast groups of the
// partitions (paper, rates; with rotors also rotors).
std::vector<ComponentMask> Groups(int n) {
  const ComponentMask paper = Bit(kVx) | Bit(kVy) | Bit(kQ) | Bit(kR);
  const ComponentMask rates = Bit(kP) | Bit(kQ) | Bit(kR);
  std::vector<ComponentMask> g = {AllComponents(n), paper, AllComponents(n) & ~paper, rates,
                                  AllComponents(n) & ~rates};
  if (n == kRotorsDim) {
    const ComponentMask rotors = AllComponents(16) & ~AllComponents(12);
    g.push_back(rotors);
    g.push_back(AllComponents(12));
    g.push_back(rotors | rates);
  }
  return g;
}

ComponentSet Lift(ComponentMask vehicle, int n, int vehicles) {
  ComponentSet s;
  for (int i = 0; i < vehicles; ++i)
    for (int c = 0; c < n; ++c)
      if ((vehicle >> c) & 1u) s.insert(n * i + c);
  return s;
}

// f_batched against f_scalar on the group: 1e-13 relative per state; the entries outside
// the group untouched (both start at the same sentinel, compared in the same loop).
void ExpectAgree(const Swarm& s, double t, const Eigen::VectorXd& y, ComponentMask group,
                 BatchedEvaluator& eval, const std::string& what) {
  const int n = s.vehicle_dim();
  Eigen::VectorXd fs = Eigen::VectorXd::Constant(s.dim(), 7.25);
  s.Evaluate(t, y, Lift(group, n, s.vehicles()), fs);
  std::vector<double> yb(s.batch_size()), fb(s.batch_size(), 7.25);
  s.ToBlocks(y.data(), yb.data());
  eval.Evaluate(t, yb.data(), group, fb.data());
  Eigen::VectorXd f = Eigen::VectorXd::Constant(s.dim(), -1.0);
  s.FromBlocks(fb.data(), f.data());
  // The scale of an entry is max(1, |f|), and for a rotor the size of the two terms its
  // w' = (w_cmd - w) / tau_m is the difference of, |w| / tau_m (3e4 1/s^2 at hover):
  // where a lag has nearly settled, |f| is small and a few ULP of w_cmd (the vector
  // trig inside the controller) are 1e-13 of the terms, not of their difference.
  double worst = 0.0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    double scale = std::max(1.0, std::abs(fs[i]));
    if (i % n >= kW1) scale = std::max(scale, std::abs(y[i]) / s.params().rotors.tau_m);
    worst = std::max(worst, std::abs(f[i] - fs[i]) / scale);
  }
  EXPECT_LT(worst, 1e-13) << what << " N = " << s.vehicles() << " group 0x" << std::hex << group;
}

void ExpectRhsAgreesEverywhere(std::mt19937_64& rng) {
  for (SwarmVehicle v : {SwarmVehicle::kQuadrotor, SwarmVehicle::kRotors})
    for (const Reference& ref : {testing::StepReference(), CircleReference()})
      for (int N = 1; N <= 17; ++N) {
        const Swarm s = MakeSwarm(N, v, ref);
        ASSERT_EQ(s.lanes(), 8);
        auto eval = s.MakeBatchedEvaluator(0);
        for (int trial = 0; trial < 2; ++trial) {
          const Eigen::VectorXd y = RandomState(s, rng);
          for (ComponentMask g : Groups(s.vehicle_dim())) ExpectAgree(s, 0.37 + trial, y, g, *eval, "plain");
        }
      }
}

TEST(SwarmBatched, RhsAgreesWithTheScalarPathForEverySizeGroupAndVehicle) {
  std::mt19937_64 rng(24);
  ExpectRhsAgreesEverywhere(rng);
}

// The same on every instruction set Highway compiled that this CPU runs (AVX-512, AVX2,
// SSE4, ... and the portable EMU128 fallback), each forced in turn.
TEST(SwarmBatched, EveryDispatchTargetAgreesWithTheScalarPath) {
  std::mt19937_64 rng(7);
  const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
  EXPECT_GE(targets.size(), 2u);
  const Swarm probe = MakeSwarm(3, SwarmVehicle::kQuadrotor);
  for (std::int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    SCOPED_TRACE(probe.batched_path());
    EXPECT_NE(probe.batched_path().find(hwy::TargetName(target)), std::string::npos);
    ExpectRhsAgreesEverywhere(rng);
  }
  hwy::SetSupportedTargetsForTest(0);  // back to the CPU's best
}

TEST(SwarmBatched, BlockLayoutRoundTripsAndPadsWithVehicleZero) {
  const Swarm s = MakeSwarm(11, SwarmVehicle::kRotors);
  std::mt19937_64 rng(5);
  const Eigen::VectorXd y = RandomState(s, rng);
  std::vector<double> b(s.batch_size(), -3.0);
  ASSERT_EQ(b.size(), 2u * 16u * 8u);
  s.ToBlocks(y.data(), b.data());
  Eigen::VectorXd back = Eigen::VectorXd::Zero(s.dim());
  s.FromBlocks(b.data(), back.data());
  EXPECT_EQ(back, y);
  // Vehicle 11 (block 1, lane 3) is padding: vehicle 0's state.
  for (int c = 0; c < 16; ++c) EXPECT_EQ(b[(16 + c) * 8 + 3], y[c]);
  EXPECT_TRUE(s.QuickCheckBlocks(b.data()));
  b[(16 + kTheta) * 8 + 2] = 1.52;  // vehicle 10's theta beyond the quick test's 1.5
  EXPECT_FALSE(s.QuickCheckBlocks(b.data()));
}

// SPEC 1.5 per vehicle: held terms computed at Hold, reused on states whose held
// components are those of Hold; the values those of the plain scalar RHS to 1e-13.
TEST(SwarmBatched, HeldSlowEvaluationAgreesWithTheScalarPath) {
  std::mt19937_64 rng(15);
  for (SwarmVehicle v : {SwarmVehicle::kQuadrotor, SwarmVehicle::kRotors})
    for (const Reference& ref : {testing::StepReference(), CircleReference()}) {
      const Swarm s = MakeSwarm(13, v, ref);
      const int n = s.vehicle_dim();
      for (ComponentMask fast : Groups(n)) {
        if (fast == AllComponents(n)) continue;
        const ComponentMask slow = AllComponents(n) & ~fast;
        auto eval = s.MakeBatchedEvaluator(slow);
        const Eigen::VectorXd y = RandomState(s, rng);
        std::vector<double> yb(s.batch_size());
        s.ToBlocks(y.data(), yb.data());
        eval->Hold(0.2, yb.data());
        ExpectAgree(s, 0.2, y, slow, *eval, "held, slow group");
        // The fast states move, the held ones stay: what a fast substep sees.
        Eigen::VectorXd w = y, moved = RandomState(s, rng);
        for (Eigen::Index i = 0; i < w.size(); ++i)
          if ((fast >> (i % n)) & 1u) w[i] = moved[i];
        ExpectAgree(s, 0.2, w, fast, *eval, "held, fast group");
        ExpectAgree(s, 0.2125, w, fast, *eval, "held, fast group, later t");
      }
      // `attitude`'s slow group {x, y, z, vx, vy, vz} holds no term (as the scalar path).
      EXPECT_FALSE(s.MakeBatchedEvaluator(AllComponents(6))->holds_anything());
      EXPECT_TRUE(s.MakeBatchedEvaluator(AllComponents(12) & ~(Bit(kVx) | Bit(kVy) | Bit(kQ) | Bit(kR)))
                      ->holds_anything());
    }
}

struct RunPair {
  RunResult scalar, batched;
};

RunPair RunBoth(const std::vector<std::string>& sets) {
  const Registry registry = Registry::BuiltIn();
  RunPair out;
  for (const char* path : {"scalar", "batched"}) {
    std::vector<std::string> s = sets;
    s.push_back(std::string("integrator.path=") + path);
    const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, s));
    const auto problem = BuildProblem(registry, config);
    auto run = problem->Prepare(config.integrator, ResolvePartition(registry, config));
    const RunResult r = run->Run(problem->Grid(problem->output_dt(), run->macro_step()), true);
    (path == std::string("scalar") ? out.scalar : out.batched) = r;
  }
  return out;
}

// Every scheme with a batched form, both vehicles, N = 11 (not a multiple of 8), 0.1 s:
// the trajectory at every output time to 1e-12 relative, the same steps and counters.
TEST(SwarmBatched, IntegratorsAgreeWithTheScalarOnesOnTheSwarm) {
  struct Case {
    std::string integrator, steps, partition, vehicle;
  };
  std::vector<Case> cases;
  for (const char* v : {"quadrotor", "rotors"}) {
    for (const char* m : {"euler", "heun", "rk4"}) cases.push_back({m, "integrator.h=0.002", "none", v});
    for (const char* m : {"mr-euler-backward", "mr-euler-forward", "mr-euler-interp"})
      cases.push_back({m, "integrator.H=0.004", std::string(v) == "rotors" ? "rotors" : "paper", v});
  }
  cases.push_back({"mr-euler-forward", "integrator.H=0.004", "rates", "quadrotor"});
  for (const Case& c : cases) {
    std::vector<std::string> sets = {"model=swarm", "params.N=11", "params.vehicle=" + c.vehicle,
                                     "scenario=circle", "t_final=0.1", "output_dt=0.02",
                                     "partition=" + c.partition, "integrator.name=" + c.integrator,
                                     c.steps};
    if (c.integrator.rfind("mr-", 0) == 0) sets.push_back("integrator.m=3");
    const RunPair r = RunBoth(sets);
    const std::string what = c.integrator + " " + c.vehicle + " " + c.partition;
    ASSERT_TRUE(r.scalar.status.ok && r.batched.status.ok) << what << ": " << r.batched.status.reason;
    ASSERT_EQ(r.scalar.t, r.batched.t) << what;
    const double worst = ((r.batched.y - r.scalar.y).array().abs() /
                          r.scalar.y.array().abs().max(1.0)).maxCoeff();
    EXPECT_LT(worst, 1e-12) << what;
    EXPECT_GT((r.batched.y.row(r.batched.y.rows() - 1) - r.batched.y.row(0)).cwiseAbs().maxCoeff(), 1e-3)
        << what << ": the swarm moved";
    const RunStats &a = r.scalar.stats, &b = r.batched.stats;
    EXPECT_EQ(a.steps_slow, b.steps_slow) << what;
    EXPECT_EQ(a.steps_fast, b.steps_fast) << what;
    EXPECT_EQ(a.rhs_calls_full, b.rhs_calls_full) << what;
    EXPECT_EQ(a.rhs_calls_slow, b.rhs_calls_slow) << what;
    EXPECT_EQ(a.rhs_calls_fast, b.rhs_calls_fast) << what;
    EXPECT_EQ(a.rhs_components_slow, b.rhs_components_slow) << what;
    EXPECT_EQ(a.rhs_components_fast, b.rhs_components_fast) << what;
  }
}

// A blow-up (rk4 at h = 0.1 s on rotor lags of 20 ms) fails where the scalar path fails,
// with its reason; the last good point is kept.
TEST(SwarmBatched, FailsWhereTheScalarPathFails) {
  const RunPair r = RunBoth({"model=swarm", "params.N=9", "params.vehicle=rotors", "t_final=5",
                             "output_dt=5", "partition=none", "integrator.name=rk4",
                             "integrator.h=0.1"});
  ASSERT_FALSE(r.scalar.status.ok);
  ASSERT_FALSE(r.batched.status.ok);
  EXPECT_EQ(r.batched.status.t_fail, r.scalar.status.t_fail);
  EXPECT_EQ(r.batched.status.reason, r.scalar.status.reason);
  EXPECT_EQ(r.batched.stats.steps_slow, r.scalar.stats.steps_slow);
}

TEST(SwarmBatched, RefusesWhatHasNoBatchedPathInOneLine) {
  const Registry registry = Registry::BuiltIn();
  auto prepare = [&](const std::vector<std::string>& sets) {
    const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, sets));
    const auto problem = BuildProblem(registry, config);
    problem->Prepare(config.integrator, ResolvePartition(registry, config));
  };
  auto message = [&](const std::vector<std::string>& sets) {
    try {
      prepare(sets);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"model=swarm", "integrator.name=rk4", "integrator.path=vector"})
                .find("integrator.path: unknown value 'vector'"),
            std::string::npos);
  EXPECT_NE(message({"model=swarm", "integrator.name=cvode", "integrator.path=batched"})
                .find("only euler, heun, rk4 and the mr-euler family"),
            std::string::npos);
  EXPECT_NE(message({"model=quadrotor", "integrator.name=rk4", "integrator.path=batched"})
                .find("batched needs a model with a batched path"),
            std::string::npos);
  EXPECT_NE(message({"model=swarm", "partition=paper", "integrator.name=mr-euler-forward",
                     "integrator.fast_step=exponential", "integrator.path=batched"})
                .find("explicit fast steps only"),
            std::string::npos);
  EXPECT_EQ(message({"model=swarm", "integrator.name=rk4", "integrator.path=batched"}), "no error");
}

}  // namespace
}  // namespace quadmr
