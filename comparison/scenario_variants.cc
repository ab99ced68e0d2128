#include "comparison/scenario_variants.h"

#include <algorithm>
#include <random>

namespace quadmr {

ScenarioVariant MakeVariant(const Registry& registry, const Config& base, std::uint64_t seed,
                            const VariantScales& scales) {
  std::mt19937_64 rng(seed);
  auto offset = [&rng](double half_width) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
    return half_width * (2 * u - 1);
  };
  const auto problem = BuildProblem(registry, base);
  const Eigen::VectorXd y0 = problem->initial_state();
  const auto& names = problem->state_names();
  auto initial = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return y0[it - names.begin()];
  };
  const Reference::Value r0 = registry.scenario(base.model, base.scenario).reference.value_or(Reference{}).At(
      problem->t0());
  auto reference = [&](const char* key, double scenario_value) {
    const auto it = base.reference.find(key);
    return it == base.reference.end() ? scenario_value : it->second;
  };

  ScenarioVariant v;
  v.seed = seed;
  v.config = base;
  v.x0 = initial("x") + offset(scales.initial_position);
  v.y0 = initial("y") + offset(scales.initial_position);
  v.z0 = initial("z") + offset(scales.initial_position);
  v.psi0 = initial("psi") + offset(scales.initial_yaw);
  v.x_r = reference("x", r0.x) + offset(scales.reference_position);
  v.y_r = reference("y", r0.y) + offset(scales.reference_position);
  v.z_r = reference("z", r0.z) + offset(scales.reference_position);
  v.psi_r = reference("psi", r0.psi) + offset(scales.reference_yaw);
  v.config.initial["x"] = v.x0;
  v.config.initial["y"] = v.y0;
  v.config.initial["z"] = v.z0;
  v.config.initial["psi"] = v.psi0;
  v.config.reference["x"] = v.x_r;
  v.config.reference["y"] = v.y_r;
  v.config.reference["z"] = v.z_r;
  v.config.reference["psi"] = v.psi_r;
  return v;
}

}  // namespace quadmr
