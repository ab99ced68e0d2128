#include "simulation/registry.h"

#include <algorithm>
#include <fmt/format.h>

#include <fmt/ranges.h>

#include "core/additive_split.h"
#include "core/errors.h"
#include "core/sparse_jacobian_check.h"
#include "simulation/config.h"
#include "simulation/indexed_names.h"
#include "simulation/problem.h"
#include "simulation/swarm_spec.h"
#include "models/quadrotor_rotors.h"
#include "models/swarm.h"
#include "models/verification.h"

namespace quadmr {

namespace {

template <class Range>
std::vector<std::string> StringsOf(const Range& r) {
  return std::vector<std::string>(r.begin(), r.end());
}

double Get(const std::map<std::string, double>& m, const std::string& key) {
  auto it = m.find(key);
  if (it == m.end()) throw InputError("params." + key + ": missing");
  return it->second;
}

// AddModel has checked the names; an unknown one is still refused, never written past
// the end.
Eigen::VectorXd ListedInitial(const ModelInfo& info, const ScenarioInfo& sc) {
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(info.state_names.size()));
  for (const auto& [state, value] : sc.initial) {
    auto it = std::find(info.state_names.begin(), info.state_names.end(), state);
    if (it == info.state_names.end())
      ThrowUnknownChoice("scenarios." + sc.name + ".initial", state, info.state_names);
    y0[it - info.state_names.begin()] = value;
  }
  return y0;
}

// The SPEC 1.2 gains, shared by every model the cascade controller closes.
NamedValues CascadeControllerDefaults() {
  const CascadeGains k;
  return {{"kp_xy", k.kp_xy}, {"kd_xy", k.kd_xy}, {"kp_z", k.kp_z},
          {"kd_z", k.kd_z},   {"k_att", k.k_att}, {"k_yaw", k.k_yaw},
          {"k_rate", k.k_rate}, {"alpha_max", k.alpha_max}};
}

// The scenarios of SPEC 1.3 (sorted), for the quadrotor and the quadrotor with rotors.
std::vector<ScenarioInfo> QuadrotorScenarios() {
  using K = Reference::Kind;
  return {
      {.name = "aggressive",
       .description = "step to (4, -3, 2), psi_r = 1.2 rad: tilt saturates",
       .reference = Reference{.kind = K::kConstant, .x = 4.0, .y = -3.0, .z = 2.0, .psi = 1.2}},
      {.name = "circle",
       .description = "circle R = 1 m, w = 1 rad/s at z = 1, from (1, 0, 1)",
       .t_final = 10.0,
       .initial = {{"x", 1.0}, {"z", 1.0}},
       .reference = Reference{.kind = K::kCircle, .z = 1.0, .radius = 1.0, .omega = 1.0}},
      {.name = "step",
       .description = "from rest at 0 to s_r = (1, 1, 1), psi_r = 0.5 rad (the paper's tables)",
       .reference = Reference{.kind = K::kConstant, .x = 1.0, .y = 1.0, .z = 1.0, .psi = 0.5}},
  };
}

// --- Quadrotor (eq. 1 + SPEC 1.2 controller) --------------------------------------
ModelInfo QuadrotorModel() {
  ModelInfo m;
  m.name = "quadrotor";
  m.capabilities = {.position = true, .reference = true};
  m.description = "12-state quadrotor of eq. (1) closed by the cascade controller of SPEC 1.2";
  m.state_names = StringsOf(kQuadrotorStateNames);
  m.params = {{"m", 0}, {"Ixx", 0}, {"Iyy", 0}, {"Izz", 0}, {"cd", 0}, {"g", 0}};
  m.uses_airframe = true;
  m.positive = {"m", "Ixx", "Iyy", "Izz", "alpha_max"};
  m.controller = CascadeControllerDefaults();
  // The partitions of SPEC 1.5 (name -> fast states), sorted by name.  A partition of
  // the quadrotor is one entry here (the swarm's quadrotor vehicles take these).
  m.partitions = {
      {"attitude", {"phi", "theta", "psi", "p", "q", "r"}},
      {"none", {}},
      {"paper", {"vx", "vy", "q", "r"}},
      {"rates", {"p", "q", "r"}},
  };
  m.default_partition = "paper";

  m.scenarios = QuadrotorScenarios();
  m.default_scenario = "step";
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<ClosedLoopQuadrotor>(AirframeFromParams(s.params),
                                                     GainsFromMap(s.controller), s.reference);
    return std::make_unique<TypedProblem<12>>(s, sys);
  };
  return m;
}

