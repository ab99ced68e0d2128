// The swarm of SPEC 1.7 at N = 1000 vehicles (12,000 states), beside study `scale`:
//
//   BM_Swarm/rhs/1000                 one full RHS of the swarm; vehicle_over_single =
//                                     (time / N) / the calibrated single-vehicle RHS:
//                                     what the coupling and the flat state cost per vehicle
//   BM_Swarm/<method>/1000            a run over t in [0, 0.1] (rk4 h = 0.001,
//                                     mr-euler-forward H = 0.004 m = 4 on `paper`, cvode
//                                     rtol = 1e-6 with klu and gmres), set up once;
//                                     us_per_vehicle_step = time / (N x steps)

#include <fmt/format.h>

#include "bench/bench_common.h"
#include "simulation/config.h"

namespace quadmr::bench {

namespace {

constexpr int kVehicles = 1000;

struct SwarmCase {
  Registry registry = Registry::BuiltIn();
  Config config;
  std::unique_ptr<Problem> problem;
  explicit SwarmCase(const std::vector<std::string>& sets)
      : config(ParseConfig(registry, LoadConfigTable(std::nullopt, sets))),
        problem(BuildProblem(registry, config)) {}
};

std::vector<std::string> SwarmSets(const std::string& partition) {
  return {"model=swarm", fmt::format("params.N={}", kVehicles), "t_final=0.1", "output_dt=0.1",
          "partition=" + partition};
}

void SwarmRhsBenchmark(benchmark::State& state) {
  const SwarmCase c(SwarmSets("none"));
  const auto& sys = AsTyped<kDynamic>(*c.problem)->system();
  const Eigen::VectorXd y = c.problem->initial_state();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(sys.dim());
  const ComponentSet all = ComponentSet::All(sys.dim());
  for (auto _ : state) {
    sys.Evaluate(0.3, y, all, f);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  state.counters["vehicles"] = kVehicles;
  SetTimeOver(state, "vehicle_over_single", kVehicles * CalibratedRhsNs(AllComponents(kDim)));
}

void SwarmRunBenchmark(benchmark::State& state, const IntegratorOptions& options,
                       const std::string& partition) {
  SwarmCase c(SwarmSets(partition));
  const Partition p = ResolvePartition(c.registry, c.config);
  auto run = c.problem->Prepare(options, p);
  const OutputGrid grid = c.problem->Grid(c.problem->output_dt(), run->macro_step());
  std::int64_t steps = 1;
  for (auto _ : state) {
    const RunResult r = run->Run(grid, /*record=*/false);
    if (!r.status.ok) state.SkipWithError(r.status.reason.c_str());
    steps = std::max<std::int64_t>(r.stats.steps_fast, 1);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["us_per_vehicle_step"] = benchmark::Counter(
      static_cast<double>(kVehicles) * static_cast<double>(steps) / 1e6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

void RegisterScaleBenchmarks() {
  Register(fmt::format("BM_Swarm/rhs/{}", kVehicles), SwarmRhsBenchmark);
  IntegratorOptions rk4 = Options("rk4");
  rk4.h = 1e-3;
  IntegratorOptions mr = Options("mr-euler-forward");
  mr.H = 4e-3;
  mr.m = 4;
  Register(fmt::format("BM_Swarm/rk4/{}", kVehicles),
           [rk4](benchmark::State& s) { SwarmRunBenchmark(s, rk4, "none"); });
  Register(fmt::format("BM_Swarm/mr-euler-forward/{}", kVehicles),
           [mr](benchmark::State& s) { SwarmRunBenchmark(s, mr, "paper"); });
  for (const char* ls : {"klu", "gmres"}) {
    IntegratorOptions cv = Options("cvode");
    cv.rtol = cv.atol = 1e-6;
    cv.linear_solver = ls;
    Register(fmt::format("BM_Swarm/cvode_{}/{}", ls, kVehicles),
             [cv](benchmark::State& s) { SwarmRunBenchmark(s, cv, "none"); });
  }
}

}  // namespace quadmr::bench
