#include "studies/control/experiment.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>

#include "methods/rk4.h"
#include "core/errors.h"
#include "studies/control/grid.h"
#include "studies/control/measured_state.h"

namespace quadmr::control {

namespace {

void RequireMultiple(double value, double step, const std::string& field, const char* step_name) {
  if (!IsPositiveMultiple(value, step))
    throw InputError(fmt::format("{}: must be a positive multiple of {} = {} (got {})", field,
                                 step_name, step, value));
}

void RequirePositiveAirframe(const Airframe& a, const std::string& field) {
  if (!(a.m > 0 && a.Ixx > 0 && a.Iyy > 0 && a.Izz > 0 && a.g > 0 && a.cd >= 0))
    throw InputError(fmt::format(
        "{}: m, Ixx, Iyy, Izz, g must be > 0 and cd >= 0 (got m = {}, Ixx = {}, Iyy = {}, "
        "Izz = {}, cd = {}, g = {})",
        field, a.m, a.Ixx, a.Iyy, a.Izz, a.cd, a.g));
}

std::unique_ptr<Predictor> MakePredictor(const ExperimentOptions& o) {
  switch (o.predictor) {
    case PredictorKind::kNone:
      return std::make_unique<NoModelPredictor>();
    case PredictorKind::kPaper: {
      PaperPredictorOptions p = o.paper;
      p.dt_c = o.dt_c;
      return std::make_unique<PaperPredictor>(o.nominal_airframe, o.onboard, o.partition, p);
    }
    case PredictorKind::kReplay: {
      // A measurement is used at most latency + jitter + one control period after its
      // sample; one more period of margin.
      const double max_age = o.sensor.latency + o.sensor.jitter + 2.0 * o.dt_c;
      return std::make_unique<ReplayPredictor>(o.nominal_airframe, o.onboard, o.interface,
                                               o.partition, o.replay, o.vehicle_h, o.dt_c, max_age);
    }
  }
  throw std::logic_error("unknown predictor kind");
}

// e = reference - state per axis (x, y, z, psi; yaw wrapped).
std::array<double, 4> Errors(const ReferencePose& r, const QuadState& y) {
  return {r.x - y[kX], r.y - y[kY], r.z - y[kZ], WrapAngle(r.psi - y[kPsi])};
}

}  // namespace

void ValidateExperimentOptions(const ExperimentOptions& o, const std::string& prefix) {
  if (!(o.vehicle_h > 0))
    throw InputError(fmt::format("{}vehicle_h: must be > 0 (got {})", prefix, o.vehicle_h));
  RequireMultiple(o.t_final, o.vehicle_h, prefix + "t_final", "vehicle_h");
  RequireMultiple(o.dt_c, o.vehicle_h, prefix + "dt_c", "vehicle_h");
  RequireMultiple(o.trace_dt, o.vehicle_h, prefix + "trace_dt", "vehicle_h");
  ValidatePoseSensorOptions(o.sensor, prefix);
  const double first_arrival = o.sensor.latency + 1.0 / o.sensor.rate + o.sensor.jitter;
  if (!(o.hold_timeout > first_arrival))
    throw InputError(fmt::format(
        "{}hold_timeout: must exceed latency + 1/rate + jitter = {} s, else the controller "
        "holds in normal operation (got {})",
        prefix, first_arrival, o.hold_timeout));
  if (o.derivative.filtered && !(o.derivative.tau > 0))
    throw InputError(
        fmt::format("{}derivative_tau: must be > 0 (got {})", prefix, o.derivative.tau));
  RequirePositiveAirframe(o.vehicle_airframe, prefix + "vehicle airframe");
  RequirePositiveAirframe(o.nominal_airframe, prefix + "predictor airframe");
  const OnboardGains& k = o.onboard;
  if (!(k.alpha_max > 0 && k.alpha_max < 1.5 && k.vxy_max > 0 && k.vz_max > 0 && k.omega_max > 0))
    throw InputError(fmt::format(
        "{}alpha_max in (0, 1.5) rad, vxy_max, vz_max, omega_max > 0 required (got {}, {}, {}, {})",
        prefix, k.alpha_max, k.vxy_max, k.vz_max, k.omega_max));
  if (o.partition.dim != kQuadrotorDim)
    throw InputError(fmt::format("{}partition: must be a quadrotor partition", prefix));
  if (o.predictor == PredictorKind::kPaper) {
    PaperPredictorOptions p = o.paper;
    p.dt_c = o.dt_c;
    ValidatePaperPredictorOptions(p, prefix);
  }
  if (o.predictor == PredictorKind::kReplay)
    ValidateReplayPredictorOptions(o.replay, o.vehicle_h, prefix);
}

ExperimentResult RunExperiment(const ExperimentOptions& o, std::uint64_t seed, bool record_trace) {
  const double h = o.vehicle_h;
  const std::int64_t n_final = std::llround(o.t_final / h);
  const std::int64_t tick_every = std::llround(o.dt_c / h);
  const std::int64_t trace_every = std::llround(o.trace_dt / h);
  const std::int64_t timeout_steps = std::llround(o.hold_timeout / h);

  OnboardVehicle vehicle(o.vehicle_airframe, o.onboard, o.interface);
  Rk4<12> rk4(vehicle, Partition{"none", kQuadrotorDim, 0}, h);
  QuadState y0 = QuadState::Zero();
  y0[kX] = o.mission.x0;
  y0[kY] = o.mission.y0;
  y0[kZ] = o.mission.z0;
  y0[kPsi] = o.mission.psi0;
  rk4.Reset(0.0, y0);
  PoseSensor sensor(o.sensor, h, o.dt_c, seed);
  MeasuredState measured(o.derivative, h);
  const std::unique_ptr<Predictor> predictor = MakePredictor(o);

  ExperimentResult result;
  if (record_trace) {
    result.trace_t.reserve(static_cast<size_t>(n_final / trace_every + 1));
    result.trace_e_x.reserve(result.trace_t.capacity());
  }
  std::array<double, 4> sq{}, ab{}, prev{};
  std::int64_t last_arrival = 0, held_ticks = 0, first_hold = -1;
  PoseMeasurement m;
  for (std::int64_t n = 0; n <= n_final; ++n) {
    if (n > 0 && !rk4.AdvanceTo(static_cast<double>(n) * h)) {
      result.status = "failed";
      result.reason = "vehicle: " + rk4.status().Describe(StateNameList());
      result.rmse.fill(std::numeric_limits<double>::quiet_NaN());
      result.iae.fill(std::numeric_limits<double>::quiet_NaN());
      break;
    }
    const QuadState& y = rk4.y();
    const double t = static_cast<double>(n) * h;
    const std::array<double, 4> e = Errors(o.mission.At(t), y);
    if (n > 0)
      for (int i = 0; i < 4; ++i) {
        sq[i] += 0.5 * h * (prev[i] * prev[i] + e[i] * e[i]);
        ab[i] += 0.5 * h * (std::abs(prev[i]) + std::abs(e[i]));
      }
    prev = e;
    if (record_trace && n % trace_every == 0) {
      result.trace_t.push_back(t);
      result.trace_e_x.push_back(e[0]);
    }
    if (n == sensor.next_sample_step()) sensor.Sample(n, y);
    if (n % tick_every != 0 || n == n_final) continue;

    // Control tick.
    bool fresh = false;
    while (sensor.Deliver(n, m)) {
      measured.Add(m);
      fresh = true;
      last_arrival = n;
    }
    Command c;  // zero: hold
    const bool timed_out = n - last_arrival > timeout_steps;
    if (timed_out) {
      ++held_ticks;
      if (first_hold < 0) first_hold = n;
    } else if (measured.valid()) {
      if (fresh)
        predictor->OnMeasurement(n, measured);
      else
        predictor->OnTick(n);
      c = OuterLoop(o.gains, o.onboard, o.mission.At(t), predictor->estimate());
    }
    predictor->OnCommand(n, c);
    vehicle.SetCommand(c);
  }
  if (result.status == "ok") {
    for (int i = 0; i < 4; ++i) {
      result.rmse[i] = std::sqrt(sq[i] / o.t_final);
      result.iae[i] = ab[i];
    }
  }
  result.held_s = static_cast<double>(held_ticks) * o.dt_c;
  if (held_ticks > 0 && result.status == "ok") {
    result.status = "held";
    result.reason = fmt::format(
        "no pose measurement for more than hold_timeout = {} s from t = {} s; the controller "
        "held (zero command) for {} s in all",
        o.hold_timeout, static_cast<double>(first_hold) * h, result.held_s);
  }
  result.measurements = sensor.delivered();
  result.dropped = sensor.dropped();
  result.predictor_failures = predictor->failures();
  if (predictor->failures() > 0 && result.status == "ok")
    result.reason = fmt::format("{} prediction failures, the last: {}", predictor->failures(),
                                predictor->last_failure());
  return result;
}

}  // namespace quadmr::control
