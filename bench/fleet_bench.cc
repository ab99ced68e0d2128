// The fleet of SPEC 1.8 (issue 34 item 5) at N = 10,000 vehicles, active 0.01 / 0.1 / 1
// (seed 1, scenario step, t in [0, 0.04], start times in [0, 0.02]: short, the bench
// smoke test runs every entry), beside study `fleet`:
//
//   BM_Fleet/mr-fleet/<active>/10000   one run of mr-fleet (bs32, rtol 1e-3, atol 1e-6,
//                                      max_classes 4), set up once, end point only;
//                                      time_per_vehicle_step = time / the accepted
//                                      vehicle-steps (sum over vehicles of their steps),
//                                      time_per_vehicle_rhs = time / the vehicle RHS
//                                      evaluations it made (components / 12, the trial
//                                      and the refined classes), over_rk4_per_rhs = that
//                                      over the batched rk4 kernel's time per vehicle RHS
//                                      (rk4 at h = 0.02 on the same fleet, timed
//                                      alternately after the loop, fastest of 3 CPU
//                                      times each):
//                                      mr-fleet's overhead per RHS over the plain kernel;
//                                      class_k = the share of (vehicle, macro step) pairs
//                                      in class k
//   BM_Fleet/erk-global/<active>/10000  the same with max_classes = 1 (one global step,
//                                      landing on every start time, methods/mr_fleet.h),
//                                      without the rk4 comparison
//   BM_Fleet/rk4/<active>/10000        batched rk4 at h = 0.02, the same counters
//
// Times are CPU times of one run (Google Benchmark's).  Speed is measured here, never
// asserted; the equal-accuracy comparison is the study's.

#include <fmt/format.h>

#include <algorithm>
#include <ctime>

#include "bench/bench_common.h"
#include "simulation/config.h"

namespace quadmr::bench {

namespace {

constexpr int kFleetVehicles = 10000;
constexpr double kFleetSpan = 0.04;  // short: the smoke test runs every entry

struct FleetCase {
  Registry registry = Registry::BuiltIn();
  Config config;
  std::unique_ptr<Problem> problem;
  explicit FleetCase(double active)
      : config(ParseConfig(registry, LoadConfigTable(std::nullopt,
                                                     {"model=swarm", fmt::format("params.N={}", kFleetVehicles),
                                                      fmt::format("params.active={}", active), "params.seed=1",
                                                      fmt::format("t_final={}", kFleetSpan),
                                                      fmt::format("output_dt={}", kFleetSpan),
                                                      "partition=none"}))),
        problem(BuildProblem(registry, config)) {}
};

IntegratorOptions FleetOptions(int max_classes) {
  IntegratorOptions o = Options("mr-fleet");
  o.table = "bs32";
  o.rtol = 1e-3;
  o.atol = 1e-6;
  o.max_classes = max_classes;
  return o;
}
IntegratorOptions BatchedRk4() {
  IntegratorOptions o = Options("rk4");
  o.h = 0.02;
  o.path = "batched";
  return o;
}

double VehicleSteps(const RunStats& s) {
  if (s.item_steps.empty()) return static_cast<double>(kFleetVehicles) * static_cast<double>(std::max<std::int64_t>(s.steps_fast, 1));
  double sum = 0;
  for (auto c : s.item_steps) sum += static_cast<double>(c);
  return sum;
}
double VehicleRhs(const RunStats& s) { return static_cast<double>(s.rhs_components()) / 12.0; }

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Fastest of `reps` CPU times of run->Run (CPU, not wall: on a shared machine the wall
// time of a run is mostly waiting), and its last result.
double Fastest(PreparedRun& run, const OutputGrid& grid, int reps, RunResult& last) {
  double best = 1e300;
  for (int k = 0; k < reps; ++k) {
    const double t0 = CpuSeconds();
    last = run.Run(grid, /*record=*/false);
    best = std::min(best, CpuSeconds() - t0);
  }
  return best;
}

void FleetRunBenchmark(benchmark::State& state, const IntegratorOptions& options, double active,
                       bool versus_rk4) {
  FleetCase c(active);
  const Partition p = ResolvePartition(c.registry, c.config);
  auto run = c.problem->Prepare(options, p);
  const OutputGrid grid = c.problem->Grid(c.problem->output_dt(), run->macro_step());
  RunResult r;
  for (auto _ : state) {
    r = run->Run(grid, /*record=*/false);
    if (!r.status.ok) state.SkipWithError(r.status.reason.c_str());
  }
  const RunStats& st = r.stats;
  SetTimePer(state, "time_per_vehicle_step", VehicleSteps(st));
  SetTimePer(state, "time_per_vehicle_rhs", VehicleRhs(st));
  state.counters["vehicle_steps_per_vehicle"] = VehicleSteps(st) / kFleetVehicles;
  double pairs = 0;
  for (auto n : st.class_histogram) pairs += static_cast<double>(n);
  for (size_t k = 0; k < st.class_histogram.size(); ++k)
    state.counters[fmt::format("class_{}", k)] = static_cast<double>(st.class_histogram[k]) / std::max(pairs, 1.0);
  if (versus_rk4) {
    // The plain kernel beside it, alternately, fastest of 3 each (CPU time).
    auto rk4 = c.problem->Prepare(BatchedRk4(), p);
    const OutputGrid rk4_grid = c.problem->Grid(c.problem->output_dt(), rk4->macro_step());
    RunResult a, b;
    double fleet_s = 1e300, rk4_s = 1e300;
    for (int k = 0; k < 3; ++k) {
      fleet_s = std::min(fleet_s, Fastest(*run, grid, 1, a));
      rk4_s = std::min(rk4_s, Fastest(*rk4, rk4_grid, 1, b));
    }
    state.counters["over_rk4_per_rhs"] = (fleet_s / VehicleRhs(a.stats)) / (rk4_s / VehicleRhs(b.stats));
    state.counters["over_rk4_per_vehicle_step"] =
        (fleet_s / VehicleSteps(a.stats)) / (rk4_s / VehicleSteps(b.stats));
  }
  state.counters["vehicles"] = kFleetVehicles;
  state.counters["active"] = active;
}

}  // namespace

void RegisterFleetBenchmarks() {
  for (double active : {0.01, 0.1, 1.0}) {
    const std::string a = fmt::format("{}", active);
    Register(fmt::format("BM_Fleet/mr-fleet/{}/{}", a, kFleetVehicles), [active](benchmark::State& s) {
      FleetRunBenchmark(s, FleetOptions(4), active, /*versus_rk4=*/true);
    });
    Register(fmt::format("BM_Fleet/erk-global/{}/{}", a, kFleetVehicles), [active](benchmark::State& s) {
      FleetRunBenchmark(s, FleetOptions(1), active, /*versus_rk4=*/false);
    });
    Register(fmt::format("BM_Fleet/rk4/{}/{}", a, kFleetVehicles), [active](benchmark::State& s) {
      FleetRunBenchmark(s, BatchedRk4(), active, /*versus_rk4=*/false);
    });
  }
}

}  // namespace quadmr::bench
