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

// Every key of [control] (settings.h and ParseControlSettings give their meaning).
const std::vector<std::string> kKeys = {"alpha_max",
                                        "controller",
                                        "derivative",
                                        "derivative_tau",
                                        "drag_scale",
                                        "dropout",
                                        "dt_c",
                                        "dt_m",
                                        "eight_amplitude",
                                        "eight_period",
                                        "eq4_horizon",
                                        "extras",
                                        "extras_trace_dt",
                                        "first_seed",
                                        "hold_timeout",
                                        "inertia_scale",
                                        "jitter",
                                        "k_att",
                                        "k_pred",
                                        "k_psi",
                                        "k_rate",
                                        "k_v",
                                        "k_vz",
                                        "k_x",
                                        "k_y",
                                        "k_z",
                                        "kd_psi",
                                        "kd_x",
                                        "kd_y",
                                        "kd_z",
                                        "latencies",
                                        "latency",
                                        "mass_scale",
                                        "mismatch_airframes",
                                        "missions",
                                        "mission",
                                        "noise_angle",
                                        "noise_position",
                                        "omega_max",
                                        "outage_duration",
                                        "outage_start",
                                        "predictor_H",
                                        "predictor_m",
                                        "predictor_partition",
                                        "rate",
                                        "rates",
                                        "replay_H",
                                        "replay_m",
                                        "seeds",
                                        "square_leg_time",
                                        "square_side",
                                        "start_psi",
                                        "start_x",
                                        "start_y",
                                        "start_z",
                                        "step_time",
                                        "step_x",
                                        "t_final",
                                        "threads",
                                        "trace_dt",
                                        "vehicle",
                                        "vehicle_airframe",
                                        "vehicle_h",
                                        "vxy_max",
                                        "vz_max",
                                        "wide_dt_m"};

std::string Field(const std::string& key) { return std::string(kPrefix) + key; }

// The families beyond the paper, in run order.
const std::vector<std::string>& ExtraFamilies() {
  static const std::vector<std::string> f = {"predictor", "sweep",      "latency",    "rate",
                                             "mission",   "controller", "derivative", "vehicle",
                                             "eq4",       "mismatch"};
  return f;
}
// `extras = "none"` runs the paper's sweep only.
const char* const kNoExtras = "none";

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

const std::vector<std::string>& ControlSettingsKeys() { return kKeys; }

