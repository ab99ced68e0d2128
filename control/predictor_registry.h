#pragma once
// The predictors by name, as the integrators (methods/integrator_registry.h) and the
// models (simulation/registry.h) have theirs: one sorted list in predictor_registry.cc,
// no static self-registration.  The control study, the experiment and the entry points
// (control/application.h, `quadmr control`, Python's quadmr.control) look a predictor up
// here; an unknown name throws InputError "field: unknown value 'x' (valid: ...)".
//
// The names are summary.json's and predictor_cost.csv's `predictor` column:
//   none              the latest measurement as it is (the paper's "without model")
//   mr-euler-forward  the paper's predictor (eq. (4) inputs, mr-euler-forward, H, m)
//   rk4, euler        the same prediction single-rate with step H
//   kinematic         the measured position moved on with the measured velocity
//   replay            the logged commands replayed through the onboard-loop model

#include <memory>
#include <string>
#include <vector>

#include "control/experiment.h"
#include "control/predictor.h"

namespace quadmr::control {

struct PredictorTraits {
  bool model = false;       // integrates a model of the vehicle
  bool uses_dt_m = false;   // extrapolates over Delta t_m (ExperimentOptions::paper.dt_m)
  bool multirate = false;   // its integrator is multirate (uses the partition)
};

struct PredictorInfo {
  std::string name;
  std::string description;
  PredictorTraits traits;
  // What the experiment runs for this name: the kind, and for kPaper the integrator.
  PredictorKind kind = PredictorKind::kNone;
  PredictorIntegrator integrator = PredictorIntegrator::kMrEulerForward;
};

// Every predictor, sorted by name.
const std::vector<PredictorInfo>& PredictorCatalog();
std::vector<std::string> PredictorNames();
// The entry of `name`; InputError "field: unknown value 'x' (valid: ...)" otherwise.
const PredictorInfo& FindPredictor(const std::string& name,
                                   const std::string& field = "predictor");
// The entry the options run (their kind and, for kPaper, integrator).
const PredictorInfo& PredictorOf(const ExperimentOptions& o);
// Sets o.predictor (and o.paper.integrator) to the predictor `name` (FindPredictor).
void SelectPredictor(ExperimentOptions& o, const std::string& name,
                     const std::string& field = "predictor");
// The predictor the options name, built for one run (the experiment's factory).
std::unique_ptr<Predictor> MakePredictor(const ExperimentOptions& o);

}  // namespace quadmr::control
