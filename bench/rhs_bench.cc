// The cost of the closed-loop right-hand side and of its parts.
//
//   BM_Rhs/full                 f(t, y), all 12 components (the unit of every overhead
//                               ratio; counter calibrated_ns is the start-up value the
//                               ratios divide by)
//   BM_Rhs/harness              the chained loop alone, no model call; harness_call
//                               with a virtual call of a model that writes nothing:
//                               the harness's share of every BM_Rhs/* (issue 27)
//   BM_Rhs/full_throughput      the same, unchained (RhsCycler): how much faster the
//                               evaluations go when the processor may overlap them
//   BM_Rhs/slow/<partition>     only the partition's slow components
//   BM_Rhs/fast/<partition>     only its fast components
//   BM_RhsPair/<partition>      slow then fast at the same state: what one full
//                               evaluation costs when a split method needs both
//   BM_RhsHeld/slow|fast/<p>    the same groups through the model's held-slow evaluator
//                               (SPEC 1.5: what depends on the slow states only is
//                               computed at Hold, once per macro step, not in the call)
//   BM_RhsHold/<p>              one Hold, then one fast call through it; the Hold alone
//                               is BM_RhsHold - BM_RhsHeld/fast
//   BM_Jacobian                 the closed-loop analytic Jacobian (chain rule)
//   BM_RotorsRhs/full           the rotor model's (SPEC 1.6) full RHS, 16 components,
//                               timed against its own start-up calibration
//   BM_RotorsRhs/slow|fast/<p>  its groups, p = rotors, rotors+rates; BM_RotorsRhsHeld
//                               the same through its held-slow evaluator (on `rotors`
//                               the fast call is the four lags of held commands)
//   BM_RotorsExpStep/<path>     mr-euler-forward, m = 2, fast_step = exponential on
//                               `rotors` at H = 0.02, tau_m = 0.5 ms (issue 32): a
//                               run of 0..5 s; time_per_macro_step and
//                               rhs_per_macro_step (that time / the rotor model's full
//                               RHS of the same run).  structured: the method's path;
//                               dense_reference: the first implementation (whole
//                               Jacobian, dense phi1 at every macro step), side by side;
//                               explicit_tau20ms: the explicit fast step at tau_m = 20 ms
//                               (stable there), the scheme's cost without phi1;
//                               rhs_per_macro_step_interleaved: the same ratio from
//                               the fastest of 21 interleaved rounds of a run and of
//                               2500 full RHS calls (robust to a loaded machine)
//   BM_RotorsExpStep/structured_fixed  the structured case on fixed-size vectors
//                               (MultirateEuler<16>: quadrotor-rotors has integrators of its
//                               own size), beside `structured` through DynamicSystemView
//   BM_RotorsPath/<case>/fixed|dynamic  a method on the rotor model at tau_m = 0.5 ms
//                               (mr-euler-forward exponential H = 0.02 m = 2 on `rotors`,
//                               rk4 h = 0.001, esdirk rtol 1e-4, mri-adaptive dirk rtol
//                               1e-4 on `rotors`), 0..1 s, on fixed-size vectors or through
//                               DynamicSystemView; fixed_over_dynamic_interleaved: the
//                               fastest of 11 interleaved rounds of each, fixed / dynamic
//   BM_RhsPart/<part>           the pieces of one full evaluation, each alone:
//                               trig (AttitudeTrig: 3 sincos, 1 division), tanh (the
//                               controller's two), control (all four inputs, trig
//                               given), dynamics (eq. 1, trig and inputs given);
//                               chained like BM_Rhs/full, so that they add up to it
// Counters of the split ones: components (evaluated), component_fraction
// (components / 12) and cost_fraction (time / calibrated full time); in proportion
// means cost_fraction = component_fraction.

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <utility>

#include "bench/bench_common.h"
#include "methods/multirate_euler.h"
#include "models/quadrotor_rotors.h"
#include "simulation/config.h"

