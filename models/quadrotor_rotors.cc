#include "models/quadrotor_rotors.h"

#include <algorithm>
#include <cmath>

namespace quadmr {

namespace {
constexpr ComponentMask kBodyBits = AllComponents(kQuadrotorDim);
// Body components that read the attitude's sines and cosines (eq. 1) ...
constexpr ComponentMask kTrigBits = Bit(kVx) | Bit(kVy) | Bit(kVz) | Bit(kPhi) |
                                    Bit(kTheta) | Bit(kPsi);
// ... and those that read the wrench.
constexpr ComponentMask kWrenchBits = Bit(kVx) | Bit(kVy) | Bit(kVz) | Bit(kP) | Bit(kQ) |
                                      Bit(kR);
// CascadeControl's request bits: bit j is u_{j+1}.
constexpr unsigned kU1 = 1u, kU2 = 2u, kU3 = 4u, kU4 = 8u;

// For body groups that read no trigonometry (x, y, z, p, q, r): QuadrotorDynamics
// takes one but does not read it, so it is computed once, not per call.
const AttitudeTrig& UnusedTrig() {
  static const AttitudeTrig trig{QuadState::Zero()};
  return trig;
}
}  // namespace

QuadInput RotorWrench(const RotorParams& rp, const RotorSpeeds& w) {
  const RotorSpeeds w2 = w.cwiseProduct(w);
  const RotorSpeeds thrust = rp.kT * w2;  // T_i = kT w_i^2
  return QuadInput(thrust.sum(), rp.l * (thrust[1] - thrust[3]), rp.l * (thrust[2] - thrust[0]),
                   rp.kQ * (w2[0] - w2[1] + w2[2] - w2[3]));
}

Eigen::Matrix4d RotorWrenchJacobian(const RotorParams& rp, const RotorSpeeds& w) {
  // d(kT w^2)/dw = 2 kT w, row by row of RotorWrench.
  const RotorSpeeds dT = 2.0 * rp.kT * w;
  const RotorSpeeds dQ = 2.0 * rp.kQ * w;
  Eigen::Matrix4d b;
  b << dT[0], dT[1], dT[2], dT[3],                      //
      0.0, rp.l * dT[1], 0.0, -rp.l * dT[3],            //
      -rp.l * dT[0], 0.0, rp.l * dT[2], 0.0,            //
      dQ[0], -dQ[1], dQ[2], -dQ[3];
  return b;
}

Eigen::Matrix4d MixerMatrix(const RotorParams& rp) {
  const double c = rp.kQ / rp.kT;
  const double a = 1.0 / (2.0 * rp.l), q = 1.0 / (4.0 * c);
  Eigen::Matrix4d mix;
  mix << 0.25, 0.0, -a, q,  // T1c = u1/4 - u3/(2l) + u4/(4c)
      0.25, a, 0.0, -q,     // T2c = u1/4 + u2/(2l) - u4/(4c)
      0.25, 0.0, a, q,      // T3c = u1/4 + u3/(2l) + u4/(4c)
      0.25, -a, 0.0, -q;    // T4c = u1/4 - u2/(2l) - u4/(4c)
  return mix;
}

double RotorSpeedCommand(const RotorParams& rp, double thrust) {
  return std::clamp(std::sqrt(std::max(thrust, 0.0) / rp.kT), 0.0, rp.w_max);
}

double RotorSpeedCommandDerivative(const RotorParams& rp, double thrust) {
  if (!(thrust > 0.0)) return 0.0;  // max(T, 0) inactive side: constant 0
  const double w = std::sqrt(thrust / rp.kT);
  if (w >= rp.w_max) return 0.0;    // clamped at w_max: constant
  return 1.0 / (2.0 * rp.kT * w);   // d sqrt(T / kT) / dT
}

double HoverRotorSpeed(const Airframe& af, const RotorParams& rp) {
  return std::sqrt(af.m * af.g / (4.0 * rp.kT));
}

void ClosedLoopQuadrotorRotors::Evaluate(double t, const State& y, const ComponentSet& which_set,
                                         State& dydt) const {
  const ComponentMask which = which_set.low();  // a fixed-size model: one word
  const ComponentMask body = which & kBodyBits;
  const ComponentMask rotors = (which >> kW1) & 0xFu;
  const QuadState yb = y.head<12>();
  const RotorSpeeds w = y.tail<4>();
  const AttitudeTrig tr = (body & kTrigBits) || rotors ? AttitudeTrig(yb) : UnusedTrig();
  if (body) {
    const QuadInput u = (body & kWrenchBits) ? RotorWrench(rotors_, w) : QuadInput::Zero();
    QuadState f = dydt.head<12>();  // entries outside `which` stay as they are
    QuadrotorDynamics(airframe_, yb, tr, u, body, f);
    dydt.head<12>() = f;
  }
  if (rotors) EvaluateRotors(t, yb, tr, w, rotors, dydt);
}

// w_i' = (w_i,cmd - w_i) / tau_m, with only the commands the requested rotors' mixer
// rows read (T1c and T3c: u1, u3, u4; T2c and T4c: u1, u2, u4).
void ClosedLoopQuadrotorRotors::EvaluateRotors(double t, const QuadState& body,
                                               const AttitudeTrig& tr, const RotorSpeeds& w,
                                               ComponentMask which_rotors, State& dydt) const {
  unsigned need = 0;
  if (which_rotors & 0x5u) need |= kU1 | kU3 | kU4;
  if (which_rotors & 0xAu) need |= kU1 | kU2 | kU4;
  QuadInput command = QuadInput::Zero();
  CascadeControl(airframe_, gains_, reference_.At(t), body, tr, need, command);
  for (int i = 0; i < 4; ++i) {
    if (!((which_rotors >> i) & 1u)) continue;
    const double thrust = mixer_.row(i).dot(command);
    dydt[kW1 + i] = (RotorSpeedCommand(rotors_, thrust) - w[i]) / rotors_.tau_m;
  }
}

// Chain rule through the mixer and the square root:
//   d f_body / d y_body = df/dy of eq. (1) at the rotors' wrench,  d f_body / d w = df/du du/dw
//   d w_i' / d y_body = (1/tau_m) (d w_cmd / d T_ic) Mixer_i du_cmd/dy,  d w_i' / d w_i = -1/tau_m
void ClosedLoopQuadrotorRotors::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  const QuadState yb = y.head<12>();
  const RotorSpeeds w = y.tail<4>();
  QuadJacobian fy;
  QuadInputJacobian fu;
  QuadrotorDynamicsJacobians(airframe_, yb, RotorWrench(rotors_, w), fy, fu);
  const Reference::Value ref = reference_.At(t);
  QuadInput command;
  CascadeControl(airframe_, gains_, ref, yb, AttitudeTrig(yb), kU1 | kU2 | kU3 | kU4, command);
  Eigen::Matrix<double, 4, 12> uy;
  CascadeControlJacobian(airframe_, gains_, ref, yb, uy);
  const Eigen::Matrix<double, 4, 12> thrust_y = mixer_ * uy;
  const RotorSpeeds thrust = mixer_ * command;

