// The fleet of SPEC 1.8 (models/swarm.h, `params.active`): active = 0 is the swarm of 1.7
// bit for bit; the seeded active set (size ceil(active N), deterministic, the generator's
// published values); references, start times and the disturbance by their formulas; the
// batched kernel and the gathered evaluation (mr-fleet's) against the scalar RHS; the
// Jacobian against central differences with active vehicles.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "core/errors.h"
#include "models/swarm.h"
#include "step_reference.h"
#include "test_util.h"

namespace quadmr {
namespace {

constexpr double kSpan = 5.0;

Reference CircleReference() {
  Reference r;
  r.kind = Reference::Kind::kCircle;
  r.z = 1.0;
  return r;
}

Swarm Fleet(int n, double active, double seed, SwarmVehicle v = SwarmVehicle::kQuadrotor,
            const Reference& ref = testing::StepReference()) {
  SwarmParams p{n, 2, 0.2, 2.0, v, RotorParams{}};
  p.active = active;
  p.seed = seed;
  p.t0 = 0.0;
  p.span = kSpan;
  return Swarm(Airframe{}, CascadeGains{}, ref, p);
}

Eigen::VectorXd Eval(const Swarm& s, double t, const Eigen::VectorXd& y) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(s.dim());
  s.Evaluate(t, y, ComponentSet::All(s.dim()), f);
  return f;
}

Eigen::VectorXd Perturbed(const Swarm& s, std::mt19937_64& rng, double by = 0.3) {
  std::uniform_real_distribution<double> u(-by, by);
  Eigen::VectorXd y = s.InitialState();
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const int c = static_cast<int>(i % s.vehicle_dim());
    y[i] += c >= kW1 ? 0.35 * u(rng) * y[i] : u(rng);  // rotors by up to 10 %, as swarm_batched_test
  }
  return y;
}

bool SameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  return true;
}

// active = 0: the initial state and the RHS of SPEC 1.7, bit for bit, whatever the seed:
// each vehicle's closed loop at s_r,i = c(t) + o_i + k_c sum_j ((s_j - o_j) - (s_i - o_i)),
// summed here as SPEC 1.7 writes it.
TEST(Fleet, ActiveZeroIsTheSwarmOfSpec17BitForBit) {
  std::mt19937_64 rng(3);
  const Swarm plain(Airframe{}, CascadeGains{}, testing::StepReference(), SwarmParams{7, 2, 0.2, 2.0});
  const Swarm zero = Fleet(7, 0.0, 12345);
  EXPECT_FALSE(zero.fleet());
  EXPECT_TRUE(zero.active_vehicles().empty());
  ASSERT_TRUE(SameBits(plain.InitialState(), zero.InitialState()));
  const ClosedLoopQuadrotor quad(Airframe{}, CascadeGains{}, testing::StepReference());
  for (double t : {0.0, 1.3, 4.2}) {
    const Eigen::VectorXd y = Perturbed(zero, rng);
    const Eigen::VectorXd f = Eval(zero, t, y);
    EXPECT_TRUE(SameBits(f, Eval(plain, t, y)));
    Eigen::VectorXd by_hand(zero.dim());
    for (int i = 0; i < 7; ++i) {
      const auto oi = zero.Offset(i);
      double sum[3] = {0, 0, 0};
      for (int j : zero.Neighbours(i)) {
        const auto oj = zero.Offset(j);
        for (int a = 0; a < 3; ++a) sum[a] += (y[12 * j + a] - oj[static_cast<size_t>(a)]) - (y[12 * i + a] - oi[static_cast<size_t>(a)]);
      }
      Reference::Value r = testing::StepReference().At(t);
      r.x += oi[0] + 0.2 * sum[0];
      r.y += oi[1] + 0.2 * sum[1];
      r.z += oi[2] + 0.2 * sum[2];
      QuadState fi;
      quad.EvaluateAt(r, y.segment<12>(12 * i), AllComponents(12), fi);
      by_hand.segment<12>(12 * i) = fi;
    }
    EXPECT_TRUE(SameBits(f, by_hand)) << "t = " << t;
  }
}

