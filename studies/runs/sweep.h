#pragma once
// One work-precision sweep (SPEC 4.5): a line is a method on a partition over one
// parameter (h, H or rtol); a point is one value of it measured as SPEC 3 asks, its
// global state error and e_pos against the exact reference on the common output grid,
// its cost as wall time and RHS component evaluations.  Shared by the work-precision
// study and the crossover study (SPEC 4.8), which sweeps the same lines per tau_m.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "evaluation/timing.h"
#include "simulation/problem.h"
#include "studies/runs/pareto.h"

namespace quadmr {

struct SweepLine {
  std::string method;  // the curve's label ("mr-euler-forward/m=4", "cvode/BDF")
  Partition partition;
  int m = 1;
  std::string parameter_name;  // "h", "H" or "rtol"
  std::vector<double> values;
  std::function<IntegratorOptions(double)> options;
};

struct SweepMeasurement {
  std::string scenario, method, partition, parameter_name, status, reason;
  int m = 1;
  double parameter = 0, error = 0, e_pos = 0;
  TimingStats timing;
  RunStats stats;
};

struct SweepRunSettings {
  double output_dt = 0.1;
  int runs = 5, warmup = 1;
  bool position = true;  // the model has x, y, z (else e_pos is nan)
};

// One point: a failed run keeps its status and reason (errors +inf); a set-up failure
// inside a solver is a failed point too; an InputError (bad settings) is rethrown.
SweepMeasurement MeasureSweepPoint(const Problem& problem, const SweepRunSettings& settings,
                                   const SweepLine& line, double value,
                                   const Eigen::MatrixXd& exact);

// The point as a work-precision cost point in `metric` ("error" or "e_pos") and cost
// `measure` ("time_us": minimum of the timed runs, with their spread; "rhs_evals").
CostPoint ToCostPoint(const SweepMeasurement& p, const std::string& metric,
                      const std::string& measure);

}  // namespace quadmr

namespace quadmr {

// A point as bytes, every field bit for bit, for the split over MPI ranks (SPEC 6.4).
std::string EncodeSweepMeasurement(const SweepMeasurement& p);
SweepMeasurement DecodeSweepMeasurement(const std::string& bytes);

}  // namespace quadmr
