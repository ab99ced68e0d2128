#pragma once
// The quadrotor with rotor dynamics (SPEC 1.6, `quadrotor-rotors`): the 12 states of
// eq. (1) and four rotor speeds w1..w4 that follow their command with a first-order
// lag tau_m.  The SPEC 1.2 controller commands a wrench (u1..u4)_cmd; a `+` mixer turns
// it into rotor speed commands; the rigid body sees the wrench the actual rotor speeds
// make.  The rotor lag is the vehicle's fastest dynamics, so this is the model with a
// physical time-scale separation (|lambda| = 1/tau_m against ~14 1/s for the body).
//
//   T_i = kT w_i^2
//   u1 = T1 + T2 + T3 + T4,  u2 = l (T2 - T4),  u3 = l (T3 - T1),
//   u4 = kQ (w1^2 - w2^2 + w3^2 - w4^2)
//   T1c = u1/4 - u3/(2l) + u4/(4c),  T2c = u1/4 + u2/(2l) - u4/(4c),
//   T3c = u1/4 + u3/(2l) + u4/(4c),  T4c = u1/4 - u2/(2l) - u4/(4c),   c = kQ / kT
//   w_i,cmd = clamp(sqrt(max(T_ic, 0) / kT), 0, w_max),  w_i' = (w_i,cmd - w_i) / tau_m
//
// Rotor 1 front (+x, clockwise from above), 2 left (+y, anticlockwise), 3 back (-x,
// clockwise), 4 right (-y, anticlockwise).

#include <array>
#include <memory>
#include <string_view>

#include "models/quadrotor.h"

namespace quadmr {

inline constexpr int kRotorsDim = 16;
enum RotorStateIndex : int { kW1 = 12, kW2, kW3, kW4 };
inline constexpr std::array<std::string_view, kRotorsDim> kRotorsStateNames = {
    "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
    "w1", "w2", "w3", "w4"};

using RotorsState = Vector<16>;
using RotorSpeeds = Eigen::Matrix<double, 4, 1>;

// Rotor parameters (added to airframe bebop2; plausible values, not measured ones).
struct RotorParams {
  double l = 0.12;       // m, arm
  double kT = 3.32e-6;   // N s^2, thrust coefficient
  double kQ = 5.3e-8;    // N m s^2, drag torque coefficient
  double w_max = 1000;   // rad/s
  double tau_m = 0.02;   // s, motor time constant
};

// The wrench (u1..u4) of eq. (1) that rotor speeds w make.
QuadInput RotorWrench(const RotorParams& rp, const RotorSpeeds& w);
// du/dw of RotorWrench (4 x 4).
Eigen::Matrix4d RotorWrenchJacobian(const RotorParams& rp, const RotorSpeeds& w);
// The commanded thrusts T_ic of the mixer from a commanded wrench (a linear map,
// returned as its 4 x 4 matrix: T_c = MixerMatrix * u_cmd).
Eigen::Matrix4d MixerMatrix(const RotorParams& rp);
// w_i,cmd of the thrust command T_ic: clamp(sqrt(max(T, 0) / kT), 0, w_max).
double RotorSpeedCommand(const RotorParams& rp, double thrust);
// d w_cmd / d T: 1 / (2 kT w_cmd) where neither the max nor the clamp is active, else 0.
double RotorSpeedCommandDerivative(const RotorParams& rp, double thrust);
// Hover: sqrt(m g / (4 kT)).
double HoverRotorSpeed(const Airframe& af, const RotorParams& rp);

// The closed loop of SPEC 1.6: rigid body of eq. (1) (QuadrotorDynamics), controller
// of SPEC 1.2 (CascadeControl), mixer and rotor lags.  A group evaluation computes only
// what its components need: the body's components need the rotor wrench (a few flops)
// and, for vx..psi, the attitude trigonometry; a rotor component needs the controller's
// commands that enter its mixer row (u1, u3, u4 for w1 and w3; u1, u2, u4 for w2, w4).
class ClosedLoopQuadrotorRotors final : public OdeSystem<16> {
 public:
  ClosedLoopQuadrotorRotors(const Airframe& af, const RotorParams& rp, const CascadeGains& gains,
                            const Reference& ref)
      : airframe_(af), rotors_(rp), gains_(gains), reference_(ref), mixer_(MixerMatrix(rp)) {}
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  Eigen::Matrix<bool, 16, 16> JacobianPattern() const override;
  // A block of rotor speeds only (`rotors`' fast group): d w_i'/d w_j = -delta_ij / tau_m,
  // since w_i,cmd reads the body states and the reference only; no other block offered.
  bool EvaluateJacobianBlock(double t, const State& y, const ComponentSet& block,
                             Eigen::MatrixXd& jac) const override;
  // That rotor block is -I / tau_m at every (t, y).
  bool JacobianBlockIsConstant(const ComponentSet& block) const override;
  std::string CheckState(double t, const State& y) const override;
  // SPEC 1.5: an evaluator that computes once what depends on the `held` states only and
  // reuses it in every call, bit for bit Evaluate.  On `rotors` (every body state held)
  // it holds the whole controller and mixer, the four w_i,cmd, so a rotor call is the
  // four lags; elsewhere the angles' trigonometry, the thrust and tilt commands (as the
  // 12-state model) and the rotors' wrench, each where all its inputs are held.  nullptr
  // when no term has only held inputs.
  std::unique_ptr<HeldSlowEvaluator<16>> MakeHeldSlowEvaluator(
      const ComponentSet& held) const override;

  // Evaluate and EvaluateJacobian with the reference value given instead of
  // reference_.At(t): the swarm (SPEC 1.7) hands each vehicle its own reference
  // through one vehicle object, without building a vehicle per call.
  void EvaluateAt(const Reference::Value& ref, const RotorsState& y, ComponentMask which,
                  RotorsState& dydt) const {
    EvaluateWith(0.0, &ref, y, which, nullptr, dydt);
  }
  void JacobianAt(const Reference::Value& ref, const RotorsState& y, Jacobian& jac) const;

  const Airframe& airframe() const { return airframe_; }
  const RotorParams& rotors() const { return rotors_; }

 private:
  struct Held;  // the terms a held evaluator keeps (quadrotor_rotors.cc)
  class HeldEvaluator;
  // Evaluate, and the held evaluator's Evaluate with its terms: one code path, so the
  // two agree bit for bit by construction.  held == nullptr: nothing held; ref ==
  // nullptr: the reference at t.
  void EvaluateWith(double t, const Reference::Value* ref, const State& y, ComponentMask which,
                    const Held* held, State& dydt) const;
  void EvaluateRotors(const Reference::Value& ref, const QuadState& body, const AttitudeTrig& tr,
                      const RotorSpeeds& w, ComponentMask which_rotors, const Held* held,
                      State& dydt) const;
  void Control(const Reference::Value& ref, const QuadState& body, const AttitudeTrig& tr,
               unsigned need, const Held* held, QuadInput& command) const;
  double CommandedSpeed(int i, const QuadInput& command) const;

  Airframe airframe_;
  RotorParams rotors_;
  CascadeGains gains_;
  Reference reference_;
  Eigen::Matrix4d mixer_;
};

}  // namespace quadmr