namespace quadmr::bench {

namespace {

void SetSplitCounters(benchmark::State& state, ComponentMask which) {
  const int n = CountComponents(which);
  state.counters["components"] = n;
  state.counters["component_fraction"] = static_cast<double>(n) / kDim;
  SetTimeOver(state, "cost_fraction", CalibratedRhsNs(AllComponents(kDim)));
}

void RhsBenchmark(benchmark::State& state, ComponentMask which, bool chained = true) {
  RhsCycler cycler(Quadrotor(), chained);
  for (auto _ : state) cycler.Evaluate(which);
  SetSplitCounters(state, which);
}

// The harness's own cost (issue 27), for subtracting from BM_Rhs/*: the same chained
// loop (RhsCycler: next state, 0.0 x the last output, DoNotOptimize, ClobberMemory) with
// no model call (harness) and with a virtual OdeSystem::Evaluate of a model that writes
// nothing (harness_call): what an empty group would cost if the model did no work.
class EmptySystem final : public OdeSystem<kDim> {
 public:
  void Evaluate(double, const State&, const ComponentSet&, State&) const override;
  void EvaluateJacobian(double, const State&, Jacobian& jac) const override { jac.setZero(); }
};
// Out of line and called through the base class, so that the call stays a call.
[[gnu::noinline]] void EmptySystem::Evaluate(double, const State&, const ComponentSet&,
                                             State&) const {}

void HarnessBenchmark(benchmark::State& state, bool call) {
  const QuadrotorCase& q = Quadrotor();
  static const EmptySystem empty_system;
  const OdeSystem<kDim>& empty = empty_system;
  benchmark::DoNotOptimize(&empty);
  const ComponentSet none_group;
  State input = State::Zero(), dydt = State::Zero();
  std::size_t k = 0;
  for (auto _ : state) {
    input = q.states[k] + 0.0 * dydt;
    if (call) empty.Evaluate(q.times[k], input, none_group, dydt);
    else dydt = input;  // the output the next input depends on
    benchmark::DoNotOptimize(dydt);
    benchmark::ClobberMemory();
    if (++k == q.states.size()) k = 0;
  }
  state.counters["components"] = 0;
  SetTimeOver(state, "cost_fraction", CalibratedRhsNs(AllComponents(kDim)));
}

void RhsPairBenchmark(benchmark::State& state, const Partition& p) {
  RhsCycler cycler(Quadrotor());
  for (auto _ : state) {
    cycler.EvaluateHere(p.slow().low());
    cycler.EvaluateHere(p.fast.low());
    cycler.Advance();
  }
  const int n = p.slow_count() + p.fast_count();
  state.counters["components"] = n;
  SetTimeOver(state, "pair_over_full", CalibratedRhsNs(AllComponents(kDim)));
}

// Calls through the model's held-slow evaluator (SPEC 1.5; core/ode_system.h), one
// evaluator per representative state, each held at its state: BM_RhsHeld times the
// calls alone; BM_RhsHold times a Hold followed by one fast call at the same state
// (the call's output carries the chain, a Hold has none), so the Hold alone costs
// BM_RhsHold - BM_RhsHeld/fast.
class HeldCycler {
 public:
  HeldCycler(const QuadrotorCase& q, const Partition& p) : q_(q), fast_(p.fast.low()) {
    for (size_t k = 0; k < q.states.size(); ++k) {
      auto held = q.system().MakeHeldSlowEvaluator(p.slow());
      if (!held) return;
      held->Hold(q.times[k], q.states[k]);
      held_.push_back(std::move(held));
    }
  }
  bool ok() const { return !held_.empty(); }
  void Evaluate(ComponentMask which) {
    Chain();
    held_[k_]->Evaluate(q_.times[k_], input_, which, dydt_);
    Finish();
  }
  void HoldThenFast() {
    Chain();
    held_[k_]->Hold(q_.times[k_], input_);
    held_[k_]->Evaluate(q_.times[k_], input_, fast_, dydt_);
    Finish();
  }

