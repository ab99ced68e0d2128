#include "studies/runs/sweep.h"

#include <limits>

#include "studies/runs/split.h"
#include "studies/runs/run_support.h"

namespace quadmr {

// Every field (the gather of SPEC 6.4 must not lose one).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TimingStats, samples_us, mean_us, std_us, min_us, median_us)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(RunStats, steps_slow, steps_fast, steps_slow_rejected,
                                   steps_fast_rejected, rhs_calls_full, rhs_calls_slow,
                                   rhs_calls_fast, rhs_components_slow, rhs_components_fast,
                                   jacobian_evals, linear_setups, linear_solves,
                                   error_test_failures, convergence_failures, wall_time_s)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SweepMeasurement, scenario, method, partition, parameter_name,
                                   status, reason, m, parameter, error, e_pos, timing, stats)

std::string EncodeSweepMeasurement(const SweepMeasurement& p) { return ToCbor(p); }
SweepMeasurement DecodeSweepMeasurement(const std::string& bytes) {
  return FromCbor<SweepMeasurement>(bytes);
}

SweepMeasurement MeasureSweepPoint(const Problem& problem, const SweepRunSettings& st,
                                   const SweepLine& line, double value,
                                   const Eigen::MatrixXd& exact) {
  SweepMeasurement p;
  p.method = line.method;
  p.partition = line.partition.name;
  p.m = line.m;
  p.parameter_name = line.parameter_name;
  p.parameter = value;
  const IntegratorOptions options = line.options(value);
  try {
    const Measured meas = Measure(problem, options, line.partition, st.output_dt, st.runs, st.warmup);
    p.timing = meas.timing;
    p.stats = meas.run.stats;
    p.error = StateErrorOrInf(meas.run, exact);
    p.e_pos = st.position ? PositionErrorOrInf(meas.run, exact)
                          : std::numeric_limits<double>::quiet_NaN();
    p.status = meas.run.status.ok ? "ok" : "failed";
    if (!meas.run.status.ok) p.reason = meas.run.status.Describe(problem.state_names());
  } catch (const InputError&) {
    throw;  // bad settings are the user's to fix, not a point of the plot
  } catch (const std::exception& e) {
    // A set-up failure inside a solver (e.g. a SUNDIALS flag): a failed point, kept.
    p.error = p.e_pos = std::numeric_limits<double>::infinity();
    p.status = "failed";
    p.reason = std::string("set-up: ") + e.what();
  }
  return p;
}

CostPoint ToCostPoint(const SweepMeasurement& p, const std::string& metric,
                      const std::string& measure) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  const bool time = measure == "time_us";
  const bool timed = !p.timing.samples_us.empty();
  return {p.method,
          time ? (timed ? p.timing.min_us : kNan) : static_cast<double>(p.stats.rhs_components()),
          metric == "e_pos" ? p.e_pos : p.error,
          time && timed ? RelativeSpread(p.timing.min_us, p.timing.median_us) : 0.0,
          MethodFamily(p.method, p.partition)};
}

}  // namespace quadmr
