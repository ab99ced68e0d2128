// Study `advise` and `quadmr advise` (SPEC 4.10): which integrator is cheapest for one
// model at a target error, at equal accuracy; writes advice.csv and meta.json (the
// lines, the sweeps and the verdict: advise.h).
#include "studies/advise.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <limits>
#include <tuple>
#include <utility>

#include "core/errors.h"
#include "core/interrupt.h"
#include "evaluation/references.h"
#include "methods/integrator_registry.h"
#include "output/csv.h"
#include "output/result_file.h"
#include "simulation/config.h"
#include "studies/study.h"
#include "output/study_common.h"

namespace quadmr {

namespace {

constexpr const char* kName = "advise";
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Shares of the budget: the sweeps may use up to this fraction (the reference counts
// in it); the timing gets the rest, less a margin for writing the files.
constexpr double kSweepShare = 0.6, kMargin = 0.05;
constexpr int kRounds = 7, kMaxRounds = 15, kMultirateMs[] = {4, 16};

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// `field`: "--" for the CLI's options, "advise." for the study's settings.
void CheckOptions(const Registry& registry, const AdviseOptions& o, const std::string& field) {
  if (o.model.empty()) throw InputError(field + "model: give a registered model");
  const ModelInfo& info = registry.model(o.model);  // unknown: lists the valid ones
  if (!(std::isfinite(o.error) && o.error > 0 && o.error < 10))
    throw InputError(fmt::format("{}error: must be a number in (0, 10) (got {})", field, o.error));
  if (!o.metric.empty() && o.metric != "e_pos" && o.metric != "global")
    ThrowUnknownChoice(field + "metric", o.metric, {"e_pos", "global"});
  if (o.metric == "e_pos" && !info.capabilities.position)
    throw InputError(fmt::format("{}metric: e_pos needs position states x, y, z; model '{}' has "
                                 "none (valid: global)", field, o.model));
  if (!(std::isfinite(o.budget_s) && o.budget_s >= 1 && o.budget_s <= 86400))
    throw InputError(fmt::format("{}budget: must be seconds in [1, 86400] (got {})", field,
                                 o.budget_s));
}

// A line of the advice: one integrator with fixed settings on one partition.
struct Candidate {
  SweepLine line;
  std::string integrator;
  bool multirate = false;
  std::vector<double> ladder;  // loose to tight
  size_t next = 0;
  std::vector<SweepMeasurement> points;
  std::string note;
  bool done = false;
  // Integrator keys beyond the swept one (the extra mri-adaptive couplings: coupling,
  // inner), in the printed settings and the simulate command.
  std::vector<std::pair<std::string, std::string>> extra;
};

// The extra mri-adaptive lines (issue 33 item 4), each on every fast partition: the
// higher-order couplings with the implicit inner method, which the default line
// (ERK33a, inner erk) does not show: MERK43 (order 4) and IMEX_MRI_SR32 (order 3,
// stage restart), both inner = dirk.
const std::vector<std::vector<std::pair<std::string, std::string>>>& ExtraMriAdaptiveLines() {
  static const std::vector<std::vector<std::pair<std::string, std::string>>> v = {
      {{"coupling", "MERK43"}, {"inner", "dirk"}},
      {{"coupling", "IMEX_MRI_SR32"}, {"inner", "dirk"}}};
  return v;
}

std::string ExtraSettings(const Candidate& c) {
  std::string s;
  for (const auto& [k, v] : c.extra) s += fmt::format(" {}={}", k, v);
  return s;
}

// Fixed steps beyond the output interval (issue 32: every sweep to its limit), largest
// first: j output_dt with j > 1 dividing the span's N output intervals, each run on its
// own mesh (MeasureSweepPoint, CoarseStride); none when the span is not N whole intervals.
std::vector<double> StepsBeyondOutputDt(double output_dt, double span) {
  std::vector<double> v;
  const double n = std::round(span / output_dt);
  if (!(n >= 2) || std::abs(span / output_dt - n) > 1e-9 * n) return v;
  for (double j = n; j >= 2; --j)
    if (std::fmod(n, j) == 0) v.push_back(j * output_dt);
  return v;
}

// Loose to tight: fixed steps from the span down (StepsBeyondOutputDt), then output_dt / k,
// k = 1, 2, 5, 10, 20, 50, ... (on the output grid, 2-2.5x apart) down to 1e-6 s;
// tolerances from the sweeps' loosest (kLoosestRtol = 0.5), then 1e-1 ... 1e-10.
std::vector<double> Ladder(const std::string& parameter_name, double output_dt, double span) {
  std::vector<double> v;
  if (parameter_name == "rtol") {
    v.push_back(kLoosestRtol);
    for (int k = 1; k <= 10; ++k) v.push_back(std::pow(10.0, -k));
    return v;
  }
  v = StepsBeyondOutputDt(output_dt, span);
  for (double decade = 1; output_dt / decade >= 1e-6; decade *= 10)
    for (double k : {1.0, 2.0, 5.0})
      if (output_dt / (decade * k) >= 1e-6) v.push_back(output_dt / (decade * k));
  return v;
}

IntegratorOptions OptionsAt(const std::string& name, const std::string& parameter_name, int m,
                            double v, bool sparse_model) {
  IntegratorOptions o;
  o.name = name;
  // CVODE on a model with a sparse Jacobian: Newton through KLU on its pattern, as a
  // SUNDIALS user would run it (issue 36: dense took 421 ms where klu took 18 ms).
  if (sparse_model && name == "cvode") o.linear_solver = "klu";
  if (parameter_name == "rtol") o.rtol = o.atol = v;
  else if (parameter_name == "H") o.H = v, o.m = m;
  else o.h = v;
  return o;
}

// The lines by traits; integrators that do not take the model go to `left_out`.
std::vector<Candidate> Candidates(const Registry& registry, const Config& config,
                                  const Problem& problem, double output_dt,
                                  std::vector<std::string>& left_out) {
  const ModelInfo& info = registry.model(config.model);
  std::vector<Partition> fast_partitions;
  for (const auto& [pname, fast] : info.partitions) {
    const Partition p = registry.partition(config.model, pname, config.params, config.choices);
    if (!p.fast.empty()) fast_partitions.push_back(p);
  }
  const Partition none{"none", problem.dim(), {}};
  std::vector<Candidate> out;
  for (const IntegratorInfo& integrator : IntegratorCatalog()) {
    const auto& t = integrator.traits;
    if (t.batched_items) continue;  // mr-fleet: the swarm only, not these single vehicles
    std::vector<std::pair<Partition, int>> variants;  // partition, m
    std::string pname;
    // An adaptive method is swept over its tolerance (what its users set), a fixed-step
    // one over its (macro) step.  An additive single-rate one (arkode-imex: the fast
    // group implicit) runs over the partitions too, and stays single-rate in the verdict.
    if (t.multirate || t.additive) {
      pname = t.adaptive ? "rtol" : "H";
      for (const auto& p : fast_partitions) {
        if (pname == "H" && integrator.takes("m")) {
          for (int m : kMultirateMs) variants.emplace_back(p, m);
        } else {
          variants.emplace_back(p, 1);
        }
      }
    } else if (t.adaptive || t.fixed_step) {
      pname = t.adaptive ? "rtol" : "h";
      variants.emplace_back(none, 1);
    }
    // mri-adaptive's extra couplings (ExtraMriAdaptiveLines), after its default line.
    std::vector<std::tuple<Partition, int, std::vector<std::pair<std::string, std::string>>>> all;
    for (const auto& [partition, m] : variants) all.emplace_back(partition, m, std::vector<std::pair<std::string, std::string>>{});
    if (integrator.name == "mri-adaptive")
      for (const auto& extra : ExtraMriAdaptiveLines())
        for (const auto& [partition, m] : variants) all.emplace_back(partition, m, extra);
    for (const auto& [partition, m, extra] : all) {
      Candidate c;
      c.extra = extra;
      c.integrator = integrator.name;
      c.multirate = t.multirate;
      c.line.method = integrator.name + (pname == "H" ? fmt::format("/m={}", m) : "");
      for (const auto& [k, v] : extra) c.line.method += "/" + v;
      c.line.partition = partition;
      c.line.m = m;
      c.line.parameter_name = pname;
      const std::string name = integrator.name;
      const bool sparse = info.capabilities.sparse_jacobian;
      c.line.options = [name, pname, m, sparse, extra](double v) {
        IntegratorOptions o = OptionsAt(name, pname, m, v, sparse);
        for (const auto& [k, value] : extra) {
          if (k == "coupling") o.coupling = value;
          else if (k == "inner") o.inner = value;
        }
        return o;
      };
      c.ladder = Ladder(pname, output_dt, problem.t_final() - problem.t0());
      c.line.values = c.ladder;
      try {
        problem.Prepare(c.line.options(c.ladder.front()), partition);
      } catch (const std::exception& e) {
        left_out.push_back(fmt::format("{} on {}: {}", c.line.method, partition.name, e.what()));
        continue;
      }
      out.push_back(std::move(c));
    }
  }
  return out;
}

double ErrorOf(const SweepMeasurement& p, bool e_pos) { return e_pos ? p.e_pos : p.error; }

// The points that decide a line's cost to reach error <= the target (SPEC 3,
// InterpolateAtError), by index: of its usable (ok, finite error) points by decreasing
// parameter, the first with error <= the target and, when there is one, the point just
// looser (error above the target: the other end of the interpolation when it is the
// cheaper).  The sweep runs from loose to tight and stops at the first point as accurate
// as the target, so the looser points are the cheaper ones; only these are timed.
std::vector<size_t> Deciding(const std::vector<SweepMeasurement>& points, bool e_pos, double target) {
  std::vector<size_t> order;
  for (size_t i = 0; i < points.size(); ++i) {
    const double e = ErrorOf(points[i], e_pos);
    if (points[i].status == "ok" && std::isfinite(e) && e > 0) order.push_back(i);
  }
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return points[a].parameter > points[b].parameter; });
  for (size_t k = 0; k < order.size(); ++k)
    if (ErrorOf(points[order[k]], e_pos) <= target)
      return k == 0 ? std::vector<size_t>{order[k]} : std::vector<size_t>{order[k - 1], order[k]};
  return {};
}

// Round-robin over the lines: each takes its next tighter value until it reaches the
// target (a point with error <= it), runs out of values, or its next point would pass the deadline.
void Sweep(std::vector<Candidate>& lines, const Problem& problem, const Eigen::MatrixXd& exact,
           const SweepRunSettings& record, bool e_pos, double target, Clock::time_point start,
           double deadline_s, Progress& progress, std::vector<std::string>& cut) {
  std::int64_t done = 0;
  // Every point runs under the sweeps' deadline (core/interrupt.h): the prediction below
  // refuses a point expected to pass it, and a point that passes it all the same (a
  // line's first point, which has nothing to predict from, or a wrong prediction) is
  // cut there, noted and not kept (issue 37).
  const ScopedDeadline sweeps_end(start + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(deadline_s)));
  for (int round = 1;; ++round) {
    std::int64_t active = 0;
    for (const auto& c : lines) active += !c.done;
    if (active == 0) return;
    progress.Stage(kName, fmt::format("sweep round {}: {} line(s) still short of error {:.3g}",
                                      round, active, target));
    std::int64_t k = 0;
    for (Candidate& c : lines) {
      if (c.done) continue;
      progress.Tick(++k, active);
      if (c.next >= c.ladder.size()) {
        c.done = true;
        c.note = fmt::format("its tightest value ({} = {:.3g}) does not reach the target",
                             c.line.parameter_name, c.ladder.back());
        continue;
      }
      const double v = c.ladder[c.next];
      // Predicted time of the next point from the last one: a fixed step's cost goes
      // as 1 / step, a tolerance 10x tighter costs up to about 3x more.
      double predicted = 0;
      if (!c.points.empty()) {
        const SweepMeasurement& last = c.points.back();
        const double t = std::max(last.stats.wall_time_s, 1e-6);
        predicted = c.line.parameter_name == "rtol" ? 3 * t : t * last.parameter / v;
      }
      if (Since(start) + predicted > deadline_s) {
        c.done = true;
        c.note = fmt::format("not run beyond {} = {:.3g}: the next point would take about {:.2g} s "
                             "(past the budget)", c.line.parameter_name,
                             c.points.empty() ? v : c.points.back().parameter, predicted);
        continue;
      }
      ++c.next;
      // One point may take the rest of the sweeps' time shared by the lines still to
      // run in this round (itself included), so that one slow line (its first point
      // has nothing to predict from) cannot take every other line's time.
      const double share = (deadline_s - Since(start)) / static_cast<double>(active - k + 1);
      try {
        const ScopedDeadline point_end(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(share)));
        c.points.push_back(MeasureSweepPoint(problem, record, c.line, v, exact));
        // Stopped in a set-up (kept as a failed point by MeasureSweepPoint): cut as well.
        if (c.points.back().status != "ok" && DeadlinePassed()) {
          c.points.pop_back();
          throw RunStopped{RunStopped::Why::kDeadline};
        }
      } catch (const RunStopped& stopped) {
        if (stopped.interrupted()) throw;
        c.done = true;
        c.note = fmt::format("not run beyond {} = {:.3g}: that run was cut after {:.2g} s, its share "
                             "of the sweeps' part of the budget ({:.3g} s)",
                             c.line.parameter_name, v, share, deadline_s);
        cut.push_back(fmt::format("{} on {} at {} = {:.3g} (sweep)", c.line.method,
                                  c.line.partition.name, c.line.parameter_name, v));
        continue;
      }
      ++done;
      const SweepMeasurement& p = c.points.back();
      const double e = ErrorOf(p, e_pos);
      if (p.status == "ok" && std::isfinite(e) && e <= target) {
        c.done = true;
        if (Deciding(c.points, e_pos, target).size() == 1)
          c.note = c.points.size() == 1
                       ? fmt::format("its loosest point ({} = {:.3g}) is already more accurate "
                                     "than the target: it reaches the target there, at that "
                                     "point's cost (SPEC 3)", c.line.parameter_name, v)
                       : fmt::format("the looser points failed (beyond the stability limit) and "
                                     "the first stable one ({} = {:.3g}) is already more accurate "
                                     "than the target: it reaches the target there, at that "
                                     "point's cost", c.line.parameter_name, v);
      }
    }
  }
}

