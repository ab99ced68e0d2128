#include "control/attribution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "control/summary.h"

namespace quadmr::control {

namespace {

using Results = std::vector<std::vector<ExperimentResult>>;

long Find(const std::vector<Setting>& settings, const std::string& name) {
  for (size_t i = 0; i < settings.size(); ++i)
    if (settings[i].name == name) return static_cast<long>(i);
  return -1;
}

// Run indices of the seeds a group's json lists.
std::vector<size_t> Indices(const nlohmann::json& seeds, int first_seed) {
  std::vector<size_t> out;
  for (const auto& s : seeds) out.push_back(static_cast<size_t>(s.get<int>() - first_seed));
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The RMSE comparison of `with` against `without` (setting names) on `test`, trimmed to
// what the page quotes, or null when either setting is missing.
nlohmann::json RmseComparison(const std::vector<Setting>& settings, const Results& results,
                              const std::string& without, const std::string& with,
                              const std::vector<size_t>& test) {
  const long a = Find(settings, without), b = Find(settings, with);
  if (a < 0 || b < 0) return nullptr;
  nlohmann::json c = CompareRuns(results[a], results[b], test)["rmse"];
  c["without_setting"] = without;
  c["with_setting"] = with;
  return c;
}

struct Tally {
  int lower = 0, tie = 0, higher = 0;
  void Add(const nlohmann::json& c) {
    const std::string v = c.value("verdict", "");
    lower += v == "lower";
    tie += v == "tie";
    higher += v == "higher";
  }
  nlohmann::json Json() const {
    return {{"lower", lower}, {"tie", tie}, {"higher", higher}, {"comparisons", lower + tie + higher}};
  }
};

double Reduction(const nlohmann::json& entry) {
  const auto& c = entry["comparison"]["rmse"];
  return c.contains("reduction_percent") && c["reduction_percent"].is_number()
             ? c["reduction_percent"].get<double>()
             : std::numeric_limits<double>::quiet_NaN();
}

constexpr const char* kEvery[] = {"mr-euler-forward", "rk4", "euler", "kinematic"};

}  // namespace

nlohmann::json Attribution(const std::vector<Setting>& settings, const Results& results,
                           const nlohmann::json& summary, int first_seed) {
  nlohmann::json j;
  j["convention"] =
      "each `vs_*` comparison: without = the first-named side, with = the second; "
      "reduction_percent > 0: the second has the lower RMSE of e_x; verdict from Welch's 95 % "
      "interval on the group's test seeds (tie: it contains 0)";
  nlohmann::json cells = nlohmann::json::array();
  double max_gap = 0.0;
  Tally integrators, kinematic;
  std::vector<double> shares;
  for (const auto& g : summary.value("groups", nlohmann::json::array())) {
    // The cells that ran every predictor (the predictors and scatter families).
    if (!g.contains("predictors") ||
        !std::all_of(std::begin(kEvery), std::end(kEvery),
                     [&](const char* p) { return g["predictors"].contains(p); }))
      continue;
    const auto& per = g["predictors"];
    const auto& mr = per["mr-euler-forward"];
    const std::vector<size_t> test = Indices(g["test_seeds"], first_seed);
    const double mr_reduction = Reduction(mr);
    nlohmann::json cell;
    cell["group"] = g["group"];
    cell["tags"] = g.value("tags", nlohmann::json::object());
    cell["runs_per_setting"] = g.value("runs_per_setting", 0);
    cell["mr-euler-forward"] = {{"best_setting", mr["best_setting"]},
                                {"reduction_percent", mr_reduction},
                                {"verdict", mr["comparison"]["rmse"]["verdict"]}};
    for (const char* p : {"rk4", "euler", "kinematic", "replay"}) {
      if (!per.contains(p)) continue;
      const double r = Reduction(per[p]);
      nlohmann::json e = {{"best_setting", per[p]["best_setting"]},
                          {"reduction_percent", r},
                          {"gap_points", r - mr_reduction},
                          {"verdict", per[p]["comparison"]["rmse"]["verdict"]}};
      e["vs_mr_euler_forward"] = RmseComparison(settings, results, mr["best_setting"],
                                                per[p]["best_setting"], test);
      const std::string name = p;
      if (name == "rk4" || name == "euler") {
        if (std::isfinite(r - mr_reduction)) max_gap = std::max(max_gap, std::abs(r - mr_reduction));
        integrators.Add(e["vs_mr_euler_forward"]);
      }
      if (name == "kinematic") {
        kinematic.Add(e["vs_mr_euler_forward"]);
        if (mr["comparison"]["rmse"]["verdict"] == "lower" && mr_reduction > 0)
          shares.push_back(r / mr_reduction);
      }
      cell[p] = std::move(e);
    }
    cells.push_back(std::move(cell));
  }
  j["cells"] = cells;
  j["integrators"] = {{"cells", cells.size()},
                      {"max_gap_points", max_gap},
                      {"vs_mr_euler_forward", integrators.Json()}};
  j["kinematic"] = {{"cells_where_mr_euler_forward_lowers", shares.size()},
                    {"share_median", Median(shares)},
                    {"share_min", shares.empty() ? nlohmann::json(nullptr)
                                                 : nlohmann::json(*std::min_element(
                                                       shares.begin(), shares.end()))},
                    {"share_max", shares.empty() ? nlohmann::json(nullptr)
                                                 : nlohmann::json(*std::max_element(
                                                       shares.begin(), shares.end()))},
                    {"vs_mr_euler_forward", kinematic.Json()}};

  // A PD loop without a model against the P loop with the predictor.
  nlohmann::json pd;
  if (summary.contains("best_setting") && summary["best_setting"].is_string()) {
    const std::vector<size_t> test = Indices(summary["test_seeds"], first_seed);
    const nlohmann::json main = RmseComparison(settings, results, summary["best_setting"],
                                               "controller=pd/no-model", test);
    if (!main.is_null()) pd["paper_experiment"] = main;
    for (const auto& g : summary.value("groups", nlohmann::json::array()))
      if (g["group"] == "controller=pd" && g.contains("comparison"))
        pd["pd_with_predictor"] = {{"best_setting", g["best_setting"]},
                                   {"comparison", g["comparison"]["rmse"]}};
  }
  nlohmann::json pd_cells = nlohmann::json::array();
  Tally pd_tally;
  for (const auto& g : summary.value("groups", nlohmann::json::array())) {
    const auto tags = g.value("tags", nlohmann::json::object());
    const std::string group = g["group"];
    if (group.rfind("predictors=", 0) != 0 || tags.value("loop", "") != "p" ||
        !g.contains("best_setting"))
      continue;
    // predictors=<mission>:p:<latency> -> predictors=<mission>:pd:<latency>
    const size_t colon = group.find(":p:");
    if (colon == std::string::npos) continue;
    const std::string pd_group = group.substr(0, colon) + ":pd:" + group.substr(colon + 3);
    const nlohmann::json c =
        RmseComparison(settings, results, g["best_setting"], pd_group + "/no-model",
                       Indices(g["test_seeds"], first_seed));
    if (c.is_null()) continue;
    pd_tally.Add(c);
    pd_cells.push_back({{"group", group}, {"tags", tags}, {"comparison", c}});
  }
  pd["cells"] = pd_cells;
  pd["cells_tally"] = pd_tally.Json();
  j["pd_without_model_vs_p_with_predictor"] = pd;
  return j;
}

}  // namespace quadmr::control
