#include "control/measured_state.h"

#include <cmath>
#include <numbers>

namespace quadmr::control {

double WrapAngle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::remainder(a, kTwoPi);  // in [-pi, pi]
  return a <= -std::numbers::pi ? a + kTwoPi : a;
}

void MeasuredState::Add(const PoseMeasurement& m) {
  // Position (x, y, z) -> velocity (vx, vy, vz); angles (phi, theta, psi) -> (p, q, r).
  constexpr int kValue[6] = {kX, kY, kZ, kPhi, kTheta, kPsi};
  constexpr int kRate[6] = {kVx, kVy, kVz, kP, kQ, kR};
  if (count_ > 0 && m.stamp > stamp_) {
    const double dt = static_cast<double>(m.stamp - stamp_) * h_;
    const double a = options_.filtered ? dt / (options_.tau + dt) : 1.0;
    for (int i = 0; i < 6; ++i) {
      double diff = m.pose[static_cast<size_t>(i)] - state_[kValue[i]];
      if (kValue[i] == kPsi) diff = WrapAngle(diff);
      state_[kRate[i]] += a * (diff / dt - state_[kRate[i]]);
    }
  }
  for (int i = 0; i < 6; ++i) state_[kValue[i]] = m.pose[static_cast<size_t>(i)];
  stamp_ = m.stamp;
  ++count_;
}

}  // namespace quadmr::control
