#include "studies/control/summary.h"

#include <cmath>
#include <limits>

namespace quadmr::control {

namespace {

using Results = std::vector<std::vector<ExperimentResult>>;

// Index of the setting called `name`, or -1.
long Find(const std::vector<Setting>& settings, const std::string& name) {
  for (size_t i = 0; i < settings.size(); ++i)
    if (settings[i].name == name) return static_cast<long>(i);
  return -1;
}

nlohmann::json Compare(const std::vector<ExperimentResult>& without,
                       const std::vector<ExperimentResult>& with) {
  return {{"rmse", ComparisonJson(WelchOneSided(OkValues(without, false), OkValues(with, false)))},
          {"iae", ComparisonJson(WelchOneSided(OkValues(without, true), OkValues(with, true)))}};
}

// The paper-predictor setting of `group` with the lowest mean RMSE of e_x, or -1.
long BestPaperSetting(const std::vector<Setting>& settings, const Results& results,
                      const std::string& group) {
  long best = -1;
  double best_mean = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < settings.size(); ++i) {
    if (settings[i].group != group || settings[i].options.predictor != PredictorKind::kPaper)
      continue;
    const double mean = Mean(OkValues(results[i], false));
    if (mean < best_mean) {
      best_mean = mean;
      best = static_cast<long>(i);
    }
  }
  return best;
}

nlohmann::json SettingJson(const Setting& s, const std::vector<ExperimentResult>& runs) {
  nlohmann::json j;
  j["group"] = s.group;
  j["runs"] = runs.size();
  size_t ok = 0;
  for (const auto& r : runs) ok += r.status == "ok";
  j["ok_runs"] = ok;
  for (int axis = 0; axis < 4; ++axis)
    for (bool iae : {false, true}) {
      const std::vector<double> v = OkValues(runs, iae, axis);
      const std::string key = std::string(iae ? "iae_" : "rmse_") + kErrorAxes[axis];
      j[key] = {{"mean", Mean(v)}, {"std", std::sqrt(SampleVariance(v))}};
    }
  return j;
}

}  // namespace

std::vector<double> OkValues(const std::vector<ExperimentResult>& runs, bool iae, int axis) {
  std::vector<double> v;
  for (const auto& r : runs)
    if (r.status == "ok") v.push_back(iae ? r.iae[axis] : r.rmse[axis]);
  return v;
}

nlohmann::json ComparisonJson(const WelchComparison& c) {
  return {{"without_mean", c.without_mean},
          {"with_mean", c.with_mean},
          {"improvement_percent", c.improvement_percent},
          {"t", c.t},
          {"dof", c.dof},
          {"p", c.p},
          {"n_without", c.n_without},
          {"n_with", c.n_with}};
}

nlohmann::json BuildSummary(const std::vector<Setting>& settings, const Results& results) {
  nlohmann::json j;
  j["test"] =
      "Welch's t-test, one-sided, H1: mean(with model) < mean(without model); "
      "t = (with_mean - without_mean) / sqrt(s_with^2/n_with + s_without^2/n_without), "
      "dof by Welch-Satterthwaite, p = P(T_dof <= t) (Boost.Math students_t); "
      "improvement_percent = 100 (without_mean - with_mean) / without_mean; "
      "runs with status other than ok are left out";
  j["measure"] =
      "e_x = x_r - x of the true state on the vehicle grid; RMSE = sqrt((1/T) int e^2 dt), "
      "IAE = int |e| dt (trapezoidal rule)";
  const long baseline = Find(settings, "no-model");
  const long best = BestPaperSetting(settings, results, "");
  j["baseline_setting"] = "no-model";
  j["best_setting"] = best >= 0 ? nlohmann::json(settings[best].name) : nlohmann::json(nullptr);
  if (baseline >= 0 && best >= 0) {
    j["best_dt_m"] = settings[best].options.paper.dt_m;
    j["comparison"] = Compare(results[baseline], results[best]);
  }
  nlohmann::json per = nlohmann::json::object();
  for (size_t i = 0; i < settings.size(); ++i)
    per[settings[i].name] = SettingJson(settings[i], results[i]);
  j["settings"] = per;

  // Groups beyond the paper, in the order they ran.
  std::vector<std::string> groups;
  for (const auto& s : settings)
    if (!s.group.empty() && (groups.empty() || groups.back() != s.group)) groups.push_back(s.group);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& g : groups) {
    nlohmann::json gj;
    gj["group"] = g;
    long base = Find(settings, g + "/no-model");
    if (base < 0) base = baseline;
    if (base < 0) continue;
    gj["baseline_setting"] = settings[base].name;
    const long gbest = BestPaperSetting(settings, results, g);
    if (gbest >= 0) {
      gj["best_setting"] = settings[gbest].name;
      gj["best_dt_m"] = settings[gbest].options.paper.dt_m;
      gj["comparison"] = Compare(results[base], results[gbest]);
    }
    for (size_t i = 0; i < settings.size(); ++i)
      if (settings[i].group == g && settings[i].options.predictor == PredictorKind::kReplay) {
        gj["replay_setting"] = settings[i].name;
        gj["replay_comparison"] = Compare(results[base], results[i]);
        // The replay predictor against the paper's best on the same seeds.
        const long paper = gbest >= 0 ? gbest : best;
        if (paper >= 0) {
          gj["replay_vs_paper_setting"] = settings[paper].name;
          gj["replay_vs_paper"] = Compare(results[paper], results[i]);
        }
      }
    out.push_back(gj);
  }
  j["groups"] = out;
  return j;
}

}  // namespace quadmr::control
