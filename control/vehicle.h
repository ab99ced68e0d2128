#pragma once
// The vehicle of the control application (SPEC 5): the quadrotor of eq. (1) with its
// own airframe, closed by the onboard loops of the simulator the paper flew
// (tum_simulator's AR.Drone 2.0), and driven by normalised commands that the 40 Hz
// outer loop holds constant between its ticks (zero-order hold).
//
// Onboard loops (evaluated inside the right-hand side, continuous in time):
//   interface `tum` (default): the commands are a heading-frame velocity set-point,
//     v_xb,ref = cmd_pitch v_xy,max, v_yb,ref = cmd_roll v_xy,max,
//     v_z,ref = cmd_vz v_z,max, r_d = cmd_yaw omega_max;
//     v_xb = c psi vx + s psi vy, v_yb = -s psi vx + c psi vy  (heading frame)
//     theta_d = clip( k_v (v_xb,ref - v_xb) / g, +-alpha_max)
//     phi_d   = clip(-k_v (v_yb,ref - v_yb) / g, +-alpha_max)
//   interface `tilt` (the real AR.Drone firmware): tilt fractions,
//     theta_d = cmd_pitch alpha_max, phi_d = -cmd_roll alpha_max.
//   Both: u1 = m (g + k_vz (v_z,ref - vz)) / (c phi c theta)
//         u2 = k_rate (k_att (phi_d - phi) - p),  u3 = k_rate (k_att (theta_d - theta) - q)
//         u4 = k_rate (r_d - r)
// The minus sign of phi_d: eq. (1) has x forward and z up, so vy' = -u1 s phi / m at
// psi = 0 and a positive cmd_roll ("move toward +y_b") needs a negative roll angle.
// Linearising eq. (1) at hover in the heading frame gives a_xb = g theta, a_yb = -g phi,
// which is where theta_d = a_xb / g and phi_d = -a_yb / g come from.

#include <string>

#include "models/quadrotor.h"
#include "control/choice.h"

namespace quadmr::control {

// Normalised commands of the AR.Drone interface, each in [-1, 1].
struct Command {
  double pitch = 0.0;  // forward (+x_b)
  double roll = 0.0;   // left (+y_b)
  double vz = 0.0;     // up
  double yaw = 0.0;    // counter-clockwise seen from above
};

enum class VehicleInterface { kTum, kTilt };
inline const ChoiceTable<VehicleInterface> kVehicleInterfaces = {{"tum", VehicleInterface::kTum},
                                                                 {"tilt", VehicleInterface::kTilt}};

// Limits of the command interface and gains of the onboard loops (SPEC 5).
struct OnboardGains {
  double vxy_max = 1.0;      // m/s at |cmd_pitch| = |cmd_roll| = 1 (tum)
  double vz_max = 1.0;       // m/s at |cmd_vz| = 1
  double omega_max = 1.745;  // rad/s at |cmd_yaw| = 1
  double alpha_max = 0.349;  // rad, tilt limit
  double k_v = 2.0;          // 1/s, horizontal velocity loop (tum)
  double k_vz = 3.0;         // 1/s, vertical velocity loop
  double k_att = 6.0;        // 1/s, attitude loop (SPEC 1.2)
  double k_rate = 0.05;      // N m s, rate loop (SPEC 1.2)
};

// Eq. (1) closed by the onboard loops; the command is held between SetCommand calls.
// Evaluating a group of components computes only the onboard outputs it needs (u1 for
// vx, vy, vz; u2, u3, u4 for p, q, r), as ClosedLoopQuadrotor does.
class OnboardVehicle final : public OdeSystem<12> {
 public:
  OnboardVehicle(const Airframe& airframe, const OnboardGains& gains, VehicleInterface interface)
      : airframe_(airframe), gains_(gains), interface_(interface) {}

  void SetCommand(const Command& c) { command_ = c; }
  const Command& command() const { return command_; }

  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  // df/dy + df/du du/dy (chain rule through the onboard loops; zero slope where a tilt
  // set-point is clipped).
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  std::string CheckState(double t, const State& y) const override;

  // All four onboard outputs at y (for tests and logging).
  QuadInput Inputs(const State& y) const;
  const Airframe& airframe() const { return airframe_; }
  const OnboardGains& gains() const { return gains_; }
  VehicleInterface interface() const { return interface_; }

 private:
  // Desired tilt (phi_d, theta_d) and, for the Jacobian, d(phi_d, theta_d)/d(vx, vy, psi).
  struct Tilt {
    double phi_d, theta_d;
    double dphi[3], dtheta[3];  // w.r.t. vx, vy, psi
  };
  Tilt DesiredTilt(const State& y, const AttitudeTrig& tr) const;
  // The onboard outputs the components in `which` need.
  void OnboardInputs(const State& y, const AttitudeTrig& tr, ComponentMask which,
                     QuadInput& u) const;

  Airframe airframe_;
  OnboardGains gains_;
  VehicleInterface interface_;
  Command command_;
};

}  // namespace quadmr::control
