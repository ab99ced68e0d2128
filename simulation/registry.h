#pragma once
// The model registry (SPEC 1.5): models, airframes, partitions and scenarios by name,
// all built-in entries listed in one place (registry.cc, sorted; no static
// self-registration).  A developer adds a model or a partition by one entry there; a
// user adds a partition from a config (an array of fast state names), and the eigen
// study adds `suggested` at run time with AddPartition.

#include <Eigen/Core>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/partition.h"
#include "models/quadrotor.h"

namespace quadmr {

class Problem;

using NamedValues = std::vector<std::pair<std::string, double>>;

// A scenario, written with designated initializers (fields not named keep these
// defaults):  {.name = "kick", .description = "...", .t_final = 2.0,
//              .initial = {{"x", 1.0}}}
struct ScenarioInfo {  // (every field has a default: -Wextra asks for none to be named)
  std::string name = {};
  std::string description = {};
  double t0 = 0.0;
  double t_final = 5.0;
  double output_dt = 0.01;
  NamedValues initial = {};  // states not listed start at 0 (kpr: at its exact solution)
  // The reference to follow: exactly the scenarios of a model with capability
  // `reference` (the quadrotors, the swarm) have one; AddModel checks both ways.
  std::optional<Reference> reference = {};
};

// Everything a model's factory needs, resolved from registry defaults and config.
struct ProblemSpec {
  std::string model;
  // The model's state names for these [params] and choices (a block model's, lifted to
  // every block): TypedProblem(spec, system) takes them from here, so a model declares
  // them once, in ModelInfo::state_names.
  std::vector<std::string> state_names;
  std::string airframe;
  std::string scenario;
  std::map<std::string, double> params;      // every model parameter
  std::map<std::string, double> controller;  // every controller gain (quadrotor)
  std::map<std::string, std::string> choices;  // every named-choice parameter (swarm: vehicle)
  Reference reference;
  Eigen::VectorXd y0;
  double t0 = 0.0, t_final = 5.0, output_dt = 0.01;
};

// What a model provides, as data: studies and tests select models by these, never by
// name.  (An analytic solution is no flag: it is the ExactFn given to TypedProblem,
// Problem::has_exact_solution().)
struct ModelCapabilities {
  bool position = false;         // states 0, 1, 2 are x, y, z (e_pos, Table 2, Fig. 3, 4)
  bool reference = false;        // follows a [reference] (x, y, z, psi); every scenario has one
  bool sparse_jacobian = false;  // a JacobianPattern worth a sparse solver
  bool imex_split = false;       // OdeSystem::imex_explicit_part (IMEX couplings)
};

struct ModelInfo {
  std::string name;
  std::string description;
  std::vector<std::string> state_names;
  ModelCapabilities capabilities;
  // [params] keys with defaults; for a model with airframes these come from the
  // airframe and `params` only lists the keys.
  NamedValues params;
  bool uses_airframe = false;
  NamedValues controller;  // [controller] keys with defaults (empty: no controller)
  // [params] and [controller] keys whose value must be > 0 (a mass, an inertia, a
  // saturation): the config refuses anything else up front.
  std::vector<std::string> positive;
  std::vector<std::pair<std::string, std::vector<std::string>>> partitions;  // name -> fast
  // Additive splits f = fS + fF (name -> one-line description): the names of the built
  // system's OdeSystem::additive_splits(), selected as partition "split:NAME"
  // (core/additive_split.h; CheckAdditiveSplits verifies both lists agree).
  std::vector<std::pair<std::string, std::string>> splits;
  std::string default_partition;
  std::vector<ScenarioInfo> scenarios;
  std::string default_scenario;
  // Initial state of a scenario before [initial] overrides (default: the listed
  // values, zero elsewhere); kpr starts on its exact solution.
  std::function<Eigen::VectorXd(const ProblemSpec&)> default_initial;
  std::function<std::unique_ptr<Problem>(const ProblemSpec&)> build;

