#pragma once
// Which registered model the control application's vehicle flies (ExperimentOptions::
// vehicle_model).  The pose sensor measures x, y, z, phi, theta, psi and the predictors
// start from the 12-state rigid body of eq. (1), so a vehicle model needs SPEC's 12
// state names x, y, z, vx, vy, vz, phi, theta, psi, p, q, r as its first states (the
// registry's `position` capability says states 0, 1, 2 are x, y, z); states after
// them are the model's own (the rotor speeds of quadrotor-rotors).  Its dynamics are
// closed by the onboard loops of the command interface (control/vehicle.h) in place of
// the SPEC 1.2 cascade: the outer loop's commands, not a reference, drive it.
//
//   quadrotor         eq. (1) with the onboard loops (OnboardVehicle)
//   quadrotor-rotors  SPEC 1.6: the onboard loops' wrench (u1..u4)_cmd goes through
//                     the `+` mixer to rotor speed commands, the rotors follow with the
//                     lag tau_m, and the rigid body sees the wrench of the actual rotor
//                     speeds (OnboardRotorsVehicle)
//
// A model is checked against the registry (CheckVehicleModel): an unknown name lists
// the registered ones; a model without the position states says which are missing; a
// model with them but no onboard vehicle here lists the ones there are.

#include <string>
#include <vector>

#include "models/quadrotor_rotors.h"
#include "simulation/registry.h"
#include "control/vehicle.h"

namespace quadmr::control {

// The registered models the control application has an onboard vehicle for.
const std::vector<std::string>& VehicleModelNames();

// InputError in one line (field e.g. "model") unless `model` is registered, has the 12
// state names of SPEC first, and is one of VehicleModelNames().
void CheckVehicleModel(const Registry& registry, const std::string& model,
                       const std::string& field);

// SPEC 1.6's rotors under the onboard loops of `tum` or `tilt`: states x .. r, w1 .. w4.
class OnboardRotorsVehicle final : public OdeSystem<16> {
 public:
  OnboardRotorsVehicle(const Airframe& airframe, const OnboardGains& gains,
                       VehicleInterface interface, const RotorParams& rotors);

  void SetCommand(const Command& c) { onboard_.SetCommand(c); }
  const Command& command() const { return onboard_.command(); }

  void Evaluate(double t, const State& y, const ComponentSet& which,
                State& dydt) const override;
  // Central differences (step 1e-6 relative): the vehicle is integrated with RK4, which
  // needs no Jacobian; this keeps the OdeSystem contract without a second chain rule.
  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override;
  std::string CheckState(double t, const State& y) const override;

  // The initial state: the body's 12 states, the rotors at hover sqrt(m g / (4 kT)).
  State Initial(const QuadState& body) const;

 private:
  OnboardVehicle onboard_;  // the onboard loops: the commanded wrench
  RotorParams rotors_;
  Eigen::Matrix4d mixer_;
};

}  // namespace quadmr::control