std::string SettingsAt(const Candidate& c, double parameter) {
  if (!std::isfinite(parameter)) return "";
  if (c.line.parameter_name == "rtol") return fmt::format("rtol=atol={:.3g}", parameter) + ExtraSettings(c);
  if (c.line.parameter_name == "H") return fmt::format("H={:.4g} m={}", parameter, c.line.m) + ExtraSettings(c);
  return fmt::format("h={:.4g}", parameter) + ExtraSettings(c);
}

// The same-code single-rate baseline (methods/esdirk.h): mri-adaptive's implicit inner
// method alone on the whole state.  A win over CVODE may be SUNDIALS' per-step overhead;
// the factor over esdirk says whether it survives against the same code (issue 32).
constexpr const char* kSameCodeBaseline = "esdirk";

const AdviceLine* SameCodeBaseline(const Advice& a) {
  for (const auto& l : a.lines)
    if (l.method == kSameCodeBaseline) return &l;
  return nullptr;
}

// The baseline's cost at the target over `l`'s (nan when either does not reach it).
// "interval 1.2 to 1.5, coverage 96.9 %": an interval with its coverage (SPEC 3's
// ci_level; the min-max of 7 runs covers 98.4 % of the median, a factor of two such
// costs at least 96.9 %), "coverage unknown" when it has none.
std::string IntervalText(double low, double high, double level, int digits = 3) {
  const std::string ends = fmt::format("interval {:.{}g} to {:.{}g}", low, digits, high, digits);
  return std::isfinite(level) ? fmt::format("{}, coverage {:.3g} %", ends, 100 * level)
                              : ends + ", coverage unknown";
}

