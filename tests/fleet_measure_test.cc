// Issue 34 item 3, a first measurement (not a study; built with the tests, never run by
// ctest, since the test is DISABLED_): N = 1000, the
// step scenario over 5 s, active 0.01 / 0.1 / 1 (seed 1); batched rk4 (h = 0.1/k), the
// adaptive bs32 pair with one global step (mr-fleet, max_classes = 1) and mr-fleet
// (max_classes = 4), rtol 1e-1 .. 1e-4 with atol = 1e-3 rtol; e_pos = max over vehicles
// and the outputs every 0.1 s of |s_i - s_ref,i|_2 in metres, against scalar rk4 at
// h <= 5e-4 with its steps landing on every start time t_i (checked against h <= 1e-3).
// One run per point on a loaded machine: the RHS counts are exact, the wall times noisy.
// To run: FLEET_N=1000 build/tests/fleet_measure_test --gtest_also_run_disabled_tests
// (about 6 minutes here, 3 of them the references; far beyond the CI budget, hence
// disabled).
#include <gtest/gtest.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include "methods/batched_integrators.h"
#include "methods/mr_fleet.h"
#include "methods/rk4.h"
#include "models/swarm.h"
#include "step_reference.h"
namespace quadmr {
namespace {
Partition None(const Swarm& s) { return Partition{"none", s.dim(), ComponentSet{}}; }
using Traj = std::vector<Eigen::VectorXd>;
Traj Reference(const Swarm& s, const Eigen::VectorXd& y0, const std::vector<double>& outs, double h) {
  std::vector<std::pair<double,double>> br;  // (end of segment, start of next)
  for (double o : outs) br.push_back({o, o});
  for (int i : s.active_vehicles()) if (s.StartTime(i) > 0 && s.StartTime(i) < outs.back()) br.push_back({std::nextafter(s.StartTime(i), -1.0), s.StartTime(i)});
  std::sort(br.begin(), br.end());
  Traj r; Eigen::VectorXd y = y0; double t = 0; size_t k = 0;
  for (auto [b, next] : br) {
    if (b > t) { const double len = b - t, n = std::ceil(len / h); Rk4<kDynamic> rk(s, None(s), len / n); rk.Reset(t, y); if (!rk.AdvanceTo(b)) std::abort(); y = rk.y(); t = next; }
    while (k < outs.size() && outs[k] <= t + 1e-14) { r.push_back(y); ++k; }
  }
  return r;
}
double Err(const Swarm& s, const Traj& a, const Traj& b) {
  double e = 0; for (size_t k = 0; k < a.size(); ++k) for (int i = 0; i < s.vehicles(); ++i) e = std::max(e, (a[k].segment<3>(12*i) - b[k].segment<3>(12*i)).norm()); return e;
}
template <class I> std::pair<Traj, double> RunTimed(I& in, const Swarm& s, const std::vector<double>& outs) {
  const auto t0 = std::chrono::steady_clock::now();
  in.Reset(0.0, s.InitialState()); Traj r;
  for (double t : outs) { if (!in.AdvanceTo(t)) { std::printf("failed %s\n", in.status().reason.c_str()); break; } r.push_back(in.y()); }
  return {r, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}
TEST(FleetMeasure, DISABLED_CostToReachEpos1em3) {
  const int N = std::getenv("FLEET_N") ? std::atoi(std::getenv("FLEET_N")) : 1000;
  std::vector<double> outs; for (int k = 1; k <= 50; ++k) outs.push_back(0.1 * k);
  for (double active : {0.01, 0.1, 1.0}) {
    SwarmParams p{N, 2, 0.2, 2.0}; p.active = active; p.seed = 1; p.span = 5.0;
    const Swarm s(Airframe{}, CascadeGains{}, testing::StepReference(), p);
    const auto t0 = std::chrono::steady_clock::now();
    const Traj ref = Reference(s, s.InitialState(), outs, 5e-4);
    const Traj ref2 = Reference(s, s.InitialState(), outs, 1e-3);
    std::printf("N %d active %.2f: reference rk4 h 5e-4 (%.1f s), vs h 1e-3: %.2g m\n", N, active,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), Err(s, ref, ref2));
    const double vehicle_steps_norm = 1.0 * N;
    for (int k : {2, 4, 8, 16, 32}) {
      BatchedFixedStep rk(s, s, None(s), BatchedScheme::kRk4, 0.1 / k);
      auto [r, wall] = RunTimed(rk, s, outs);
      std::printf("  rk4 h %.4g: e_pos %.3g m, vehicle-RHS %.4g, wall %.3f s\n", 0.1 / k, Err(s, r, ref),
                  rk.stats().full_rhs_equivalents(s.dim()) * N, wall);
    }
    for (int kc : {1, 4}) for (double rtol : {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4}) {
      MrFleetOptions o; o.rtol = rtol; o.atol = 1e-3 * rtol; o.max_classes = kc;
      MrFleet m(s, s, None(s), o);
      auto [r, wall] = RunTimed(m, s, outs);
      const RunStats& st = m.stats();
      std::printf("  %s rtol %.0e: e_pos %.3g m, vehicle-RHS %.4g, wall %.3f s, macro %lld rej %lld, hist", kc == 1 ? "global-bs32" : "mr-fleet", rtol,
                  Err(s, r, ref), static_cast<double>(st.rhs_components()) / 12, wall, (long long)st.steps_slow, (long long)st.steps_slow_rejected);
      for (auto c : st.class_histogram) std::printf(" %lld", (long long)c);
      std::printf("\n");
    }
    (void)vehicle_steps_norm;
  }
}
}  // namespace
}  // namespace quadmr
