#include "control/experiment.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "core/errors.h"
#include "methods/rk4.h"
#include "control/grid.h"
#include "control/measured_state.h"
#include "control/predictor_registry.h"
#include "control/vehicle_model.h"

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

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// The mean without the slowest 1 % of the ticks: on a shared machine a preemption by
// another process lands in one tick and would dominate the mean, while the ticks with a
// measurement, the dearest by design, are some 15/40 of all and stay in.
double TrimmedMean(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t keep = v.size() - v.size() / 100;
  double sum = 0;
  for (size_t i = 0; i < keep; ++i) sum += v[i];
  return sum / static_cast<double>(keep);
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
  const std::vector<std::string>& vehicles = VehicleModelNames();
  if (std::find(vehicles.begin(), vehicles.end(), o.vehicle_model) == vehicles.end())
    ThrowUnknownChoice(prefix + "model", o.vehicle_model, vehicles);
  if (o.vehicle_model == "quadrotor-rotors") {
    const RotorParams& r = o.vehicle_rotors;
    if (!(r.l > 0 && r.kT > 0 && r.kQ > 0 && r.w_max > 0 && r.tau_m > 0))
      throw InputError(fmt::format(
          "{}vehicle rotors: l, kT, kQ, w_max, tau_m must be > 0 (got {}, {}, {}, {}, {})", prefix,
          r.l, r.kT, r.kQ, r.w_max, r.tau_m));
  }
  if (o.partition.dim != kQuadrotorDim)
    throw InputError(fmt::format("{}partition: must be a quadrotor partition", prefix));
  if (o.predictor == PredictorKind::kPaper || o.predictor == PredictorKind::kKinematic) {
    PaperPredictorOptions p = o.paper;
    p.dt_c = o.dt_c;
    ValidatePaperPredictorOptions(p, prefix);
  }
  if (o.predictor == PredictorKind::kReplay)
    ValidateReplayPredictorOptions(o.replay, o.vehicle_h, prefix);
  if (o.reference_H < 0 ||
      (o.reference_H > 0 && (!IsPositiveMultiple(o.dt_c, o.reference_H) ||
                             !IsPositiveMultiple(o.paper.dt_m, o.reference_H))))
    throw InputError(fmt::format("{}reference_H: must be 0 (off) or divide dt_c and dt_m (got {})",
                                 prefix, o.reference_H));
  const ScatterOptions& sc = o.scatter;
  if (!(sc.position >= 0 && sc.height >= 0 && sc.yaw >= 0 && sc.offset >= 0 && sc.velocity >= 0 &&
        sc.step_min >= 0 && sc.step_max >= sc.step_min))
    throw InputError(fmt::format(
        "{}scatter_*: ranges must be >= 0 and scatter_step_max >= scatter_step_min", prefix));
}

ExperimentOptions ScatteredOptions(const ExperimentOptions& o, std::uint64_t seed) {
  if (!o.scatter.enabled) return o;
  // Its own stream: the sensor's generator is seeded with `seed` itself.
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 0x5CA77E4ULL);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const ScatterOptions& sc = o.scatter;
  ExperimentOptions r = o;
  r.mission.x0 = uniform(-sc.position, sc.position);
  r.mission.y0 = uniform(-sc.position, sc.position);
  r.mission.z0 = o.mission.z0 + uniform(-sc.height, sc.height);
  r.mission.psi0 = uniform(-sc.yaw, sc.yaw);
  const double size = uniform(sc.step_min, sc.step_max);
  r.mission.step_x = uniform(0.0, 1.0) < 0.5 ? -size : size;
  for (double& d : r.start_offset) d = uniform(-sc.offset, sc.offset);
  for (double& v : r.start_velocity) v = uniform(-sc.velocity, sc.velocity);
  return r;
}