// " (near the threshold: ...)" for a verdict whose bound lies within 5 % of it.
std::string NearThresholdText(const Factor& f) {
  if (!NearThreshold(f)) return "";
  return fmt::format(" (near the threshold: the bound {:.3g} lies within 5 % of {:.3g})",
                     f.has_interval ? f.low : f.value, WinThreshold(f));
}

}  // namespace

Factor FactorOverSameCodeBaseline(const Advice& a, const AdviceLine& l, bool rhs) {
  const AdviceLine* base = SameCodeBaseline(a);
  if (base == nullptr) return {};
  const RankedLine& b = rhs ? base->ranked_rhs : base->ranked;
  const RankedLine& r = rhs ? l.ranked_rhs : l.ranked;
  if (!b.line.reached || !r.line.reached) return {};
  return CostFactor(b.line.cost, r.line.cost);
}

namespace {

// A factor over a baseline in words, by SPEC 3's rule (Wins: the whole interval above
// 1.1, or a count's factor above 1.2): "a win", "a loss" (the baseline wins), "a tie".
std::string FactorVerdictText(const Factor& f) {
  if (Wins(f)) return "a win by SPEC 3's rule";
  Factor inverse;
  inverse.value = 1 / f.value;
  inverse.low = 1 / f.high;
  inverse.high = 1 / f.low;
  inverse.has_interval = f.has_interval;
  inverse.level = f.level;
  if (Wins(inverse)) return "a loss by SPEC 3's rule";
  return "a tie by SPEC 3's rule";
}

// The verdict in full-RHS equivalents (issue 32 item 2): the recommendation's cost at the
// target in that measure, the cheapest line in it when another one is, and the
// recommendation's factor over the same-code baseline esdirk in it.
std::string RhsSentence(const Advice& a) {
  const AdviceLine* best = a.best();
  if (best == nullptr) return "";
  const RankedLine& r = best->ranked_rhs;
  if (!r.line.reached)
    return fmt::format(" In full-RHS equivalents {} does not reach the target.", best->label);
  std::string s = fmt::format(
      " In full-RHS equivalents (RHS components / {}, a count: a win needs a factor above "
      "{:.3g}), {} costs {:.4g} at the target", a.dim, WinThreshold(Factor{}), best->label,
      r.line.cost.value);
  const AdviceLine* cheapest = a.best_in_rhs();
  if (cheapest == best) {
    s += fmt::format(", the fewest of every line ({}x fewer than the runner-up, {})",
                     fmt::format("{:.3g}", r.factor.value), r.verdict == "winner" ? "a win" : "a tie");
  } else if (cheapest != nullptr) {
    s += fmt::format(" (rank {}); the fewest are {}{}'s, {:.4g} ({:.3g}x fewer)", r.rank,
                     cheapest->label, cheapest->multirate ? " on " + cheapest->partition : "",
                     cheapest->ranked_rhs.line.cost.value,
                     r.line.cost.value / cheapest->ranked_rhs.line.cost.value);
  }
  const AdviceLine* base = SameCodeBaseline(a);
  if (base == nullptr) return s + ".";
  if (base == best) {
    // The cheapest multirate line in this measure, against it (the verdict is the
    // multirate line's: FactorVerdictText reads f = esdirk's cost / its cost).
    const AdviceLine* multirate = nullptr;
    for (const auto& l : a.lines)
      if (l.multirate && l.ranked_rhs.line.reached &&
          (multirate == nullptr ||
           l.ranked_rhs.line.cost.value < multirate->ranked_rhs.line.cost.value))
        multirate = &l;
    if (multirate == nullptr) return s + "; no multirate line reaches the target in it.";
    const Factor f = FactorOverSameCodeBaseline(a, *multirate, true);
    return s + fmt::format("; the cheapest multirate line in it, {} on {}, takes {:.4g}, {:.3g}x "
                           "{}'s: {} for the multirate line.", multirate->label,
                           multirate->partition, multirate->ranked_rhs.line.cost.value, 1 / f.value,
                           kSameCodeBaseline, FactorVerdictText(f));
  }
  if (!base->ranked_rhs.line.reached)
    return s + fmt::format("; {} does not reach the target.", kSameCodeBaseline);
  const Factor f = FactorOverSameCodeBaseline(a, *best, true);
  return s + fmt::format("; over {} ({:.4g}): {:.3g}x fewer, {}{}.", kSameCodeBaseline,
                         base->ranked_rhs.line.cost.value, f.value, FactorVerdictText(f),
                         NearThresholdText(f));
}

std::string SameCodeSentence(const Advice& a, const AdviceLine& best) {
  const AdviceLine* base = SameCodeBaseline(a);
  if (base == nullptr) return "";
  if (base == &best) {
    std::string s =
        fmt::format(" It is itself the same-code single-rate baseline ({}).", kSameCodeBaseline);
    // The cheapest multirate line that reaches the target, against it.
    for (const auto& l : a.lines)
      if (l.multirate && l.ranked.line.reached) {
        const Factor f = FactorOverSameCodeBaseline(a, l);
        s += fmt::format(" The cheapest multirate line, {} on partition {} ({:.4g} us with {}), "
                         "is {:.3g}x ({}) of its cost.",
                         l.label, l.partition, l.ranked.line.cost.value, l.settings, 1 / f.value,
                         IntervalText(1 / f.high, 1 / f.low, f.level));
        break;
      }
    return s;
  }
  if (!base->ranked.line.reached)
    return fmt::format(" The same-code single-rate baseline {} does not reach the target{}.",
                       kSameCodeBaseline, base->note.empty() ? "" : " (" + base->note + ")");
  const Factor f = FactorOverSameCodeBaseline(a, best);
  return fmt::format(
      " Over the same-code single-rate baseline {} (mri-adaptive's ESDIRK on the whole "
      "state, {:.4g} us with {}): in wall time {:.3g}x ({}) cheaper, {}{}.",
      kSameCodeBaseline, base->ranked.line.cost.value, base->settings, f.value,
      IntervalText(f.low, f.high, f.level), FactorVerdictText(f), NearThresholdText(f));
}

// The runs the budget cut (issue 37), said after the answer.
std::string CutSentence(const Advice& a) {
  if (a.cut_by_budget.empty()) return "";
  std::string list;
  for (const auto& c : a.cut_by_budget) list += (list.empty() ? "" : "; ") + c;
  return fmt::format(" The budget cut {} run(s) before they ended: {} (see the notes).",
                     a.cut_by_budget.size(), list);
}

std::string AnswerWithoutCuts(const Advice& a);
std::string Answer(const Advice& a) { return AnswerWithoutCuts(a) + CutSentence(a); }

std::string AnswerWithoutCuts(const Advice& a) {
  const AdviceLine* best = a.best();
  const std::string at = fmt::format("{} at {} = {:.3g}", a.model, a.metric, a.error);
  if (!best) {
    std::string s = fmt::format("{}: no integrator reached the target within the sweeps and the "
                                "budget (see the notes).", at);
    return s;
  }
  const Cost& c = best->ranked.line.cost;
  std::string s = fmt::format(
      "{}: use {}{} with {} ({:.4g} us, {}).", at, best->label,
      best->multirate ? " on partition " + best->partition : "", best->settings, c.value,
      IntervalText(c.low, c.high, c.level, 4));
  const AdviceLine* runner = nullptr;
  for (const auto& l : a.lines)
    if (l.ranked.line.reached && l.ranked.family != best->ranked.family) {
      runner = &l;
      break;
    }
  if (runner) {
    const Factor& f = best->ranked.factor;
    s += fmt::format(" It is {:.3g}x ({}) cheaper than the runner-up {}{} in {}: {}{}.", f.value,
                     IntervalText(f.low, f.high, f.level), runner->label,
                     runner->multirate ? " on " + runner->partition : "", a.metric,
                     best->ranked.verdict == "winner" ? "a win by SPEC 3's rule" : "a tie by SPEC 3's rule",
                     NearThresholdText(f));
  } else {
    s += " No integrator of another family reaches the target.";
  }
  s += a.multirate_within_tie ? " A multirate method is the cheapest or within a tie of it."
                              : " No multirate method is within a tie of it.";
  s += SameCodeSentence(a, *best);
  s += RhsSentence(a);
  // The advice reached at a point already more accurate than the target (its own cost).
  if (best->ranked.line.more_accurate)
    s += fmt::format(" It reaches the target at a run already more accurate than it ({} {:.3g} at "
                     "{} = {:.3g}): that run's cost is its cost to reach error <= {:.3g}{}.",
                     a.metric, best->ranked.line.loosest_error, best->parameter_name,
                     best->ranked.line.loosest_parameter, a.error,
                     std::isfinite(best->ranked.dominance.value) ? ", more accurate and cheaper than the runner-up" : "");
  return s;
}

// --- The recommendation, runnable as printed and confirmed by a run (issue 32) --------

// A number as the shortest text that reads back to it, always a TOML float ("0.0125",
// "1e-05", "1.0"), so that the printed command runs the very value measured.
std::string TomlFloat(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
  return s;
}

// SPEC 6.2: output_dt a whole multiple of the step.  The largest output_dt / k with
// k = 2^a 5^b (a decimal that prints exactly: 0.1 / 8 = 0.0125) not above `h`: 2x apart
// at most, and never looser than the interpolated step, so it is at least as accurate.
double RunnableStep(double h, double output_dt, double span) {
  // Beyond the output interval: the largest j output_dt (j dividing the span's intervals)
  // not above h, run with output_dt = h.
  double beyond = 0;
  for (double v : StepsBeyondOutputDt(output_dt, span))
    if (v <= h * (1 + 1e-9)) beyond = std::max(beyond, v);
  if (beyond > 0) return std::stod(fmt::format("{:.12g}", beyond));
  const double k_min = std::max(1.0, output_dt / h * (1 - 1e-9));
  double k = std::numeric_limits<double>::infinity();
  for (double p2 = 1; p2 < 2 * k_min; p2 *= 2)
    for (double p5 = p2;; p5 *= 5)
      if (p5 >= k_min) {
        k = std::min(k, p5);
        break;
      }
  return std::stod(fmt::format("{:.12g}", output_dt / k));
}

// A tolerance rounded down to two significant digits (tighter, as the step is).
double RunnableTolerance(double rtol) {
  const double e = std::floor(std::log10(rtol));
  const double mantissa = std::floor(rtol / std::pow(10.0, e) * 10 * (1 + 1e-12)) / 10;
  return std::stod(fmt::format("{:.1f}e{}", mantissa, static_cast<int>(e)));
}

double RunnableValue(const std::string& parameter_name, double v, double output_dt,
                     double span) {
  return parameter_name == "rtol" ? RunnableTolerance(v) : RunnableStep(v, output_dt, span);
}

std::string RunnableSettings(const Candidate& c, double v) {
  if (c.line.parameter_name == "rtol") return "rtol=atol=" + TomlFloat(v) + ExtraSettings(c);
  if (c.line.parameter_name == "H") return fmt::format("H={} m={}", TomlFloat(v), c.line.m) + ExtraSettings(c);
  return "h=" + TomlFloat(v) + ExtraSettings(c);
}

// A word for a POSIX shell: as is when it holds no special character, else single-quoted.
std::string ShellWord(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || std::string("._=+-/,:@").find(ch) != std::string::npos;
  });
  if (plain) return w;
  std::string q = "'";
  for (char ch : w) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// `quadmr simulate` with the model's configuration as advise ran it (the user's --set,
