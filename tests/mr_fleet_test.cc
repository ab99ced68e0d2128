// mr-fleet (methods/mr_fleet.h) on the fleet of SPEC 1.8: with one class it is the
// single-rate adaptive pair with one global step (written here again on the scalar RHS)
// to 1e-12; its convergence order with the classes fixed (all in class 0, and the active
// vehicles in class 2) against rk4 at a small step; with several classes chosen from the
// estimates the position error stays proportional to rtol, the per-vehicle step counts
// add up with the class histogram, and the active vehicles take more steps; the registry
// entry and its one-line refusals.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "core/errors.h"
#include "methods/integrator_registry.h"
#include "methods/mr_fleet.h"
#include "methods/rk4.h"
#include "models/swarm.h"
#include "step_reference.h"

namespace quadmr {
namespace {

Swarm Fleet(int n, double active, double span, int seed = 1) {
  SwarmParams p{n, 2, 0.2, 2.0};
  p.active = active;
  p.seed = seed;
  p.t0 = 0.0;
  p.span = span;
  return Swarm(Airframe{}, CascadeGains{}, testing::StepReference(), p);
}

// AStartTimeDoesNotCollapseTheFleetWideMacroStep: measured 38 macro steps, none
// rejected, e_pos 5.8e-5 m at rtol 1e-3 (2026-12-24); the adaptive pair with one global
// step on the same fleet (no jump handling) takes the count printed beside it.
constexpr std::int64_t kMacroStepsBound = 50, kRejectedBound = 5;
constexpr double kErrorBound = 5e-4;

Partition None(const Swarm& s) { return Partition{"none", s.dim(), ComponentSet{}}; }

// The pair with one global step on the batched RHS (the swarm's vector kernel over every
// vehicle, block layout), with mr-fleet's norm (max over vehicles of each vehicle's
// WRMS), controller and output clipping (mr_fleet.h), written out here again; it lands
// on the active vehicles' start times as on stop times (to the double below t_i, on from
// t_i without FSAL).
struct GlobalPair {
  const Swarm& s;
  InnerRkTable tb;
  double rtol, atol;
  int steps = 0;
  std::vector<double> stops = {};  // the start times, sorted

  std::vector<Eigen::VectorXd> Run(double t, const Eigen::VectorXd& y_flat, const std::vector<double>& outs) {
    const int p = tb.embedding_order + 1, n = s.vehicle_dim(), N = s.vehicles(), st = tb.stages, W = s.lanes();
    const std::size_t size = s.batch_size();
    auto eval = s.MakeBatchedEvaluator(0);
    std::vector<std::vector<double>> k(static_cast<size_t>(st), std::vector<double>(size, 0.0));
    std::vector<double> y(size), z(size), y1(size);
    s.ToBlocks(y_flat.data(), y.data());
    const auto f = [&](double tt, const std::vector<double>& yy, std::vector<double>& out) {
      eval->Evaluate(tt, yy.data(), AllComponents(n), out.data());
    };
    const auto index = [&](int i, int c) { return static_cast<size_t>((i / W * n + c) * W + i % W); };
    double H = 0.1 * std::pow(rtol, 1.0 / p);
    bool k0 = false;
    std::vector<Eigen::VectorXd> result;
    for (double tout : outs) {
      while (t < tout) {
        double stop = tout, land = tout;
        const auto next = std::upper_bound(stops.begin(), stops.end(), t);
        const bool landing = next != stops.end() && *next <= tout;
        if (landing) {
          land = *next;
          stop = std::nextafter(land, -INFINITY);
        }
        double h = H;
        bool clipped = false;
        if (t + h >= stop || stop - (t + h) < 1e-10 * h) {
          h = stop - t;
          clipped = true;
        }
        bool after_reject = false;
        double h_next = h;
        for (;;) {
          if (!k0) {
            f(t, y, k[0]);
            k0 = true;
          }
          for (int j = 1; j < st; ++j) {
            z = y;
            for (int l = 0; l < j; ++l) {
              const double a = h * tb.A[static_cast<size_t>(j)][static_cast<size_t>(l)];
              if (a == 0.0) continue;
              for (size_t q = 0; q < size; ++q) z[q] += a * k[static_cast<size_t>(l)][q];
            }
            f(t + tb.c[static_cast<size_t>(j)] * h, z, k[static_cast<size_t>(j)]);
          }
          y1 = z;  // bs32 and dp54 are FSAL
          double worst = 0.0;
          for (int i = 0; i < N; ++i) {
            double acc = 0.0;
            for (int c = 0; c < n; ++c) {
              const size_t q = index(i, c);
              double e = 0.0;
              for (int j = 0; j < st; ++j)
                e += (tb.b[static_cast<size_t>(j)] - tb.bhat[static_cast<size_t>(j)]) * k[static_cast<size_t>(j)][q];
              e *= h;
              const double w = atol + rtol * std::max(std::abs(y[q]), std::abs(y1[q]));
              acc += (e / w) * (e / w);
            }
            worst = std::max(worst, std::sqrt(acc / n));
          }
          if (worst <= 1.0) {
            const double fac = worst > 0 ? 0.9 * std::pow(worst, -1.0 / p) : 5.0;
            h_next = h * std::clamp(fac, 0.2, after_reject ? 1.0 : 5.0);
            break;
          }
          h = h * std::clamp(0.9 * std::pow(worst, -1.0 / p), 0.2, 1.0);
          clipped = false;
          after_reject = true;
        }
        std::swap(k[0], k[static_cast<size_t>(st - 1)]);
        if (clipped && landing) k0 = false;  // f jumps at t_i
        y = y1;
        t = clipped ? land : t + h;
        H = clipped ? std::max(h_next, H) : h_next;
        ++steps;
      }
      Eigen::VectorXd out(s.dim());
      s.FromBlocks(y.data(), out.data());
      result.push_back(out);
    }
    return result;
  }
};

double MaxRel(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]) / std::max(1.0, std::abs(b[i])));
  return m;
}

