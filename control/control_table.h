#pragma once
// The control application's [control] table (SPEC 6.2), as `quadmr study control`,
// `quadmr control` and Python's quadmr.control take it: read and checked into the
// control application's settings (control/settings.h) before any run.

#include <string>
#include <vector>

#include "control/application.h"
#include "control/settings.h"
#include "simulation/config.h"
#include "simulation/registry.h"

namespace quadmr::control {

// Reads config.table["control"]; unknown keys and bad values throw InputError naming
// the field (and for unknown keys the valid ones), the runs bounded by config.limits.
// --quick lowers the default number of seeds to 6 and thins the sweeps (same code path).
ControlStudySettings ParseControlSettings(const Registry& registry, const Config& config,
                                          bool quick);
// The settings of one experiment of the control application (`quadmr control`,
// Python's quadmr.control): a config table (--config and --set) whose top level holds
//   model, airframe, [params], [limits]   as for simulate: the vehicle model (a
//                                         registered model with position states,
//                                         control/vehicle_model.h), the airframe of
//                                         the vehicle and the predictors, its params
//   predictor                             a registered predictor (default
//                                         mr-euler-forward; control/predictor_registry.h)
//   dt_m                                  s, Delta t_m of the predictors that use it (0.15)
//   seeds                                 runs (>= 1, default 6)
//   any key of [control]                  the experiment (latency, rate, t_final,
//                                         mission, controller, vehicle, ...), at the top
//                                         level or in [control]; its study-only keys
//                                         (the sweeps, extras) are read, checked, unused
// Every value is checked before any run (InputError naming the field).
ControlRunOptions ParseControlRun(const Registry& registry, toml::table table);
// The keys of [control] one experiment uses (the study's sweeps and families left out).
const std::vector<std::string>& ControlRunExperimentKeys();
// The keys ParseControlRun takes at the top level beside [control]'s.
const std::vector<std::string>& ControlRunKeys();

// The keys of [control] (for the study catalog).
const std::vector<std::string>& ControlSettingsKeys();

}  // namespace quadmr::control
