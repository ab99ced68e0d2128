#pragma once
// What feeds the outer loop: a state estimate built from the delayed, low-rate pose.
// The experiment calls, at every control tick where the controller is not holding,
// OnMeasurement (one or more new measurements arrived; `measured` holds the latest) or
// OnTick (none arrived), then reads estimate(); after the outer loop it reports the
// command it sent with OnCommand (also while holding).  Times are vehicle steps.

#include <cstdint>
#include <string>
#include <vector>

#include "methods/run_record.h"
#include "models/quadrotor.h"
#include "control/measured_state.h"
#include "control/vehicle.h"

namespace quadmr::control {

// The SPEC state names, for failure descriptions.
inline std::vector<std::string> StateNameList() {
  return {kQuadrotorStateNames.begin(), kQuadrotorStateNames.end()};
}

class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual void OnMeasurement(std::int64_t tick_step, const MeasuredState& measured) = 0;
  virtual void OnTick(std::int64_t tick_step) = 0;
  virtual void OnCommand(std::int64_t tick_step, const Command& c) = 0;

  const QuadState& estimate() const { return estimate_; }
  // Numerical failures of the prediction (the estimate then falls back to the
  // measurement, or stays where it was between measurements) and the last reason.
  std::int64_t failures() const { return failures_; }
  const std::string& last_failure() const { return last_failure_; }
  // RHS component evaluations of all predictions so far: a cost that does not depend on
  // the machine or its load, beside the measured time per tick.
  std::int64_t rhs_components() const { return rhs_components_; }

 protected:
  Predictor() { estimate_.setZero(); }
  void RecordFailure(std::string reason) {
    ++failures_;
    last_failure_ = std::move(reason);
  }
  void AddWork(const RunStats& s) { rhs_components_ += s.rhs_components(); }
  QuadState estimate_;

 private:
  std::int64_t failures_ = 0;
  std::string last_failure_;
  std::int64_t rhs_components_ = 0;
};

// The paper's "without model": the latest measured state as it is.
class NoModelPredictor final : public Predictor {
 public:
  void OnMeasurement(std::int64_t, const MeasuredState& measured) override {
    estimate_ = measured.state();
  }
  void OnTick(std::int64_t) override {}
  void OnCommand(std::int64_t, const Command&) override {}
};

// Kinematic extrapolation, no model (issue 13): the measured position moved on with the
// measured velocity, everything else as measured,
//   on a new measurement: s = s_meas + v_meas Delta t_m
//   at a tick without one: s = s + v_meas dt_c
// so a reader sees how much of the model predictors' gain a constant-velocity guess
// over the same horizon already gives.
class KinematicPredictor final : public Predictor {
 public:
  KinematicPredictor(double dt_m, double dt_c) : dt_m_(dt_m), dt_c_(dt_c) {}
  void OnMeasurement(std::int64_t, const MeasuredState& measured) override {
    estimate_ = measured.state();
    Advance(dt_m_);
  }
  void OnTick(std::int64_t) override { Advance(dt_c_); }
  void OnCommand(std::int64_t, const Command&) override {}

 private:
  void Advance(double dt) {
    estimate_[kX] += dt * estimate_[kVx];
    estimate_[kY] += dt * estimate_[kVy];
    estimate_[kZ] += dt * estimate_[kVz];
  }
  double dt_m_, dt_c_;
};

}  // namespace quadmr::control