// The generator: splitmix64's published first output from seed 0 (Vigna's splitmix64.c)
// fixes the stream; the active set has ceil(active N) members, is the same for the same
// seed and differs for another; start times lie in [t0, t0 + T/2].
TEST(Fleet, ActiveSetIsSeededDeterministicAndOfSizeCeilActiveN) {
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64Next(state), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(FleetActiveCount(0.1, 1000), 100);
  EXPECT_EQ(FleetActiveCount(0.013, 100), 2);
  EXPECT_EQ(FleetActiveCount(0.01, 1), 1);
  EXPECT_EQ(FleetActiveCount(1.0, 17), 17);
  for (auto [n, active] : {std::pair{1000, 0.1}, {100, 0.013}, {17, 1.0}, {64, 0.01}}) {
    const Swarm a = Fleet(n, active, 7), b = Fleet(n, active, 7), c = Fleet(n, active, 8);
    const int want = static_cast<int>(std::ceil(active * n - 1e-9));
    ASSERT_EQ(static_cast<int>(a.active_vehicles().size()), want) << n << " " << active;
    EXPECT_EQ(a.active_vehicles(), b.active_vehicles());
    if (want < n && want > 0) {
      EXPECT_NE(a.active_vehicles(), c.active_vehicles()) << n;
    }
    std::vector<bool> is_active(static_cast<size_t>(n), false);
    for (int i : a.active_vehicles()) is_active[static_cast<size_t>(i)] = true;
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(a.StartTime(i), b.StartTime(i));
      if (is_active[static_cast<size_t>(i)]) {
        EXPECT_GE(a.StartTime(i), 0.0);
        EXPECT_LE(a.StartTime(i), kSpan / 2);
      } else {
        EXPECT_TRUE(std::isinf(a.StartTime(i)));
      }
    }
  }
  // The permutation is one (every index once).
  FleetDraws d = DrawFleet(50, 5, 99, 0.0, 1.0);
  std::sort(d.permutation.begin(), d.permutation.end());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(d.permutation[static_cast<size_t>(i)], i);
}

// SPEC 1.8's references and disturbance by their formulas, at the slots in hover (where
// the coupling term vanishes): calm s_r = o_i, psi_r = 0; active o_i before t_i and
// o_i + c(t - t_i) after; f = (0, 0, 0, d_i, d_i, d_i, 0, ...) for a calm vehicle, with
// d_i = 0.05 sum_k sin(w_k t + phi_ik) from the seeded phases.
TEST(Fleet, ReferencesStartTimesAndDisturbanceFollowTheirFormulas) {
  const int n = 9;
  const Swarm s = Fleet(n, 1.0 / 3.0, 5, SwarmVehicle::kQuadrotor, CircleReference());
  const Eigen::VectorXd y0 = s.InitialState();
  for (int i = 0; i < n; ++i) {
    const auto o = s.Offset(i);
    EXPECT_EQ(y0[12 * i + kX], o[0]);
    EXPECT_EQ(y0[12 * i + kY], o[1]);
    for (int c = kZ; c < 12; ++c) EXPECT_EQ(y0[12 * i + c], 0.0);
  }
  const FleetDraws d = DrawFleet(n, 3, 5, 0.0, kSpan);
  const double w[3] = {0.7, 1.9, 3.1};
  for (double t : {0.0, 0.9, 2.0, 3.7}) {
    const Eigen::VectorXd f = Eval(s, t, y0);
    for (int i = 0; i < n; ++i) {
      const auto o = s.Offset(i);
      const Reference::Value r = s.VehicleReference(t, y0, i);
      const double ti = s.StartTime(i);
      Reference::Value want{o[0], o[1], o[2], 0.0};
      if (t >= ti) {
        const Reference::Value c = CircleReference().At(t - ti);
        want = {c.x + o[0], c.y + o[1], c.z + o[2], c.psi};
      }
      EXPECT_NEAR(r.x, want.x, 1e-15);
      EXPECT_NEAR(r.y, want.y, 1e-15);
      EXPECT_NEAR(r.z, want.z, 1e-15);
      EXPECT_EQ(r.psi, want.psi);
      if (t >= ti) continue;
      double dist = 0.0;
      for (int k = 0; k < 3; ++k) dist += std::sin(w[k] * t + d.phase[static_cast<size_t>(3 * i + k)]);
      dist *= 0.05;
      for (int c : {kX, kY, kZ, kPhi, kTheta, kPsi, kP, kQ, kR}) EXPECT_NEAR(f[12 * i + c], 0.0, 1e-15);
      for (int c : {kVx, kVy, kVz}) EXPECT_NEAR(f[12 * i + c], dist, 1e-15) << i << " t = " << t;
    }
  }
}