// Max over vehicles and outputs of |s_i - s_ref,i|_2.
double PositionError(const Swarm& s, const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  double e = 0.0;
  for (size_t k = 0; k < a.size(); ++k)
    for (int i = 0; i < s.vehicles(); ++i) {
      const Eigen::Index o = s.vehicle_dim() * i;
      e = std::max(e, (a[k].segment<3>(o) - b[k].segment<3>(o)).norm());
    }
  return e;
}

// m from (t0, y0) through the outputs: the state at each.
std::vector<Eigen::VectorXd> Advance(MrFleet& m, double t0, const Eigen::VectorXd& y0,
                                     const std::vector<double>& outs) {
  m.Reset(t0, y0);
  std::vector<Eigen::VectorXd> r;
  for (double t : outs) {
    EXPECT_TRUE(m.AdvanceTo(t)) << m.status().reason;
    r.push_back(m.y());
  }
  return r;
}

std::vector<Eigen::VectorXd> RunFleet(const Swarm& s, const MrFleetOptions& o, double t0,
                                      const Eigen::VectorXd& y0, const std::vector<double>& outs,
                                      RunStats* stats = nullptr, std::int64_t* steps_alone = nullptr) {
  MrFleet m(s, s, None(s), o);
  const std::vector<Eigen::VectorXd> r = Advance(m, t0, y0, outs);
  if (stats) *stats = m.stats();
  if (steps_alone) *steps_alone = m.item_steps_alone();
  return r;
}

