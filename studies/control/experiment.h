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
#include "studies/control/mission.h"
#include "studies/control/outer_loop.h"
#include "studies/control/paper_predictor.h"
#include "studies/control/pose_sensor.h"
#include "studies/control/replay_predictor.h"
#include "studies/control/vehicle.h"

namespace quadmr::control {

enum class PredictorKind { kNone, kPaper, kReplay };

struct ExperimentOptions {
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
};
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
  std::vector<double> trace_t, trace_e_x;  // filled when asked for
};

ExperimentResult RunExperiment(const ExperimentOptions& o, std::uint64_t seed,
                               bool record_trace = false);

}  // namespace quadmr::control