ControlStudySettings ParseControlSettings(const Registry& registry, const Config& config,
                                          bool quick) {
  StudySettings r(config, "control", kKeys);
  ControlStudySettings s;
  s.seeds = r.Integer("seeds", quick ? 5 : 30);
  if (s.seeds < 2)
    throw InputError(fmt::format("{}: must be >= 2 (the t-test needs two runs)", Field("seeds")));
  s.first_seed = r.Integer("first_seed", 0);
  if (s.first_seed < 0) throw InputError(fmt::format("{}: must be >= 0", Field("first_seed")));
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  s.threads = r.Integer("threads", std::min(2, cores));
  if (s.threads < 1) throw InputError(fmt::format("{}: must be >= 1", Field("threads")));
  config.limits.RequireThreads(s.threads, Field("threads"));

  ExperimentOptions& o = s.base;
  o.t_final = r.Number("t_final", 15.0);
  o.vehicle_h = r.Number("vehicle_h", 0.001);
  o.dt_c = r.Number("dt_c", 0.025);
  o.hold_timeout = r.Number("hold_timeout", 0.5);
  o.trace_dt = r.Number("trace_dt", 0.01);
  s.extras_trace_dt = r.Number("extras_trace_dt", 0.05);
  if (o.vehicle_h > 0)
    config.limits.RequireSteps(s.seeds * o.t_final / o.vehicle_h,
                               "control.seeds x control.t_final / control.vehicle_h");

  // Mission (the paper's: hover at (0, 0, 1), x_r 0 -> 1 m at t = 1 s).
  Mission& mi = o.mission;
  mi.kind = ChoiceFromName(kMissionKinds, Field("mission"), r.String("mission", "step"));
  mi.x0 = r.Number("start_x", 0.0);
  mi.y0 = r.Number("start_y", 0.0);
  mi.z0 = r.Number("start_z", 1.0);
  mi.psi0 = r.Number("start_psi", 0.0);
  mi.step_time = r.Number("step_time", 1.0);
  mi.step_x = r.Number("step_x", 1.0);
  mi.side = r.Number("square_side", 1.0);
  mi.leg_time = r.Number("square_leg_time", 6.0);
  mi.amplitude = r.Number("eight_amplitude", 1.0);
  mi.period = r.Number("eight_period", 20.0);
  if (!(mi.leg_time > 0)) throw InputError(Field("square_leg_time") + ": must be > 0");
  if (!(mi.period > 0)) throw InputError(Field("eight_period") + ": must be > 0");

  // Pose sensor.
  PoseSensorOptions& se = o.sensor;
  se.rate = r.Number("rate", 15.0);
  se.latency = r.Number("latency", 0.1);
  se.jitter = r.Number("jitter", 0.005);
  se.noise_position = r.Number("noise_position", 0.01);
  se.noise_angle = r.Number("noise_angle", 0.005);
  se.dropout = r.Number("dropout", 0.0);
  se.outage_start = r.Number("outage_start", 0.0);
  se.outage_duration = r.Number("outage_duration", 0.0);

  // Outer loop.  PD gains: a damping ratio near 0.5 on the linearised tilt vehicle
  // (x'' = g theta, theta = k_x e_x - kd_x x'), the same kd on the tum vehicle.
  OuterLoopGains p;
  p.k_x = r.Number("k_x", 0.8);
  p.k_y = r.Number("k_y", 0.1);
  p.k_z = r.Number("k_z", 0.1);
  p.k_psi = r.Number("k_psi", 0.1);
  s.pd_gains = p;
  s.pd_gains.kd_x = r.Number("kd_x", 0.3);
  s.pd_gains.kd_y = r.Number("kd_y", 0.1);
  s.pd_gains.kd_z = r.Number("kd_z", 0.0);
  s.pd_gains.kd_psi = r.Number("kd_psi", 0.0);
  const std::string loop = r.String("controller", "p");
  if (loop != "p" && loop != "pd") ThrowUnknownChoice(Field("controller"), loop, {"p", "pd"});
  o.gains = loop == "pd" ? s.pd_gains : p;
  const std::string derivative = r.String("derivative", "raw");
  if (derivative != "raw" && derivative != "filtered")
    ThrowUnknownChoice(Field("derivative"), derivative, {"filtered", "raw"});
  o.derivative.filtered = derivative == "filtered";
  o.derivative.tau = r.Number("derivative_tau", 0.1);

  // Vehicle: interface, onboard loops, own airframe (by default the nominal one; a
  // registry airframe and scale factors make it differ).
  o.interface = ChoiceFromName(kVehicleInterfaces, Field("vehicle"), r.String("vehicle", "tum"));
  OnboardGains& k = o.onboard;
  k.vxy_max = r.Number("vxy_max", k.vxy_max);
  k.vz_max = r.Number("vz_max", k.vz_max);
  k.omega_max = r.Number("omega_max", k.omega_max);
  k.alpha_max = r.Number("alpha_max", k.alpha_max);
  k.k_v = r.Number("k_v", k.k_v);
  k.k_vz = r.Number("k_vz", k.k_vz);
  k.k_att = r.Number("k_att", k.k_att);
  k.k_rate = r.Number("k_rate", k.k_rate);
  o.nominal_airframe = RegistryAirframe(registry, config.airframe, config.params);
  const std::string vehicle_airframe = r.String("vehicle_airframe", "");
  const Airframe vehicle_base = vehicle_airframe.empty()
                                    ? o.nominal_airframe
                                    : RegistryAirframe(registry, vehicle_airframe, {});
  o.vehicle_airframe = ScaledAirframe(vehicle_base, r.Number("mass_scale", 1.0),
                                      r.Number("inertia_scale", 1.0), r.Number("drag_scale", 1.0));

  // Predictors.
  s.dt_m = r.Numbers("dt_m", {0.05, 0.10, 0.15, 0.20, 0.25, 0.30});
  s.wide_dt_m = r.Numbers("wide_dt_m", {0.35, 0.40, 0.50, 0.60, 0.80, 1.00});
  o.paper.H = r.Number("predictor_H", 0.005);
  o.paper.m = r.Integer("predictor_m", 2);
  o.paper.k_pred = r.Number("k_pred", 0.2);
  o.paper.horizon =
      ChoiceFromName(kEq4Horizons, Field("eq4_horizon"), r.String("eq4_horizon", "interval"));
  o.replay.H = r.Number("replay_H", 0.001);
  o.replay.m = r.Integer("replay_m", 2);
  o.partition = registry.partition("quadrotor", r.String("predictor_partition", "paper"));

  // Families beyond the paper.
  s.extras = r.Strings("extras", ExtraFamilies());
  std::vector<std::string> valid_extras = ExtraFamilies();
  valid_extras.push_back(kNoExtras);
  for (const auto& f : s.extras)
    if (std::find(valid_extras.begin(), valid_extras.end(), f) == valid_extras.end())
      ThrowUnknownChoice(Field("extras") + "[]", f, valid_extras);
  s.latencies =
      r.Numbers("latencies", quick ? std::vector<double>{0.0, 0.1, 0.2, 0.3}
                                   : std::vector<double>{0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3});
  s.rates = r.Numbers(
      "rates", quick ? std::vector<double>{5, 15, 40} : std::vector<double>{5, 10, 15, 20, 30, 40});
  s.missions = r.Strings("missions", {"square", "figure-eight"});
  for (const auto& m : s.missions) ChoiceFromName(kMissionKinds, Field("missions") + "[]", m);
  for (const auto& name : r.Strings("mismatch_airframes", {"ardrone2"}))
    s.mismatches.emplace_back(name, RegistryAirframe(registry, name, {}));

  s.table_values = r.resolved();

  // Every setting is validated up front, so that a bad value fails before any run.
  for (const auto& list : {s.MainSettings(), s.ExtraSettings()})
    for (const auto& setting : list) ValidateExperimentOptions(setting.options, kPrefix);
  return s;
}

