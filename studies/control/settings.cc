#include "studies/control/settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "core/errors.h"
#include "studies/study_common.h"

namespace quadmr::control {

namespace {

const char* const kPrefix = "control.";

// The families beyond the paper, in run order.
const std::vector<std::string>& ExtraFamilies() {
  static const std::vector<std::string> f = {
      "predictor", "sweep", "latency",  "rate",       "mission", "controller", "derivative",
      "vehicle",   "eq4",   "mismatch", "predictors", "scatter", "cost"};
  return f;
}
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

std::string Field(const std::string& key) { return std::string(kPrefix) + key; }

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

// A sweep point with a slower or later sensor may need a longer hold timeout than the
// configured one, else the controller would hold in normal operation; it gets
// latency + 2/rate + jitter then (written to meta.json).
void FitHoldTimeout(ExperimentOptions& o) {
  const double first_arrival = o.sensor.latency + 1.0 / o.sensor.rate + o.sensor.jitter;
  if (!(o.hold_timeout > first_arrival)) o.hold_timeout = first_arrival + 1.0 / o.sensor.rate;
}

std::vector<Setting> PredictorVariants(const std::string& group, const ExperimentOptions& base,
                                       const std::vector<double>& dt_m, bool no_model,
                                       bool replay) {
  const std::string prefix = group.empty() ? "" : group + "/";
  std::vector<Setting> out;
  if (no_model) {
    Setting s{prefix + "no-model", group, base};
    s.options.predictor = PredictorKind::kNone;
    out.push_back(s);
  }
  for (double d : dt_m) {
    Setting s{prefix + DtmName(d), group, base};
    s.options.predictor = PredictorKind::kPaper;
    s.options.paper.dt_m = d;
    out.push_back(s);
  }
  if (replay) {
    Setting s{prefix + "predictor=replay", group, base};
    s.options.predictor = PredictorKind::kReplay;
    out.push_back(s);
  }
  return out;
}

void Append(std::vector<Setting>& to, std::vector<Setting> more) {
  for (auto& s : more) to.push_back(std::move(s));
}

nlohmann::json AirframeJson(const Airframe& a) {
  return {{"m", a.m}, {"Ixx", a.Ixx}, {"Iyy", a.Iyy}, {"Izz", a.Izz}, {"cd", a.cd}, {"g", a.g}};
}

nlohmann::json GainsJson(const OuterLoopGains& k) {
  return {{"k_x", k.k_x},   {"k_y", k.k_y},   {"k_z", k.k_z},   {"k_psi", k.k_psi},
          {"kd_x", k.kd_x}, {"kd_y", k.kd_y}, {"kd_z", k.kd_z}, {"kd_psi", k.kd_psi}};
}

}  // namespace

std::string DtmName(double dt_m) {
  std::string v = fmt::format("{:.2f}", dt_m);
  if (std::stod(v) != dt_m) v = ValueName(dt_m);
  return "dt_m=" + v;
}

std::string ValueName(double v) { return fmt::format("{}", v); }

namespace {

void CheckCounts(const ControlStudySettings& s) {
  if (s.seeds < 4)
    throw InputError(fmt::format(
        "{}: must be >= 4 (half the seeds choose the best setting, the other half test it, "
        "and the t-test needs two runs in each; got {})",
        Field("seeds"), s.seeds));
  if (s.first_seed < 0) throw InputError(fmt::format("{}: must be >= 0", Field("first_seed")));
  if (s.threads < 1) throw InputError(fmt::format("{}: must be >= 1", Field("threads")));
  if (s.predictor_seeds < 4)
    throw InputError(fmt::format("{}: must be >= 4 (two selection and two test runs; got {})",
                                 Field("predictor_seeds"), s.predictor_seeds));
  if (s.cost_seeds < 1) throw InputError(fmt::format("{}: must be >= 1", Field("cost_seeds")));
  for (double h : s.cost_H)
    if (!(h > 0)) throw InputError(fmt::format("{}[]: must be > 0 (got {})", Field("cost_H"), h));
  const Mission& mi = s.base.mission;
  if (!(mi.leg_time > 0)) throw InputError(Field("square_leg_time") + ": must be > 0");
  if (!(mi.period > 0)) throw InputError(Field("eight_period") + ": must be > 0");
}

// The named choices and what they resolve into.
void ResolveChoices(const Registry& registry, const Config& config, const Raw& raw,
                    ControlStudySettings& s) {
  ExperimentOptions& o = s.base;
  o.mission.kind = ChoiceFromName(kMissionKinds, Field("mission"), raw.mission);
  // PD gains: a damping ratio near 0.5 on the linearised tilt vehicle (x'' = g theta,
  // theta = k_x e_x - kd_x x'), the same kd on the tum vehicle; k_* shared with P.
  const OuterLoopGains kd = s.pd_gains;
  s.pd_gains = raw.p;
  s.pd_gains.kd_x = kd.kd_x;
  s.pd_gains.kd_y = kd.kd_y;
  s.pd_gains.kd_z = kd.kd_z;
  s.pd_gains.kd_psi = kd.kd_psi;
  if (raw.loop != "p" && raw.loop != "pd")
    ThrowUnknownChoice(Field("controller"), raw.loop, {"p", "pd"});
  o.gains = raw.loop == "pd" ? s.pd_gains : raw.p;
  if (raw.derivative != "raw" && raw.derivative != "filtered")
    ThrowUnknownChoice(Field("derivative"), raw.derivative, {"filtered", "raw"});
  o.derivative.filtered = raw.derivative == "filtered";
  o.interface = ChoiceFromName(kVehicleInterfaces, Field("vehicle"), raw.vehicle);
  o.nominal_airframe = RegistryAirframe(registry, config.airframe, config.params);
  const Airframe vehicle_base = raw.vehicle_airframe.empty()
                                    ? o.nominal_airframe
                                    : RegistryAirframe(registry, raw.vehicle_airframe, {});
  o.vehicle_airframe =
      ScaledAirframe(vehicle_base, raw.mass_scale, raw.inertia_scale, raw.drag_scale);
  o.paper.horizon = ChoiceFromName(kEq4Horizons, Field("eq4_horizon"), raw.eq4);
  o.partition = registry.partition("quadrotor", raw.partition);
  for (const auto& name : raw.mismatch)
    s.mismatches.emplace_back(name, RegistryAirframe(registry, name, {}));
}

void CheckLists(const ControlStudySettings& s) {
  std::vector<std::string> valid_extras = ExtraFamilies();
  valid_extras.push_back(kNoExtras);
  for (const auto& f : s.extras)
    if (std::find(valid_extras.begin(), valid_extras.end(), f) == valid_extras.end())
      ThrowUnknownChoice(Field("extras") + "[]", f, valid_extras);
  for (const auto& m : s.missions) ChoiceFromName(kMissionKinds, Field("missions") + "[]", m);
  for (const auto& m : s.predictor_missions)
    ChoiceFromName(kMissionKinds, Field("predictor_missions") + "[]", m);
  for (const auto& l : s.predictor_loops)
    if (l != "p" && l != "pd") ThrowUnknownChoice(Field("predictor_loops") + "[]", l, {"p", "pd"});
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
    if (!known(name)) ThrowUnknownChoice(Field("mismatch_airframes") + "[]", name, valid);
    if (std::find(seen.begin(), seen.end(), name) != seen.end())
      throw InputError(fmt::format("{}: '{}' listed twice", Field("mismatch_airframes"), name));
    seen.push_back(name);
  }
  if (!raw.vehicle_airframe.empty() && !known(raw.vehicle_airframe))
    ThrowUnknownChoice(Field("vehicle_airframe"), raw.vehicle_airframe, valid);
}

// Settings that validate one by one but mean nothing in the run (issue 26): a step
// after the run's end never happens, so every setting would track a constant
// reference (a value listed twice is refused by StudySettings).
void CheckMeaning(const ControlStudySettings& s) {
  const Mission& mi = s.base.mission;
  if (!(mi.step_time >= 0 && mi.step_time < s.base.t_final))
    throw InputError(fmt::format("{}: must be in [0, control.t_final = {}) so that the step "
                                 "happens within the run (got {})",
                                 Field("step_time"), s.base.t_final, mi.step_time));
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

ControlStudySettings ParseControlSettings(const Registry& registry, const Config& config,
                                          bool quick) {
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
  config.limits.RequireThreads(s.threads, Field("threads"));
  if (s.base.vehicle_h > 0)
    config.limits.RequireSteps(s.seeds * s.base.t_final / s.base.vehicle_h,
                               "control.seeds x control.t_final / control.vehicle_h");
  CheckAirframeNames(registry, raw);
  ResolveChoices(registry, config, raw, s);
  CheckLists(s);
  CheckMeaning(s);
  s.table_values = r.resolved();
  const std::vector<Setting> main = s.MainSettings(), extra = s.ExtraSettings(),
                             cost = s.CostSettings();
  RequireRunsWithinLimits(config.limits, s, main, extra, cost);
  // Every setting is validated up front, so that a bad value fails before any run.
  for (const auto* list : {&main, &extra, &cost})
    for (const auto& setting : *list) ValidateExperimentOptions(setting.options, kPrefix);
  return s;
}

std::vector<Setting> ControlStudySettings::MainSettings() const {
  return PredictorVariants("", base, dt_m, /*no_model=*/true, /*replay=*/false);
}

namespace {

// The settings of one family beyond the paper, appended to `out`.  `common` is the
// paper's experiment with the coarser e_x(t) of the extras.
using Family = void (*)(const ControlStudySettings& s, const ExperimentOptions& common,
                        std::vector<Setting>& out);

void Variants(const std::string& group, const ExperimentOptions& b, const ControlStudySettings& s,
              std::vector<Setting>& out) {
  Append(out, PredictorVariants(group, b, s.dt_m, true, true));
}

// Every predictor of issue 13 over the grid: no-model, the paper's (mr-euler-forward),
// rk4 and euler in its place, kinematic extrapolation, replay.
void AllPredictors(const std::string& group, const ExperimentOptions& b,
                   const std::vector<double>& grid, const nlohmann::json& tags,
                   std::vector<Setting>& out) {
  const size_t first = out.size();
  Append(out, PredictorVariants(group, b, grid, true, false));
  for (auto integrator : {PredictorIntegrator::kRk4, PredictorIntegrator::kEuler}) {
    ExperimentOptions o = b;
    o.paper.integrator = integrator;
    for (Setting& v : PredictorVariants(group, o, grid, false, false)) {
      v.name = group + "/" + ChoiceName(kPredictorIntegrators, integrator) + "/" +
               v.name.substr(group.size() + 1);
      out.push_back(std::move(v));
    }
  }
  for (double d : grid) {
    Setting k{group + "/kinematic/" + DtmName(d), group, b};
    k.options.predictor = PredictorKind::kKinematic;
    k.options.paper.dt_m = d;
    out.push_back(std::move(k));
  }
  Setting replay{group + "/predictor=replay", group, b};
  replay.options.predictor = PredictorKind::kReplay;
  out.push_back(std::move(replay));
  for (size_t i = first; i < out.size(); ++i) out[i].tags = tags;
}

void PredictorFamily(const ControlStudySettings&, const ExperimentOptions& common,
                     std::vector<Setting>& out) {
  Setting replay{"predictor=replay", "predictor=replay", common};
  replay.options.predictor = PredictorKind::kReplay;
  out.push_back(replay);
}

// Is the sweep's best Delta t_m an optimum or the grid's edge?
void SweepFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                 std::vector<Setting>& out) {
  Append(out, PredictorVariants("sweep=wide", common, s.wide_dt_m, false, false));
}

void LatencyFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                   std::vector<Setting>& out) {
  for (double latency : s.latencies) {
    ExperimentOptions b = common;
    b.sensor.latency = latency;
    FitHoldTimeout(b);
    const size_t first = out.size();
    Variants("latency=" + ValueName(latency), b, s, out);
    for (size_t i = first; i < out.size(); ++i) out[i].tags = {{"latency", latency}};
  }
}

void RateFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                std::vector<Setting>& out) {
  for (double rate : s.rates) {
    ExperimentOptions b = common;
    b.sensor.rate = rate;
    b.sensor.jitter = std::min(b.sensor.jitter, 0.25 / rate);  // jitter < period
    FitHoldTimeout(b);
    Variants("rate=" + ValueName(rate), b, s, out);
  }
}

