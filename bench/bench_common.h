#pragma once
// What the benchmark files share: the closed-loop quadrotor of scenario `step` (built
// through the registry, as the CLI builds it), representative states along its
// trajectory, the in-process calibration of the RHS cost that every overhead ratio
// divides by, and the counters every run reports.
//
// Overhead ratio.  A run's RHS-evaluation limit is (full-RHS equivalents it evaluated)
// x (time of one full RHS evaluation).  The time of one evaluation is what
// BM_Rhs/full measures, but one benchmark cannot read another's result, so the same
// loop (RhsCycler below) is timed once at start-up, before any benchmark runs
// (CalibratedRhsNs: the fastest of many short batches), and every ratio divides by
// that; BM_Rhs/full stays in the JSON and reports the calibrated value beside its own
// as a check (compare it with BM_Rhs/full's `min` over repetitions).  Times are thread CPU
// time, as Google Benchmark's cpu_time, so that a machine shared with other work
// biases the numerator and the denominator alike.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "methods/integrator_registry.h"
#include "simulation/problem.h"
#include "models/quadrotor.h"
#include "simulation/registry.h"

namespace quadmr::bench {

inline constexpr int kDim = kQuadrotorDim;
using State = QuadState;

// Scenario `step` with every default, and what the benchmarks need from it.
struct QuadrotorCase {
  Registry registry = Registry::BuiltIn();
  std::unique_ptr<Problem> problem;
  const TypedProblem<kDim>* typed = nullptr;
  const ClosedLoopQuadrotor* quadrotor = nullptr;  // the same system, concretely
  State y0 = State::Zero();
  double t0 = 0.0, t_final = 5.0;
  // States (and times) along the RK4 h = 0.001 trajectory, spread over (0, 5]: the
  // RHS benchmarks cycle through them so that branches and inputs vary as in a run.
  std::vector<State> states;
  std::vector<double> times;

  const OdeSystem<kDim>& system() const { return typed->system(); }
  Partition partition(const std::string& name) const {
    return registry.partition("quadrotor", name);
  }
  std::vector<std::string> partition_names() const {
    return registry.partition_names("quadrotor");
  }
};
// Built on first use (one RK4 run); never destroyed before exit.
const QuadrotorCase& Quadrotor();

// Evaluates the system at the representative states in turn (through the OdeSystem
// interface, as an integrator does): the loop body of BM_Rhs/* and of the calibration.
// Chained (the default): each input is the state plus 0.0 x the previous output --
// numerically the same state, but it cannot be read before the previous evaluation
// has finished, as in an integrator, where every stage's input is computed from the
// last stage's output.  Unchained, consecutive evaluations are independent and the
// processor overlaps them, so the loop measures throughput, not the latency an
// integrator pays (BM_Rhs/full_throughput shows the difference).
class RhsCycler {
 public:
  explicit RhsCycler(const QuadrotorCase& q, bool chained = true)
      : q_(q), n_(q.states.size()), chained_(chained) {}
  void Evaluate(ComponentMask which) {
    EvaluateHere(which);
    Advance();
  }
  // At the current state, without moving on.
  void EvaluateHere(ComponentMask which) {
    if (chained_) {
      input_ = q_.states[k_] + 0.0 * dydt_;
      q_.system().Evaluate(q_.times[k_], input_, which, dydt_);
    } else {
      q_.system().Evaluate(q_.times[k_], q_.states[k_], which, dydt_);
    }
    benchmark::DoNotOptimize(dydt_);
    benchmark::ClobberMemory();
  }
  // The current state made to depend on `carry` (an output of the previous
  // evaluation of a part): the chain for benchmarks of the RHS's parts.
  const State& ChainedState(double carry) {
    input_ = (q_.states[k_].array() + 0.0 * carry).matrix();
    return input_;
  }
  double time() const { return q_.times[k_]; }
  void Advance() {
    if (++k_ == n_) k_ = 0;
  }
  std::size_t index() const { return k_; }