// rk4 at steps <= h that land on every start time t_i (where an active vehicle's set
// point jumps) and every output: the reference, none of the competitors.
std::vector<Eigen::VectorXd> Reference(const Swarm& s, double t0, const Eigen::VectorXd& y0,
                                       const std::vector<double>& outs, double h) {
  // A segment ending at a jump ends 1e-12 before it: rk4's last stage there must see the
  // set point before the jump (the reference is c_i(t) for t >= t_i), and Rk4's own
  // t + n h can round one ulp up onto the jump (then first order in h).
  // and the next one starts at the jump (the one ulp skipped changes nothing).
  std::vector<double> breaks = outs;
  for (int i : s.active_vehicles())
    if (s.StartTime(i) > t0 && s.StartTime(i) < outs.back())
      breaks.push_back(s.StartTime(i) - 1e-12);
  std::sort(breaks.begin(), breaks.end());
  const auto after_jump = [&](double b) {
    for (int i : s.active_vehicles())
      if (b == s.StartTime(i) - 1e-12) return s.StartTime(i);
    return b;
  };
  std::vector<Eigen::VectorXd> r;
  Eigen::VectorXd y = y0;
  double t = t0;
  size_t next_out = 0;
  for (double b : breaks) {
    if (b > t) {
      const double len = b - t;
      const double steps = std::ceil(len / h);
      Rk4<kDynamic> rk(s, None(s), len / steps);
      rk.Reset(t, y);
      EXPECT_TRUE(rk.AdvanceTo(b));
      y = rk.y();
      t = after_jump(b);
    }
    while (next_out < outs.size() && outs[next_out] <= t + 1e-14) {
      r.push_back(y);
      ++next_out;
    }
  }
  return r;
}

TEST(MrFleet, WithOneClassItIsTheGlobalAdaptivePairTo1e12) {
  const Swarm s = Fleet(6, 0.5, 2.0);
  const std::vector<double> outs = {0.5, 1.0, 1.5, 2.0};
  for (const char* table : {"bs32", "dp54"}) {
    MrFleetOptions o;
    o.table = table;
    o.max_classes = 1;
    o.rtol = 1e-6;
    o.atol = 1e-9;
    RunStats stats;
    const auto fleet = RunFleet(s, o, 0.0, s.InitialState(), outs, &stats);
    GlobalPair g{s, *FindInnerRkTable(table), o.rtol, o.atol};
    for (int i : s.active_vehicles()) g.stops.push_back(s.StartTime(i));
    std::sort(g.stops.begin(), g.stops.end());
    const auto global = g.Run(0.0, s.InitialState(), outs);
    for (size_t k = 0; k < outs.size(); ++k) EXPECT_LT(MaxRel(fleet[k], global[k]), 1e-12) << table << " t = " << outs[k];
    EXPECT_EQ(stats.steps_slow, g.steps) << table;
    EXPECT_GT(stats.steps_slow, 10) << table;
    EXPECT_EQ(stats.class_histogram.size(), 1u);
    EXPECT_EQ(stats.class_histogram[0], stats.steps_slow * 6);
    for (auto c : stats.item_steps) EXPECT_EQ(c, stats.steps_slow);
  }
}

// Fixed H with every vehicle in class 0 (the step control off, mr_fleet.h) is the pair's
// fixed-step Runge-Kutta method on the whole fleet: the same values as SUNDIALS' ERKStep
// at h = H with the same table (scalar path; the batched RHS differs by rounding only),
// to 1e-12 relative, for dp54 and bs32 (issue 34: fixed classes against a single-rate run).
TEST(MrFleet, FixedClassZeroEqualsSundialsErkStepAtTheSameStepTo1e12) {
  const Swarm s = Fleet(6, 0.5, 1.0);
  const std::vector<double> outs = {0.5, 1.0};
  for (const auto& [table, sundials] : {std::pair<const char*, const char*>{"dp54", "ARKODE_DORMAND_PRINCE_7_4_5"},
                                        {"bs32", "ARKODE_BOGACKI_SHAMPINE_4_2_3"}}) {
    MrFleetOptions o;
    o.table = table;
    o.max_classes = 3;
    o.fixed_H = 0.01;  // fixed_classes empty: every vehicle in class 0
    RunStats st;
    const auto fleet = RunFleet(s, o, 0.0, s.InitialState(), outs, &st);
    EXPECT_EQ(st.steps_slow, 100) << table;
    IntegratorOptions e;
    e.name = "arkode-erk";
    e.table = sundials;
    e.h = 0.01;
    auto erk = MakeIntegrator<kDynamic>(e, s, None(s));
    erk->Reset(0.0, s.InitialState());
    for (size_t k = 0; k < outs.size(); ++k) {
      ASSERT_TRUE(erk->AdvanceTo(outs[k])) << table;
      EXPECT_LT(MaxRel(fleet[k], erk->y()), 1e-12) << table << " t = " << outs[k];
    }
  }
}

