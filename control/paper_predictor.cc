#include "control/paper_predictor.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/errors.h"
#include "methods/explicit_euler.h"
#include "methods/multirate_euler.h"
#include "methods/rk4.h"
#include "control/grid.h"

namespace quadmr::control {

void ValidatePaperPredictorOptions(const PaperPredictorOptions& o, const std::string& prefix) {
  if (!(o.H > 0)) throw InputError(fmt::format("{}predictor_H: must be > 0 (got {})", prefix, o.H));
  if (o.m < 1) throw InputError(fmt::format("{}predictor_m: must be >= 1 (got {})", prefix, o.m));
  if (!IsPositiveMultiple(o.dt_m, o.H))
    throw InputError(fmt::format("{}dt_m: must be a positive multiple of predictor_H = {} (got {})",
                                 prefix, o.H, o.dt_m));
  if (!IsPositiveMultiple(o.dt_c, o.H))
    throw InputError(fmt::format("{}dt_c: must be a positive multiple of predictor_H = {} (got {})",
                                 prefix, o.H, o.dt_c));
  if (!std::isfinite(o.k_pred))
    throw InputError(fmt::format("{}k_pred: must be finite (got {})", prefix, o.k_pred));
}

namespace {

std::unique_ptr<FixedStepIntegrator<12>> MakeIntegrator(const OpenLoopQuadrotor& model,
                                                        const Partition& partition,
                                                        const PaperPredictorOptions& o) {
  switch (o.integrator) {
    case PredictorIntegrator::kMrEulerForward:
      return std::make_unique<MultirateEuler<12>>(model, partition, SlowCoupling::kForward, o.H,
                                                  o.m);
    case PredictorIntegrator::kRk4:
      return std::make_unique<Rk4<12>>(model, partition, o.H);
    case PredictorIntegrator::kEuler:
      return std::make_unique<ExplicitEuler<12>>(model, partition, o.H);
  }
  throw std::logic_error("unknown predictor integrator");
}

}  // namespace

PaperPredictor::PaperPredictor(const Airframe& nominal, const OnboardGains& limits,
                               const Partition& partition, const PaperPredictorOptions& options)
    : options_(options),
      nominal_(nominal),
      limits_(limits),
      model_(nominal),
      integrator_(MakeIntegrator(model_, partition, options)) {
  hover_ << nominal.m * nominal.g, 0.0, 0.0, 0.0;
  input_ = hover_;
}

bool PaperPredictor::Predict(const QuadState& y, double first, const QuadInput& rest, double span) {
  FixedStepIntegrator<12>& integrator = *integrator_;
  integrator.Reset(0.0, y);
  model_.SetInput(input_);
  bool ok = integrator.AdvanceTo(std::min(first, span));
  if (ok && span > first) {
    model_.SetInput(rest);
    ok = integrator.AdvanceTo(span);
  }
  AddWork(integrator.stats());
  if (!ok) {
    RecordFailure("predictor: " + integrator.status().Describe(StateNameList()));
    return false;
  }
  estimate_ = integrator.y();
  return true;
}

void PaperPredictor::OnMeasurement(std::int64_t, const MeasuredState& measured) {
  const double first = options_.horizon == Eq4Horizon::kInterval ? options_.dt_c : options_.dt_m;
  if (!Predict(measured.state(), first, hover_, options_.dt_m)) estimate_ = measured.state();
}

void PaperPredictor::OnTick(std::int64_t) {
  Predict(estimate_, options_.dt_c, input_, options_.dt_c);  // on failure: estimate stays
}

void PaperPredictor::OnCommand(std::int64_t, const Command& c) {
  const double dt = options_.dt_c;
  phi_r_[2] = phi_r_[1];
  phi_r_[1] = phi_r_[0];
  phi_r_[0] = -c.roll * limits_.alpha_max;
  theta_r_[2] = theta_r_[1];
  theta_r_[1] = theta_r_[0];
  theta_r_[0] = c.pitch * limits_.alpha_max;
  vz_r_[1] = vz_r_[0];
  vz_r_[0] = c.vz * limits_.vz_max;
  psi_dot_r_[1] = psi_dot_r_[0];
  psi_dot_r_[0] = c.yaw * limits_.omega_max;
  const double k = options_.k_pred;
  input_[0] = nominal_.m * (nominal_.g + k * (vz_r_[0] - vz_r_[1]) / dt);
  input_[1] = nominal_.Ixx * k * (phi_r_[0] - 2.0 * phi_r_[1] + phi_r_[2]) / (dt * dt);
  input_[2] = nominal_.Iyy * k * (theta_r_[0] - 2.0 * theta_r_[1] + theta_r_[2]) / (dt * dt);
  input_[3] = nominal_.Izz * k * (psi_dot_r_[0] - psi_dot_r_[1]) / dt;
}

}  // namespace quadmr::control
