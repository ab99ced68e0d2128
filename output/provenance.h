#pragma once
// Provenance for meta.json and the bench context: what was built, on what, when,
// from which configuration.

#include <nlohmann/json.hpp>

#include "simulation/config.h"

namespace quadmr {

// The build and machine description for meta.json: git hash, compiler and flags,
// SUNDIALS version, CPU, date.
nlohmann::json BuildAndMachineInfo();
// The configuration table as JSON.
nlohmann::json ConfigToJson(const Config& config);

}  // namespace quadmr