// Relative agreement per state, scaled as in swarm_batched_test.cc: by max(1, |f|) and,
// for a rotor, by |w| / tau_m, the size of the two terms its w' is the difference of.
double MaxRelDiff(const Swarm& s, const Eigen::VectorXd& y, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double m = 0.0;
  const int n = s.vehicle_dim();
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double scale = std::max(1.0, std::abs(b[i]));
    if (i % n >= kW1) scale = std::max(scale, std::abs(y[i]) / s.params().rotors.tau_m);
    m = std::max(m, std::abs(a[i] - b[i]) / scale);
  }
  return m;
}

// The batched kernel (fused and plain, with and without held terms) and the gathered
// evaluation of a random subset against the scalar RHS, both vehicles, every block
// remainder, times before and after the start times.
TEST(Fleet, BatchedAndGatheredRhsAgreeWithTheScalarOne) {
  std::mt19937_64 rng(11);
  double worst = 0.0;
  for (SwarmVehicle v : {SwarmVehicle::kQuadrotor, SwarmVehicle::kRotors})
    for (int n : {1, 5, 13, 17})
      for (const Reference& ref : {testing::StepReference(), CircleReference()}) {
        const Swarm s = Fleet(n, 0.4, 3, v, ref);
        const int nv = s.vehicle_dim();
        auto eval = s.MakeBatchedEvaluator(0);
        auto gathered = s.MakeGatheredEvaluator();
        for (double t : {0.2, 1.1, 2.6, 4.4}) {
          const Eigen::VectorXd y = Perturbed(s, rng);
          const Eigen::VectorXd fs = Eval(s, t, y);
          std::vector<double> yb(s.batch_size()), fb(s.batch_size(), 0.0);
          s.ToBlocks(y.data(), yb.data());
          eval->Evaluate(t, yb.data(), AllComponents(nv), fb.data());
          Eigen::VectorXd f(s.dim());
          s.FromBlocks(fb.data(), f.data());
          worst = std::max(worst, MaxRelDiff(s, y, f, fs));
          EXPECT_LT(MaxRelDiff(s, y, f, fs), 1e-13) << n << " t = " << t;
          // Fused: acc = base + a f.
          std::vector<double> acc(s.batch_size(), 0.0);
          eval->EvaluateUpdate(t, yb.data(), {yb.data(), 1.0, acc.data(), true, 0.0, nullptr});
          for (std::size_t q = 0; q < acc.size(); ++q) acc[q] -= yb[q];
          s.FromBlocks(acc.data(), f.data());
          EXPECT_LT(MaxRelDiff(s, y, f, fs), 1e-12) << "fused " << n;
          // Gathered: every other vehicle, in lanes 0, 1, ...; positions from y.
          std::vector<int> items;
          for (int i = n % 2; i < n; i += 2) items.push_back(i);
          if (items.empty()) continue;
          const int count = static_cast<int>(items.size());
          const int W = s.lanes(), blocks = (count + W - 1) / W;
          std::vector<double> cy(static_cast<size_t>(blocks * nv * W)), cf(cy.size(), 0.0), pos(3 * static_cast<size_t>(n));
          for (int m = 0; m < blocks * W; ++m)
            for (int c = 0; c < nv; ++c)
              cy[static_cast<size_t>((m / W * nv + c) * W + m % W)] = y[nv * items[static_cast<size_t>(m < count ? m : 0)] + c];
          for (int i = 0; i < n; ++i)
            for (int a = 0; a < 3; ++a) pos[static_cast<size_t>(3 * i + a)] = y[nv * i + a];
          gathered->Evaluate(t, items.data(), count, cy.data(), pos.data(), cf.data());
          Eigen::VectorXd fg = fs;  // the gathered vehicles' entries replaced
          for (int m = 0; m < count; ++m)
            for (int c = 0; c < nv; ++c)
              fg[nv * items[static_cast<size_t>(m)] + c] = cf[static_cast<size_t>((m / W * nv + c) * W + m % W)];
          EXPECT_LT(MaxRelDiff(s, y, fg, fs), 1e-13) << "gathered " << n;
          worst = std::max(worst, MaxRelDiff(s, y, fg, fs));
        }
      }
  RecordProperty("max_relative_difference", std::to_string(worst));
  std::printf("batched vs scalar, fleet: max relative difference %.3g\n", worst);
}