// Fixed H, classes fixed: all in class 0 is bs32 (order 3); the active vehicles in class
// 2 (steps H/4, their neighbours from Hermite cubics) keeps order 3 (mr_fleet.h).  From
// t = 1, after every start time (t_i <= T/2 = 1), from a perturbed state so every
// vehicle moves.
TEST(MrFleet, ConvergenceOrderWithFixedClasses) {
  const Swarm s = Fleet(8, 0.25, 2.0, 3);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Eigen::VectorXd y0 = s.InitialState();
  for (Eigen::Index i = 0; i < y0.size(); ++i) y0[i] += u(rng);
  const std::vector<double> outs = {1.4, 1.8};
  const auto ref = Reference(s, 1.0, y0, outs, 1e-3);
  std::vector<int> classes(8, 0);
  for (int i : s.active_vehicles()) classes[static_cast<size_t>(i)] = 2;
  for (bool refined : {false, true}) {
    std::vector<double> err;
    for (double H : {0.05, 0.025, 0.0125}) {
      MrFleetOptions o;
      o.max_classes = 3;
      o.fixed_H = H;
      if (refined) o.fixed_classes = classes;
      RunStats st;
      err.push_back(PositionError(s, RunFleet(s, o, 1.0, y0, outs, &st), ref));
      if (refined) {
        EXPECT_EQ(st.class_histogram[2], 2 * st.steps_slow);
        EXPECT_EQ(st.steps_fast, 4 * st.steps_slow);
      }
    }
    const double order = std::log2(err[1] / err[2]);
    std::printf("fixed classes (%s): e_pos %.3g %.3g %.3g, order %.2f %.2f\n", refined ? "active in class 2" : "all class 0",
                err[0], err[1], err[2], std::log2(err[0] / err[1]), order);
    EXPECT_NEAR(order, 3.0, 0.35) << (refined ? "refined" : "class 0");
  }
}

// Classes chosen from the estimates: the error at rtol stays proportional to rtol (e/rtol
// within a factor 10 over two decades), several classes are used, the step counts add
// up and the active vehicles take more steps than the calm ones.
TEST(MrFleet, WithSeveralClassesTheErrorStaysProportionalToRtol) {
  const Swarm s = Fleet(16, 0.25, 3.0, 2);
  std::vector<double> outs;
  for (int k = 1; k <= 12; ++k) outs.push_back(0.25 * k);
  const auto ref = Reference(s, 0.0, s.InitialState(), outs, 1e-3);
  std::vector<double> ratio;
  for (double rtol : {1e-4, 1e-5, 1e-6}) {
    MrFleetOptions o;
    o.rtol = rtol;
    o.atol = 1e-3 * rtol;
    o.max_classes = 4;
    RunStats st;
    std::int64_t alone = 0;
    const double e = PositionError(s, RunFleet(s, o, 0.0, s.InitialState(), outs, &st, &alone), ref);
    ratio.push_back(e / rtol);
    std::int64_t refined = 0, from_hist = alone, from_items = 0;
    for (size_t k = 0; k < st.class_histogram.size(); ++k) {
      if (k > 0) refined += st.class_histogram[k];
      from_hist += st.class_histogram[k] << k;
    }
    for (auto c : st.item_steps) from_items += c;
    EXPECT_EQ(from_hist, from_items);
    EXPECT_GT(refined, 0) << "rtol " << rtol;
    double active_steps = 0, calm_steps = 0;
    std::vector<bool> act(16, false);
    for (int i : s.active_vehicles()) act[static_cast<size_t>(i)] = true;
    for (int i = 0; i < 16; ++i) (act[static_cast<size_t>(i)] ? active_steps : calm_steps) += static_cast<double>(st.item_steps[static_cast<size_t>(i)]);
    active_steps /= 4;
    calm_steps /= 12;
    EXPECT_GT(active_steps, calm_steps);
    std::printf("rtol %.0e: e_pos %.3g (%.3g rtol), macro steps %lld (rejected %lld), steps per active vehicle %.0f, per calm %.0f, histogram",
                rtol, e, e / rtol, static_cast<long long>(st.steps_slow), static_cast<long long>(st.steps_slow_rejected),
                active_steps, calm_steps);
    for (auto c : st.class_histogram) std::printf(" %lld", static_cast<long long>(c));
    std::printf("\n");
  }
  const auto [lo, hi] = std::minmax_element(ratio.begin(), ratio.end());
  EXPECT_LT(*hi / *lo, 10.0);
}