// advise's output grid) and the line's integrator at `v`.
std::string SimulateCommand(const AdviseOptions& o, const ModelInfo& info, const Candidate& c,
                            double v, double output_dt) {
  std::vector<std::string> sets = {"model=" + o.model};
  for (const std::string& set : o.sets)
    if (!set.starts_with("model=") && !set.starts_with("output_dt=")) sets.push_back(set);
  // A step beyond the output interval runs on its own mesh (SPEC 6.2), as advise ran it.
  const bool own_mesh = c.line.parameter_name != "rtol" && v > output_dt * (1 + 1e-9);
  sets.push_back("output_dt=" + TomlFloat(own_mesh ? v : output_dt));
  // A single-rate line runs on "none" (built by advise); name it where the model has it.
  bool named = c.line.partition.name != "none";
  for (const auto& [pname, fast] : info.partitions) named = named || pname == "none";
  if (named) sets.push_back("partition=" + c.line.partition.name);
  sets.push_back("integrator.name=" + c.integrator);
  if (c.line.parameter_name == "rtol") {
    sets.push_back("integrator.rtol=" + TomlFloat(v));
    sets.push_back("integrator.atol=" + TomlFloat(v));
  } else if (c.line.parameter_name == "H") {
    sets.push_back("integrator.H=" + TomlFloat(v));
    sets.push_back(fmt::format("integrator.m={}", c.line.m));
  } else {
    sets.push_back("integrator.h=" + TomlFloat(v));
  }
  for (const auto& [k, value] : c.extra) sets.push_back("integrator." + k + "=" + value);
  std::string cmd = "quadmr simulate";
  for (const std::string& set : sets) cmd += " --set " + ShellWord(set);
  return cmd + " --out advice_run.csv";
}