// Held terms (SPEC 1.5) in a fleet: the slow states held, the fast group evaluated at the
// same t equals the plain evaluation; at another t the references are recomputed.
TEST(Fleet, HeldEvaluationAgreesInAFleet) {
  std::mt19937_64 rng(5);
  const Swarm s = Fleet(13, 0.5, 2);
  const ComponentMask fast = Bit(kP) | Bit(kQ) | Bit(kR);
  const ComponentMask slow = AllComponents(12) & ~fast;
  auto held = s.MakeBatchedEvaluator(slow);
  auto plain = s.MakeBatchedEvaluator(0);
  for (double t : {0.5, 2.0, 3.1}) {
    const Eigen::VectorXd y = Perturbed(s, rng);
    std::vector<double> yb(s.batch_size()), a(s.batch_size(), 0.0), b(s.batch_size(), 0.0);
    s.ToBlocks(y.data(), yb.data());
    held->Hold(t, yb.data());
    for (double te : {t, t + 0.37}) {
      held->Evaluate(te, yb.data(), fast, a.data());
      plain->Evaluate(te, yb.data(), fast, b.data());
      for (std::size_t q = 0; q < a.size(); ++q) EXPECT_NEAR(a[q], b[q], 1e-13 * std::max(1.0, std::abs(b[q])));
    }
  }
}

// The sparse Jacobian with active vehicles (each at its own reference; the disturbance
// depends on t only) against central differences, both vehicles.
TEST(Fleet, JacobianMatchesCentralDifferencesWithActiveVehicles) {
  std::mt19937_64 rng(8);
  for (SwarmVehicle v : {SwarmVehicle::kQuadrotor, SwarmVehicle::kRotors}) {
    const Swarm s = Fleet(5, 0.6, 4, v, CircleReference());
    for (double t : {0.3, 1.5, 3.0}) {
      const Eigen::VectorXd y = Perturbed(s, rng);
      Eigen::MatrixXd jac;
      s.EvaluateJacobian(t, y, jac);
      const Eigen::MatrixXd fd = testing::CentralDifferences([&](const Eigen::VectorXd& yy) { return Eval(s, t, yy); }, y);
      const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
      EXPECT_LT((jac - fd).cwiseAbs().maxCoeff() / scale, 1e-6) << "t = " << t;
    }
  }
}

TEST(Fleet, BadFleetParametersAreOneLineErrors) {
  EXPECT_NE(CheckFleetParams(1.5, 1).find("params.active"), std::string::npos);
  EXPECT_NE(CheckFleetParams(-0.1, 1).find("params.active"), std::string::npos);
  EXPECT_NE(CheckFleetParams(0.5, 1.5).find("params.seed"), std::string::npos);
  EXPECT_TRUE(CheckFleetParams(0.5, 3).empty());
  SwarmParams p{4, 2, 0.2, 2.0};
  p.active = 0.5;  // no span
  EXPECT_THROW(Swarm(Airframe{}, CascadeGains{}, testing::StepReference(), p), InputError);
}

}  // namespace
}  // namespace quadmr
