#pragma once
// One run of the control application (SPEC 5): the vehicle (RK4 at vehicle_h, its own
// airframe and onboard loops), the pose sensor, the 40 Hz outer loop and a predictor,
// on one seed.
//
// Order of events on the vehicle grid t_n = n h (time kept as the integer n):
//   advance the vehicle to t_n (the command of the last tick held: zero-order hold);
//   accumulate the errors of the true state; take a pose sample if one is due;
//   at a control tick (n a multiple of dt_c / h): collect the delivered measurements,
//   update the estimate (predictor), run the outer loop, send the command.
// The controller holds (sends the zero command: hover for `tum`, level for `tilt`)
// while it has no measurement yet or the last one arrived more than hold_timeout ago;
// a hold after a timeout makes the run's status `held`, with the reason.
//
// Errors e = reference - true state (yaw wrapped) on the vehicle grid over [0, t_final]:
//   RMSE = sqrt((1/T) int e^2 dt),  IAE = int |e| dt  (trapezoidal rule).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/partition.h"
#include "models/quadrotor_rotors.h"
#include "control/mission.h"
#include "control/outer_loop.h"
#include "control/paper_predictor.h"
#include "control/pose_sensor.h"
#include "control/replay_predictor.h"
#include "control/vehicle.h"

namespace quadmr::control {

// kPaper is the model prediction of eq. (4) with PaperPredictorOptions::integrator
// (mr-euler-forward as the paper, or rk4 / euler); kKinematic extrapolates the measured
// position over the same Delta t_m (paper.dt_m) with no model.
enum class PredictorKind { kNone, kPaper, kReplay, kKinematic };

// The second source of randomness (issue 13): the seed also draws where the mission
// starts, the step's size and sign, and how far from that start the vehicle is, so that
// a gain is shown to hold beyond one sensor-noise realisation of one trajectory.
// Drawn from its own generator (the sensor's stays the same, common random numbers):
//   x0, y0 ~ U(-position, position), z0 += U(-height, height), psi0 ~ U(-yaw, yaw),
//   step_x = +-U(step_min, step_max) (sign and size), and the vehicle starts displaced
//   from the reference by U(-offset, offset) per position axis, with a velocity of
//   U(-velocity, velocity) per horizontal axis.
struct ScatterOptions {
  bool enabled = false;
  double position = 1.0, height = 0.5, yaw = 0.5;  // m, m, rad
  double step_min = 0.5, step_max = 1.5;           // m
  double offset = 0.3, velocity = 0.3;             // m, m/s
};

struct ExperimentOptions {
  // The registered model the vehicle flies (control/vehicle_model.h: quadrotor or
  // quadrotor-rotors, SPEC's 12 states first); its airframe is vehicle_airframe, and
  // quadrotor-rotors' rotors are vehicle_rotors.
  std::string vehicle_model = "quadrotor";
  RotorParams vehicle_rotors;
  double t_final = 15.0;      // s
  double vehicle_h = 0.001;   // s, RK4 step of the vehicle
  double dt_c = 0.025;        // s, control period (40 Hz)
  double hold_timeout = 0.5;  // s without a new measurement before the controller holds
  double trace_dt = 0.01;     // s, spacing of the recorded e_x(t)
  Airframe vehicle_airframe;  // the vehicle's own parameters
  Airframe nominal_airframe;  // the predictors' (Table 1 by default)
  OnboardGains onboard;
  VehicleInterface interface = VehicleInterface::kTum;
  PoseSensorOptions sensor;
  DerivativeOptions derivative;
  OuterLoopGains gains;
  PredictorKind predictor = PredictorKind::kNone;
  PaperPredictorOptions paper;  // dt_c is taken from above
  ReplayPredictorOptions replay;
  Partition partition;  // the predictors' fast states (`paper`: {vx, vy, q, r})
  Mission mission;
  ScatterOptions scatter;
  std::array<double, 3> start_offset{};    // m, vehicle start minus the mission's start
  std::array<double, 2> start_velocity{};  // m/s, vx, vy at t = 0
  // > 0: a shadow of the model predictor integrated with rk4 at this step, fed the same
  // measurements and commands, gives the prediction's integration error alone (the
  // model's exact solution against the one the predictor computes).
  double reference_H = 0.0;
};
// The options of one seed: `o` with the scatter draws applied (o itself when disabled).
ExperimentOptions ScatteredOptions(const ExperimentOptions& o, std::uint64_t seed);
// InputError naming the field (prefix e.g. "control.") on inconsistent options.
void ValidateExperimentOptions(const ExperimentOptions& o, const std::string& prefix);

// Axes of the error metrics.
inline constexpr std::array<const char*, 4> kErrorAxes = {"x", "y", "z", "psi"};

struct ExperimentResult {
  std::array<double, 4> rmse{};  // x, y, z, psi; NaN when the run failed
  std::array<double, 4> iae{};
  std::string status = "ok";  // ok | held | failed
  std::string reason;         // empty when ok
  double held_s = 0.0;        // time spent holding after a timeout
  std::int64_t measurements = 0, dropped = 0, predictor_failures = 0;
  // The predictor at the ticks where it fed the controller (not holding):
  //   tick_us_median   median wall time of its call (steady_clock around
  //                    OnMeasurement / OnTick), in microseconds
  //   rhs_per_tick     RHS component evaluations per such tick (machine independent)
  //   prediction_error RMS over those ticks of |estimate - true state| in position (m);
  //   prediction_error_v the same in velocity (m/s)
  //   integration_error RMS of |estimate - shadow| in position (m) when reference_H > 0,
  //                    else NaN
  //   tick_us_mean     the mean without the slowest 1 % of ticks (preemptions); ticks
  //                    with a measurement cost Delta t_m / dt_c times more than the
  //                    others, which the median hides
  double tick_us_median = 0.0, tick_us_mean = 0.0, rhs_per_tick = 0.0;
  double prediction_error = 0.0, prediction_error_v = 0.0, integration_error = 0.0;
  std::int64_t predicted_ticks = 0;
  std::vector<double> trace_t, trace_e_x;  // filled when asked for
};

// One run on one seed.  The predictor is o.predictor (control/predictor_registry.h
// names them), the vehicle o.vehicle_model; RunControl (control/application.h) runs
// and writes a whole experiment over seeds.
ExperimentResult RunExperiment(const ExperimentOptions& o, std::uint64_t seed,
                               bool record_trace = false);

}  // namespace quadmr::control