ExperimentOptions WithMission(const ExperimentOptions& common, const std::string& name,
                              const std::string& field) {
  ExperimentOptions b = common;
  b.mission.kind = ChoiceFromName(kMissionKinds, field, name);
  if (b.mission.natural_duration() > 0) b.t_final = b.mission.natural_duration();
  return b;
}

void MissionFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                   std::vector<Setting>& out) {
  for (const auto& name : s.missions)
    Variants("mission=" + name, WithMission(common, name, Field("missions") + "[]"), s, out);
}

void ControllerFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                      std::vector<Setting>& out) {
  ExperimentOptions b = common;
  b.gains = s.pd_gains;
  b.derivative.filtered = false;
  Variants("controller=pd", b, s, out);
  b.derivative.filtered = true;
  Variants("controller=pd-filtered", b, s, out);
}

void DerivativeFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                      std::vector<Setting>& out) {
  ExperimentOptions b = common;
  b.derivative.filtered = true;
  Variants("derivative=filtered", b, s, out);
}

void VehicleFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                   std::vector<Setting>& out) {
  ExperimentOptions b = common;
  b.interface = VehicleInterface::kTilt;
  Variants("vehicle=tilt", b, s, out);
  b.gains = s.pd_gains;
  Variants("vehicle=tilt-pd", b, s, out);
}

