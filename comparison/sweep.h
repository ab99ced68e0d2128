#pragma once
// One work-precision sweep (SPEC 4.5): a line is a method on a partition over one
// parameter (h, H or rtol); a point is one value of it measured as SPEC 3 asks, its
// global state error and e_pos against the exact reference on the common output grid,
// its cost as wall time and RHS component evaluations.  Shared by the work-precision
// study and the crossover study (SPEC 4.8), which sweeps the same lines per tau_m.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/timing.h"
#include "simulation/problem.h"
#include "comparison/pareto.h"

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
  bool extended = false;  // added by the sweep extension (ExtendSweeps)
};

struct SweepRunSettings {
  double output_dt = 0.1;
  int runs = 5, warmup = 1;
  bool position = true;  // the model has x, y, z (else e_pos is nan)
  // Rounds of the sweep extension (ExtendSweeps): one looser point per line and round.
  int extension_rounds = 8;
};

// One point: a failed run keeps its status and reason (errors +inf); a set-up failure
// inside a solver is a failed point too; an InputError (bad settings) is rethrown.
SweepMeasurement MeasureSweepPoint(const Problem& problem, const SweepRunSettings& settings,
                                   const SweepLine& line, double value,
                                   const Eigen::MatrixXd& exact);

// The point as a work-precision cost point in `metric` ("error" or "e_pos") and cost
// `measure` ("time_us": median of the timed runs; "rhs_evals").
CostPoint ToCostPoint(const SweepMeasurement& p, const std::string& metric,
                      const std::string& measure);

// One point of a sweep to measure: a line's value on problem `group` (a tau_m, a
// scenario).
struct SweepCase {
  size_t group = 0;
  const SweepLine* line = nullptr;
  double value = 0;
  bool extended = false;
};

// SPEC 3's interleaved repetitions over a set of points of one problem: each case is
// prepared, warmed up `settings.warmup` times, and then `settings.runs` rounds time
// every ok point once (TimeInterleaved).  `points[i]` is case i's recorded point
// (MeasureSweepPoint with runs = 0); the result is its timing (empty for a failed one).
std::vector<TimingStats> TimeSweepPoints(const Problem& problem, const SweepRunSettings& settings,
                                         const std::vector<SweepCase>& cases,
                                         const std::vector<SweepMeasurement>& points);

// Recorded runs of every case, then their interleaved timing: the serial form of the
// two phases (scale's precision sweep, `quadmr advise`).
std::vector<SweepMeasurement> MeasureSweepGroup(const Problem& problem,
                                                const SweepRunSettings& settings,
                                                const std::vector<SweepCase>& cases,
                                                const Eigen::MatrixXd& exact);

// A fixed step beyond the output interval, h = j output_dt (j > 1 whole): j, the stride
// of its own mesh in the common grid (MeasureSweepPoint runs it with output_dt = h and
// takes its errors on every j-th row of the reference); else 1.
int CoarseStride(const std::string& parameter_name, double value, double output_dt);

// SPEC 3's sweep extension on the loose side (issue 32): every sweep goes to its limit.
// A line is extended while its loosest (largest) swept value ran ok and has not blown up
// (some metric finite and below kBlowUpError): the next value is the smallest
// output_dt / k (k = 2^a 5^b, so that it divides the output grid, SPEC 6.2) at least
// 1.5 times the loosest step, up to output_dt; then, when `span` (t_final - t0, 0: not
// known) is a whole number N of output intervals, the smallest j output_dt (j dividing N)
// at least 1.5 times it, up to the span, run on its own mesh (CoarseStride); or ten
// times the tolerance, up to
// kLoosestRtol = 0.5 (the options refuse rtol >= 1: must be in (0, 1); 0.5 is the
// loosest of the 1-2-5 ladder below it).  A fixed step beyond its stability limit fails (a failed point, kept
// with its status and reason), and that stops the line.  nullopt: at the limit, failed
// or blown up.
inline constexpr double kLoosestRtol = 0.5;
// --quick keeps the extension short: at most 3 looser points per line.
inline int ExtensionRounds(bool quick) { return quick ? 3 : 8; }
inline constexpr double kBlowUpError = 1.0;
std::optional<double> NextLooserValue(const std::string& parameter_name,
                                      const std::vector<const SweepMeasurement*>& line_points,
                                      double output_dt, double span = 0);

// Measures `cases` with `measure` (any split over ranks inside; points in case order),
// then extends, round by round, every (group, line) that NextLooserValue says needs it,
// until none does or `max_rounds` rounds ran (SweepRunSettings::extension_rounds: 8 in
// full runs, 3 in --quick).  Returns every point: the cases' first, then each round's
// (extended = true).
std::vector<SweepMeasurement> ExtendSweeps(
    std::vector<SweepCase> cases, double output_dt,
    const std::function<std::vector<SweepMeasurement>(const std::vector<SweepCase>&)>& measure,
    int max_rounds = 8, std::vector<SweepCase>* all_cases = nullptr,
    const std::function<double(size_t group)>& span_of = nullptr);

class Progress;

// The two phases of a study's sweep over MPI ranks (SPEC 6.4) with SPEC 3's rules: the
// recorded runs of `cases` split by point (test hook and failures name `what`), the
// sweep extension's rounds likewise when `extend` (settings.extension_rounds), then the timing split by
// group: on one rank every ok point of a group (a tau_m, a scenario) is timed in
// `settings.runs` interleaved rounds.  problems[g] and exact[g] are group g's.  Returns
// every point (cases' order, then the extension's), and the cases they came from.
std::vector<SweepMeasurement> MeasureSweepsOverRanks(
    const std::string& what, Progress& progress, const std::vector<const Problem*>& problems,
    const std::vector<const Eigen::MatrixXd*>& exact, const std::vector<SweepCase>& cases,
    const SweepRunSettings& settings, bool extend, std::vector<SweepCase>* all_cases);

}  // namespace quadmr

namespace quadmr {

// A point as bytes, every field bit for bit, for the split over MPI ranks (SPEC 6.4).
std::string EncodeSweepMeasurement(const SweepMeasurement& p);
SweepMeasurement DecodeSweepMeasurement(const std::string& bytes);
// The timings of one group's points (TimeSweepPoints), likewise.
std::string EncodeTimings(const std::vector<TimingStats>& t);
std::vector<TimingStats> DecodeTimings(const std::string& bytes);

}  // namespace quadmr
