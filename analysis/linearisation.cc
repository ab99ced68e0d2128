#include "analysis/linearisation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/errors.h"
#include "evaluation/references.h"
#include "output/study_common.h"

namespace quadmr {

std::vector<LinearisationPoint> LineariseAlongReference(const Problem& problem,
                                                        const std::vector<double>& times,
                                                        const std::string& field) {
  const double h = kLinearisationReferenceStep;
  std::vector<std::int64_t> rows;
  for (double t : times) {
    const double k = (t - problem.t0()) / h;
    const auto row = static_cast<std::int64_t>(std::llround(k));
    if (!(t >= problem.t0() - 1e-12 && t <= problem.t_final() + 1e-12))
      throw InputError(fmt::format("{}: time {} is outside the scenario's span [{}, {}]", field, t,
                                   problem.t0(), problem.t_final()));
    if (std::abs(k - static_cast<double>(row)) > 1e-6)
      throw InputError(fmt::format(
          "{}: time {} is not on the reference grid (multiples of {} s from t0)", field, t, h));
    rows.push_back(row);
  }
  // The whole trajectory on the grid, then rows picked by index: the state at t is the
  // reference's own output at t.
  const RunResult ref = ExactReference(problem, h);
  if (!ref.status.ok)
    throw std::runtime_error("reference run (cvode, rtol = atol = 1e-12) " +
                             ref.status.Describe(problem.state_names()));
  std::vector<LinearisationPoint> points;
  points.reserve(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    LinearisationPoint p;
    p.t = times[i];
    p.y = ref.y.row(static_cast<Eigen::Index>(rows[i])).transpose();
    p.J = problem.Jacobian(p.t, p.y);
    points.push_back(std::move(p));
  }
  return points;
}

std::vector<double> WholeSecondTimes(const Problem& problem) {
  std::vector<double> times;
  for (int k = 0; problem.t0() + k <= problem.t_final() + 1e-9; ++k)
    times.push_back(problem.t0() + k);
  return times;
}

std::vector<double> UniformTimesWithWholeSeconds(const Problem& problem, double dt,
                                                 const std::string& field) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError(fmt::format("{}: must be finite and > 0 (got {})", field, dt));
  std::vector<double> times = WholeSecondTimes(problem);
  const auto n =
      static_cast<std::int64_t>(std::floor((problem.t_final() - problem.t0()) / dt + 1e-9));
  for (std::int64_t k = 0; k <= n; ++k) {
    double t = problem.t0() + static_cast<double>(k) * dt;
    // 20 * 0.05 is a whole second only up to round-off; snap so it merges with it.
    const double whole = problem.t0() + std::round(t - problem.t0());
    if (std::abs(t - whole) < 1e-9) t = whole;
    times.push_back(t);
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  return times;
}

}  // namespace quadmr