void Eq4Family(const ControlStudySettings& s, const ExperimentOptions& common,
               std::vector<Setting>& out) {
  ExperimentOptions b = common;
  b.paper.horizon = common.paper.horizon == Eq4Horizon::kInterval ? Eq4Horizon::kWholePrediction
                                                                  : Eq4Horizon::kInterval;
  Append(out, PredictorVariants("eq4=" + ChoiceName(kEq4Horizons, b.paper.horizon), b, s.dt_m,
                                false, false));
}

void MismatchFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                    std::vector<Setting>& out) {
  for (const auto& [name, airframe] : s.mismatches) {
    ExperimentOptions b = common;
    b.vehicle_airframe = airframe;
    Variants("mismatch=" + name, b, s, out);
  }
}

// Issue 13: every predictor at each latency (0: phase lead only), mission and loop.
void PredictorsFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                      std::vector<Setting>& out) {
  for (const auto& mission : s.predictor_missions)
    for (const auto& loop : s.predictor_loops)
      for (double latency : s.predictor_latencies) {
        ExperimentOptions b = WithMission(common, mission, Field("predictor_missions") + "[]");
        b.gains = loop == "pd" ? s.pd_gains : common.gains;
        b.sensor.latency = latency;
        FitHoldTimeout(b);
        const std::string group = "predictors=" + mission + ":" + loop + ":" + ValueName(latency);
        // e_x(t) every 0.25 s: at 0.05 s the family's 600 traces alone would make
        // error_x.csv some 20 MB.
        b.trace_dt = 0.25;
        const size_t first = out.size();
        AllPredictors(group, b, s.predictor_dt_m,
                      {{"mission", mission}, {"loop", loop}, {"latency", latency}}, out);
        for (size_t i = first; i < out.size(); ++i) out[i].seeds = s.predictor_seeds;
      }
}