 private:
  const QuadrotorCase& q_;
  std::size_t n_;
  bool chained_;
  std::size_t k_ = 0;
  State input_ = State::Zero();
  State dydt_ = State::Zero();
};

// Thread CPU time of one evaluation of `which`, in ns: the fastest of many ~2 ms
// batches of RhsCycler evaluations.  `Calibrate` measures the full RHS and every
// partition's slow and fast groups up front, round-robin (call it before the
// benchmarks run, so that no benchmark pays for it); a group not calibrated then is
// measured on first request.
// Bench models are the 12-state quadrotor: a group is keyed by its one-word mask.
double CalibratedRhsNs(const ComponentSet& which);
void Calibrate(double seconds_per_mask);
double ThreadCpuSeconds();

// Counters of a run whose last RunStats is `s` (per iteration = per run):
//   rhs_evals       full-RHS equivalents, rhs_components / 12
//   time_per_rhs    run time / rhs_evals, in seconds
//   overhead_ratio  run time / (rhs_evals x calibrated full RHS time); the limit is 1
//   split_ratio     run time / (sum over calls of the calibrated time of the group that
//                   call evaluated): the integrator's own overhead once the split RHS
//                   is charged at what it really costs (equals overhead_ratio for
//                   single-rate methods, whose every call is a full one)
//   steps, steps_fast, rhs_calls, jacobian_evals, linear_solves
// The time-based ones are computed by Google Benchmark as inverted rates, so they
// divide by exactly the time it reports (per repetition); the console prints them in
// their units through UnitConsoleReporter (unit_reporter.h), the JSON as plain numbers.
void SetRunCounters(benchmark::State& state, const RunStats& s, const Partition& partition);
// The same for a peer that counts only full evaluations.
void SetPeerCounters(benchmark::State& state, std::int64_t full_evals, std::int64_t steps);
// Sets counters[name] = (time per iteration) / divisor, a dimensionless ratio when the
// divisor is a time in ns.  Computed by Google Benchmark as an inverted rate, so it
// divides exactly the time the benchmark reports; printed as a plain number.
void SetTimeOver(benchmark::State& state, const char* name, double divisor);
// Sets counters[name] = time per iteration / count in seconds: the time of one step,
// one RHS evaluation, ...  The console prints it with its unit (245.5ns, 1.2us), the
// JSON in seconds (the name is recorded as a time counter for UnitConsoleReporter).
void SetTimePer(benchmark::State& state, const char* name, double count);

// Options of SPEC 6.2 for an integrator by name.
IntegratorOptions Options(const std::string& name);

// True when the integrator registry lists `name` (the SUNDIALS ones come with the
// SUNDIALS issue; the suite registers what is there).
bool HasIntegrator(const std::string& name);

// The output mesh the global error of a run is measured on: 0.01 when that is a
// multiple of the macro step, else the smallest multiple of 0.01 that is one (and
// divides the span).  Adaptive methods: 0.01.
double ErrorMeshStep(std::optional<double> macro_step);
// SPEC 3's global state error of a trajectory on the grid t0 + k dt (rows), against
// the reference RK4 at h = 1e-4 (computed once, on the 0.01 grid).
double GlobalErrorOnMesh(const Eigen::MatrixXd& y, double dt);
// Rows of the reference (RK4 h = 1e-4) on the grid t0 + k dt, dt a multiple of 0.01.
Eigen::MatrixXd ReferenceOnMesh(double dt);
// The same metric at t_final only (scale from the whole reference): comparable between
// a run with output and one without (the raw SUNDIALS runs).
double FinalStateError(const State& y);
// The error of an integrator (by options) on its mesh, from one recorded run.
double GlobalError(const IntegratorOptions& options, const Partition& partition);

// Registers a benchmark with a `min` statistic beside Google Benchmark's mean, median,
// stddev and cv when it runs with repetitions: on a shared machine interference only
// ever adds time, so the fastest repetition is the best estimate.
template <class Fn>
benchmark::internal::Benchmark* Register(const std::string& name, Fn&& fn) {
  return benchmark::RegisterBenchmark(name.c_str(), std::forward<Fn>(fn))
      ->ComputeStatistics("min", [](const std::vector<double>& v) {
        return *std::min_element(v.begin(), v.end());
      });
}

// Registration, one function per file (called from main in this order).
void RegisterRhsBenchmarks();         // rhs_bench.cc
void RegisterIntegratorBenchmarks();  // integrator_bench.cc
void RegisterOdeintBenchmarks();      // odeint_bench.cc
void RegisterRawSundialsBenchmarks(); // raw_sundials_bench.cc
void RegisterScaleBenchmarks();       // scale_bench.cc
void RegisterFleetBenchmarks();       // fleet_bench.cc (issue 34)

}  // namespace quadmr::bench