// Issue 34: a start time t_i (the active vehicle's set point steps there) inside a macro
// step must not collapse the fleet-wide macro step.  64 vehicles, one active, over 2 s:
// the vehicle goes alone across its jump (mr_fleet.h, 5.), the calm vehicles' macro
// steps stay few, and the error stays at the tolerance's scale.
TEST(MrFleet, AStartTimeDoesNotCollapseTheFleetWideMacroStep) {
  const Swarm s = Fleet(64, 1.0 / 64, 2.0);
  ASSERT_EQ(s.active_vehicles().size(), 1u);
  const int active = s.active_vehicles().front();
  const double ti = s.StartTime(active);
  ASSERT_GT(ti, 0.0);
  ASSERT_LT(ti, 1.0);
  const std::vector<double> outs = {0.5, 1.0, 1.5, 2.0};
  const auto ref = Reference(s, 0.0, s.InitialState(), outs, 1e-3);
  MrFleetOptions o;
  o.rtol = 1e-3;
  o.atol = 1e-6;
  o.max_classes = 4;
  MrFleet m(s, s, None(s), o);
  const std::vector<Eigen::VectorXd> run = Advance(m, 0.0, s.InitialState(), outs);
  ASSERT_TRUE(m.status().ok);
  const RunStats& st = m.stats();
  const double e = PositionError(s, run, ref);
  std::int64_t calm_max = 0;
  for (int i = 0; i < 64; ++i)
    if (i != active) calm_max = std::max(calm_max, st.item_steps[static_cast<size_t>(i)]);
  std::printf("one start time (t_i = %.4f): e_pos %.3g, macro steps %lld (rejected %lld), alone %lld (%lld steps), "
              "active vehicle %lld steps, calm at most %lld, histogram",
              ti, e, static_cast<long long>(st.steps_slow), static_cast<long long>(st.steps_slow_rejected),
              static_cast<long long>(m.items_alone()), static_cast<long long>(m.item_steps_alone()),
              static_cast<long long>(st.item_steps[static_cast<size_t>(active)]), static_cast<long long>(calm_max));
  for (auto c : st.class_histogram) std::printf(" %lld", static_cast<long long>(c));
  std::printf("\n");
  EXPECT_GE(m.items_alone(), 1);
  std::int64_t from_hist = m.item_steps_alone(), from_items = 0;
  for (size_t k = 0; k < st.class_histogram.size(); ++k) from_hist += st.class_histogram[k] << k;
  for (auto c : st.item_steps) from_items += c;
  EXPECT_EQ(from_hist, from_items);
  EXPECT_EQ(static_cast<std::int64_t>(64) * st.steps_slow,
            m.items_alone() + std::accumulate(st.class_histogram.begin(), st.class_histogram.end(), std::int64_t{0}));
  MrFleetOptions one = o;
  one.max_classes = 1;
  RunStats global;
  RunFleet(s, one, 0.0, s.InitialState(), outs, &global);
  std::printf("  the global pair (max_classes = 1): %lld steps (rejected %lld)\n",
              static_cast<long long>(global.steps_slow), static_cast<long long>(global.steps_slow_rejected));
  EXPECT_LE(st.steps_slow, kMacroStepsBound);
  EXPECT_LE(st.steps_slow_rejected, kRejectedBound);
  EXPECT_GT(st.item_steps[static_cast<size_t>(active)], calm_max);
  EXPECT_LT(e, kErrorBound);
}