 private:
  // The chain of RhsCycler.  The held entries stay the held ones: 0.0 x a finite
  // output is +-0.0 and x + (+-0.0) = x for x != 0 (the representative states, from
  // t = 0.15 on, have no zero entry; were one to flip a zero's sign, only the timing
  // would see it).
  void Chain() { input_ = q_.states[k_] + 0.0 * dydt_; }
  void Finish() {
    benchmark::DoNotOptimize(dydt_);
    benchmark::ClobberMemory();
    if (++k_ == held_.size()) k_ = 0;
  }
  const QuadrotorCase& q_;
  ComponentMask fast_;
  std::vector<std::unique_ptr<HeldSlowEvaluator<kDim>>> held_;
  std::size_t k_ = 0;
  State input_ = State::Zero();
  State dydt_ = State::Zero();
};

void HeldBenchmark(benchmark::State& state, const Partition& p, bool slow) {
  HeldCycler cycler(Quadrotor(), p);
  if (!cycler.ok()) {
    state.SkipWithError("the model offers no held-slow evaluator for this partition");
    return;
  }
  const ComponentMask which = slow ? p.slow().low() : p.fast.low();
  for (auto _ : state) cycler.Evaluate(which);
  SetSplitCounters(state, which);
}

void HoldBenchmark(benchmark::State& state, const Partition& p) {
  HeldCycler cycler(Quadrotor(), p);
  if (!cycler.ok()) {
    state.SkipWithError("the model offers no held-slow evaluator for this partition");
    return;
  }
  for (auto _ : state) cycler.HoldThenFast();
  SetTimeOver(state, "cost_fraction", CalibratedRhsNs(AllComponents(kDim)));
}

void JacobianBenchmark(benchmark::State& state) {
  const QuadrotorCase& q = Quadrotor();
  RhsCycler cycler(q);
  Matrix<kDim> jac = Matrix<kDim>::Zero();
  for (auto _ : state) {
    q.system().EvaluateJacobian(cycler.time(), cycler.ChainedState(jac(kQ, kTheta)), jac);
    benchmark::DoNotOptimize(jac);
    benchmark::ClobberMemory();
    cycler.Advance();
  }
  SetTimeOver(state, "over_full_rhs", CalibratedRhsNs(AllComponents(kDim)));
}

// What the parts need, precomputed per representative state.
struct PartInputs {
  std::vector<AttitudeTrig> trig;
  std::vector<QuadInput> u;
  std::vector<std::array<double, 2>> tanh_args;
  std::vector<Reference::Value> ref;
};

const PartInputs& Parts() {
  static const PartInputs parts = [] {
    const QuadrotorCase& q = Quadrotor();
    const ClosedLoopQuadrotor& sys = *q.quadrotor;
    const CascadeGains& k = sys.gains();
    const Airframe& af = sys.airframe();
    PartInputs in;
    for (size_t i = 0; i < q.states.size(); ++i) {
      const State& y = q.states[i];
      const AttitudeTrig tr(y);
      in.trig.push_back(tr);
      in.u.push_back(sys.Control(q.times[i], y));
      const Reference::Value r = sys.reference().At(q.times[i]);
      in.ref.push_back(r);
      // The controller's tanh arguments (SPEC 1.2).
      const double a_x = k.kp_xy * (r.x - y[kX]) - k.kd_xy * y[kVx];
      const double a_y = k.kp_xy * (r.y - y[kY]) - k.kd_xy * y[kVy];
      in.tanh_args.push_back({((a_x * tr.spsi - a_y * tr.cpsi) / af.g) / k.alpha_max,
                              ((a_x * tr.cpsi + a_y * tr.spsi) / af.g) / k.alpha_max});
    }
    return in;
  }();
  return parts;
}

enum class Part { kTrig, kTanh, kControl, kDynamics };

void PartBenchmark(benchmark::State& state, Part part) {
  const QuadrotorCase& q = Quadrotor();
  const ClosedLoopQuadrotor& sys = *q.quadrotor;
  const PartInputs& in = Parts();
  RhsCycler cycler(q);
  QuadInput u = QuadInput::Zero();
  State dydt = State::Zero();
  double carry = 0.0;  // an output of the last evaluation, for the chain
  for (auto _ : state) {
    const size_t i = cycler.index();
    switch (part) {
      case Part::kTrig: {
        const AttitudeTrig tr(cycler.ChainedState(carry));
        benchmark::DoNotOptimize(tr);
        carry = tr.ttheta;
        break;
      }
      case Part::kTanh: {
        const double a = std::tanh(in.tanh_args[i][0] + 0.0 * carry);
        const double b = std::tanh(in.tanh_args[i][1] + 0.0 * carry);
        carry = a + b;
        break;
      }
      case Part::kControl:
        CascadeControl(sys.airframe(), sys.gains(), in.ref[i], cycler.ChainedState(carry),
                       in.trig[i], 0xFu, u);
        benchmark::DoNotOptimize(u);
        carry = u[2];
        break;
      case Part::kDynamics:
        QuadrotorDynamics(sys.airframe(), cycler.ChainedState(carry), in.trig[i], in.u[i],
                          AllComponents(kDim), dydt);
        benchmark::DoNotOptimize(dydt);
        carry = dydt[kQ];
        break;
    }
    benchmark::DoNotOptimize(carry);
    benchmark::ClobberMemory();
    cycler.Advance();
  }
  SetTimeOver(state, "over_full_rhs", CalibratedRhsNs(AllComponents(kDim)));
}

// --- The rotor model (SPEC 1.6, scenario `step`, every default) -----------------------
// Its own case, cycler and calibration: the shared ones are the 12-state quadrotor's.
struct RotorsCase {
  Registry registry = Registry::BuiltIn();
  std::unique_ptr<Problem> problem;
  const TypedProblem<kRotorsDim>* typed = nullptr;
  std::vector<RotorsState> states;  // t = 0.15, 0.45, ..., 4.65 of RK4 h = 0.001
  std::vector<double> times;
  Partition partition(const std::string& name) const {
    return registry.partition("quadrotor-rotors", name);
  }
};

const RotorsCase& Rotors() {
  static const RotorsCase& rotors = *[] {
    auto* c = new RotorsCase;
    c->problem = BuildProblem(c->registry, WithOverrides(c->registry,
                                                         ParseConfig(c->registry, toml::table{}),
                                                         {"model=quadrotor-rotors"}));
    c->typed = AsTyped<kRotorsDim>(*c->problem);
    IntegratorOptions rk4 = Options("rk4");
    rk4.h = 0.001;
    const RunResult run = c->problem->Simulate(rk4, c->partition("none"), 0.01);
    for (int k = 0; k < 16; ++k) {
      const auto row = static_cast<Eigen::Index>(15 + 30 * k);
      c->states.emplace_back(run.y.row(row).transpose());
      c->times.push_back(run.t[static_cast<size_t>(row)]);
    }
    return c;
  }();
  return rotors;
}

// RhsCycler's chained loop on the rotor model, plain or through held-slow evaluators
// (one per representative state, held there; the chain's 0.0 x output keeps the held
// entries, as in HeldCycler).
class RotorsCycler {
 public:
  explicit RotorsCycler(const RotorsCase& c, const Partition* held = nullptr) : c_(c) {
    if (held == nullptr) return;
    for (size_t k = 0; k < c.states.size(); ++k) {
      auto e = c.typed->system().MakeHeldSlowEvaluator(held->slow());
      if (!e) return;
      e->Hold(c.times[k], c.states[k]);
      held_.push_back(std::move(e));
    }
  }
  void Evaluate(ComponentMask which) {
    input_ = c_.states[k_] + 0.0 * dydt_;
    if (held_.empty()) c_.typed->system().Evaluate(c_.times[k_], input_, which, dydt_);
    else held_[k_]->Evaluate(c_.times[k_], input_, which, dydt_);
    benchmark::DoNotOptimize(dydt_);
    benchmark::ClobberMemory();
    if (++k_ == c_.states.size()) k_ = 0;
  }

