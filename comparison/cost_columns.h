#pragma once
// Cost beyond wall time (SPEC 3, issue 32 item 2), the same columns appended to every
// study's points: full-RHS equivalents (group calls weighted by their components:
// components / dimension), Jacobian evaluations, factorisations (linear set-ups),
// linear solves, accepted and rejected steps, and the overhead per step
//   overhead_us_per_step = (wall time - RHS equivalents x rhs_time_us) / steps,
// where rhs_time_us is the model's full RHS timed in the same run on the scenario's
// states (MeasureRhsTimeUs), so the two are measured side by side.  What the overhead
// holds: everything a run spends beside full RHS evaluations (step control, stage
// arithmetic, Newton and linear algebra, Jacobian evaluations, SUNDIALS' own
// bookkeeping); a negative value within the noise of the two timings means none.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "methods/run_record.h"
#include "output/csv.h"
#include "simulation/problem.h"

namespace quadmr {

struct CostBeyondWallTime {
  double rhs_full_equivalents = 0;
  std::int64_t jacobian_evals = 0, linear_setups = 0, linear_solves = 0;
  std::int64_t steps = 0;           // accepted steps of the outer (macro) level
  std::int64_t rejected_steps = 0;  // rejected by the error test, every level
  double overhead_us_per_step = 0;  // nan without a wall time or without steps
};

// From a run's counters, the state dimension, its wall time (us; nan when untimed) and
// the RHS time of the same run (us per full evaluation).
CostBeyondWallTime CostOfRun(const RunStats& stats, int dim, double wall_us, double rhs_time_us);

// The column names, in order, and a row's cells (columns a file already has are left
// out by name: work-precision's points.csv has rhs_full_equivalents and jacobian_evals).
std::vector<std::string> CostColumnNames(const std::vector<std::string>& already = {});
std::vector<CsvWriter::Cell> CostCells(const CostBeyondWallTime& c,
                                       const std::vector<std::string>& already = {});

// The time of one full RHS evaluation of `problem` (us), on the rows of `states` at the
// times `t` (e.g. the exact reference's output rows: the scenario's states), through the
// model's system with preallocated vectors (no allocation per call, as inside an
// integrator): `repetitions` timed windows of about 0.1 ms, each over every row at
// least once, the median per call.
double MeasureRhsTimeUs(const Problem& problem, const std::vector<double>& t,
                        const Eigen::MatrixXd& states, int repetitions = 31);

}  // namespace quadmr
