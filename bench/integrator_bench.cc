// The project's integrators on scenario `step`, built by name through the integrator
// registry (as the CLI and the studies build them).
//
//   BM_Run/<case>       one whole run, Integrator::Reset + AdvanceTo(t_final = 5), no
//                       output; the integrator is built before the timed loop.
//                       Counters: see SetRunCounters, plus global_error (SPEC 3's
//                       global state error against RK4 at h = 1e-4, from one recorded
//                       run on the mesh of ErrorMeshStep, outside the timing) and
//                       final_error (the same at t = 5 only, as the raw SUNDIALS
//                       runs report it).
//   BM_Step/<name>      one step through the public interface, AdvanceTo(t + H) (the
//                       adaptive cvode: AdvanceTo(t + the mean step of a whole run)),
//                       restarting at t0 when t_final is reached, so the states stay
//                       those of the trajectory.  Counters steps_per_call, time_per_step (s).
// Cases whose integrator is not in the registry (the SUNDIALS ones before they land)
// are not registered.

#include <fmt/format.h>

#include <map>
#include <mutex>

#include "bench/bench_common.h"

namespace quadmr::bench {

namespace {

struct Case {
  std::string name;  // after BM_Run/ or BM_Step/
  IntegratorOptions options;
  std::string partition;
};

IntegratorOptions FixedStep(const std::string& integrator, double h) {
  IntegratorOptions o = Options(integrator);
  o.h = h;
  return o;
}

IntegratorOptions Multirate(const std::string& integrator, double H, int m) {
  IntegratorOptions o = Options(integrator);
  o.H = H;
  o.m = m;
  return o;
}

Case MultirateCase(const std::string& strategy, double H, int m) {
  return {fmt::format("{}_H{}_m{}", strategy, H, m), Multirate(strategy, H, m), "paper"};
}

// The hand-written integrators, from the registry by their traits (a new one is
// benchmarked without an edit here): single-rate ones at h = 0.001 on `none`,
// multirate ones at H = 0.004, m = 4 on `paper` (the Fig. 4 set-up).
std::vector<Case> HandWrittenCases() {
  std::vector<Case> cases;
  for (const IntegratorInfo& info : IntegratorCatalog()) {
    if (!info.traits.hand_written || !info.traits.fixed_step) continue;
    if (info.traits.multirate) cases.push_back({info.name, Multirate(info.name, 0.004, 4), "paper"});
    else cases.push_back({info.name, FixedStep(info.name, 0.001), "none"});
  }
  return cases;
}

std::vector<Case> RunCases() {
  std::vector<Case> cases;
  cases.push_back({"rk4_h0.001", FixedStep("rk4", 0.001), "none"});  // the paper's baseline
  // Every other hand-written single-rate method at the baseline's step, beside it.
  for (const Case& c : HandWrittenCases())
    if (c.partition == "none" && c.name != "rk4")
      cases.push_back({c.name + "_h0.001", c.options, c.partition});
  cases.push_back(MultirateCase("mr-euler-forward", 0.004, 4));        // Fig. 4
  // Table 2: each strategy's largest H with e_pos < 10 % (paper) and H/2, at m = 2, 4.
  const std::pair<const char*, double> table2[] = {
      {"mr-euler-interp", 0.04}, {"mr-euler-forward", 0.10}, {"mr-euler-backward", 0.04}};
  for (const auto& [strategy, H] : table2)
    for (double h : {H, H / 2})
      for (int m : {2, 4}) cases.push_back(MultirateCase(strategy, h, m));

  IntegratorOptions erk = FixedStep("arkode-erk", 0.001);
  erk.table = "rk4";
  cases.push_back({"arkode-erk_rk4_h0.001", erk, "none"});
  IntegratorOptions mri = Multirate("arkode-mri", 0.004, 4);
  mri.coupling = "MIS_KW3";
  cases.push_back({"arkode-mri_MIS_KW3_H0.004_m4", mri, "paper"});
  IntegratorOptions cvode = Options("cvode");
  cvode.rtol = cvode.atol = 1e-8;
  cases.push_back({"cvode_1e-8", cvode, "none"});
  // Beside odeint's dopri5 at the same nominal tolerance (not a fixed name of issue 5).
  IntegratorOptions dopri = Options("arkode-erk");
  dopri.table = "ARKODE_DORMAND_PRINCE_7_4_5";
  dopri.rtol = dopri.atol = 1e-8;
  cases.push_back({"arkode-erk_DORMAND_PRINCE_7_4_5_1e-8", dopri, "none"});
  // Single-rate IMEX (ARKStep ARK324L2SA, the paper partition's fast group implicit)
  // beside cvode at the same tolerance.
  IntegratorOptions imex = Options("arkode-imex");
  imex.table = "ARK324L2SA";
  imex.rtol = imex.atol = 1e-8;
  cases.push_back({"arkode-imex_ARK324L2SA_1e-8", imex, "paper"});
  // The exponential fast step (phi1 of the fast Jacobian block once per macro step)
  // beside the explicit Fig. 4 case.
  IntegratorOptions exponential = Multirate("mr-euler-forward", 0.004, 4);
  exponential.fast_step = "exponential";
  cases.push_back({"mr-euler-forward_H0.004_m4_exponential", exponential, "paper"});
  // The adaptive multirate method at the same nominal tolerance, on the paper's split.
  IntegratorOptions mra = Options("mri-adaptive");
  mra.rtol = mra.atol = 1e-8;
  cases.push_back({"mri-adaptive_ERK33a_1e-8", mra, "paper"});
  // Its implicit inner method (ESDIRK 3(2), Newton on the fast Jacobian block) beside it.
  IntegratorOptions mra_dirk = mra;
  mra_dirk.inner = "dirk";
  cases.push_back({"mri-adaptive_ERK33a_dirk_1e-8", mra_dirk, "paper"});
  return cases;
}

std::vector<Case> StepCases() {
  std::vector<Case> cases = HandWrittenCases();
  for (const Case& c : RunCases()) {
    if (c.name == "arkode-erk_rk4_h0.001" || c.name == "arkode-mri_MIS_KW3_H0.004_m4" ||
        c.name == "cvode_1e-8" || c.name == "arkode-imex_ARK324L2SA_1e-8")
      cases.push_back({c.options.name, c.options, c.partition});
    if (c.name == "mr-euler-forward_H0.004_m4_exponential")  // beside mr-euler-forward
      cases.push_back({"mr-euler-forward_exponential", c.options, c.partition});
  }
  return cases;
}

// Global errors by case name, computed once (Google Benchmark calls a benchmark
// function several times while it sizes the iteration count).
double CachedGlobalError(const Case& c, const Partition& p) {
  static std::mutex mutex;
  static std::map<std::string, double> errors;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = errors.find(c.name);
  if (it == errors.end()) it = errors.emplace(c.name, GlobalError(c.options, p)).first;
  return it->second;
}

void RunBenchmark(benchmark::State& state, const Case& c) {
  const QuadrotorCase& q = Quadrotor();
  const Partition p = q.partition(c.partition);
  const double error = CachedGlobalError(c, p);
  auto integrator = MakeIntegrator<kDim>(c.options, q.system(), p);
  for (auto _ : state) {
    integrator->Reset(q.t0, q.y0);
    integrator->AdvanceTo(q.t_final);
    benchmark::DoNotOptimize(integrator->y());
  }
  if (!integrator->status().ok) {
    state.SkipWithError(integrator->status().Describe(q.problem->state_names()).c_str());
    return;
  }
  SetRunCounters(state, integrator->stats(), p);
  state.counters["global_error"] = error;
  state.counters["final_error"] = FinalStateError(integrator->y());
}

void StepBenchmark(benchmark::State& state, const Case& c) {
  const QuadrotorCase& q = Quadrotor();
  const Partition p = q.partition(c.partition);
  auto integrator = MakeIntegrator<kDim>(c.options, q.system(), p);
  const double span = q.t_final - q.t0;
  double dt = 0.0;
  if (const auto H = integrator->macro_step()) {
    dt = *H;
  } else {  // adaptive: the mean step of a whole run
    integrator->Reset(q.t0, q.y0);
    integrator->AdvanceTo(q.t_final);
    dt = span / static_cast<double>(std::max<std::int64_t>(1, integrator->stats().steps_slow));
  }
  const auto calls_per_run = static_cast<std::int64_t>(std::floor(span / dt + 1e-9));
  std::int64_t n = 0, steps = 0;
  integrator->Reset(q.t0, q.y0);
  for (auto _ : state) {
    if (n == calls_per_run) {
      steps += integrator->stats().steps_slow;
      integrator->Reset(q.t0, q.y0);
      n = 0;
    }
    ++n;
    integrator->AdvanceTo(q.t0 + static_cast<double>(n) * dt);
  }
  steps += integrator->stats().steps_slow;
  if (!integrator->status().ok) {
    state.SkipWithError(integrator->status().Describe(q.problem->state_names()).c_str());
    return;
  }
  const double per_call = static_cast<double>(steps) / static_cast<double>(state.iterations());
  state.counters["steps_per_call"] = per_call;
  SetTimePer(state, "time_per_step", per_call);
}

}  // namespace

void RegisterIntegratorBenchmarks() {
  for (const Case& c : StepCases())
    if (HasIntegrator(c.options.name))
      Register("BM_Step/" + c.name,
                                   [c](benchmark::State& s) { StepBenchmark(s, c); });
  for (const Case& c : RunCases())
    if (HasIntegrator(c.options.name))
      Register("BM_Run/" + c.name,
                                   [c](benchmark::State& s) { RunBenchmark(s, c); });
}

}  // namespace quadmr::bench