// --- Quadrotor with rotor dynamics (SPEC 1.6) ---------------------------------------
// The rotor parameters come with the airframe (bebop2 has them); an airframe without
// them is refused naming the first missing one.  (The model's registered value 0 is a
// placeholder that lists the key; a value given in [params] was checked > 0, so a 0
// here is one that neither the airframe nor the config gave.)
RotorParams RotorParamsFrom(const ProblemSpec& s) {
  auto get = [&](const char* key) {
    auto it = s.params.find(key);
    if (it == s.params.end() || !(it->second > 0))
      throw InputError(fmt::format("params.{}: missing (airframe '{}' has no rotor parameters; "
                                   "set params.{} or use airframe bebop2)",
                                   key, s.airframe, key));
    return it->second;
  };
  return RotorParams{get("l"), get("kT"), get("kQ"), get("w_max"), get("tau_m")};
}

ModelInfo RotorsModel() {
  ModelInfo m;
  m.name = "quadrotor-rotors";
  m.capabilities = {.position = true, .reference = true};
  m.description = "16-state quadrotor with rotor speeds w1..w4 (lag tau_m, + mixer) (SPEC 1.6)";
  m.state_names = StringsOf(kRotorsStateNames);
  m.params = {{"m", 0},  {"Ixx", 0}, {"Iyy", 0}, {"Izz", 0},   {"cd", 0},   {"g", 0},
              {"l", 0},  {"kT", 0},  {"kQ", 0},  {"w_max", 0}, {"tau_m", 0}};
  m.uses_airframe = true;
  m.positive = {"m", "Ixx", "Iyy", "Izz", "alpha_max", "l", "kT", "kQ", "w_max", "tau_m"};
  m.controller = CascadeControllerDefaults();
  // SPEC 1.6: the rotors fast, with or without the body rates; the 12-state
  // partitions of SPEC 1.5 with the rotors slow.  Sorted by name.  A partition of
  // quadrotor-rotors is one entry here (the swarm's rotor vehicles take these).
  m.partitions = {
      {"attitude", {"phi", "theta", "psi", "p", "q", "r"}},
      {"none", {}},
      {"paper", {"vx", "vy", "q", "r"}},
      {"rates", {"p", "q", "r"}},
      {"rotors", {"w1", "w2", "w3", "w4"}},
      {"rotors+rates", {"w1", "w2", "w3", "w4", "p", "q", "r"}},
  };
  m.default_partition = "rotors";
  m.scenarios = QuadrotorScenarios();
  m.default_scenario = "step";
  // The scenario's 12 states, the rotors at hover: sqrt(m g / (4 kT)).
  m.default_initial = [info = m](const ProblemSpec& s) -> Eigen::VectorXd {
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(kRotorsDim);
    for (const auto& sc : info.scenarios)
      if (sc.name == s.scenario) y0 = ListedInitial(info, sc);
    y0.tail<4>().setConstant(HoverRotorSpeed(AirframeFromParams(s.params), RotorParamsFrom(s)));
    return y0;
  };
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<ClosedLoopQuadrotorRotors>(
        AirframeFromParams(s.params), RotorParamsFrom(s), GainsFromMap(s.controller), s.reference);
    return std::make_unique<TypedProblem<16>>(s, sys);
  };
  return m;
}

// --- Kvaerno-Prothero-Robinson (SUNDIALS ark_kpr_mri.c) -----------------------------
ModelInfo KprModel() {
  ModelInfo m;
  m.name = "kpr";
  m.capabilities = {.imex_split = true};
  m.description = "Kvaerno-Prothero-Robinson multirate test problem (SUNDIALS ark_kpr_mri.c)";
  m.state_names = StringsOf(kKprStateNames);
  const KprParams d;
  m.params = {{"G", d.G}, {"e", d.e}, {"omega", d.omega}};
  m.partitions = {{"none", {}}, {"split", {"v"}}};
  m.default_partition = "split";
  m.scenarios = {{.name = "kpr",
                  .description = "t in [0, 5], outputs every 0.1 as the SUNDIALS example",
                  .output_dt = 0.1}};
  m.default_scenario = "kpr";
  auto params_of = [](const ProblemSpec& s) {
    return KprParams{Get(s.params, "G"), Get(s.params, "e"), Get(s.params, "omega")};
  };
  m.default_initial = [params_of](const ProblemSpec& s) -> Eigen::VectorXd {
    return KprSystem(params_of(s)).Exact(s.t0);
  };
  m.build = [params_of](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<KprSystem>(params_of(s));
    return std::make_unique<TypedProblem<2>>(s, sys, [sys](double t) { return sys->Exact(t); });
  };
  return m;
}

