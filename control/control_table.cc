// The control application's [control] table (`quadmr study control`, `quadmr control`,
// Python's quadmr.control) read and checked (SPEC 6.2, 6.5) into the control
// application's settings (control/settings.h), every value given or default, the work
// bounded by the limits before any run.  It sits in control/, not studies/: the
// application's own entry points read it too, and a layer below the studies cannot
// reach up to their catalog.

#include "control/control_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <thread>

#include "core/errors.h"
#include "output/study_common.h"
#include "control/predictor_registry.h"
#include "control/vehicle_model.h"

namespace quadmr::control {

namespace {

// `extras = "none"` runs the paper's sweep only.
const char* const kNoExtras = "none";

// Values of [control] that resolve into the settings only once every key is read
// (names, scale factors, the loop's choice).
struct Raw {
  std::string mission = "step", loop = "p", derivative = "raw", vehicle = "tum";
  std::string vehicle_airframe, eq4 = "interval", partition = "paper";
  double mass_scale = 1.0, inertia_scale = 1.0, drag_scale = 1.0;
  std::vector<std::string> mismatch = {"ardrone2"};
  OuterLoopGains p;  // the P loop (k_*); the PD settings add kd_*
};

// A default grid, and the thinner one --quick uses (same code path, fewer points).
struct Thinned {
  std::vector<double> full, quick;
};
const Thinned kPaperDtm = {{0.05, 0.10, 0.15, 0.20, 0.25, 0.30},
                           {0.05, 0.10, 0.15, 0.20, 0.25, 0.30}};
const Thinned kWideDtm = {{0.35, 0.40, 0.50, 0.60, 0.80, 1.00},
                          {0.35, 0.40, 0.50, 0.60, 0.80, 1.00}};
const Thinned kLatencies = {{0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3}, {0.0, 0.1, 0.2, 0.3}};
const Thinned kRates = {{5, 10, 15, 20, 30, 40}, {5, 15, 40}};
// The predictors family's Delta t_m reaches twice the paper's largest, so that its best
// lies inside the grid at every latency; a best at the top still widens (WiderSweeps).
const Thinned kPredictorDtm = {{0.05, 0.1, 0.15, 0.2, 0.3, 0.45, 0.6}, {0.05, 0.15, 0.3, 0.6}};
const Thinned kPredictorLatencies = {{0.0, 0.05, 0.1, 0.2, 0.3}, {0.0, 0.1, 0.3}};
// H must divide dt_c = 0.025 s and Delta t_m = 0.15 s: 0.025 s is the coarsest.
const Thinned kCostH = {{0.001, 0.0025, 0.005, 0.0125, 0.025}, {0.0025, 0.005, 0.025}};

// Reads a key into a value whose current content is the default.
struct Reader {
  StudySettings& r;
  bool quick;
  ControlStudySettings& s;
  Raw& raw;
  void Num(const std::string& k, double& v) { v = r.Number(k, v); }
  // Counts with their true lower bound in the range message (CheckCounts says why).
  void Int(const std::string& k, int& v) {
    const int min = k == "seeds" || k == "predictor_seeds" ? 4 : k == "first_seed" ? 0 : 1;
    v = r.Integer(k, v, min);
  }
  void Str(const std::string& k, std::string& v) { v = r.String(k, v); }
  void Strs(const std::string& k, std::vector<std::string>& v) { v = r.Strings(k, v); }
  void Grid(const std::string& k, std::vector<double>& v, const Thinned& d) {
    v = r.Numbers(k, quick ? d.quick : d.full);
  }
  // A default that --quick thins (same code path, fewer points).
  template <class T>
  T Pick(T full, T quick_value) const {
    return quick ? quick_value : full;
  }
};

using R = Reader&;
using K = const std::string&;
struct Key {
  const char* name;
  void (*read)(R, K);
};

// Every key of [control], sorted, each with how it is read (the defaults are the
// structs' own initialisers unless given here; settings.h and the structs say what
// each means).
const std::vector<Key> kKeys = {
    {"alpha_max", [](R r, K k) { r.Num(k, r.s.base.onboard.alpha_max); }},
    {"controller", [](R r, K k) { r.Str(k, r.raw.loop); }},
    {"cost_H", [](R r, K k) { r.Grid(k, r.s.cost_H, kCostH); }},
    {"cost_latency", [](R r, K k) { r.Num(k, r.s.cost_latency); }},
    {"cost_seeds", [](R r, K k) { r.Int(k, r.s.cost_seeds = r.Pick(6, 2)); }},
    {"derivative", [](R r, K k) { r.Str(k, r.raw.derivative); }},
    {"derivative_tau", [](R r, K k) { r.Num(k, r.s.base.derivative.tau); }},
    {"drag_scale", [](R r, K k) { r.Num(k, r.raw.drag_scale); }},
    {"dropout", [](R r, K k) { r.Num(k, r.s.base.sensor.dropout); }},
    {"dt_c", [](R r, K k) { r.Num(k, r.s.base.dt_c); }},
    {"dt_m", [](R r, K k) { r.Grid(k, r.s.dt_m, kPaperDtm); }},
    {"eight_amplitude", [](R r, K k) { r.Num(k, r.s.base.mission.amplitude); }},
    {"eight_period", [](R r, K k) { r.Num(k, r.s.base.mission.period); }},
    {"eq4_horizon", [](R r, K k) { r.Str(k, r.raw.eq4); }},
    {"extras", [](R r, K k) { r.Strs(k, r.s.extras = ExtraFamilies()); }},
    {"extras_trace_dt", [](R r, K k) { r.Num(k, r.s.extras_trace_dt); }},
    {"first_seed", [](R r, K k) { r.Int(k, r.s.first_seed); }},
    {"hold_timeout", [](R r, K k) { r.Num(k, r.s.base.hold_timeout); }},
    {"inertia_scale", [](R r, K k) { r.Num(k, r.raw.inertia_scale); }},
    {"jitter", [](R r, K k) { r.Num(k, r.s.base.sensor.jitter); }},
    {"k_att", [](R r, K k) { r.Num(k, r.s.base.onboard.k_att); }},
    {"k_pred", [](R r, K k) { r.Num(k, r.s.base.paper.k_pred); }},
    {"k_psi", [](R r, K k) { r.Num(k, r.raw.p.k_psi); }},
    {"k_rate", [](R r, K k) { r.Num(k, r.s.base.onboard.k_rate); }},
    {"k_v", [](R r, K k) { r.Num(k, r.s.base.onboard.k_v); }},
    {"k_vz", [](R r, K k) { r.Num(k, r.s.base.onboard.k_vz); }},
    {"k_x", [](R r, K k) { r.Num(k, r.raw.p.k_x); }},
    {"k_y", [](R r, K k) { r.Num(k, r.raw.p.k_y); }},
    {"k_z", [](R r, K k) { r.Num(k, r.raw.p.k_z); }},
    {"kd_psi", [](R r, K k) { r.Num(k, r.s.pd_gains.kd_psi); }},
    {"kd_x", [](R r, K k) { r.Num(k, r.s.pd_gains.kd_x); }},
    {"kd_y", [](R r, K k) { r.Num(k, r.s.pd_gains.kd_y); }},
    {"kd_z", [](R r, K k) { r.Num(k, r.s.pd_gains.kd_z); }},
    {"latencies", [](R r, K k) { r.Grid(k, r.s.latencies, kLatencies); }},
    {"latency", [](R r, K k) { r.Num(k, r.s.base.sensor.latency); }},
    {"mass_scale", [](R r, K k) { r.Num(k, r.raw.mass_scale); }},
    {"mismatch_airframes", [](R r, K k) { r.Strs(k, r.raw.mismatch); }},
    {"mission", [](R r, K k) { r.Str(k, r.raw.mission); }},
    {"missions",
     [](R r, K k) {
       r.Strs(k, r.s.missions = {"square", "figure-eight"});
     }},
    {"noise_angle", [](R r, K k) { r.Num(k, r.s.base.sensor.noise_angle); }},
    {"noise_position", [](R r, K k) { r.Num(k, r.s.base.sensor.noise_position); }},
    {"omega_max", [](R r, K k) { r.Num(k, r.s.base.onboard.omega_max); }},
    {"outage_duration", [](R r, K k) { r.Num(k, r.s.base.sensor.outage_duration); }},
    {"outage_start", [](R r, K k) { r.Num(k, r.s.base.sensor.outage_start); }},
    {"predictor_H", [](R r, K k) { r.Num(k, r.s.base.paper.H); }},
    {"predictor_dt_m", [](R r, K k) { r.Grid(k, r.s.predictor_dt_m, kPredictorDtm); }},
    {"predictor_latencies",
     [](R r, K k) { r.Grid(k, r.s.predictor_latencies, kPredictorLatencies); }},
    {"predictor_loops",
     [](R r, K k) {
       r.Strs(k, r.s.predictor_loops = {"p", "pd"});
     }},
    {"predictor_m", [](R r, K k) { r.Int(k, r.s.base.paper.m); }},
    {"predictor_missions",
     [](R r, K k) { r.Strs(k, r.s.predictor_missions = {"step", "figure-eight"}); }},
    {"predictor_partition", [](R r, K k) { r.Str(k, r.raw.partition); }},
    {"predictor_seeds", [](R r, K k) { r.Int(k, r.s.predictor_seeds = r.Pick(20, 6)); }},
    {"rate", [](R r, K k) { r.Num(k, r.s.base.sensor.rate); }},
    {"rates", [](R r, K k) { r.Grid(k, r.s.rates, kRates); }},
    {"reference_H", [](R r, K k) { r.Num(k, r.s.reference_H); }},
    {"replay_H", [](R r, K k) { r.Num(k, r.s.base.replay.H); }},
    {"replay_m", [](R r, K k) { r.Int(k, r.s.base.replay.m); }},
    {"scatter_height", [](R r, K k) { r.Num(k, r.s.scatter.height); }},
    {"scatter_offset", [](R r, K k) { r.Num(k, r.s.scatter.offset); }},
    {"scatter_position", [](R r, K k) { r.Num(k, r.s.scatter.position); }},
    {"scatter_step_max", [](R r, K k) { r.Num(k, r.s.scatter.step_max); }},
    {"scatter_step_min", [](R r, K k) { r.Num(k, r.s.scatter.step_min); }},
    {"scatter_velocity", [](R r, K k) { r.Num(k, r.s.scatter.velocity); }},
    {"scatter_yaw", [](R r, K k) { r.Num(k, r.s.scatter.yaw); }},
    {"seeds", [](R r, K k) { r.Int(k, r.s.seeds = r.Pick(30, 6)); }},
    {"square_leg_time", [](R r, K k) { r.Num(k, r.s.base.mission.leg_time); }},
    {"square_side", [](R r, K k) { r.Num(k, r.s.base.mission.side); }},
    {"start_psi", [](R r, K k) { r.Num(k, r.s.base.mission.psi0); }},
    {"start_x", [](R r, K k) { r.Num(k, r.s.base.mission.x0); }},
    {"start_y", [](R r, K k) { r.Num(k, r.s.base.mission.y0); }},
    {"start_z", [](R r, K k) { r.Num(k, r.s.base.mission.z0); }},
    {"step_time", [](R r, K k) { r.Num(k, r.s.base.mission.step_time); }},
    {"step_x", [](R r, K k) { r.Num(k, r.s.base.mission.step_x); }},
    {"t_final", [](R r, K k) { r.Num(k, r.s.base.t_final); }},
    {"threads", [](R r, K k) { r.Int(k, r.s.threads); }},
    {"trace_dt", [](R r, K k) { r.Num(k, r.s.base.trace_dt); }},
    {"vehicle", [](R r, K k) { r.Str(k, r.raw.vehicle); }},
    {"vehicle_airframe", [](R r, K k) { r.Str(k, r.raw.vehicle_airframe); }},
    {"vehicle_h", [](R r, K k) { r.Num(k, r.s.base.vehicle_h); }},
    {"vxy_max", [](R r, K k) { r.Num(k, r.s.base.onboard.vxy_max); }},
    {"vz_max", [](R r, K k) { r.Num(k, r.s.base.onboard.vz_max); }},
    {"wide_dt_m", [](R r, K k) { r.Grid(k, r.s.wide_dt_m, kWideDtm); }},
};

Airframe ScaledAirframe(Airframe a, double mass, double inertia, double drag) {
  a.m *= mass;
  a.Ixx *= inertia;
  a.Iyy *= inertia;
  a.Izz *= inertia;
  a.cd *= drag;
  return a;
}

Airframe RegistryAirframe(const Registry& registry, const std::string& name,
                          const std::map<std::string, double>& overrides) {
  std::map<std::string, double> params;
  for (const auto& [k, v] : registry.airframe(name)) params[k] = v;
  for (const auto& [k, v] : overrides) params[k] = v;
  return AirframeFromParams(params);
}

}  // namespace

namespace {

void CheckCounts(const ControlStudySettings& s) {
  if (s.seeds < 4)
    throw InputError(fmt::format(
        "{}: must be >= 4 (half the seeds choose the best setting, the other half test it, "
        "and the t-test needs two runs in each; got {})",
        ControlField("seeds"), s.seeds));
  if (s.first_seed < 0) throw InputError(fmt::format("{}: must be >= 0", ControlField("first_seed")));
  if (s.threads < 1) throw InputError(fmt::format("{}: must be >= 1", ControlField("threads")));
  if (s.predictor_seeds < 4)
    throw InputError(fmt::format("{}: must be >= 4 (two selection and two test runs; got {})",
                                 ControlField("predictor_seeds"), s.predictor_seeds));
  if (s.cost_seeds < 1) throw InputError(fmt::format("{}: must be >= 1", ControlField("cost_seeds")));
  for (double h : s.cost_H)
    if (!(h > 0)) throw InputError(fmt::format("{}[]: must be > 0 (got {})", ControlField("cost_H"), h));
  const Mission& mi = s.base.mission;
  if (!(mi.leg_time > 0)) throw InputError(ControlField("square_leg_time") + ": must be > 0");
  if (!(mi.period > 0)) throw InputError(ControlField("eight_period") + ": must be > 0");
}

// The named choices and what they resolve into.
void ResolveChoices(const Registry& registry, const Config& config, const Raw& raw,
                    ControlStudySettings& s) {
  ExperimentOptions& o = s.base;
  o.mission.kind = ChoiceFromName(kMissionKinds, ControlField("mission"), raw.mission);
  // PD gains: a damping ratio near 0.5 on the linearised tilt vehicle (x'' = g theta,
  // theta = k_x e_x - kd_x x'), the same kd on the tum vehicle; k_* shared with P.
  const OuterLoopGains kd = s.pd_gains;
  s.pd_gains = raw.p;
  s.pd_gains.kd_x = kd.kd_x;
  s.pd_gains.kd_y = kd.kd_y;
  s.pd_gains.kd_z = kd.kd_z;
  s.pd_gains.kd_psi = kd.kd_psi;
  if (raw.loop != "p" && raw.loop != "pd")
    ThrowUnknownChoice(ControlField("controller"), raw.loop, {"p", "pd"});
  o.gains = raw.loop == "pd" ? s.pd_gains : raw.p;
  if (raw.derivative != "raw" && raw.derivative != "filtered")
    ThrowUnknownChoice(ControlField("derivative"), raw.derivative, {"filtered", "raw"});
  o.derivative.filtered = raw.derivative == "filtered";
  o.interface = ChoiceFromName(kVehicleInterfaces, ControlField("vehicle"), raw.vehicle);
  o.nominal_airframe = RegistryAirframe(registry, config.airframe, config.params);
  const Airframe vehicle_base = raw.vehicle_airframe.empty()
                                    ? o.nominal_airframe
                                    : RegistryAirframe(registry, raw.vehicle_airframe, {});
  o.vehicle_airframe =
      ScaledAirframe(vehicle_base, raw.mass_scale, raw.inertia_scale, raw.drag_scale);
  o.paper.horizon = ChoiceFromName(kEq4Horizons, ControlField("eq4_horizon"), raw.eq4);
  o.partition = registry.partition("quadrotor", raw.partition);
  for (const auto& name : raw.mismatch)
    s.mismatches.emplace_back(name, RegistryAirframe(registry, name, {}));
}

void CheckLists(const ControlStudySettings& s) {
  std::vector<std::string> valid_extras = ExtraFamilies();
  valid_extras.push_back(kNoExtras);
  for (const auto& f : s.extras)
    if (std::find(valid_extras.begin(), valid_extras.end(), f) == valid_extras.end())
      ThrowUnknownChoice(ControlField("extras") + "[]", f, valid_extras);
  for (const auto& m : s.missions) ChoiceFromName(kMissionKinds, ControlField("missions") + "[]", m);
  for (const auto& m : s.predictor_missions)
    ChoiceFromName(kMissionKinds, ControlField("predictor_missions") + "[]", m);
  for (const auto& l : s.predictor_loops)
    if (l != "p" && l != "pd") ThrowUnknownChoice(ControlField("predictor_loops") + "[]", l, {"p", "pd"});
}

// The airframe names of [control] are checked as its fields (issue 26: a bad
// mismatch_airframes entry was reported as "airframe: unknown value").
void CheckAirframeNames(const Registry& registry, const Raw& raw) {
  const std::vector<std::string> valid = registry.airframe_names();
  const auto known = [&](const std::string& n) {
    return std::find(valid.begin(), valid.end(), n) != valid.end();
  };
  std::vector<std::string> seen;
  for (const auto& name : raw.mismatch) {
    if (!known(name)) ThrowUnknownChoice(ControlField("mismatch_airframes") + "[]", name, valid);
    if (std::find(seen.begin(), seen.end(), name) != seen.end())
      throw InputError(fmt::format("{}: '{}' listed twice", ControlField("mismatch_airframes"), name));
    seen.push_back(name);
  }
  if (!raw.vehicle_airframe.empty() && !known(raw.vehicle_airframe))
    ThrowUnknownChoice(ControlField("vehicle_airframe"), raw.vehicle_airframe, valid);
}

// Settings that validate one by one but mean nothing in the run (issue 26): a step
// after the run's end never happens, so every setting would track a constant
// reference (a value listed twice is refused by StudySettings).
void CheckMeaning(const ControlStudySettings& s) {
  const Mission& mi = s.base.mission;
  if (!(mi.step_time >= 0 && mi.step_time < s.base.t_final))
    throw InputError(fmt::format("{}: must be in [0, control.t_final = {}) so that the step "
                                 "happens within the run (got {})",
                                 ControlField("step_time"), s.base.t_final, mi.step_time));
}

// SPEC 6.5: the work bounded before it starts. Every setting runs its seeds (the
// predictors family its own count, the cost runs cost_seeds), each run at least
// t_final / vehicle_h vehicle steps: the product against limits.max_steps, counted in
// doubles so that no count overflows.
void RequireRunsWithinLimits(const Limits& limits, const ControlStudySettings& s,
                             const std::vector<Setting>& main, const std::vector<Setting>& extra,
                             const std::vector<Setting>& cost) {
  double runs = static_cast<double>(main.size()) * s.seeds;
  for (const auto& x : extra) runs += x.seeds > 0 ? x.seeds : s.seeds;
  runs += static_cast<double>(cost.size()) * s.cost_seeds;
  const double steps_per_run = s.base.vehicle_h > 0 ? s.base.t_final / s.base.vehicle_h : 1.0;
  limits.RequireSteps(
      runs * steps_per_run,
      fmt::format("control runs ({} settings x control.seeds + {} beyond the paper x their "
                  "seeds (control.predictor_seeds for the predictors family) + {} x "
                  "control.cost_seeds = {:.3g} runs) x control.t_final / control.vehicle_h",
                  main.size(), extra.size(), cost.size(), runs));
}

}  // namespace

const std::vector<std::string>& ControlSettingsKeys() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Key& key : kKeys) v.emplace_back(key.name);
    return v;
  }();
  return names;
}

