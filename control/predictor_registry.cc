#include "control/predictor_registry.h"

#include <algorithm>
#include <stdexcept>

#include "core/errors.h"

namespace quadmr::control {

const std::vector<PredictorInfo>& PredictorCatalog() {
  // Sorted by name (a test checks it).
  static const std::vector<PredictorInfo> catalog = {
      {"euler",
       "the paper's prediction (eq. (4) inputs over Delta t_m) integrated single-rate with "
       "explicit Euler at step H",
       {.model = true, .uses_dt_m = true},
       PredictorKind::kPaper,
       PredictorIntegrator::kEuler},
      {"kinematic",
       "no model: the measured position moved on with the measured velocity over Delta t_m",
       {.uses_dt_m = true},
       PredictorKind::kKinematic,
       PredictorIntegrator::kMrEulerForward},
      {"mr-euler-forward",
       "the paper's predictor (section 6.1): eq. (4) inputs, the open-loop model integrated "
       "over Delta t_m with mr-euler-forward (H, m, the partition)",
       {.model = true, .uses_dt_m = true, .multirate = true},
       PredictorKind::kPaper,
       PredictorIntegrator::kMrEulerForward},
      {"none", "the paper's \"without model\": the latest measured state as it is", {},
       PredictorKind::kNone, PredictorIntegrator::kMrEulerForward},
      {"replay",
       "the commands sent since the measurement's stamp replayed through the onboard-loop "
       "model with mr-euler-forward (replay H, m): PX4 EKF2's output predictor",
       {.model = true, .multirate = true},
       PredictorKind::kReplay,
       PredictorIntegrator::kMrEulerForward},
      {"rk4",
       "the paper's prediction (eq. (4) inputs over Delta t_m) integrated single-rate with "
       "classic RK4 at step H",
       {.model = true, .uses_dt_m = true},
       PredictorKind::kPaper,
       PredictorIntegrator::kRk4},
  };
  return catalog;
}

std::vector<std::string> PredictorNames() {
  std::vector<std::string> names;
  for (const auto& p : PredictorCatalog()) names.push_back(p.name);
  return names;
}

const PredictorInfo& FindPredictor(const std::string& name, const std::string& field) {
  for (const auto& p : PredictorCatalog())
    if (p.name == name) return p;
  ThrowUnknownChoice(field, name, PredictorNames());
}

const PredictorInfo& PredictorOf(const ExperimentOptions& o) {
  for (const auto& p : PredictorCatalog())
    if (p.kind == o.predictor && (p.kind != PredictorKind::kPaper || p.integrator == o.paper.integrator))
      return p;
  throw std::logic_error("predictor options match no registered predictor");
}

void SelectPredictor(ExperimentOptions& o, const std::string& name, const std::string& field) {
  const PredictorInfo& p = FindPredictor(name, field);
  o.predictor = p.kind;
  if (p.kind == PredictorKind::kPaper) o.paper.integrator = p.integrator;
}

std::unique_ptr<Predictor> MakePredictor(const ExperimentOptions& o) {
  switch (o.predictor) {
    case PredictorKind::kNone:
      return std::make_unique<NoModelPredictor>();
    case PredictorKind::kPaper: {
      PaperPredictorOptions p = o.paper;
      p.dt_c = o.dt_c;
      return std::make_unique<PaperPredictor>(o.nominal_airframe, o.onboard, o.partition, p);
    }
    case PredictorKind::kKinematic:
      return std::make_unique<KinematicPredictor>(o.paper.dt_m, o.dt_c);
    case PredictorKind::kReplay: {
      // A measurement is used at most latency + jitter + one control period after its
      // sample; one more period of margin.
      const double max_age = o.sensor.latency + o.sensor.jitter + 2.0 * o.dt_c;
      return std::make_unique<ReplayPredictor>(o.nominal_airframe, o.onboard, o.interface,
                                               o.partition, o.replay, o.vehicle_h, o.dt_c, max_age);
    }
  }
  throw std::logic_error("unknown predictor kind");
}

}  // namespace quadmr::control