 private:
  const RotorsCase& c_;
  std::vector<std::unique_ptr<HeldSlowEvaluator<kRotorsDim>>> held_;
  std::size_t k_ = 0;
  RotorsState input_ = RotorsState::Zero();
  RotorsState dydt_ = RotorsState::Zero();
};

// One full rotor-model RHS in ns, the fastest of 100 batches of 20,000 chained calls
// (~2 ms each), computed on first use outside any timed loop: the ratios' divisor.
double RotorsFullNs() {
  static const double ns = [] {
    RotorsCycler cycler(Rotors());
    constexpr int kCalls = 20000;
    double best = std::numeric_limits<double>::infinity();
    for (int b = 0; b < 100; ++b) {
      const double start = ThreadCpuSeconds();
      for (int i = 0; i < kCalls; ++i) cycler.Evaluate(AllComponents(kRotorsDim));
      best = std::min(best, (ThreadCpuSeconds() - start) * 1e9 / kCalls);
    }
    return best;
  }();
  return ns;
}

// A group of the rotor model, plain (held == false) or through its held-slow evaluator.
void RotorsBenchmark(benchmark::State& state, const Partition& p, ComponentMask which, bool held) {
  const double full_ns = RotorsFullNs();
  RotorsCycler cycler(Rotors(), held ? &p : nullptr);
  for (auto _ : state) cycler.Evaluate(which);
  const int n = CountComponents(which);
  state.counters["components"] = n;
  state.counters["component_fraction"] = static_cast<double>(n) / kRotorsDim;
  state.counters["calibrated_full_ns"] = full_ns;
  SetTimeOver(state, "cost_fraction", full_ns);
}

// The rotor model at tau_m (every other default), built through the registry.
std::unique_ptr<Problem> RotorsProblem(const std::string& tau_m) {
  const Registry& registry = Rotors().registry;
  return BuildProblem(registry, WithOverrides(registry, ParseConfig(registry, toml::table{}),
                                              {"model=quadrotor-rotors", "params.tau_m=" + tau_m}));
}

// The rotor system at dimension N: itself (N = 16, kHasIntegrators<16>: the path every
// run takes) or seen through DynamicSystemView (kDynamic: the path before 16 had
// integrators of its own), for the fixed-size path beside the dynamic one.
template <int N>
std::shared_ptr<const OdeSystem<N>> RotorsSystemAt(const Problem& problem) {
  const auto* typed = AsTyped<kRotorsDim>(problem);
  if constexpr (N == kDynamic) return std::make_shared<const DynamicSystemView<kRotorsDim>>(typed->shared_system());
  else return typed->shared_system();
}

// One run of issue 32's exponential case, 0..5 s (250 macro steps), per iteration, on
// fixed-size vectors (N = 16) or through DynamicSystemView (kDynamic).
template <int N>
void RotorsExponentialStepBenchmark(benchmark::State& state, const std::string& tau_m, FastStep fast,
                                    FastPhi1Path path) {
  const double full_ns = RotorsFullNs();
  const std::unique_ptr<Problem> problem = RotorsProblem(tau_m);
  const auto system = RotorsSystemAt<N>(*problem);
  const double H = 0.02, t_final = 5.0;
  MultirateEuler<N> run(*system, Rotors().partition("rotors"), SlowCoupling::kForward, H, 2, fast,
                        path);
  const Vector<N> y0 = problem->initial_state();
  for (auto _ : state) {
    run.Reset(0.0, y0);
    if (!run.AdvanceTo(t_final)) state.SkipWithError(run.status().reason.c_str());
    benchmark::DoNotOptimize(run.y().data());
  }
  const double macro_steps = t_final / H;
  SetTimePer(state, "time_per_macro_step", macro_steps);
  state.counters["calibrated_full_ns"] = full_ns;
  SetTimeOver(state, "rhs_per_macro_step", full_ns * macro_steps);
  state.counters["jacobian_evals"] = static_cast<double>(run.stats().jacobian_evals);
  // The same ratio robust to a loaded machine: 21 rounds of {one run, 2500 chained full
  // RHS calls}, each timed in this thread's CPU time, the fastest of each over the
  // rounds (interleaved, so both meet the same load).
  {
    RotorsCycler cycler(Rotors());
    constexpr int kCalls = 2500;
    double run_s = std::numeric_limits<double>::infinity(), rhs_s = run_s;
    for (int round = 0; round < 21; ++round) {
      const double start = ThreadCpuSeconds();
      run.Reset(0.0, y0);
      run.AdvanceTo(t_final);
      benchmark::DoNotOptimize(run.y().data());
      const double mid = ThreadCpuSeconds();
      for (int i = 0; i < kCalls; ++i) cycler.Evaluate(AllComponents(kRotorsDim));
      const double end = ThreadCpuSeconds();
      run_s = std::min(run_s, mid - start);
      rhs_s = std::min(rhs_s, (end - mid) / kCalls);
    }
    state.counters["rhs_per_macro_step_interleaved"] = run_s / macro_steps / rhs_s;
  }
  // phi1's evaluations in one run of a fresh integrator (the timed one reuses its last
  // result across runs too, while h J_FF is bitwise unchanged).
  MultirateEuler<N> fresh(*system, Rotors().partition("rotors"), SlowCoupling::kForward, H, 2, fast,
                          path);
  fresh.Reset(0.0, y0);
  fresh.AdvanceTo(t_final);
  state.counters["phi1_evals"] = fresh.fast_phi1() ? static_cast<double>(fresh.fast_phi1()->evaluations()) : 0.0;
}

// A method on the rotor model at tau_m = 0.5 ms (issue 32's case), one run of 0..1 s
// per iteration, through the registry on fixed-size vectors (N = 16) or through
// DynamicSystemView (kDynamic).  Counter fixed_over_dynamic_interleaved (on both rows):
// the fastest of 11 interleaved rounds of {a fixed-size run, a dynamic run}, in this
// thread's CPU time, fixed over dynamic: the speed change of the fixed-size path,
// measured side by side under the same load.
struct RotorsPathCase {
  std::string name;
  IntegratorOptions options;
  std::string partition;
};

std::vector<RotorsPathCase> RotorsPathCases() {
  IntegratorOptions rk4 = Options("rk4");
  rk4.h = 0.001;  // |h lambda| = 2 at tau_m = 0.5 ms: inside rk4's stability region
  IntegratorOptions expo = Options("mr-euler-forward");
  expo.H = 0.02;
  expo.m = 2;
  expo.fast_step = "exponential";
  IntegratorOptions esdirk = Options("esdirk");
  esdirk.rtol = 1e-4;
  IntegratorOptions mra = Options("mri-adaptive");
  mra.inner = "dirk";
  mra.rtol = 1e-4;
  return {{"mr-euler-forward_H0.02_m2_exponential", expo, "rotors"},
          {"rk4_h0.001", rk4, "none"},
          {"esdirk_1e-4", esdirk, "none"},
          {"mri-adaptive_dirk_1e-4", mra, "rotors"}};
}

template <int N>
double RotorsPathRunSeconds(Integrator<N>& integrator, const Vector<N>& y0, double t_final) {
  const double start = ThreadCpuSeconds();
  integrator.Reset(0.0, y0);
  integrator.AdvanceTo(t_final);
  benchmark::DoNotOptimize(integrator.y().data());
  return ThreadCpuSeconds() - start;
}

template <int N>
void RotorsPathBenchmark(benchmark::State& state, const RotorsPathCase& c) {
  const std::unique_ptr<Problem> problem = RotorsProblem("0.0005");
  const Partition p = Rotors().partition(c.partition);
  const auto fixed_system = RotorsSystemAt<kRotorsDim>(*problem);
  const auto dynamic_system = RotorsSystemAt<kDynamic>(*problem);
  auto fixed = MakeIntegrator<kRotorsDim>(c.options, *fixed_system, p);
  auto dynamic = MakeIntegrator<kDynamic>(c.options, *dynamic_system, p);
  const RotorsState y0 = problem->initial_state();
  const Eigen::VectorXd y0_dynamic = y0;
  constexpr double kTFinal = 1.0;
  Integrator<N>* timed = nullptr;
  if constexpr (N == kDynamic) timed = dynamic.get();
  else timed = fixed.get();
  const Vector<N> y0_timed = y0;
  for (auto _ : state) {
    timed->Reset(0.0, y0_timed);
    if (!timed->AdvanceTo(kTFinal)) state.SkipWithError(timed->status().reason.c_str());
    benchmark::DoNotOptimize(timed->y().data());
  }
  // Counted in the rotor model's own full-RHS equivalents (16 components) and timed
  // against its own calibration (SetRunCounters is the 12-state quadrotor's).
  const RunStats& stats = timed->stats();
  const double evals = stats.full_rhs_equivalents(kRotorsDim);
  state.counters["rhs_evals"] = evals;
  state.counters["calibrated_full_ns"] = RotorsFullNs();
  SetTimeOver(state, "overhead_ratio", evals * RotorsFullNs());
  state.counters["steps"] = static_cast<double>(stats.steps_slow);
  state.counters["jacobian_evals"] = static_cast<double>(stats.jacobian_evals);
  double fixed_s = std::numeric_limits<double>::infinity(), dynamic_s = fixed_s;
  for (int round = 0; round < 11; ++round) {
    fixed_s = std::min(fixed_s, RotorsPathRunSeconds<kRotorsDim>(*fixed, y0, kTFinal));
    dynamic_s = std::min(dynamic_s, RotorsPathRunSeconds<kDynamic>(*dynamic, y0_dynamic, kTFinal));
  }
  state.counters["fixed_over_dynamic_interleaved"] = fixed_s / dynamic_s;
}

void RegisterRotorsBenchmarks() {
  Register("BM_RotorsExpStep/structured", [](benchmark::State& s) {
    RotorsExponentialStepBenchmark<kDynamic>(s, "0.0005", FastStep::kExponential,
                                             FastPhi1Path::kStructured);
  });
  Register("BM_RotorsExpStep/structured_fixed", [](benchmark::State& s) {
    RotorsExponentialStepBenchmark<kRotorsDim>(s, "0.0005", FastStep::kExponential,
                                               FastPhi1Path::kStructured);
  });
  Register("BM_RotorsExpStep/dense_reference", [](benchmark::State& s) {
    RotorsExponentialStepBenchmark<kDynamic>(s, "0.0005", FastStep::kExponential,
                                             FastPhi1Path::kDenseReference);
  });
  Register("BM_RotorsExpStep/explicit_tau20ms", [](benchmark::State& s) {
    RotorsExponentialStepBenchmark<kDynamic>(s, "0.02", FastStep::kExplicit, FastPhi1Path::kStructured);
  });
  for (const RotorsPathCase& c : RotorsPathCases()) {
    Register("BM_RotorsPath/" + c.name + "/fixed",
             [c](benchmark::State& s) { RotorsPathBenchmark<kRotorsDim>(s, c); });
    Register("BM_RotorsPath/" + c.name + "/dynamic",
             [c](benchmark::State& s) { RotorsPathBenchmark<kDynamic>(s, c); });
  }
  const Partition none = Rotors().partition("none");
  Register("BM_RotorsRhs/full", [none](benchmark::State& s) {
    RotorsBenchmark(s, none, AllComponents(kRotorsDim), /*held=*/false);
  });
  for (const char* name : {"rotors", "rotors+rates"}) {
    const Partition p = Rotors().partition(name);
    for (const auto& [group, which] : {std::pair{"slow", p.slow().low()}, std::pair{"fast", p.fast.low()}}) {
      Register(fmt::format("BM_RotorsRhs/{}/{}", group, name),
               [p, which = which](benchmark::State& s) { RotorsBenchmark(s, p, which, false); });
      Register(fmt::format("BM_RotorsRhsHeld/{}/{}", group, name),
               [p, which = which](benchmark::State& s) { RotorsBenchmark(s, p, which, true); });
    }
  }
}

}  // namespace

void RegisterRhsBenchmarks() {
  const QuadrotorCase& q = Quadrotor();
  Register("BM_Rhs/full", [](benchmark::State& state) {
    RhsBenchmark(state, AllComponents(kDim));
    state.counters["calibrated_ns"] = CalibratedRhsNs(AllComponents(kDim));
  });
  Register("BM_Rhs/harness", [](benchmark::State& s) { HarnessBenchmark(s, /*call=*/false); });
  Register("BM_Rhs/harness_call", [](benchmark::State& s) { HarnessBenchmark(s, /*call=*/true); });
  Register("BM_Rhs/full_throughput", [](benchmark::State& state) {
    RhsBenchmark(state, AllComponents(kDim), /*chained=*/false);
  });
  for (const auto& name : q.partition_names()) {
    const Partition p = q.partition(name);
    Register(fmt::format("BM_Rhs/slow/{}", name),
                                 [p](benchmark::State& s) { RhsBenchmark(s, p.slow().low()); });
    Register(fmt::format("BM_Rhs/fast/{}", name),
                                 [p](benchmark::State& s) { RhsBenchmark(s, p.fast.low()); });
  }
  for (const auto& name : q.partition_names()) {
    const Partition p = q.partition(name);
    Register(fmt::format("BM_RhsPair/{}", name),
                                 [p](benchmark::State& s) { RhsPairBenchmark(s, p); });
  }
  // SPEC 1.5: the groups through the held-slow evaluator, for the partitions where the
  // model offers one (mr-euler backward and forward use it).
  for (const auto& name : q.partition_names()) {
    const Partition p = q.partition(name);
    if (p.fast_count() == 0 || p.slow_count() == 0 || !q.system().MakeHeldSlowEvaluator(p.slow()))
      continue;
    Register(fmt::format("BM_RhsHeld/slow/{}", name),
             [p](benchmark::State& s) { HeldBenchmark(s, p, /*slow=*/true); });
    Register(fmt::format("BM_RhsHeld/fast/{}", name),
             [p](benchmark::State& s) { HeldBenchmark(s, p, /*slow=*/false); });
    Register(fmt::format("BM_RhsHold/{}", name), [p](benchmark::State& s) { HoldBenchmark(s, p); });
  }
  Register("BM_Jacobian", JacobianBenchmark);
  const std::pair<const char*, Part> parts[] = {{"BM_RhsPart/trig", Part::kTrig},
                                                {"BM_RhsPart/tanh", Part::kTanh},
                                                {"BM_RhsPart/control", Part::kControl},
                                                {"BM_RhsPart/dynamics", Part::kDynamics}};
  for (const auto& [name, part] : parts)
    Register(name, [part = part](benchmark::State& s) {
      PartBenchmark(s, part);
    });
  RegisterRotorsBenchmarks();
}

}  // namespace quadmr::bench
