#include "methods/integrator_registry.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "methods/batched_integrators.h"
#include "methods/esdirk.h"
#include "methods/explicit_euler.h"
#include "methods/mr_fleet.h"
#include "methods/heun.h"
#include "methods/mri_adaptive.h"
#include "methods/multirate_euler.h"
#include "methods/rk4.h"
#include "methods/sundials/arkode_erk.h"
#include "methods/sundials/arkode_imex.h"
#include "methods/sundials/arkode_mri.h"
#include "methods/sundials/cvode.h"
#include "core/errors.h"

namespace quadmr {

std::vector<std::string> SetOptionKeys(const IntegratorOptions& o) {
  std::vector<std::string> keys;
  auto add = [&](const char* key, bool set) { if (set) keys.emplace_back(key); };
  add("h", o.h.has_value());
  add("H", o.H.has_value());
  add("m", o.m.has_value());
  add("rtol", o.rtol.has_value());
  add("atol", o.atol.has_value());
  add("fast_rtol", o.fast_rtol.has_value());
  add("table", o.table.has_value());
  add("coupling", o.coupling.has_value());
  add("inner_table", o.inner_table.has_value());
  add("linear_solver", o.linear_solver.has_value());
  add("method", o.method.has_value());
  add("fast_step", o.fast_step.has_value());
  add("inner", o.inner.has_value());
  add("controller", o.controller.has_value());
  add("path", o.path.has_value());
  add("max_classes", o.max_classes.has_value());
  add("slow_implicit", o.slow_implicit.has_value());
  return keys;
}

double RequirePositive(const std::string& field, std::optional<double> value,
                       std::optional<double> fallback) {
  if (!value) {
    if (fallback) return *fallback;
    throw InputError(field + ": required");
  }
  if (!std::isfinite(*value) || !(*value > 0.0))
    throw InputError(fmt::format("{}: must be finite and > 0 (got {})", field, *value));
  return *value;
}

int RequireFactor(const std::string& field, std::optional<int> value, int fallback) {
  const int m = value.value_or(fallback);
  if (m < 1) throw InputError(fmt::format("{}: multirate factor must be >= 1 (got {})", field, m));
  return m;
}

std::string ParseFastStep(const IntegratorOptions& o) {
  if (!o.fast_step) return "explicit";
  if (!FindIntegrator(o.name).takes("fast_step"))
    throw InputError(fmt::format(
        "integrator.fast_step: only the mr-euler family takes it (mr-euler-backward, "
        "mr-euler-forward, mr-euler-interp), not {}",
        o.name));
  if (*o.fast_step != "explicit" && *o.fast_step != "exponential")
    ThrowUnknownChoice("integrator.fast_step", *o.fast_step, {"explicit", "exponential"});
  return *o.fast_step;
}

std::string ParsePath(const IntegratorOptions& o) {
  if (!o.path) return "scalar";
  if (*o.path != "scalar" && *o.path != "batched")
    ThrowUnknownChoice("integrator.path", *o.path, {"scalar", "batched"});
  if (*o.path == "batched" && !FindIntegrator(o.name).takes("path"))
    throw InputError(fmt::format(
        "integrator.path: only euler, heun, rk4 and the mr-euler family have a batched path, "
        "not {}", o.name));
  return *o.path;
}

namespace {

template <int N>
using Factory = std::unique_ptr<Integrator<N>> (*)(const IntegratorOptions&,
                                                    const OdeSystem<N>&, const Partition&);

// One factory per dimension with integrators (kHasIntegrators), filled by the
// QUADMR_FACTORIES macro from one function template.
struct Entry {
  IntegratorInfo info;
  Factory<2> make2;
  Factory<12> make12;
  Factory<16> make16;
  Factory<kDynamic> make_dynamic;

