// Issue 34 item 2, a short measurement (not a study; built with the tests, never run by
// ctest, since the test is DISABLED_): the fleet of SPEC 1.8 at N = FLEET_N (default
// 10^4), the step scenario over FLEET_T s (default 1, the study's span), active in
// FLEET_ACTIVE (default "0.01 0.1 1", seed 1); batched euler / heun (h = 0.01, 0.005,
// 0.0025, 0.002, 0.00125) and rk4 (h = 0.02 .. 0.0025), mr-fleet (bs32, max_classes 4) at rtol 1e-2,
// 3e-3, 1e-3, 3e-4, 1e-4 with atol = 1e-3 rtol (the study's), and with FLEET_GLOBAL=1
// also the adaptive pair with one global step (max_classes = 1).  e_pos_max = max over
// vehicles and the outputs every 0.1 s of |s_i - s_ref,i|_2 in metres against scalar
// rk4 at h <= 1e-3 with its steps landing on every start time t_i.  Cost: the process's
// CPU time (user + sys) of each run, FLEET_REPS (default 3) runs per point interleaved
// over the points, median and range.  At each target E in {1e-2, 1e-3, 1e-4} the
// cheapest point of each family reaching e_pos_max <= E (by median) and the factor best
// single-rate / mr-fleet with the range [min_sr / max_mr, max_sr / min_mr] over the runs.
// To run: build/tests/fleet_measure_test --gtest_also_run_disabled_tests
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <sstream>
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
  for (int i : s.active_vehicles()) if (s.StartTime(i) > 0 && s.StartTime(i) < outs.back()) br.push_back({s.StartTime(i) - 1e-12, s.StartTime(i)});  // not one ulp: Rk4's t + n h can round onto t_i
  std::sort(br.begin(), br.end());
  Traj r; Eigen::VectorXd y = y0; double t = 0; size_t k = 0;
  for (auto [b, next] : br) {
    if (b > t) { const double len = b - t, n = std::ceil(len / h); Rk4<kDynamic> rk(s, None(s), len / n); rk.Reset(t, y); if (!rk.AdvanceTo(b)) std::abort(); y = rk.y(); t = next; }
    while (k < outs.size() && outs[k] <= t + 1e-14) { r.push_back(y); ++k; }
  }
  return r;
}
double Err(const Swarm& s, const Traj& a, const Traj& b) {
  if (a.size() != b.size()) return INFINITY;
  double e = 0; for (size_t k = 0; k < a.size(); ++k) for (int i = 0; i < s.vehicles(); ++i) e = std::max(e, (a[k].segment<3>(12*i) - b[k].segment<3>(12*i)).norm()); return e;
}
double Cpu() { timespec ts{}; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec); }
struct Point {
  std::string family, label;
  std::unique_ptr<Integrator<kDynamic>> in;
  MrFleet* fleet = nullptr;
  std::vector<double> cpu;
  double e = INFINITY, vsteps = 0;
};
double VehicleSteps(const RunStats& st, int N) {
  if (st.item_steps.empty()) return static_cast<double>(N) * static_cast<double>(st.steps_fast);
  double v = 0; for (auto c : st.item_steps) v += static_cast<double>(c); return v;
}
TEST(FleetMeasure, DISABLED_CostToReachEpos) {
  const int N = std::getenv("FLEET_N") ? std::atoi(std::getenv("FLEET_N")) : 10000;
  const double T = std::getenv("FLEET_T") ? std::atof(std::getenv("FLEET_T")) : 1.0;
  const int reps = std::getenv("FLEET_REPS") ? std::atoi(std::getenv("FLEET_REPS")) : 3;
  const bool global = std::getenv("FLEET_GLOBAL") && std::atoi(std::getenv("FLEET_GLOBAL")) != 0;
  std::vector<double> actives;
  { std::istringstream in(std::getenv("FLEET_ACTIVE") ? std::getenv("FLEET_ACTIVE") : "0.01 0.1 1"); double a; while (in >> a) actives.push_back(a); }
  std::vector<double> outs; for (int k = 1; k <= static_cast<int>(std::lround(T / 0.1)); ++k) outs.push_back(0.1 * k);
  for (double active : actives) {
    SwarmParams p{N, 2, 0.2, 2.0}; p.active = active; p.seed = 1; p.t0 = 0.0; p.span = T;
    const Swarm s(Airframe{}, CascadeGains{}, testing::StepReference(), p);
    const double c0 = Cpu();
    const Traj ref = Reference(s, s.InitialState(), outs, 1e-3);
    std::printf("N %d active %.2f (%zu active vehicles), span %g s: reference (%.1f s CPU)\n", N, active,
                s.active_vehicles().size(), T, Cpu() - c0);
    std::vector<Point> pts;
    const std::pair<const char*, BatchedScheme> schemes[] = {{"euler", BatchedScheme::kEuler}, {"heun", BatchedScheme::kHeun}, {"rk4", BatchedScheme::kRk4}};
    for (const auto& [name, scheme] : schemes)
      for (double h : (scheme == BatchedScheme::kRk4 ? std::vector<double>{0.02, 0.01, 0.005, 0.0025}
                                                     : std::vector<double>{0.01, 0.005, 0.0025, 0.002, 0.00125})) {
        Point q; q.family = "single"; char b[64]; std::snprintf(b, sizeof b, "%s h %g", name, h); q.label = b;
        q.in = std::make_unique<BatchedFixedStep>(s, s, None(s), scheme, h); pts.push_back(std::move(q));
      }
    for (int kc : global ? std::vector<int>{1, 4} : std::vector<int>{4})
      for (double rtol : {1e-2, 3e-3, 1e-3, 3e-4, 1e-4}) {
        MrFleetOptions o; o.rtol = rtol; o.atol = 1e-3 * rtol; o.max_classes = kc;
        Point q; q.family = kc == 1 ? "single" : "mr-fleet"; char b[64]; std::snprintf(b, sizeof b, "%s rtol %g", kc == 1 ? "erk-global" : "mr-fleet", rtol); q.label = b;
        auto m = std::make_unique<MrFleet>(s, s, None(s), o); q.fleet = m.get(); q.in = std::move(m); pts.push_back(std::move(q));
      }
    for (int r = 0; r < reps; ++r)
      for (Point& q : pts) {
        const double t0 = Cpu();
        q.in->Reset(0.0, s.InitialState()); Traj y;
        for (double t : outs) { if (!q.in->AdvanceTo(t)) break; y.push_back(q.in->y()); }
        q.cpu.push_back(Cpu() - t0);
        if (r == 0) { q.e = Err(s, y, ref); q.vsteps = VehicleSteps(q.in->stats(), N); }
      }
    for (Point& q : pts) {
      std::sort(q.cpu.begin(), q.cpu.end());
      const RunStats& st = q.in->stats();
      std::printf("  %-22s e_pos_max %.3g m, CPU median %.3f s [%.3f, %.3f], vehicle-steps per vehicle %.1f, macro %lld rej %lld",
                  q.label.c_str(), q.e, q.cpu[q.cpu.size() / 2], q.cpu.front(), q.cpu.back(), q.vsteps / N,
                  static_cast<long long>(st.steps_slow > 0 ? st.steps_slow : st.steps_fast), static_cast<long long>(st.steps_slow_rejected));
      if (q.fleet) {
        std::printf(", alone %lld (steps %lld), hist", static_cast<long long>(q.fleet->items_alone()), static_cast<long long>(q.fleet->item_steps_alone()));
        for (auto c : st.class_histogram) std::printf(" %lld", static_cast<long long>(c));
      }
      std::printf("\n");
    }
    for (double E : {1e-2, 1e-3, 1e-4}) {
      const Point* best[2] = {nullptr, nullptr};
      for (const Point& q : pts) {
        if (!(q.e <= E)) continue;
        const int f = q.family == "mr-fleet";
        if (!best[f] || q.cpu[q.cpu.size() / 2] < best[f]->cpu[best[f]->cpu.size() / 2]) best[f] = &q;
      }
      if (!best[0] || !best[1]) { std::printf("  E %.0e: %s not reached\n", E, !best[0] ? "single-rate" : "mr-fleet"); continue; }
      const auto& a = best[0]->cpu; const auto& b = best[1]->cpu;
      std::printf("  E %.0e: best single-rate %s (%.3f s), mr-fleet %s (%.3f s): factor %.2f [%.2f, %.2f]\n", E,
                  best[0]->label.c_str(), a[a.size() / 2], best[1]->label.c_str(), b[b.size() / 2],
                  a[a.size() / 2] / b[b.size() / 2], a.front() / b.back(), a.back() / b.front());
    }
  }
}
}  // namespace
}  // namespace quadmr
namespace quadmr {
namespace {
// Issue 34 item 3: where does mr-fleet's e_pos_max stop falling with rtol at N = 10^4?
// The reference's own error (h 1e-3 against 5e-4, both landing on every t_i) and, at
// FLEET_RTOL (default 1e-4), the vehicle of the largest error: active or calm, its slot,
// its start time, the output time of its largest error.
// To run: build/tests/fleet_measure_test --gtest_also_run_disabled_tests --gtest_filter='*WhereIs*'
TEST(FleetMeasure, DISABLED_WhereIsTheLargestError) {
  const int N = std::getenv("FLEET_N") ? std::atoi(std::getenv("FLEET_N")) : 10000;
  const double rtol = std::getenv("FLEET_RTOL") ? std::atof(std::getenv("FLEET_RTOL")) : 1e-4;
  const double active = std::getenv("FLEET_ACTIVE") ? std::atof(std::getenv("FLEET_ACTIVE")) : 0.01;
  std::vector<double> outs; for (int k = 1; k <= 10; ++k) outs.push_back(0.1 * k);
  SwarmParams p{N, 2, 0.2, 2.0}; p.active = active; p.seed = 1; p.t0 = 0.0; p.span = 1.0;
  const Swarm s(Airframe{}, CascadeGains{}, testing::StepReference(), p);
  const Traj ref = Reference(s, s.InitialState(), outs, 1e-3);
  const Traj ref2 = Reference(s, s.InitialState(), outs, 5e-4);
  std::printf("N %d active %g: reference h 1e-3 against 5e-4: %.3g m\n", N, active, Err(s, ref, ref2));
  for (int kc : {4, 1}) {
    MrFleetOptions o; o.rtol = rtol; o.atol = 1e-3 * rtol; o.max_classes = kc;
    MrFleet m(s, s, None(s), o);
    m.Reset(0.0, s.InitialState()); Traj y;
    for (double t : outs) { ASSERT_TRUE(m.AdvanceTo(t)); y.push_back(m.y()); }
    double worst = 0; int wi = -1; size_t wk = 0;
    std::vector<double> per(static_cast<size_t>(N), 0.0);
    for (size_t k = 0; k < y.size(); ++k)
      for (int i = 0; i < N; ++i) {
        const double e = (y[k].segment<3>(12 * i) - ref2[k].segment<3>(12 * i)).norm();
        per[static_cast<size_t>(i)] = std::max(per[static_cast<size_t>(i)], e);
        if (e > worst) { worst = e; wi = i; wk = k; }
      }
    std::vector<double> sorted = per; std::sort(sorted.begin(), sorted.end());
    const bool is_active = std::binary_search(s.active_vehicles().begin(), s.active_vehicles().end(), wi);
    std::printf("  %s rtol %g: e_pos_max %.3g m at vehicle %d (%s, t_i %.4f, slot |o| %.1f m) at t = %.1f; "
                "2nd %.3g, 10th %.3g, median %.3g\n", kc == 1 ? "erk-global" : "mr-fleet", rtol, worst, wi,
                is_active ? "active" : "calm", s.StartTime(wi), ref2[0].segment<3>(12 * wi).norm(), outs[wk],
                sorted[sorted.size() - 2], sorted[sorted.size() - 10], sorted[sorted.size() / 2]);
    for (int q = s.Neighbours(wi).front(), c = 0; c < 1; ++c)
      std::printf("    its neighbour %d: %s, t_i %.4f, e %.3g\n", q,
                  std::binary_search(s.active_vehicles().begin(), s.active_vehicles().end(), q) ? "active" : "calm",
                  s.StartTime(q), per[static_cast<size_t>(q)]);
  }
}
}  // namespace
}  // namespace quadmr
namespace quadmr {
namespace {
// Issue 34 item 3: the batched paths' cost per vehicle-step at N = 10^5 against 10^4
// (flat cost).  In-process CPU time of the integration alone (the set-up and its page
// faults out: a process's CPU time at N = 10^5 was half set-up and its sys time varied
// 0.3 to 1 s), FLEET_REPS (default 5) runs interleaved over the cases, median and
// range; beside it the parts of one evaluation, timed the same way: the reference rows
// (BlockReferences: the neighbour sums over the precomputed list, the fleet's c_i(t)),
// the disturbance row and the whole Evaluate (those and the block kernel), per vehicle.
// Span: 100 steps of h = 0.02 at 10^4, 20 at 10^5 (10^6 and 2 10^6 vehicle-steps).
// To run: build/tests/fleet_measure_test --gtest_also_run_disabled_tests --gtest_filter='*FlatCost*'
TEST(FleetMeasure, DISABLED_FlatCostPerVehicleStep) {
  const int reps = std::getenv("FLEET_REPS") ? std::atoi(std::getenv("FLEET_REPS")) : 5;
  const double active = std::getenv("FLEET_ACTIVE") ? std::atof(std::getenv("FLEET_ACTIVE")) : 0.01;
  struct Case {
    int N;
    std::unique_ptr<Swarm> s;
    std::vector<std::pair<std::string, std::unique_ptr<BatchedFixedStep>>> lines;
    std::map<std::string, std::vector<double>> ns;
  };
  std::vector<Case> cases;
  for (int N : {10000, 100000}) {
    Case c;
    c.N = N;
    SwarmParams p{N, 2, 0.2, 2.0}; p.active = active; p.seed = 1; p.t0 = 0.0; p.span = 1.0;
    c.s = std::make_unique<Swarm>(Airframe{}, CascadeGains{}, testing::StepReference(), p);
    const std::pair<const char*, BatchedScheme> schemes[] = {{"euler", BatchedScheme::kEuler}, {"heun", BatchedScheme::kHeun}, {"rk4", BatchedScheme::kRk4}};
    for (const auto& [name, scheme] : schemes)
      c.lines.push_back({name, std::make_unique<BatchedFixedStep>(*c.s, *c.s, None(*c.s), scheme, 0.02)});
    cases.push_back(std::move(c));
  }
  for (int r = 0; r < reps; ++r)
    for (Case& c : cases) {
      const int steps = c.N == 10000 ? 100 : 20;
      const double vs = static_cast<double>(c.N) * steps;
      for (auto& [name, in] : c.lines) {
        in->Reset(0.0, c.s->InitialState());
        const double t0 = Cpu();
        if (!in->AdvanceTo(0.02 * steps)) std::abort();
        c.ns[name].push_back(1e9 * (Cpu() - t0) / vs);
      }
      // The parts of one evaluation (at t = 0.3: after some start times), 20 calls each.
      const Swarm& s = *c.s;
      std::vector<double> y(s.batch_size()), f(s.batch_size());
      const Eigen::VectorXd y0 = s.InitialState();
      s.ToBlocks(y0.data(), y.data());
      const std::size_t stride = static_cast<std::size_t>(s.batch_blocks()) * static_cast<std::size_t>(s.lanes());
      std::vector<double> rows(4 * stride), rel, drow(stride);
      const Reference::Value cv = s.reference().At(0.3);
      auto eval = s.MakeBatchedEvaluator(0);
      const auto per = [&](auto&& fn) {
        const double t0 = Cpu();
        for (int k = 0; k < 20; ++k) fn();
        return 1e9 * (Cpu() - t0) / (20.0 * c.N);
      };
      c.ns["part: references"].push_back(per([&] { s.BlockReferences(0.3, cv, y.data(), rows.data(), stride, rel); }));
      c.ns["part: disturbance"].push_back(per([&] { s.DisturbanceRow(0.3, nullptr, c.N, drow.data(), stride); }));
      c.ns["part: Evaluate"].push_back(per([&] { eval->Evaluate(0.3, y.data(), AllComponents(s.vehicle_dim()), f.data()); }));
    }
  std::map<std::string, double> median10k;
  for (Case& c : cases)
    for (auto& [name, v] : c.ns) {
      std::sort(v.begin(), v.end());
      const double med = v[v.size() / 2];
      if (c.N == 10000) median10k[name] = med;
      std::printf("N %6d %-18s CPU ns per vehicle-step (parts: per vehicle evaluation) median %.1f [%.1f, %.1f]%s\n", c.N,
                  name.c_str(), med, v.front(), v.back(),
                  c.N == 10000 ? "" : (" = " + std::to_string(std::lround(100 * (med / median10k[name] - 1))) + " % over 10^4").c_str());
    }
}
}  // namespace
}  // namespace quadmr
