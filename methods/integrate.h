#pragma once
// The loop (odeint's integrate_* functions): drives an integrator across an output
// grid and hands each point to an observer.  The integrator owns the steps; this
// owns where results are taken.

#include <cmath>
#include <cstdint>
#include <vector>

#include "methods/integrator.h"

namespace quadmr {

// Output times t0 + k dt, k = 0 .. count-1, the last one t_final.
struct OutputGrid {
  double t0 = 0.0;
  double t_final = 0.0;
  double dt = 0.0;
  std::int64_t intervals = 0;

  double time(std::int64_t k) const {
    return k == intervals ? t_final : t0 + static_cast<double>(k) * dt;
  }
  std::int64_t size() const { return intervals + 1; }
};

// n >= 1 if x is within relative round-off (1e-9) of the whole number n, else -1: how
// output grids and macro steps are checked against each other.
std::int64_t WholeNumber(double x);

// Validates (t_final - t0) / dt and, for fixed-step methods, dt / macro_step as whole
// numbers; throws InputError naming the field otherwise.  dt <= 0 means "only the
// end point".
OutputGrid MakeOutputGrid(double t0, double t_final, double dt,
                          std::optional<double> macro_step);

// Runs from (t0, y0) over the grid; observer(t, y) at every grid point that was
// reached.  Returns the integrator's status; on failure the points before it have
// been observed.
template <int N, class Observer>
const RunStatus& IntegrateOnGrid(Integrator<N>& integrator, const Vector<N>& y0,
                                 const OutputGrid& grid, Observer&& observer) {
  integrator.Reset(grid.t0, y0);
  observer(grid.t0, y0);
  for (std::int64_t k = 1; k < grid.size(); ++k) {
    const double tk = grid.time(k);
    if (!integrator.AdvanceTo(tk)) break;
    observer(tk, integrator.y());
  }
  return integrator.status();
}

}  // namespace quadmr
