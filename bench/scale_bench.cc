// The swarm of SPEC 1.7 at N = 1000 vehicles (12,000 states), beside study `scale`:
//
//   BM_Swarm/rhs/1000                 one full RHS of the swarm; vehicle_over_single =
//                                     (time / N) / the calibrated single-vehicle RHS:
//                                     what the coupling and the flat state cost per vehicle
//   BM_Swarm/rhs_vehicle_per_call/1000  the same RHS the way the swarm evaluated it
//                                     before issue 15's item 3 (a ClosedLoopQuadrotor
//                                     built per vehicle per call with its reference as a
//                                     constant Reference), beside BM_Swarm/rhs in one run
//   BM_Swarm/rhs_independent/1000     N single vehicles (built once) on the same states
//                                     and references: the arithmetic without the swarm
//   BM_Swarm/rhs_soa/1000             stretch of issue 15: the same RHS evaluated for all
//                                     vehicles at once in structure-of-arrays form (Eigen
//                                     arrays, one per state), max_abs_diff against the
//                                     swarm's own RHS
//   BM_Swarm/rhs_batched/1000         issue 24: the same RHS on the batched path (vehicles
//                                     in blocks of 8, Highway sin/cos/tanh, dispatched at
//                                     run time) on block-layout states; time_per_vehicle,
//                                     bound_ns_per_vehicle (vector_math.h: measured
//                                     vector-maths and division / flop throughput times
//                                     the operation count), over_bound = time / bound,
//                                     scalar_over_batched = the scalar RHS's time over
//                                     this one, both timed alternately in this benchmark
//                                     (fastest of 30 each), and max_rel_diff against it
//   BM_Swarm/<method>/1000            a run over t in [0, 0.1] (rk4 h = 0.001,
//                                     mr-euler-forward H = 0.004 m = 4 on `paper`, cvode
//                                     rtol = 1e-6 with klu and gmres), set up once;
//                                     time_per_vehicle_step = time / (N x steps), s
//   BM_Swarm/<method>/<path>/<N>      issue 24: euler, heun, rk4 (h = 0.001, `none`) and
//                                     the mr-euler family (H = 0.004, m = 4, `paper`) on
//                                     the scalar and the batched path at N = 1000 (t in
//                                     [0, 0.1]) and N = 10,000 ([0, 0.02]);
//                                     time_per_vehicle_step as above (CPU time)

#include <fmt/format.h>

#include "bench/bench_common.h"
#include "bench/vector_math.h"
#include "models/swarm.h"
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

