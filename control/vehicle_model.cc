#include "control/vehicle_model.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace quadmr::control {

const std::vector<std::string>& VehicleModelNames() {
  static const std::vector<std::string> names = {"quadrotor", "quadrotor-rotors"};
  return names;
}

void CheckVehicleModel(const Registry& registry, const std::string& model,
                       const std::string& field) {
  const std::vector<std::string> models = registry.model_names();
  if (std::find(models.begin(), models.end(), model) == models.end())
    ThrowUnknownChoice(field, model, models);
  const ModelInfo& info = registry.model(model);
  std::vector<std::string> missing;
  for (size_t i = 0; i < kQuadrotorStateNames.size(); ++i) {
    const std::string want(kQuadrotorStateNames[i]);
    if (!info.capabilities.position || i >= info.state_names.size() || info.state_names[i] != want)
      missing.push_back(want);
  }
  if (!missing.empty())
    throw InputError(fmt::format(
        "{}: model '{}' has no position states for the control application (it needs SPEC's "
        "x, y, z, vx, vy, vz, phi, theta, psi, p, q, r as its first states; missing or out of "
        "place: {}; it has: {})",
        field, model, fmt::join(missing, ", "),
        info.state_names.size() > 20 ? fmt::format("{} states", info.state_names.size())
                                     : fmt::format("{}", fmt::join(info.state_names, ", "))));
  const auto& vehicles = VehicleModelNames();
  if (std::find(vehicles.begin(), vehicles.end(), model) == vehicles.end())
    throw InputError(fmt::format(
        "{}: model '{}' has the position states but no onboard vehicle in control/vehicle_model.h "
        "(valid: {})",
        field, model, fmt::join(vehicles, ", ")));
}

OnboardRotorsVehicle::OnboardRotorsVehicle(const Airframe& airframe, const OnboardGains& gains,
                                           VehicleInterface interface, const RotorParams& rotors)
    : onboard_(airframe, gains, interface), rotors_(rotors), mixer_(MixerMatrix(rotors)) {}

void OnboardRotorsVehicle::Evaluate(double, const State& y, const ComponentSet&, State& dydt) const {
  // Every component (RK4 asks for all): the onboard loops' commanded wrench from the
  // body states, the mixer, the rotor lags, and eq. (1) with the rotors' wrench.
  const QuadState body = y.head<12>();
  const RotorSpeeds w = y.tail<4>();
  const Eigen::Vector4d thrust_cmd = mixer_ * onboard_.Inputs(body);
  for (int i = 0; i < 4; ++i)
    dydt[kW1 + i] = (RotorSpeedCommand(rotors_, thrust_cmd[i]) - w[i]) / rotors_.tau_m;
  QuadState body_dot;
  QuadrotorDynamics(onboard_.airframe(), body, AttitudeTrig(body), RotorWrench(rotors_, w),
                    AllComponents(12), body_dot);
  dydt.head<12>() = body_dot;
}

void OnboardRotorsVehicle::EvaluateJacobian(double t, const State& y, Jacobian& jac) const {
  const ComponentSet all = ComponentSet::All(16);
  for (int j = 0; j < 16; ++j) {
    const double d = 1e-6 * std::max(1.0, std::abs(y[j]));
    State plus = y, minus = y, fp, fm;
    plus[j] += d;
    minus[j] -= d;
    Evaluate(t, plus, all, fp);
    Evaluate(t, minus, all, fm);
    jac.col(j) = (fp - fm) / (2 * d);
  }
}

std::string OnboardRotorsVehicle::CheckState(double, const State& y) const {
  const std::string body = CheckQuadrotorState(y.head<12>(), /*closed_loop=*/true);
  if (!body.empty()) return body;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(y[kW1 + i])) return fmt::format("rotor speed w{} is not finite", i + 1);
  return "";
}

OnboardRotorsVehicle::State OnboardRotorsVehicle::Initial(const QuadState& body) const {
  State y;
  y.head<12>() = body;
  y.tail<4>().setConstant(HoverRotorSpeed(onboard_.airframe(), rotors_));
  return y;
}

}  // namespace quadmr::control
