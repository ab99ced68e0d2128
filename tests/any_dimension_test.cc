// Any state dimension (issue 11): component sets beyond 64 components, a 3-state model
// (no fixed-size path of its own) under every registered integrator, and a
// 160,000-state linear model under the explicit ones without allocating per step.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <unsupported/Eigen/MatrixFunctions>

#include "methods/integrate.h"
#include "methods/integrator_registry.h"
#include "linear3.h"
#include "models/swarm.h"
#include "models/quadrotor.h"
#include "models/quadrotor_rotors.h"
#include "simulation/problem.h"
#include "step_reference.h"

// Every heap allocation of this test executable is counted at malloc itself (Eigen's
// aligned allocations, operator new and SUNDIALS' all end there), so a test can assert
// that stepping allocates nothing.  Under AddressSanitizer, which owns malloc, the
// counting is off and those assertions are skipped.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
#if !defined(__SANITIZE_ADDRESS__)
#define QUADMR_COUNTS_ALLOCATIONS 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) noexcept {
  ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) noexcept {
  ++g_allocations;
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  ++g_allocations;
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
}
#endif

namespace quadmr {
namespace {

TEST(ComponentSet, HoldsComponentsBeyondTheFirstWord) {
  ComponentSet s;
  for (int i : {0, 5, 63, 64, 130, 159999}) s.insert(i);
  EXPECT_EQ(s.count(), 6);
  for (int i : {0, 5, 63, 64, 130, 159999}) EXPECT_TRUE(s.has(i)) << i;
  for (int i : {1, 62, 65, 129, 131, 159998, 200000}) EXPECT_FALSE(s.has(i)) << i;
  const ComponentSet c = s.Complement(160000);
  EXPECT_EQ(c.count(), 160000 - 6);
  EXPECT_FALSE(c.has(64));
  EXPECT_TRUE(c.has(65));
  EXPECT_EQ((s | c), ComponentSet::All(160000));
  EXPECT_TRUE((s & c).empty());
  EXPECT_EQ((s & c), ComponentSet{});  // trailing zero words do not make sets unequal
}

TEST(ComponentSet, BlockReadsOneVehiclesRequestAcrossAWordBoundary) {
  // Vehicle 5 of a 12-state swarm holds components 60 .. 71, across words 0 and 1.
  ComponentSet s;
  for (int i : {60, 63, 64, 71, 72}) s.insert(i);
  EXPECT_EQ(s.Block(60, 12), Bit(0) | Bit(3) | Bit(4) | Bit(11));
  EXPECT_EQ(s.Block(72, 12), Bit(0));
  EXPECT_EQ(ComponentSet::Range(120, 12).Block(120, 12), AllComponents(12));
  EXPECT_EQ(ComponentSet::Range(120, 12).Block(108, 12), ComponentMask{0});
}

using testing::Linear3;

// Options that make every registered integrator run at a step or tolerance fine
// enough for an error well below 1e-2 on [0, 1]: read from the parameters each one
// declares, so an integrator added to the registry is covered without an edit here.
IntegratorOptions FineOptions(const IntegratorInfo& info) {
  IntegratorOptions o;
  o.name = info.name;
  auto takes = [&](const char* key) {
    return std::find(info.parameters.begin(), info.parameters.end(), key) !=
           info.parameters.end();
  };
  if (takes("H")) o.H = 0.01;
  else if (takes("h")) o.h = 0.001;
  if (takes("rtol") && !takes("H") && !takes("h")) o.rtol = o.atol = 1e-8;
  return o;
}

TEST(AnyDimension, AThreeStateModelRunsUnderEveryRegisteredIntegrator) {
  auto system = std::make_shared<const Linear3>();
  const Vector<3> y0(1.0, -0.5, 2.0);
  const TypedProblem<3> problem("linear3", {"a", "b", "c"}, system, y0, 0.0, 1.0, 0.1,
                                [system, y0](double t) { return system->Exact(t, y0); });
  const Partition partition{"first-fast", 3, Bit(0)};
  ASSERT_GT(IntegratorCatalog().size(), 5u);
  for (const IntegratorInfo& info : IntegratorCatalog()) {
    SCOPED_TRACE(info.name);
    if (info.traits.batched_items) continue;  // mr-fleet: the swarm only (mr_fleet_test.cc)
    const RunResult r = problem.Simulate(FineOptions(info), partition, 0.1);
    ASSERT_TRUE(r.status.ok) << r.status.reason;
    ASSERT_EQ(r.y.rows(), 11);
    ASSERT_EQ(r.y.cols(), 3);
    double err = 0.0;
    for (Eigen::Index k = 0; k < r.y.rows(); ++k) {
      const Eigen::VectorXd exact = *problem.Exact(r.t[static_cast<size_t>(k)]);
      err = std::max(err, (r.y.row(k).transpose() - exact).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(err, 1e-2);  // first-order multirate Euler at H = 0.01: ~1e-3
    EXPECT_GT(r.stats.rhs_components(), 0);
  }
}

// y_i' = -lambda_i y_i + c (y_{i-1} - y_i): a chain of 160,000 states, the size of
// the largest swarm (10,000 vehicles of 16 states).
class Chain final : public OdeSystem<kDynamic> {
 public:
  explicit Chain(int n) : n_(n) {}
  int dim() const override { return n_; }
  void Evaluate(double, const State& y, const ComponentSet& which, State& dydt) const override {
    for (int i = 0; i < n_; ++i)
      if (which.has(i))
        dydt[i] = -Lambda(i) * y[i] + (i > 0 ? 0.1 * (y[i - 1] - y[i]) : 0.0);
  }
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override {
    jac.setZero(n_, n_);
  }
  static double Lambda(int i) { return 1.0 + (i % 7); }

 private:
  int n_;
};

long AllocationsToReach(Integrator<kDynamic>& integrator, const Eigen::VectorXd& y0, double t) {
  integrator.Reset(0.0, y0);
  const long before = g_allocations.load();
  EXPECT_TRUE(integrator.AdvanceTo(t)) << integrator.status().reason;
  return g_allocations.load() - before;
}

TEST(AnyDimension, A160000StateModelStepsWithoutAllocating) {
  constexpr int kN = 160000;
  const Chain chain(kN);
  Partition half{"odd-fast", kN, {}};
  for (int i = 1; i < kN; i += 2) half.fast.insert(i);
  const Eigen::VectorXd y0 = Eigen::VectorXd::LinSpaced(kN, 1.0, 2.0);
  for (const char* name : {"euler", "rk4", "mr-euler-backward", "mr-euler-forward",
                           "mr-euler-interp", "arkode-erk", "mri-adaptive"}) {
    SCOPED_TRACE(name);
    IntegratorOptions o;
    o.name = name;
    if (std::string(name).rfind("mr", 0) == 0) o.H = 0.001;  // mri-adaptive: control off
    else o.h = 0.001;
    auto integrator = MakeIntegrator<kDynamic>(o, chain, half);
    // 10 steps and 20 steps cost the same allocations: none is made per step (after a
    // first run, in which SUNDIALS sets up what it allocates lazily).
    AllocationsToReach(*integrator, y0, 0.01);
    [[maybe_unused]] const long ten = AllocationsToReach(*integrator, y0, 0.01);
    [[maybe_unused]] const long twenty = AllocationsToReach(*integrator, y0, 0.02);
#ifdef QUADMR_COUNTS_ALLOCATIONS
    EXPECT_EQ(twenty, ten);
    if (std::string(name) != "arkode-erk") {
      EXPECT_EQ(ten, 0);  // hand-written: none at all
    }
#endif
    EXPECT_EQ(integrator->stats().steps_slow, 20);
    // Component 0 decays as exp(-t) (lambda_0 = 1, no upstream neighbour).
    EXPECT_NEAR(integrator->y()[0], std::exp(-0.02), 1e-4);
  }
}

// The swarm of SPEC 1.7 at 1000 vehicles (12,000 states), every vehicle split by the
// `paper` partition: the hand-written schemes step it without allocating.
TEST(AnyDimension, ASwarmOfAThousandVehiclesStepsWithoutAllocating) {
  const Swarm swarm(Airframe{}, CascadeGains{}, Reference{Reference::Kind::kConstant, 1, 1, 1, 0.5},
                    SwarmParams{1000, 2, 0.2, 2.0});
  Partition paper{"paper", swarm.dim(), {}};
  for (int i = 0; i < swarm.vehicles(); ++i)
    for (int c : {kVx, kVy, kQ, kR}) paper.fast.insert(12 * i + c);
  const Eigen::VectorXd y0 = swarm.InitialState();
  for (const char* name : {"rk4", "mr-euler-forward", "mri-adaptive"}) {
    SCOPED_TRACE(name);
    IntegratorOptions o;
    o.name = name;
    if (std::string(name) == "rk4") o.h = 0.001;
    else if (std::string(name) == "mri-adaptive") o.rtol = o.atol = 1e-6;  // both levels adaptive
    else o.H = 0.004;
    auto integrator = MakeIntegrator<kDynamic>(o, swarm, paper);
    AllocationsToReach(*integrator, y0, 0.04);
    [[maybe_unused]] const long steps = AllocationsToReach(*integrator, y0, 0.04);
#ifdef QUADMR_COUNTS_ALLOCATIONS
    EXPECT_EQ(steps, 0);
#endif
    EXPECT_TRUE(integrator->y().allFinite());
  }
}

// mr-euler backward and forward (which hold the slow states once per macro step through
// the model's evaluator, SPEC 1.5) from y0 to t = 1 at H = 0.004, m = 4: no allocation
// on the way, counted at malloc.
template <int N>
void ExpectHeldSteppingAllocatesNothing(const OdeSystem<N>& sys, const Partition& p,
                                        const Vector<N>& y0, const char* fast_step = "explicit") {
  for (const char* name : {"mr-euler-backward", "mr-euler-forward"}) {
    SCOPED_TRACE(std::string(name) + " " + p.name + " " + fast_step);
    IntegratorOptions o;
    o.name = name;
    o.H = 0.004;
    o.m = 4;
    o.fast_step = fast_step;
    auto integrator = MakeIntegrator<N>(o, sys, p);
    integrator->Reset(0.0, y0);
    [[maybe_unused]] const long before = g_allocations.load();
    ASSERT_TRUE(integrator->AdvanceTo(1.0)) << integrator->status().reason;
#ifdef QUADMR_COUNTS_ALLOCATIONS
    EXPECT_EQ(g_allocations.load() - before, 0);
#endif
    EXPECT_EQ(integrator->stats().steps_slow, 250);
  }
}

TEST(AnyDimension, HoldingTheSlowStatesAllocatesNothingPerStep) {
  const ClosedLoopQuadrotor sys(Airframe{}, CascadeGains{}, testing::StepReference());
  const Partition paper{"paper", 12, Bit(kVx) | Bit(kVy) | Bit(kQ) | Bit(kR)};
  ExpectHeldSteppingAllocatesNothing<12>(sys, paper, QuadState::Zero());
}

// The same on the rotor model (SPEC 1.6), stepped as a dynamic-size system through
// DynamicSystemView, whose held view copies into fixed-size stack vectors: on `rotors`
// (the whole controller held) and `rotors+rates` (trigonometry, thrust, tilt held).
TEST(AnyDimension, HoldingTheSlowStatesOfTheRotorModelAllocatesNothingPerStep) {
  RotorParams rp;
  rp.tau_m = 0.005;
  const DynamicSystemView<16> sys(std::make_shared<const ClosedLoopQuadrotorRotors>(
      Airframe{}, rp, CascadeGains{}, testing::StepReference()));
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(16);
  y0.tail<4>().setConstant(HoverRotorSpeed(Airframe{}, rp));
  const Partition rotors{"rotors", 16, Bit(kW1) | Bit(kW2) | Bit(kW3) | Bit(kW4)};
  const Partition rotors_rates{"rotors+rates", 16, rotors.fast.low() | Bit(kP) | Bit(kQ) | Bit(kR)};
  for (const Partition& p : {rotors, rotors_rates})
    ExpectHeldSteppingAllocatesNothing<kDynamic>(sys, p, y0);
}

// The exponential fast step (a Jacobian and phi1 of its fast block every macro step,
// methods/phi1.h) allocates nothing per step either: on the 12-state quadrotor's
// `paper` partition and on the rotor model's `rotors` and `rotors+rates`.
TEST(AnyDimension, TheExponentialFastStepAllocatesNothingPerStep) {
  const ClosedLoopQuadrotor quad(Airframe{}, CascadeGains{}, testing::StepReference());
  const Partition paper{"paper", 12, Bit(kVx) | Bit(kVy) | Bit(kQ) | Bit(kR)};
  ExpectHeldSteppingAllocatesNothing<12>(quad, paper, QuadState::Zero(), "exponential");
  RotorParams rp;
  rp.tau_m = 0.005;
  const DynamicSystemView<16> sys(std::make_shared<const ClosedLoopQuadrotorRotors>(
      Airframe{}, rp, CascadeGains{}, testing::StepReference()));
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(16);
  y0.tail<4>().setConstant(HoverRotorSpeed(Airframe{}, rp));
  const Partition rotors{"rotors", 16, Bit(kW1) | Bit(kW2) | Bit(kW3) | Bit(kW4)};
  const Partition rotors_rates{"rotors+rates", 16, rotors.fast.low() | Bit(kP) | Bit(kQ) | Bit(kR)};
  for (const Partition& p : {rotors, rotors_rates})
    ExpectHeldSteppingAllocatesNothing<kDynamic>(sys, p, y0, "exponential");
}

}  // namespace
}  // namespace quadmr