// --- The KPR adaptivity test of SUNDIALS (ark_test_kpr_mriadapt.cpp) ---------------
ModelInfo KprChirpModel() {
  ModelInfo m;
  m.name = "kpr-chirp";
  m.capabilities = {.imex_split = true};
  m.description = "KPR with a chirped fast forcing, SUNDIALS' MRI-adaptivity test "
                  "(ark_test_kpr_mriadapt.cpp); exact";
  m.state_names = StringsOf(kKprChirpStateNames);
  const KprChirpParams d;
  m.params = {{"G", d.G}, {"e", d.e}, {"omega", d.omega}};
  m.partitions = {{"none", {}}, {"split", {"v"}}};
  m.default_partition = "split";
  m.scenarios = {{.name = "chirp",
                  .description = "t in [0, 5], outputs every 0.25 as the SUNDIALS test",
                  .output_dt = 0.25}};
  m.default_scenario = "chirp";
  auto params_of = [](const ProblemSpec& s) {
    return KprChirpParams{Get(s.params, "G"), Get(s.params, "e"), Get(s.params, "omega")};
  };
  m.default_initial = [params_of](const ProblemSpec& s) -> Eigen::VectorXd {
    return KprChirpSystem(params_of(s)).Exact(s.t0);
  };
  m.build = [params_of](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<KprChirpSystem>(params_of(s));
    return std::make_unique<TypedProblem<2>>(s, sys, [sys](double t) { return sys->Exact(t); });
  };
  return m;
}

// --- linear2 ------------------------------------------------------------------------
ModelInfo Linear2Model() {
  ModelInfo m;
  m.name = "linear2";
  m.description = "x' = a x + b z, z' = c x + d z; exact by the matrix exponential";
  m.state_names = StringsOf(kLinear2StateNames);
  const Linear2Params d;
  m.params = {{"a", d.a}, {"b", d.b}, {"c", d.c}, {"d", d.d}};
  m.partitions = {{"none", {}}, {"split", {"x"}}};
  m.default_partition = "split";
  m.scenarios = {{.name = "decay",
                  .description = "from (x, z) = (1, 1), t in [0, 5]",
                  .initial = {{"x", 1.0}, {"z", 1.0}}}};
  m.default_scenario = "decay";
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<Linear2System>(Linear2Params{
        Get(s.params, "a"), Get(s.params, "b"), Get(s.params, "c"), Get(s.params, "d")});
    return std::make_unique<TypedProblem<2>>(
        s, sys, [sys, y0 = Vector<2>(s.y0), t0 = s.t0](double t) { return sys->Exact(t, t0, y0); });
  };
  return m;
}

// --- SUNDIALS' MRI examples with their additive splits (SPEC 1.4) ------------------
ModelInfo BrusselatorModel() {
  ModelInfo m;
  m.name = "brusselator";
  m.description = "SUNDIALS ark_brusselator_mri.c (stiff w relaxing to b at rate 1/eps)";
  m.state_names = StringsOf(kBrusselatorStateNames);
  const BrusselatorParams d;
  m.params = {{"a", d.a}, {"b", d.b}, {"eps", d.eps}};
  m.positive = {"eps"};
  m.partitions = {{"none", {}}, {"w", {"w"}}};
  m.splits = {{"example", "as ark_brusselator_mri.c: fF = (b - w)/eps in w', fS the rest"}};
  m.default_partition = "w";
  m.scenarios = {{.name = "example",
                  .description = "y0 = (1.2, 3.1, 3), t in [0, 2], outputs every 0.1 as the example",
                  .t0 = 0.0,
                  .t_final = 2.0,
                  .output_dt = 0.1,
                  .initial = {{"u", 1.2}, {"v", 3.1}, {"w", 3.0}}}};
  m.default_scenario = "example";
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<BrusselatorSystem>(
        BrusselatorParams{Get(s.params, "a"), Get(s.params, "b"), Get(s.params, "eps")});
    return std::make_unique<TypedProblem<3>>(s, sys);
  };
  return m;
}

ModelInfo TwoWayCoupleModel() {
  ModelInfo m;
  m.name = "twowaycouple";
  m.description = "SUNDIALS ark_twowaycouple_mri.c: u' = c v + w, v' = -c u, w' = u - w; exact";
  m.state_names = StringsOf(kTwoWayCoupleStateNames);
  m.params = {{"c", TwoWayCoupleParams{}.c}};
  m.partitions = {{"none", {}}, {"uv", {"u", "v"}}};
  m.splits = {{"example", "as ark_twowaycouple_mri.c: fF = (c v, -c u, u), fS = (w, 0, -w)"}};
  m.default_partition = "uv";
  m.scenarios = {{.name = "example",
                  .description = "y0 = (9001/10001, -1e5/10001, 1000), t in [0, 2], outputs "
                                 "every 0.1 as the example",
                  .t0 = 0.0,
                  .t_final = 2.0,
                  .output_dt = 0.1,
                  .initial = {{"u", 9001.0 / 10001.0}, {"v", -1.0e5 / 10001.0}, {"w", 1000.0}}}};
  m.default_scenario = "example";
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<TwoWayCoupleSystem>(TwoWayCoupleParams{Get(s.params, "c")});
    const Vector<3> y0(s.y0);
    const double t0 = s.t0;
    return std::make_unique<TypedProblem<3>>(
        s, sys, [sys, y0, t0](double t) { return sys->Exact(t, t0, y0); });
  };
  return m;
}

