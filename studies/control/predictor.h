#pragma once
// What feeds the outer loop: a state estimate built from the delayed, low-rate pose.
// The experiment calls, at every control tick where the controller is not holding,
// OnMeasurement (one or more new measurements arrived; `measured` holds the latest) or
// OnTick (none arrived), then reads estimate(); after the outer loop it reports the
// command it sent with OnCommand (also while holding).  Times are vehicle steps.

#include <cstdint>
#include <string>
#include <vector>

#include "models/quadrotor.h"
#include "studies/control/measured_state.h"
#include "studies/control/vehicle.h"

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

 protected:
  Predictor() { estimate_.setZero(); }
  void RecordFailure(std::string reason) {
    ++failures_;
    last_failure_ = std::move(reason);
  }
  QuadState estimate_;

 private:
  std::int64_t failures_ = 0;
  std::string last_failure_;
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

}  // namespace quadmr::control
