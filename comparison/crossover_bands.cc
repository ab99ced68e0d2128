#include "comparison/crossover_bands.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "comparison/pareto.h"

namespace quadmr {

Cost PointCost(const SweepMeasurement& p, const std::string& measure) {
  Cost c;
  if (p.status != "ok") return c;
  if (measure == "time_us") {
    if (p.timing.samples_us.empty()) return c;
    c.value = p.timing.median_us;
    c.has_interval = p.timing.samples_us.size() >= 2;
    c.low = c.has_interval ? p.timing.ci95_low_us : c.value;
    c.high = c.has_interval ? p.timing.ci95_high_us : c.value;
    if (c.has_interval) c.level = p.timing.ci_level;
  } else {
    c.value = c.low = c.high = static_cast<double>(p.stats.rhs_components());
    c.level = 1;  // a count: exact
  }
  return c;
}

LineAtTarget CostAtTarget(const std::vector<const SweepMeasurement*>& line,
                          const std::string& metric, const std::string& measure, double target) {
  LineAtTarget out;
  out.basis = "not reached";
  if (line.empty()) {
    out.note = "no points";
    return out;
  }
  out.method = line.front()->method;
  out.partition = line.front()->partition;
  out.parameter_name = line.front()->parameter_name;
  std::vector<SweepPoint> curve;
  std::vector<Cost> costs;  // per curve point
  bool interval = true;
  for (const SweepMeasurement* p : line) {
    const Cost c = PointCost(*p, measure);
    // A failed point stays in the curve without an error (it counts as a looser run that
    // failed when the line is reached at a run more accurate than the target); an untimed
    // one keeps its error.
    const double error = p->status != "ok" ? std::numeric_limits<double>::quiet_NaN()
                         : metric == "e_pos" ? p->e_pos : p->error;
    curve.push_back({p->parameter, error, c.value, c.low, c.high, c.level});
    costs.push_back(c);
    if (std::isfinite(c.value)) interval = interval && c.has_interval;
  }
  const EqualAccuracy ea = InterpolateAtError(curve, target);
  if (!ea.cost) {
    out.note = ea.note;
    out.miss = ea.miss;
    return out;
  }
  out.reached = true;
  out.parameter = *ea.h;
  if (ea.run) {
    // A run's own cost (with its own interval, or none).
    out.basis = kBasisRun;
    for (size_t i = 0; i < curve.size(); ++i)
      if (curve[i].h == ea.run->h && curve[i].error == ea.run->error && curve[i].cost == ea.run->cost)
        out.cost = costs[i];
    out.more_accurate = ea.more_accurate;
    if (ea.more_accurate) {
      out.loosest_parameter = ea.run->h;
      out.loosest_error = ea.run->error;
      out.loosest_cost = out.cost;
    }
    return out;
  }
  out.basis = kBasisInterpolated;
  out.cost = {*ea.cost, *ea.cost_low, *ea.cost_high, interval,
              interval ? ea.cost_level : std::numeric_limits<double>::quiet_NaN()};
  return out;
}

std::vector<LineAtTarget> RankAtTarget(const std::vector<const SweepMeasurement*>& points,
                                       const std::string& metric, const std::string& measure,
                                       double target) {
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, std::vector<const SweepMeasurement*>> lines;
  for (const SweepMeasurement* p : points) {
    const auto key = std::make_pair(p->method, p->partition);
    if (!lines.count(key)) order.push_back(key);
    lines[key].push_back(p);
  }
  std::vector<LineAtTarget> out;
  for (const auto& key : order) out.push_back(CostAtTarget(lines[key], metric, measure, target));
  std::stable_sort(out.begin(), out.end(), [](const LineAtTarget& a, const LineAtTarget& b) {
    if (a.reached != b.reached) return a.reached;
    return a.reached && a.cost.value < b.cost.value;
  });
  return out;
}

std::vector<RankedLine> WithVerdicts(const std::vector<LineAtTarget>& ranked) {
  std::vector<RankedLine> out;
  for (const auto& l : ranked)
    out.push_back({l, 0, {}, l.reached ? "" : "not reached", MethodFamily(l.method, l.partition), {}});
  if (out.empty() || !out.front().line.reached) return out;
  RankedLine& best = out.front();
  int rank = 0;
  for (auto& r : out) {
    if (!r.line.reached) continue;
    r.rank = ++rank;
    if (rank == 1) continue;
    r.factor = CostFactor(r.line.cost, best.line.cost);
    r.verdict = Wins(r.factor) ? "slower" : "tie";
  }
  best.verdict = "winner";
  for (const auto& r : out)
    if (r.line.reached && r.family != best.family) {
      best.factor = r.factor;
      if (!Wins(best.factor)) best.verdict = "tie";
      break;
    }
  // Rank 1 reached at a run more accurate than the target, and winning: it dominates.
  if (best.line.more_accurate && best.verdict == "winner" && std::isfinite(best.factor.value))
    best.dominance = best.factor;
  return out;
}

BaselineVerdict CompareWithBaseline(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& in_group,
    const std::optional<LineAtTarget>& multirate, const std::string& metric,
    const std::string& measure, double target) {
  std::vector<const SweepMeasurement*> group;
  for (const auto& p : points)
    if (in_group(p)) group.push_back(&p);
  BaselineVerdict v;
  const std::vector<LineAtTarget> ranked = RankAtTarget(group, metric, measure, target);
  if (!ranked.empty() && ranked.front().reached) v.baseline = ranked.front();
  if (v.baseline && multirate) {
    v.factor = CostFactor(v.baseline->cost, multirate->cost);
    const std::string who = Verdict(multirate->cost, v.baseline->cost);
    v.verdict = who == "a" ? "multirate" : who == "b" ? "baseline" : "tie";
  } else {
    v.verdict = multirate ? "multirate" : v.baseline ? "baseline" : "not reached";
  }
  return v;
}

std::vector<BandVerdict> CompareAtBands(
    const std::vector<SweepMeasurement>& points,
    const std::function<bool(const SweepMeasurement&)>& is_multirate, const std::string& metric,
    const std::string& measure, const std::vector<double>& targets) {
  std::vector<const SweepMeasurement*> all;
  std::map<std::pair<std::string, std::string>, bool> multirate;
  for (const auto& p : points) {
    all.push_back(&p);
    multirate[{p.method, p.partition}] = is_multirate(p);
  }
  std::vector<BandVerdict> out;
  for (double target : targets) {
    BandVerdict v;
    v.target = target;
    const std::vector<LineAtTarget> ranked = RankAtTarget(all, metric, measure, target);
    for (const LineAtTarget& l : ranked) {
      if (!l.reached) continue;
      auto& slot = multirate.at({l.method, l.partition}) ? v.multirate : v.single;
      if (!slot) slot = l;  // ranked: the first of each kind is its cheapest
    }
    if (v.single && v.multirate) {
      v.factor = CostFactor(v.single->cost, v.multirate->cost);
      v.tie_band = WinThreshold(v.factor) - 1;
      const std::string who = Verdict(v.multirate->cost, v.single->cost);
      v.verdict = who == "a" ? "multirate" : who == "b" ? "single-rate" : "tie";
    } else {
      v.tie_band = (measure == "time_us" ? kWinFactor : kWinFactorWithoutInterval) - 1;
      v.verdict = v.multirate ? "multirate" : v.single ? "single-rate" : "not reached";
    }
    v.equal_accuracy_verdict = v.verdict;
    // The winner reached at a run more accurate than the target: it dominates.
    if (v.single && v.multirate && (v.verdict == "multirate" || v.verdict == "single-rate")) {
      const bool mr = v.verdict == "multirate";
      const LineAtTarget& w = mr ? *v.multirate : *v.single;
      if (w.more_accurate) {
        v.dominant = w;
        v.dominates = v.verdict;
        v.dominance = mr ? v.factor : CostFactor(v.multirate->cost, v.single->cost);
      }
    }
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace quadmr