// The recommended line `l` (of candidate `c`) run once more at its runnable setting:
// one recorded run (its error), then up to `st.runs` interleaved timed runs, as many as
// `rest_s` seconds allow (its own share of the budget: a run predicted past it is not
// started, and the status says so).
ConfirmedRun Confirm(const Candidate& c, const AdviceLine& l, const Problem& problem,
                     const Eigen::MatrixXd& exact, const SweepRunSettings& st, bool e_pos,
                     double target, double rest_s, const std::string& metric,
                     const std::function<std::string(double)>& command) {
  const auto start = Clock::now();
  ConfirmedRun r;
  // The interpolated setting (a run's own where the basis is a run).
  const double at = std::isfinite(l.ranked.line.parameter) ? l.ranked.line.parameter
                                                           : l.ranked.line.loosest_parameter;
  const double span = problem.t_final() - problem.t0();
  r.parameter = RunnableValue(l.parameter_name, at, st.output_dt, span);
  r.settings = RunnableSettings(c, r.parameter);
  r.command = command(r.parameter);
  // Predicted from the line's cost at the target, with a margin for a loaded machine.
  const double one_run_s = 1.5e-6 * l.ranked.line.cost.value;
  if (!(std::isfinite(one_run_s) && one_run_s < rest_s)) {
    r.status = "not run";
    r.note = fmt::format("not run: one run would take about {:.2g} s (past the budget)", one_run_s);
    return r;
  }
  SweepRunSettings record = st;
  record.runs = record.warmup = 0;
  std::vector<SweepMeasurement> points = {
      MeasureSweepPoint(problem, record, c.line, r.parameter, exact)};
  const double measured_s = std::max(points[0].stats.wall_time_s, 1e-7);
  const double left = rest_s - Since(start);
  SweepRunSettings timed = st;
  timed.warmup = 0;
  timed.runs = std::min(st.runs, static_cast<int>(std::floor(left / (1.5 * measured_s))));
  if (points[0].status == "ok" && timed.runs >= 1)
    points[0].timing =
        TimeSweepPoints(problem, timed, {{0, &c.line, r.parameter, false}}, points)[0];
  const SweepMeasurement& p = points[0];
  r.error = ErrorOf(p, e_pos);
  r.cost = PointCost(p, "time_us");
  r.rhs_equivalents = p.status == "ok" ? p.stats.full_rhs_equivalents(problem.dim()) : kNan;
  r.runs = static_cast<int>(p.timing.samples_us.size());
  if (p.status == "ok" && r.error <= target) {
    r.status = "confirmed";
    if (r.runs == 0) r.note = "no timed run (the budget): its cost is not measured";
    return r;
  }
  // Missed (or failed): the nearest measured run of the line that reaches the target.
  const std::string missed =
      p.status == "ok" ? fmt::format("{} measured {:.3g} > {:.3g}", metric, r.error, target)
                       : "the run failed: " + p.reason;
  const std::vector<size_t> deciding = Deciding(c.points, e_pos, target);
  if (deciding.empty()) {
    r.status = "failed";
    r.note = fmt::format("the runnable setting {} missed the target ({}), and no measured run "
                         "of the line reaches it", r.settings, missed);
    return r;
  }
  const SweepMeasurement& f = c.points[deciding.back()];
  r.note = fmt::format("the runnable setting {} missed the target ({}); the nearest measured run "
                       "that reaches it is the advice", r.settings, missed);
  r.status = "fallback";
  r.parameter = RunnableValue(l.parameter_name, f.parameter, st.output_dt, span);
  r.settings = RunnableSettings(c, r.parameter);
  r.command = command(r.parameter);
  r.error = ErrorOf(f, e_pos);
  r.cost = PointCost(f, "time_us");
  r.rhs_equivalents = f.stats.full_rhs_equivalents(problem.dim());
  r.runs = static_cast<int>(f.timing.samples_us.size());
  return r;
}

// The confirmation in the answer: the runnable setting, its measured error and cost
// beside the interpolated ones, and the command.
std::string ConfirmationSentence(const Advice& a) {
  const AdviceLine* best = a.best();
  if (!best || best->confirmed.status.empty()) return "";
  const ConfirmedRun& r = best->confirmed;
  const Cost& interpolated = best->ranked.line.cost;
  const std::string cost =
      !std::isfinite(r.cost.value)
          ? std::string("cost not measured")
          : r.cost.has_interval
                ? fmt::format("{:.4g} us (interval {:.4g} to {:.4g}, coverage {:.3g} %, {} timed "
                              "runs)",
                              r.cost.value, r.cost.low, r.cost.high, 100 * r.cost.level, r.runs)
                : fmt::format("{:.4g} us ({} timed run)", r.cost.value, r.runs);
  if (r.status == "not run")
    return fmt::format(" Runnable as printed: {} (not confirmed: {}). Run it: {}", r.settings,
                       r.note, r.command);
  if (r.status == "failed")
    return fmt::format(" Not confirmed: {}.", r.note);
  const std::string head =
      r.status == "confirmed"
          ? fmt::format(" Runnable as printed: {}, run once more: {} {:.3g} (target {:.3g}) in {}, "
                        "against the interpolated {:.4g} us: confirmed.", r.settings, a.metric,
                        r.error, a.error, cost, interpolated.value)
          : fmt::format(" Not confirmed: {}: {}, {} {:.3g} in {} (the interpolated cost was "
                        "{:.4g} us).", r.note, r.settings, a.metric, r.error, cost,
                        interpolated.value);
  return head + " Run it: " + r.command;
}

