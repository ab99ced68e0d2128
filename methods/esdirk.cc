#include "methods/esdirk.h"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <utility>
#include <vector>

#include "core/errors.h"

namespace quadmr {

namespace {

// The coupling is never used (no slow level); ERK22b has one forcing matrix, so the
// zero forcing the inner method adds costs one vector addition per stage.
constexpr const char* kUnusedCoupling = "ERK22b";

// rtol, atol and h shared by both: adaptive with tolerances, or fixed at h (no
// tolerances: nothing is controlled).
void ParseSteps(const IntegratorOptions& o, MriAdaptiveSettings& s) {
  s.single_rate = true;
  s.coupling = FindMriGarkCoupling(kUnusedCoupling);
  if (o.rtol && !(std::isfinite(*o.rtol) && *o.rtol > 0.0 && *o.rtol < 1.0))
    throw InputError(fmt::format("integrator.rtol: must be in (0, 1) (got {})", *o.rtol));
  if (o.atol) RequirePositive("integrator.atol", o.atol);
  if (o.h) {
    s.H = RequirePositive("integrator.h", o.h);
    s.m = 1;
    s.controller = MriController::kOff;
    if (o.rtol || o.atol)
      throw InputError(fmt::format(
          "integrator.{}: tolerances on a fixed-step run (h given: nothing is controlled; "
          "leave out h for the adaptive method)", o.rtol ? "rtol" : "atol"));
  }
  s.rtol = o.rtol.value_or(s.rtol);
  s.atol = o.atol.value_or(s.atol);
  // The whole state is the fast level, whose norms read fast_rtol: the one tolerance.
  s.fast_rtol = s.rtol;
  s.max_steps = o.max_steps;
}

const InnerRkTable& Table(const std::string& name, const std::vector<std::string>& valid) {
  for (const auto& v : valid)
    if (v == name) return *FindInnerRkTable(name);
  ThrowUnknownChoice("integrator.table", name, valid);
}

}  // namespace

MriAdaptiveSettings ParseEsdirk(const IntegratorOptions& o) {
  MriAdaptiveSettings s;
  ParseSteps(o, s);
  // The implicit halves of SUNDIALS' ARK pairs, also by the pair's or the table's name.
  std::string table = o.table.value_or("esdirk32");
  for (const auto& [alias, name] :
       {std::pair{"ARK324L2SA", "esdirk32"}, std::pair{"ARKODE_ARK324L2SA", "esdirk32"},
        std::pair{"ARKODE_ARK324L2SA_DIRK_4_2_3", "esdirk32"}, std::pair{"ARK436L2SA", "esdirk43"},
        std::pair{"ARKODE_ARK436L2SA", "esdirk43"},
        std::pair{"ARKODE_ARK436L2SA_DIRK_6_3_4", "esdirk43"}})
    if (table == alias) table = name;
  s.inner = &Table(table, {"esdirk32", "esdirk43"});
  if (o.linear_solver && *o.linear_solver != "dense")
    throw InputError(fmt::format(
        "integrator.linear_solver: esdirk solves its Newton systems with mri-adaptive's dense "
        "LU (got '{}'; valid: dense; for klu or gmres use cvode or arkode-imex)",
        *o.linear_solver));
  return s;
}

MriAdaptiveSettings ParseErkAdaptive(const IntegratorOptions& o) {
  MriAdaptiveSettings s;
  ParseSteps(o, s);
  // A table without an embedding (rk3, rk4) runs at a fixed step only.
  const std::string table = o.table.value_or("bs32");
  s.inner = &Table(table, o.h ? std::vector<std::string>{"bs32", "dp54", "rk3", "rk4"}
                              : std::vector<std::string>{"bs32", "dp54"});
  return s;
}

namespace {
Partition WholeStateFast(int dim) { return Partition{"whole-state", dim, ComponentSet::All(dim)}; }

// esdirk's Newton matrix is dense over the whole state: refused past mri-adaptive's bound
// with a message about esdirk (the inner method's would name its `inner` option).
template <int N>
const OdeSystem<N>& WithinDenseBound(const std::string& name, const OdeSystem<N>& system,
                                     const MriAdaptiveSettings& settings) {
  if (settings.inner->implicit && system.dim() > kMaxDirkFastStates)
    throw InputError(fmt::format("integrator.name: {0} keeps a dense {1} x {1} Newton matrix; at "
                                 "most {2} states (use cvode with linear_solver = klu)",
                                 name, system.dim(), kMaxDirkFastStates));
  return system;
}
}  // namespace

template <int N>
SameCodeSingleRate<N>::SameCodeSingleRate(std::string name, const OdeSystem<N>& system,
                                          const Partition& partition,
                                          const MriAdaptiveSettings& settings)
    : Integrator<N>(system, partition),
      name_(std::move(name)),
      settings_(settings),
      inner_(WithinDenseBound(name_, system, settings), WholeStateFast(system.dim()), settings) {
  // A full call evaluates every component (CountingRhs::Full; on an additive split both
  // groups count the whole state).
  const bool split = partition.is_additive_split();
  calls_per_full_slow_ = split ? partition.dim : partition.slow_count();
  calls_per_full_fast_ = split ? partition.dim : partition.fast_count();
}

template <int N>
void SameCodeSingleRate<N>::DoReset(double t0, const State& y0) {
  t0_ = t0;
  inner_.Reset(t0, y0);
}

template <int N>
bool SameCodeSingleRate<N>::DoAdvanceTo(double tout) {
  if (tout == this->t()) return true;
  if (settings_.m > 0) {
    // Fixed steps: outputs on the grid t0 + n h, as FixedStepIntegrator.
    const double steps = (tout - t0_) / settings_.H;
    if (std::abs(steps - std::round(steps)) > 1e-9 * std::max(1.0, std::abs(steps)))
      return this->Fail(this->t(), this->y(),
                        fmt::format("output time {} is not on the step grid (h = {})", tout,
                                    settings_.H));
  }
  const bool ok = inner_.AdvanceTo(tout);
  CopyStats();
  if (!ok) {
    const RunStatus& st = inner_.status();
    return this->Fail(st.t_fail, State(st.y_fail), st.reason);
  }
  this->set_point(inner_.t(), inner_.y());
  return true;
}

// The inner run's counters as a single-rate method's (methods/esdirk.h); wall time is
// the outer AdvanceTo's own.
template <int N>
void SameCodeSingleRate<N>::CopyStats() {
  const RunStats& in = inner_.stats();
  RunStats& out = this->mutable_stats();
  const double wall = out.wall_time_s;
  out = in;
  out.wall_time_s = wall;
  out.steps_slow = in.steps_fast;
  out.steps_slow_rejected = 0;
  out.rhs_calls_full = in.rhs_calls_fast + in.rhs_calls_slow;  // (no slow call is made)
  out.rhs_calls_slow = out.rhs_calls_fast = 0;
  out.rhs_components_slow = out.rhs_calls_full * calls_per_full_slow_;
  out.rhs_components_fast = out.rhs_calls_full * calls_per_full_fast_;
}

template class SameCodeSingleRate<2>;
template class SameCodeSingleRate<12>;
template class SameCodeSingleRate<16>;
template class SameCodeSingleRate<kDynamic>;

}  // namespace quadmr
