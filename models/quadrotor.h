#pragma once
// The quadrotor of the paper, eq. (1): 12 ODEs in world-frame position and velocity,
// Euler angles (roll phi, pitch theta, yaw psi) and body rates, x forward, z up,
// thrust u1 and body torques u2..u4.  The reference cascade controller of SPEC 1.2
// closes the loop inside the right-hand side, so the closed loop is an ODE
// y' = f(t, y) with analytic Jacobian (chain rule through the controller).

#include <array>
#include <string_view>

#include "core/ode_system.h"

namespace quadmr {

enum QuadrotorStateIndex : int {
  kX = 0, kY, kZ, kVx, kVy, kVz, kPhi, kTheta, kPsi, kP, kQ, kR
};
inline constexpr int kQuadrotorDim = 12;
inline constexpr std::array<std::string_view, kQuadrotorDim> kQuadrotorStateNames = {
    "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"};

using QuadState = Vector<12>;
using QuadInput = Eigen::Matrix<double, 4, 1>;
using QuadJacobian = Matrix<12>;
using QuadInputJacobian = Eigen::Matrix<double, 12, 4>;

// Airframe parameters of eq. (1).  Airframes are data (models/registry.cc lists
// them; a config's [params] table overrides any field).
struct Airframe {
  double m = 0.4875;     // kg
  double Ixx = 0.00223;  // kg m^2
  double Iyy = 0.00299;
  double Izz = 0.00480;
  double cd = 0.1;       // 1/s, normalised drag
  double g = 9.81;       // m/s^2
};

// Sines and cosines of the Euler angles, computed once per evaluation and shared by
// the dynamics and the controller.  A group evaluation computes only the angles its
// components read (issue 27: the three sincos were half the cost of any group call,
// an empty one included); the pairs of the others are left at 0 and never read.
inline constexpr unsigned kTrigPhi = 1u;    // sphi, cphi
inline constexpr unsigned kTrigTheta = 2u;  // stheta, ctheta, ttheta
inline constexpr unsigned kTrigPsi = 4u;    // spsi, cpsi
inline constexpr unsigned kTrigAll = kTrigPhi | kTrigTheta | kTrigPsi;
struct AttitudeTrig {
  double sphi = 0.0, cphi = 0.0, stheta = 0.0, ctheta = 0.0, spsi = 0.0, cpsi = 0.0,
         ttheta = 0.0;
  explicit AttitudeTrig(const QuadState& y) : AttitudeTrig(y, kTrigAll) {}
  // Only the angles in `angles` (kTrig* bits).
  AttitudeTrig(const QuadState& y, unsigned angles) { Fill(y, angles); }
  // Computes the pairs of `angles` from y; the others stay as they are.
  void Fill(const QuadState& y, unsigned angles);
};
// The angles whose trigonometry eq. (1) reads for the components in `which` (vx', vy':
// all three; vz', phi', psi': phi and theta; theta': phi) and the controller for the
// inputs in `which_inputs` (bit j = u_{j+1}; u1: phi, theta; u2, u3: psi; u4: none).
unsigned TrigAnglesOfDynamics(ComponentMask which);
unsigned TrigAnglesOfInputs(unsigned which_inputs);
// The controller inputs (bits as `which_inputs`) that eq. (1) reads for the components
// in `which`: u1 for vx', vy', vz'; u2, u3, u4 for p', q', r' (the swarm's batched
// kernel calls it too).
unsigned InputsNeededBy(ComponentMask which);

// Eq. (1) for the components in `which`.  Other entries of dydt stay untouched.
void QuadrotorDynamics(const Airframe& af, const QuadState& y, const AttitudeTrig& tr,
                       const QuadInput& u, ComponentMask which, QuadState& dydt);
// df/dy and df/du of eq. (1) at (y, u).
void QuadrotorDynamicsJacobians(const Airframe& af, const QuadState& y,
                                const QuadInput& u, QuadJacobian& fy,
                                QuadInputJacobian& fu);

// States with |theta| >= acos(kSingularCosine) (90 deg less 0.057 deg) are singular
// for eq. (1) (1/cos theta, tan theta); in closed loop |phi| has the same bound, as
// the thrust command divides by cos phi cos theta.
inline constexpr double kSingularCosine = 1e-3;
// Admissibility of a quadrotor state: finite, bounded, attitude away from the
// singularity.  Empty string when fine.
std::string CheckQuadrotorState(const QuadState& y, bool closed_loop);

// Gains of the reference cascade controller (SPEC 1.2).
struct CascadeGains {
  double kp_xy = 1.0, kd_xy = 1.8, kp_z = 2.0, kd_z = 2.5;
  double k_att = 6.0, k_yaw = 3.0, k_rate = 0.05;
  double alpha_max = 0.349;  // rad, tilt saturation A in A tanh(./A)
};

// Position and yaw reference: a constant, or the circle of scenario `circle`.
struct Reference {
  enum class Kind { kConstant, kCircle };
  Kind kind = Kind::kConstant;
  double x = 0, y = 0, z = 0, psi = 0;           // constant (circle: z and psi)
  double radius = 1.0, omega = 1.0;              // circle: (R cos wt, R sin wt, z)
  struct Value { double x, y, z, psi; };
  Value At(double t) const;
};

// The cascade controller of SPEC 1.2; `which_inputs` bit j requests u_{j+1}.
void CascadeControl(const Airframe& af, const CascadeGains& k, const Reference::Value& ref,
                    const QuadState& y, const AttitudeTrig& tr, unsigned which_inputs,
                    QuadInput& u);
// CascadeControl's three pieces, which it calls in this order; a held-slow evaluator
// (SPEC 1.5) calls them too, so each input is computed by the same code on both paths.
//   u1 = m (g + a_z) / (c phi c theta),  a_z = kp_z (z_r - z) - kd_z vz
double ThrustCommand(const Airframe& af, const CascadeGains& k, const Reference::Value& ref,
                     const QuadState& y, const AttitudeTrig& tr);
//   phi_d (bit kU2 of which_inputs), theta_d (bit kU3) from a_x, a_y and psi
void TiltCommands(const Airframe& af, const CascadeGains& k, const Reference::Value& ref,
                  const QuadState& y, const AttitudeTrig& tr, unsigned which_inputs,
                  double& phi_d, double& theta_d);
//   u2, u3, u4 from the tilt commands, the angles and the rates
void RateCommands(const CascadeGains& k, const Reference::Value& ref, const QuadState& y,
                  double phi_d, double theta_d, unsigned which_inputs, QuadInput& u);
// du/dy of the controller (4 x 12).
void CascadeControlJacobian(const Airframe& af, const CascadeGains& k,
                            const Reference::Value& ref, const QuadState& y,
                            Eigen::Matrix<double, 4, 12>& uy);

// Closed loop y' = f(t, y, u(t, y)).  Evaluating a group of components computes only
// the controller outputs those components need (u1 for vx, vy, vz; u2, u3, u4 for
// p, q, r), so the controller is shared but never computed in full for nothing.
class ClosedLoopQuadrotor final : public OdeSystem<12> {
 public:
  ClosedLoopQuadrotor(const Airframe& af, const CascadeGains& gains, const Reference& ref)
      : airframe_(af), gains_(gains), reference_(ref) {}
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  Eigen::Matrix<bool, 12, 12> JacobianPattern() const override;
  std::string CheckState(double t, const State& y) const override;
  // SPEC 1.5: an evaluator that computes once what depends on the `held` states only
  // (the angles' trigonometry, the thrust command u1, the tilt commands phi_d, theta_d,
  // each where all its inputs are held) and reuses it in every call; bit for bit
  // Evaluate.  nullptr when no term has only held inputs (partition `attitude`).
  std::unique_ptr<HeldSlowEvaluator<12>> MakeHeldSlowEvaluator(
      const ComponentSet& held) const override;
  // The controller's output at (t, y), for studies and logging.
  QuadInput Control(double t, const State& y) const;
  // Evaluate and EvaluateJacobian with the reference value given instead of
  // reference_.At(t): the swarm (SPEC 1.7) hands each vehicle its own reference
  // through one vehicle object, without building a vehicle per call.
  void EvaluateAt(const Reference::Value& ref, const QuadState& y, ComponentMask which,
                  QuadState& dydt) const;
  void JacobianAt(const Reference::Value& ref, const QuadState& y, QuadJacobian& jac) const;

  const Airframe& airframe() const { return airframe_; }
  const CascadeGains& gains() const { return gains_; }
  const Reference& reference() const { return reference_; }

 private:
  Airframe airframe_;
  CascadeGains gains_;
  Reference reference_;
};

// Open loop with inputs held constant between SetInput calls: the predictor of the
// control application (paper eq. 4 gives the inputs) and open-loop tests.
class OpenLoopQuadrotor final : public OdeSystem<12> {
 public:
  explicit OpenLoopQuadrotor(const Airframe& af) : airframe_(af) { input_.setZero(); }
  void SetInput(const QuadInput& u) { input_ = u; }
  const QuadInput& input() const { return input_; }
  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  Eigen::Matrix<bool, 12, 12> JacobianPattern() const override;
  std::string CheckState(double t, const State& y) const override;
  const Airframe& airframe() const { return airframe_; }

 private:
  Airframe airframe_;
  QuadInput input_;
};

}  // namespace quadmr