// The start, the step and the initial offset drawn from the seed as well.
void ScatterFamily(const ControlStudySettings& s, const ExperimentOptions& common,
                   std::vector<Setting>& out) {
  ExperimentOptions b = common;
  b.scatter = s.scatter;
  b.scatter.enabled = true;
  AllPredictors("scatter=step", b, s.predictor_dt_m,
                {{"mission", "step-scattered"},
                 {"loop", b.gains.kd_x != 0 ? "pd" : "p"},
                 {"latency", b.sensor.latency}},
                out);
}

// The cost runs are not in runs.csv (CostSettings).
void NoSettings(const ControlStudySettings&, const ExperimentOptions&, std::vector<Setting>&) {}

Family FamilyFor(const std::string& name) {
  static const std::vector<std::pair<std::string, Family>> table = {
      {"predictor", PredictorFamily},
      {"sweep", SweepFamily},
      {"latency", LatencyFamily},
      {"rate", RateFamily},
      {"mission", MissionFamily},
      {"controller", ControllerFamily},
      {"derivative", DerivativeFamily},
      {"vehicle", VehicleFamily},
      {"eq4", Eq4Family},
      {"mismatch", MismatchFamily},
      {"predictors", PredictorsFamily},
      {"scatter", ScatterFamily},
      {"cost", NoSettings}};
  for (const auto& [n, f] : table)
    if (n == name) return f;
  throw std::logic_error("no builder for control family " + name);
}

}  // namespace

std::vector<Setting> ControlStudySettings::ExtraSettings() const {
  std::vector<Setting> out;
  ExperimentOptions common = base;
  common.trace_dt = extras_trace_dt;
  for (const auto& name : ExtraFamilies())
    if (std::find(extras.begin(), extras.end(), name) != extras.end())
      FamilyFor(name)(*this, common, out);
  return out;
}

