#include "comparison/sweep.h"

#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "comparison/split.h"
#include "output/study_common.h"
#include "comparison/run_support.h"

namespace quadmr {

// Every field (the gather of SPEC 6.4 must not lose one).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TimingStats, samples_us, mean_us, std_us, min_us, median_us,
                                   ci95_low_us, ci95_high_us, ci_level)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(RunStats, steps_slow, steps_fast, steps_slow_rejected,
                                   steps_fast_rejected, rhs_calls_full, rhs_calls_slow,
                                   rhs_calls_fast, rhs_components_slow, rhs_components_fast,
                                   jacobian_evals, linear_setups, linear_solves,
                                   error_test_failures, convergence_failures, wall_time_s)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SweepMeasurement, scenario, method, partition, parameter_name,
                                   status, reason, m, parameter, error, e_pos, timing, stats,
                                   extended)

std::string EncodeSweepMeasurement(const SweepMeasurement& p) { return ToCbor(p); }
SweepMeasurement DecodeSweepMeasurement(const std::string& bytes) {
  return FromCbor<SweepMeasurement>(bytes);
}
std::string EncodeTimings(const std::vector<TimingStats>& t) { return ToCbor(t); }
std::vector<TimingStats> DecodeTimings(const std::string& bytes) {
  return FromCbor<std::vector<TimingStats>>(bytes);
}

int CoarseStride(const std::string& parameter_name, double value, double output_dt) {
  if (parameter_name == "rtol" || !(value > output_dt * (1 + 1e-9))) return 1;
  const double j = std::round(value / output_dt);
  return std::abs(value / output_dt - j) <= 1e-9 * j ? static_cast<int>(j) : 1;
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
    // A step beyond the output interval (the sweep extension's h = j output_dt, j
    // dividing the span's intervals) runs on its own mesh, output_dt = h (SPEC 6.2), and
    // its errors are taken there (SPEC 3: on the method's own macro mesh), against every
    // j-th row of the reference.
    const int every = CoarseStride(line.parameter_name, value, st.output_dt);
    const double output_dt = every > 1 ? value : st.output_dt;
    const Measured meas = Measure(problem, options, line.partition, output_dt, st.runs, st.warmup);
    Eigen::MatrixXd coarse;
    if (every > 1) {
      coarse.resize((exact.rows() - 1) / every + 1, exact.cols());
      for (Eigen::Index i = 0; i < coarse.rows(); ++i) coarse.row(i) = exact.row(i * every);
    }
    const Eigen::MatrixXd& reference = every > 1 ? coarse : exact;
    p.timing = meas.timing;
    p.stats = meas.run.stats;
    p.error = StateErrorOrInf(meas.run, reference);
    p.e_pos = st.position ? PositionErrorOrInf(meas.run, reference)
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
          time ? (timed ? p.timing.median_us : kNan) : static_cast<double>(p.stats.rhs_components()),
          metric == "e_pos" ? p.e_pos : p.error,
          time && timed ? RelativeSpread(p.timing.min_us, p.timing.median_us) : 0.0,
          MethodFamily(p.method, p.partition)};
}

std::vector<TimingStats> TimeSweepPoints(const Problem& problem, const SweepRunSettings& st,
                                         const std::vector<SweepCase>& cases,
                                         const std::vector<SweepMeasurement>& points) {
  std::vector<TimingStats> out(cases.size());
  std::vector<std::unique_ptr<PreparedRun>> prepared;
  std::vector<PreparedRun*> runs;
  std::vector<OutputGrid> grids;
  std::vector<size_t> index;
  for (size_t i = 0; i < cases.size(); ++i) {
    if (points[i].status != "ok") continue;
    prepared.push_back(problem.Prepare(cases[i].line->options(cases[i].value),
                                       cases[i].line->partition));
    runs.push_back(prepared.back().get());
    grids.push_back(problem.Grid(0.0, prepared.back()->macro_step()));
    index.push_back(i);
  }
  if (st.runs < 1) return out;
  std::vector<TimingStats> timed = TimeInterleaved(runs, grids, st.runs, st.warmup);
  for (size_t k = 0; k < index.size(); ++k) out[index[k]] = std::move(timed[k]);
  return out;
}

std::vector<SweepMeasurement> MeasureSweepGroup(const Problem& problem, const SweepRunSettings& st,
                                                const std::vector<SweepCase>& cases,
                                                const Eigen::MatrixXd& exact) {
  SweepRunSettings record = st;
  record.runs = 0;
  std::vector<SweepMeasurement> points;
  for (const SweepCase& c : cases) {
    points.push_back(MeasureSweepPoint(problem, record, *c.line, c.value, exact));
    points.back().extended = c.extended;
  }
  std::vector<TimingStats> timing = TimeSweepPoints(problem, st, cases, points);
  for (size_t i = 0; i < points.size(); ++i) points[i].timing = std::move(timing[i]);
  return points;
}