void WriteAdviceCsv(const std::filesystem::path& path, const Advice& a) {
  CsvWriter csv(path, {"model", "metric", "error_target", "cost_measure", "rank", "method",
                       "settings", "partition", "multirate", "parameter_name", "parameter",
                       "basis", "cost", "cost_ci95_low", "cost_ci95_high", "factor",
                       "factor_ci95_low", "factor_ci95_high", "verdict", "multirate_within_tie",
                       "points", "note",
                       // Appended (old columns keep their names): why a line is not reached
                       // (never that accurate / no usable points), the run at which it
                       // reaches the target when that run is more accurate than the target
                       // (its cost is the line's cost there, basis "run"), and rank 1's
                       // factor when rank 1 is such a run and wins (it dominates).
                       "not_reached_kind", "loosest_parameter", "loosest_error", "loosest_cost",
                       "loosest_cost_ci95_low", "loosest_cost_ci95_high", "dominance_factor",
                       "dominance_factor_ci95_low", "dominance_factor_ci95_high",
                       // Appended: the same-code baseline esdirk's cost at the target over
                       // this line's (both reached; else empty).
                       "factor_over_esdirk", "factor_over_esdirk_ci95_low",
                       "factor_over_esdirk_ci95_high",
                       // Appended (issue 32): rank 1's setting runnable as printed, run
                       // once more (ConfirmedRun): its measured error and cost, the
                       // status, and the command line that runs it; empty on other rows.
                       "runnable_settings", "confirmed_parameter", "confirmed_error",
                       "confirmed_cost", "confirmed_cost_ci95_low", "confirmed_cost_ci95_high",
                       "confirmed_runs", "confirmed_status", "confirmed_note", "command",
                       // Appended (issue 32): each interval's coverage (SPEC 3's ci_level)
                       // and whether the verdict's bound lies within 5 % of its threshold.
                       "cost_ci_level", "factor_ci_level", "loosest_cost_ci_level",
                       "dominance_factor_ci_level", "factor_over_esdirk_ci_level",
                       "near_threshold",
                       // Appended (issue 32 item 2): the same ranking in full-RHS
                       // equivalents (RHS components / the state dimension; a count, no
                       // interval): the cost at the target, its parameter and basis, rank,
                       // factor, verdict, esdirk's over it, and the confirmed run's count.
                       "rhs_equivalents", "rhs_parameter", "rhs_basis", "rhs_rank",
                       "rhs_factor", "rhs_verdict", "rhs_factor_over_esdirk",
                       "confirmed_rhs_equivalents"});
  for (const AdviceLine& l : a.lines) {
    const RankedLine& r = l.ranked;
    const Factor over_esdirk = FactorOverSameCodeBaseline(a, l);
    const RankedLine& rr = l.ranked_rhs;
    csv.Row({a.model, a.metric, a.error, "time_us",
             r.rank ? CsvWriter::Cell(std::int64_t{r.rank}) : CsvWriter::Cell(std::string()),
             l.label, l.settings, l.partition, std::int64_t{l.multirate ? 1 : 0},
             l.parameter_name, r.line.parameter, r.line.basis, r.line.cost.value,
             r.line.cost.low, r.line.cost.high, r.factor.value, r.factor.low, r.factor.high,
             r.verdict, std::int64_t{a.multirate_within_tie ? 1 : 0}, std::int64_t{l.points},
             l.note, r.line.miss, r.line.loosest_parameter, r.line.loosest_error,
             r.line.loosest_cost.value, r.line.loosest_cost.low, r.line.loosest_cost.high,
             r.dominance.value, r.dominance.low, r.dominance.high, over_esdirk.value,
             over_esdirk.low, over_esdirk.high, l.confirmed.settings, l.confirmed.parameter,
             l.confirmed.error, l.confirmed.cost.value, l.confirmed.cost.low,
             l.confirmed.cost.high, std::int64_t{l.confirmed.runs}, l.confirmed.status,
             l.confirmed.note, l.confirmed.command,
             r.line.cost.level, r.factor.level,
             r.line.loosest_cost.level, r.dominance.level, over_esdirk.level,
             std::int64_t{NearThreshold(r.factor) ? 1 : 0}, rr.line.cost.value,
             rr.line.parameter, rr.line.basis,
             rr.rank ? CsvWriter::Cell(std::int64_t{rr.rank}) : CsvWriter::Cell(std::string()),
             rr.factor.value, rr.verdict, FactorOverSameCodeBaseline(a, l, true).value,
             l.confirmed.rhs_equivalents});
  }
}

// The exact reference (CVODE at 1e-12 over the whole span) is advise's first work and
// counts in its budget (issue 37: a swarm of 1000 vehicles spent 150 s of a 5 s budget
// on it before any sweep).  A probe, the same reference over the first 1/kProbeParts of
// the span, predicts its time (conservatively: the probe holds CVODE's start-up); a
// reference predicted past the budget is refused before it starts, saying so.  Returns
// the prediction (0 when the probe cannot be set up, e.g. a span not divisible so).
constexpr double kProbeParts = 50;
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double RequireReferenceWithinBudget(const Registry& registry, const Config& config,
                                    const Problem& problem, const AdviseOptions& o) {
  const double span = problem.t_final() - problem.t0();
  const double probe = span / kProbeParts;
  std::unique_ptr<Problem> short_problem;
  try {
    toml::table t = config.table;
    t.insert_or_assign("t_final", problem.t0() + probe);
    t.insert_or_assign("output_dt", probe);
    short_problem = BuildProblem(registry, ParseStudyConfig(registry, t));
  } catch (const std::exception&) {
    return 0;
  }
  // CPU time of this thread, not wall time: a probe descheduled on a loaded machine
  // must not predict a long reference (x 50); and a probe under kMinProbe says nothing
  // beyond its start-up, so it refuses nothing.
  const double start = ThreadCpuSeconds();
  const RunResult r = ExactReference(*short_problem, short_problem->t_final() - short_problem->t0());
  const double probe_s = ThreadCpuSeconds() - start;
  const double predicted = probe_s * kProbeParts;
  constexpr double kMinProbe = 0.01;
  if (r.status.ok && probe_s >= kMinProbe && predicted > o.budget_s)
    throw InputError(fmt::format(
        "budget: the exact reference (CVODE at rtol = atol = 1e-12 over t in [{}, {}]) would take "
        "about {:.3g} s ({:.3g} s of CPU over its first {:.3g} s), past the budget of {:g} s; give "
        "a larger budget or a shorter t_final", problem.t0(), problem.t_final(), predicted, probe_s, probe,
        o.budget_s));
  return predicted;
}