// --- Swarm (SPEC 1.7) -----------------------------------------------------------------
SwarmParams SwarmParamsOf(const std::map<std::string, double>& p) {
  const std::string bad = CheckSwarmParams(Get(p, "N"), Get(p, "K"), Get(p, "k_c"), Get(p, "d"));
  if (!bad.empty()) throw InputError(bad);
  if (const std::string fleet = CheckFleetParams(Get(p, "active"), Get(p, "seed")); !fleet.empty())
    throw InputError(fleet);
  SwarmParams sp{static_cast<int>(Get(p, "N")), static_cast<int>(Get(p, "K")), Get(p, "k_c"),
                 Get(p, "d"), SwarmVehicle::kQuadrotor, RotorParams{}};
  sp.active = Get(p, "active");  // SPEC 1.8
  sp.seed = Get(p, "seed");
  return sp;
}

bool RotorVehicle(const std::map<std::string, std::string>& choices) {
  auto it = choices.find("vehicle");
  return it != choices.end() && it->second == "rotors";
}

// The swarm of the spec's params and choices: with vehicle = rotors, the rotors of
// SPEC 1.6 from the airframe (or [params]), as for quadrotor-rotors.
SwarmParams SwarmParamsOf(const ProblemSpec& s) {
  SwarmParams sp = SwarmParamsOf(s.params);
  sp.t0 = s.t0;  // the fleet's start times lie in [t0, t0 + T/2] (SPEC 1.8)
  sp.span = s.t_final - s.t0;
  if (RotorVehicle(s.choices)) {
    sp.vehicle = SwarmVehicle::kRotors;
    sp.rotors = RotorParamsFrom(s);
  }
  return sp;
}

// vehicle = rotors: one block is the 16 states of SPEC 1.6 with its partitions (the
// 12-state ones with the rotors slow, `rotors`, `rotors+rates`), `rotors` by default.
void SpecialiseSwarm(const std::map<std::string, std::string>& choices, ModelInfo& info) {
  if (!RotorVehicle(choices)) return;
  const ModelInfo rotors = RotorsModel();
  info.block_state_names = rotors.state_names;
  info.partitions = rotors.partitions;
  info.default_partition = rotors.default_partition;
}

// The summary of SPEC 1.7 (the default output above 16 vehicles).
void AttachSwarmSummary(Problem& problem, std::shared_ptr<const Swarm> sys) {
  problem.set_summary(
      SwarmSummaryColumns(),
      [sys](double t, const Eigen::VectorXd& y) {
        const SwarmSummary s = sys->Summarise(t, y);
        Eigen::VectorXd row(6);
        row << s.cx, s.cy, s.cz, s.formation_error, s.max_abs_phi, s.max_abs_theta;
        return row;
      },
      /*by_default=*/SwarmSummaryByDefault(sys->vehicles()));
}

ModelInfo SwarmModel() {
  ModelInfo m = QuadrotorModel();  // the vehicle's airframe, gains, partitions, scenarios
  m.name = "swarm";
  m.capabilities = {.reference = true, .sparse_jacobian = true};
  m.description = "N closed-loop quadrotors in a ring-coupled formation (SPEC 1.7), "
                  "vehicle-major state x.0 ... r.0, x.1 ...";
  const SwarmParams d;
  for (auto kv : NamedValues{{"N", d.N}, {"K", d.K}, {"k_c", d.k_c}, {"d", d.d},
                             {"active", d.active}, {"seed", d.seed}})
    m.params.push_back(kv);
  // The rotor parameters of SPEC 1.6 (vehicle = rotors; from the airframe, as there).
  for (auto kv : NamedValues{{"l", 0}, {"kT", 0}, {"kQ", 0}, {"w_max", 0}, {"tau_m", 0}})
    m.params.push_back(kv);
  for (const char* k : {"l", "kT", "kQ", "w_max", "tau_m"}) m.positive.push_back(k);
  m.choice_params = {{"vehicle", {"quadrotor", "rotors"}}};
  m.specialise = SpecialiseSwarm;
  m.block_state_names = m.state_names;
  m.state_names = SwarmStateNames(d.N);
  m.blocks = [](const std::map<std::string, double>& p) { return static_cast<int>(Get(p, "N")); };
  m.check_params = [](const std::map<std::string, double>& p) { SwarmParamsOf(p); };
  m.default_initial = [](const ProblemSpec& s) -> Eigen::VectorXd {
    return Swarm(AirframeFromParams(s.params), GainsFromMap(s.controller), s.reference,
                 SwarmParamsOf(s))
        .InitialState();
  };
  m.build = [](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto sys = std::make_shared<Swarm>(AirframeFromParams(s.params), GainsFromMap(s.controller),
                                       s.reference, SwarmParamsOf(s));
    auto problem = std::make_unique<TypedProblem<kDynamic>>(s, sys);
    AttachSwarmSummary(*problem, sys);
    return problem;
  };
  return m;
}

}  // namespace