// erk-global (max_classes = 1 under the step control) lands on the start times, as an
// adaptive integrator given them as stop times (mr_fleet.h): its accepted steps end at
// every t_i, no attempt steps across one (rejected across a start time: 0), and its
// error stays at the tolerance's scale against the reference that lands there too.
// 64 vehicles, 8 active (start times in (0, 1)), over 2 s, bs32 at rtol 1e-3.
TEST(MrFleet, ErkGlobalLandsOnEveryStartTime) {
  const Swarm s = Fleet(64, 0.125, 2.0);
  ASSERT_EQ(s.active_vehicles().size(), 8u);
  const std::vector<double> outs = {0.5, 1.0, 1.5, 2.0};
  MrFleetOptions o;
  o.rtol = 1e-3;
  o.atol = 1e-6;
  o.max_classes = 1;
  o.record_step_ends = true;
  MrFleet m(s, s, None(s), o);
  const std::vector<Eigen::VectorXd> run = Advance(m, 0.0, s.InitialState(), outs);
  ASSERT_TRUE(m.status().ok);
  const std::vector<double>& ends = m.step_ends();
  ASSERT_EQ(static_cast<std::int64_t>(ends.size()), m.stats().steps_slow);
  EXPECT_TRUE(std::is_sorted(ends.begin(), ends.end()));
  int landed = 0;
  for (int i : s.active_vehicles()) {
    const double ti = s.StartTime(i);
    if (!(ti > 0.0 && ti < outs.back())) continue;
    EXPECT_NE(std::find(ends.begin(), ends.end(), ti), ends.end()) << "no step ends at t_i = " << ti;
    ++landed;
  }
  EXPECT_EQ(landed, 8);
  for (double t : outs) EXPECT_NE(std::find(ends.begin(), ends.end(), t), ends.end()) << t;
  EXPECT_EQ(m.rejected_across_jumps(), 0);
  const double e = PositionError(s, run, Reference(s, 0.0, s.InitialState(), outs, 1e-3));
  std::printf("erk-global landing: %lld steps (rejected %lld, of them %lld from a start time), e_pos %.3g\n",
              static_cast<long long>(m.stats().steps_slow), static_cast<long long>(m.stats().steps_slow_rejected),
              static_cast<long long>(m.rejected_from_jumps()), e);
  EXPECT_LT(e, kErrorBound);
  // mr-fleet (several classes) does not land on them (its vehicles go alone across their
  // jumps): fewer macro steps for the fleet.
  o.max_classes = 4;
  MrFleet classes(s, s, None(s), o);
  classes.Reset(0.0, s.InitialState());
  ASSERT_TRUE(classes.AdvanceTo(2.0)) << classes.status().reason;
  EXPECT_LT(classes.stats().steps_slow, m.stats().steps_slow);
}

TEST(MrFleet, RegistryEntryAndOneLineRefusals) {
  const IntegratorInfo& info = FindIntegrator("mr-fleet");
  EXPECT_TRUE(info.traits.batched_items);
  EXPECT_TRUE(info.takes("max_classes"));
  const Swarm s = Fleet(4, 0.5, 1.0);
  IntegratorOptions o;
  o.name = "mr-fleet";
  o.max_classes = 3;
  o.table = "dp54";
  auto m = MakeIntegrator<kDynamic>(o, s, None(s));
  EXPECT_EQ(m->name(), "mr-fleet");
  m->Reset(0.0, s.InitialState());
  EXPECT_TRUE(m->AdvanceTo(0.5));
  EXPECT_EQ(m->stats().class_histogram.size(), 3u);
  auto expect_refusal = [&](IntegratorOptions bad, const char* field) {
    try {
      MakeIntegrator<kDynamic>(bad, s, None(s));
      ADD_FAILURE() << "accepted " << field;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(field), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  };
  IntegratorOptions bad = o;
  bad.max_classes = 0;
  expect_refusal(bad, "integrator.max_classes");
  bad = o;
  bad.table = "rk4";
  expect_refusal(bad, "integrator.table");
  bad = o;
  bad.rtol = -1;
  expect_refusal(bad, "integrator.rtol");
  // One vehicle alone: refused in one line saying why.
  const ClosedLoopQuadrotor quad(Airframe{}, CascadeGains{}, testing::StepReference());
  try {
    MakeIntegrator<12>(o, quad, Partition{"none", 12, ComponentSet{}});
    ADD_FAILURE() << "mr-fleet accepted a single quadrotor";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model = swarm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadmr
