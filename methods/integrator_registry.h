#pragma once
// The integrators by name (SPEC 2): one sorted list in integrator_registry.cc, no
// static self-registration (Drake's name -> factory list).  An unknown name throws
// with the list of known names.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "methods/integrator.h"

namespace quadmr {

// Plain struct of every integrator setting of SPEC 6.2 ([integrator] table); unset
// fields take the integrator's default.
struct IntegratorOptions {
  std::string name = "rk4";
  std::optional<double> h, H, rtol, atol;
  // mri-adaptive: the fast level's relative tolerance (default rtol), as SUNDIALS' MRI
  // examples give the inner integrator its own.
  std::optional<double> fast_rtol;
  std::optional<int> m;
  std::optional<std::string> table, coupling, inner_table, linear_solver, method;
  // mr-euler family: "explicit" (default) or "exponential" fast substeps (SPEC 2).
  std::optional<std::string> fast_step;
  // mri-adaptive: the inner method kind and the slow step controller.
  std::optional<std::string> inner, controller;
  // euler, heun, rk4, mr-euler family: "scalar" (default, the reference) or "batched"
  // (a model's vector path over all its items, methods/batched_integrators.h: the swarm).
  std::optional<std::string> path;
  // mri-adaptive with an IMEX-MRI-SR coupling: the slow group's implicit part, "none"
  // (default: the coupling's explicit form), "split" (the model's IMEX split: fSE
  // explicit, the rest implicit) or "all" (the whole fS implicit).
  std::optional<std::string> slow_implicit;
  // mr-fleet: the number of step classes H, H/2, ..., H/2^(max_classes - 1).
  std::optional<int> max_classes;
  // Not a key of [integrator]: the memory a dense Newton matrix may take (bytes), from
  // limits.max_dense_jacobian; linear_solver = dense past it is refused.
  double dense_budget_bytes = 2.0 * 1024 * 1024 * 1024;
  // Not a key of [integrator]: limits.max_steps, for the adaptive methods that count
  // their own steps as they go (mri-adaptive: slow and fast attempts); past it the run
  // stops with a failure status naming the limit.
  double max_steps = 1e9;
};

// Keys of IntegratorOptions that are set (excluding name).
std::vector<std::string> SetOptionKeys(const IntegratorOptions& o);

// What an integrator is, as data: studies, bench and tests select integrators by
// these, never from lists of names, so a new entry appears in all of them on its own.
struct IntegratorTraits {
  // Classical order with its default options in fixed-step use (arkode-erk with h:
  // the rk4 table; arkode-mri: MIS_KW3); 0 = variable order (cvode).  The contract
  // tests measure it.
  int order = 0;
  bool fixed_step = false;    // can run on a fixed step grid (h or H)
  bool adaptive = false;      // can run with error control (rtol/atol)
  bool multirate = false;     // uses the partition: slow and fast groups at two rates
  bool implicit = false;      // can solve Newton systems with the model's Jacobian
  bool hand_written = false;  // methods/ itself (not a SUNDIALS wrapper)
  // Takes a model's additive split (partition "split:NAME", core/additive_split.h) as
  // its slow and fast functions.  A multirate integrator without it is component-based
  // and refuses a split (MakeIntegrator); a single-rate one evaluates f = fS + fF.
  bool additive_split = false;
  // Evaluates the partition's groups as an additive split f = fS + fF at one rate
  // (arkode-imex: fF implicit, fS explicit); single-rate, so not `multirate`.
  bool additive = false;
  // Needs a model of coupled batched items (core/batched_system.h ItemCoupling: the
  // swarm) and refuses every other model (mr-fleet); loops over the catalog that run
  // every model skip it.
  bool batched_items = false;
};

struct IntegratorInfo {
  std::string name;
  std::string description;
  std::vector<std::string> parameters;  // option keys it reads
  std::string defaults;                 // human-readable defaults
  IntegratorTraits traits;

  bool takes(const std::string& key) const;  // one of `parameters`
};

// Sorted by name.
const std::vector<IntegratorInfo>& IntegratorCatalog();
std::vector<std::string> IntegratorNames();
const IntegratorInfo& FindIntegrator(const std::string& name);  // throws InputError

// Set keys the chosen integrator ignores.
std::vector<std::string> UnusedOptionKeys(const IntegratorOptions& o);

// Why `info`'s method ignores `key` (a key it does not take), in a few words from its
// traits: "cvode is adaptive: rtol and atol set its steps", "rk4 is explicit: it solves
// no linear systems", else which methods take it.
std::string WhyUnused(const IntegratorInfo& info, const std::string& key);

// Refuses a set key the chosen integrator would ignore (issue 26: an ignored option is
// a silent wrong answer), one line naming the field, why, and the method's parameters.
// Called by every command that runs one integrator (simulate, the Python module).
void RefuseUnusedOptionKeys(const IntegratorOptions& o);

// The state dimensions with a fixed-size fast path (Eigen vectors of compile-time size:
// kpr and linear2, the quadrotor, the quadrotor with rotor dynamics); every other
// dimension runs on kDynamic.  A model of any size needs no edit here
// (simulation/problem.h views it as a kDynamic system).  A size added here is one more
// instantiation of every integrator (integrator_registry.cc's Entry and the `template
// class` lines of each integrator's .cc): 16 (quadrotor-rotors, issue 32) so that the
// hand-written methods step the rotor model on fixed-size vectors, without the copies
// of DynamicSystemView.
template <int N>
inline constexpr bool kHasIntegrators = N == 2 || N == 12 || N == 16 || N == kDynamic;

// Validates the options (positive steps, m >= 1, known tables...) and builds the
// integrator bound to (system, partition).  Throws InputError on bad options, and on
// an additive-split partition for a component-based multirate integrator
// (AdditiveSplitRefusal).
// Defined for the N of kHasIntegrators.
template <int N>
std::unique_ptr<Integrator<N>> MakeIntegrator(const IntegratorOptions& options,
                                              const OdeSystem<N>& system,
                                              const Partition& partition);

// The one-line refusal of partition "split:NAME" by a component-based integrator.
std::string AdditiveSplitRefusal(const std::string& integrator, const Partition& partition);

// Shared validation helpers ("integrator.h: must be finite and > 0 (got -1)").
double RequirePositive(const std::string& field, std::optional<double> value,
                       std::optional<double> fallback = std::nullopt);
int RequireFactor(const std::string& field, std::optional<int> value, int fallback);
// integrator.fast_step: "explicit" (unset) or "exponential"; InputError for any other
// value, or when the integrator is not of the mr-euler family.
std::string ParseFastStep(const IntegratorOptions& o);
// integrator.path: "scalar" (unset) or "batched"; InputError for any other value, or
// when the integrator has no batched form.
std::string ParsePath(const IntegratorOptions& o);

}  // namespace quadmr