SwarmParams SwarmParamsFromSpec(const ProblemSpec& spec) { return SwarmParamsOf(spec); }

std::vector<std::string> SwarmSummaryColumns() {
  return {"centroid_x", "centroid_y", "centroid_z", "formation_error", "max_abs_phi", "max_abs_theta"};
}

bool SwarmSummaryByDefault(int vehicles) { return vehicles > 16; }

Registry Registry::BuiltIn() {
  Registry r;
  // Airframes (sorted).  ardrone2: the AR.Drone 2.0 of tum_simulator, the vehicle the
  // paper flew in section 6 (mass and inertia of its URDF, quadrotor_base.urdf.xacro;
  // the URDF has no drag term, so cd is Table 1's).  bebop2: the paper's Table 1
  // (Parrot Bebop 2).
  const Airframe bebop2;
  r.AddAirframe("ardrone2", {{"m", 1.477}, {"Ixx", 0.01152}, {"Iyy", 0.01152},
                             {"Izz", 0.0218}, {"cd", bebop2.cd}, {"g", bebop2.g}});
  // bebop2 also carries the rotor parameters of SPEC 1.6 (plausible, not measured).
  const RotorParams rotors;
  r.AddAirframe("bebop2", {{"m", bebop2.m}, {"Ixx", bebop2.Ixx}, {"Iyy", bebop2.Iyy},
                           {"Izz", bebop2.Izz}, {"cd", bebop2.cd}, {"g", bebop2.g},
                           {"l", rotors.l}, {"kT", rotors.kT}, {"kQ", rotors.kQ},
                           {"w_max", rotors.w_max}, {"tau_m", rotors.tau_m}});
  // Models (sorted).
  r.AddModel(BrusselatorModel());
  r.AddModel(KprModel());
  r.AddModel(KprChirpModel());
  r.AddModel(Linear2Model());
  r.AddModel(QuadrotorModel());
  r.AddModel(RotorsModel());
  r.AddModel(SwarmModel());
  r.AddModel(TwoWayCoupleModel());
  return r;
}

namespace {

template <class Items, class NameOf>
std::vector<std::string> NamesOf(const Items& items, NameOf name_of) {
  std::vector<std::string> v;
  for (const auto& item : items) v.push_back(name_of(item));
  return v;
}

// The first name listed twice, or "".
std::string Duplicate(std::vector<std::string> names) {
  std::sort(names.begin(), names.end());
  auto it = std::adjacent_find(names.begin(), names.end());
  return it == names.end() ? "" : *it;
}

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Everything AddModel checks without running the model's code.
void ValidateModelInfo(const ModelInfo& info, const std::vector<std::string>& registered) {
  const std::string f = "models." + info.name + ".";
  if (info.name.empty()) throw InputError("models.name: empty (a model needs a name)");
  if (Contains(registered, info.name))
    throw InputError(fmt::format("models.name: '{}' is already registered (registered: {})",
                                 info.name, fmt::join(registered, ", ")));
  const bool block = !info.block_state_names.empty();
  const std::vector<std::string>& names = block ? info.block_state_names : info.state_names;
  const std::string names_field = block ? "block_state_names" : "state_names";
  if (names.empty()) throw InputError(f + names_field + ": empty (a model needs states)");
  if (const std::string d = Duplicate(names); !d.empty())
    throw InputError(fmt::format("{}{}: '{}' listed twice", f, names_field, d));
  if (block && !info.blocks)
    throw InputError(f + "blocks: missing (a model with block_state_names needs the number "
                         "of blocks)");
  if (!info.build)
    throw InputError(f + "build: missing (the factory that makes the Problem, e.g. "
                         "std::make_unique<TypedProblem<N>>(spec, system))");

  const std::vector<std::string> parts = NamesOf(info.partitions, [](auto& p) { return p.first; });
  if (const std::string d = Duplicate(parts); !d.empty())
    throw InputError(fmt::format("{}partitions: '{}' listed twice", f, d));
  for (const auto& [pname, fast] : info.partitions)
    MakePartition(pname, fast, names, f + "partitions." + pname);
  // The default may be a component partition or one of the model's additive splits.
  if (const std::vector<std::string> all = AllPartitionNames(info); !Contains(all, info.default_partition))
    ThrowUnknownChoice(f + "default_partition", info.default_partition, all);

  if (const std::string d = Duplicate(NamesOf(info.splits, [](auto& s) { return s.first; })); !d.empty())
    throw InputError(fmt::format("{}splits: '{}' listed twice", f, d));

  const std::vector<std::string> scenarios = NamesOf(info.scenarios, [](auto& sc) { return sc.name; });
  if (const std::string d = Duplicate(scenarios); !d.empty())
    throw InputError(fmt::format("{}scenarios: '{}' listed twice", f, d));
  for (const ScenarioInfo& sc : info.scenarios) {
    const std::string g = f + "scenarios." + sc.name + ".";
    for (const auto& [state, value] : sc.initial)
      if (!Contains(names, state)) ThrowUnknownChoice(g + "initial", state, names);
    if (!(sc.t_final > sc.t0))
      throw InputError(fmt::format("{}t_final: must be > t0 = {} (got {})", g, sc.t0, sc.t_final));
    if (!(sc.output_dt > 0))
      throw InputError(fmt::format("{}output_dt: must be > 0 (got {})", g, sc.output_dt));
    if (info.capabilities.reference && !sc.reference)
      throw InputError(g + "reference: missing (the model has capability reference)");
    if (!info.capabilities.reference && sc.reference)
      throw InputError(g + "reference: given, but the model has no capability reference "
                           "(set capabilities.reference = true)");
  }
  if (!Contains(scenarios, info.default_scenario))
    ThrowUnknownChoice(f + "default_scenario", info.default_scenario, scenarios);

  std::vector<std::string> keys = NamesOf(info.params, [](auto& p) { return p.first; });
  if (const std::string d = Duplicate(keys); !d.empty())
    throw InputError(fmt::format("{}params: '{}' listed twice", f, d));
  for (const auto& [k, v] : info.controller) keys.push_back(k);
  for (const std::string& k : info.positive)
    if (!Contains(keys, k)) ThrowUnknownChoice(f + "positive", k, keys);
  for (const auto& [key, valid] : info.choice_params)
    if (valid.empty())
      throw InputError(fmt::format("{}choice_params.{}: no valid names", f, key));
}

}  // namespace

