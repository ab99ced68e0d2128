#include "control/cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/statistics.h"

namespace quadmr::control {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MedianOf(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<double> Field(const std::vector<ExperimentResult>& runs,
                          double ExperimentResult::*field) {
  std::vector<double> v;
  for (const auto& r : runs)
    if (r.status == "ok" && std::isfinite(r.*field)) v.push_back(r.*field);
  return v;
}

// The row of `predictor` in the H sweep at step H, or null.
const CostRow* At(const std::vector<CostRow>& rows, const std::string& predictor, double H) {
  for (const auto& r : rows)
    if (r.sweep == "H" && r.predictor == predictor && std::abs(r.H - H) < 1e-12) return &r;
  return nullptr;
}

nlohmann::json Saving(const std::vector<CostRow>& rows, const CostRow& mr, const std::string& other,
                      double CostRow::*error, double CostRow::*cost) {
  std::vector<const CostRow*> sweep;  // in the order of H: the curve's segments
  for (const auto& r : rows)
    if (r.sweep == "H" && r.predictor == other && std::isfinite(r.*error) && r.*error > 0)
      sweep.push_back(&r);
  std::sort(sweep.begin(), sweep.end(),
            [](const CostRow* a, const CostRow* b) { return a->H < b->H; });
  std::vector<CostPoint> curve;
  for (const CostRow* r : sweep) curve.push_back({r->*error, r->*cost});
  nlohmann::json j;
  const CostRow* same_step = At(rows, other, mr.H);
  j["equal_step_saving"] = same_step ? 1.0 - mr.*cost / same_step->*cost : kNaN;
  if (curve.size() < 2 || !(mr.*error > 0)) {
    j["equal_error_kind"] = "not enough points";
    return j;
  }
  const EqualError eq = CostAtError(curve, mr.*error);
  j["error_of_mr_euler"] = mr.*error;
  j["cost_of_mr_euler"] = mr.*cost;
  j["cost_of_other_at_equal_error"] = eq.cost;
  j["equal_error_kind"] = eq.kind;
  j["equal_error_saving"] = 1.0 - mr.*cost / eq.cost;
  return j;
}

}  // namespace

std::vector<CostRow> CostRows(const std::vector<Setting>& settings,
                              const std::vector<std::vector<ExperimentResult>>& results) {
  std::vector<CostRow> rows;
  for (size_t i = 0; i < settings.size(); ++i) {
    const Setting& s = settings[i];
    const auto& runs = results[i];
    CostRow r;
    r.setting = s.name;
    r.predictor = PredictorLabel(s.options);
    r.sweep = s.group.rfind("cost:H=", 0) == 0          ? "H"
              : s.group.rfind("cost:noise=0", 0) == 0 ? "noise-free"
                                                      : "latency";
    const bool model = s.options.predictor == PredictorKind::kPaper;
    r.H = model                                           ? s.options.paper.H
          : s.options.predictor == PredictorKind::kReplay ? s.options.replay.H
                                                          : kNaN;
    r.latency = s.options.sensor.latency;
    r.dt_m =
        model || s.options.predictor == PredictorKind::kKinematic ? s.options.paper.dt_m : kNaN;
    r.runs = static_cast<int>(Field(runs, &ExperimentResult::prediction_error).size());
    r.tick_us_median = MedianOf(Field(runs, &ExperimentResult::tick_us_median));
    const std::vector<double> means = Field(runs, &ExperimentResult::tick_us_mean);
    r.tick_us_mean = means.empty() ? kNaN : *std::min_element(means.begin(), means.end());
    r.tick_share = r.tick_us_mean / (s.options.dt_c * 1e6);
    r.rhs_per_tick = Mean(Field(runs, &ExperimentResult::rhs_per_tick));
    r.prediction_error = Mean(Field(runs, &ExperimentResult::prediction_error));
    r.prediction_error_v = Mean(Field(runs, &ExperimentResult::prediction_error_v));
    r.integration_error = Mean(Field(runs, &ExperimentResult::integration_error));
    rows.push_back(r);
  }
  return rows;
}

EqualError CostAtError(const std::vector<CostPoint>& curve, double error) {
  EqualError best{std::numeric_limits<double>::infinity(), ""};
  for (size_t i = 0; i + 1 < curve.size(); ++i) {
    const CostPoint &a = curve[i], &b = curve[i + 1];
    if (!(std::min(a.error, b.error) <= error && error <= std::max(a.error, b.error))) continue;
    const double w = a.error == b.error ? 0.0
                                        : (std::log(error) - std::log(a.error)) /
                                              (std::log(b.error) - std::log(a.error));
    const double cost = std::exp(std::log(a.cost) + w * (std::log(b.cost) - std::log(a.cost)));
    if (cost < best.cost) best = {cost, "interpolated"};
  }
  if (!best.kind.empty()) return best;
  auto by_cost = [](const CostPoint& a, const CostPoint& b) { return a.cost < b.cost; };
  auto by_error = [](const CostPoint& a, const CostPoint& b) { return a.error < b.error; };
  if (error > std::max_element(curve.begin(), curve.end(), by_error)
                  ->error)  // every point more accurate: the cheapest bounds it
    return {std::min_element(curve.begin(), curve.end(), by_cost)->cost, "at_most"};
  return {std::max_element(curve.begin(), curve.end(), by_cost)->cost, "at_least"};
}

nlohmann::json CostSummary(const std::vector<CostRow>& rows, double predictor_H, double dt_c) {
  nlohmann::json j;
  j["budget_us"] = dt_c * 1e6;
  j["predictor_H"] = predictor_H;
  j["rule"] =
      "equal_error_saving = 1 - cost(mr-euler-forward at predictor_H) / cost(other at the same "
      "error), the other's cost interpolated on its H sweep (log-log); kind at_most / "
      "at_least: no H of the other brackets the error, the saving is then a bound "
      "(at_most cost: saving <= the value; at_least: saving >= the value)";
  const CostRow* mr = At(rows, "mr-euler-forward", predictor_H);
  if (!mr) return j;
  for (const char* other : {"rk4", "euler"})
    for (const auto& [ename, error] : {std::pair{"prediction_error", &CostRow::prediction_error},
                                       std::pair{"integration_error", &CostRow::integration_error}})
      for (const auto& [cname, cost] : {std::pair{"tick_us_mean", &CostRow::tick_us_mean},
                                        std::pair{"rhs_per_tick", &CostRow::rhs_per_tick}})
        j[other][ename][cname] = Saving(rows, *mr, other, error, cost);
  return j;
}

}  // namespace quadmr::control
