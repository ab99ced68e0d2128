#include "control/settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "control/predictor_registry.h"

namespace quadmr::control {

std::string ControlField(const std::string& key) { return kControlPrefix + key; }

const std::vector<std::string>& ExtraFamilies() {
  static const std::vector<std::string> f = {
      "predictor", "sweep", "latency",  "rate",       "mission", "controller", "derivative",
      "vehicle",   "eq4",   "mismatch", "predictors", "scatter", "cost"};
  return f;
}

namespace {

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
    SelectPredictor(s.options, "none");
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
    SelectPredictor(s.options, "replay");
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
  for (const char* predictor : {"rk4", "euler"}) {
    ExperimentOptions o = b;
    SelectPredictor(o, predictor);  // (PredictorVariants keeps its integrator)
    for (Setting& v : PredictorVariants(group, o, grid, false, false)) {
      v.name = group + "/" + predictor + "/" + v.name.substr(group.size() + 1);
      out.push_back(std::move(v));
    }
  }
  for (double d : grid) {
    Setting k{group + "/kinematic/" + DtmName(d), group, b};
    SelectPredictor(k.options, "kinematic");
    k.options.paper.dt_m = d;
    out.push_back(std::move(k));
  }
  Setting replay{group + "/predictor=replay", group, b};
  SelectPredictor(replay.options, "replay");
  out.push_back(std::move(replay));
  for (size_t i = first; i < out.size(); ++i) out[i].tags = tags;
}

void PredictorFamily(const ControlStudySettings&, const ExperimentOptions& common,
                     std::vector<Setting>& out) {
  Setting replay{"predictor=replay", "predictor=replay", common};
  SelectPredictor(replay.options, "replay");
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
    Variants("mission=" + name, WithMission(common, name, ControlField("missions") + "[]"), s, out);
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
        ExperimentOptions b = WithMission(common, mission, ControlField("predictor_missions") + "[]");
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
      SelectPredictor(v.options, integrator.first);
      out.push_back(std::move(v));
    }
  }
  for (Setting& v : out) v.tags = {{"predictor", PredictorLabel(v.options)}};
  return out;
}

std::string PredictorLabel(const ExperimentOptions& o) { return PredictorOf(o).name; }

nlohmann::json ControlStudySettings::ToJson() const {
  // Every [control] value used (given or default) is in `control_table`; here is what
  // it resolves to beyond those numbers.
  nlohmann::json j;
  j["control_table"] = table_values;
  j["seeds"] = seeds;
  j["threads"] = threads;
  j["vehicle_model"] = base.vehicle_model;
  if (!vehicle_note.empty()) j["vehicle_note"] = vehicle_note;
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
