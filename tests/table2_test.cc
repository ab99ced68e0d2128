// Study `table2` as a user checks it: the --quick run writes the SPEC 6.3 files, the
// H of each strategy's four cases is the one search.csv marks, and e_pos recomputed
// from two `quadmr simulate` runs (the multirate run on its own mesh, RK4 at h = 0.001
// on the same mesh) equals the table's.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <map>

#include "studies/study_common.h"
#include "test_util.h"

namespace quadmr {
namespace {

using testing::Csv;
using testing::ReadCsv;
using testing::RunCli;
using testing::TempDir;

class Table2Quick : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto r = RunCli("study table2 --quick --out " + dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    table_ = ReadCsv(dir_->file("table2/table2.csv"));
    search_ = ReadCsv(dir_->file("table2/search.csv"));
  }
  static void TearDownTestSuite() { delete dir_; }

  // Positions of a `quadmr simulate` run written at output_dt = H.
  static Eigen::MatrixXd Simulate(const std::string& sets, double H) {
    const std::string out = dir_->file("sim.csv");
    const auto r = RunCli(fmt::format("simulate {} --set output_dt={} --out {}", sets,
                                      FormatNumber(H), out));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const Eigen::MatrixXd all = ReadCsv(out).numbers();
    return all.rightCols(all.cols() - 1);  // drop t
  }

  static TempDir* dir_;
  static Csv table_, search_;
};
TempDir* Table2Quick::dir_ = nullptr;
Csv Table2Quick::table_, Table2Quick::search_;

TEST_F(Table2Quick, WritesTwelveRowsWithTheSpecColumnsThenMedianAndMin) {
  const std::vector<std::string> header = {"strategy", "H", "m", "e_pos_paper", "e_pos_exact",
                                           "time_us_mean", "time_us_std", "runs", "rhs_slow",
                                           "rhs_fast", "time_us_median", "time_us_min"};
  EXPECT_EQ(table_.header, header);
  ASSERT_EQ(table_.rows.size(), 12u);
  for (const auto& row : table_.rows) {
    EXPECT_EQ(row[7], "2") << "--quick times 2 runs";
    // Of two runs the median is their mean, and the minimum is at most it.
    EXPECT_NEAR(std::stod(row[10]), std::stod(row[5]), 1e-9 * std::stod(row[5]));
    EXPECT_LE(std::stod(row[11]), std::stod(row[10]));
  }
  EXPECT_TRUE(std::filesystem::exists(dir_->file("table2/table2_wide.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir_->file("table2/meta.json")));
  for (const char* col : {"strategy", "set", "H", "m", "e_pos", "chosen", "status"})
    EXPECT_GE(search_.column(col), 0) << col;
}

TEST_F(Table2Quick, FourCasesUseTheHSearchMarksForEachStrategyAndSet) {
  const int strategy = search_.column("strategy"), set = search_.column("set"),
            H = search_.column("H"), chosen = search_.column("chosen"),
            e_pos = search_.column("e_pos"), status = search_.column("status");
  std::map<std::string, double> chosen_paper;
  std::map<std::pair<std::string, std::string>, int> marks;
  std::map<std::pair<std::string, std::string>, double> largest_passing;
  for (const auto& row : search_.rows) {
    const auto key = std::make_pair(row[strategy], row[set]);
    const double h = std::stod(row[H]);
    if (row[status] == "ok" && std::stod(row[e_pos]) < 0.1)
      largest_passing[key] = std::max(largest_passing[key], h);
    if (row[chosen] != "1") continue;
    ++marks[key];
    if (row[set] == "paper") chosen_paper[row[strategy]] = h;
  }
  for (const auto& [key, n] : marks) EXPECT_EQ(n, 1) << key.first << " " << key.second;
  EXPECT_EQ(marks.size(), 6u);  // 3 strategies x {paper, wide}
  for (const auto& [strategy_name, h] : chosen_paper) {
    if (largest_passing.count({strategy_name, "paper"})) {
      EXPECT_EQ(h, (largest_passing[{strategy_name, "paper"}])) << strategy_name;
    }
  }

  // Rows come in blocks of four per strategy: (H, 2), (H, 4), (H/2, 2), (H/2, 4).
  for (size_t b = 0; b < 3; ++b) {
    const auto& first = table_.rows[4 * b];
    ASSERT_TRUE(chosen_paper.count(first[0])) << first[0];
    const double h = chosen_paper[first[0]];
    const double expect_H[] = {h, h, h / 2, h / 2};
    const char* expect_m[] = {"2", "4", "2", "4"};
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(table_.rows[4 * b + i][0], first[0]);
      EXPECT_EQ(std::stod(table_.rows[4 * b + i][1]), expect_H[i]);
      EXPECT_EQ(table_.rows[4 * b + i][2], expect_m[i]);
    }
  }
}

TEST_F(Table2Quick, EPosEqualsTheOneRecomputedFromSimulateRuns) {
  std::map<std::string, Eigen::MatrixXd> rk4_by_H;
  for (const auto& row : table_.rows) {
    const std::string H = row[1];
    const double h = std::stod(H);
    if (!rk4_by_H.count(H))
      rk4_by_H[H] = Simulate("--set integrator.name=rk4 --set integrator.h=0.001", h);
    const Eigen::MatrixXd mr = Simulate(
        fmt::format("--set integrator.name=mr-euler-{} --set integrator.H={} --set integrator.m={}",
                    row[0], H, row[2]),
        h);
    const double e_pos = MaxPositionRelativeError(mr, rk4_by_H[H]);
    EXPECT_NEAR(e_pos, std::stod(row[3]), 1e-12 * std::max(1.0, e_pos))
        << row[0] << " H = " << H << " m = " << row[2];
  }
}

TEST(Table2Settings, UnknownKeyIsAnErrorListingTheValidKeys) {
  TempDir dir;
  const auto r = RunCli("study table2 --quick --set table2.Hset=[0.1] --out " + dir.path().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("Hset"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("H_paper"), std::string::npos) << r.output;
}

TEST(Table2Settings, AnHThatMissesTheReferenceGridIsAnError) {
  TempDir dir;
  const auto r =
      RunCli("study table2 --quick --set table2.H_wide=[0.0125] --out " + dir.path().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("table2.H_wide"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace quadmr
