#pragma once
// `quadmr study control`'s [control] table (SPEC 6.2): read and checked into the
// control application's settings (control/settings.h) before any run.

#include <string>
#include <vector>

#include "control/settings.h"
#include "simulation/config.h"
#include "simulation/registry.h"

namespace quadmr::control {

// Reads config.table["control"]; unknown keys and bad values throw InputError naming
// the field (and for unknown keys the valid ones), the runs bounded by config.limits.
// --quick lowers the default number of seeds to 6 and thins the sweeps (same code path).
ControlStudySettings ParseControlSettings(const Registry& registry, const Config& config,
                                          bool quick);
// The keys of [control] (for the study catalog).
const std::vector<std::string>& ControlSettingsKeys();

}  // namespace quadmr::control