  // [params] keys that take a name, not a number, with their valid names (the first is
  // the default): the swarm's `vehicle`.
  std::vector<std::pair<std::string, std::vector<std::string>>> choice_params;
  // A model made of identical blocks (the swarm's vehicles): the names of one block's
  // states, which its partitions list and which are lifted to every block; and the
  // number of blocks for the resolved [params].  Empty / unset for other models, whose
  // partitions name states of `state_names`.  `state_names` then holds the names at
  // the default [params].
  std::vector<std::string> block_state_names;
  std::function<int(const std::map<std::string, double>&)> blocks;
  // Checks [params] beyond their type (the swarm's N and K); throws InputError.
  std::function<void(const std::map<std::string, double>&)> check_params;
  // A block model whose block depends on a choice parameter (the swarm's `vehicle`):
  // given the resolved choices, sets a copy of this info's block_state_names,
  // partitions and default_partition to that choice's (SpecialisedModel).
  std::function<void(const std::map<std::string, std::string>& choices, ModelInfo& info)>
      specialise;
};

// `info` for these choices (a copy through ModelInfo::specialise; `info` itself when it
// has none).
ModelInfo SpecialisedModel(const ModelInfo& info,
                           const std::map<std::string, std::string>& choices);

class Registry {
 public:
  // The built-in models, airframes, partitions and scenarios.
  static Registry BuiltIn();

  std::vector<std::string> model_names() const;
  const ModelInfo& model(const std::string& name) const;  // throws InputError

  std::vector<std::string> airframe_names() const;
  const NamedValues& airframe(const std::string& name) const;  // throws InputError

  std::vector<std::string> partition_names(const std::string& model) const;
  Partition partition(const std::string& model, const std::string& name) const;
  // The same for the model with these [params] (a block model's partition lifted to its
  // number of blocks; `params` may omit keys, which take their defaults).
  Partition partition(const std::string& model, const std::string& name,
                      const std::map<std::string, double>& params) const;
  // ... and with these choice parameters (the swarm's `vehicle`: its block's partitions).
  Partition partition(const std::string& model, const std::string& name,
                      const std::map<std::string, double>& params,
                      const std::map<std::string, std::string>& choices) const;
  // Validates the state names; replaces a partition of the same name.
  void AddPartition(const std::string& model, const std::string& name,
                    const std::vector<std::string>& fast_states);

  std::vector<std::string> scenario_names(const std::string& model) const;
  const ScenarioInfo& scenario(const std::string& model, const std::string& name) const;

  // Validates `info` completely before accepting it, each mistake one InputError line
  // naming the field and the valid choices: a new, non-empty name; distinct state
  // names; every state named in partitions and scenarios, every key in `positive`, a
  // model's parameter; default_partition and default_scenario among its own; scenario
  // times (t_final > t0, output_dt > 0) and a reference exactly where the capability
  // says; a factory; and a trial build at the defaults whose states are `state_names`
  // (this also runs default_initial and check_params).  On a mistake the registry is
  // unchanged.
  void AddModel(ModelInfo info);
  void AddAirframe(const std::string& name, NamedValues params);

 private:
  ModelInfo& mutable_model(const std::string& name);
  std::vector<ModelInfo> models_;                 // sorted by name
  std::map<std::string, NamedValues> airframes_;  // sorted by name
};

// Airframe <-> [params] map for the quadrotor.
Airframe AirframeFromParams(const std::map<std::string, double>& params);
CascadeGains GainsFromMap(const std::map<std::string, double>& gains);
// A partition of `info` from fast state names: of its states, or for a block model of
// one block's states, lifted to every block of the model with these params.
Partition ModelPartition(const ModelInfo& info, const std::string& name,
                         const std::vector<std::string>& fast_states,
                         const std::map<std::string, double>& params,
                         const std::string& field = "partition");
// The model's additive splits as partition names: "split:NAME" for each of info.splits.
std::vector<std::string> SplitPartitionNames(const ModelInfo& info);
// The model's partition names and its split partition names (what `partition` takes).
std::vector<std::string> AllPartitionNames(const ModelInfo& info);
// The model's [params] defaults overridden by `params`.
std::map<std::string, double> ParamsWithDefaults(const ModelInfo& info,
                                                 const std::map<std::string, double>& params);
// The model's state names for these [params] (defaults where omitted): a block model's
// one-block names lifted to every block as name.i (block-major), else state_names.
std::vector<std::string> ModelStateNames(const ModelInfo& info,
                                         const std::map<std::string, double>& params);
// The scenario's listed initial values, zero elsewhere.
Eigen::VectorXd ScenarioInitialState(const ModelInfo& info, const ScenarioInfo& sc);

}  // namespace quadmr
