// Study `scale`'s work-precision on the swarm (studies/scale_precision.h), like with like
// (issue 32 item 8): mr-euler-forward runs on both evaluation paths, so each path has a
// multirate and a single-rate fixed-step line, and precision_verdicts.csv sets the
// cheapest multirate line of a path against the cheapest single-rate line of the same
// path only.  A small swarm over a short span (well under a second).

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "test_util.h"

namespace quadmr {
namespace {

using testing::ReadCsv;
using testing::RunCli;

class ScalePrecisionSmall : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    std::ofstream(dir_->file("scale.toml")) << "[scale]\n"
                                               "N = [1]\n"
                                               "t_final = 0.2\n"
                                               "precision_N = 16\n"
                                               "precision_t_final = 0.4\n"
                                               "precision_output_dt = 0.1\n"
                                               "precision_runs = 2\n"
                                               "precision_rtol = [1e-4]\n"
                                               "precision_h = [0.01, 0.005]\n"
                                               "precision_H = [0.02, 0.01]\n";
    const auto r = RunCli("study scale --quick --config " + dir_->file("scale.toml") + " --out " +
                          dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    points_ = ReadCsv(dir_->file("scale/precision.csv"));
    bands_ = ReadCsv(dir_->file("scale/precision_bands.csv"));
    verdicts_ = ReadCsv(dir_->file("scale/precision_verdicts.csv"));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Cell(const testing::Csv& csv, const std::vector<std::string>& row, const char* c) {
    return row[static_cast<size_t>(csv.column(c))];
  }
  static testing::TempDir* dir_;
  static testing::Csv points_, bands_, verdicts_;
};
testing::TempDir* ScalePrecisionSmall::dir_ = nullptr;
testing::Csv ScalePrecisionSmall::points_, ScalePrecisionSmall::bands_, ScalePrecisionSmall::verdicts_;

bool Multirate(const std::string& method) {
  return method.starts_with("mr-euler-forward") || method == "mri-adaptive";
}

// The scalar mr-euler-forward line is the same scheme as the batched one, evaluated one
// vehicle at a time: the same errors at the same H (to rounding) and the same RHS count.
TEST_F(ScalePrecisionSmall, MrEulerForwardRunsOnBothPathsWithTheSameErrors) {
  std::map<std::string, std::vector<std::string>> batched, scalar;
  for (const auto& row : points_.rows) {
    const std::string method = Cell(points_, row, "method"), path = Cell(points_, row, "path");
    if (method == "mr-euler-forward/m=4") {
      EXPECT_EQ(path, "batched");
      batched[Cell(points_, row, "parameter")] = row;
    }
    if (method == "mr-euler-forward/m=4/scalar") {
      EXPECT_EQ(path, "scalar");
      scalar[Cell(points_, row, "parameter")] = row;
    }
  }
  ASSERT_GE(scalar.size(), 2u);  // the swept H = 0.02, 0.01 and the extension's looser ones
  EXPECT_EQ(scalar.size(), batched.size());
  for (const auto& [H, row] : scalar) {
    ASSERT_TRUE(batched.count(H)) << H;
    const auto& b = batched[H];
    EXPECT_EQ(Cell(points_, row, "status"), Cell(points_, b, "status"));
    if (Cell(points_, row, "status") != "ok") continue;
    for (const char* c : {"error", "e_pos"}) {
      const double s = std::stod(Cell(points_, row, c)), v = std::stod(Cell(points_, b, c));
      EXPECT_NEAR(s, v, 1e-9 * std::abs(v)) << c << " at H = " << H;
    }
    EXPECT_EQ(Cell(points_, row, "rhs_evals"), Cell(points_, b, "rhs_evals"));
  }
}

// Every verdict within one path: both sides of the path's lines, the multirate side a
// multirate line, each side the cheapest of its kind in precision_bands.csv at that band,
// and the factor their ratio.  Each path has a band where both sides reach it.
TEST_F(ScalePrecisionSmall, MultirateAgainstSingleRateVerdictsStayWithinOnePath) {
  std::map<std::string, std::string> path_of;
  for (const auto& row : points_.rows) path_of[Cell(points_, row, "method")] = Cell(points_, row, "path");
  // (path, metric, measure, target) -> cheapest reached cost of each kind in the bands.
  std::map<std::tuple<std::string, std::string, std::string, std::string>, std::pair<double, double>> cheapest;
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& row : bands_.rows) {
    const std::string cost = Cell(bands_, row, "cost");
    if (Cell(bands_, row, "rank").empty() || cost.empty() || cost == "nan") continue;
    auto& c = cheapest.try_emplace({Cell(bands_, row, "path"), Cell(bands_, row, "metric"),
                                    Cell(bands_, row, "cost_measure"), Cell(bands_, row, "error_target")},
                                   inf, inf).first->second;
    double& side = Multirate(Cell(bands_, row, "method")) ? c.second : c.first;
    side = std::min(side, std::stod(cost));
  }
  std::set<std::string> both_sides;
  ASSERT_FALSE(verdicts_.rows.empty());
  for (const auto& row : verdicts_.rows) {
    const std::string path = Cell(verdicts_, row, "path");
    const std::string single = Cell(verdicts_, row, "single_rate"), multi = Cell(verdicts_, row, "multirate");
    if (!single.empty()) {
      EXPECT_EQ(path_of.at(single), path) << single;
      EXPECT_FALSE(Multirate(single)) << single;
    }
    if (!multi.empty()) {
      EXPECT_EQ(path_of.at(multi), path) << multi;
      EXPECT_TRUE(Multirate(multi)) << multi;
    }
    const auto it = cheapest.find({path, Cell(verdicts_, row, "metric"), Cell(verdicts_, row, "cost_measure"),
                                   Cell(verdicts_, row, "error_target")});
    if (single.empty() || multi.empty() || it == cheapest.end()) continue;
    both_sides.insert(path);
    const double s = std::stod(Cell(verdicts_, row, "single_rate_cost"));
    const double m = std::stod(Cell(verdicts_, row, "multirate_cost"));
    EXPECT_NEAR(s, it->second.first, 1e-9 * s) << path << " " << single;
    EXPECT_NEAR(m, it->second.second, 1e-9 * m) << path << " " << multi;
    EXPECT_NEAR(std::stod(Cell(verdicts_, row, "factor")), s / m, 1e-9 * s / m);
    const std::string verdict = Cell(verdicts_, row, "verdict");
    EXPECT_TRUE(verdict == "multirate" || verdict == "single-rate" || verdict == "tie") << verdict;
  }
  EXPECT_EQ(both_sides, (std::set<std::string>{"batched", "scalar"}));
}

}  // namespace
}  // namespace quadmr