namespace {

// The vehicle of each model (control/vehicle_model.h), its initial state from the
// body's 12 and its state names (for failure descriptions).
template <class Vehicle>
Vehicle BuildVehicle(const ExperimentOptions& o);
template <>
OnboardVehicle BuildVehicle<OnboardVehicle>(const ExperimentOptions& o) {
  return OnboardVehicle(o.vehicle_airframe, o.onboard, o.interface);
}
template <>
OnboardRotorsVehicle BuildVehicle<OnboardRotorsVehicle>(const ExperimentOptions& o) {
  return OnboardRotorsVehicle(o.vehicle_airframe, o.onboard, o.interface, o.vehicle_rotors);
}
QuadState InitialState(const OnboardVehicle&, const QuadState& body) { return body; }
RotorsState InitialState(const OnboardRotorsVehicle& v, const QuadState& body) {
  return v.Initial(body);
}
std::vector<std::string> VehicleStateNames(int dim) {
  if (dim == kRotorsDim) return {kRotorsStateNames.begin(), kRotorsStateNames.end()};
  return StateNameList();
}

// One run, split by event: the vehicle step and error integrals, the control tick, and
// the predictor's own measures (time, prediction and integration error).  The errors,
// the sensor and the predictors see the vehicle's first 12 states (the rigid body).
template <class Vehicle, int N>
class Flight {
 public:
  Flight(const ExperimentOptions& o, std::uint64_t seed, bool record_trace)
      : o_(o),
        h_(o.vehicle_h),
        vehicle_(BuildVehicle<Vehicle>(o)),
        rk4_(vehicle_, Partition{"none", N, 0}, h_),
        sensor_(o.sensor, h_, o.dt_c, seed),
        measured_(o.derivative, h_),
        predictor_(MakePredictor(o)),
        shadow_(MakeShadow(o)),
        record_trace_(record_trace) {
    QuadState y0 = QuadState::Zero();
    y0[kX] = o.mission.x0 + o.start_offset[0];
    y0[kY] = o.mission.y0 + o.start_offset[1];
    y0[kZ] = o.mission.z0 + o.start_offset[2];
    y0[kVx] = o.start_velocity[0];
    y0[kVy] = o.start_velocity[1];
    y0[kPsi] = o.mission.psi0;
    rk4_.Reset(0.0, InitialState(vehicle_, y0));
    const std::int64_t n_final = std::llround(o.t_final / h_);
    if (record_trace) {
      result_.trace_t.reserve(static_cast<size_t>(n_final / std::llround(o.trace_dt / h_) + 1));
      result_.trace_e_x.reserve(result_.trace_t.capacity());
    }
    tick_us_.reserve(static_cast<size_t>(n_final / std::llround(o.dt_c / h_) + 1));
  }

  ExperimentResult Run();

 private:
  static std::unique_ptr<Predictor> MakeShadow(const ExperimentOptions& o) {
    if (!(o.reference_H > 0) || o.predictor != PredictorKind::kPaper) return nullptr;
    ExperimentOptions s = o;
    s.paper.integrator = PredictorIntegrator::kRk4;
    s.paper.H = o.reference_H;
    return MakePredictor(s);
  }
  void Fail();
  void Accumulate(std::int64_t n, const QuadState& y);
  void Tick(std::int64_t n, const QuadState& y);
  void Predict(std::int64_t n, bool fresh, const QuadState& y);
  void Finish();

