// The main job in miniature, as a new user would run it: `quadmr study all --quick`,
// then `quadmr report`; every file of SPEC 6.3 is there with its columns, and the
// report's figures exist, are non-empty and are all linked.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "test_util.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::RunCli;
using testing::TempDir;

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void ExpectColumns(const std::filesystem::path& file, const std::vector<std::string>& columns) {
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const auto csv = ReadCsv(file.string());
  EXPECT_GT(csv.rows.size(), 0u) << file;
  for (const auto& c : columns) EXPECT_GE(csv.column(c), 0) << file << " lacks column " << c;
}

TEST(EndToEnd, QuickStudiesWriteEverySpecFileAndTheReportLinksOnlyExistingFigures) {
  TempDir dir;
  const auto results = dir.path() / "results";
  const auto report = dir.path() / "report";
  const auto studies = RunCli("study all --quick --out " + results.string());
  ASSERT_EQ(studies.exit_code, 0) << studies.output;

  ExpectColumns(results / "eigen/eigenvalues.csv", {"t", "index", "re", "im"});
  ExpectColumns(results / "eigen/participation.csv", {"t", "mode", "state", "factor"});
  ExpectColumns(results / "table2/table2.csv",
                {"strategy", "H", "m", "e_pos_paper", "e_pos_exact", "time_us_mean",
                 "time_us_std", "runs", "rhs_slow", "rhs_fast"});
  EXPECT_EQ(ReadCsv((results / "table2/table2.csv").string()).rows.size(), 12u);
  ExpectColumns(results / "speedup/runs.csv", {"method", "run", "time_us"});
  ExpectColumns(results / "table2/single_rate.csv",
                {"case", "strategy", "H", "m", "target_e_pos", "method", "h", "e_pos_paper",
                 "e_pos_exact", "time_us_median", "time_us_min", "runs", "rhs_evals", "status"});
  ExpectColumns(results / "table2/search.csv",
                {"strategy", "set", "H", "m", "e_pos", "e_pos_exact", "chosen", "status",
                 "reason"});
  ExpectColumns(results / "speedup/sweep.csv",
                {"method", "h", "e_pos", "global_error", "time_us_median", "time_us_min", "runs",
                 "rhs_evals", "status"});
  ExpectColumns(results / "work-precision/points.csv",
                {"method", "partition", "parameter", "error", "e_pos", "time_us", "rhs_evals",
                 "status"});
  ExpectColumns(results / "work-precision/pareto.csv",
                {"scenario", "cost_measure", "kind", "error_target", "method", "metric",
                 "verdict", "tie_band", "short_families", "runner_up", "factor"});
  {
    nlohmann::json s;
    std::ifstream(results / "speedup/summary.json") >> s;
    for (const char* key : {"saving_percent", "saving_percent_equal_accuracy",
                            "saving_percent_equal_accuracy_global", "equal_accuracy",
                            "equal_accuracy_global"})
      EXPECT_TRUE(s.contains(key)) << "speedup/summary.json lacks " << key;
    for (const char* key : {"metric", "mr_error", "rk4_h_interpolated", "rk4_time_us_interpolated",
                            "rk4_points", "euler_points", "euler_time_us_interpolated",
                            "saving_percent_vs_euler_equal_accuracy", "extrapolated"})
      EXPECT_TRUE(s["equal_accuracy"].contains(key)) << "equal_accuracy lacks " << key;
  }
  ExpectColumns(results / "stability/rho.csv", {"strategy", "partition", "m", "H", "t", "rho"});
  ExpectColumns(results / "stability/hmax.csv", {"strategy", "partition", "m", "hmax"});
  ExpectColumns(results / "control/runs.csv", {"setting", "seed", "rmse_x", "iae_x"});
  ExpectColumns(results / "scale/runs.csv",
                {"N", "method", "linear_solver", "status", "reason", "wall_s", "cpu_s", "setup_s",
                 "us_per_vehicle_step", "rhs_evals_per_vehicle", "jacobian_nnz", "peak_rss_mb"});
  ExpectColumns(results / "scale/precision.csv",
                {"N", "method", "parameter_name", "parameter", "status", "error", "e_pos", "time_us",
                 "rhs_evals", "steps", "jacobian_evals", "linear_solves"});
  for (const char* f :
       {"eigen/partitions.csv", "eigen/suggested.json", "table2/search.csv", "worst-variable/mae.csv",
        "worst-variable/trajectory.csv", "speedup/summary.json", "work-precision/pareto.csv",
        "stability/region.csv", "control/error_x.csv", "control/summary.json"})
    EXPECT_TRUE(std::filesystem::exists(results / f)) << f;
  for (const char* s : {"eigen", "table2", "worst-variable", "speedup", "work-precision",
                        "stability", "control", "scale"}) {
    const std::string meta = Slurp(results / s / "meta.json");
    for (const char* key : {"\"git_hash\"", "\"sundials_version\"", "\"cpu\"", "\"date\"",
                            "\"wall_time_s\"", "\"compiler\""})
      EXPECT_NE(meta.find(key), std::string::npos) << s << " meta.json lacks " << key;
  }

  const auto rep = RunCli("report --results " + results.string() + " --out " + report.string());
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  const std::string html = Slurp(report / "index.html");
  const std::regex img(R"re(<img[^>]*src="([^"]+)")re");
  std::set<std::string> linked;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it)
    linked.insert((*it)[1]);
  EXPECT_GE(linked.size(), 8u);
  for (const auto& src : linked) {
    const auto path = report / src;
    ASSERT_TRUE(std::filesystem::exists(path)) << src;
    EXPECT_GT(std::filesystem::file_size(path), 1000u) << src;
  }
}

}  // namespace
}  // namespace quadmr