std::vector<std::string> ModelStateNames(const ModelInfo& info,
                                         const std::map<std::string, double>& params) {
  if (info.block_state_names.empty()) return info.state_names;
  const int blocks = info.blocks(ParamsWithDefaults(info, params));
  std::vector<std::string> names;
  for (int b = 0; b < blocks; ++b)
    for (const auto& n : info.block_state_names) names.push_back(fmt::format("{}.{}", n, b));
  return names;
}

namespace {

// The declared sparse structures against the functions they differentiate, at the
// initial state (issue 36 item 6): the model's JacobianSparsity() and its splits'
// sparse dfF/dy and dfS/dy, each of the system's size and missing no non-zero that
// central differences find (ProbeSparseJacobian; values are CheckModel's business).
// A dynamic-size system only (the sparse structures of PDE-sized models and swarms).
void CheckSparsePatterns(const ModelInfo& info, const TypedProblem<kDynamic>& problem) {
  const OdeSystem<kDynamic>& system = problem.system();
  const int n = system.dim();
  const double t0 = problem.t0();
  const Eigen::VectorXd y0 = problem.initial_state();
  auto probe = [&](const std::string& what, const SparsityPattern& pattern, auto values_fn,
                   auto eval) {
    std::vector<double> values(static_cast<size_t>(std::max(0, pattern.nnz())), 0.0);
    if (pattern.n == n) values_fn(values.data());
    const std::string why = ProbeSparseJacobian<kDynamic>("models." + info.name + "." + what,
                                                          pattern, values, eval, n, t0, y0, false);
    if (!why.empty()) throw InputError(why);
  };
  const ComponentSet all = ComponentSet::All(n);
  if (system.has_sparse_jacobian())
    probe(
        "capabilities.sparse_jacobian: JacobianSparsity()", system.JacobianSparsity(),
        [&](double* v) { system.EvaluateJacobianValues(t0, y0, v); },
        [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) { system.Evaluate(t0, y, all, out); });
  for (const AdditiveSplit<kDynamic>* split : system.additive_splits()) {
    if (split == nullptr) continue;
    if (split->has_sparse_fast_jacobian())
      probe(
          "splits." + split->name() + ": FastJacobianSparsity()", split->FastJacobianSparsity(),
          [&](double* v) { split->FastJacobianValues(t0, y0, v); },
          [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) { split->Fast(t0, y, out); });
    if (split->has_sparse_slow_jacobian())
      probe(
          "splits." + split->name() + ": SlowJacobianSparsity()", split->SlowJacobianSparsity(),
          [&](double* v) { split->SlowJacobianValues(t0, y0, v); },
          [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) { split->Slow(t0, y, out); });
    if (split->has_slow_parts() && split->has_sparse_slow_implicit_jacobian())
      probe(
          "splits." + split->name() + ": SlowImplicitJacobianSparsity()",
          split->SlowImplicitJacobianSparsity(),
          [&](double* v) { split->SlowImplicitJacobianValues(t0, y0, v); },
          [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) { split->SlowImplicit(t0, y, out); });
  }
}

// What the entry declares against what its trial build has, one line each: the
// additive splits by name (a listed split the system lacks would only fail when a run
// selects it; an unlisted one could never be selected), and the capabilities a
// solver is chosen by (sparse_jacobian: the sparse linear solvers; imex_split: the
// IMEX couplings).
void CheckDeclaredAgainstSystem(const ModelInfo& info, const Problem& problem) {
  const std::string f = "models." + info.name + ".";
  const std::vector<std::string> built = problem.additive_split_names();
  const std::vector<std::string> listed = NamesOf(info.splits, [](auto& s) { return s.first; });
  const std::string system_splits = built.empty() ? "none" : fmt::format("{}", fmt::join(built, ", "));
  for (const std::string& name : listed)
    if (!Contains(built, name))
      throw InputError(fmt::format("{}splits: '{}' is not an additive split of the built system "
                                   "(its additive_splits(): {})",
                                   f, name, system_splits));
  for (const std::string& name : built)
    if (!Contains(listed, name))
      throw InputError(fmt::format("{}splits: the built system's additive split '{}' is not listed "
                                   "(list every name of its additive_splits(): {})",
                                   f, name, system_splits));
  // The sparse flag of a dynamic-size system (a PDE's, the swarm's) as the system says
  // it; a fixed-size system is seen through DynamicSystemView, which does not forward
  // the flag, so its declaration is taken as given.
  const auto system = problem.DynamicSystem();
  const TypedProblem<kDynamic>* dynamic = AsTyped<kDynamic>(problem);
  const bool sparse =
      dynamic ? dynamic->system().has_sparse_jacobian() : info.capabilities.sparse_jacobian;
  auto check = [&](const char* capability, bool declared, bool has, const char* what) {
    if (declared != has)
      throw InputError(fmt::format("{}capabilities.{}: declared {} but the built system's {} is {} "
                                   "(set capabilities.{} = {})",
                                   f, capability, declared, what, has, capability, has));
  };
  check("sparse_jacobian", info.capabilities.sparse_jacobian, sparse, "has_sparse_jacobian()");
  check("imex_split", info.capabilities.imex_split, system->imex_explicit_part() != nullptr,
        "imex_explicit_part() != nullptr");
  if (dynamic != nullptr) CheckSparsePatterns(info, *dynamic);
}

}  // namespace

