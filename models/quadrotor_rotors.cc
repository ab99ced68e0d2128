#include "models/quadrotor_rotors.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>

namespace quadmr {

namespace {
constexpr ComponentMask kBodyBits = AllComponents(kQuadrotorDim);
// Body components that read the wrench.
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

// The terms a held evaluator computes at Hold (SPEC 1.5), each kept where all its inputs
// are held states:
//   trig      sin, cos of phi, theta, psi, tan theta       phi, theta, psi
//   wrench    (u1..u4) of the rotors, eq. (1)'s input       w1..w4
//   thrust    the command u1                                z, vz, phi, theta (and z_r)
//   tilt      phi_d, theta_d                                x, y, vx, vy, psi (x_r, y_r)
//   commands  w_i,cmd of the whole controller and mixer     every body state (ref)
// A reference term is reused only while the reference at the call's t is bitwise the
// one at Hold (scenario `step`: always; `circle`: z_r yes, x_r and y_r no).
struct ClosedLoopQuadrotorRotors::Held {
  bool trig = false, wrench = false, thrust = false, tilt = false, commands = false;
  Reference::Value ref{};
  AttitudeTrig tr{QuadState::Zero()};
  QuadInput wrench_value = QuadInput::Zero();
  double u1 = 0.0, phi_d = 0.0, theta_d = 0.0;
  RotorSpeeds w_cmd = RotorSpeeds::Zero();
};

namespace {
bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool SameReference(const Reference::Value& a, const Reference::Value& b) {
  return SameBits(a.x, b.x) && SameBits(a.y, b.y) && SameBits(a.z, b.z) && SameBits(a.psi, b.psi);
}
bool Covers(ComponentMask held, ComponentMask needed) { return (held & needed) == needed; }
// The controller inputs the requested rotors' mixer rows read (T1c and T3c: u1, u3, u4;
// T2c and T4c: u1, u2, u4).
unsigned InputsOfRotors(ComponentMask which_rotors) {
  unsigned need = 0;
  if (which_rotors & 0x5u) need |= kU1 | kU3 | kU4;
  if (which_rotors & 0xAu) need |= kU1 | kU2 | kU4;
  return need;
}
}  // namespace

void ClosedLoopQuadrotorRotors::Evaluate(double t, const State& y, const ComponentSet& which_set,
                                         State& dydt) const {
  EvaluateWith(t, nullptr, y, which_set.low(), nullptr, dydt);  // a fixed-size model: one word
}

void ClosedLoopQuadrotorRotors::EvaluateWith(double t, const Reference::Value* ref,
                                             const State& y, ComponentMask which,
                                             const Held* held, State& dydt) const {
  const ComponentMask body = which & kBodyBits;
  const ComponentMask rotors = (which >> kW1) & 0xFu;
  const QuadState yb = y.head<12>();
  const RotorSpeeds w = y.tail<4>();
  std::optional<AttitudeTrig> own;
  // Eq. (1)'s angles for the body group; the rotor commands read all three (u1 and the
  // tilt commands).
  const unsigned angles = TrigAnglesOfDynamics(body) | (rotors ? kTrigAll : 0u);
  const AttitudeTrig& tr = held && held->trig ? held->tr
                           : angles           ? own.emplace(yb, angles)
                                              : UnusedTrig();
  if (body) {
    QuadInput u = QuadInput::Zero();
    if (body & kWrenchBits) u = held && held->wrench ? held->wrench_value : RotorWrench(rotors_, w);
    QuadState f = dydt.head<12>();  // entries outside `which` stay as they are
    QuadrotorDynamics(airframe_, yb, tr, u, body, f);
    dydt.head<12>() = f;
  }
  if (rotors) EvaluateRotors(ref ? *ref : reference_.At(t), yb, tr, w, rotors, held, dydt);
}

// w_i' = (w_i,cmd - w_i) / tau_m, with only the commands the requested rotors' mixer
// rows read, or the held w_i,cmd when the controller's every input is held.
void ClosedLoopQuadrotorRotors::EvaluateRotors(const Reference::Value& ref, const QuadState& body,
                                               const AttitudeTrig& tr, const RotorSpeeds& w,
                                               ComponentMask which_rotors, const Held* held,
                                               State& dydt) const {
  RotorSpeeds w_cmd = RotorSpeeds::Zero();
  if (held && held->commands && SameReference(ref, held->ref)) {
    w_cmd = held->w_cmd;
  } else {
    QuadInput command = QuadInput::Zero();
    Control(ref, body, tr, InputsOfRotors(which_rotors), held, command);
    for (int i = 0; i < 4; ++i)
      if ((which_rotors >> i) & 1u) w_cmd[i] = CommandedSpeed(i, command);
  }
  for (int i = 0; i < 4; ++i)
    if ((which_rotors >> i) & 1u) dydt[kW1 + i] = (w_cmd[i] - w[i]) / rotors_.tau_m;
}

// CascadeControl (SPEC 1.2), with the held thrust and tilt commands reused where the
// reference they read is the one at Hold; the same three pieces compute every input.
void ClosedLoopQuadrotorRotors::Control(const Reference::Value& ref, const QuadState& body,
                                        const AttitudeTrig& tr, unsigned need, const Held* held,
                                        QuadInput& command) const {
  if (!held) {
    CascadeControl(airframe_, gains_, ref, body, tr, need, command);
    return;
  }
  if (need & kU1)
    command[0] = held->thrust && SameBits(ref.z, held->ref.z)
                     ? held->u1
                     : ThrustCommand(airframe_, gains_, ref, body, tr);
  double phi_d = 0.0, theta_d = 0.0;
  if (need & (kU2 | kU3)) {
    if (held->tilt && SameBits(ref.x, held->ref.x) && SameBits(ref.y, held->ref.y)) {
      phi_d = held->phi_d;
      theta_d = held->theta_d;
    } else {
      TiltCommands(airframe_, gains_, ref, body, tr, need, phi_d, theta_d);
    }
  }
  RateCommands(gains_, ref, body, phi_d, theta_d, need, command);
}

// w_i,cmd = clamp(sqrt(max(T_ic, 0) / kT), 0, w_max), T_ic = Mixer_i . u_cmd.  The row's
// zero entry meets the input it does not read (u2 for rotors 1, 3; u3 for 2, 4); that
// input is zeroed, so the sum has the same bits whether or not another rotor's request
// computed it (0 x u can be -0.0).
double ClosedLoopQuadrotorRotors::CommandedSpeed(int i, const QuadInput& command) const {
  QuadInput read = command;
  read[i % 2 == 0 ? 1 : 2] = 0.0;
  return RotorSpeedCommand(rotors_, mixer_.row(i).dot(read));
}

class ClosedLoopQuadrotorRotors::HeldEvaluator final : public HeldSlowEvaluator<16> {
 public:
  HeldEvaluator(const ClosedLoopQuadrotorRotors& sys, ComponentMask held) : sys_(sys) {
    terms_.trig = Covers(held, Bit(kPhi) | Bit(kTheta) | Bit(kPsi));
    terms_.wrench = Covers(held, Bit(kW1) | Bit(kW2) | Bit(kW3) | Bit(kW4));
    terms_.thrust = Covers(held, Bit(kZ) | Bit(kVz) | Bit(kPhi) | Bit(kTheta));
    terms_.tilt = Covers(held, Bit(kX) | Bit(kY) | Bit(kVx) | Bit(kVy) | Bit(kPsi));
    terms_.commands = Covers(held, kBodyBits);
  }
  bool holds_anything() const {
    return terms_.trig || terms_.wrench || terms_.thrust || terms_.tilt;
  }