namespace {

// SPEC 1.6's rotor parameters of the vehicle: the airframe's, overridden by [params].
RotorParams VehicleRotors(const Registry& registry, const Config& config) {
  std::map<std::string, double> p;
  for (const auto& [k, v] : registry.airframe(config.airframe)) p[k] = v;
  for (const auto& [k, v] : config.params) p[k] = v;
  auto get = [&](const char* key) {
    const auto it = p.find(key);
    if (it == p.end())
      throw InputError(fmt::format("params.{}: the vehicle model quadrotor-rotors needs it and "
                                   "airframe '{}' has none (set params.{} or use airframe bebop2)",
                                   key, config.airframe, key));
    return it->second;
  };
  return RotorParams{get("l"), get("kT"), get("kQ"), get("w_max"), get("tau_m")};
}

// [control] read, checked and resolved.  `study`: the study runs every setting, so its
// whole work is bounded and every setting validated here; the control application
// (ParseControlRun) runs one setting and bounds that itself.
ControlStudySettings ReadControlTable(const Registry& registry, const Config& config, bool quick,
                                      bool study) {
  StudySettings r(config, "control", ControlSettingsKeys());
  ControlStudySettings s;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  s.threads = std::min(2, cores);
  s.pd_gains.kd_x = 0.3;
  s.pd_gains.kd_y = 0.1;
  Raw raw;
  Reader reader{r, quick, s, raw};
  for (const Key& key : kKeys) key.read(reader, key.name);
  CheckCounts(s);
  // Work bounded before it starts (SPEC 6.5): threads, and the vehicle's steps.
  config.limits.RequireThreads(s.threads, ControlField("threads"));
  if (study && s.base.vehicle_h > 0)
    config.limits.RequireSteps(s.seeds * s.base.t_final / s.base.vehicle_h,
                               "control.seeds x control.t_final / control.vehicle_h");
  CheckAirframeNames(registry, raw);
  ResolveChoices(registry, config, raw, s);
  CheckLists(s);
  CheckMeaning(s);
  s.table_values = r.resolved();
  if (!study) return s;
  // The study flies the config's model when the application has an onboard vehicle for
  // it (quadrotor-rotors: SPEC 1.6's rotors under the onboard loops).  Any other model
  // with an airframe (`study all --set model=swarm`) leaves the default quadrotor flying,
  // and the study says so, rather than failing the other studies' run.
  const auto& vehicles = VehicleModelNames();
  if (std::find(vehicles.begin(), vehicles.end(), config.model) != vehicles.end()) {
    CheckVehicleModel(registry, config.model, "model");
    s.base.vehicle_model = config.model;
    if (config.model == "quadrotor-rotors") s.base.vehicle_rotors = VehicleRotors(registry, config);
  } else {
    s.vehicle_note = fmt::format(
        "model '{}' has no onboard vehicle in the control application (vehicle models: {}); "
        "the study flies {}",
        config.model, fmt::join(vehicles, ", "), s.base.vehicle_model);
  }
  const std::vector<Setting> main = s.MainSettings(), extra = s.ExtraSettings(),
                             cost = s.CostSettings();
  RequireRunsWithinLimits(config.limits, s, main, extra, cost);
  // Every setting is validated up front, so that a bad value fails before any run.
  for (const auto* list : {&main, &extra, &cost})
    for (const auto& setting : *list) ValidateExperimentOptions(setting.options, kControlPrefix);
  return s;
}

}  // namespace