std::vector<std::string> SwarmSets(const std::string& partition, int vehicles = kVehicles,
                                   double t_final = 0.1) {
  return {"model=swarm", fmt::format("params.N={}", vehicles), fmt::format("t_final={}", t_final),
          fmt::format("output_dt={}", t_final), "partition=" + partition};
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

// The swarm's RHS as it was: per vehicle, its reference, a ClosedLoopQuadrotor holding
// it, and that vehicle's Evaluate on copies of its 12 states (bench only, for the ratio).
void SwarmRhsVehiclePerCallBenchmark(benchmark::State& state) {
  const SwarmCase c(SwarmSets("none"));
  const auto& sys = dynamic_cast<const Swarm&>(AsTyped<kDynamic>(*c.problem)->system());
  const Eigen::VectorXd y = c.problem->initial_state();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(sys.dim());
  const ComponentSet all = ComponentSet::All(sys.dim());
  const Reference step{Reference::Kind::kConstant, 1.0, 1.0, 1.0, 0.5};
  for (auto _ : state) {
    const Reference::Value cref = step.At(0.3);
    for (int i = 0; i < sys.vehicles(); ++i) {
      const ComponentMask mine = all.Block(12 * i, 12);
      const Reference::Value r = sys.VehicleReference(cref, y, i);
      const Reference fixed{Reference::Kind::kConstant, r.x, r.y, r.z, r.psi};
      const QuadState yi = y.segment<12>(12 * i);
      QuadState fi = f.segment<12>(12 * i);
      ClosedLoopQuadrotor(Airframe{}, CascadeGains{}, fixed).Evaluate(0.3, yi, ComponentSet(mine), fi);
      f.segment<12>(12 * i) = fi;
    }
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  state.counters["vehicles"] = kVehicles;
  SetTimeOver(state, "vehicle_over_single", kVehicles * CalibratedRhsNs(AllComponents(kDim)));
}

// N independent single vehicles on the swarm's states: each a ClosedLoopQuadrotor built
// once with the reference vehicle i has at those states, called through the public
// Evaluate.  The same arithmetic as the swarm's RHS without the flat state and the
// coupling: BM_Swarm/rhs over this is what they cost per vehicle.
void SwarmRhsIndependentBenchmark(benchmark::State& state) {
  const SwarmCase c(SwarmSets("none"));
  const auto& sys = dynamic_cast<const Swarm&>(AsTyped<kDynamic>(*c.problem)->system());
  const Eigen::VectorXd y = c.problem->initial_state();
  std::vector<ClosedLoopQuadrotor> vehicles;
  std::vector<QuadState> states(static_cast<size_t>(sys.vehicles())), rates(states.size());
  for (int i = 0; i < sys.vehicles(); ++i) {
    const Reference::Value r = sys.VehicleReference(0.3, y, i);
    vehicles.emplace_back(Airframe{}, CascadeGains{}, Reference{Reference::Kind::kConstant, r.x, r.y, r.z, r.psi});
    states[static_cast<size_t>(i)] = y.segment<12>(12 * i);
  }
  const ComponentSet all = AllComponents(kDim);
  for (auto _ : state) {
    for (size_t i = 0; i < vehicles.size(); ++i) vehicles[i].Evaluate(0.3, states[i], all, rates[i]);
    benchmark::DoNotOptimize(rates.data());
    benchmark::ClobberMemory();
  }
  state.counters["vehicles"] = kVehicles;
  SetTimeOver(state, "vehicle_over_single", kVehicles * CalibratedRhsNs(AllComponents(kDim)));
}

// Structure of arrays: column s of `soa` is state s of every vehicle.  The closed loop of
// SPEC 1.1 + 1.2 written on whole columns (SPEC 1.2's controller, eq. (1)), so that the
// arithmetic runs on arrays; Eigen 3.4 has no vectorised double sin, cos or tanh, so
// those stay one libm call per element.
struct SoaRhs {
  Airframe af;
  CascadeGains k;
  Eigen::ArrayXXd soa, out;     // N x 12
  Eigen::ArrayXXd ref;          // N x 3: s_r,i
  Eigen::ArrayXd sphi, cphi, sth, cth, spsi, cpsi, u1, u2, u3, u4, ax, ay;
  explicit SoaRhs(int n)
      : soa(n, 12), out(n, 12), ref(n, 3), sphi(n), cphi(n), sth(n), cth(n), spsi(n), cpsi(n),
        u1(n), u2(n), u3(n), u4(n), ax(n), ay(n) {}

  void Evaluate(const Swarm& sys, const Reference::Value& c, const Eigen::VectorXd& y,
                Eigen::VectorXd& f) {
    const int n = sys.vehicles();
    soa = Eigen::Map<const Eigen::MatrixXd>(y.data(), 12, n).transpose().array();
    for (int i = 0; i < n; ++i) {
      const Reference::Value r = sys.VehicleReference(c, y, i);
      ref(i, 0) = r.x, ref(i, 1) = r.y, ref(i, 2) = r.z;
    }
    auto col = [&](int s) { return soa.col(s); };
    sphi = col(kPhi).sin(), cphi = col(kPhi).cos(), sth = col(kTheta).sin();
    cth = col(kTheta).cos(), spsi = col(kPsi).sin(), cpsi = col(kPsi).cos();
    ax = k.kp_xy * (ref.col(0) - col(kX)) - k.kd_xy * col(kVx);
    ay = k.kp_xy * (ref.col(1) - col(kY)) - k.kd_xy * col(kVy);
    u1 = af.m * (af.g + k.kp_z * (ref.col(2) - col(kZ)) - k.kd_z * col(kVz)) / (cphi * cth);
    const double A = k.alpha_max;
    const Eigen::ArrayXd theta_d = A * ((ax * cpsi + ay * spsi) / af.g / A).tanh();
    const Eigen::ArrayXd phi_d = A * ((ax * spsi - ay * cpsi) / af.g / A).tanh();
    u2 = k.k_rate * (k.k_att * (phi_d - col(kPhi)) - col(kP));
    u3 = k.k_rate * (k.k_att * (theta_d - col(kTheta)) - col(kQ));
    u4 = k.k_rate * (k.k_yaw * (c.psi - col(kPsi)) - col(kR));
    const Eigen::ArrayXd tth = sth / cth;
    out.col(kX) = col(kVx), out.col(kY) = col(kVy), out.col(kZ) = col(kVz);
    out.col(kVx) = u1 * (spsi * sphi + cpsi * sth * cphi) / af.m - af.cd * col(kVx);
    out.col(kVy) = u1 * (spsi * sth * cphi - cpsi * sphi) / af.m - af.cd * col(kVy);
    out.col(kVz) = u1 * cth * cphi / af.m - af.g - af.cd * col(kVz);
    out.col(kPhi) = col(kP) + col(kR) * cphi * tth + col(kQ) * sphi * tth;
    out.col(kTheta) = col(kQ) * cphi - col(kR) * sphi;
    out.col(kPsi) = (col(kR) * cphi + col(kQ) * sphi) / cth;
    out.col(kP) = (u2 + col(kQ) * col(kR) * (af.Iyy - af.Izz)) / af.Ixx;
    out.col(kQ) = (u3 + col(kP) * col(kR) * (af.Izz - af.Ixx)) / af.Iyy;
    out.col(kR) = (u4 + col(kP) * col(kQ) * (af.Ixx - af.Iyy)) / af.Izz;
    Eigen::Map<Eigen::MatrixXd>(f.data(), 12, n) = out.matrix().transpose();
  }
};

void SwarmRhsSoaBenchmark(benchmark::State& state) {
  const SwarmCase c(SwarmSets("none"));
  const auto& sys = dynamic_cast<const Swarm&>(AsTyped<kDynamic>(*c.problem)->system());
  const Eigen::VectorXd y = c.problem->initial_state();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(sys.dim()), g = f;
  const Reference::Value cref = Reference{Reference::Kind::kConstant, 1.0, 1.0, 1.0, 0.5}.At(0.3);
  SoaRhs soa(sys.vehicles());
  for (auto _ : state) {
    soa.Evaluate(sys, cref, y, f);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  sys.Evaluate(0.3, y, ComponentSet::All(sys.dim()), g);
  state.counters["max_abs_diff"] = (f - g).cwiseAbs().maxCoeff();
  state.counters["vehicles"] = kVehicles;
  SetTimeOver(state, "vehicle_over_single", kVehicles * CalibratedRhsNs(AllComponents(kDim)));
}

// The batched RHS (every component) on block-layout states, with the scalar one timed
// alternately beside it for the ratio in one run, and the lower bound.
void SwarmRhsBatchedBenchmark(benchmark::State& state) {
  const SwarmCase c(SwarmSets("none"));
  const auto& sys = dynamic_cast<const Swarm&>(AsTyped<kDynamic>(*c.problem)->system());
  const Eigen::VectorXd y = c.problem->initial_state();
  std::vector<double> yb(sys.batch_size()), fb(sys.batch_size());
  sys.ToBlocks(y.data(), yb.data());
  auto eval = sys.MakeBatchedEvaluator(0);
  const ComponentMask all = AllComponents(sys.vehicle_dim());
  const ComponentSet every = ComponentSet::All(sys.dim());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(sys.dim()), g = f;
  double scalar = 1e30, batched = 1e30;
  for (int round = 0; round < 30; ++round) {
    double t0 = ThreadCpuSeconds();
    sys.Evaluate(0.3, y, every, g);
    scalar = std::min(scalar, ThreadCpuSeconds() - t0);
    t0 = ThreadCpuSeconds();
    eval->Evaluate(0.3, yb.data(), all, fb.data());
    batched = std::min(batched, ThreadCpuSeconds() - t0);
  }
  for (auto _ : state) {
    eval->Evaluate(0.3, yb.data(), all, fb.data());
    benchmark::DoNotOptimize(fb.data());
    benchmark::ClobberMemory();
  }
  sys.FromBlocks(fb.data(), f.data());
  state.counters["max_rel_diff"] =
      ((f - g).array().abs() / g.array().abs().max(1.0)).maxCoeff();
  state.counters["scalar_over_batched"] = scalar / batched;
  const RhsBound& bound = SwarmRhsBound();
  state.counters["bound_ns_per_vehicle"] = bound.total_ns;
  state.counters["bound_math_ns"] = bound.math_ns;
  state.counters["div_ns_per_element"] = bound.div_ns;
  state.counters["flop_ns_per_element"] = bound.flop_ns;
  state.counters["vehicles"] = kVehicles;
  SetTimePer(state, "time_per_vehicle", kVehicles);
  SetTimeOver(state, "over_bound", kVehicles * bound.total_ns);
  state.SetLabel(sys.batched_path());
}

void SwarmRunBenchmark(benchmark::State& state, const IntegratorOptions& options,
                       const std::string& partition, int vehicles = kVehicles,
                       double t_final = 0.1) {
  SwarmCase c(SwarmSets(partition, vehicles, t_final));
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
  SetTimePer(state, "time_per_vehicle_step", static_cast<double>(vehicles) * static_cast<double>(steps));
}

}  // namespace

void RegisterScaleBenchmarks() {
  RegisterVectorMathBenchmarks();
  Register(fmt::format("BM_Swarm/rhs/{}", kVehicles), SwarmRhsBenchmark);
  Register(fmt::format("BM_Swarm/rhs_batched/{}", kVehicles), SwarmRhsBatchedBenchmark);
  Register(fmt::format("BM_Swarm/rhs_vehicle_per_call/{}", kVehicles),
           SwarmRhsVehiclePerCallBenchmark);
  Register(fmt::format("BM_Swarm/rhs_independent/{}", kVehicles), SwarmRhsIndependentBenchmark);
  Register(fmt::format("BM_Swarm/rhs_soa/{}", kVehicles), SwarmRhsSoaBenchmark);
  IntegratorOptions rk4 = Options("rk4");
  rk4.h = 1e-3;
  IntegratorOptions mr = Options("mr-euler-forward");
  mr.H = 4e-3;
  mr.m = 4;
  Register(fmt::format("BM_Swarm/rk4/{}", kVehicles),
           [rk4](benchmark::State& s) { SwarmRunBenchmark(s, rk4, "none"); });
  Register(fmt::format("BM_Swarm/mr-euler-forward/{}", kVehicles),
           [mr](benchmark::State& s) { SwarmRunBenchmark(s, mr, "paper"); });
  // Issue 24: every scheme with a batched form on both paths, N = 1000 and 10,000.
  for (const char* name : {"euler", "heun", "rk4", "mr-euler-backward", "mr-euler-forward",
                           "mr-euler-interp"}) {
    IntegratorOptions o = Options(name);
    const bool multirate = std::string(name).rfind("mr-", 0) == 0;
    if (multirate) o.H = 4e-3, o.m = 4;
    else o.h = 1e-3;
    for (const char* path : {"scalar", "batched"})
      for (int n : {1000, 10000}) {
        o.path = path;
        const double span = n == 1000 ? 0.1 : 0.02;
        Register(fmt::format("BM_Swarm/{}/{}/{}", name, path, n), [o, multirate, n, span](benchmark::State& s) {
          SwarmRunBenchmark(s, o, multirate ? "paper" : "none", n, span);
        });
      }
  }
  for (const char* ls : {"klu", "gmres"}) {
    IntegratorOptions cv = Options("cvode");
    cv.rtol = cv.atol = 1e-6;
    cv.linear_solver = ls;
    Register(fmt::format("BM_Swarm/cvode_{}/{}", ls, kVehicles),
             [cv](benchmark::State& s) { SwarmRunBenchmark(s, cv, "none"); });
  }
}

}  // namespace quadmr::bench
