#pragma once
// Seeded variants of a quadrotor scenario for the robustness of Table 2 and Fig. 4
// (issue 12, the hidden-scenario style: several scenarios, not one).  Each variant
// moves the initial position and yaw and the (constant) reference position and yaw of
// the configuration's scenario by uniform offsets drawn from a generator seeded with
// the variant's seed; every other field stays as configured.

#include <cstdint>
#include <vector>

#include "simulation/config.h"

namespace quadmr {

// Half-widths of the uniform offsets.
struct VariantScales {
  double initial_position = 0.5;  // m, on each of x, y, z
  double initial_yaw = 0.3;       // rad, on psi
  double reference_position = 1.0;  // m, on each of x_r, y_r, z_r
  double reference_yaw = 0.5;       // rad, on psi_r
};

struct ScenarioVariant {
  std::uint64_t seed = 0;
  Config config;
  double x0 = 0, y0 = 0, z0 = 0, psi0 = 0;     // the variant's initial position and yaw
  double x_r = 0, y_r = 0, z_r = 0, psi_r = 0;  // its constant reference
};

// The offsets are drawn as (x0, y0, z0, psi0, x_r, y_r, z_r, psi_r) from a 64-bit
// Mersenne Twister seeded with `seed`, each as the top 53 bits of one draw mapped to
// [-1, 1) (not std::uniform_real_distribution, whose algorithm the standard leaves
// open, so the variants are the same with every standard library).  A time-varying
// reference is replaced by the constant one at its value at t0 plus the offset.
ScenarioVariant MakeVariant(const Registry& registry, const Config& base, std::uint64_t seed,
                            const VariantScales& scales);

}  // namespace quadmr
