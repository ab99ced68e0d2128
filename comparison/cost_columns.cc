#include "comparison/cost_columns.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadmr {

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

bool Has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

const std::vector<std::string>& AllCostColumns() {
  static const std::vector<std::string> v = {"rhs_full_equivalents", "jacobian_evals",
                                             "linear_setups",        "linear_solves",
                                             "steps",                "rejected_steps",
                                             "overhead_us_per_step"};
  return v;
}
}  // namespace

CostBeyondWallTime CostOfRun(const RunStats& s, int dim, double wall_us, double rhs_time_us) {
  CostBeyondWallTime c;
  c.rhs_full_equivalents = s.full_rhs_equivalents(dim);
  c.jacobian_evals = s.jacobian_evals;
  c.linear_setups = s.linear_setups;
  c.linear_solves = s.linear_solves;
  c.steps = s.steps_slow;
  // The hand-written adaptive methods count each level's rejections and the error test
  // failures alike (mri-adaptive: both levels' sum); SUNDIALS only the latter.
  c.rejected_steps = std::max(s.steps_slow_rejected + s.steps_fast_rejected, s.error_test_failures);
  c.overhead_us_per_step =
      std::isfinite(wall_us) && std::isfinite(rhs_time_us) && c.steps > 0
          ? (wall_us - c.rhs_full_equivalents * rhs_time_us) / static_cast<double>(c.steps)
          : kNan;
  return c;
}

std::vector<std::string> CostColumnNames(const std::vector<std::string>& already) {
  std::vector<std::string> out;
  for (const auto& name : AllCostColumns())
    if (!Has(already, name)) out.push_back(name);
  return out;
}

std::vector<CsvWriter::Cell> CostCells(const CostBeyondWallTime& c,
                                       const std::vector<std::string>& already) {
  const std::vector<CsvWriter::Cell> all = {c.rhs_full_equivalents, c.jacobian_evals,
                                            c.linear_setups,        c.linear_solves,
                                            c.steps,                c.rejected_steps,
                                            c.overhead_us_per_step};
  std::vector<CsvWriter::Cell> out;
  for (size_t i = 0; i < all.size(); ++i)
    if (!Has(already, AllCostColumns()[i])) out.push_back(all[i]);
  return out;
}

double MeasureRhsTimeUs(const Problem& problem, const std::vector<double>& times,
                        const Eigen::MatrixXd& states, int repetitions) {
  const int dim = problem.dim();
  if (states.rows() == 0 || states.cols() != dim || repetitions < 1 ||
      times.size() != static_cast<size_t>(states.rows()))
    throw std::invalid_argument("MeasureRhsTimeUs: no states of the problem's dimension");
  const auto system = problem.DynamicSystem();
  const ComponentSet all = ComponentSet::All(dim);
  std::vector<Eigen::VectorXd> y;
  const std::vector<double>& t = times;
  for (Eigen::Index k = 0; k < states.rows(); ++k) y.emplace_back(states.row(k).transpose());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(dim);
  volatile double sink = 0;  // keeps the evaluations from being optimised away
  using Clock = std::chrono::steady_clock;
  const auto pass = [&] {
    for (size_t k = 0; k < y.size(); ++k) {
      system->Evaluate(t[k], y[k], all, f);
      sink = sink + f[0];
    }
  };
  // Many short windows (about 0.1 ms each), the median per call: on a shared machine a
  // window that the scheduler interrupts is an outlier the median leaves out (windows of
  // 2 ms were interrupted about as often as not at a load of 14 on 2 cores).
  const auto w0 = Clock::now();
  pass();
  const double one = std::chrono::duration<double>(Clock::now() - w0).count();
  const long passes = std::clamp(static_cast<long>(1e-4 / std::max(one, 1e-9)), 1L, 100000L);
  std::vector<double> per_call_us;
  for (int r = 0; r < repetitions; ++r) {
    const auto a = Clock::now();
    for (long p = 0; p < passes; ++p) pass();
    const double s = std::chrono::duration<double>(Clock::now() - a).count();
    per_call_us.push_back(1e6 * s / (static_cast<double>(passes) * static_cast<double>(y.size())));
  }
  std::sort(per_call_us.begin(), per_call_us.end());
  const size_t n = per_call_us.size();
  return n % 2 ? per_call_us[n / 2] : 0.5 * (per_call_us[n / 2 - 1] + per_call_us[n / 2]);
}

}  // namespace quadmr