ControlStudySettings ParseControlSettings(const Registry& registry, const Config& config,
                                          bool quick) {
  return ReadControlTable(registry, config, quick, /*study=*/true);
}

namespace {

// The top-level keys of a config that stay there (simulate's); every other top-level
// key of a control-run table is a [control] key.
const std::vector<std::string> kRunConfigKeys = {"airframe", "limits", "model", "params"};

// A value as a message shows it: a string quoted, a number as it is, else its type.
std::string NodeText(const toml::node& node) {
  if (const auto* v = node.as_string()) return "'" + v->get() + "'";
  if (const auto v = node.value<double>(); v && node.is_number()) return fmt::format("{}", *v);
  if (node.is_boolean()) return "a boolean";
  if (node.is_array()) return "an array";
  if (node.is_table()) return "a table";
  return "a value of another type";
}

// Takes `key` out of the top level or [control] (the top level wins when both have it).
std::optional<toml::node_view<toml::node>> Take(toml::table& table, toml::table& control,
                                                const std::string& key, toml::table& kept) {
  for (toml::table* t : {&control, &table}) {
    if (auto* node = t->get(key)) {
      kept.insert_or_assign(key, *node);
      t->erase(key);
    }
  }
  if (kept.contains(key)) return kept[key];
  return std::nullopt;
}

int TakeCount(toml::table& table, toml::table& control, const std::string& key, int fallback,
              int min, toml::table& kept) {
  const auto node = Take(table, control, key, kept);
  if (!node) return fallback;
  const std::optional<std::int64_t> v = node->value_exact<std::int64_t>();
  if (!v || *v < min || *v > 1000000)
    throw InputError(fmt::format("{}: must be an integer in [{}, 1000000] (got {})", key, min,
                                 EchoValue(NodeText(*node->node()))));
  return static_cast<int>(*v);
}


}  // namespace

