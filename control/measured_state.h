#pragma once
// The measured state the outer loop and the predictors start from (paper section 6.1):
// the pose as measured, velocities by first-order divided differences of consecutive
// positions, and angular rates likewise from the Euler angles (omega ~ eta dot, valid
// for small angles):
//   v_k = (s_k - s_{k-1}) / (stamp_k - stamp_{k-1}),  (p, q, r)_k = (eta_k - eta_{k-1}) / (...)
// with the yaw difference wrapped to (-pi, pi].  The option `filtered` passes each
// difference through a first-order low-pass (time constant tau), discretised at the
// measurement instants: d_f += a (d_raw - d_f), a = dt / (tau + dt).  Before the second
// measurement the derivatives are zero (the vehicle starts at rest).

#include "models/quadrotor.h"
#include "control/pose_sensor.h"

namespace quadmr::control {

struct DerivativeOptions {
  bool filtered = false;
  double tau = 0.1;  // s, low-pass time constant when filtered
};

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

class MeasuredState {
 public:
  MeasuredState(const DerivativeOptions& options, double h) : options_(options), h_(h) {
    state_.setZero();
  }
  void Add(const PoseMeasurement& m);

  bool valid() const { return count_ > 0; }
  std::int64_t count() const { return count_; }
  std::int64_t stamp() const { return stamp_; }  // vehicle step of the latest sample
  const QuadState& state() const { return state_; }

 private:
  DerivativeOptions options_;
  double h_;
  QuadState state_;
  std::int64_t stamp_ = 0;
  std::int64_t count_ = 0;
};

}  // namespace quadmr::control