Advice Compute(const Registry& registry, const AdviseOptions& o, const Config& config,
               Progress& progress, nlohmann::json& meta) {
  const auto start = Clock::now();
  Advice a;
  a.model = o.model;
  a.error = o.error;
  const bool position = registry.model(o.model).capabilities.position;
  a.metric = o.metric.empty() ? (position ? "e_pos" : "global") : o.metric;
  const bool e_pos = a.metric == "e_pos";
  const auto problem = BuildProblem(registry, config);
  const double span = problem->t_final() - problem->t0();
  // The error's grid: 0.1 s (or the span's nearest whole division), as the studies use.
  const double output_dt = span >= 0.1 ? span / std::round(span / 0.1) : span;
  std::vector<Candidate> lines = Candidates(registry, config, *problem, output_dt, a.left_out);
  progress.Stage(kName, fmt::format("{} line(s) by traits; exact reference (CVODE 1e-12): probe",
                                    lines.size()));
  // The probe and the reference are cut where the sweeps' share of the budget ends: no
  // sweep could run after it (core/interrupt.h; issue 37).
  double predicted = 0;
  RunResult ref;
  auto reference_start = Clock::now();
  try {
    const ScopedDeadline reference_end(
        start + std::chrono::duration_cast<Clock::duration>(
                    std::chrono::duration<double>(kSweepShare * o.budget_s)));
    predicted = RequireReferenceWithinBudget(registry, config, *problem, o);
    progress.Stage(kName, fmt::format("exact reference (CVODE 1e-12), predicted {:.2g} s", predicted));
    reference_start = Clock::now();
    ref = ExactReference(*problem, output_dt);
  } catch (const RunStopped& stopped) {
    if (stopped.interrupted()) throw;
    throw InputError(fmt::format(
        "budget: the exact reference (CVODE at rtol = atol = 1e-12 over t in [{}, {}]) was cut "
        "after {:.3g} s, at the sweeps' share ({:g} %) of the budget of {:g} s; give a larger "
        "budget or a shorter t_final", problem->t0(), problem->t_final(), Since(start),
        100 * kSweepShare, o.budget_s));
  }
  meta["reference_s"] = Since(reference_start);
  meta["reference_predicted_s"] = predicted;
  if (!ref.status.ok)
    throw std::runtime_error("the exact reference failed: " +
                             ref.status.Describe(problem->state_names()));
  const SweepRunSettings record{output_dt, 0, 0, position};
  Sweep(lines, *problem, ref.y, record, e_pos, o.error, start, kSweepShare * o.budget_s, progress,
        a.cut_by_budget);

  // Timing: each line's deciding points, interleaved; as many rounds as the rest allows.
  std::vector<SweepCase> cases;
  std::vector<SweepMeasurement> to_time;
  std::vector<std::pair<size_t, size_t>> where;  // (line, point)
  double per_round = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    for (size_t j : Deciding(lines[i].points, e_pos, o.error)) {
        cases.push_back({0, &lines[i].line, lines[i].points[j].parameter, false});
        to_time.push_back(lines[i].points[j]);
        where.emplace_back(i, j);
        per_round += lines[i].points[j].stats.wall_time_s;
    }
  }
  const double rest = (1 - kMargin) * o.budget_s - Since(start);
  // At least kRounds where they fit; more (up to kMaxRounds, in half of the rest) narrow
  // the intervals of the medians; fewer (and no warm-up) when the budget is short.
  int rounds = kRounds, warmup = 1;
  while (rounds < kMaxRounds && (rounds + 1 + warmup) * per_round * 1.2 <= 0.5 * rest) ++rounds;
  while (rounds > 0 && (rounds + warmup) * per_round * 1.2 > rest) {
    if (warmup) warmup = 0;
    else --rounds;
  }
  if (!cases.empty() && rounds > 0) {
    progress.Stage(kName, fmt::format("timing {} deciding points: {} interleaved rounds",
                                      cases.size(), rounds));
    // Cut at the budget less the margin, as the sweeps are at theirs: then no line is
    // timed (the rounds' medians would mix cut and whole rounds) and each says so.
    try {
      const ScopedDeadline timing_end(start + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>((1 - kMargin) * o.budget_s)));
      const std::vector<TimingStats> t =
          TimeSweepPoints(*problem, {output_dt, rounds, warmup, position}, cases, to_time);
      for (size_t k = 0; k < where.size(); ++k)
        lines[where[k].first].points[where[k].second].timing = t[k];
    } catch (const RunStopped& stopped) {
      if (stopped.interrupted()) throw;
      for (auto& [i, j] : where) lines[i].points[j].timing = TimingStats{};
      a.cut_by_budget.push_back(fmt::format("the timing of {} deciding point(s), {} round(s)",
                                            cases.size(), rounds));
      rounds = 0;
    }
  }
  a.timed_runs = rounds;

  std::vector<const SweepMeasurement*> all;
  for (const auto& c : lines)
    for (const auto& p : c.points) all.push_back(&p);
  const std::string metric = e_pos ? "e_pos" : "error";
  for (RankedLine& r : WithVerdicts(RankAtTarget(all, metric, "time_us", o.error))) {
    const Candidate* c = nullptr;
    for (const auto& l : lines)
      if (l.line.method == r.line.method && l.line.partition.name == r.line.partition) c = &l;
    AdviceLine l;
    l.method = c->integrator;
    l.label = c->line.method;
    l.partition = c->line.partition.name;
    l.multirate = c->multirate;
    l.parameter_name = c->line.parameter_name;
    l.settings = SettingsAt(*c, r.line.parameter);
    l.points = static_cast<int>(c->points.size());
    l.note = c->note;
    if (!r.line.reached && l.note.empty()) l.note = r.line.note;
    if (std::isfinite(r.dominance.value))
      l.note += fmt::format("{}reaches the target at a point more accurate than it, {:.3g}x cheaper "
                            "than the runner-up's cost to reach it", l.note.empty() ? "" : "; ",
                            r.dominance.value);
    if (r.line.reached && rounds < kRounds)
      l.note = fmt::format("{} timed round(s) only (the budget)", rounds);
    l.ranked = std::move(r);
    l.swept = c->points;
    a.lines.push_back(std::move(l));
  }
  // The same rule in full-RHS equivalents (issue 32 item 2), over every swept point (a
  // count needs no timing): components / dim, so the factors are the count's.
  a.dim = problem->dim();
  for (RankedLine& r : WithVerdicts(RankAtTarget(all, metric, "rhs_evals", o.error))) {
    for (Cost* c : {&r.line.cost, &r.line.loosest_cost}) {
      c->value /= a.dim;
      c->low /= a.dim;
      c->high /= a.dim;
    }
    for (AdviceLine& l : a.lines)
      if (l.label == r.line.method && l.partition == r.line.partition) l.ranked_rhs = r;
  }
  // Lines with no point at all (the budget ran out first) are in `lines` too.
  for (const auto& c : lines)
    if (c.points.empty()) {
      AdviceLine l;
      l.method = c.integrator;
      l.label = c.line.method;
      l.partition = c.line.partition.name;
      l.multirate = c.multirate;
      l.parameter_name = c.line.parameter_name;
      l.ranked.verdict = "not reached";
      l.ranked.line.basis = "not run";
      l.note = c.note.empty() ? "not run (the budget)" : c.note;
      a.lines.push_back(std::move(l));
    }
  if (const AdviceLine* best = a.best()) {
    a.multirate_within_tie = best->multirate;
    for (const auto& l : a.lines)
      if (l.multirate && l.ranked.verdict == "tie") a.multirate_within_tie = true;
  }
  if (AdviceLine* best = a.lines.empty() || a.lines.front().ranked.rank != 1 ? nullptr : &a.lines.front()) {
    const Candidate* c = nullptr;
    for (const auto& l : lines)
      if (l.line.method == best->label && l.line.partition.name == best->partition) c = &l;
    progress.Stage(kName, "the recommendation, runnable as printed: one more run");
    const ModelInfo& info = registry.model(o.model);
    best->confirmed = Confirm(
        *c, *best, *problem, ref.y, {output_dt, std::max(rounds, 1), 0, position}, e_pos, o.error,
        (1 - kMargin) * o.budget_s - Since(start), a.metric,
        [&](double v) { return SimulateCommand(o, info, *c, v, output_dt); });
    meta["confirmed_status"] = best->confirmed.status;
    meta["command"] = best->confirmed.command;
    const Factor wall = FactorOverSameCodeBaseline(a, *best), rhs = FactorOverSameCodeBaseline(a, *best, true);
    meta["factor_over_esdirk"] = {{"time_us", std::isfinite(wall.value) ? nlohmann::json(wall.value) : nlohmann::json()},
                                  {"rhs_equivalents", std::isfinite(rhs.value) ? nlohmann::json(rhs.value) : nlohmann::json()}};
  }
  a.elapsed_s = Since(start);
  a.answer = Answer(a) + ConfirmationSentence(a);
  std::int64_t points = 0, not_run = 0;
  for (const auto& c : lines) {
    points += static_cast<std::int64_t>(c.points.size());
    not_run += c.note.find("not run") != std::string::npos;
  }
  meta["model"] = a.model;
  meta["metric"] = a.metric;
  meta["error_target"] = a.error;
  meta["budget_s"] = o.budget_s;
  meta["elapsed_s"] = a.elapsed_s;
  meta["output_dt"] = output_dt;
  meta["points"] = points;
  meta["lines"] = lines.size();
  meta["lines_stopped_by_budget"] = not_run;
  meta["runs_cut_by_budget"] = a.cut_by_budget;
  meta["timed_rounds"] = rounds;
  meta["left_out"] = a.left_out;
  meta["multirate_within_tie"] = a.multirate_within_tie;
  meta["answer"] = a.answer;
  meta["rule"] =
      "SPEC 3: the cost to reach error <= the target, on each line's lower envelope: "
      "interpolated log-log between the two runs that bracket the target, or the cheapest run's "
      "own cost when it is already as accurate (median of interleaved runs, distribution-free "
      "interval of the median with its coverage ci_level, a factor's by the union bound); not reached only when no run is that accurate; winner only when the whole factor interval over the runner-up of another "
      "family lies above 1.1";
  return a;
}

}  // namespace