  template <int N>
  Factory<N> factory() const {
    if constexpr (N == 2) return make2;
    else if constexpr (N == 12) return make12;
    else if constexpr (N == 16) return make16;
    else return make_dynamic;
  }
};

// A hand-written single-rate fixed-step method Method<N>(system, partition, h).
template <template <int> class Method, int N>
std::unique_ptr<Integrator<N>> MakeFixedStep(const IntegratorOptions& o, const OdeSystem<N>& s,
                                             const Partition& p) {
  return std::make_unique<Method<N>>(s, p, RequirePositive("integrator.h", o.h, 0.001));
}

template <int N, SlowCoupling C>
std::unique_ptr<Integrator<N>> MakeMultirateEuler(const IntegratorOptions& o,
                                                  const OdeSystem<N>& s, const Partition& p) {
  return std::make_unique<MultirateEuler<N>>(
      s, p, C, RequirePositive("integrator.H", o.H, 0.01), RequireFactor("integrator.m", o.m, 2),
      ParseFastStep(o) == "exponential" ? FastStep::kExponential : FastStep::kExplicit);
}

#define QUADMR_FACTORIES(...) \
  &__VA_ARGS__<2>, &__VA_ARGS__<12>, &__VA_ARGS__<16>, &__VA_ARGS__<kDynamic>
#define QUADMR_FIXED_STEP(Method)                                                   \
  &MakeFixedStep<Method, 2>, &MakeFixedStep<Method, 12>, &MakeFixedStep<Method, 16>, \
      &MakeFixedStep<Method, kDynamic>
#define QUADMR_MULTIRATE_EULER(C)                                                      \
  &MakeMultirateEuler<2, SlowCoupling::C>, &MakeMultirateEuler<12, SlowCoupling::C>, \
      &MakeMultirateEuler<16, SlowCoupling::C>, &MakeMultirateEuler<kDynamic, SlowCoupling::C>

// --- mr-fleet (SPEC 2, issue 34): the swarm's batched items only.
template <int N>
std::unique_ptr<Integrator<N>> MakeMrFleet(const IntegratorOptions& o, const OdeSystem<N>& s,
                                           const Partition& p) {
  const BatchedSystem* batch = nullptr;
  if constexpr (N == kDynamic) batch = dynamic_cast<const BatchedSystem*>(&s);
  if (batch == nullptr || batch->item_coupling() == nullptr)
    throw InputError("integrator.name: mr-fleet needs a fleet of coupled vehicles on the batched "
                     "path (model = swarm): it steps each vehicle at its own rate; this model "
                     "is one system");
  if constexpr (N == kDynamic) {
    MrFleetOptions m;
    if (o.table) m.table = *o.table;
    m.rtol = RequirePositive("integrator.rtol", o.rtol, m.rtol);
    m.atol = RequirePositive("integrator.atol", o.atol, m.atol);
    m.max_classes = o.max_classes.value_or(m.max_classes);
    return std::make_unique<MrFleet>(s, *batch, p, m);
  }
  return nullptr;
}

constexpr IntegratorTraits kMultirateEulerTraits{
    .order = 1, .fixed_step = true, .multirate = true, .hand_written = true};

const std::vector<Entry>& Entries() {
  // Sorted by name.  A new integrator is one entry here.
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e = {
        {{"arkode-erk",
          "SUNDIALS ARKODE ERKStep: explicit Runge-Kutta by table name (SUNDIALS' ERK "
          "tables, rk3, rk4); fixed step when h is given, else adaptive with rtol/atol",
          {"table", "h", "rtol", "atol"},
          "adaptive: table = ARKODE_DORMAND_PRINCE_7_4_5, rtol = 1e-6, atol = 1e-10; "
          "fixed (h given): table = rk4",
          {.order = 4, .fixed_step = true, .adaptive = true}},
         QUADMR_FACTORIES(sunwrap::MakeArkodeErk)},
        {{"arkode-imex",
          "SUNDIALS ARKODE ARKStep: additive Runge-Kutta pair by name (ARK324L2SA, "
          "ARK436L2SA, ARK437L2SA, ARK548L2SA, ARK548L2SAb), the partition's fast group (or "
          "the model's IMEX split) implicit with Newton on its rows of the analytic "
          "Jacobian, the rest explicit; fixed step when h is given, else adaptive",
          {"table", "h", "rtol", "atol", "linear_solver"},
          "table = ARK324L2SA, linear_solver = dense; adaptive: rtol = 1e-6, atol = 1e-10; "
          "fixed (h given): Newton rtol = max(h^q, 1e-10), atol = 1e-11 (q >= 4: max(h^q, "
          "1e-14), 1e-14)",
          {.order = 3, .fixed_step = true, .adaptive = true, .implicit = true,
           .additive_split = true, .additive = true}},
         QUADMR_FACTORIES(sunwrap::MakeArkodeImex)},
        {{"arkode-mri",
          "SUNDIALS ARKODE MRIStep: multirate infinitesimal coupling (explicit, implicit or "
          "IMEX) at fixed slow step H, ARKStep inner stepper at h = H/m on the partition's "
          "additive split, explicit or (a DIRK inner_table) implicit with Newton on the fast "
          "Jacobian",
          {"coupling", "H", "m", "inner_table", "rtol", "atol", "linear_solver"},
          "coupling = MIS_KW3, H required, m = 4, inner_table = rk3 (order <= 3) or rk4 "
          "(order 4); implicit/IMEX coupling or DIRK inner table: linear_solver = dense, "
          "Newton rtol = max(H^q, 1e-10), atol = 1e-11 (q >= 4: max(H^q, 1e-14), 1e-14; q "
          "the coupling's or the inner table's order)",
          {.order = 3, .fixed_step = true, .multirate = true, .implicit = true,
           .additive_split = true}},
         QUADMR_FACTORIES(sunwrap::MakeArkodeMri)},
        {{"cvode",
          "SUNDIALS CVODE: BDF or Adams, variable order and step, Newton with the analytic "
          "Jacobian; the high-accuracy reference",
          {"method", "rtol", "atol", "linear_solver"},
          "method = BDF, rtol = 1e-12, atol = 1e-12, linear_solver = dense",
          {.order = 0, .adaptive = true, .implicit = true}},
         QUADMR_FACTORIES(sunwrap::MakeCvode)},
        {{"erk-adaptive",
          "hand-written adaptive explicit Runge-Kutta on the whole state: mri-adaptive's inner "
          "embedded pair (bs32, dp54) and I controller with rtol/atol, the same code; the "
          "same-code single-rate baseline of mri-adaptive (inner = erk); fixed step when h is given",
          {"table", "rtol", "atol", "h"},
          "table = bs32 (or dp54; with h also rk3, rk4), rtol = 1e-6, atol = 1e-10",
          {.order = 3, .fixed_step = true, .adaptive = true, .hand_written = true}},
         QUADMR_FACTORIES(MakeErkAdaptive)},
        {{"esdirk",
          "hand-written adaptive ESDIRK on the whole state: mri-adaptive's inner dirk method "
          "(the implicit tables of ARK324L2SA, ARK436L2SA; Newton on the analytic Jacobian with "
          "its reuse, dense LU, I controller), the same code; the same-code single-rate "
          "baseline of mri-adaptive (inner = dirk); fixed step when h is given",
          {"table", "rtol", "atol", "h", "linear_solver"},
          "table = esdirk32 (or esdirk43; also by SUNDIALS' names ARK324L2SA, ARK436L2SA), "
          "rtol = 1e-6, atol = 1e-10, linear_solver = dense (the only one); h given: Newton "
          "rtol = 1e-10, atol = 1e-12, 10 iterations",
          {.order = 3, .fixed_step = true, .adaptive = true, .implicit = true,
           .hand_written = true}},
         QUADMR_FACTORIES(MakeEsdirk)},
        {{"euler", "explicit Euler, order 1, fixed step", {"h", "path"},
          "h = 0.001, path = scalar (or batched: the swarm's vector path)",
          {.order = 1, .fixed_step = true, .hand_written = true}},
         QUADMR_FIXED_STEP(ExplicitEuler)},
        {{"heun", "Heun's method (explicit trapezoidal rule), order 2, fixed step", {"h", "path"},
          "h = 0.001, path = scalar (or batched: the swarm's vector path)", {.order = 2, .fixed_step = true, .hand_written = true}},
         QUADMR_FIXED_STEP(Heun)},
        {{"mr-euler-backward",
          "multirate explicit Euler, slow value held at t_n (SPEC 2)", {"H", "m", "fast_step", "path"},
          "H = 0.01, m = 2, fast_step = explicit (or exponential: phi1 of the fast Jacobian block), "
          "path = scalar (or batched: the swarm's vector path, explicit fast steps)",
          kMultirateEulerTraits},
         QUADMR_MULTIRATE_EULER(kBackward)},
        {{"mr-euler-forward",
          "multirate explicit Euler, slow value already advanced to t_n + H",
          {"H", "m", "fast_step", "path"},
          "H = 0.01, m = 2, fast_step = explicit (or exponential: phi1 of the fast Jacobian block), "
          "path = scalar (or batched: the swarm's vector path, explicit fast steps)",
          kMultirateEulerTraits},
         QUADMR_MULTIRATE_EULER(kForward)},
        {{"mr-euler-interp",
          "multirate explicit Euler, slow value linearly interpolated", {"H", "m", "fast_step", "path"},
          "H = 0.01, m = 2, fast_step = explicit (or exponential: phi1 of the fast Jacobian block), "
          "path = scalar (or batched: the swarm's vector path, explicit fast steps)",
          kMultirateEulerTraits},
         QUADMR_MULTIRATE_EULER(kInterp)},
        {{"mri-adaptive",
          "hand-written explicit MRI-GARK (ERK22b, ERK33a, ERK45a as published with SUNDIALS "
          "7.2), MERK (MERK21, MERK32, MERK43, MERK54) and MRI-SR (IMEX_MRI_SR21, "
          "IMEX_MRI_SR32, IMEX_MRI_SR43: explicit form, or with slow_implicit = split / all the "
          "slow implicit part solved by Newton on its Jacobian) "
          "with the embedded slow error estimate, run as SUNDIALS 7.3+ MRIStep runs it: "
          "slow step by the decoupled I controller (or htol: MRIHTol of 7.5.0) from rtol/atol, "
          "fast group by SUNDIALS' default ERK pair of the coupling's order with its ERKStep "
          "controller (inner = erk) or, for a stiff fast group, an L-stable ESDIRK pair with "
          "Newton on the fast block of the analytic Jacobian (inner = dirk, dense), or m fixed "
          "inner steps H/m; a failed inner solve cuts H by 4 and retries (up to 10 times); "
          "controller = off with H: fixed slow step (equals arkode-mri); ERK45a's estimate "
          "misses the error of a stiff fast group (error up to ~500x rtol there; use ERK33a, README)",
          {"coupling", "rtol", "atol", "fast_rtol", "inner", "inner_table", "controller", "H", "m",
           "slow_implicit"},
          "coupling = ERK33a (or ERK22b, ERK45a, MERK21, MERK32, MERK43, MERK54, IMEX_MRI_SR21, "
          "IMEX_MRI_SR32, IMEX_MRI_SR43), rtol = 1e-6, atol = 1e-10, fast_rtol = rtol, "
          "inner = erk, inner_table = SUNDIALS 7's default ERK of the coupling's order: ralston21 "
          "(order 2), bs32 (3), ss43 (4), dp54 (5: MERK54), controller = decoupled (slow: safety 0.9, "
          "growth 20, first step x1e4, cut >= 0.1, 0.3 after 2 failures, 7 failures; inner: "
          "safety 0.99, growth 25, the rest as slow; or htol: the fast tolerance adapted too; "
          "off); H given: controller = off, m = 4, inner_table = rk3 (order <= 3), rk4 (4) or dp54 (5) (any "
          "of rk3, rk4, ralston21, bs32, ss43, dp54 with m); inner = dirk: inner_table = "
          "esdirk32 (order <= 3) or esdirk43 (order >= 4), Newton as ARKODE's (3 iterations, J_FF "
          "every 20 steps); slow_implicit = none (IMEX_MRI_SR*: split = the model's IMEX split, "
          "fSE explicit and the rest implicit; all = the whole fS implicit)",
          {.order = 3, .fixed_step = true, .adaptive = true, .multirate = true,
           .hand_written = true, .additive_split = true}},
         QUADMR_FACTORIES(MakeMriAdaptive)},
        // mr-fleet (issue 34): a separate block, other entries are added by others.
        {{"mr-fleet",
          "multirate by vehicle for fleets (SPEC 1.8), on the swarm's batched path: an "
          "embedded pair (bs32, dp54) whose trial step over H gives each vehicle its step "
          "class H/2^k, the macro step H from the calm vehicles' error control, neighbours "
          "between their step points from Hermite cubics; the swarm only (the partition is "
          "not used)",
          {"table", "rtol", "atol", "max_classes"},
          "table = bs32, rtol = 1e-6, atol = 1e-10, max_classes = 4 (steps H ... H/8)",
          {.order = 3, .adaptive = true, .multirate = true, .hand_written = true,
           .batched_items = true}},
         QUADMR_FACTORIES(MakeMrFleet)},
        {{"rk4", "classic fourth-order Runge-Kutta, fixed step (the paper's baseline)", {"h", "path"},
          "h = 0.001, path = scalar (or batched: the swarm's vector path)", {.order = 4, .fixed_step = true, .hand_written = true}},
         QUADMR_FIXED_STEP(Rk4)},
    };
    std::sort(e.begin(), e.end(),
              [](const Entry& a, const Entry& b) { return a.info.name < b.info.name; });
    return e;
  }();
  return entries;
}

#undef QUADMR_FACTORIES
#undef QUADMR_FIXED_STEP
#undef QUADMR_MULTIRATE_EULER

const Entry& FindEntry(const std::string& name) {
  for (const auto& e : Entries())
    if (e.info.name == name) return e;
  ThrowUnknownChoice("integrator.name", name, IntegratorNames());
}

}  // namespace

