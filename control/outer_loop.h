#pragma once
// The 40 Hz position loop of the paper's section 6 (SPEC 5), from a state estimate to
// the normalised commands of the vehicle.
//   e_* = rho_* - gamma_*  (reference minus estimate; the yaw error wrapped)
//   u_* = k_* e_*  (P, the paper's)  or  u_* = k_* e_* + kd_* (rho_*' - gamma_*')  (PD,
//         derivative on the estimate's velocity, so a reference step gives no kick)
//   eq. (2): F = sqrt(u_x^2 + u_y^2), beta = atan2(u_y, u_x) - psi,
//            u_x,b = F cos beta, u_y,b = F sin beta   (world -> heading frame)
//   eq. (3) as SPEC 5 reads it (the paper's theta_r = u_y,b is a typo):
//            cmd_pitch = u_x,b / alpha_max, cmd_roll = u_y,b / alpha_max,
//            cmd_vz = u_z / v_z,max, cmd_yaw = u_psi / omega_max, each clipped to [-1, 1].
// Positive cmd_roll means "toward +y_b" (the vehicle turns it into a negative roll).

#include "models/quadrotor.h"
#include "control/vehicle.h"

namespace quadmr::control {

struct OuterLoopGains {
  double k_x = 0.8, k_y = 0.1, k_z = 0.1, k_psi = 0.1;
  double kd_x = 0.0, kd_y = 0.0, kd_z = 0.0, kd_psi = 0.0;  // all zero: the paper's P loop
};

// A reference pose and its time derivative (zero for waypoints).
struct ReferencePose {
  double x = 0, y = 0, z = 0, psi = 0;
  double vx = 0, vy = 0, vz = 0, r = 0;
};

// `limits`: alpha_max, v_z,max and omega_max of the vehicle's command interface.  The
// estimate's angular rates are read as Euler-angle rates (psi' ~ r), as the measured
// state defines them.
Command OuterLoop(const OuterLoopGains& k, const OnboardGains& limits, const ReferencePose& ref,
                  const QuadState& estimate);

}  // namespace quadmr::control