void Registry::AddModel(ModelInfo info) {
  ValidateModelInfo(info, model_names());
  const std::string name = info.name;
  auto it = std::lower_bound(models_.begin(), models_.end(), name,
                             [](const ModelInfo& m, const std::string& n) { return m.name < n; });
  models_.insert(it, std::move(info));
  // A trial build at the defaults runs the model's own code (default_initial,
  // check_params, build) and checks the built problem's states against state_names.
  try {
    const Config config = ParseConfig(*this, toml::table{{"model", name}});
    const auto problem = BuildProblem(*this, config);
    CheckDeclaredAgainstSystem(model(name), *problem);
  } catch (const std::exception& e) {
    models_.erase(std::find_if(models_.begin(), models_.end(),
                               [&](const ModelInfo& m) { return m.name == name; }));
    const std::string what = e.what();
    throw InputError(what.starts_with("models.") ? what
                                                 : fmt::format("models.{}: at the defaults: {}", name, what));
  }
}

void Registry::AddAirframe(const std::string& name, NamedValues params) {
  airframes_[name] = std::move(params);
}

std::vector<std::string> Registry::model_names() const {
  std::vector<std::string> v;
  for (const auto& m : models_) v.push_back(m.name);
  return v;
}

const ModelInfo& Registry::model(const std::string& name) const {
  for (const auto& m : models_)
    if (m.name == name) return m;
  ThrowUnknownChoice("model", name, model_names());
}

ModelInfo& Registry::mutable_model(const std::string& name) {
  return const_cast<ModelInfo&>(model(name));
}

std::vector<std::string> Registry::airframe_names() const {
  std::vector<std::string> v;
  for (const auto& [name, _] : airframes_) v.push_back(name);
  return v;
}

const NamedValues& Registry::airframe(const std::string& name) const {
  auto it = airframes_.find(name);
  if (it == airframes_.end()) ThrowUnknownChoice("airframe", name, airframe_names());
  return it->second;
}

std::vector<std::string> Registry::partition_names(const std::string& model_name) const {
  std::vector<std::string> v;
  for (const auto& p : model(model_name).partitions) v.push_back(p.first);
  return v;
}

Partition Registry::partition(const std::string& model_name, const std::string& name) const {
  return partition(model_name, name, {});
}

Partition Registry::partition(const std::string& model_name, const std::string& name,
                              const std::map<std::string, double>& params) const {
  return partition(model_name, name, params, {});
}

