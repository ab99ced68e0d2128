#pragma once
// Time grids of the control application: the vehicle step, the control period and the
// predictors' steps must nest, so that every event falls on a grid point.

#include <algorithm>
#include <cmath>

namespace quadmr::control {

// value = n step for a whole n >= 1 (to 1e-9 relative).
inline bool IsPositiveMultiple(double value, double step) {
  if (!(value > 0) || !(step > 0)) return false;
  const double n = value / step;
  return n >= 1.0 - 1e-9 && std::abs(n - std::round(n)) < 1e-9 * std::max(1.0, n);
}

}  // namespace quadmr::control