  const ExperimentOptions& o_;
  double h_;
  Vehicle vehicle_;
  Rk4<N> rk4_;
  PoseSensor sensor_;
  MeasuredState measured_;
  std::unique_ptr<Predictor> predictor_, shadow_;
  bool record_trace_;
  ExperimentResult result_;
  std::array<double, 4> sq_{}, ab_{}, prev_{};
  std::int64_t last_arrival_ = 0, held_ticks_ = 0, first_hold_ = -1;
  std::vector<double> tick_us_;
  double pred_sq_ = 0, pred_sq_v_ = 0, shadow_sq_ = 0;
};

template <class Vehicle, int N>
ExperimentResult Flight<Vehicle, N>::Run() {
  const std::int64_t n_final = std::llround(o_.t_final / h_);
  const std::int64_t tick_every = std::llround(o_.dt_c / h_);
  for (std::int64_t n = 0; n <= n_final; ++n) {
    if (n > 0 && !rk4_.AdvanceTo(static_cast<double>(n) * h_)) {
      Fail();
      break;
    }
    const QuadState y = rk4_.y().template head<12>();
    Accumulate(n, y);
    if (n == sensor_.next_sample_step()) sensor_.Sample(n, y);
    if (n % tick_every == 0 && n != n_final) Tick(n, y);
  }
  Finish();
  return std::move(result_);
}

template <class Vehicle, int N>
void Flight<Vehicle, N>::Fail() {
  result_.status = "failed";
  result_.reason = "vehicle: " + rk4_.status().Describe(VehicleStateNames(N));
  result_.rmse.fill(std::numeric_limits<double>::quiet_NaN());
  result_.iae.fill(std::numeric_limits<double>::quiet_NaN());
}

template <class Vehicle, int N>
void Flight<Vehicle, N>::Accumulate(std::int64_t n, const QuadState& y) {
  const double t = static_cast<double>(n) * h_;
  const std::array<double, 4> e = Errors(o_.mission.At(t), y);
  if (n > 0)
    for (size_t i = 0; i < 4; ++i) {
      sq_[i] += 0.5 * h_ * (prev_[i] * prev_[i] + e[i] * e[i]);
      ab_[i] += 0.5 * h_ * (std::abs(prev_[i]) + std::abs(e[i]));
    }
  prev_ = e;
  if (record_trace_ && n % std::llround(o_.trace_dt / h_) == 0) {
    result_.trace_t.push_back(t);
    result_.trace_e_x.push_back(e[0]);
  }
}

template <class Vehicle, int N>
void Flight<Vehicle, N>::Tick(std::int64_t n, const QuadState& y) {
  bool fresh = false;
  PoseMeasurement m;
  while (sensor_.Deliver(n, m)) {
    measured_.Add(m);
    fresh = true;
    last_arrival_ = n;
  }
  Command c;  // zero: hold
  if (n - last_arrival_ > std::llround(o_.hold_timeout / h_)) {
    ++held_ticks_;
    if (first_hold_ < 0) first_hold_ = n;
  } else if (measured_.valid()) {
    Predict(n, fresh, y);
    c = OuterLoop(o_.gains, o_.onboard, o_.mission.At(static_cast<double>(n) * h_),
                  predictor_->estimate());
  }
  predictor_->OnCommand(n, c);
  if (shadow_) shadow_->OnCommand(n, c);
  vehicle_.SetCommand(c);
}

// The predictor's call is what an onboard computer would pay per tick, so only it is
// timed; the errors are taken against the true state at the tick.
template <class Vehicle, int N>
void Flight<Vehicle, N>::Predict(std::int64_t n, bool fresh, const QuadState& y) {
  const auto start = std::chrono::steady_clock::now();
  if (fresh)
    predictor_->OnMeasurement(n, measured_);
  else
    predictor_->OnTick(n);
  tick_us_.push_back(
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  const QuadState& est = predictor_->estimate();
  pred_sq_ += (est.segment<3>(kX) - y.segment<3>(kX)).squaredNorm();
  pred_sq_v_ += (est.segment<3>(kVx) - y.segment<3>(kVx)).squaredNorm();
  if (shadow_) {
    if (fresh)
      shadow_->OnMeasurement(n, measured_);
    else
      shadow_->OnTick(n);
    shadow_sq_ += (est.segment<3>(kX) - shadow_->estimate().segment<3>(kX)).squaredNorm();
  }
}

template <class Vehicle, int N>
void Flight<Vehicle, N>::Finish() {
  ExperimentResult& r = result_;
  if (r.status == "ok")
    for (size_t i = 0; i < 4; ++i) {
      r.rmse[i] = std::sqrt(sq_[i] / o_.t_final);
      r.iae[i] = ab_[i];
    }
  r.held_s = static_cast<double>(held_ticks_) * o_.dt_c;
  if (held_ticks_ > 0 && r.status == "ok") {
    r.status = "held";
    r.reason = fmt::format(
        "no pose measurement for more than hold_timeout = {} s from t = {} s; the controller "
        "held (zero command) for {} s in all",
        o_.hold_timeout, static_cast<double>(first_hold_) * h_, r.held_s);
  }
  r.measurements = sensor_.delivered();
  r.dropped = sensor_.dropped();
  r.predictor_failures = predictor_->failures();
  if (predictor_->failures() > 0 && r.status == "ok")
    r.reason = fmt::format("{} prediction failures, the last: {}", predictor_->failures(),
                           predictor_->last_failure());
  const auto ticks = static_cast<double>(tick_us_.size());
  r.predicted_ticks = static_cast<std::int64_t>(tick_us_.size());
  r.tick_us_median = Median(tick_us_);
  r.tick_us_mean = TrimmedMean(tick_us_);
  r.rhs_per_tick = ticks > 0 ? static_cast<double>(predictor_->rhs_components()) / ticks : 0.0;
  r.prediction_error = ticks > 0 ? std::sqrt(pred_sq_ / ticks) : kNaN;
  r.prediction_error_v = ticks > 0 ? std::sqrt(pred_sq_v_ / ticks) : kNaN;
  r.integration_error = shadow_ && ticks > 0 ? std::sqrt(shadow_sq_ / ticks) : kNaN;
}

}  // namespace

ExperimentResult RunExperiment(const ExperimentOptions& options, std::uint64_t seed,
                               bool record_trace) {
  const ExperimentOptions o = ScatteredOptions(options, seed);
  if (o.vehicle_model == "quadrotor-rotors")
    return Flight<OnboardRotorsVehicle, kRotorsDim>(o, seed, record_trace).Run();
  return Flight<OnboardVehicle, kQuadrotorDim>(o, seed, record_trace).Run();
}

}  // namespace quadmr::control