std::vector<Setting> ControlStudySettings::MainSettings() const {
  return PredictorVariants("", base, dt_m, /*no_model=*/true, /*replay=*/false);
}

std::vector<Setting> ControlStudySettings::ExtraSettings() const {
  std::vector<Setting> out;
  ExperimentOptions common = base;  // the paper's experiment, coarser e_x(t)
  common.trace_dt = extras_trace_dt;
  auto family = [&](const std::string& name) {
    return std::find(extras.begin(), extras.end(), name) != extras.end();
  };
  auto variants = [&](const std::string& group, const ExperimentOptions& b) {
    Append(out, PredictorVariants(group, b, dt_m, true, true));
  };
  if (family("predictor")) {  // the replay predictor on the paper's experiment
    Setting replay{"predictor=replay", "predictor=replay", common};
    replay.options.predictor = PredictorKind::kReplay;
    out.push_back(replay);
  }
  if (family("sweep"))  // is the sweep's best Delta t_m an optimum or the grid's edge?
    Append(out, PredictorVariants("sweep=wide", common, wide_dt_m, false, false));
  if (family("latency"))
    for (double latency : latencies) {
      ExperimentOptions b = common;
      b.sensor.latency = latency;
      FitHoldTimeout(b);
      variants("latency=" + ValueName(latency), b);
    }
  if (family("rate"))
    for (double rate : rates) {
      ExperimentOptions b = common;
      b.sensor.rate = rate;
      b.sensor.jitter = std::min(b.sensor.jitter, 0.25 / rate);  // jitter < period
      FitHoldTimeout(b);
      variants("rate=" + ValueName(rate), b);
    }
  if (family("mission"))
    for (const auto& name : missions) {
      ExperimentOptions b = common;
      b.mission.kind = ChoiceFromName(kMissionKinds, "control.missions[]", name);
      b.t_final = b.mission.natural_duration();
      variants("mission=" + name, b);
    }
  if (family("controller")) {
    ExperimentOptions b = common;
    b.gains = pd_gains;
    b.derivative.filtered = false;
    variants("controller=pd", b);
    b.derivative.filtered = true;
    variants("controller=pd-filtered", b);
  }
  if (family("derivative")) {
    ExperimentOptions b = common;
    b.derivative.filtered = true;
    variants("derivative=filtered", b);
  }
  if (family("vehicle")) {
    ExperimentOptions b = common;
    b.interface = VehicleInterface::kTilt;
    variants("vehicle=tilt", b);
    b.gains = pd_gains;
    variants("vehicle=tilt-pd", b);
  }
  if (family("eq4")) {
    ExperimentOptions b = common;
    b.paper.horizon = common.paper.horizon == Eq4Horizon::kInterval ? Eq4Horizon::kWholePrediction
                                                                    : Eq4Horizon::kInterval;
    Append(out, PredictorVariants("eq4=" + ChoiceName(kEq4Horizons, b.paper.horizon), b, dt_m,
                                  false, false));
  }
  if (family("mismatch"))
    for (const auto& [name, airframe] : mismatches) {
      ExperimentOptions b = common;
      b.vehicle_airframe = airframe;
      variants("mismatch=" + name, b);
    }
  return out;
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
