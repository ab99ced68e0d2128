#include "studies/runs/crossover_bands.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "studies/runs/pareto.h"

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
  } else {
    c.value = c.low = c.high = static_cast<double>(p.stats.rhs_components());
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
  bool interval = true;
  for (const SweepMeasurement* p : line) {
    const Cost c = PointCost(*p, measure);
    const double error = metric == "e_pos" ? p->e_pos : p->error;
    if (!std::isfinite(c.value)) continue;
    curve.push_back({p->parameter, error, c.value, c.low, c.high});
    interval = interval && c.has_interval;
  }
  const EqualAccuracy ea = InterpolateAtError(curve, target);
  if (!ea.cost) {
    out.note = ea.note;
    return out;
  }
  out.reached = true;
  out.basis = "interpolated";
  out.parameter = *ea.h;
  out.cost = {*ea.cost, *ea.cost_low, *ea.cost_high, interval};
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
    out.push_back({l, 0, {}, l.reached ? "" : "not reached", MethodFamily(l.method, l.partition)});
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
  return out;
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
    for (const LineAtTarget& l : RankAtTarget(all, metric, measure, target)) {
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
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace quadmr
