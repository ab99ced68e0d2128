#include "control/vehicle.h"

#include <algorithm>

namespace quadmr::control {

namespace {
constexpr ComponentMask kThrustBits = Bit(kVx) | Bit(kVy) | Bit(kVz);

// clip(v, +-limit) and its slope (0 where clipped).
double Clip(double v, double limit, double& slope) {
  slope = (v > limit || v < -limit) ? 0.0 : 1.0;
  return std::clamp(v, -limit, limit);
}

}  // namespace

OnboardVehicle::Tilt OnboardVehicle::DesiredTilt(const State& y, const AttitudeTrig& tr) const {
  const OnboardGains& k = gains_;
  Tilt out{};
  if (interface_ == VehicleInterface::kTilt) {
    out.theta_d = command_.pitch * k.alpha_max;
    out.phi_d = -command_.roll * k.alpha_max;
    return out;  // no dependence on the state
  }
  const double g = airframe_.g;
  const double vxb = tr.cpsi * y[kVx] + tr.spsi * y[kVy];
  const double vyb = -tr.spsi * y[kVx] + tr.cpsi * y[kVy];
  double s_theta, s_phi;
  out.theta_d = Clip(k.k_v * (command_.pitch * k.vxy_max - vxb) / g, k.alpha_max, s_theta);
  out.phi_d = Clip(-k.k_v * (command_.roll * k.vxy_max - vyb) / g, k.alpha_max, s_phi);
  // d vxb/d(vx, vy, psi) = (c psi, s psi, vyb);  d vyb/d(vx, vy, psi) = (-s psi, c psi, -vxb)
  const double a = s_theta * k.k_v / g, b = s_phi * k.k_v / g;
  out.dtheta[0] = -a * tr.cpsi;
  out.dtheta[1] = -a * tr.spsi;
  out.dtheta[2] = -a * vyb;
  out.dphi[0] = -b * tr.spsi;
  out.dphi[1] = b * tr.cpsi;
  out.dphi[2] = -b * vxb;
  return out;
}

void OnboardVehicle::OnboardInputs(const State& y, const AttitudeTrig& tr, ComponentMask which,
                                   QuadInput& u) const {
  // u1 drives vx, vy, vz; u2 p; u3 q; u4 r.
  const OnboardGains& k = gains_;
  if (which & kThrustBits)
    u[0] = airframe_.m * (airframe_.g + k.k_vz * (command_.vz * k.vz_max - y[kVz])) /
           (tr.cphi * tr.ctheta);
  if (which & (Bit(kP) | Bit(kQ))) {
    const Tilt tilt = DesiredTilt(y, tr);
    if (which & Bit(kP)) u[1] = k.k_rate * (k.k_att * (tilt.phi_d - y[kPhi]) - y[kP]);
    if (which & Bit(kQ)) u[2] = k.k_rate * (k.k_att * (tilt.theta_d - y[kTheta]) - y[kQ]);
  }
  if (which & Bit(kR)) u[3] = k.k_rate * (command_.yaw * k.omega_max - y[kR]);
}

void OnboardVehicle::Evaluate(double, const State& y, const ComponentSet& which_set, State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  const AttitudeTrig tr(y);
  QuadInput u = QuadInput::Zero();
  OnboardInputs(y, tr, which, u);
  QuadrotorDynamics(airframe_, y, tr, u, which, dydt);
}

QuadInput OnboardVehicle::Inputs(const State& y) const {
  QuadInput u;
  OnboardInputs(y, AttitudeTrig(y), AllComponents(12), u);
  return u;
}

void OnboardVehicle::EvaluateJacobian(double, const State& y, Jacobian& jac) const {
  const AttitudeTrig tr(y);
  QuadInput u;
  OnboardInputs(y, tr, AllComponents(12), u);
  QuadJacobian fy;
  QuadInputJacobian fu;
  QuadrotorDynamicsJacobians(airframe_, y, u, fy, fu);

  const OnboardGains& k = gains_;
  Eigen::Matrix<double, 4, 12> uy = Eigen::Matrix<double, 4, 12>::Zero();
  // u1 = m (g + k_vz (v_z,ref - vz)) / (c phi c theta)
  uy(0, kVz) = -airframe_.m * k.k_vz / (tr.cphi * tr.ctheta);
  uy(0, kPhi) = u[0] * tr.sphi / tr.cphi;
  uy(0, kTheta) = u[0] * tr.ttheta;
  // u2 = k_rate (k_att (phi_d - phi) - p), u3 likewise, phi_d and theta_d from DesiredTilt.
  const Tilt tilt = DesiredTilt(y, tr);
  const int tilt_states[3] = {kVx, kVy, kPsi};
  for (int j = 0; j < 3; ++j) {
    uy(1, tilt_states[j]) = k.k_rate * k.k_att * tilt.dphi[j];
    uy(2, tilt_states[j]) = k.k_rate * k.k_att * tilt.dtheta[j];
  }
  uy(1, kPhi) = -k.k_rate * k.k_att;
  uy(1, kP) = -k.k_rate;
  uy(2, kTheta) = -k.k_rate * k.k_att;
  uy(2, kQ) = -k.k_rate;
  // u4 = k_rate (r_d - r)
  uy(3, kR) = -k.k_rate;
  jac = fy + fu * uy;
}

std::string OnboardVehicle::CheckState(double, const State& y) const {
  return CheckQuadrotorState(y, /*closed_loop=*/true);  // u1 divides by c phi c theta
}

}  // namespace quadmr::control
