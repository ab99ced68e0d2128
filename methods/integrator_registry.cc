#include "methods/integrator_registry.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "methods/explicit_euler.h"
#include "methods/multirate_euler.h"
#include "methods/rk4.h"
#include "methods/sundials/arkode_erk.h"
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
  add("table", o.table.has_value());
  add("coupling", o.coupling.has_value());
  add("inner_table", o.inner_table.has_value());
  add("linear_solver", o.linear_solver.has_value());
  add("method", o.method.has_value());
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

namespace {

template <int N>
using Factory = std::unique_ptr<Integrator<N>> (*)(const IntegratorOptions&,
                                                    const OdeSystem<N>&, const Partition&);

struct Entry {
  IntegratorInfo info;
  Factory<2> make2;
  Factory<12> make12;
};

template <int N>
std::unique_ptr<Integrator<N>> MakeEuler(const IntegratorOptions& o, const OdeSystem<N>& s,
                                         const Partition& p) {
  return std::make_unique<ExplicitEuler<N>>(s, p, RequirePositive("integrator.h", o.h, 0.001));
}

template <int N>
std::unique_ptr<Integrator<N>> MakeRk4(const IntegratorOptions& o, const OdeSystem<N>& s,
                                       const Partition& p) {
  return std::make_unique<Rk4<N>>(s, p, RequirePositive("integrator.h", o.h, 0.001));
}

template <int N, SlowCoupling C>
std::unique_ptr<Integrator<N>> MakeMultirateEuler(const IntegratorOptions& o,
                                                  const OdeSystem<N>& s, const Partition& p) {
  return std::make_unique<MultirateEuler<N>>(s, p, C, RequirePositive("integrator.H", o.H, 0.01),
                                             RequireFactor("integrator.m", o.m, 2));
}

#define QUADMR_FACTORIES(fn) &fn<2>, &fn<12>

const std::vector<Entry>& Entries() {
  // Sorted by name.  A new integrator is one entry here.
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e = {
        {{"arkode-erk",
          "SUNDIALS ARKODE ERKStep: explicit Runge-Kutta by table name (SUNDIALS' ERK "
          "tables, rk3, rk4); fixed step when h is given, else adaptive with rtol/atol",
          {"table", "h", "rtol", "atol"},
          "adaptive: table = ARKODE_DORMAND_PRINCE_7_4_5, rtol = 1e-6, atol = 1e-10; "
          "fixed (h given): table = rk4"},
         QUADMR_FACTORIES(sunwrap::MakeArkodeErk)},
        {{"arkode-mri",
          "SUNDIALS ARKODE MRIStep: multirate infinitesimal coupling (explicit, implicit or "
          "IMEX) at fixed slow step H, ARKStep inner stepper at h = H/m on the partition's "
          "additive split",
          {"coupling", "H", "m", "inner_table", "rtol", "atol", "linear_solver"},
          "coupling = MIS_KW3, H required, m = 4, inner_table = rk3 (order <= 3) or rk4 "
          "(order 4); implicit/IMEX: linear_solver = dense, rtol = max(H^q, 1e-10), "
          "atol = 1e-11 (q = 4: max(H^4, 1e-14), 1e-14)"},
         QUADMR_FACTORIES(sunwrap::MakeArkodeMri)},
        {{"cvode",
          "SUNDIALS CVODE: BDF or Adams, variable order and step, Newton with the analytic "
          "Jacobian; the high-accuracy reference",
          {"method", "rtol", "atol", "linear_solver"},
          "method = BDF, rtol = 1e-12, atol = 1e-12, linear_solver = dense"},
         QUADMR_FACTORIES(sunwrap::MakeCvode)},
        {{"euler", "explicit Euler, order 1, fixed step", {"h"}, "h = 0.001"},
         QUADMR_FACTORIES(MakeEuler)},
        {{"mr-euler-backward",
          "multirate explicit Euler, slow value held at t_n (SPEC 2)", {"H", "m"},
          "H = 0.01, m = 2"},
         &MakeMultirateEuler<2, SlowCoupling::kBackward>,
         &MakeMultirateEuler<12, SlowCoupling::kBackward>},
        {{"mr-euler-forward",
          "multirate explicit Euler, slow value already advanced to t_n + H", {"H", "m"},
          "H = 0.01, m = 2"},
         &MakeMultirateEuler<2, SlowCoupling::kForward>,
         &MakeMultirateEuler<12, SlowCoupling::kForward>},
        {{"mr-euler-interp",
          "multirate explicit Euler, slow value linearly interpolated", {"H", "m"},
          "H = 0.01, m = 2"},
         &MakeMultirateEuler<2, SlowCoupling::kInterp>,
         &MakeMultirateEuler<12, SlowCoupling::kInterp>},
        {{"rk4", "classic fourth-order Runge-Kutta, fixed step (the paper's baseline)", {"h"},
          "h = 0.001"},
         QUADMR_FACTORIES(MakeRk4)},
    };
    std::sort(e.begin(), e.end(),
              [](const Entry& a, const Entry& b) { return a.info.name < b.info.name; });
    return e;
  }();
  return entries;
}

#undef QUADMR_FACTORIES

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

std::vector<std::string> UnusedOptionKeys(const IntegratorOptions& o) {
  const auto& used = FindIntegrator(o.name).parameters;
  std::vector<std::string> unused;
  for (const auto& k : SetOptionKeys(o))
    if (std::find(used.begin(), used.end(), k) == used.end()) unused.push_back(k);
  return unused;
}

template <>
std::unique_ptr<Integrator<2>> MakeIntegrator<2>(const IntegratorOptions& o,
                                                 const OdeSystem<2>& s, const Partition& p) {
  return FindEntry(o.name).make2(o, s, p);
}
template <>
std::unique_ptr<Integrator<12>> MakeIntegrator<12>(const IntegratorOptions& o,
                                                   const OdeSystem<12>& s, const Partition& p) {
  return FindEntry(o.name).make12(o, s, p);
}

}  // namespace quadmr