std::optional<double> NextLooserValue(const std::string& parameter_name,
                                      const std::vector<const SweepMeasurement*>& line,
                                      double output_dt, double span) {
  const SweepMeasurement* loosest = nullptr;
  for (const SweepMeasurement* p : line)
    if (!loosest || p->parameter > loosest->parameter) loosest = p;
  if (!loosest || loosest->status != "ok") return std::nullopt;  // beyond the stability limit
  // Blown up: an ok run whose every metric is nan, infinite or at least 1 (100 % error)
  // is as loose as a sweep can usefully go (e_pos is nan without position states).
  const auto usable = [](double e) { return std::isfinite(e) && e < kBlowUpError; };
  if (!usable(loosest->error) && !usable(loosest->e_pos)) return std::nullopt;
  const double v = loosest->parameter;
  if (parameter_name == "rtol") {
    if (v >= kLoosestRtol * (1 - 1e-9)) return std::nullopt;
    return std::min(kLoosestRtol, 10 * v);
  }
  // Fixed steps: output_dt / k with k = 2^a 5^b (0.1, 0.05, 0.025, 0.02, 0.01, ... for
  // output_dt = 0.1), the largest such k with output_dt / k >= 1.5 v, up to output_dt
  // itself (SPEC 6.2: the output interval is a whole multiple of the step).
  if (v >= output_dt * (1 - 1e-9)) {
    // Beyond the output interval: h = j output_dt with j dividing the span's N intervals
    // (0.2, 0.5, 1, ... for output_dt = 0.1 over 5 s), the smallest at least 1.5 v.
    const double n = std::round(span / output_dt);
    if (!(span > 0) || std::abs(span / output_dt - n) > 1e-9 * n) return std::nullopt;
    for (double j = 2; j <= n; ++j)
      if (std::fmod(n, j) == 0 && j * output_dt >= 1.5 * v * (1 - 1e-9)) return j * output_dt;
    return std::nullopt;
  }
  const double k_max = output_dt / (1.5 * v) * (1 + 1e-9);
  double k = 1;
  for (double p2 = 1; p2 <= k_max; p2 *= 2)
    for (double p5 = p2; p5 <= k_max; p5 *= 5) k = std::max(k, p5);
  return output_dt / k;
}

std::vector<SweepMeasurement> ExtendSweeps(
    std::vector<SweepCase> cases, double output_dt,
    const std::function<std::vector<SweepMeasurement>(const std::vector<SweepCase>&)>& measure,
    int max_rounds, std::vector<SweepCase>* all_cases,
    const std::function<double(size_t)>& span_of) {
  std::vector<SweepMeasurement> points = measure(cases);
  std::vector<SweepCase> done = cases;
  for (int round = 0; round < max_rounds; ++round) {
    // (group, line) -> its points so far, in the order the lines first appear.
    std::vector<std::pair<size_t, const SweepLine*>> order;
    std::map<std::pair<size_t, const SweepLine*>, std::vector<const SweepMeasurement*>> lines;
    for (size_t i = 0; i < done.size(); ++i) {
      const auto key = std::make_pair(done[i].group, done[i].line);
      if (!lines.count(key)) order.push_back(key);
      lines[key].push_back(&points[i]);
    }
    std::vector<SweepCase> next;
    for (const auto& key : order)
      if (const auto v = NextLooserValue(key.second->parameter_name, lines[key], output_dt,
                                         span_of ? span_of(key.first) : 0.0))
        next.push_back({key.first, key.second, *v, true});
    if (next.empty()) break;
    std::vector<SweepMeasurement> more = measure(next);
    for (auto& p : more) p.extended = true;
    points.insert(points.end(), std::make_move_iterator(more.begin()),
                  std::make_move_iterator(more.end()));
    done.insert(done.end(), next.begin(), next.end());
  }
  if (all_cases) *all_cases = std::move(done);
  return points;
}

std::vector<SweepMeasurement> MeasureSweepsOverRanks(
    const std::string& what, Progress& progress, const std::vector<const Problem*>& problems,
    const std::vector<const Eigen::MatrixXd*>& exact, const std::vector<SweepCase>& cases,
    const SweepRunSettings& st, bool extend, std::vector<SweepCase>* all_cases) {
  SweepRunSettings record = st;
  record.runs = record.warmup = 0;
  const auto measure = [&](const std::vector<SweepCase>& batch) {
    const auto total = static_cast<std::int64_t>(batch.size());
    progress.Stage(what, fmt::format("{} points ({} on this rank){}", total,
                                     parallel::LocalRuns(total).size(),
                                     batch.front().extended ? ", sweep extension" : ""));
    return parallel::SplitRuns<SweepMeasurement>(
        total,
        [&](std::int64_t j) {
          const SweepCase& c = batch[static_cast<size_t>(j)];
          SweepMeasurement p =
              MeasureSweepPoint(*problems[c.group], record, *c.line, c.value, *exact[c.group]);
          p.extended = c.extended;
          return p;
        },
        EncodeSweepMeasurement, DecodeSweepMeasurement, SplitFor(what, progress));
  };
  std::vector<SweepCase> all;
  std::vector<SweepMeasurement> points;
  if (extend) {
    points = ExtendSweeps(cases, st.output_dt, measure, st.extension_rounds, &all,
                          [&](size_t g) { return problems[g]->t_final() - problems[g]->t0(); });
  } else {
    points = measure(cases);
    all = cases;
  }
  const auto groups = static_cast<std::int64_t>(problems.size());
  progress.Stage(what, fmt::format("timing: {} interleaved rounds per group of points", st.runs));
  parallel::SplitOptions split = SplitFor(what + "-timing", progress);
  const std::vector<std::vector<TimingStats>> timing =
      parallel::SplitRuns<std::vector<TimingStats>>(
          groups,
          [&](std::int64_t g) {
            std::vector<SweepCase> c;
            std::vector<SweepMeasurement> p;
            for (size_t i = 0; i < all.size(); ++i)
              if (all[i].group == static_cast<size_t>(g)) c.push_back(all[i]), p.push_back(points[i]);
            return TimeSweepPoints(*problems[static_cast<size_t>(g)], st, c, p);
          },
          EncodeTimings, DecodeTimings, split);
  std::vector<size_t> next(problems.size(), 0);
  for (size_t i = 0; i < all.size(); ++i) {
    const size_t g = all[i].group;
    points[i].timing = timing[g][next[g]++];
  }
  if (all_cases) *all_cases = std::move(all);
  return points;
}

}  // namespace quadmr
