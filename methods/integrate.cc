#include "methods/integrate.h"

#include <fmt/format.h>

#include "core/errors.h"

namespace quadmr {

std::int64_t WholeNumber(double x) {
  const double n = std::round(x);
  // Past 2^53 every double is a whole number and the int64 cast overflows (UB):
  // such a count is no grid (the limits refuse it first, SPEC 6.5).
  if (!(n >= 1.0 && n <= 9007199254740992.0)) return -1;
  if (std::abs(x - n) > 1e-9 * std::max(1.0, n)) return -1;
  return static_cast<std::int64_t>(n);
}

OutputGrid MakeOutputGrid(double t0, double t_final, double dt,
                          std::optional<double> macro_step) {
  if (!std::isfinite(t_final) || !(t_final > t0))
    throw InputError(fmt::format("t_final: must be finite and > t0 = {} (got {})", t0, t_final));
  OutputGrid grid{t0, t_final, dt, 1};
  if (dt <= 0.0) {
    grid.dt = t_final - t0;
  } else {
    if (!std::isfinite(dt)) throw InputError("output_dt: must be finite");
    grid.intervals = WholeNumber((t_final - t0) / dt);
    if (grid.intervals < 0)
      throw InputError(fmt::format(
          "output_dt: t_final - t0 = {} is not a whole multiple of output_dt = {}",
          t_final - t0, dt));
  }
  if (macro_step) {
    if (WholeNumber(grid.dt / *macro_step) < 0)
      throw InputError(fmt::format(
          "output_dt: {} is not a whole multiple of the integrator's (macro) step {}",
          grid.dt, *macro_step));
  }
  return grid;
}

}  // namespace quadmr
