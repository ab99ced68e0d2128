#include "bench/bench_common.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <mutex>

#include "bench/unit_reporter.h"
#include "simulation/config.h"
#include "evaluation/metrics.h"

namespace quadmr::bench {

namespace {

constexpr double kReferenceStep = 1e-4;  // RK4, the error reference
constexpr double kReferenceMesh = 0.01;
constexpr int kRepresentativeStates = 16;

QuadrotorCase* BuildQuadrotorCase() {
  auto* q = new QuadrotorCase;
  const Config config = ParseConfig(q->registry, toml::table{});  // scenario `step`
  q->problem = BuildProblem(q->registry, config);
  q->typed = AsTyped<kDim>(*q->problem);
  q->quadrotor = dynamic_cast<const ClosedLoopQuadrotor*>(&q->typed->system());
  q->y0 = q->typed->y0();
  q->t0 = q->problem->t0();
  q->t_final = q->problem->t_final();

  // t = 0.15, 0.45, ..., 4.65: from the climb and the tilt transient to the settling.
  IntegratorOptions rk4 = Options("rk4");
  rk4.h = 0.001;
  const RunResult run = q->problem->Simulate(rk4, q->partition("none"), kReferenceMesh);
  for (int k = 0; k < kRepresentativeStates; ++k) {
    const auto row = static_cast<Eigen::Index>(15 + 30 * k);
    q->states.emplace_back(run.y.row(row).transpose());
    q->times.push_back(run.t[static_cast<size_t>(row)]);
  }
  return q;
}

bool IsMultiple(double a, double b) {
  const double r = a / b;
  return std::abs(r - std::round(r)) <= 1e-9 * std::max(1.0, r);
}

const Eigen::MatrixXd& Reference() {
  static const Eigen::MatrixXd ref = [] {
    const QuadrotorCase& q = Quadrotor();
    IntegratorOptions rk4 = Options("rk4");
    rk4.h = kReferenceStep;
    return q.problem->Simulate(rk4, q.partition("none"), kReferenceMesh).y;
  }();
  return ref;
}

}  // namespace

const QuadrotorCase& Quadrotor() {
  static const QuadrotorCase& q = *BuildQuadrotorCase();
  return q;
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

namespace {
std::mutex calibration_mutex;
std::map<ComponentMask, double> calibrated_ns;

// Times batches of about 2 ms of each mask, round-robin, so that every mask samples
// the same stretch of time, and keeps each mask's fastest batch: on a shared machine
// interference only ever adds time, and the fastest batch is what the minimum over
// a benchmark's repetitions compares with.
void MeasureRhsNs(const std::vector<ComponentMask>& masks, double seconds_per_mask) {
  struct Probe {
    ComponentMask which;
    RhsCycler cycler;
    std::int64_t batch = 0;
    double best_ns = std::numeric_limits<double>::infinity();
    void Cycle(std::int64_t count) {
      for (std::int64_t i = 0; i < count; ++i) cycler.Evaluate(which);
    }
  };
  std::vector<Probe> probes;
  for (ComponentMask m : masks) probes.push_back({m, RhsCycler(Quadrotor())});
  constexpr std::int64_t kProbe = 20000;
  constexpr double kBatchSeconds = 2e-3;
  for (Probe& p : probes) {
    p.Cycle(kProbe);  // warm-up
    const double t = ThreadCpuSeconds();
    p.Cycle(kProbe);
    const double per_eval = std::max(1e-10, (ThreadCpuSeconds() - t) / kProbe);
    p.batch = std::max<std::int64_t>(1000, static_cast<std::int64_t>(kBatchSeconds / per_eval));
  }
  const int rounds = std::max(5, static_cast<int>(seconds_per_mask / kBatchSeconds));
  for (int r = 0; r < rounds; ++r)
    for (Probe& p : probes) {
      const double t = ThreadCpuSeconds();
      p.Cycle(p.batch);
      p.best_ns = std::min(p.best_ns,
                           1e9 * (ThreadCpuSeconds() - t) / static_cast<double>(p.batch));
    }
  for (const Probe& p : probes) calibrated_ns[p.which] = p.best_ns;
}
}  // namespace

double CalibratedRhsNs(const ComponentSet& group) {
  const ComponentMask which = group.low();
  std::lock_guard<std::mutex> lock(calibration_mutex);
  auto it = calibrated_ns.find(which);
  if (it == calibrated_ns.end()) {  // not calibrated up front: measure it alone
    MeasureRhsNs({which}, 0.1);
    it = calibrated_ns.find(which);
  }
  return it->second;
}

void Calibrate(double seconds_per_mask) {
  const QuadrotorCase& q = Quadrotor();
  std::vector<ComponentMask> masks = {AllComponents(kDim)};
  for (const auto& name : q.partition_names()) {
    const Partition p = q.partition(name);
    for (ComponentMask m : {p.slow().low(), p.fast.low()})
      if (std::find(masks.begin(), masks.end(), m) == masks.end()) masks.push_back(m);
  }
  std::lock_guard<std::mutex> lock(calibration_mutex);
  MeasureRhsNs(masks, seconds_per_mask);
}

void SetTimeOver(benchmark::State& state, const char* name, double divisor) {
  if (!(divisor > 0)) return;
  // Rate counter: 1e-9 divisor x iterations / seconds, inverted: ns per iteration /
  // divisor.  Only the arithmetic is Google Benchmark's: the value is a plain ratio
  // (UnitConsoleReporter prints it without a unit).
  state.counters[name] = benchmark::Counter(
      1e-9 * divisor, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void SetTimePer(benchmark::State& state, const char* name, double count) {
  if (!(count > 0)) return;
  MarkTimeCounter(name);
  // count x iterations / seconds, inverted: seconds per unit (no scale: the console's
  // SI prefix then reads ns, us, ms and the "s" it appends is the true unit).
  state.counters[name] = benchmark::Counter(
      count, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void SetRunCounters(benchmark::State& state, const RunStats& s, const Partition& partition) {
  const double evals = s.full_rhs_equivalents(kDim);
  const double full_ns = CalibratedRhsNs(AllComponents(kDim));
  const double split_limit_ns =
      static_cast<double>(s.rhs_calls_full) * full_ns +
      static_cast<double>(s.rhs_calls_slow) * CalibratedRhsNs(partition.slow()) +
      static_cast<double>(s.rhs_calls_fast) * CalibratedRhsNs(partition.fast);
  state.counters["rhs_evals"] = evals;
  SetTimePer(state, "time_per_rhs", evals);
  SetTimeOver(state, "overhead_ratio", evals * full_ns);
  SetTimeOver(state, "split_ratio", split_limit_ns);
  state.counters["steps"] = static_cast<double>(s.steps_slow);
  state.counters["steps_fast"] = static_cast<double>(s.steps_fast);
  state.counters["rhs_calls"] =
      static_cast<double>(s.rhs_calls_full + s.rhs_calls_slow + s.rhs_calls_fast);
  state.counters["jacobian_evals"] = static_cast<double>(s.jacobian_evals);
  state.counters["linear_solves"] = static_cast<double>(s.linear_solves);
}

void SetPeerCounters(benchmark::State& state, std::int64_t full_evals, std::int64_t steps) {
  const double evals = static_cast<double>(full_evals);
  const double full_ns = CalibratedRhsNs(AllComponents(kDim));
  state.counters["rhs_evals"] = evals;
  SetTimePer(state, "time_per_rhs", evals);
  SetTimeOver(state, "overhead_ratio", evals * full_ns);
  SetTimeOver(state, "split_ratio", evals * full_ns);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rhs_calls"] = evals;
}

IntegratorOptions Options(const std::string& name) {
  IntegratorOptions o;
  o.name = name;
  return o;
}

bool HasIntegrator(const std::string& name) {
  const auto names = IntegratorNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

double ErrorMeshStep(std::optional<double> macro_step) {
  const double span = Quadrotor().t_final - Quadrotor().t0;
  if (!macro_step) return kReferenceMesh;
  for (int k = 1; k <= 500; ++k) {
    const double dt = kReferenceMesh * k;
    if (IsMultiple(dt, *macro_step) && IsMultiple(span, dt)) return dt;
  }
  return span;
}

Eigen::MatrixXd ReferenceOnMesh(double dt) {
  const Eigen::MatrixXd& ref = Reference();
  const auto stride = static_cast<Eigen::Index>(std::llround(dt / kReferenceMesh));
  const Eigen::Index rows = (ref.rows() - 1) / stride + 1;
  Eigen::MatrixXd out(rows, ref.cols());
  for (Eigen::Index r = 0; r < rows; ++r) out.row(r) = ref.row(r * stride);
  return out;
}

double GlobalErrorOnMesh(const Eigen::MatrixXd& y, double dt) {
  const Eigen::MatrixXd ref = ReferenceOnMesh(dt);
  if (y.rows() != ref.rows()) return std::nan("");  // the run stopped early
  return GlobalStateError(y, ref);
}

double FinalStateError(const State& y) {
  const Eigen::MatrixXd& ref = Reference();
  const Eigen::RowVectorXd scale = ref.cwiseAbs().colwise().maxCoeff().array() + 1e-3;
  return ((y.transpose() - ref.bottomRows(1)).array() / scale.array()).abs().maxCoeff();
}

double GlobalError(const IntegratorOptions& options, const Partition& partition) {
  const QuadrotorCase& q = Quadrotor();
  auto run = q.problem->Prepare(options, partition);
  const double dt = ErrorMeshStep(run->macro_step());
  const RunResult result = run->Run(q.problem->Grid(dt, run->macro_step()), /*record=*/true);
  if (!result.status.ok) return std::nan("");
  return GlobalErrorOnMesh(result.y, dt);
}

}  // namespace quadmr::bench
