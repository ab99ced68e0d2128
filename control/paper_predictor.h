#pragma once
// The paper's predictor (section 6.1, SPEC 5): the open-loop model of eq. (1) with the
// nominal airframe (Table 1), integrated with mr-euler-forward (partition `paper`,
// H = delta_t_m = delta_t_c = 0.005 s, m = 2):
//   on a new measurement: estimate = Phi_{Delta t_m}(measured state)
//   at a tick without one: estimate = Phi_{Delta t_c}(estimate)
// With `integrator` = rk4 or euler the same prediction runs single-rate with step H.
// Model inputs from eq. (4) with SPEC 5's fixes, from the commands of the last ticks:
//   theta_r = cmd_pitch alpha_max, phi_r = -cmd_roll alpha_max,
//   v_z,r = cmd_vz v_z,max, psi_dot_r = cmd_yaw omega_max,
//   u1 = m (g + k_pred D v_z,r),  u2 = Ixx k_pred D2 phi_r,
//   u3 = Iyy k_pred D2 theta_r,   u4 = Izz k_pred D psi_dot_r,
//   D f = (f_k - f_{k-1}) / dt_c,  D2 f = (f_k - 2 f_{k-1} + f_{k-2}) / dt_c^2
// (divided differences of the command history, which starts at zero: hover).
//
// Over how long does an eq. (4) input act?  Its divided differences describe the change
// of the command over one control period ("k_pred ... the extent the desired state will
// be achieved during Delta t_c"), so by default (`interval`) the input acts for one
// dt_c of a prediction and the rest of Delta t_m continues with the command held, whose
// differences vanish: u = (m g, 0, 0, 0).  The option `dt_m` holds the input over the
// whole Delta t_m instead (the literal reading; a torque impulse then acts for up to 12
// periods).  Between measurements each dt_c step uses the input of its own interval.

#include <memory>

#include "core/partition.h"
#include "methods/integrator.h"
#include "control/choice.h"
#include "control/predictor.h"

namespace quadmr::control {

// Which integrator carries the prediction.  The paper's is mr-euler-forward; rk4 and
// euler (single rate, step H) are there to show what the multirate scheme itself
// contributes: the same model, the same inputs, the same step H (issue 13).
enum class PredictorIntegrator { kMrEulerForward, kRk4, kEuler };
inline const ChoiceTable<PredictorIntegrator> kPredictorIntegrators = {
    {"mr-euler-forward", PredictorIntegrator::kMrEulerForward},
    {"rk4", PredictorIntegrator::kRk4},
    {"euler", PredictorIntegrator::kEuler}};

enum class Eq4Horizon { kInterval, kWholePrediction };
inline const ChoiceTable<Eq4Horizon> kEq4Horizons = {{"interval", Eq4Horizon::kInterval},
                                                     {"dt_m", Eq4Horizon::kWholePrediction}};

struct PaperPredictorOptions {
  double dt_m = 0.15;   // s, Delta t_m
  double dt_c = 0.025;  // s, Delta t_c (the control period)
  double H = 0.005;     // s, delta t_m = delta t_c
  int m = 2;
  double k_pred = 0.2;
  Eq4Horizon horizon = Eq4Horizon::kInterval;
  PredictorIntegrator integrator = PredictorIntegrator::kMrEulerForward;  // m is mr-euler's only
};
// InputError naming the field (prefix e.g. "control.") unless dt_m and dt_c are positive
// multiples of H, m >= 1 and k_pred finite.
void ValidatePaperPredictorOptions(const PaperPredictorOptions& o, const std::string& prefix);

class PaperPredictor final : public Predictor {
 public:
  // `limits`: alpha_max, v_z,max, omega_max of the command interface.
  PaperPredictor(const Airframe& nominal, const OnboardGains& limits, const Partition& partition,
                 const PaperPredictorOptions& options);
  void OnMeasurement(std::int64_t tick_step, const MeasuredState& measured) override;
  void OnTick(std::int64_t tick_step) override;
  void OnCommand(std::int64_t tick_step, const Command& c) override;

  // The eq. (4) input of the current interval.
  const QuadInput& input() const { return input_; }

 private:
  // Integrates the model from y over `span` with the current input for its first
  // `first` seconds and `rest` afterwards; false on a numerical failure.
  bool Predict(const QuadState& y, double first, const QuadInput& rest, double span);

  PaperPredictorOptions options_;
  Airframe nominal_;
  OnboardGains limits_;
  OpenLoopQuadrotor model_;
  std::unique_ptr<FixedStepIntegrator<12>> integrator_;
  // Command history (newest first): phi_r, theta_r over three ticks, v_z,r and
  // psi_dot_r over two.
  double phi_r_[3] = {0, 0, 0}, theta_r_[3] = {0, 0, 0}, vz_r_[2] = {0, 0}, psi_dot_r_[2] = {0, 0};
  QuadInput input_, hover_;
};

}  // namespace quadmr::control