  void Hold(double t, const State& y) override {
    const QuadState yb = y.head<12>();
    Held& h = terms_;
    h.ref = sys_.reference_.At(t);
    h.tr = AttitudeTrig(yb);
    if (h.wrench) h.wrench_value = RotorWrench(sys_.rotors_, y.tail<4>());
    if (h.thrust) h.u1 = ThrustCommand(sys_.airframe_, sys_.gains_, h.ref, yb, h.tr);
    if (h.tilt) TiltCommands(sys_.airframe_, sys_.gains_, h.ref, yb, h.tr, kU2 | kU3, h.phi_d, h.theta_d);
    if (h.commands) {
      // The whole controller from the thrust and tilt commands just held (commands
      // implies thrust and tilt, and h.ref is the reference they read): the pieces
      // CascadeControl is made of, on the same inputs, so bit for bit its result,
      // without the second u1 and the second pair of tanh.
      QuadInput command = QuadInput::Zero();
      sys_.Control(h.ref, yb, h.tr, kU1 | kU2 | kU3 | kU4, &h, command);
      for (int i = 0; i < 4; ++i) h.w_cmd[i] = sys_.CommandedSpeed(i, command);
    }
  }

  void Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const override {
    sys_.EvaluateWith(t, nullptr, y, which.low(), &terms_, dydt);
  }

 private:
  const ClosedLoopQuadrotorRotors& sys_;
  Held terms_;
};

std::unique_ptr<HeldSlowEvaluator<16>> ClosedLoopQuadrotorRotors::MakeHeldSlowEvaluator(
    const ComponentSet& held) const {
  auto e = std::make_unique<HeldEvaluator>(*this, held.low());
  if (!e->holds_anything()) return nullptr;
  return e;
}

// Chain rule through the mixer and the square root:
//   d f_body / d y_body = df/dy of eq. (1) at the rotors' wrench,  d f_body / d w = df/du du/dw
//   d w_i' / d y_body = (1/tau_m) (d w_cmd / d T_ic) Mixer_i du_cmd/dy,  d w_i' / d w_i = -1/tau_m
void ClosedLoopQuadrotorRotors::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  JacobianAt(reference_.At(t), y, jac);
}

void ClosedLoopQuadrotorRotors::JacobianAt(const Reference::Value& ref, const RotorsState& y,
                                           Jacobian& jac) const {
  const QuadState yb = y.head<12>();
  const RotorSpeeds w = y.tail<4>();
  QuadJacobian fy;
  QuadInputJacobian fu;
  QuadrotorDynamicsJacobians(airframe_, yb, RotorWrench(rotors_, w), fy, fu);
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

bool ClosedLoopQuadrotorRotors::EvaluateJacobianBlock(double, const State&, const ComponentSet& block,
                                                      Eigen::MatrixXd& jac) const {
  if ((block.low() & kBodyBits) != 0) return false;  // body rows: the whole chain rule
  jac.setZero();
  // The value JacobianAt writes, bit for bit.
  for (int k = 0; k < jac.rows(); ++k) jac(k, k) = -1.0 / rotors_.tau_m;
  return true;
}

bool ClosedLoopQuadrotorRotors::JacobianBlockIsConstant(const ComponentSet& block) const {
  return (block.low() & kBodyBits) == 0;  // the blocks EvaluateJacobianBlock offers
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
  // Fast path, taken after every fixed step: the tests of the two calls below in one
  // pass where they pass (as the 12-state closed loop's CheckState); anything else
  // goes through them for the reason.
  if ((y.array().abs() <= 1e8).all() && std::abs(y[kTheta]) < 1.5 && std::abs(y[kPhi]) < 1.5)
    return {};
  std::string reason = CheckFiniteAndBounded<16>(y);
  if (!reason.empty()) return reason;
  return CheckQuadrotorState(y.head<12>(), /*closed_loop=*/true);
}

}  // namespace quadmr