const std::vector<std::string>& ControlRunExperimentKeys() {
  // The study's sweeps, families, their counts and ranges: not one experiment's.
  static const std::vector<std::string> study_only = {
      "cost_H", "cost_latency", "cost_seeds", "dt_m", "extras", "extras_trace_dt", "latencies",
      "mismatch_airframes", "missions", "predictor_dt_m", "predictor_latencies",
      "predictor_loops", "predictor_missions", "predictor_seeds", "rates", "reference_H",
      "scatter_height", "scatter_offset", "scatter_position", "scatter_step_max",
      "scatter_step_min", "scatter_velocity", "scatter_yaw", "seeds", "wide_dt_m"};
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> v;
    for (const auto& k : ControlSettingsKeys())
      if (std::find(study_only.begin(), study_only.end(), k) == study_only.end()) v.push_back(k);
    return v;
  }();
  return keys;
}

const std::vector<std::string>& ControlRunKeys() {
  static const std::vector<std::string> keys = {"airframe", "dt_m",   "limits", "model",
                                                "params",   "predictor", "seeds"};
  return keys;
}

namespace {

// ParseControlRun's work; `moved` receives the top-level keys it read as [control]'s.
ControlRunOptions ReadControlRun(const Registry& registry, toml::table table,
                                 std::vector<std::string>& moved) {
  if (table.contains("control") && !table["control"].is_table())
    throw InputError("control: must be a table of the control application's settings");
  toml::table control = table.contains("control") ? *table["control"].as_table() : toml::table{};
  table.erase("control");
  toml::table kept;  // the application's own keys, for summary.json
  ControlRunOptions o;
  const auto predictor = Take(table, control, "predictor", kept);
  std::string predictor_name = "mr-euler-forward";
  if (predictor) {
    const auto name = predictor->value_exact<std::string>();
    if (!name) throw InputError(UnknownChoiceMessage("predictor", EchoValue(NodeText(*predictor->node())), PredictorNames()));
    predictor_name = *name;
  }
  FindPredictor(predictor_name, "predictor");
  o.seeds = TakeCount(table, control, "seeds", 6, 1, kept);
  std::optional<double> dt_m;
  if (const auto node = Take(table, control, "dt_m", kept)) {
    dt_m = node->value<double>();
    if (!node->is_number() || !dt_m || !std::isfinite(*dt_m))
      throw InputError(fmt::format("dt_m: must be a number of seconds, Delta t_m (got {})",
                                   EchoValue(NodeText(*node->node()))));
  }
  // Every other top-level key is the experiment's: into [control].
  for (const auto& [k, v] : table)
    if (std::find(kRunConfigKeys.begin(), kRunConfigKeys.end(), std::string(k.str())) ==
        kRunConfigKeys.end())
      moved.emplace_back(k.str());
  for (const auto& k : moved) {
    control.insert_or_assign(k, *table.get(k));
    table.erase(k);
  }
  table.insert_or_assign("control", control);
  // The experiment's config holds only the top level and [control] (every other key
  // went into [control] above), so [control]'s keys are the one settings table it is
  // checked against.
  std::vector<std::string> control_keys = ControlSettingsKeys();
  std::sort(control_keys.begin(), control_keys.end());
  const Config config =
      ParseConfig(registry, table, SettingsTables{{"control", std::move(control_keys)}});
  CheckVehicleModel(registry, config.model, "model");
  // The study's reading of [control] (the same keys, checks and defaults); its seeds
  // (>= 4 for the study's halves) are not this run's, which come from `seeds` above.
  ControlStudySettings s = ReadControlTable(registry, config, /*quick=*/false, /*study=*/false);
  o.setting.options = s.base;
  ExperimentOptions& e = o.setting.options;
  e.vehicle_model = config.model;
  if (config.model == "quadrotor-rotors") e.vehicle_rotors = VehicleRotors(registry, config);
  SelectPredictor(e, predictor_name, "predictor");
  if (dt_m) e.paper.dt_m = *dt_m;
  o.setting.name = predictor_name;
  o.first_seed = s.first_seed;
  o.threads = s.threads;
  config.limits.RequireSteps(static_cast<double>(o.seeds) * e.t_final / e.vehicle_h,
                             "seeds x control.t_final / control.vehicle_h");
  ValidateExperimentOptions(e, kControlPrefix);
  // The [control] values the experiment uses: the study's sweeps, families and counts
  // are read (and checked) but not this run's.
  nlohmann::json used = nlohmann::json::object();
  for (const auto& key : ControlRunExperimentKeys())
    if (s.table_values.contains(key)) used[key] = s.table_values[key];
  o.settings_json = {{"model", config.model},
                     {"airframe", config.airframe},
                     {"predictor", predictor_name},
                     {"dt_m", e.paper.dt_m},
                     {"seeds", o.seeds},
                     {"control", used}};
  if (config.model == "quadrotor-rotors") {
    const RotorParams& r = e.vehicle_rotors;
    o.settings_json["vehicle_rotors"] = {
        {"l", r.l}, {"kT", r.kT}, {"kQ", r.kQ}, {"w_max", r.w_max}, {"tau_m", r.tau_m}};
  }
  return o;
}

}  // namespace

ControlRunOptions ParseControlRun(const Registry& registry, toml::table table) {
  std::vector<std::string> moved;
  try {
    return ReadControlRun(registry, std::move(table), moved);
  } catch (const InputError& e) {
    // A key typed at the top level was read as [control]'s: its message names it as the
    // user typed it (`latency: ...`, not `control.latency: ...`).
    const std::string what = e.what();
    const std::string prefix = "control.";
    if (what.rfind(prefix, 0) == 0) {
      const std::size_t end = what.find_first_of(":.[ ", prefix.size());
      const std::string key = what.substr(prefix.size(), end - prefix.size());
      if (std::find(moved.begin(), moved.end(), key) != moved.end())
        throw InputError(what.substr(prefix.size()));
    }
    throw;
  }
}

}  // namespace quadmr::control