const std::vector<std::string>& AdviseSettingsKeys() {
  static const std::vector<std::string> keys = {"budget", "error", "metric", "model"};
  return keys;
}

void RunAdviseStudy(StudyContext& ctx) {
  StudySettings s(ctx.config, kName, AdviseSettingsKeys());
  AdviseOptions o;
  o.model = s.String("model", ctx.config.model);
  o.error = s.Number("error", 1e-3);
  o.metric = s.String("metric", "");
  o.budget_s = s.Number("budget", ctx.quick ? 10 : 60);
  CheckOptions(ctx.registry, o, "advise.");
  // The config's own model keeps its params and scenario; another one runs with its
  // defaults.
  const Config config = o.model == ctx.config.model
                            ? ctx.config
                            : ParseStudyConfig(ctx.registry,
                                               LoadConfigTable(std::nullopt, {"model=" + o.model}));
  // Another model's base run is checked as the config's own is (its grid, steps, limits).
  if (o.model != ctx.config.model) CheckStudyInputs(ctx.registry, config, {}, ctx.quick);
  if (ctx.check_only) return;
  ctx.meta["resolved"] = s.resolved();
  const Advice advice = Compute(ctx.registry, o, config, ctx.progress, ctx.meta);
  WriteAdviceCsv(ctx.out_dir / "advice.csv", advice);
}

// The model's configuration from --set, checked as simulate and study check theirs
// (issue 37): a `model` other than --model's and any integrator key (advise chooses the
// integrators itself, so they would be ignored) are refused; then the base run, the
// [limits] and every study table present (CheckStudyInputs, which also checks an
// [advise] table by advise's own rules), before any work.
Config AdviseConfig(const Registry& registry, const AdviseOptions& o) {
  toml::table table = LoadConfigTable(std::nullopt, o.sets);
  if (const toml::node* model = table.get("model")) {
    const std::optional<std::string> name = model->value<std::string>();
    if (!name || *name != o.model)
      throw InputError(fmt::format(
          "--set model: advise runs the model of --model ('{}'), not '{}' (give the model once, "
          "as --model)", EchoValue(o.model),
          name ? EchoValue(*name) : std::string("a non-string value")));
  }
  if (const toml::node* integrator = table.get("integrator")) {
    std::string key = "integrator";
    if (const toml::table* t = integrator->as_table(); t && !t->empty())
      key += "." + std::string(t->begin()->first.str());
    throw InputError(fmt::format("{}: not used by advise (it sweeps every integrator of the "
                                 "catalog itself; remove the key)", EchoValue(key)));
  }
  table.insert_or_assign("model", o.model);
  const Config config = ParseStudyConfig(registry, table);
  CheckStudyInputs(registry, config, {}, /*quick=*/false);
  return config;
}

Advice Advise(const Registry& registry, const AdviseOptions& o) {
  CheckOptions(registry, o, "--");
  const Config config = AdviseConfig(registry, o);
  Progress progress(o.quiet);
  if (o.out_dir.empty()) {
    nlohmann::json meta;
    return Compute(registry, o, config, progress, meta);
  }
  // One run per results folder, as for `study` (issue 26): a second advise or study
  // into the same --out is refused before it writes.
  const ResultsDirectoryLock lock = LockResultsDirectory(o.out_dir);
  Advice advice;
  const StudyInfo study{kName, "the cheapest integrator at a target error (SPEC 4.10)", {},
                        [&](StudyContext& ctx) {
                          advice = Compute(registry, o, config, ctx.progress, ctx.meta);
                          WriteAdviceCsv(ctx.out_dir / "advice.csv", advice);
                        }};
  if (!RunStudy(study, registry, config, o.out_dir, false, progress))
    throw std::runtime_error("advise failed (see " + (o.out_dir / kName / "meta.json").string() + ")");
  return advice;
}

}  // namespace quadmr
