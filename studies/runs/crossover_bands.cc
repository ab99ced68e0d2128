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
  std::vector<Cost> costs;  // per curve point
  bool interval = true;
  for (const SweepMeasurement* p : line) {
    const Cost c = PointCost(*p, measure);
    // A failed point stays in the curve without an error (it counts as a looser point that
    // failed when the line is more accurate at its loosest); an untimed one keeps its error.
    const double error = p->status != "ok" ? std::numeric_limits<double>::quiet_NaN()
                         : metric == "e_pos" ? p->e_pos : p->error;
    curve.push_back({p->parameter, error, c.value, c.low, c.high});
    costs.push_back(c);
    if (std::isfinite(c.value)) interval = interval && c.has_interval;
  }
  const EqualAccuracy ea = InterpolateAtError(curve, target);
  if (!ea.cost) {
    out.note = ea.note;
    out.miss = ea.miss;
    if (ea.loosest) {
      out.loosest_parameter = ea.loosest->h;
      out.loosest_error = ea.loosest->error;
      for (size_t i = 0; i < curve.size(); ++i)
        if (curve[i].h == ea.loosest->h && curve[i].error == ea.loosest->error) out.loosest_cost = costs[i];
    }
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
  // A line more accurate at its loosest than the target and cheaper there than rank 1 at
  // the target: said so, never a rank or a factor at equal accuracy.
  for (auto& r : out)
    if (!r.line.reached && r.line.miss == kMissMoreAccurate &&
        Dominates(r.line.loosest_cost, best.line.cost)) {
      r.verdict = kVerdictDominates;
      r.dominance = CostFactor(best.line.cost, r.line.loosest_cost);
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
    // Lines more accurate at their loosest than the target that dominate the other kind's
    // cheapest cost at the target; the cheapest of each kind.
    std::optional<LineAtTarget> dom_multirate, dom_single;
    for (const LineAtTarget& l : ranked) {
      if (l.reached || l.miss != kMissMoreAccurate) continue;
      const bool mr = multirate.at({l.method, l.partition});
      const auto& other = mr ? v.single : v.multirate;
      auto& slot = mr ? dom_multirate : dom_single;
      if (other && Dominates(l.loosest_cost, other->cost) &&
          (!slot || l.loosest_cost.value < slot->loosest_cost.value))
        slot = l;
    }
    if (dom_multirate || dom_single) {
      const auto factor_of = [&](const std::optional<LineAtTarget>& d, const std::optional<LineAtTarget>& other) {
        return d ? CostFactor(other->cost, d->loosest_cost) : Factor{};
      };
      const Factor fm = factor_of(dom_multirate, v.single), fs = factor_of(dom_single, v.multirate);
      const bool mr = dom_multirate && (!dom_single || fm.value >= fs.value);
      v.dominant = mr ? dom_multirate : dom_single;
      v.dominates = mr ? "multirate" : "single-rate";
      v.dominance = mr ? fm : fs;
      if (dom_multirate && dom_single)
        v.verdict = "not reached (both kinds more accurate and cheaper at their loosest)";
      else if (v.equal_accuracy_verdict != v.dominates)
        v.verdict = v.dominates + " " + kVerdictDominates;
    }
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace quadmr