std::vector<Setting> ControlStudySettings::CostSettings() const {
  std::vector<Setting> out;
  if (std::find(extras.begin(), extras.end(), "cost") == extras.end()) return out;
  ExperimentOptions common = base;
  common.trace_dt = extras_trace_dt;
  common.reference_H = reference_H;
  // Every predictor at H = predictor_H and each latency of the predictors family.
  for (double latency : predictor_latencies) {
    ExperimentOptions b = common;
    b.sensor.latency = latency;
    FitHoldTimeout(b);
    AllPredictors("cost:latency=" + ValueName(latency), b, {base.paper.dt_m}, {}, out);
  }
  // Every predictor at the cost latency with the sensor's noise off: what remains of the
  // prediction error is the delay, the model and the divided-difference lag, so a
  // predictor that is right about the vehicle (replay) is far below the delayed
  // measurement here, and any excess under noise is the noise it carries forward.
  {
    ExperimentOptions b = common;
    b.sensor.latency = cost_latency;
    b.sensor.noise_position = 0.0;
    b.sensor.noise_angle = 0.0;
    FitHoldTimeout(b);
    AllPredictors("cost:noise=0", b, {base.paper.dt_m}, {}, out);
  }
  // The model predictors over a sweep of H at one latency: error against cost.
  for (double H : cost_H) {
    ExperimentOptions b = common;
    b.sensor.latency = cost_latency;
    b.paper.H = H;
    FitHoldTimeout(b);
    for (auto integrator : kPredictorIntegrators) {
      Setting v{"cost:H=" + ValueName(H) + "/" + integrator.first, "cost:H=" + ValueName(H), b};
      v.options.predictor = PredictorKind::kPaper;
      v.options.paper.integrator = integrator.second;
      out.push_back(std::move(v));
    }
  }
  for (Setting& v : out) v.tags = {{"predictor", PredictorLabel(v.options)}};
  return out;
}

std::string PredictorLabel(const ExperimentOptions& o) {
  switch (o.predictor) {
    case PredictorKind::kNone:
      return "none";
    case PredictorKind::kPaper:
      return ChoiceName(kPredictorIntegrators, o.paper.integrator);
    case PredictorKind::kReplay:
      return "replay";
    case PredictorKind::kKinematic:
      return "kinematic";
  }
  return "?";
}

nlohmann::json ControlStudySettings::ToJson() const {
  // Every [control] value used (given or default) is in `control_table`; here is what
  // it resolves to beyond those numbers.
  nlohmann::json j;
  j["control_table"] = table_values;
  j["seeds"] = seeds;
  j["threads"] = threads;
  j["vehicle_airframe"] = AirframeJson(base.vehicle_airframe);
  j["nominal_airframe"] = AirframeJson(base.nominal_airframe);
  j["vehicle_integrator"] = "rk4";
  j["predictor_integrator"] = "mr-euler-forward";
  j["predictor_integrators_compared"] = {"mr-euler-forward", "rk4", "euler"};
  j["predictor_dt_m"] = predictor_dt_m;
  j["predictor_latencies"] = predictor_latencies;
  j["predictor_missions"] = predictor_missions;
  j["predictor_loops"] = predictor_loops;
  j["predictor_seeds"] = predictor_seeds;
  j["cost"] = {{"seeds", cost_seeds},
               {"H", cost_H},
               {"latency", cost_latency},
               {"dt_m", base.paper.dt_m},
               {"reference_H", reference_H},
               {"reference_integrator", "rk4"},
               {"threads", 1}};
  j["scatter"] = {{"position", scatter.position}, {"height", scatter.height},
                  {"yaw", scatter.yaw},           {"step_min", scatter.step_min},
                  {"step_max", scatter.step_max}, {"offset", scatter.offset},
                  {"velocity", scatter.velocity}};
  j["predictor_partition"] = base.partition.name;
  j["outer_loop"] = GainsJson(base.gains);
  j["pd_gains"] = GainsJson(pd_gains);
  j["extras"] = extras;
  nlohmann::json mm = nlohmann::json::object();
  for (const auto& [name, a] : mismatches) mm[name] = AirframeJson(a);
  j["mismatch_airframes"] = mm;
  return j;
}

}  // namespace quadmr::control