const std::vector<IntegratorInfo>& IntegratorCatalog() {
  static const std::vector<IntegratorInfo> infos = [] {
    std::vector<IntegratorInfo> v;
    for (const auto& e : Entries()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

std::vector<std::string> IntegratorNames() {
  std::vector<std::string> names;
  for (const auto& e : Entries()) names.push_back(e.info.name);
  return names;
}

const IntegratorInfo& FindIntegrator(const std::string& name) { return FindEntry(name).info; }

bool IntegratorInfo::takes(const std::string& key) const {
  return std::find(parameters.begin(), parameters.end(), key) != parameters.end();
}

std::vector<std::string> UnusedOptionKeys(const IntegratorOptions& o) {
  const auto& used = FindIntegrator(o.name).parameters;
  std::vector<std::string> unused;
  for (const auto& k : SetOptionKeys(o))
    if (std::find(used.begin(), used.end(), k) == used.end()) unused.push_back(k);
  return unused;
}

std::string WhyUnused(const IntegratorInfo& info, const std::string& key) {
  const IntegratorTraits& t = info.traits;
  const std::string& name = info.name;
  if ((key == "h" || key == "H" || key == "m") && t.adaptive && !t.fixed_step)
    return fmt::format("{} is adaptive: rtol and atol set its steps", name);
  if ((key == "rtol" || key == "atol") && !t.adaptive)
    return fmt::format("{} has a fixed step: {} sets it", name, t.multirate ? "H (with m)" : "h");
  if ((key == "H" || key == "m") && !t.multirate)
    return fmt::format("{} is single-rate: H and m are the slow step and ratio of a multirate "
                       "method; its step is h", name);
  if (key == "h" && t.multirate)
    return fmt::format("{} is multirate: its steps are H (slow) and H/m (fast)", name);
  if (key == "linear_solver" && !t.implicit)
    return fmt::format("{} is explicit: it solves no linear systems", name);
  std::vector<std::string> takers;
  for (const auto& e : Entries())
    if (e.info.takes(key)) takers.push_back(e.info.name);
  return fmt::format("only {} take{} it", fmt::join(takers, ", "), takers.size() == 1 ? "s" : "");
}

void RefuseUnusedOptionKeys(const IntegratorOptions& o) {
  const auto unused = UnusedOptionKeys(o);
  if (unused.empty()) return;
  const IntegratorInfo& info = FindIntegrator(o.name);
  std::string also;
  if (unused.size() > 1)
    also = fmt::format("; also unused: {}",
                       fmt::join(std::vector<std::string>(unused.begin() + 1, unused.end()), ", "));
  throw InputError(fmt::format("integrator.{}: not used by {} ({}); its parameters: {}{}",
                               unused.front(), o.name, WhyUnused(info, unused.front()),
                               fmt::join(info.parameters, ", "), also));
}

std::string AdditiveSplitRefusal(const std::string& integrator, const Partition& p) {
  return fmt::format(
      "partition: '{}' is an additive split (fS + fF over the whole state) and {} is "
      "component-based: it needs each state wholly fast or slow (choose a partition of fast "
      "states, or an integrator that takes splits: {})",
      p.name, integrator, [] {
        std::string names;
        for (const auto& e : Entries())
          if (e.info.traits.additive_split) names += (names.empty() ? "" : ", ") + e.info.name;
        return names;
      }());
}

namespace {
// integrator.path = batched: the model's batched path (core/batched_system.h), with the
// defaults of the scalar factories.
template <int N>
std::unique_ptr<Integrator<N>> MakeBatched(const IntegratorOptions& o, const OdeSystem<N>& s,
                                           const Partition& p) {
  const BatchedSystem* batch = nullptr;
  if constexpr (N == kDynamic) batch = dynamic_cast<const BatchedSystem*>(&s);
  if (batch == nullptr)
    throw InputError("integrator.path: batched needs a model with a batched path (swarm); "
                     "this one has the scalar path only (use path = scalar)");
  if constexpr (N == kDynamic) {
    if (ParseFastStep(o) == "exponential")
      throw InputError("integrator.path: batched has explicit fast steps only (fast_step = "
                       "explicit, or path = scalar)");
    const std::string& name = o.name;
    if (name == "euler" || name == "heun" || name == "rk4") {
      const BatchedScheme scheme = name == "euler" ? BatchedScheme::kEuler
                                   : name == "heun" ? BatchedScheme::kHeun
                                                    : BatchedScheme::kRk4;
      return std::make_unique<BatchedFixedStep>(s, *batch, p, scheme,
                                                RequirePositive("integrator.h", o.h, 0.001));
    }
    const SlowCoupling c = name == "mr-euler-backward" ? SlowCoupling::kBackward
                           : name == "mr-euler-forward" ? SlowCoupling::kForward
                                                        : SlowCoupling::kInterp;
    return std::make_unique<BatchedFixedStep>(
        s, *batch, p, BatchedScheme::kMultirateEuler, RequirePositive("integrator.H", o.H, 0.01),
        RequireFactor("integrator.m", o.m, 2), c);
  }
  return nullptr;
}
}  // namespace

template <int N>
std::unique_ptr<Integrator<N>> MakeIntegrator(const IntegratorOptions& o, const OdeSystem<N>& s,
                                              const Partition& p) {
  static_assert(kHasIntegrators<N>);
  ParseFastStep(o);  // refused on an integrator without it, before anything is built
  const Entry& e = FindEntry(o.name);
  if (ParsePath(o) == "batched") return MakeBatched(o, s, p);
  // A component-based scheme (multirate, or single-rate on the two groups) without the
  // additive_split trait needs each state wholly fast or slow.
  if (p.is_additive_split() && (e.info.traits.multirate || e.info.traits.additive) &&
      !e.info.traits.additive_split)
    throw InputError(AdditiveSplitRefusal(o.name, p));
  return e.template factory<N>()(o, s, p);
}
template std::unique_ptr<Integrator<2>> MakeIntegrator<2>(const IntegratorOptions&,
                                                          const OdeSystem<2>&, const Partition&);
template std::unique_ptr<Integrator<12>> MakeIntegrator<12>(const IntegratorOptions&,
                                                            const OdeSystem<12>&,
                                                            const Partition&);
template std::unique_ptr<Integrator<16>> MakeIntegrator<16>(const IntegratorOptions&,
                                                            const OdeSystem<16>&,
                                                            const Partition&);
template std::unique_ptr<Integrator<kDynamic>> MakeIntegrator<kDynamic>(
    const IntegratorOptions&, const OdeSystem<kDynamic>&, const Partition&);

}  // namespace quadmr