Partition Registry::partition(const std::string& model_name, const std::string& name,
                              const std::map<std::string, double>& params,
                              const std::map<std::string, std::string>& choices) const {
  const ModelInfo m = SpecialisedModel(model(model_name), choices);
  for (const auto& [pname, fast] : m.partitions)
    if (pname == name) return ModelPartition(m, pname, fast, params);
  for (const auto& [sname, _] : m.splits)
    if (name == std::string(kSplitPrefix) + sname)
      return AdditiveSplitPartition(sname, static_cast<int>(m.state_names.size()));
  ThrowUnknownChoice("partition", name, AllPartitionNames(m));
}

std::vector<std::string> SplitPartitionNames(const ModelInfo& info) {
  std::vector<std::string> names;
  for (const auto& [name, _] : info.splits) names.push_back(std::string(kSplitPrefix) + name);
  return names;
}

std::vector<std::string> AllPartitionNames(const ModelInfo& info) {
  std::vector<std::string> names;
  for (const auto& [name, _] : info.partitions) names.push_back(name);
  for (auto& n : SplitPartitionNames(info)) names.push_back(std::move(n));
  return names;
}

ModelInfo SpecialisedModel(const ModelInfo& info,
                           const std::map<std::string, std::string>& choices) {
  ModelInfo m = info;
  if (m.specialise) m.specialise(choices, m);
  return m;
}

std::map<std::string, double> ParamsWithDefaults(const ModelInfo& info,
                                                 const std::map<std::string, double>& params) {
  std::map<std::string, double> all(info.params.begin(), info.params.end());
  for (const auto& [k, v] : params) all[k] = v;
  return all;
}

// A block model's partition: the one-block partition's fast states in every block
// (vehicle i's component c is n i + c).
Partition ModelPartition(const ModelInfo& info, const std::string& name,
                         const std::vector<std::string>& fast_states,
                         const std::map<std::string, double>& params, const std::string& field) {
  if (info.block_state_names.empty())
    return MakePartition(name, fast_states, info.state_names, field);
  const Partition one = MakePartition(name, fast_states, info.block_state_names, field);
  const int blocks = info.blocks(ParamsWithDefaults(info, params));
  Partition lifted{name, one.dim * blocks, {}};
  for (int b = 0; b < blocks; ++b)
    for (int c = 0; c < one.dim; ++c)
      if (one.is_fast(c)) lifted.fast.insert(one.dim * b + c);
  return lifted;
}

void Registry::AddPartition(const std::string& model_name, const std::string& name,
                            const std::vector<std::string>& fast_states) {
  ModelInfo& m = mutable_model(model_name);
  ModelPartition(m, name, fast_states, {});  // validates the names
  auto& parts = m.partitions;
  auto it = std::find_if(parts.begin(), parts.end(), [&](auto& p) { return p.first == name; });
  if (it != parts.end()) {
    it->second = fast_states;
    return;
  }
  auto pos = std::lower_bound(parts.begin(), parts.end(), name,
                              [](const auto& p, const std::string& n) { return p.first < n; });
  parts.insert(pos, {name, fast_states});
}

std::vector<std::string> Registry::scenario_names(const std::string& model_name) const {
  std::vector<std::string> v;
  for (const auto& s : model(model_name).scenarios) v.push_back(s.name);
  return v;
}

const ScenarioInfo& Registry::scenario(const std::string& model_name,
                                       const std::string& name) const {
  for (const auto& s : model(model_name).scenarios)
    if (s.name == name) return s;
  ThrowUnknownChoice("scenario", name, scenario_names(model_name));
}

Airframe AirframeFromParams(const std::map<std::string, double>& p) {
  return Airframe{Get(p, "m"), Get(p, "Ixx"), Get(p, "Iyy"), Get(p, "Izz"), Get(p, "cd"),
                  Get(p, "g")};
}

CascadeGains GainsFromMap(const std::map<std::string, double>& k) {
  auto g = [&](const char* key) {
    auto it = k.find(key);
    if (it == k.end()) throw InputError(std::string("controller.") + key + ": missing");
    return it->second;
  };
  return CascadeGains{g("kp_xy"), g("kd_xy"), g("kp_z"),   g("kd_z"),
                      g("k_att"), g("k_yaw"), g("k_rate"), g("alpha_max")};
}

std::vector<std::string> IndexedNames(const std::string& prefix, int first, int end) {
  if (prefix.empty()) throw InputError("IndexedNames: empty prefix (a name needs letters)");
  if (end < first)
    throw InputError(fmt::format("IndexedNames: end = {} is below first = {}", end, first));
  std::vector<std::string> names;
  names.reserve(static_cast<size_t>(end - first));
  for (int i = first; i < end; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

// Used by config.cc when a model has no default_initial.
Eigen::VectorXd ScenarioInitialState(const ModelInfo& info, const ScenarioInfo& sc) {
  return ListedInitial(info, sc);
}

}  // namespace quadmr
