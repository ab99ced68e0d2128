#pragma once
// A second predictor, beyond the paper: the "output predictor" of PX4's EKF2 and the
// control-driven prediction of tum_ardrone.  It knows when each measurement was taken
// (its stamp) and which commands the vehicle received since, and replays them through a
// model of the vehicle *with its onboard loops* (OnboardVehicle with the nominal airframe
// and the interface the vehicle has), integrated with mr-euler-forward (partition
// `paper`, H = 0.001 s by default so that the stamps, on the vehicle's 1 ms grid, lie on
// the model's grid; m = 2):
//   on a new measurement with stamp t_s at tick t_k:
//     estimate = Phi(t_s -> t_k; commands c_j held on [t_j, t_j+1)) (measured state)
//   at a tick without one: estimate = Phi(t_k-1 -> t_k; c_k-1) (estimate)
// The paper's predictor instead extrapolates a fixed Delta t_m with eq. (4)'s inputs.

#include <vector>

#include "methods/multirate_euler.h"
#include "core/partition.h"
#include "control/predictor.h"

namespace quadmr::control {

struct ReplayPredictorOptions {
  double H = 0.001;  // s; must divide the vehicle step
  int m = 2;
};
void ValidateReplayPredictorOptions(const ReplayPredictorOptions& o, double vehicle_h,
                                    const std::string& prefix);

class ReplayPredictor final : public Predictor {
 public:
  // h: the vehicle step (the unit of stamps); max_age: the oldest measurement age to
  // expect, in seconds (sizes the command log once, here).
  ReplayPredictor(const Airframe& nominal, const OnboardGains& gains, VehicleInterface interface,
                  const Partition& partition, const ReplayPredictorOptions& options, double h,
                  double dt_c, double max_age);
  void OnMeasurement(std::int64_t tick_step, const MeasuredState& measured) override;
  void OnTick(std::int64_t tick_step) override;
  void OnCommand(std::int64_t tick_step, const Command& c) override;

 private:
  struct Logged {
    std::int64_t step;
    Command command;
  };
  // The i-th logged command, 0 = oldest kept.
  const Logged& logged(size_t i) const { return log_[(head_ + i) % log_.size()]; }
  // Integrates from y at step `from` to step `to` replaying the log; false on failure.
  bool Replay(const QuadState& y, std::int64_t from, std::int64_t to);

  double h_;
  OnboardVehicle model_;
  MultirateEuler<12> integrator_;
  std::vector<Logged> log_;  // ring buffer, fixed capacity
  size_t head_ = 0, size_ = 0;
  std::int64_t last_tick_ = 0;
};

}  // namespace quadmr::control
