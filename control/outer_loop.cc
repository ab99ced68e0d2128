#include "control/outer_loop.h"

#include <algorithm>
#include <cmath>

#include "control/measured_state.h"

namespace quadmr::control {

Command OuterLoop(const OuterLoopGains& k, const OnboardGains& limits, const ReferencePose& ref,
                  const QuadState& y) {
  const double u_x = k.k_x * (ref.x - y[kX]) + k.kd_x * (ref.vx - y[kVx]);
  const double u_y = k.k_y * (ref.y - y[kY]) + k.kd_y * (ref.vy - y[kVy]);
  const double u_z = k.k_z * (ref.z - y[kZ]) + k.kd_z * (ref.vz - y[kVz]);
  const double u_psi = k.k_psi * WrapAngle(ref.psi - y[kPsi]) + k.kd_psi * (ref.r - y[kR]);
  // Eq. (2).
  const double F = std::hypot(u_x, u_y);
  const double beta = std::atan2(u_y, u_x) - y[kPsi];
  const double u_xb = F * std::cos(beta), u_yb = F * std::sin(beta);
  // Eq. (3).
  auto unit = [](double v) { return std::clamp(v, -1.0, 1.0); };
  Command c;
  c.pitch = unit(u_xb / limits.alpha_max);
  c.roll = unit(u_yb / limits.alpha_max);
  c.vz = unit(u_z / limits.vz_max);
  c.yaw = unit(u_psi / limits.omega_max);
  return c;
}

}  // namespace quadmr::control