  jac.setZero();
  jac.topLeftCorner<12, 12>() = fy;
  jac.topRightCorner<12, 4>() = fu * RotorWrenchJacobian(rotors_, w);
  for (int i = 0; i < 4; ++i) {
    const double gain = RotorSpeedCommandDerivative(rotors_, thrust[i]) / rotors_.tau_m;
    jac.block<1, 12>(kW1 + i, 0) = gain * thrust_y.row(i);
    jac(kW1 + i, kW1 + i) = -1.0 / rotors_.tau_m;
  }
}

Eigen::Matrix<bool, 16, 16> ClosedLoopQuadrotorRotors::JacobianPattern() const {
  // Sparsity at a generic state (every entry non-zero, rotors near hover so that no
  // clamp is active): the entries of the analytic Jacobian not identically zero.
  RotorsState y;
  const double hover = HoverRotorSpeed(airframe_, rotors_);
  y << 0.3, -0.2, 0.7, 0.11, -0.13, 0.17, 0.05, -0.07, 0.3, 0.19, -0.23, 0.29,
      1.01 * hover, 0.99 * hover, 1.02 * hover, 0.98 * hover;
  // Commands near hover too: the reference at the state's position, the yaw near it.
  ClosedLoopQuadrotorRotors probe(airframe_, rotors_, gains_,
                                  Reference{Reference::Kind::kConstant, 0.35, -0.25, 0.72, 0.31});
  Jacobian j;
  probe.EvaluateJacobian(0.0, y, j);
  return (j.array() != 0.0).matrix();
}

std::string ClosedLoopQuadrotorRotors::CheckState(double, const State& y) const {
  std::string reason = CheckFiniteAndBounded<16>(y);
  if (!reason.empty()) return reason;
  return CheckQuadrotorState(y.head<12>(), /*closed_loop=*/true);
}

}  // namespace quadmr
